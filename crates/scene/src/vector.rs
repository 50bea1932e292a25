//! The few vector operations sprig needs that glam does not have in the form it needs. All
//! other vector arithmetic is glam's (`Vec3` where a renderer or file wants f32, `DVec3`
//! for geometry), whose operations already round as cpfg's C code does: dot products are
//! summed x + y + z, cross products are the textbook formula, `normalize` multiplies by
//! the reciprocal of the length (cpfg's turtle normalises so). What differs is here, so
//! that the turtle's positions, written back into strings by `?P`, keep cpfg's last digit,
//! with the conversions between the scene's f32 arrays and f64 geometry.

use glam::{DVec3, Vec3};

/// A scene point (f32) in f64, for geometry.
pub fn f64x3(p: crate::Vec3) -> DVec3 {
    Vec3::from(p).as_dvec3()
}

/// f64 coordinates as the scene keeps them (f32).
pub fn f32x3(v: [f64; 3]) -> crate::Vec3 {
    v.map(|x| x as f32)
}

/// Normalising by division, v / |v| (which differs from glam's v · (1/|v|) in the last
/// bit), leaving a zero vector as it is.
pub trait Unit {
    fn unit(self) -> Self;
}

impl Unit for Vec3 {
    fn unit(self) -> Vec3 {
        let l = self.length();
        if l == 0.0 { self } else { self / l }
    }
}

impl Unit for DVec3 {
    fn unit(self) -> DVec3 {
        let l = self.length();
        if l == 0.0 { self } else { self / l }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_divides_and_keeps_zero() {
        let v = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(v.unit(), v / v.length());
        assert_eq!(DVec3::ZERO.unit(), DVec3::ZERO);
        assert_eq!(Vec3::ZERO.unit(), Vec3::ZERO);
    }
}
