//! OpenUSD's binary "crate" format (`.usdc`), version 0.8.0, written by hand: no Rust crate
//! writes crate files usd-core opens (`openusd` 0.6, the last that builds with this
//! toolchain, writes prim children usd-core rejects). 0.8.0 is what usd-core writes by
//! default, so whatever reads usd-core's files reads these; the simpler uncompressed
//! versions (below 0.4.0) are ones usd-core 26 no longer reads.
//!
//! The layout (from Pixar's `crateFile.cpp`, facts only): an 88-byte bootstrap
//! (`PXR-USDC`, the version, the table of contents' offset), the values' data, then six
//! structural sections (tokens, strings, fields, field sets, paths, specs) and the table of
//! contents naming them. A spec is a path, a type and a set of fields; a field is a token
//! (its name) and a value's 8-byte "rep": its type, flags, and either the value itself
//! (inlined: small scalars, tokens, strings) or where its data is in the file.
//!
//! Values are written as they come ([`Layer`] is a stream), so memory holds only the
//! structure. Integer arrays of 16 or more, and the structural sections, are compressed
//! the way crate files are: deltas coded in 2 bits + 1, 2 or 4 bytes, then LZ4. Float
//! arrays are written plain (the format's float compression only pays for integral or
//! few distinct values, which points and normals are not).

use super::layer::{Attribute, Layer, LayerInfo, PrimMeta, Value};
use std::collections::HashMap;
use std::io::{Seek, SeekFrom, Write};

/// The version written.
pub const VERSION: [u8; 3] = [0, 8, 0];

/// The bootstrap: 8 bytes of magic, 8 of version, the TOC's offset, 8 reserved words.
const BOOTSTRAP_SIZE: u64 = 88;

// Value type numbers (Pixar's `crateDataTypes.h`).
const BOOL: u64 = 1;
const INT: u64 = 3;
const INT64: u64 = 5;
const FLOAT: u64 = 8;
const DOUBLE: u64 = 9;
const STRING: u64 = 10;
const TOKEN: u64 = 11;
const ASSET_PATH: u64 = 12;
const QUATH: u64 = 18;
const VEC2F: u64 = 20;
const VEC3F: u64 = 24;
const VEC4F: u64 = 28;
const DICTIONARY: u64 = 31;
const TOKEN_LIST_OP: u64 = 32;
const PATH_LIST_OP: u64 = 34;
const TOKEN_VECTOR: u64 = 41;
const SPECIFIER: u64 = 42;
const VARIABILITY: u64 = 44;

// Spec types (`SdfSpecType`).
const SPEC_ATTRIBUTE: u32 = 1;
const SPEC_PRIM: u32 = 6;
const SPEC_PSEUDO_ROOT: u32 = 7;
const SPEC_RELATIONSHIP: u32 = 8;

const ARRAY_BIT: u64 = 1 << 63;
const INLINED_BIT: u64 = 1 << 62;
const COMPRESSED_BIT: u64 = 1 << 61;

/// Integer arrays shorter than this are not compressed (the reader expects them plain).
const MIN_COMPRESSED: usize = 16;

/// A value's rep: the type in bits 48–55, flags above, a 48-bit payload.
fn rep(ty: u64, payload: u64) -> u64 {
    (ty << 48) | (payload & ((1 << 48) - 1))
}

fn inlined(ty: u64, bits: u32) -> u64 {
    rep(ty, bits as u64) | INLINED_BIT
}

/// `f32` to IEEE half, rounding to nearest even as USD's own conversion does (so the
/// halves equal those usd-core parses from the text's floats).
pub fn half_bits(x: f32) -> u16 {
    let b = x.to_bits();
    let sign = ((b >> 16) & 0x8000) as u16;
    let exp = ((b >> 23) & 0xff) as i32;
    let man = b & 0x7f_ffff;
    if exp == 0xff {
        let nan = if man != 0 { 0x200 } else { 0 };
        return sign | 0x7c00 | nan;
    }
    let e = exp - 127 + 15;
    if e >= 0x1f {
        return sign | 0x7c00;
    }
    // The value's 24-bit significand and how far right it moves to become 10 bits (more
    // for subnormal halves), then rounded: the carry may reach the exponent, as it should.
    let (m, shift, high) = if e <= 0 {
        if e < -10 {
            return sign;
        }
        (man | 0x80_0000, (14 - e) as u32, 0)
    } else {
        (man, 13, (e as u32) << 10)
    };
    let mut h = high | (m >> shift);
    let rest = m & ((1 << shift) - 1);
    let halfway = 1 << (shift - 1);
    if rest > halfway || (rest == halfway && h & 1 == 1) {
        h += 1;
    }
    sign | h as u16
}

/// Integers as crate files code them before compressing: the deltas from the previous
/// one, the commonest delta written once, a 2-bit code a delta (the common one, or 1, 2 or
/// 4 bytes follow), then the bytes.
pub fn encode_ints(ints: &[i32]) -> Vec<u8> {
    if ints.is_empty() {
        return Vec::new();
    }
    let deltas = || {
        let mut prev = 0i32;
        ints.iter().map(move |&x| {
            let d = x.wrapping_sub(prev);
            prev = x;
            d
        })
    };
    let mut counts: HashMap<i32, usize> = HashMap::new();
    let (mut common, mut best) = (0i32, 0usize);
    for d in deltas() {
        let c = counts.entry(d).or_default();
        *c += 1;
        // Ties go to the larger value, as Pixar's writer does.
        if *c > best || (*c == best && d > common) {
            (common, best) = (d, *c);
        }
    }
    let codes_len = (ints.len() * 2).div_ceil(8);
    let mut out = Vec::with_capacity(4 + codes_len + ints.len());
    out.extend_from_slice(&common.to_le_bytes());
    out.resize(4 + codes_len, 0);
    for (k, d) in deltas().enumerate() {
        let code = if d == common {
            0
        } else if let Ok(s) = i8::try_from(d) {
            out.push(s as u8);
            1
        } else if let Ok(s) = i16::try_from(d) {
            out.extend_from_slice(&s.to_le_bytes());
            2
        } else {
            out.extend_from_slice(&d.to_le_bytes());
            3
        };
        out[4 + k / 4] |= code << (2 * (k % 4));
    }
    out
}

/// The largest input LZ4 takes in one block (`LZ4_MAX_INPUT_SIZE`).
const LZ4_MAX_INPUT: usize = 0x7E00_0000;

/// Pixar's `TfFastCompression`: a byte, 0 for one LZ4 block that follows, else the number
/// of blocks, each after its 4-byte size.
pub fn compress(data: &[u8]) -> Vec<u8> {
    if data.len() <= LZ4_MAX_INPUT {
        let mut out = vec![0];
        out.extend(lz4_flex::compress(data));
        return out;
    }
    let chunks: Vec<&[u8]> = data.chunks(LZ4_MAX_INPUT).collect();
    let mut out = vec![chunks.len() as u8];
    for c in chunks {
        let block = lz4_flex::compress(c);
        out.extend_from_slice(&(block.len() as i32).to_le_bytes());
        out.extend(block);
    }
    out
}

/// A path in the paths table: its parent's index, the token of its last element, and
/// whether that element is a property's name.
struct PathEntry {
    parent: Option<u32>,
    token: u32,
    property: bool,
}

/// A prim (or the layer's root) whose children and properties are still coming.
struct Open {
    path: u32,
    path_text: String,
    fields: Vec<u32>,
    children: Vec<u32>,
    properties: Vec<u32>,
    root: bool,
}

/// Writes a layer as a crate file to `out` (a file or a `Cursor`, seekable because the
/// bootstrap, written last, names where the table of contents went).
pub struct Crate<W: Write + Seek> {
    out: W,
    pos: u64,
    tokens: Vec<String>,
    token_index: HashMap<String, u32>,
    /// Strings, as the tokens holding them.
    strings: Vec<u32>,
    string_index: HashMap<String, u32>,
    paths: Vec<PathEntry>,
    path_index: HashMap<String, u32>,
    fields: Vec<(u32, u64)>,
    field_index: HashMap<(u32, u64), u32>,
    /// Field sets, each ended by `u32::MAX`.
    field_sets: Vec<u32>,
    field_set_index: HashMap<Vec<u32>, u32>,
    /// (path, field set, spec type).
    specs: Vec<(u32, u32, u32)>,
    open: Vec<Open>,
}

impl<W: Write + Seek> Crate<W> {
    pub fn new(out: W) -> Self {
        let mut c = Crate {
            out,
            pos: 0,
            tokens: Vec::new(),
            token_index: HashMap::new(),
            strings: Vec::new(),
            string_index: HashMap::new(),
            paths: Vec::new(),
            path_index: HashMap::new(),
            fields: Vec::new(),
            field_index: HashMap::new(),
            field_sets: Vec::new(),
            field_set_index: HashMap::new(),
            specs: Vec::new(),
            open: Vec::new(),
        };
        // Token 0 is one no property is named: the paths section marks property names by
        // negating their token index, which 0 cannot be (Pixar's writer does the same).
        c.token(";-)");
        c
    }

    fn write(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.out.write_all(bytes)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    fn u64(&mut self, x: u64) -> std::io::Result<()> {
        self.write(&x.to_le_bytes())
    }

    fn align8(&mut self) -> std::io::Result<()> {
        let pad = self.pos.next_multiple_of(8) - self.pos;
        self.write(&[0; 8][..pad as usize])
    }

    fn token(&mut self, s: &str) -> u32 {
        if let Some(&k) = self.token_index.get(s) {
            return k;
        }
        let k = self.tokens.len() as u32;
        self.tokens.push(s.to_owned());
        self.token_index.insert(s.to_owned(), k);
        k
    }

    fn string(&mut self, s: &str) -> u32 {
        if let Some(&k) = self.string_index.get(s) {
            return k;
        }
        let t = self.token(s);
        let k = self.strings.len() as u32;
        self.strings.push(t);
        self.string_index.insert(s.to_owned(), k);
        k
    }

    /// The index of an absolute path (`/a/b` or `/a/b.prop`), adding it and its
    /// ancestors.
    fn path(&mut self, p: &str) -> u32 {
        if let Some(&k) = self.path_index.get(p) {
            return k;
        }
        let (parent, element, property) = if p == "/" {
            (None, "", false)
        } else if let Some((prim, prop)) = p.split_once('.') {
            (Some(self.path(prim)), prop, true)
        } else {
            let (parent, name) = p.rsplit_once('/').unwrap_or(("", p));
            let parent = if parent.is_empty() { "/" } else { parent };
            (Some(self.path(parent)), name, false)
        };
        let token = self.token(element);
        let k = self.paths.len() as u32;
        self.paths.push(PathEntry {
            parent,
            token,
            property,
        });
        self.path_index.insert(p.to_owned(), k);
        k
    }

    fn field(&mut self, name: &str, rep: u64) -> u32 {
        let key = (self.token(name), rep);
        if let Some(&k) = self.field_index.get(&key) {
            return k;
        }
        let k = self.fields.len() as u32;
        self.fields.push(key);
        self.field_index.insert(key, k);
        k
    }

    fn spec(&mut self, path: u32, fields: Vec<u32>, ty: u32) {
        let set = match self.field_set_index.get(&fields) {
            Some(&k) => k,
            None => {
                let k = self.field_sets.len() as u32;
                self.field_sets.extend_from_slice(&fields);
                self.field_sets.push(u32::MAX);
                self.field_set_index.insert(fields, k);
                k
            }
        };
        self.specs.push((path, set, ty));
    }

    /// `count` then the 4-byte indices (a token or path vector's body).
    fn indices(&mut self, v: &[u32]) -> std::io::Result<()> {
        self.u64(v.len() as u64)?;
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.write(&bytes)
    }

    fn token_vector(&mut self, tokens: &[u32]) -> std::io::Result<u64> {
        let at = self.pos;
        self.indices(tokens)?;
        Ok(rep(TOKEN_VECTOR, at))
    }

    /// Plain array data: aligned (so readers may map it in place), its length, its items.
    fn plain_array<const N: usize>(
        &mut self,
        ty: u64,
        items: impl ExactSizeIterator<Item = [u8; N]>,
    ) -> std::io::Result<u64> {
        self.align8()?;
        let at = self.pos;
        self.u64(items.len() as u64)?;
        let mut buf = Vec::with_capacity(1 << 16);
        for x in items {
            buf.extend_from_slice(&x);
            if buf.len() >= 1 << 16 {
                self.write(&buf)?;
                buf.clear();
            }
        }
        self.write(&buf)?;
        Ok(rep(ty, at) | ARRAY_BIT)
    }

    /// A value's data written (where it is not inlined) and its rep.
    fn value(&mut self, v: &Value) -> std::io::Result<u64> {
        fn le(v: &[f32]) -> impl Iterator<Item = u8> + '_ {
            v.iter().flat_map(|x| x.to_le_bytes())
        }
        let at = self.pos;
        Ok(match *v {
            Value::Bool(b) => inlined(BOOL, b as u32),
            Value::Int(x) => inlined(INT, x as u32),
            Value::Float(x) => inlined(FLOAT, x.to_bits()),
            Value::Token(s) => inlined(TOKEN, self.token(s)),
            Value::String(s) => inlined(STRING, self.string(s)),
            Value::Asset(s) => inlined(ASSET_PATH, self.token(s)),
            Value::Int64(x) => {
                self.write(&x.to_le_bytes())?;
                rep(INT64, at)
            }
            Value::Double(x) => {
                self.write(&x.to_le_bytes())?;
                rep(DOUBLE, at)
            }
            Value::Float2(x) => {
                self.write(&le(&x).collect::<Vec<_>>())?;
                rep(VEC2F, at)
            }
            Value::Float3(x) => {
                self.write(&le(&x).collect::<Vec<_>>())?;
                rep(VEC3F, at)
            }
            Value::Float4(x) => {
                self.write(&le(&x).collect::<Vec<_>>())?;
                rep(VEC4F, at)
            }
            // An empty array is a rep with no data.
            Value::Ints([]) => rep(INT, 0) | ARRAY_BIT,
            Value::Floats([]) => rep(FLOAT, 0) | ARRAY_BIT,
            Value::Float2s([]) => rep(VEC2F, 0) | ARRAY_BIT,
            Value::Float3s([]) => rep(VEC3F, 0) | ARRAY_BIT,
            Value::Quaths([]) => rep(QUATH, 0) | ARRAY_BIT,
            Value::Ints(v) if v.len() < MIN_COMPRESSED => {
                self.plain_array(INT, v.iter().map(|x| x.to_le_bytes()))?
            }
            Value::Ints(v) => {
                // Not aligned: compressed data is read, not mapped.
                self.u64(v.len() as u64)?;
                let packed = compress(&encode_ints(v));
                self.u64(packed.len() as u64)?;
                self.write(&packed)?;
                rep(INT, at) | ARRAY_BIT | COMPRESSED_BIT
            }
            Value::Floats(v) => self.plain_array(FLOAT, v.iter().map(|x| x.to_le_bytes()))?,
            Value::Float2s(v) => self.plain_array(
                VEC2F,
                v.iter().map(|p| {
                    let mut b = [0; 8];
                    b.iter_mut().zip(le(p)).for_each(|(o, x)| *o = x);
                    b
                }),
            )?,
            Value::Float3s(v) => self.plain_array(
                VEC3F,
                v.iter().map(|p| {
                    let mut b = [0; 12];
                    b.iter_mut().zip(le(p)).for_each(|(o, x)| *o = x);
                    b
                }),
            )?,
            // The text's (real, i, j, k) stored as GfQuath lays it out: i, j, k, real.
            Value::Quaths(v) => self.plain_array(
                QUATH,
                v.iter().map(|&[w, x, y, z]| {
                    let mut b = [0; 8];
                    for (k, c) in [x, y, z, w].into_iter().enumerate() {
                        b[2 * k..2 * k + 2].copy_from_slice(&half_bits(c).to_le_bytes());
                    }
                    b
                }),
            )?,
        })
    }

    /// A dictionary: its size, then each key (a string index) and value (the offset past
    /// the value's data to its rep, the data, the rep).
    fn dictionary(&mut self, entries: &[(&str, Value)]) -> std::io::Result<u64> {
        let at = self.pos;
        self.u64(entries.len() as u64)?;
        for (key, v) in entries {
            let k = self.string(key);
            self.write(&k.to_le_bytes())?;
            // The offset to the rep is 8 plus the data's size: custom data holds scalars,
            // inlined or 8 bytes, so the data is known before it is written.
            let data: Vec<u8> = match *v {
                Value::Int64(x) => x.to_le_bytes().to_vec(),
                Value::Double(x) => x.to_le_bytes().to_vec(),
                _ => Vec::new(),
            };
            let data_at = self.pos + 8;
            let r = match *v {
                Value::Int64(_) => rep(INT64, data_at),
                Value::Double(_) => rep(DOUBLE, data_at),
                Value::Bool(_)
                | Value::Int(_)
                | Value::Float(_)
                | Value::Token(_)
                | Value::String(_)
                | Value::Asset(_) => self.value(v)?,
                _ => {
                    return Err(std::io::Error::other(
                        "custom layer data holds only scalars",
                    ));
                }
            };
            self.u64(8 + data.len() as u64)?;
            self.write(&data)?;
            self.u64(r)?;
        }
        Ok(rep(DICTIONARY, at))
    }

    /// A list op of 4-byte items: its header byte, then the one list it has.
    fn list_op(&mut self, ty: u64, header: u8, items: &[u32]) -> std::io::Result<u64> {
        let at = self.pos;
        self.write(&[header])?;
        self.indices(items)?;
        Ok(rep(ty, at))
    }

    /// The path of a property of the prim open now, which lists it.
    fn property_path(&mut self, name: &str) -> u32 {
        let prim = self
            .open
            .last()
            .map_or("/".to_owned(), |o| o.path_text.clone());
        let path = self.path(&format!("{prim}.{name}"));
        let token = self.token(name);
        if let Some(o) = self.open.last_mut() {
            o.properties.push(token);
        }
        path
    }

    /// A compressed integer list: its compressed size, then the compressed codes.
    fn compressed_ints(&mut self, ints: &[i32]) -> std::io::Result<()> {
        let packed = compress(&encode_ints(ints));
        self.u64(packed.len() as u64)?;
        self.write(&packed)
    }

    /// The paths section's three lists, in a depth-first walk: each path's index, its
    /// element's token (negated for a property), and where its next sibling is (-2 none
    /// and no children, -1 children only, 0 the next entry, else that many entries on).
    fn path_lists(&self) -> (Vec<i32>, Vec<i32>, Vec<i32>) {
        let n = self.paths.len();
        let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut roots = Vec::new();
        for (k, p) in self.paths.iter().enumerate() {
            match p.parent {
                Some(parent) => children[parent as usize].push(k as u32),
                None => roots.push(k as u32),
            }
        }
        let (mut index, mut token, mut jump) = (Vec::new(), Vec::new(), Vec::new());
        // Explicit stack of sibling lists, so that deep hierarchies do not recurse; with
        // each, the entry of the last one visited, whose jump its next sibling sets.
        let mut stack: Vec<(std::slice::Iter<u32>, Option<usize>)> = vec![(roots.iter(), None)];
        while let Some((siblings, pending)) = stack.last_mut() {
            let Some(&k) = siblings.next() else {
                stack.pop();
                continue;
            };
            let here = index.len();
            if let Some(prev) = pending.replace(here) {
                jump[prev] = if jump[prev] == -1 {
                    (here - prev) as i32
                } else {
                    0
                };
            }
            let p = &self.paths[k as usize];
            index.push(k as i32);
            token.push(if p.property {
                -(p.token as i32)
            } else {
                p.token as i32
            });
            let kids = &children[k as usize];
            jump.push(if kids.is_empty() { -2 } else { -1 });
            if !kids.is_empty() {
                stack.push((kids.iter(), None));
            }
        }
        (index, token, jump)
    }

    fn section(
        &mut self,
        toc: &mut Vec<(&'static str, u64, u64)>,
        name: &'static str,
        body: impl FnOnce(&mut Self) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let start = self.pos;
        body(self)?;
        toc.push((name, start, self.pos - start));
        Ok(())
    }

    fn structure(&mut self) -> std::io::Result<u64> {
        let mut toc = Vec::new();
        self.section(&mut toc, "TOKENS", |c| {
            let mut text = Vec::new();
            for t in &c.tokens {
                text.extend_from_slice(t.as_bytes());
                text.push(0);
            }
            let packed = compress(&text);
            c.u64(c.tokens.len() as u64)?;
            c.u64(text.len() as u64)?;
            c.u64(packed.len() as u64)?;
            c.write(&packed)
        })?;
        self.section(&mut toc, "STRINGS", |c| {
            let strings = std::mem::take(&mut c.strings);
            c.indices(&strings)
        })?;
        self.section(&mut toc, "FIELDS", |c| {
            let fields = std::mem::take(&mut c.fields);
            c.u64(fields.len() as u64)?;
            let tokens: Vec<i32> = fields.iter().map(|f| f.0 as i32).collect();
            c.compressed_ints(&tokens)?;
            let reps: Vec<u8> = fields.iter().flat_map(|f| f.1.to_le_bytes()).collect();
            let packed = compress(&reps);
            c.u64(packed.len() as u64)?;
            c.write(&packed)
        })?;
        self.section(&mut toc, "FIELDSETS", |c| {
            let sets: Vec<i32> = c.field_sets.iter().map(|&x| x as i32).collect();
            c.u64(sets.len() as u64)?;
            c.compressed_ints(&sets)
        })?;
        self.section(&mut toc, "PATHS", |c| {
            let (index, token, jump) = c.path_lists();
            c.u64(c.paths.len() as u64)?;
            c.u64(index.len() as u64)?;
            c.compressed_ints(&index)?;
            c.compressed_ints(&token)?;
            c.compressed_ints(&jump)
        })?;
        self.section(&mut toc, "SPECS", |c| {
            let specs = std::mem::take(&mut c.specs);
            c.u64(specs.len() as u64)?;
            for part in [0, 1, 2] {
                let v: Vec<i32> = specs.iter().map(|s| [s.0, s.1, s.2][part] as i32).collect();
                c.compressed_ints(&v)?;
            }
            Ok(())
        })?;
        let at = self.pos;
        self.u64(toc.len() as u64)?;
        for (name, start, size) in toc {
            let mut n = [0u8; 16];
            n[..name.len()].copy_from_slice(name.as_bytes());
            self.write(&n)?;
            self.u64(start)?;
            self.u64(size)?;
        }
        Ok(at)
    }

    /// The writer, once finished.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write + Seek> Layer for Crate<W> {
    fn start(&mut self, info: &LayerInfo) -> std::io::Result<()> {
        // Room for the bootstrap, written at the end.
        self.write(&[0; BOOTSTRAP_SIZE as usize])?;
        let root = self.path("/");
        let custom = self.dictionary(&info.custom)?;
        let default_prim = self.value(&Value::Token(info.default_prim))?;
        let meters = self.value(&Value::Double(info.meters_per_unit))?;
        let up = self.value(&Value::Token(info.up_axis))?;
        let fields = vec![
            self.field("customLayerData", custom),
            self.field("defaultPrim", default_prim),
            self.field("metersPerUnit", meters),
            self.field("upAxis", up),
        ];
        self.open.push(Open {
            path: root,
            path_text: String::new(),
            fields,
            children: Vec::new(),
            properties: Vec::new(),
            root: true,
        });
        Ok(())
    }

    fn begin_prim(
        &mut self,
        type_name: &str,
        name: &str,
        meta: &[PrimMeta],
    ) -> std::io::Result<()> {
        let parent = self
            .open
            .last()
            .map_or(String::new(), |o| o.path_text.clone());
        let text = format!("{parent}/{name}");
        let path = self.path(&text);
        let token = self.token(name);
        if let Some(o) = self.open.last_mut() {
            o.children.push(token);
        }
        let type_token = self.token(type_name);
        let mut fields = vec![
            self.field("specifier", inlined(SPECIFIER, 0)),
            self.field("typeName", inlined(TOKEN, type_token)),
        ];
        for m in meta {
            match m {
                PrimMeta::ApiSchemas(s) => {
                    let tokens: Vec<u32> = s.iter().map(|t| self.token(t)).collect();
                    // Header bit 5: the list op has prepended items.
                    let r = self.list_op(TOKEN_LIST_OP, 1 << 5, &tokens)?;
                    fields.push(self.field("apiSchemas", r));
                }
                PrimMeta::Kind(k) => {
                    let t = self.token(k);
                    fields.push(self.field("kind", inlined(TOKEN, t)));
                }
            }
        }
        self.open.push(Open {
            path,
            path_text: text,
            fields,
            children: Vec::new(),
            properties: Vec::new(),
            root: false,
        });
        Ok(())
    }

    fn end_prim(&mut self) -> std::io::Result<()> {
        let Some(mut o) = self.open.pop() else {
            return Err(std::io::Error::other("a prim ended that was not begun"));
        };
        if !o.children.is_empty() {
            let r = self.token_vector(&o.children)?;
            o.fields.push(self.field("primChildren", r));
        }
        if !o.properties.is_empty() {
            let r = self.token_vector(&o.properties)?;
            o.fields.push(self.field("properties", r));
        }
        let ty = if o.root { SPEC_PSEUDO_ROOT } else { SPEC_PRIM };
        self.spec(o.path, o.fields, ty);
        Ok(())
    }

    fn attribute(&mut self, a: &Attribute) -> std::io::Result<()> {
        let path = self.property_path(a.name);
        let type_token = self.token(a.type_name);
        let mut fields = vec![
            self.field("custom", inlined(BOOL, 0)),
            self.field("typeName", inlined(TOKEN, type_token)),
            self.field("variability", inlined(VARIABILITY, a.uniform as u32)),
        ];
        if let Some(v) = &a.value {
            let r = self.value(v)?;
            fields.push(self.field("default", r));
        }
        if let Some(target) = a.connection {
            let t = self.path(target);
            // Header bits 0 and 1: explicit, with explicit items.
            let r = self.list_op(PATH_LIST_OP, 0b11, &[t])?;
            fields.push(self.field("connectionPaths", r));
        }
        for (key, v) in a.meta {
            let t = self.token(v);
            fields.push(self.field(key, inlined(TOKEN, t)));
        }
        self.spec(path, fields, SPEC_ATTRIBUTE);
        Ok(())
    }

    fn relationship(&mut self, name: &str, targets: &[&str], _list: bool) -> std::io::Result<()> {
        let path = self.property_path(name);
        let targets: Vec<u32> = targets.iter().map(|t| self.path(t)).collect();
        let r = self.list_op(PATH_LIST_OP, 0b11, &targets)?;
        // Relationships are uniform, as the text parser makes them.
        let fields = vec![
            self.field("variability", inlined(VARIABILITY, 1)),
            self.field("targetPaths", r),
        ];
        self.spec(path, fields, SPEC_RELATIONSHIP);
        Ok(())
    }

    fn finish(&mut self) -> std::io::Result<()> {
        while !self.open.is_empty() {
            self.end_prim()?;
        }
        let toc = self.structure()?;
        let mut boot = [0u8; BOOTSTRAP_SIZE as usize];
        boot[..8].copy_from_slice(b"PXR-USDC");
        boot[8..11].copy_from_slice(&VERSION);
        boot[16..24].copy_from_slice(&toc.to_le_bytes());
        self.out.seek(SeekFrom::Start(0))?;
        self.out.write_all(&boot)?;
        self.out.seek(SeekFrom::End(0))?;
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::usd::layer::Attribute;
    use std::io::Cursor;

    fn u64_at(b: &[u8], at: usize) -> u64 {
        u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
    }

    /// The integer coding, decoded as Pixar's reader does.
    fn decode_ints(data: &[u8], n: usize) -> Vec<i32> {
        let common = i32::from_le_bytes(data[..4].try_into().unwrap());
        let mut p = 4 + (n * 2).div_ceil(8);
        let mut prev = 0i32;
        (0..n)
            .map(|k| {
                let d = match (data[4 + k / 4] >> (2 * (k % 4))) & 3 {
                    0 => common,
                    1 => {
                        p += 1;
                        data[p - 1] as i8 as i32
                    }
                    2 => {
                        p += 2;
                        i16::from_le_bytes([data[p - 2], data[p - 1]]) as i32
                    }
                    _ => {
                        p += 4;
                        i32::from_le_bytes(data[p - 4..p].try_into().unwrap())
                    }
                };
                prev = prev.wrapping_add(d);
                prev
            })
            .collect()
    }

    #[test]
    fn integers_code_as_pixar_describes() {
        // The example in Pixar's integerCoding.cpp: deltas 123, 1, 1, 100000, 0, 1, 0; the
        // common one is 1; codes 01 00 00 11 | 01 00 01; then 123, 100000, 0, 0.
        let input = [123, 124, 125, 100125, 100125, 100126, 100126];
        let e = encode_ints(&input);
        let mut want = 1i32.to_le_bytes().to_vec();
        want.extend([0b1100_0001, 0b0001_0001, 123]);
        want.extend(100000i32.to_le_bytes());
        want.extend([0, 0]);
        assert_eq!(e, want);
        let wide = [0, -5, 70000, i32::MIN, i32::MAX, 300, 300, 300, 7];
        assert_eq!(decode_ints(&encode_ints(&wide), wide.len()), wide);
        assert!(encode_ints(&[]).is_empty());
    }

    #[test]
    fn compression_is_one_lz4_block_after_a_zero() {
        let data: Vec<u8> = (0..1000u32).flat_map(|x| (x % 7).to_le_bytes()).collect();
        let c = compress(&data);
        assert_eq!(c[0], 0);
        assert!(c.len() < data.len() / 4);
        let back = lz4_flex::decompress(&c[1..], data.len()).unwrap();
        assert_eq!(back, data);
    }

    #[test]
    fn halves_round_to_nearest_even() {
        assert_eq!(half_bits(1.0), 0x3c00);
        assert_eq!(half_bits(-2.0), 0xc000);
        assert_eq!(half_bits(0.0), 0);
        assert_eq!(half_bits(-0.0), 0x8000);
        assert_eq!(half_bits(0.70710677), 0x39a8);
        assert_eq!(half_bits(65504.0), 0x7bff);
        assert_eq!(half_bits(1e6), 0x7c00);
        // 1 + 2^-11 is halfway between 1 and the next half: to the even, 1.
        assert_eq!(half_bits(1.0 + 2f32.powi(-11)), 0x3c00);
        assert_eq!(half_bits(1.0 + 3.0 * 2f32.powi(-11)), 0x3c02);
        // Subnormal halves: 2^-24 is the smallest; half of it ties to 0.
        assert_eq!(half_bits(2f32.powi(-24)), 1);
        assert_eq!(half_bits(2f32.powi(-25)), 0);
        assert_eq!(half_bits(1.5 * 2f32.powi(-24)), 2);
        assert_eq!(half_bits(2f32.powi(-14)), 0x0400);
        assert!(half_bits(f32::NAN) & 0x7c00 == 0x7c00 && half_bits(f32::NAN) & 0x3ff != 0);
    }

    /// A layer of one prim with an attribute, as bytes.
    fn tiny() -> Vec<u8> {
        let mut c = Crate::new(Cursor::new(Vec::new()));
        c.start(&LayerInfo {
            custom: vec![("seed", Value::Int64(7)), ("name", Value::String("x"))],
            default_prim: "plant",
            meters_per_unit: 1.0,
            up_axis: "Y",
        })
        .unwrap();
        c.begin_prim("Xform", "plant", &[PrimMeta::Kind("component")])
            .unwrap();
        let ints: Vec<i32> = (0..40).collect();
        c.attribute(&Attribute::new("int[]", "ids", Value::Ints(&ints)))
            .unwrap();
        c.relationship("r", &["/plant"], false).unwrap();
        c.end_prim().unwrap();
        c.finish().unwrap();
        c.into_inner().into_inner()
    }

    #[test]
    fn a_tiny_layer_has_the_bootstrap_and_six_sections() {
        let b = tiny();
        assert_eq!(&b[..8], b"PXR-USDC");
        assert_eq!(&b[8..16], &[0, 8, 0, 0, 0, 0, 0, 0]);
        let toc = u64_at(&b, 16) as usize;
        assert!(b[24..88].iter().all(|&x| x == 0));
        assert_eq!(u64_at(&b, toc), 6);
        let mut end = toc;
        for (k, name) in ["TOKENS", "STRINGS", "FIELDS", "FIELDSETS", "PATHS", "SPECS"]
            .iter()
            .enumerate()
        {
            let at = toc + 8 + 32 * k;
            let n = &b[at..at + 16];
            assert_eq!(&n[..name.len()], name.as_bytes());
            assert!(n[name.len()..].iter().all(|&x| x == 0));
            let (start, size) = (u64_at(&b, at + 16) as usize, u64_at(&b, at + 24) as usize);
            assert!(start >= 88 && start + size <= toc);
            end = start + size;
        }
        // The sections follow one another up to the table of contents.
        assert_eq!(end, toc);
        assert_eq!(b.len(), toc + 8 + 6 * 32);
        // The tokens: their number, then the text compressed.
        let tokens = u64_at(&b, toc + 8 + 16) as usize;
        let count = u64_at(&b, tokens) as usize;
        let text_len = u64_at(&b, tokens + 8) as usize;
        let packed = u64_at(&b, tokens + 16) as usize;
        let text = lz4_flex::decompress(&b[tokens + 25..tokens + 24 + packed], text_len).unwrap();
        let names: Vec<&[u8]> = text.split(|&c| c == 0).take(count).collect();
        assert_eq!(names[0], b";-)");
        for t in [
            &b"plant"[..],
            b"Xform",
            b"ids",
            b"int[]",
            b"customLayerData",
            b"",
        ] {
            assert!(names.contains(&t), "{:?}", String::from_utf8_lossy(t));
        }
    }

    #[test]
    fn paths_are_walked_depth_first_with_sibling_jumps() {
        let mut c = Crate::new(Cursor::new(Vec::new()));
        for p in ["/a/b.x", "/a/c", "/d"] {
            c.path(p);
        }
        // Paths: / (0), /a (1), /a/b (2), /a/b.x (3), /a/c (4), /d (5). /a and /a/b have
        // children and a sibling 4 and 2 entries on; / has children only; the rest none.
        let (index, token, jump) = c.path_lists();
        assert_eq!(index, [0, 1, 2, 3, 4, 5]);
        assert_eq!(jump, [-1, 4, 2, -2, -2, -2]);
        assert!(token[3] < 0 && token[2] > 0);
    }
}
