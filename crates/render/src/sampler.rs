//! Sample numbers: Owen-scrambled Sobol points (Burley 2020, `sobol_burley`), four
//! dimensions at a time, decorrelated between pixels by a hashed seed. A pixel's n-th
//! sample depends only on (pixel, n, seed), so images do not depend on the thread count.

/// The numbers of one sample of one pixel.
#[derive(Debug, Clone, Copy)]
pub struct PixelSampler {
    index: u32,
    seed: u32,
    set: u32,
}

/// A 32-bit integer hash (Wellons' lowbias32).
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The Sobol sequence has 2^16 points; later samples use fresh scrambles.
const MAX_INDEX: u32 = 1 << 16;
/// Four-dimensional sets in one scramble (256 dimensions).
const SETS: u32 = 64;

impl PixelSampler {
    pub fn new(pixel: u32, sample: u32, seed: u32) -> PixelSampler {
        let round = sample / MAX_INDEX;
        PixelSampler {
            index: sample % MAX_INDEX,
            seed: hash(pixel ^ hash(seed.wrapping_add(round.wrapping_mul(0x9e37_79b9)))),
            set: 0,
        }
    }

    /// The numbers of branch `k` of a path split at a surface: the same sample, with
    /// its own scramble from here on.
    pub fn branch(&self, k: u32) -> PixelSampler {
        PixelSampler {
            seed: hash(self.seed ^ hash(k.wrapping_mul(0x85eb_ca6b))),
            ..*self
        }
    }

    /// The next four dimensions.
    pub fn next4(&mut self) -> [f32; 4] {
        let v = sobol_burley::sample_4d(
            self.index,
            self.set % SETS,
            self.seed.wrapping_add(self.set / SETS),
        );
        self.set += 1;
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stratified_and_decorrelated() {
        // The first 16 samples of a pixel fall one in each cell of a 4×4 grid.
        let mut cells = [0; 16];
        for i in 0..16 {
            let [x, y, _, _] = PixelSampler::new(7, i, 1).next4();
            cells[(x * 4.0) as usize * 4 + (y * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        // Neighbouring pixels get different points; the same inputs the same ones.
        assert_ne!(
            PixelSampler::new(7, 0, 1).next4(),
            PixelSampler::new(8, 0, 1).next4()
        );
        assert_eq!(
            PixelSampler::new(7, 3, 1).next4(),
            PixelSampler::new(7, 3, 1).next4()
        );
        assert_ne!(
            PixelSampler::new(7, 3, 1).next4(),
            PixelSampler::new(7, 3, 2).next4()
        );
    }
}
