//! The blade's mottling (thesis Appendix A: two leaf colours mixed by Photoshop's Clouds,
//! then Add Noise and a Gaussian blur), sampled once over the blade's plane and looked up
//! per pixel.
//!
//! Six octaves of noise per pixel were most of a 2048² texture set's time, though the
//! finest of them (the specks) varies over several pixels. So the colour is evaluated
//! on a lattice four samples per speck across, independent of the texture's size (up to
//! [`SAMPLES_PER_PIXEL`] samples a pixel: only a texture of under about 120 pixels along
//! the blade at the default noise scale reaches that), and interpolated bilinearly, which
//! is the blur of Appendix A's last step.

use super::TextureParams;
use super::lattice::Lattice;
use super::noise::Fbm;

/// Octaves of the cloud noise: from the feature size down to 1/16 of it, below which the
/// specks take over.
const CLOUD_OCTAVES: u32 = 5;
/// Size of the specks (Appendix A's Add Noise, blurred) relative to the clouds'.
const SPECK_SCALE: f32 = 1.0 / 24.0;
/// How much the specks brighten or darken the blade colour, at most.
const SPECK_STRENGTH: f32 = 0.07;
/// Contrast of the clouds: the mix of the two blade colours is ½ + this × fBm, clamped.
const CLOUD_CONTRAST: f32 = 0.9;
/// Lattice samples across the finest features of a field.
const SAMPLES_PER_FEATURE: f32 = 4.0;
/// At most this many lattice samples per field (16 MiB): a noise scale tiny beside the blade gets
/// a coarser lattice, so blurrier specks, rather than unbounded memory.
const MAX_SAMPLES: f32 = 4e6;

/// The noise fields, evaluated exactly.
struct Noise {
    clouds: Fbm,
    specks: Fbm,
    inv_scale: f32,
}

impl Noise {
    fn new(p: &TextureParams) -> Self {
        Self {
            clouds: Fbm::new(p.seed, CLOUD_OCTAVES),
            specks: Fbm::new(p.seed ^ 0x5bd1_e995_5bd1_e995, 1),
            inv_scale: 1.0 / p.noise_scale,
        }
    }

    /// The mix of the two blade colours at blade point (x, y), in [0, 1].
    fn cloud(&self, x: f32, y: f32) -> f32 {
        let (x, y) = (x * self.inv_scale, y * self.inv_scale);
        (0.5 + CLOUD_CONTRAST * self.clouds.at(x, y)).clamp(0.0, 1.0)
    }

    /// The specks' brightness factor at blade point (x, y), about 1 ± `SPECK_STRENGTH`.
    fn speck(&self, x: f32, y: f32) -> f32 {
        let s = self.inv_scale / SPECK_SCALE;
        1.0 + SPECK_STRENGTH * self.specks.at(x * s, y * s)
    }
}

/// Lattice samples per pixel of the texture, at most (a bound for blades far larger
/// than their texture's pixels, not a change to ordinary textures).
const SAMPLES_PER_PIXEL: f32 = 64.0;

/// Lattice spacing for a field whose finest features are `feature` across, over a
/// rectangle of extent `ex` × `ey` that `pixels` pixels look up: at most
/// [`SAMPLES_PER_PIXEL`] samples a pixel (a small texture of a large blade would otherwise
/// evaluate millions of samples to look up a few hundred).
fn spacing(feature: f32, ex: f32, ey: f32, pixels: f32) -> f32 {
    (feature / SAMPLES_PER_FEATURE)
        .max((ex * ey / MAX_SAMPLES).sqrt())
        .max((ex * ey / (SAMPLES_PER_PIXEL * pixels)).sqrt())
}

/// The clouds and the specks, each sampled on a lattice fitting its finest features,
/// over a rectangle of the blade's plane.
pub(crate) struct Mottle {
    clouds: Lattice<1>,
    specks: Lattice<1>,
    colors: [[f32; 3]; 2],
}

impl Mottle {
    /// Samples the mottling of `p` over the rectangle `lo`..`hi`, which `pixels` pixels
    /// will look up.
    pub(crate) fn new(p: &TextureParams, lo: [f32; 2], hi: [f32; 2], pixels: f32) -> Self {
        let noise = Noise::new(p);
        let (ex, ey) = ((hi[0] - lo[0]).max(0.0), (hi[1] - lo[1]).max(0.0));
        // The finest octave of the clouds has 1/2^(octaves − 1) of their feature size.
        let finest = p.noise_scale / (1u32 << (CLOUD_OCTAVES - 1)) as f32;
        let hc = spacing(finest, ex, ey, pixels);
        let hs = spacing(p.noise_scale * SPECK_SCALE, ex, ey, pixels);
        Self {
            clouds: Lattice::new(lo, hi, hc, |x, y| [noise.cloud(x, y)]),
            specks: Lattice::new(lo, hi, hs, |x, y| [noise.speck(x, y)]),
            colors: p.blade_colors,
        }
    }

    /// The blade colour at (x, y).
    pub(crate) fn at(&self, x: f32, y: f32) -> [f32; 3] {
        let t = self.clouds.at(x, y)[0];
        let speck = self.specks.at(x, y)[0];
        let [a, b] = self.colors;
        std::array::from_fn(|k| ((a[k] + (b[k] - a[k]) * t) * speck).clamp(0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lattice stands for the noise: between samples it stays close to the exact
    /// colour (the specks vary over four samples, so bilinear error is small).
    #[test]
    fn the_lattice_follows_the_noise() {
        let p = TextureParams::default();
        let m = Mottle::new(&p, [-0.3, 0.0], [0.3, 1.0], f32::INFINITY);
        let noise = Noise::new(&p);
        let exact = |x, y| {
            let (t, s) = (noise.cloud(x, y), noise.speck(x, y));
            let [a, b] = p.blade_colors;
            std::array::from_fn::<f32, 3, _>(|k| ((a[k] + (b[k] - a[k]) * t) * s).clamp(0.0, 1.0))
        };
        let mut worst = 0.0f32;
        for k in 0..5000 {
            let (x, y) = (
                -0.3 + 0.6 * (k as f32 * 0.618_034).fract(),
                k as f32 / 5000.0,
            );
            let (a, b) = (m.at(x, y), exact(x, y));
            for n in 0..3 {
                worst = worst.max((a[n] - b[n]).abs());
            }
        }
        assert!(worst < 0.02, "{worst}");
    }

    /// A small texture of a large blade samples the noise about as often as it has
    /// pixels, not the four million samples the noise's scale alone would ask (fuzzing
    /// `read_venation` found blades 30 and 500 000 wide, 1 long, taking seconds for 16 × 16
    /// textures).
    #[test]
    fn the_lattice_has_a_few_samples_a_pixel() {
        let p = TextureParams::default();
        for width in [30.0, 5e5] {
            let m = Mottle::new(&p, [-width / 2.0, 0.0], [width / 2.0, 1.0], 256.0);
            let samples = m.clouds.len() + m.specks.len();
            // 64 a pixel, and a border of a sample on each side (the blade's long sides
            // dominate: the lattice is square, the pixels here are not).
            let h = (width / (SAMPLES_PER_PIXEL * 256.0)).sqrt();
            let bound = SAMPLES_PER_PIXEL * 256.0 + 3.0 * (width + 1.0) / h + 9.0;
            assert!(
                samples as f32 <= 2.0 * bound,
                "{width}: {samples} > 2 × {bound}"
            );
        }
        // A texture fine enough for the noise keeps the noise's own lattice.
        let fine = Mottle::new(&p, [-0.3, 0.0], [0.3, 1.0], 2048.0 * 2048.0);
        let own = Mottle::new(&p, [-0.3, 0.0], [0.3, 1.0], f32::INFINITY);
        assert_eq!(fine.clouds.len(), own.clouds.len());
        assert_eq!(fine.specks.len(), own.specks.len());
    }
}
