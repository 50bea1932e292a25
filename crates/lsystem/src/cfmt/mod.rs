//! C's `printf` number conversions (`%g`, `%f`, `%e`, `%d`), as glibc prints them. cpfg writes
//! module parameters with `%g`, and `printf` in L-systems passes its format to C, so matching
//! glibc digit for digit is what makes strings and messages identical.

mod float32;

pub use float32::write_g6;

/// `%.{precision}g` of `x` (precision 6 is `%g`).
pub fn format_g(x: f64, precision: usize) -> String {
    let mut out = Vec::with_capacity(16);
    write_g(x, precision, &mut out);
    // `write_g` writes ASCII only.
    String::from_utf8(out).unwrap_or_default()
}

/// Appends `%.{precision}g` of `x` to `out`. One exact conversion to `%e` digits gives the
/// significant digits; the fixed form is assembled from them (both forms of `%g` round to
/// the same digits), so the hot path (writing strings) allocates nothing.
pub fn write_g(x: f64, precision: usize, out: &mut Vec<u8>) {
    if let Some(s) = non_finite(x) {
        out.extend_from_slice(s.as_bytes());
        return;
    }
    let p = precision.max(1);
    let mut buf = StackBuf::default();
    if p > 40 || std::fmt::Write::write_fmt(&mut buf, format_args!("{:.*e}", p - 1, x)).is_err() {
        out.extend_from_slice(slow_g(x, p).as_bytes());
        return;
    }
    let text = &buf.bytes[..buf.len];
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let e = text.iter().position(|&c| c == b'e').unwrap_or(text.len());
    let digits: Vec<u8> = text[..e]
        .iter()
        .copied()
        .filter(|c| c.is_ascii_digit())
        .collect();
    let exp: i32 = std::str::from_utf8(&text[(e + 1).min(text.len())..])
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    if negative {
        out.push(b'-');
    }
    lay_out(&digits, exp, p, out);
}

/// `%g`'s layout of the significant digits `digits` (ASCII, as many as the precision `p`)
/// of a number with decimal exponent `exp`: the exponent form where exp < −4 or exp ≥ p,
/// else the fixed form; trailing zeros dropped.
fn lay_out(digits: &[u8], exp: i32, p: usize, out: &mut Vec<u8>) {
    let significant = digits.iter().rposition(|&d| d != b'0').map_or(1, |i| i + 1);
    if exp < -4 || exp >= p as i32 {
        out.push(digits[0]);
        if significant > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..significant]);
        }
        // `e+05`: a sign and at least two digits.
        out.push(b'e');
        out.push(if exp < 0 { b'-' } else { b'+' });
        let a = exp.unsigned_abs();
        if a >= 100 {
            out.extend_from_slice(a.to_string().as_bytes());
        } else {
            out.push(b'0' + (a / 10) as u8);
            out.push(b'0' + (a % 10) as u8);
        }
    } else if exp >= 0 {
        let int_len = exp as usize + 1;
        out.extend_from_slice(&digits[..int_len]);
        if significant > int_len {
            out.push(b'.');
            out.extend_from_slice(&digits[int_len..significant]);
        }
    } else {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-exp - 1) as usize));
        out.extend_from_slice(&digits[..significant]);
    }
}

struct StackBuf {
    bytes: [u8; 64],
    len: usize,
}

impl Default for StackBuf {
    fn default() -> Self {
        StackBuf {
            bytes: [0; 64],
            len: 0,
        }
    }
}

impl std::fmt::Write for StackBuf {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// `%.{p-1}e` of `x` as Rust writes it, and its decimal exponent: what decides between
/// the fixed and the exponent form of `%g`.
fn scientific(x: f64, p: usize) -> (String, i32) {
    let sci = format!("{:.*e}", p - 1, x);
    let exp = sci
        .rsplit_once('e')
        .and_then(|(_, e)| e.parse().ok())
        .unwrap_or(0);
    (sci, exp)
}

/// `%g` through two conversions (large precisions).
fn slow_g(x: f64, p: usize) -> String {
    let (sci, exp) = scientific(x, p);
    if exp < -4 || exp >= p as i32 {
        let (mantissa, _) = sci.split_once('e').unwrap_or((&sci, ""));
        format!("{}{}", strip_zeros(mantissa), exp_suffix(exp))
    } else {
        let fixed = format!("{:.*}", (p as i32 - 1 - exp).max(0) as usize, x);
        strip_zeros(&fixed).to_string()
    }
}

/// `%.{precision}f`.
pub fn format_f(x: f64, precision: usize) -> String {
    non_finite(x).unwrap_or_else(|| format!("{:.*}", precision, x))
}

/// `%.{precision}e`.
pub fn format_e(x: f64, precision: usize) -> String {
    if let Some(s) = non_finite(x) {
        return s;
    }
    let sci = format!("{:.*e}", precision, x);
    match sci.split_once('e') {
        Some((m, e)) => format!("{m}{}", exp_suffix(e.parse().unwrap_or(0))),
        None => sci,
    }
}

fn non_finite(x: f64) -> Option<String> {
    if x.is_nan() {
        Some(if x.is_sign_negative() { "-nan" } else { "nan" }.into())
    } else if x.is_infinite() {
        Some(if x < 0.0 { "-inf" } else { "inf" }.into())
    } else {
        None
    }
}

fn exp_suffix(exp: i32) -> String {
    let sign = if exp < 0 { '-' } else { '+' };
    format!("e{sign}{:02}", exp.abs())
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// One conversion of a printf format: the flags, width and precision as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Spec {
    pub flags: String,
    pub width: Option<usize>,
    pub precision: Option<usize>,
    pub conversion: char,
}

/// A piece of a printf format string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    Text(String),
    Conv(Spec),
}

/// Splits a printf format into text and conversions. `%%` becomes text.
pub fn parse_format(fmt: &str) -> Vec<Piece> {
    let mut out = Vec::new();
    let mut text = String::new();
    let mut chars = fmt.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            text.push(c);
            continue;
        }
        if chars.peek() == Some(&'%') {
            chars.next();
            text.push('%');
            continue;
        }
        let mut flags = String::new();
        while let Some(&f) = chars.peek().filter(|f| "-+ #0".contains(**f)) {
            flags.push(f);
            chars.next();
        }
        let width = read_number(&mut chars);
        let precision = if chars.peek() == Some(&'.') {
            chars.next();
            Some(read_number(&mut chars).unwrap_or(0))
        } else {
            None
        };
        // Length modifiers (l, h, L) do not change anything for us.
        while chars.peek().is_some_and(|c| "hlLqjzt".contains(*c)) {
            chars.next();
        }
        let Some(conversion) = chars.next() else {
            text.push('%');
            break;
        };
        if !text.is_empty() {
            out.push(Piece::Text(std::mem::take(&mut text)));
        }
        out.push(Piece::Conv(Spec {
            flags,
            width,
            precision,
            conversion,
        }));
    }
    if !text.is_empty() {
        out.push(Piece::Text(text));
    }
    out
}

fn read_number(chars: &mut std::iter::Peekable<std::str::Chars>) -> Option<usize> {
    let mut n: Option<usize> = None;
    while let Some(d) = chars.peek().and_then(|c| c.to_digit(10)) {
        n = Some(n.unwrap_or(0).saturating_mul(10).saturating_add(d as usize));
        chars.next();
    }
    n
}

/// Formats one numeric value with a conversion, padding to the width. Integer conversions
/// truncate toward zero, as C does when cpfg converts a float argument for them.
pub fn format_number(spec: &Spec, x: f64) -> String {
    let p = spec.precision;
    let alt = spec.flags.contains('#');
    let mut body = match spec.conversion {
        'g' | 'G' => {
            let s = if alt {
                format_g_alt(x, p.unwrap_or(6))
            } else {
                format_g(x, p.unwrap_or(6))
            };
            if spec.conversion == 'G' {
                s.to_uppercase()
            } else {
                s
            }
        }
        'f' | 'F' => format_f(x, p.unwrap_or(6)),
        'e' | 'E' => {
            let s = format_e(x, p.unwrap_or(6));
            if spec.conversion == 'E' {
                s.to_uppercase()
            } else {
                s
            }
        }
        'd' | 'i' | 'u' | 'c' => {
            let v = if x.is_finite() { x.trunc() } else { 0.0 };
            let s = format!("{}", v.clamp(i64::MIN as f64, i64::MAX as f64) as i64);
            match p {
                Some(p) if s.trim_start_matches('-').len() < p => {
                    let (neg, digits) = s
                        .strip_prefix('-')
                        .map_or((false, s.as_str()), |d| (true, d));
                    format!("{}{:0>p$}", if neg { "-" } else { "" }, digits)
                }
                _ => s,
            }
        }
        'x' => format!("{:x}", x as i64),
        'X' => format!("{:X}", x as i64),
        'o' => format!("{:o}", x as i64),
        _ => format_g(x, 6),
    };
    if !body.starts_with('-') && x.is_finite() || x.is_nan() && !body.starts_with('-') {
        if spec.flags.contains('+') {
            body.insert(0, '+');
        } else if spec.flags.contains(' ') {
            body.insert(0, ' ');
        }
    }
    pad(spec, body)
}

/// `%#g`: keeps trailing zeros.
fn format_g_alt(x: f64, precision: usize) -> String {
    let p = precision.max(1);
    let (_, exp) = scientific(x, p);
    if exp < -4 || exp >= p as i32 {
        format_e(x, p - 1)
    } else {
        format_f(x, (p as i32 - 1 - exp).max(0) as usize)
    }
}

/// Pads a converted value (or a string for `%s`) to the width of `spec`.
pub fn pad(spec: &Spec, body: String) -> String {
    let Some(w) = spec.width else {
        return body;
    };
    let len = body.chars().count();
    if len >= w {
        return body;
    }
    let fill = w - len;
    if spec.flags.contains('-') {
        format!("{body}{}", " ".repeat(fill))
    } else if spec.flags.contains('0') && spec.conversion != 's' {
        let sign_len = usize::from(body.starts_with(['-', '+', ' ']));
        format!(
            "{}{}{}",
            &body[..sign_len],
            "0".repeat(fill),
            &body[sign_len..]
        )
    } else {
        format!("{}{body}", " ".repeat(fill))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_matches_c() {
        let cases: &[(f64, &str)] = &[
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (53.1232_f32 as f64, "53.1232"),
            (8.01596e-05_f32 as f64, "8.01596e-05"),
            (100000.0, "100000"),
            (1000000.0, "1e+06"),
            (123456789.0, "1.23457e+08"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (2.5, "2.5"),
            (0.1_f32 as f64, "0.1"),
            (1.0 / 3.0, "0.333333"),
            (999999.5, "1e+06"),
            (f64::NAN, "nan"),
            (f64::INFINITY, "inf"),
        ];
        for &(x, want) in cases {
            assert_eq!(format_g(x, 6), want, "{x}");
        }
    }

    #[test]
    fn printf_conversions() {
        let pieces = parse_format("a=%d b=%5.2f%% c=%-4gX %e");
        let nums = [3.7, 2.0, 0.5, 12345.678];
        let mut out = String::new();
        let mut k = 0;
        for p in pieces {
            match p {
                Piece::Text(t) => out.push_str(&t),
                Piece::Conv(s) => {
                    out.push_str(&format_number(&s, nums[k]));
                    k += 1;
                }
            }
        }
        assert_eq!(out, "a=3 b= 2.00% c=0.5 X 1.234568e+04");
    }
}
