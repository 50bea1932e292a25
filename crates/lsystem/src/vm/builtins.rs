//! The built-in functions of cpfg's expressions (cpfg manual §5), with cpfg's exact
//! formulas (cpfg-builtins notes §2–3): degrees for trigonometry, `trunc` rounding half up,
//! and the random number generators `ran`, `nran` (polar method with a cached value),
//! `bran` (Cheng's algorithm BA) and `biran`.

use super::{Ctx, Func1, Func2, Machine, RunError, c_int, c_long};
use crate::library::ViewVolume;
use crate::rng::Rand48;
use std::f64::consts::PI;

fn d_to_r(x: f64) -> f64 {
    (x * PI) / 180.0
}

fn r_to_d(x: f64) -> f64 {
    (x * 180.0) / PI
}

pub fn call1(f: Func1, x: f64, ctx: &Ctx, m: &mut Machine, here: u32) -> Result<f64, RunError> {
    Ok(match f {
        Func1::Sin => d_to_r(x).sin(),
        Func1::Cos => d_to_r(x).cos(),
        Func1::Tan => d_to_r(x).tan(),
        Func1::Asin => r_to_d(x.asin()),
        Func1::Acos => r_to_d(x.acos()),
        Func1::Atan => r_to_d(x.atan()),
        Func1::Exp => x.exp(),
        Func1::Log => x.ln(),
        Func1::Sqrt => x.sqrt(),
        Func1::Fabs => x.abs(),
        Func1::Floor => x.floor(),
        Func1::Ceil => x.ceil(),
        Func1::Trunc => (x + 0.5).floor(),
        Func1::Sign => {
            if x == 0.0 {
                0.0
            } else if x > 0.0 {
                1.0
            } else {
                -1.0
            }
        }
        Func1::Ran => m.rng.next_f64() * x,
        Func1::Srand => {
            m.rng = Rand48::for_functions_seeded(c_long(x));
            m.nran_cached = false;
            0.0
        }
        Func1::Stop => {
            m.stop_requested = true;
            x
        }
        Func1::Display | Func1::Play => x,
        Func1::GetDerivationLength => m.derivation_length,
        Func1::SetDerivationLength => {
            m.derivation_length = c_int(x) as f64;
            0.0
        }
        Func1::ViewVolume(k) => {
            let which = [
                ViewVolume::XMin,
                ViewVolume::XMax,
                ViewVolume::YMin,
                ViewVolume::YMax,
                ViewVolume::ZMin,
                ViewVolume::ZMax,
                ViewVolume::Scale,
            ][(k as usize).min(6)];
            ctx.library.view_volume(which)
        }
        Func1::CurveLength => match ctx.library.curve_length(c_int(x)) {
            Some(v) => v,
            None => {
                m.warn(here, || format!("curveGAL({}): there is no curve {} (curves come from the view file's `curve:` lines)", c_int(x), c_int(x)));
                0.0
            }
        },
        Func1::Material(k) => match ctx.library.material(c_int(x)) {
            Some(mat) => mat.component(k),
            None => {
                m.warn(here, || {
                    format!(
                        "no material {} in the material table (give one with `-M file.mat`)",
                        c_int(x)
                    )
                });
                0.0
            }
        },
        Func1::Fclose => m.io.close(x),
        Func1::Fflush => m.io.flush(x),
    })
}

pub fn call2(f: Func2, a: f64, b: f64, ctx: &Ctx, m: &mut Machine, here: u32) -> f64 {
    match f {
        Func2::Nran => nran(m, a, b),
        Func2::Bran => bran(&mut m.rng, a, b),
        Func2::Biran => {
            let n = c_int(a);
            (0..n.max(0)).filter(|_| m.rng.next_f64() <= b).count() as f64
        }
        Func2::Func => match ctx.library.func(c_int(a), b) {
            Some(v) => v,
            None => {
                m.warn(here, || format!("func({}, x): there is no function {} (functions come from the view file's `function:` and `function set:` lines)", c_int(a), c_int(a)));
                0.0
            }
        },
        Func2::Curve(axis) => {
            match ctx.library.curve(c_int(a), b) {
                Some(p) => p[(axis as usize).min(2)],
                None => {
                    m.warn(here, || format!("there is no curve {} (curves come from the view file's `curve:` lines)", c_int(a)));
                    0.0
                }
            }
        }
    }
}

/// Normal distribution by Marsaglia's polar method; the second value of a pair is kept for
/// the next call and scaled with that call's mean and deviation.
fn nran(m: &mut Machine, mean: f64, dev: f64) -> f64 {
    if m.nran_cached {
        m.nran_cached = false;
        return m.nran_value * dev + mean;
    }
    let (v1, v2, r) = loop {
        let v1 = 2.0 * m.rng.next_f64() - 1.0;
        let v2 = 2.0 * m.rng.next_f64() - 1.0;
        let r = v1 * v1 + v2 * v2;
        if !(r >= 1.0 || r == 0.0) {
            break (v1, v2, r);
        }
    };
    let f = ((-2.0 * r.ln()) / r).sqrt();
    m.nran_value = v1 * f;
    m.nran_cached = true;
    (v2 * f) * dev + mean
}

/// Beta distribution by Cheng's algorithm BA.
fn bran(rng: &mut Rand48, a: f64, b: f64) -> f64 {
    let sum = a + b;
    let min = if a < b { a } else { b };
    let lam = if min <= 1.0 {
        min
    } else {
        ((2.0 * a * b - sum) / (sum - 2.0)).sqrt()
    };
    let u = a + lam;
    // Invalid parameters (a or b not positive) can make the test never pass; cpfg loops
    // forever there, sprig gives up after many rounds.
    for _ in 0..1_000_000 {
        let u1 = nonzero_uniform(rng);
        let u2 = nonzero_uniform(rng);
        let v = (1.0 / lam) * (u1 / (1.0 - u1)).ln();
        let y = a * v.exp();
        let lhs = sum * (sum / (b + y)).ln() + u * v - 4f64.ln();
        // Not `>=`: a NaN on either side also ends the loop, as in cpfg.
        if lhs.partial_cmp(&(u1 * u1 * u2).ln()) != Some(std::cmp::Ordering::Less) {
            return y / (b + y);
        }
    }
    f64::NAN
}

fn nonzero_uniform(rng: &mut Rand48) -> f64 {
    loop {
        let u = rng.next_f64();
        if u != 0.0 {
            return u;
        }
    }
}

#[cfg(test)]
// The expected values are glibc's output printed with %.17g.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    #[test]
    fn nran_matches_cpfg() {
        // The same algorithm in C over glibc's erand48, log and sqrt gives these values.
        let mut m = Machine::default();
        let v: Vec<f64> = (0..3).map(|_| nran(&mut m, 5.0, 2.0)).collect();
        assert_eq!(v, [5.0, 6.0555794332710766, 3.6095862288832219]);
        let mut m = Machine {
            rng: Rand48::for_functions_seeded(1),
            nran_cached: false,
            ..Machine::default()
        };
        let v: Vec<f64> = (0..4).map(|_| nran(&mut m, 0.0, 1.0)).collect();
        assert_eq!(
            v,
            [
                -0.056591143073352487,
                -0.57000782803678174,
                -0.47663876628441504,
                0.97300776232133823
            ]
        );
    }

    #[test]
    fn bran_matches_cpfg() {
        let mut r = Rand48::for_functions_seeded(7);
        let v: Vec<f64> = (0..3).map(|_| bran(&mut r, 2.0, 3.0)).collect();
        assert_eq!(
            v,
            [0.25569638155603475, 0.2550882869117761, 0.39661399073520226]
        );
        let mut r = Rand48::for_functions_seeded(7);
        let v: Vec<f64> = (0..2).map(|_| bran(&mut r, 0.5, 0.5)).collect();
        assert_eq!(v, [0.11655377309152694, 0.11555162111508059]);
    }

    #[test]
    fn ran_after_srand() {
        let mut r = Rand48::for_functions_seeded(1);
        assert_eq!(r.next_f64(), 0.041630344771878214);
    }
}
