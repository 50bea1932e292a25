//! A function of the blade plane sampled on a square lattice and read back bilinearly:
//! for what is smooth at the lattice's scale (the mottling, the troughs of thick veins)
//! and too costly to evaluate at every pixel.

use rayon::prelude::*;

/// N values per sample, over a rectangle of the blade's plane.
#[derive(Debug)]
pub(crate) struct Lattice<const N: usize> {
    origin: [f32; 2],
    inv_h: f32,
    cols: usize,
    rows: usize,
    samples: Vec<[f32; N]>,
}

impl<const N: usize> Lattice<N> {
    /// Samples `f` every `h` over `lo`..`hi` (rows in parallel; each sample depends only on
    /// its position, so the lattice is the same on any thread count).
    pub(crate) fn new(
        lo: [f32; 2],
        hi: [f32; 2],
        h: f32,
        f: impl Fn(f32, f32) -> [f32; N] + Sync,
    ) -> Self {
        let (ex, ey) = ((hi[0] - lo[0]).max(0.0), (hi[1] - lo[1]).max(0.0));
        // One sample past each side, so every point inside has four around it.
        let cols = (ex / h).ceil() as usize + 2;
        let rows = (ey / h).ceil() as usize + 2;
        let mut samples = vec![[0.0; N]; cols * rows];
        samples
            .par_chunks_mut(cols)
            .enumerate()
            .for_each(|(j, row)| {
                let y = lo[1] + j as f32 * h;
                for (i, s) in row.iter_mut().enumerate() {
                    *s = f(lo[0] + i as f32 * h, y);
                }
            });
        Self {
            origin: lo,
            inv_h: 1.0 / h,
            cols,
            rows,
            samples,
        }
    }

    /// How many samples it holds.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.samples.len()
    }

    /// The values at (x, y), bilinearly between samples; points outside the rectangle
    /// take its border's values.
    pub(crate) fn at(&self, x: f32, y: f32) -> [f32; N] {
        let gx = ((x - self.origin[0]) * self.inv_h).clamp(0.0, (self.cols - 1) as f32);
        let gy = ((y - self.origin[1]) * self.inv_h).clamp(0.0, (self.rows - 1) as f32);
        // cols, rows ≥ 2 (see `new`), so the four samples exist.
        let (i, j) = (
            (gx as usize).min(self.cols - 2),
            (gy as usize).min(self.rows - 2),
        );
        let (fx, fy) = (gx - i as f32, gy - j as f32);
        let k = j * self.cols + i;
        let (a, b) = (self.samples[k], self.samples[k + 1]);
        let (c, d) = (self.samples[k + self.cols], self.samples[k + self.cols + 1]);
        std::array::from_fn(|n| {
            let top = a[n] + (b[n] - a[n]) * fx;
            let bottom = c[n] + (d[n] - c[n]) * fx;
            top + (bottom - top) * fy
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_reproduces_linear_functions() {
        let l = Lattice::new([-1.0, 0.0], [1.0, 2.0], 0.1, |x, y| [2.0 * x - y, 1.0]);
        for (x, y) in [(0.0, 0.0), (0.33, 1.7), (-0.97, 0.05), (1.0, 2.0)] {
            let v = l.at(x, y);
            assert!((v[0] - (2.0 * x - y)).abs() < 1e-4, "{x} {y} {v:?}");
            assert_eq!(v[1], 1.0);
        }
        // Outside: the border's value.
        assert!((l.at(-5.0, 0.0)[0] - -2.0).abs() < 1e-4);
    }
}
