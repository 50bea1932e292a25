//! Mitchell's point-diffusion texture, the distribution of hair attachment points
//! (thesis §7.2.1).
//!
//! Point diffusion (Mitchell 1987, "Generating antialiased images at low sampling
//! densities") is error diffusion of a constant grey level: every element of a grid, in
//! scanline order, adds the grey level `fill` to a weighted sum of the diffusion values
//! (the leftover errors) of four already computed neighbours, one to the left and three
//! in the row above, and turns on when that value exceeds a threshold. The errors push
//! the "on" elements apart, so they come out evenly spaced but irregular, a blue-noise
//! pattern close to Poisson-disk sampling at a fraction of its cost. Mitchell randomizes
//! the threshold to break up the regular "worms" that plain error diffusion draws at low
//! grey levels; [`THRESHOLD_JITTER`] is its amplitude here.
//!
//! The thesis tiles the texture over each generalized-cylinder segment in scanline
//! fashion, so its left and right edges must meet without a seam: the neighbourhood wraps
//! around the vertical edges (see [`PointDiffusion::new`]). A 100×100 texture
//! ([`DEFAULT_SIZE`]) "results in visually acceptable hair distribution patterns".

use crate::rng::SplitMix64;
use thiserror::Error;

/// The thesis's texture size, in elements along each side (§7.2.1).
pub const DEFAULT_SIZE: u32 = 100;

/// The largest side accepted, in elements: 4096² elements are 16 M, far beyond any hair
/// pattern, and the limit keeps a mistaken size from allocating gigabytes.
pub const MAX_SIZE: u32 = 4096;

/// The diffusion weights of the left, up-left, up and up-right neighbours: Floyd and
/// Steinberg's (1976, "An adaptive algorithm for spatial greyscale"), seen from the
/// receiving element. They sum to 1, so the grey level is conserved: on average a
/// fraction `fill` of the elements turns on.
pub const WEIGHTS: [f32; 4] = [7.0 / 16.0, 1.0 / 16.0, 5.0 / 16.0, 3.0 / 16.0];

/// Rows diffused above the texture and dropped. With zeros above it the first row's
/// values settle at fill/(1 − 7/16), below every threshold at hair fills, so it would
/// stay empty (at fill 0.1 the first row, at 0.05 the first two) and leave a bare band
/// at every horizontal seam of the tiling. A few rows let the diffusion values reach
/// their steady state first.
pub const WARMUP_ROWS: usize = 8;

/// The threshold is 0.5 plus a uniform jitter in ±`THRESHOLD_JITTER`. A quarter of the
/// unit step breaks up the worms of plain error diffusion (Mitchell 1987) while keeping
/// the spacing even: an element turns on with a value near 0.5 and hands its right
/// neighbour 7/16 of a diffusion value near −0.5, which at the fills hairs use (≤ 0.1)
/// leaves that neighbour below the lowest threshold, 0.25.
pub const THRESHOLD_JITTER: f32 = 0.25;

/// Parameters a point-diffusion texture cannot be made from; each names its parameter.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DiffusionError {
    #[error("width must be in 1..={MAX_SIZE} elements, got {0}")]
    Width(u32),
    #[error("height must be in 1..={MAX_SIZE} elements, got {0}")]
    Height(u32),
    #[error("fill must be a fraction strictly between 0 and 1, got {0}")]
    Fill(f32),
}

/// A point-diffusion texture τ(u, v) → {0, 1} (thesis §7.2.1): 1 marks an attachment
/// point for a hair.
///
/// Element (i, j) is column i, row j; rows are computed top to bottom, each left to
/// right. Its centre in texture space is ((i + ½)/width, (j + ½)/height) in [0, 1)².
#[derive(Clone, Debug, PartialEq)]
pub struct PointDiffusion {
    width: u32,
    height: u32,
    /// Row-major, `width` elements a row.
    on: Vec<bool>,
    /// The centres of the on elements, in scanline order.
    points: Vec<[f32; 2]>,
}

impl PointDiffusion {
    /// Diffuses the grey level `fill` (the fraction of elements to turn on, e.g. 0.1)
    /// over a `width`×`height` grid, with threshold jitter drawn from `seed`.
    ///
    /// The neighbourhood wraps around the vertical edges, as Mitchell's does: column
    /// indices are taken modulo the width, so the up-left neighbour of column 0 is the
    /// last column of the row above and the up-right neighbour of the last column is
    /// column 0 of the row above. The left neighbour of column 0 is the last column of
    /// its own row, which the scanline has not reached yet; so each row is scanned twice
    /// with the same thresholds, the first time taking the previous row's last element
    /// as that neighbour, the second time the last element the first scan left. Its
    /// influence fades by 7/16 an element, so the second scan settles the wrap. Elements
    /// either side of the seam then diffuse into each other as interior ones do, and the
    /// texture tiles left to right. Above the first row are [`WARMUP_ROWS`] rows
    /// diffused from zeros and dropped.
    ///
    /// The horizontal edges do not wrap (a scanline cannot see the rows below it): across
    /// them on elements can touch, about once per 100×100 texture at fill 0.1 (measured
    /// over 200 seeds: 197 vertically adjacent pairs across the seam, 4 inside). The
    /// thesis claims only the vertical seams to be barely visible.
    pub fn new(width: u32, height: u32, fill: f32, seed: u64) -> Result<Self, DiffusionError> {
        validate(width, height, fill)?;
        let on = diffuse(width as usize, height as usize, fill, seed);
        let points = centres(&on, width as usize, height as usize);
        Ok(Self {
            width,
            height,
            on,
            points,
        })
    }

    /// The thesis's 100×100 texture ([`DEFAULT_SIZE`]).
    pub fn with_default_size(fill: f32, seed: u64) -> Result<Self, DiffusionError> {
        Self::new(DEFAULT_SIZE, DEFAULT_SIZE, fill, seed)
    }

    /// Elements along u.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Elements along v.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether element (i, j) is an attachment point. Indices wrap, so a tiler can ask
    /// for any element of the tiled plane: element (i, j) of the plane is element
    /// (i mod width, j mod height) of the texture.
    pub fn is_on(&self, i: u32, j: u32) -> bool {
        let (i, j) = (i % self.width, j % self.height);
        self.on[(j * self.width + i) as usize]
    }

    /// The centres of the on elements in [0, 1)², in scanline order.
    pub fn points(&self) -> &[[f32; 2]] {
        &self.points
    }

    /// How many elements are on.
    pub fn count(&self) -> usize {
        self.points.len()
    }

    /// The fraction of elements that are on; close to the `fill` asked for.
    pub fn on_fraction(&self) -> f32 {
        self.count() as f32 / self.on.len() as f32
    }
}

fn validate(width: u32, height: u32, fill: f32) -> Result<(), DiffusionError> {
    if !(1..=MAX_SIZE).contains(&width) {
        return Err(DiffusionError::Width(width));
    }
    if !(1..=MAX_SIZE).contains(&height) {
        return Err(DiffusionError::Height(height));
    }
    // Written so that NaN fails too.
    if !(fill > 0.0 && fill < 1.0) {
        return Err(DiffusionError::Fill(fill));
    }
    Ok(())
}

/// The scanline passes: for each element, value = fill + Σ weight · diffusion of the
/// neighbours; on when value > jittered threshold; diffusion = value − on. The warm-up
/// rows come first in the random stream and are dropped.
fn diffuse(width: usize, height: usize, fill: f32, seed: u64) -> Vec<bool> {
    let warmup = WARMUP_ROWS * width;
    let thresholds = thresholds(warmup + width * height, seed);
    let (warmup_thresholds, texture_thresholds) = thresholds.split_at(warmup);
    let mut scratch = vec![false; warmup];
    let above = sweep(
        warmup_thresholds,
        width,
        fill,
        vec![0.0; width],
        &mut scratch,
    );
    let mut on = vec![false; width * height];
    sweep(texture_thresholds, width, fill, above, &mut on);
    on
}

fn thresholds(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| 0.5 + THRESHOLD_JITTER * (2.0 * rng.next_f32() - 1.0))
        .collect()
}

/// One pass over all rows, the first taking `above` as the row above it; returns the
/// last row's diffusion values.
fn sweep(
    thresholds: &[f32],
    width: usize,
    fill: f32,
    mut above: Vec<f32>,
    on: &mut [bool],
) -> Vec<f32> {
    let mut row = vec![0.0f32; width];
    let mut carried = 0.0;
    for (lit, thresholds) in on
        .chunks_exact_mut(width)
        .zip(thresholds.chunks_exact(width))
    {
        let scan = Scan {
            above: &above,
            thresholds,
            fill,
        };
        scan.run(carried, &mut row, lit);
        // `row` is never empty (width ≥ 1 is validated), so it has a last element.
        let wrapped = row[width - 1];
        scan.run(wrapped, &mut row, lit);
        carried = row[width - 1];
        std::mem::swap(&mut above, &mut row);
    }
    above
}

/// One scan of a row against the finished row above it.
struct Scan<'a> {
    above: &'a [f32],
    thresholds: &'a [f32],
    fill: f32,
}

impl Scan<'_> {
    /// Fills the row's diffusion values and on flags, with `left_of_first` as the left
    /// neighbour of column 0.
    fn run(&self, left_of_first: f32, row: &mut [f32], lit: &mut [bool]) {
        let w = row.len();
        let mut left = left_of_first;
        for i in 0..w {
            let neighbours = [
                left,
                self.above[(i + w - 1) % w],
                self.above[i],
                self.above[(i + 1) % w],
            ];
            let value = self.fill + dot(WEIGHTS, neighbours);
            lit[i] = value > self.thresholds[i];
            row[i] = value - if lit[i] { 1.0 } else { 0.0 };
            left = row[i];
        }
    }
}

fn dot(a: [f32; 4], b: [f32; 4]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn centres(on: &[bool], width: usize, height: usize) -> Vec<[f32; 2]> {
    on.iter()
        .enumerate()
        .filter(|&(_, &lit)| lit)
        .map(|(k, _)| {
            let (i, j) = (k % width, k / width);
            [
                (i as f32 + 0.5) / width as f32,
                (j as f32 + 0.5) / height as f32,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texture(fill: f32, seed: u64) -> PointDiffusion {
        PointDiffusion::with_default_size(fill, seed).expect("valid parameters")
    }

    #[test]
    fn weights_conserve_the_grey_level() {
        assert!((WEIGHTS.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn deterministic_per_seed_and_different_across_seeds() {
        assert_eq!(texture(0.1, 3), texture(0.1, 3));
        assert_ne!(texture(0.1, 3).on, texture(0.1, 4).on);
    }

    #[test]
    fn on_fraction_follows_fill() {
        for fill in [0.05, 0.1, 0.3] {
            for seed in 0..4 {
                let t = texture(fill, seed);
                let got = t.on_fraction();
                assert!((got - fill).abs() <= 0.02, "fill {fill} seed {seed}: {got}");
                assert_eq!(t.count(), t.on.iter().filter(|&&b| b).count());
            }
        }
    }

    #[test]
    fn points_are_element_centres_in_the_unit_square() {
        let t = texture(0.1, 1);
        for &[u, v] in t.points() {
            assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
            let (i, j) = ((u * 100.0) as u32, (v * 100.0) as u32);
            assert!(t.is_on(i, j));
            assert!(t.is_on(i + 100, j + 300), "lookups wrap");
        }
    }

    /// At a hair fill no two on elements touch horizontally, inside the texture or
    /// across its vertical seam, where a tiler puts the last column next to the first.
    #[test]
    fn tiles_across_the_vertical_edges_without_clumping() {
        for fill in [0.05, 0.1] {
            for seed in 0..8 {
                let t = texture(fill, seed);
                for j in 0..t.height() {
                    for i in 0..t.width() {
                        let pair = t.is_on(i, j) && t.is_on(i + 1, j);
                        assert!(!pair, "fill {fill} seed {seed}: ({i}, {j}) and its right");
                    }
                }
            }
        }
    }

    /// The warm-up's purpose: without it the first rows stay empty at hair fills.
    #[test]
    fn first_rows_are_populated() {
        for fill in [0.05, 0.1] {
            for seed in 0..4 {
                let t = texture(fill, seed);
                let first_two = (0..2)
                    .flat_map(|j| (0..100).map(move |i| (i, j)))
                    .filter(|&(i, j)| t.is_on(i, j))
                    .count();
                let expected = fill * 200.0;
                assert!(
                    first_two as f32 >= 0.4 * expected,
                    "fill {fill} seed {seed}"
                );
            }
        }
    }

    #[test]
    fn bad_parameters_name_the_parameter() {
        let err = |w, h, f| PointDiffusion::new(w, h, f, 0).unwrap_err();
        assert_eq!(err(0, 10, 0.1), DiffusionError::Width(0));
        assert_eq!(err(10, 4097, 0.1), DiffusionError::Height(4097));
        for fill in [0.0, 1.0, -0.1, f32::NAN] {
            assert!(matches!(err(10, 10, fill), DiffusionError::Fill(_)));
        }
        assert!(err(0, 10, 0.1).to_string().contains("width"));
        assert!(err(10, 0, 0.1).to_string().contains("height"));
        assert!(err(10, 10, 2.0).to_string().contains("fill"));
    }

    #[test]
    fn one_column_and_one_row_work() {
        assert!(PointDiffusion::new(1, 50, 0.2, 0).is_ok());
        assert!(PointDiffusion::new(50, 1, 0.2, 0).is_ok());
    }
}
