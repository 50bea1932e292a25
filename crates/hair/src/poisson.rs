//! Bridson's Poisson-disk sampling (2007, "Fast Poisson disk sampling in arbitrary
//! dimensions") in the unit square with wrap-around distance: the blue-noise baseline
//! against which point diffusion (thesis §7.2.1) is judged.
//!
//! Samples grow from an active list: a random active sample proposes up to
//! [`TRIES`] candidates in the annulus between r and 2r around it; the first one at least
//! r from every sample is accepted and made active, and a sample whose candidates all
//! fail retires. A background grid of cells r/√2 wide holds at most one sample each, so
//! a candidate is checked against the 5×5 cells around its own. Distances and the grid
//! wrap around the edges, so the point set tiles like the diffusion texture.

use crate::quality::toroidal_distance_squared;
use crate::rng::SplitMix64;
use std::f32::consts::TAU;
use thiserror::Error;

/// Candidates tried around an active sample before it retires (Bridson's k).
pub const TRIES: u32 = 30;

/// The smallest radius accepted: its grid has about 2 M cells.
pub const MIN_RADIUS: f32 = 1e-3;

/// Parameters Poisson-disk sampling cannot use; each names its parameter.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PoissonError {
    #[error("radius must be in [{MIN_RADIUS}, 0.5) of the unit square, got {0}")]
    Radius(f32),
}

/// Samples of the unit square [0, 1)², pairwise at least `radius` apart in toroidal
/// distance, and maximal: no further sample fits (up to the [`TRIES`] trials). About
/// 0.7/r² samples come out. Deterministic from `seed`.
pub fn poisson_disk(radius: f32, seed: u64) -> Result<Vec<[f32; 2]>, PoissonError> {
    if !(MIN_RADIUS..0.5).contains(&radius) {
        return Err(PoissonError::Radius(radius));
    }
    let mut rng = SplitMix64::new(seed);
    let mut grid = Grid::new(radius);
    let mut samples = Vec::new();
    let mut active = Vec::new();
    let first = [rng.next_f32(), rng.next_f32()];
    grid.insert(first, 0);
    samples.push(first);
    active.push(0);
    while !active.is_empty() {
        let slot = rng.below(active.len());
        let centre = samples[active[slot]];
        match candidate(centre, radius, &grid, &samples, &mut rng) {
            Some(p) => {
                grid.insert(p, samples.len());
                active.push(samples.len());
                samples.push(p);
            }
            None => {
                active.swap_remove(slot);
            }
        }
    }
    Ok(samples)
}

/// The first of [`TRIES`] candidates around `centre` that keeps its distance, if any.
fn candidate(
    centre: [f32; 2],
    radius: f32,
    grid: &Grid,
    samples: &[[f32; 2]],
    rng: &mut SplitMix64,
) -> Option<[f32; 2]> {
    (0..TRIES)
        .map(|_| annulus_point(centre, radius, rng))
        .find(|&p| grid.is_free(p, radius, samples))
}

/// Uniform by area in the annulus r ≤ |p − centre| < 2r, wrapped into [0, 1)².
fn annulus_point(centre: [f32; 2], radius: f32, rng: &mut SplitMix64) -> [f32; 2] {
    let rho = radius * (1.0 + 3.0 * rng.next_f32()).sqrt();
    let theta = TAU * rng.next_f32();
    [
        wrap(centre[0] + rho * theta.cos()),
        wrap(centre[1] + rho * theta.sin()),
    ]
}

/// Into [0, 1); `rem_euclid` can round up to exactly 1 for tiny negatives.
fn wrap(x: f32) -> f32 {
    let w = x.rem_euclid(1.0);
    if w >= 1.0 { 0.0 } else { w }
}

/// The background grid: `cells`² cells at most r/√2 wide, each holding one sample index.
struct Grid {
    cells: usize,
    slot: Vec<Option<usize>>,
}

impl Grid {
    fn new(radius: f32) -> Self {
        let cells = (std::f32::consts::SQRT_2 / radius).ceil() as usize;
        Self {
            cells,
            slot: vec![None; cells * cells],
        }
    }

    fn cell(&self, p: [f32; 2]) -> (usize, usize) {
        let c = |x: f32| ((x * self.cells as f32) as usize).min(self.cells - 1);
        (c(p[0]), c(p[1]))
    }

    fn insert(&mut self, p: [f32; 2], index: usize) {
        let (cx, cy) = self.cell(p);
        self.slot[cy * self.cells + cx] = Some(index);
    }

    /// Whether `p` is at least `radius` from every sample. A sample within r lies at
    /// most two cells away: a cell is 1/⌈√2/r⌉ ≥ r/(√2 + r) wide, at least r/2 for the
    /// radii accepted (< 0.5). With fewer than five cells a side the wrapped window
    /// visits some cells twice, which is only redundant.
    fn is_free(&self, p: [f32; 2], radius: f32, samples: &[[f32; 2]]) -> bool {
        let (cx, cy) = self.cell(p);
        let n = self.cells;
        let r2 = radius * radius;
        (0..5).all(|dy| {
            (0..5).all(|dx| {
                let x = (cx + n * 2 + dx - 2) % n;
                let y = (cy + n * 2 + dy - 2) % n;
                self.slot[y * n + x].is_none_or(|s| toroidal_distance_squared(p, samples[s]) >= r2)
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::min_distance;

    #[test]
    fn samples_keep_their_distance_across_the_wrap() {
        for (radius, seed) in [(0.05, 1), (0.027, 2), (0.3, 3)] {
            let s = poisson_disk(radius, seed).expect("valid radius");
            assert!(s.len() > 1);
            assert!(s.iter().flatten().all(|x| (0.0..1.0).contains(x)));
            // Checked independently of the grid: every pair, brute force.
            assert!(min_distance(&s) >= radius * (1.0 - 1e-5), "radius {radius}");
        }
    }

    #[test]
    fn sampling_is_maximal_enough() {
        // Maximal Poisson-disk sets in the plane hold about 0.7/r² points.
        let r = 0.027;
        let n = poisson_disk(r, 5).expect("valid radius").len() as f32;
        let expected = 0.7 / (r * r);
        assert!(
            (n / expected - 1.0).abs() < 0.15,
            "{n} points, about {expected} expected"
        );
    }

    #[test]
    fn deterministic_per_seed() {
        assert_eq!(poisson_disk(0.05, 9), poisson_disk(0.05, 9));
        assert_ne!(poisson_disk(0.05, 9), poisson_disk(0.05, 10));
    }

    #[test]
    fn bad_radius_is_named() {
        for r in [0.0, -1.0, 0.5, 1e-4, f32::NAN] {
            let err = poisson_disk(r, 0).unwrap_err();
            assert!(matches!(err, PoissonError::Radius(_)));
            assert!(err.to_string().contains("radius"));
        }
    }
}
