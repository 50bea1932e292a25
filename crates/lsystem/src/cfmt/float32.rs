//! `%g` of a 32-bit float, exactly as glibc prints it, without a general float formatter:
//! cpfg writes every module parameter so (a float widened to double, `%g`), and on
//! parametric strings that formatting is most of the time of `sprig derive`.
//!
//! A float is m·2^q with m < 2^24. Its six significant digits are the integer nearest
//! x·10^k (k = 5 − E, E its decimal exponent), ties to even, as glibc rounds the exact
//! binary value. x·10^k is a fraction num/den of two `u128`s: 10^k = 5^k·2^k, the
//! power of two goes to whichever side keeps both integers, and for every float from
//! 10^−39 up both fit (5^44·2^24 < 2^127). The rest (subnormals) take the general path.

/// Appends `%g` of `x` (precision 6) to `out`.
pub fn write_g6(x: f32, out: &mut Vec<u8>) {
    if !x.is_finite() || x == 0.0 {
        super::write_g(x as f64, 6, out);
        return;
    }
    let Some((n, e)) = six_digits(x.abs()) else {
        super::write_g(x as f64, 6, out);
        return;
    };
    if x < 0.0 {
        out.push(b'-');
    }
    let mut digits = [0u8; 6];
    let mut v = n;
    for d in digits.iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        v /= 10;
    }
    super::lay_out(&digits, e, 6, out);
}

/// The six significant digits of a positive finite float as an integer in
/// [10^5, 10^6), and its decimal exponent; None where the fractions would not fit.
fn six_digits(x: f32) -> Option<(u32, i32)> {
    // The decimal exponent from the binary one (log10 2 = 0.30103), one low at most;
    // a power-of-ten comparison or the digits themselves say which.
    let binary = ((x.to_bits() >> 23) & 0xff) as i32 - 127;
    let mut e = (binary * 78913) >> 18;
    if POW10
        .get((e + 1 + 45) as usize)
        .is_some_and(|&p| x as f64 >= p)
    {
        e += 1;
    }
    for _ in 0..3 {
        let n = scaled(x, 5 - e)?;
        if n >= 1_000_000 {
            e += 1;
        } else if n < 100_000 {
            e -= 1;
        } else {
            return Some((n as u32, e));
        }
    }
    None
}

/// 10^−45 … 10^39 as doubles (close, not exact, beyond 10^22: `six_digits` checks).
static POW10: [f64; 85] = {
    let mut t = [0.0; 85];
    let mut i = 0;
    while i < 85 {
        let k = i as i32 - 45;
        let mut p = 1.0f64;
        let mut j = 0;
        while j < k.unsigned_abs() {
            p *= 10.0;
            j += 1;
        }
        t[i] = if k < 0 { 1.0 / p } else { p };
        i += 1;
    }
    t
};

/// x·10^k rounded to the nearest integer, ties to even, computed exactly.
fn scaled(x: f32, k: i32) -> Option<u128> {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32;
    if exponent == 0 {
        return None;
    }
    let m = ((bits & 0x7f_ffff) | 0x80_0000) as u128;
    let q = exponent - 150;
    let p = q + k;
    if (0..=16).contains(&k) && (-63..0).contains(&p) {
        // Parameters' usual range (10^−11 … 10^5): all in 64 bits (5^16·2^24 < 2^64).
        let num = m as u64 * POW5[k as usize] as u64;
        let s = (-p) as u32;
        let half = 1u64 << (s - 1);
        let (n, r) = (num >> s, num & ((1u64 << s) - 1));
        let up = if r == half { n & 1 == 1 } else { r > half };
        return Some((n + up as u64) as u128);
    }
    if k >= 0 {
        // x·10^k = m·5^k·2^p: a shift, no division.
        let num = m.checked_mul(pow5(k as u32)?)?;
        if p >= 0 {
            return shl(num, p as u32);
        }
        let s = (-p) as u32;
        if s >= 127 {
            return None;
        }
        let (n, r) = (num >> s, num & ((1u128 << s) - 1));
        return Some(round(n, r, 1u128 << (s - 1), r == 1u128 << (s - 1)));
    }
    let (mut num, mut den) = (m, pow5((-k) as u32)?);
    if p >= 0 {
        num = shl(num, p as u32)?;
    } else {
        den = shl(den, (-p) as u32)?;
    }
    let (n, r) = (num / den, num % den);
    // 2r against den, without overflowing: r < den.
    Some(round(n, r, den - r, r == den - r))
}

/// n, rounded up where the remainder r is above half (r > rest), ties to even.
fn round(n: u128, r: u128, rest: u128, tie: bool) -> u128 {
    let up = if tie { n & 1 == 1 } else { r > rest };
    n + up as u128
}

fn pow5(k: u32) -> Option<u128> {
    POW5.get(k as usize).copied()
}

/// 5^0 … 5^55 (5^55 < 2^128).
static POW5: [u128; 56] = {
    let mut t = [1u128; 56];
    let mut i = 1;
    while i < 56 {
        t[i] = t[i - 1] * 5;
        i += 1;
    }
    t
};

/// `a << s` where no bit is lost.
fn shl(a: u128, s: u32) -> Option<u128> {
    (s < 128 && a.leading_zeros() > s).then(|| a << s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(x: f32) -> String {
        let mut out = Vec::new();
        write_g6(x, &mut out);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn prints_as_percent_g() {
        for (x, want) in [
            (1.0f32, "1"),
            (0.1, "0.1"),
            (-2.5, "-2.5"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (1e38, "1e+38"),
            (3.4028235e38, "3.40282e+38"),
            (f32::MIN_POSITIVE, "1.17549e-38"),
            (999999.5, "1e+06"),
            (0.7070999, "0.7071"),
            (-0.0, "-0"),
            (f32::INFINITY, "inf"),
            (1e-45, "1.4013e-45"),
        ] {
            assert_eq!(g(x), want, "{x:e}");
            assert_eq!(libc_g(x), want, "libc, {x:e}");
        }
    }

    unsafe extern "C" {
        fn snprintf(buf: *mut u8, n: usize, fmt: *const u8, ...) -> i32;
    }

    /// glibc's own `%g` of the float widened to double, as cpfg prints it.
    fn libc_g(x: f32) -> String {
        let mut buf = [0u8; 64];
        // SAFETY: the buffer holds 64 bytes, snprintf writes at most that many, the
        // format is NUL-terminated and takes one double.
        let n = unsafe { snprintf(buf.as_mut_ptr(), buf.len(), c"%g".as_ptr().cast(), x as f64) };
        String::from_utf8_lossy(&buf[..n.clamp(0, 63) as usize]).into_owned()
    }

    /// `count` floats: half from random bit patterns (every exponent alike), half
    /// uniform in 0..10 (parameters' usual range); and the same as libc for each.
    fn agrees_with_libc_on(count: usize, seed: u64) {
        let mut state = seed;
        let mut next = || {
            // splitmix64
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let mut out = Vec::new();
        for i in 0..count {
            let r = next();
            let x = if i % 2 == 0 {
                f32::from_bits(r as u32)
            } else {
                (r >> 40) as f32 / (1u64 << 24) as f32 * 10.0
            };
            if x.is_nan() {
                continue;
            }
            out.clear();
            write_g6(x, &mut out);
            let want = libc_g(x);
            assert_eq!(
                std::str::from_utf8(&out).unwrap(),
                want,
                "{:#x}",
                x.to_bits()
            );
        }
    }

    #[test]
    fn agrees_with_libc_on_a_million_floats() {
        agrees_with_libc_on(1_000_000, 1);
    }

    /// The 10^7 (`cargo test --release -p sprig-lsystem -- --ignored libc`).
    #[test]
    #[ignore]
    fn agrees_with_libc_on_ten_million_floats() {
        agrees_with_libc_on(10_000_000, 2);
    }

    #[test]
    fn ties_round_to_even() {
        // 0.5 ulp ties that are exact in binary: 1000000.5 is not a float, but these
        // are, and glibc rounds them to the even sixth digit.
        assert_eq!(g(1.234565e5), "123456"); // 123456.5 rounds to the even 123456
        assert_eq!(g(1.234575e5), "123458"); // 123457.5 rounds to the even 123458
        assert_eq!(g(2.5), "2.5");
        for x in [
            1.234565e5f32,
            1.234575e5,
            0.5,
            1.5e-5,
            9.999995e-5,
            99999.95,
        ] {
            assert_eq!(g(x), libc_g(x), "{x:e}");
        }
    }
}
