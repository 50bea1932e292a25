//! The module string: what a derivation produces and rewrites.
//!
//! As in cpfg, a module is one symbol character with optional parameters; names such as
//! `@Gc` are three modules (`@`, `G`, `c`) that only the turtle reads together. The string is
//! one byte buffer with no allocation per module:
//!
//! * a module without parameters is its symbol byte (1..=127);
//! * a module with n parameters is `symbol | 0x80`, `n`, n little-endian `f32`s, then
//!   `n | 0x80`, so the string can be walked in both directions (left context needs that).
//!
//! Parameters are 32-bit floats, as in cpfg; expressions are evaluated in f64 and rounded
//! when written.

use std::fmt;

/// Largest number of parameters of one module.
pub const MAX_PARAMS: usize = 127;

const PARAM_FLAG: u8 = 0x80;

/// String parameters (`@Mt("phong", …)`) are stored as quiet NaNs whose payload is the
/// index of the literal in the file's string table, with a marker bit, so that a later
/// reader (material modules) can tell `"%d"` from a number. cpfg prints them as the index,
/// and so does sprig. The conversions between the evaluator's f64 and the string's f32
/// are explicit, so the payload never depends on how a platform converts NaNs.
const F64_STRING: u64 = 0x7FF8_0000_0000_0000 | 1 << 50;
const F64_STRING_MASK: u64 = 0xFFFC_0000_0000_0000;
const F32_STRING: u32 = 0x7FC0_0000 | 1 << 21;
const F32_STRING_MASK: u32 = 0xFFE0_0000;
const STRING_INDEX_BITS: u32 = 21;

/// The evaluator's value of string literal `i`.
pub fn string_value(i: u32) -> f64 {
    f64::from_bits(F64_STRING | ((i as u64 & ((1 << STRING_INDEX_BITS) - 1)) << 29))
}

/// The string index an evaluator value holds, if it is a string.
pub fn value_string(v: f64) -> Option<u32> {
    let b = v.to_bits();
    (b & F64_STRING_MASK == F64_STRING)
        .then_some(((b >> 29) & ((1 << STRING_INDEX_BITS) - 1)) as u32)
}

/// An evaluator value as a module parameter (strings keep their tag).
pub fn to_param(v: f64) -> f32 {
    match value_string(v) {
        Some(i) => f32::from_bits(F32_STRING | i),
        None => v as f32,
    }
}

/// A module parameter as an evaluator value (strings keep their tag).
pub fn from_param(p: f32) -> f64 {
    match param_string(p) {
        Some(i) => string_value(i),
        None => p as f64,
    }
}

/// A parameter with a string replaced by its index.
fn plain(p: f32) -> f32 {
    param_string(p).map_or(p, |i| i as f32)
}

/// The string index a module parameter holds, if it is a string.
pub fn param_string(p: f32) -> Option<u32> {
    let b = p.to_bits();
    (b & F32_STRING_MASK == F32_STRING).then_some(b & ((1 << STRING_INDEX_BITS) - 1))
}

/// A string of modules.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct ModuleString {
    bytes: Vec<u8>,
    modules: usize,
}

/// One module read from a string.
#[derive(Clone, Copy, PartialEq)]
pub struct Module<'a> {
    pub symbol: u8,
    raw: &'a [u8],
}

impl<'a> Module<'a> {
    /// A module over raw little-endian f32 bytes (4 per parameter).
    pub fn from_raw(symbol: u8, raw: &'a [u8]) -> Self {
        Module { symbol, raw }
    }

    pub fn param_count(&self) -> usize {
        self.raw.len() / 4
    }

    /// Parameter `i` as cpfg sees it: a string parameter is the index of its literal.
    pub fn param(&self, i: usize) -> f32 {
        let b = &self.raw[4 * i..4 * i + 4];
        plain(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub fn params(&self) -> impl ExactSizeIterator<Item = f32> + 'a {
        self.raw
            .chunks_exact(4)
            .map(|b| plain(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    }

    /// The index of the string literal parameter `i` holds, if it holds one.
    pub fn string_param(&self, i: usize) -> Option<u32> {
        let b = self.raw.get(4 * i..4 * i + 4)?;
        param_string(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// The parameter bytes (n little-endian f32s).
    pub fn raw_params(&self) -> &'a [u8] {
        self.raw
    }
}

impl fmt::Debug for Module<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.symbol as char)?;
        if self.param_count() > 0 {
            let p: Vec<String> = self.params().map(|x| x.to_string()).collect();
            write!(f, "({})", p.join(","))?;
        }
        Ok(())
    }
}

/// Length in bytes of the module starting with byte `first` (at `bytes[at]`).
#[inline]
pub fn module_len(bytes: &[u8], at: usize) -> usize {
    if bytes[at] < PARAM_FLAG {
        1
    } else {
        3 + 4 * bytes[at + 1] as usize
    }
}

/// Start of the module that ends just before `end` (`end > 0`).
#[inline]
pub fn prev_module_start(bytes: &[u8], end: usize) -> usize {
    let last = bytes[end - 1];
    if last < PARAM_FLAG {
        end - 1
    } else {
        end - 3 - 4 * (last & 0x7F) as usize
    }
}

/// The module at byte offset `at`.
#[inline]
pub fn module_at(bytes: &[u8], at: usize) -> Module<'_> {
    let b = bytes[at];
    if b < PARAM_FLAG {
        Module {
            symbol: b,
            raw: &[],
        }
    } else {
        let n = bytes[at + 1] as usize;
        Module {
            symbol: b & 0x7F,
            raw: &bytes[at + 2..at + 2 + 4 * n],
        }
    }
}

/// Appends one module to a byte buffer. `params` are already rounded to f32.
#[inline]
pub fn push_module(bytes: &mut Vec<u8>, symbol: u8, params: &[f32]) {
    debug_assert!(symbol != 0 && symbol < PARAM_FLAG && params.len() <= MAX_PARAMS);
    if params.is_empty() {
        bytes.push(symbol);
    } else {
        bytes.push(symbol | PARAM_FLAG);
        bytes.push(params.len() as u8);
        for p in params {
            bytes.extend_from_slice(&p.to_le_bytes());
        }
        bytes.push(params.len() as u8 | PARAM_FLAG);
    }
}

/// Writes the header of a module with `n > 0` parameters; the caller pushes n f32s and then
/// [`end_params`].
#[inline]
pub fn begin_params(bytes: &mut Vec<u8>, symbol: u8, n: usize) {
    bytes.push(symbol | PARAM_FLAG);
    bytes.push(n as u8);
}

#[inline]
pub fn end_params(bytes: &mut Vec<u8>, n: usize) {
    bytes.push(n as u8 | PARAM_FLAG);
}

impl ModuleString {
    pub fn new() -> Self {
        Self::default()
    }

    /// A string from raw bytes in the format above. Used by the engine, which builds bytes
    /// directly; `modules` is the module count.
    pub(crate) fn from_parts(bytes: Vec<u8>, modules: usize) -> Self {
        ModuleString { bytes, modules }
    }

    /// Parses cpfg's text string format (`F(1)[+A]B(2.5,-0)`); whitespace is ignored.
    pub fn parse_text(text: &str) -> Result<Self, String> {
        let mut s = ModuleString::new();
        let b: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
        let mut i = 0;
        while i < b.len() {
            let sym = b[i];
            if sym == 0 || sym >= PARAM_FLAG {
                return Err(format!(
                    "byte {i}: `{}` is not an ASCII module symbol",
                    sym as char
                ));
            }
            i += 1;
            let mut params = Vec::new();
            if b.get(i) == Some(&b'(') {
                let close = b[i..]
                    .iter()
                    .position(|&c| c == b')')
                    .ok_or_else(|| format!("byte {i}: `(` without `)`"))?;
                let inner = std::str::from_utf8(&b[i + 1..i + close]).unwrap_or("");
                for p in inner.split(',') {
                    let v: f32 = match p {
                        "nan" | "-nan" => f32::NAN,
                        "inf" => f32::INFINITY,
                        "-inf" => f32::NEG_INFINITY,
                        _ => p
                            .parse()
                            .map_err(|_| format!("byte {i}: bad parameter `{p}`"))?,
                    };
                    params.push(v);
                }
                if params.len() > MAX_PARAMS {
                    return Err(format!("byte {i}: more than {MAX_PARAMS} parameters"));
                }
                i += close + 1;
            }
            s.push(sym, &params);
        }
        Ok(s)
    }

    pub fn push(&mut self, symbol: u8, params: &[f32]) {
        push_module(&mut self.bytes, symbol, params);
        self.modules += 1;
    }

    /// Number of modules (cpfg's count: one per symbol character).
    pub fn len(&self) -> usize {
        self.modules
    }

    pub fn is_empty(&self) -> bool {
        self.modules == 0
    }

    /// Bytes used.
    pub fn byte_len(&self) -> usize {
        self.bytes.len()
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    pub fn iter(&self) -> Iter<'_> {
        Iter {
            bytes: &self.bytes,
            at: 0,
        }
    }

    /// Iterates with byte offsets, for code that writes back into the string.
    pub fn iter_offsets(&self) -> impl Iterator<Item = (usize, Module<'_>)> {
        let mut at = 0;
        std::iter::from_fn(move || {
            if at >= self.bytes.len() {
                return None;
            }
            let m = module_at(&self.bytes, at);
            let o = at;
            at += module_len(&self.bytes, at);
            Some((o, m))
        })
    }

    /// Overwrites parameter `i` of the module at byte offset `at` (query modules).
    pub fn set_param(&mut self, at: usize, i: usize, value: f32) {
        let start = at + 2 + 4 * i;
        self.bytes[start..start + 4].copy_from_slice(&value.to_le_bytes());
    }

    /// cpfg's text format (`cpfg -g -str`), see [`crate::output`].
    pub fn to_text(&self) -> String {
        crate::output::to_text(self)
    }
}

impl fmt::Debug for ModuleString {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ModuleString({})", self.to_text().trim_end())
    }
}

/// Iterator over the modules of a string.
pub struct Iter<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Iterator for Iter<'a> {
    type Item = Module<'a>;

    fn next(&mut self) -> Option<Module<'a>> {
        if self.at >= self.bytes.len() {
            return None;
        }
        let m = module_at(self.bytes, self.at);
        self.at += module_len(self.bytes, self.at);
        Some(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_walk_backwards() {
        let s = ModuleString::parse_text("F(1)[+A] B(2.5,-0)\nC").unwrap();
        assert_eq!(s.len(), 7);
        let syms: Vec<char> = s.iter().map(|m| m.symbol as char).collect();
        assert_eq!(syms, ['F', '[', '+', 'A', ']', 'B', 'C']);
        let b = s.iter().nth(5).unwrap();
        assert_eq!(b.params().collect::<Vec<_>>(), [2.5, -0.0]);
        assert!(b.param(1).is_sign_negative());
        // Walk back from the end to the start.
        let bytes = s.bytes();
        let mut end = bytes.len();
        let mut back = Vec::new();
        while end > 0 {
            end = prev_module_start(bytes, end);
            back.push(module_at(bytes, end).symbol as char);
        }
        back.reverse();
        assert_eq!(back, syms);
        assert_eq!(s.to_text(), "F(1)[+A]B(2.5,-0)C\n");
    }

    #[test]
    fn rejects_bad_text() {
        assert!(ModuleString::parse_text("F(1").is_err());
        assert!(ModuleString::parse_text("F(x)").is_err());
    }
}
