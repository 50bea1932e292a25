//! `printf`, `fprintf`, `fscanf`, `fopen`, `fclose`, `fflush` (cpfg manual §5.4), with cpfg's
//! behaviour: formats are applied piece by piece with one double each, file indices are
//! handed out from 24 down, and `fscanf` stores doubles. Files are restricted to the model's
//! folder: a path that leaves it (absolute, or with `..`) does not open.

use super::{Ctx, Machine, ScanTarget};
use crate::cfmt::{Piece, format_number, pad, parse_format};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Component, Path, PathBuf};

const MAX_FILES: usize = 25;

enum Handle {
    Read(BufReader<std::fs::File>),
    Write(std::io::BufWriter<std::fs::File>),
}

/// Open files and where printed text goes.
pub struct Io {
    /// The model's folder; `None` forbids files.
    pub root: Option<PathBuf>,
    files: Vec<Option<Handle>>,
    free: Vec<usize>,
    /// Text of `printf`; `None` writes to stderr.
    pub captured: Option<String>,
}

impl Default for Io {
    fn default() -> Self {
        Io {
            root: None,
            files: (0..MAX_FILES).map(|_| None).collect(),
            free: (0..MAX_FILES).collect(),
            captured: None,
        }
    }
}

impl Io {
    pub fn print(&mut self, text: &str) {
        match &mut self.captured {
            Some(buf) => buf.push_str(text),
            None => {
                let _ = std::io::stderr().write_all(text.as_bytes());
            }
        }
    }

    fn resolve(&self, name: &str) -> Result<PathBuf, String> {
        let Some(root) = &self.root else {
            return Err("file access is not enabled for this derivation".into());
        };
        let p = Path::new(name);
        let escapes = p
            .components()
            .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
        if escapes {
            return Err(format!(
                "`{name}` is outside the model's folder; L-systems may only open files in it"
            ));
        }
        Ok(root.join(p))
    }

    /// `fopen(name, mode)`: a file index, or -1.
    pub fn open(
        &mut self,
        name: &str,
        mode: &str,
        here: u32,
        warnings: &mut BTreeMap<u32, (String, u64)>,
    ) -> f64 {
        let mut fail = |msg: String| {
            warnings
                .entry(here)
                .and_modify(|e| e.1 += 1)
                .or_insert((msg, 1));
            -1.0
        };
        let path = match self.resolve(name) {
            Ok(p) => p,
            Err(e) => return fail(format!("cannot fopen: {e}")),
        };
        let Some(&index) = self.free.last() else {
            return fail(format!(
                "cannot fopen `{name}`: {MAX_FILES} files are open already"
            ));
        };
        let handle = if mode.starts_with('r') {
            std::fs::File::open(&path).map(|f| Handle::Read(BufReader::new(f)))
        } else if mode.starts_with('a') {
            std::fs::OpenOptions::new()
                .append(true)
                .create(true)
                .open(&path)
                .map(|f| Handle::Write(std::io::BufWriter::new(f)))
        } else {
            std::fs::File::create(&path).map(|f| Handle::Write(std::io::BufWriter::new(f)))
        };
        match handle {
            Ok(h) => {
                self.free.pop();
                self.files[index] = Some(h);
                index as f64
            }
            Err(e) => fail(format!("cannot fopen `{}`: {e}", path.display())),
        }
    }

    fn handle(&mut self, f: f64) -> Option<&mut Handle> {
        let i = super::c_int(f);
        if (0..MAX_FILES as i32).contains(&i) {
            self.files[i as usize].as_mut()
        } else {
            None
        }
    }

    pub fn close(&mut self, f: f64) -> f64 {
        let i = super::c_int(f);
        if (0..MAX_FILES as i32).contains(&i) && self.files[i as usize].is_some() {
            if let Some(Handle::Write(w)) = &mut self.files[i as usize] {
                let _ = w.flush();
            }
            self.files[i as usize] = None;
            self.free.push(i as usize);
            0.0
        } else {
            f
        }
    }

    pub fn flush(&mut self, f: f64) -> f64 {
        if let Some(Handle::Write(w)) = self.handle(f) {
            let _ = w.flush();
        }
        super::c_int(f) as f64
    }

    pub fn fprint(
        &mut self,
        f: f64,
        text: &str,
        here: u32,
        warnings: &mut BTreeMap<u32, (String, u64)>,
    ) {
        match self.handle(f) {
            Some(Handle::Write(w)) => {
                let _ = w.write_all(text.as_bytes());
            }
            _ => {
                warnings
                    .entry(here)
                    .and_modify(|e| e.1 += 1)
                    .or_insert((format!("fprintf to {f}: not a file opened for writing"), 1));
            }
        }
    }

    fn reader(&mut self, f: f64) -> Option<&mut BufReader<std::fs::File>> {
        match self.handle(f) {
            Some(Handle::Read(r)) => Some(r),
            _ => None,
        }
    }

    /// Closes all files (end of a derivation), flushing writes.
    pub fn close_all(&mut self) {
        for i in 0..MAX_FILES {
            if self.files[i].is_some() {
                self.close(i as f64);
            }
        }
    }
}

impl Drop for Io {
    fn drop(&mut self) {
        self.close_all();
    }
}

/// Formats `args` with `format` as cpfg does: one conversion and one double per piece.
pub fn printf(format: &str, args: &[f64], m: &mut Machine, here: u32) -> String {
    let mut out = String::new();
    let mut next = args.iter();
    let mut missing = false;
    for piece in parse_format(format) {
        match piece {
            Piece::Text(t) => out.push_str(&t),
            Piece::Conv(spec) => {
                let v = next.next().copied().unwrap_or_else(|| {
                    missing = true;
                    0.0
                });
                if spec.conversion == 's' {
                    out.push_str(&pad(&spec, String::new()));
                } else {
                    out.push_str(&format_number(&spec, v));
                }
            }
        }
    }
    if missing {
        m.warn(here, || {
            format!(
                "printf(\"{}\"): not enough values for the format (0 used)",
                format.escape_default()
            )
        });
    } else if next.next().is_some() {
        m.warn(here, || {
            format!(
                "printf(\"{}\"): more values than the format prints",
                format.escape_default()
            )
        });
    }
    out
}

/// `fscanf(file, fmt, &a, &b[i], …)`: the subscripts of array targets and the file are on
/// the stack; the values read are stored as doubles; the expression's value is the file
/// index (cpfg's quirk).
pub fn fscanf(
    ctx: &mut Ctx,
    m: &mut Machine,
    stack: &mut Vec<f64>,
    format: u32,
    targets: u32,
    here: u32,
) {
    let targets = &ctx.code.scan_targets[targets as usize];
    // Subscripts were pushed in order, so resolve the last target first.
    let mut dests: Vec<ScanTarget> = Vec::with_capacity(targets.len());
    for t in targets.iter().rev() {
        dests.push(match *t {
            ScanTarget::Array(a) => {
                ScanTarget::Var(super::array_slot(ctx, m, a, stack, here) as u32)
            }
            other => other,
        });
    }
    dests.reverse();
    let file = stack.pop().unwrap_or(-1.0);
    let fmt = ctx.code.strings[format as usize].clone();
    let values = match m.io.reader(file) {
        Some(r) => scan(r, &fmt),
        None => {
            m.warn(here, || {
                format!("fscanf from {file}: not a file opened for reading")
            });
            Vec::new()
        }
    };
    for (dest, v) in dests.into_iter().zip(values) {
        match dest {
            ScanTarget::Global(g) => m.globals[g as usize & 1] = v,
            ScanTarget::Var(s) => {
                if let Some(x) = ctx.vars.get_mut(s as usize) {
                    *x = v;
                }
            }
            ScanTarget::Array(_) => {}
        }
    }
    stack.push(file);
}

/// A small `scanf`: whitespace in the format skips whitespace, `%lf`-like conversions read a
/// number, `%*…` reads and drops one, other characters must match.
fn scan(r: &mut BufReader<std::fs::File>, fmt: &str) -> Vec<f64> {
    let mut values = Vec::new();
    let mut chars = fmt.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_whitespace() {
            skip_ws(r);
        } else if c == '%' {
            let mut suppress = false;
            let mut conv = ' ';
            for d in chars.by_ref() {
                if d == '*' {
                    suppress = true;
                } else if d.is_ascii_alphabetic() && !matches!(d, 'l' | 'h' | 'L') {
                    conv = d;
                    break;
                }
            }
            if conv == '%' {
                if next_byte(r) != Some(b'%') {
                    return values;
                }
                continue;
            }
            skip_ws(r);
            match read_number(r) {
                Some(v) if !suppress => values.push(v),
                Some(_) => {}
                None => return values,
            }
        } else {
            let mut buf = [0u8; 4];
            let want = c.encode_utf8(&mut buf).as_bytes().to_vec();
            for b in want {
                if peek_byte(r) != Some(b) {
                    return values;
                }
                r.consume(1);
            }
        }
    }
    values
}

fn peek_byte(r: &mut BufReader<std::fs::File>) -> Option<u8> {
    r.fill_buf().ok()?.first().copied()
}

fn next_byte(r: &mut BufReader<std::fs::File>) -> Option<u8> {
    let mut b = [0u8];
    r.read_exact(&mut b).ok().map(|_| b[0])
}

fn skip_ws(r: &mut BufReader<std::fs::File>) {
    while peek_byte(r).is_some_and(|b| b.is_ascii_whitespace()) {
        r.consume(1);
    }
}

fn read_number(r: &mut BufReader<std::fs::File>) -> Option<f64> {
    let mut s = String::new();
    while let Some(b) = peek_byte(r) {
        let c = b as char;
        let ok = c.is_ascii_digit()
            || c == '.'
            || ((c == '-' || c == '+') && (s.is_empty() || s.ends_with(['e', 'E'])))
            || ((c == 'e' || c == 'E') && !s.is_empty() && !s.contains(['e', 'E']));
        if !ok {
            break;
        }
        s.push(c);
        r.consume(1);
    }
    s.parse().ok()
}
