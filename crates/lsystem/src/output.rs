//! cpfg's text string format (`cpfg -g -str`, cpfg-derivation notes §9): modules written
//! one after another, parameters with C's `%g` of the 32-bit value, and a line break before
//! a module once 70 characters were counted on the line (commas are not counted, so lines
//! run longer).

use crate::cfmt::format_g;
use crate::string::ModuleString;
use std::io::{self, Write};

/// Writes `s` in cpfg's text format, ending with a newline.
pub fn write_text(s: &ModuleString, out: &mut dyn Write) -> io::Result<()> {
    let mut count = 0usize;
    let mut buf = Vec::with_capacity(64 * 1024);
    for m in s.iter() {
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
                let text = format_param(p);
                count += text.len();
                buf.extend_from_slice(text.as_bytes());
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
fn format_param(p: f32) -> String {
    if p == p.trunc() && p.abs() < 1e6 && !(p == 0.0 && p.is_sign_negative()) {
        return format!("{}", p as i64);
    }
    format_g(p as f64, 6)
}

pub fn to_text(s: &ModuleString) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_text(s, &mut out);
    String::from_utf8_lossy(&out).into_owned()
}
