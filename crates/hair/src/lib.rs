//! Hair generation on plant surfaces (thesis Ch. 7, "Hairs"). Hairs are attached to the
//! generalized cylinders of a plant model and grown from there; this crate starts with
//! the first step, where they are attached (§7.2.1).
//!
//! The thesis places hairs at the "on" elements of Mitchell's point-diffusion texture
//! ([`diffusion::PointDiffusion`]), a blue-noise pattern that is cheap to compute, tiles
//! across its vertical edges, and is then laid over each cylinder segment in scanline
//! fashion and scaled so that density 1 is one hair per unit of surface area (the tiling
//! belongs to the surface code, not here). Two companions judge that choice:
//! [`poisson`], Bridson's Poisson-disk sampling, the usual blue-noise baseline, and
//! [`quality`], the metrics (normalized minimum distance, radial power spectrum) that
//! compare the two with uniform random points.
//!
//! Everything lives in the unit square with wrap-around (toroidal) distance, the space
//! of a texture that tiles.

pub mod diffusion;
pub mod poisson;
pub mod quality;
mod rng;

pub use diffusion::{DEFAULT_SIZE, DiffusionError, PointDiffusion};
pub use poisson::{PoissonError, poisson_disk};
pub use rng::SplitMix64;
