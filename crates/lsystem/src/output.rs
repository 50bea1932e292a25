//! cpfg's text string format (`cpfg -g -str`, cpfg-derivation notes §9): modules written
//! one after another, parameters with C's `%g` of the 32-bit value, and a line break before
//! a module once 70 characters were counted on the line (commas are not counted, so lines
//! run longer).

use crate::string::ModuleString;
use std::io::{self, Write};

/// Writes `s` in cpfg's text format, ending with a newline.
pub fn write_text(s: &ModuleString, out: &mut dyn Write) -> io::Result<()> {
    write_bytes(s.bytes(), out)
}

/// Writes a string given as its bytes (see [`crate::string`]) in cpfg's text format.
pub fn write_bytes(bytes: &[u8], out: &mut dyn Write) -> io::Result<()> {
    let mut count = 0usize;
    let mut buf = Vec::with_capacity(64 * 1024);
    let mut at = 0;
    while at < bytes.len() {
        let m = crate::string::module_at(bytes, at);
        at += crate::string::module_len(bytes, at);
        if count >= 70 {
            buf.push(b'\n');
            count = 0;
        }
        buf.push(m.symbol);
        count += 1;
        if m.param_count() > 0 {
            buf.push(b'(');
            count += 1;
            for (i, p) in m.params().enumerate() {
                if i > 0 {
                    buf.push(b',');
                }
                let before = buf.len();
                write_param(p, &mut buf);
                count += buf.len() - before;
            }
            buf.push(b')');
            count += 1;
        }
        if buf.len() >= 60 * 1024 {
            out.write_all(&buf)?;
            buf.clear();
        }
    }
    buf.push(b'\n');
    out.write_all(&buf)
}

/// `%g` of one parameter; integers, the common case, skip the general formatter.
fn write_param(p: f32, out: &mut Vec<u8>) {
    // cpfg prints a string parameter as the index of its literal.
    let p = crate::string::param_string(p).map_or(p, |i| i as f32);
    if p == p.trunc() && p.abs() < 1e6 && !(p == 0.0 && p.is_sign_negative()) {
        let mut v = p as i64;
        if v < 0 {
            out.push(b'-');
            v = -v;
        }
        let mut digits = [0u8; 8];
        let mut n = 0;
        loop {
            digits[n] = b'0' + (v % 10) as u8;
            n += 1;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        out.extend(digits[..n].iter().rev());
        return;
    }
    crate::cfmt::write_g6(p, out);
}

pub fn to_text(s: &ModuleString) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_text(s, &mut out);
    String::from_utf8_lossy(&out).into_owned()
}
