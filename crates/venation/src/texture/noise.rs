//! Seeded gradient noise and its fractal sum, standing in for Photoshop's filters in the
//! thesis's Appendix A: "Clouds" is a fractal (1/f) noise, here fBm of gradient noise;
//! "Add Noise" followed by a "Gaussian Blur" is white noise low-passed, which one octave
//! of gradient noise at a fine scale already is (its smooth interpolation between lattice
//! points is the blur).
//!
//! The lattice hash is written out (the splitmix64 finaliser) for the reason the venation
//! seed is (see `rng`): a texture is part of a scene's look, so a seed must give the same
//! clouds after any dependency upgrade.

/// Sixteen unit gradients, evenly spaced in angle: more than Perlin's four diagonals so
/// the noise has no visible axis preference, few enough to index by four hash bits.
const GRADIENTS: [[f32; 2]; 16] = {
    let mut g = [[0.0f32; 2]; 16];
    // cos of k·22.5°, written out because cos is not a const fn.
    const R: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let c = [
        1.0, 0.923_88, R, 0.382_683, 0.0, -0.382_683, -R, -0.923_88, -1.0, -0.923_88, -R,
        -0.382_683, 0.0, 0.382_683, R, 0.923_88,
    ];
    let mut k = 0;
    while k < 16 {
        g[k] = [c[k], c[(k + 12) % 16]];
        k += 1;
    }
    g
};

/// The splitmix64 finaliser: a bijective mix in which every input bit affects every
/// output bit.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One layer of 2D gradient noise with its own seed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Gradient {
    seed: u64,
}

impl Gradient {
    pub(crate) fn new(seed: u64) -> Self {
        Self { seed: mix(seed) }
    }

    fn gradient(&self, ix: i32, iy: i32) -> [f32; 2] {
        let key = ((ix as u32 as u64) << 32) | iy as u32 as u64;
        GRADIENTS[(mix(key ^ self.seed) >> 60) as usize]
    }

    /// Noise at (x, y) in lattice units, in about [−1, 1] (exactly 0 at lattice points).
    pub(crate) fn at(&self, x: f32, y: f32) -> f32 {
        let (ix, iy) = (floor(x), floor(y));
        let (tx, ty) = (x - ix as f32, y - iy as f32);
        let dot = |dx: i32, dy: i32| {
            let g = self.gradient(ix.wrapping_add(dx), iy.wrapping_add(dy));
            g[0] * (tx - dx as f32) + g[1] * (ty - dy as f32)
        };
        let (a, b, c, d) = (dot(0, 0), dot(1, 0), dot(0, 1), dot(1, 1));
        let (sx, sy) = (fade(tx), fade(ty));
        let ab = a + (b - a) * sx;
        let cd = c + (d - c) * sx;
        // √2 brings the 2D range of about ±0.71 to about ±1.
        std::f32::consts::SQRT_2 * (ab + (cd - ab) * sy)
    }
}

/// ⌊x⌋ as an integer, without `f32::floor`, which without SSE4.1 is a call into libm
/// and was a tenth of the noise's time. Lattice coordinates saturate far away (2^31
/// cells), where a leaf never is.
fn floor(x: f32) -> i32 {
    let i = x as i32;
    if (i as f32) > x { i - 1 } else { i }
}

/// Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³: zero first and second derivatives at the
/// lattice, so the noise has no creases along cell borders.
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Fractal Brownian motion: octaves of gradient noise, each twice the frequency and half
/// the amplitude of the last, as Photoshop's Clouds.
#[derive(Clone, Debug)]
pub(crate) struct Fbm {
    octaves: Vec<Gradient>,
    norm: f32,
}

impl Fbm {
    pub(crate) fn new(seed: u64, octaves: u32) -> Self {
        let octaves: Vec<Gradient> = (0..octaves.max(1) as u64)
            .map(|k| Gradient::new(seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15))))
            .collect();
        let norm = 1.0
            / (0..octaves.len())
                .map(|k| 0.5f32.powi(k as i32))
                .sum::<f32>();
        Self { octaves, norm }
    }

    /// The sum at (x, y) in units of the coarsest octave's cell, in about [−1, 1].
    pub(crate) fn at(&self, x: f32, y: f32) -> f32 {
        let (mut f, mut a, mut sum) = (1.0f32, 1.0f32, 0.0f32);
        for g in &self.octaves {
            // A shift per octave keeps the octaves' lattice points (where each is 0)
            // from lining up at the origin.
            sum += a * g.at(x * f + 17.3 * a, y * f + 5.9 * a);
            f *= 2.0;
            a *= 0.5;
        }
        sum * self.norm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradients_are_unit_vectors() {
        for g in GRADIENTS {
            assert!((g[0].hypot(g[1]) - 1.0).abs() < 1e-5, "{g:?}");
        }
    }

    #[test]
    fn noise_is_seeded_bounded_and_continuous() {
        let (a, b) = (Fbm::new(3, 5), Fbm::new(4, 5));
        let mut differs = false;
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for i in 0..2000 {
            let (x, y) = (i as f32 * 0.037, i as f32 * 0.011 - 3.0);
            let v = a.at(x, y);
            assert_eq!(v, Fbm::new(3, 5).at(x, y));
            differs |= v != b.at(x, y);
            // Continuity: a small step moves the value little.
            assert!((a.at(x + 1e-3, y) - v).abs() < 0.05);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        assert!(differs);
        assert!(lo >= -1.5 && hi <= 1.5, "{lo} {hi}");
        assert!(hi - lo > 0.5, "the noise should vary: {lo} {hi}");
    }
}
