//! What the BSDF tests share: stratified points and directions for Monte Carlo checks.

use crate::math::Vec3;
use std::f32::consts::TAU;

/// Owen-scrambled Sobol' points, 2^16 per seed (the crate's limit), seeds changing every
/// 2^16 indices.
pub(crate) fn sobol(i: u32, d: u32, seed: u32) -> f32 {
    sobol_burley::sample(i & 0xffff, d, seed.wrapping_mul(977) + (i >> 16))
}

/// The uniform direction on the sphere at (u, v) ∈ [0, 1)².
pub(crate) fn sphere(u: f32, v: f32) -> Vec3 {
    let z = 2.0 * u - 1.0;
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * (TAU * v).cos(), s * (TAU * v).sin(), z)
}

/// A hair tangent in no special direction.
pub(crate) fn tangent() -> Vec3 {
    Vec3::new(0.3, 0.9, -0.2).normalize()
}
