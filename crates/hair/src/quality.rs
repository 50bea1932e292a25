//! Blue-noise metrics for point sets in the unit square with wrap-around (toroidal)
//! distance: how evenly a hair distribution (thesis §7.2.1) is spread.
//!
//! Two standard measures (Lagarias, Reinert and others in the Poisson-disk literature):
//!
//! - [`normalized_min_distance`]: the closest pair's distance over that of the densest
//!   packing of as many points, hexagonal, √(2/(√3 N)). Uniform random points score
//!   near 0, Poisson-disk sets about 0.7–0.85, a hexagonal lattice 1.
//! - [`radial_power_spectrum`]: the periodogram P(f) = |Σₖ exp(−2πi f·xₖ)|² / N over
//!   integer frequency vectors f (the frequencies of the torus), averaged over rings of
//!   |f|. Uniform random points have P ≈ 1 at every frequency (white noise). Blue noise
//!   has little power at low frequencies, where clumps and gaps would show, a peak near
//!   the mean inter-point frequency √N, and P → 1 above it.

/// The largest |f| [`radial_power_spectrum`] looks at: twice the peak frequency √N of a
/// few thousand points, enough to see the peak and the flat tail after it.
pub const MAX_FREQUENCY: i32 = 64;

/// The squared toroidal distance between two points of [0, 1)²: each coordinate
/// difference is taken the short way round.
pub fn toroidal_distance_squared(a: [f32; 2], b: [f32; 2]) -> f32 {
    let d = |x: f32, y: f32| {
        let t = (x - y).abs();
        t.min(1.0 - t)
    };
    let (dx, dy) = (d(a[0], b[0]), d(a[1], b[1]));
    dx * dx + dy * dy
}

/// The smallest toroidal distance between two of `points`; infinite for fewer than two.
/// Every pair is compared: O(N²), meant for the few thousand points of a hair texture.
pub fn min_distance(points: &[[f32; 2]]) -> f32 {
    let mut best = f32::INFINITY;
    for (k, &a) in points.iter().enumerate() {
        for &b in &points[k + 1..] {
            best = best.min(toroidal_distance_squared(a, b));
        }
    }
    best.sqrt()
}

/// The nearest-neighbour distance of N points in a hexagonal lattice filling the unit
/// area, √(2/(√3 N)): the largest minimum distance N points can have.
pub fn densest_packing_distance(n: usize) -> f32 {
    (2.0 / (3.0f32.sqrt() * n as f32)).sqrt()
}

/// [`min_distance`] over [`densest_packing_distance`]: 0 for coincident points, 1 for a
/// hexagonal lattice; 0 for fewer than two points.
pub fn normalized_min_distance(points: &[[f32; 2]]) -> f32 {
    if points.len() < 2 {
        return 0.0;
    }
    min_distance(points) / densest_packing_distance(points.len())
}

/// The radially averaged periodogram of `points`, [`MAX_FREQUENCY`] split into `bins`
/// rings: see [`radial_power_spectrum_to`].
pub fn radial_power_spectrum(points: &[[f32; 2]], bins: usize) -> Vec<f32> {
    radial_power_spectrum_to(points, bins, MAX_FREQUENCY)
}

/// The periodogram P(f) = |Σₖ exp(−2πi f·xₖ)|² / N at every integer f ≠ 0 with
/// |f| ≤ `max_frequency`, averaged over the rings b·F/bins < |f| ≤ (b + 1)·F/bins
/// (F = `max_frequency`), b = 0..bins. A ring holding no integer vector (possible for
/// the innermost rings when bins > F) reads 0, as does every ring for no points.
///
/// The sum is a direct DFT over the points, O(N F²): each point's factors
/// exp(−2πi fx x) and exp(−2πi fy y) are tabulated once, so the inner loop is complex
/// multiplies without trigonometry.
pub fn radial_power_spectrum_to(points: &[[f32; 2]], bins: usize, max_frequency: i32) -> Vec<f32> {
    let f = max_frequency.max(0);
    let mut sum = vec![0.0f64; bins];
    let mut count = vec![0u32; bins];
    if points.is_empty() || bins == 0 || f == 0 {
        return vec![0.0; bins];
    }
    let tables: Vec<_> = points.iter().map(|p| Phases::new(*p, f)).collect();
    // P(−f) = P(f) for real point sets: the half plane fy > 0 or (fy = 0, fx > 0) covers
    // every ring, each vector standing for its pair.
    for fy in 0..=f {
        for fx in -f..=f {
            let r2 = fx * fx + fy * fy;
            if (fy == 0 && fx <= 0) || r2 > f * f {
                continue;
            }
            let bin = ring(r2, f, bins);
            sum[bin] += periodogram(&tables, fx, fy);
            count[bin] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(&s, &c)| if c == 0 { 0.0 } else { (s / c as f64) as f32 })
        .collect()
}

/// The ring of a vector with |f|² = `r2`, 0 < |f| ≤ F.
fn ring(r2: i32, f: i32, bins: usize) -> usize {
    let t = (r2 as f64).sqrt() / f as f64 * bins as f64;
    // |f| on a ring's outer edge belongs to it: ceil − 1.
    (t.ceil() as usize).saturating_sub(1).min(bins - 1)
}

/// |Σₖ exp(−2πi f·xₖ)|² / N at f = (fx, fy).
fn periodogram(tables: &[Phases], fx: i32, fy: i32) -> f64 {
    let (mut re, mut im) = (0.0f64, 0.0f64);
    for t in tables {
        let (ar, ai) = t.x[(fx + t.f) as usize];
        let (br, bi) = t.y[fy as usize];
        re += f64::from(ar * br - ai * bi);
        im += f64::from(ar * bi + ai * br);
    }
    (re * re + im * im) / tables.len() as f64
}

/// One point's exp(−2πi n x) for n in −F..=F and exp(−2πi n y) for n in 0..=F, as
/// (cos, sin) pairs.
struct Phases {
    f: i32,
    x: Vec<(f32, f32)>,
    y: Vec<(f32, f32)>,
}

impl Phases {
    fn new(p: [f32; 2], f: i32) -> Self {
        let phase = |n: i32, c: f32| {
            // Reduced in f64 first so large n keep their precision.
            let a = -std::f64::consts::TAU * (f64::from(n) * f64::from(c)).fract();
            (a.cos() as f32, a.sin() as f32)
        };
        Self {
            f,
            x: (-f..=f).map(|n| phase(n, p[0])).collect(),
            y: (0..=f).map(|n| phase(n, p[1])).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::{PointDiffusion, poisson_disk};

    fn uniform(n: usize, seed: u64) -> Vec<[f32; 2]> {
        let mut r = SplitMix64::new(seed);
        (0..n).map(|_| [r.next_f32(), r.next_f32()]).collect()
    }

    /// Mean power of the lowest rings (|f| ≤ 16, below half the peak frequency √N ≈ 32
    /// of a thousand points) and of the highest (|f| > 48, past the peak).
    fn low_and_high(points: &[[f32; 2]]) -> (f32, f32) {
        let s = radial_power_spectrum(points, 16);
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
        (mean(&s[..4]), mean(&s[12..]))
    }

    #[test]
    fn distance_wraps_around() {
        let d = toroidal_distance_squared([0.05, 0.5], [0.95, 0.5]).sqrt();
        assert!((d - 0.1).abs() < 1e-6);
        let d = toroidal_distance_squared([0.02, 0.01], [0.98, 0.97]).sqrt();
        assert!((d - (0.04f32 * 0.04 + 0.04 * 0.04).sqrt()).abs() < 1e-6);
        assert_eq!(min_distance(&[[0.1, 0.1]]), f32::INFINITY);
    }

    #[test]
    fn hexagonal_lattice_scores_one() {
        // 10 columns × 12 rows with rows √3/2 apart is nearly hexagonal on the torus.
        let (cols, rows) = (10, 12);
        let pts: Vec<_> = (0..rows)
            .flat_map(|j| {
                (0..cols).map(move |i| {
                    let shift = if j % 2 == 0 { 0.0 } else { 0.5 };
                    [(i as f32 + shift) / cols as f32, j as f32 / rows as f32]
                })
            })
            .collect();
        let m = normalized_min_distance(&pts);
        assert!(m > 0.9 && m <= 1.0 + 1e-4, "{m}");
    }

    #[test]
    fn point_diffusion_is_far_more_even_than_random_points() {
        for seed in 0..3 {
            let pd = PointDiffusion::with_default_size(0.1, seed).expect("valid");
            let random = uniform(pd.count(), 100 + seed);
            let (a, b) = (
                normalized_min_distance(pd.points()),
                normalized_min_distance(&random),
            );
            assert!(a > 2.0 * b && a > 0.25, "point diffusion {a}, random {b}");
        }
    }

    #[test]
    fn spectrum_of_a_single_point_is_flat() {
        let s = radial_power_spectrum(&[[0.3, 0.7]], 8);
        assert!(s.iter().all(|&p| (p - 1.0).abs() < 1e-4), "{s:?}");
        assert!(radial_power_spectrum(&[], 4).iter().all(|&p| p == 0.0));
    }

    #[test]
    fn blue_noise_spectra_are_low_at_low_frequencies_and_white_noise_is_not() {
        let pd = PointDiffusion::with_default_size(0.1, 1).expect("valid");
        let bridson = poisson_disk(0.0265, 1).expect("valid");
        for (name, pts) in [("point diffusion", pd.points()), ("Bridson", &bridson)] {
            let (low, high) = low_and_high(pts);
            assert!(low < 0.5 * high, "{name}: low {low}, high {high}");
        }
        for seed in 0..3 {
            let (low, high) = low_and_high(&uniform(1000, seed));
            assert!(low > 0.7 * high, "random {seed}: low {low}, high {high}");
        }
    }
}
