//! The few vector operations sprig needs that glam does not have in the form it needs. All
//! other vector arithmetic is glam's (`Vec3` where a renderer or file wants f32, `DVec3`
//! for geometry), whose operations already round as cpfg's C code does: dot products are
//! summed x + y + z, cross products are the textbook formula, `normalize` multiplies by
//! the reciprocal of the length (cpfg's turtle normalises so). What differs is here, so
//! that the turtle's positions, written back into strings by `?P`, keep cpfg's last digit,
//! with the conversions between the scene's f32 arrays and f64 geometry.

use glam::{DVec3, Vec2, Vec3};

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

/// The "turn pair" of cpfg's rotations: A' = cA + sB, B' = cB − sA (with the old A).
pub fn turn(a: &mut DVec3, b: &mut DVec3, s: f64, c: f64) {
    let old_a = *a;
    *a = old_a * c + *b * s;
    *b = *b * c + old_a * -s;
}

/// A quaternion (w, x, y, z), with cpfg's products (glam's `DQuat` rotates the other way
/// and rounds differently).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quat {
    pub w: f64,
    pub v: DVec3,
}

impl Quat {
    pub fn new(w: f64, v: DVec3) -> Self {
        Quat { w, v }
    }

    fn mul(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.v.dot(o.v),
            v: o.v * self.w + self.v * o.w + self.v.cross(o.v),
        }
    }

    fn inverse(self) -> Quat {
        let n = self.w * self.w + self.v.dot(self.v);
        Quat {
            w: self.w / n,
            v: self.v * (-1.0 / n),
        }
    }

    /// cpfg's rotation by a quaternion: q⁻¹ (0, v) q — a rotation by minus the angle that
    /// the usual q (0, v) q⁻¹ gives.
    pub fn rotate(self, v: DVec3) -> DVec3 {
        self.inverse().mul(Quat { w: 0.0, v }).mul(self).v
    }
}

/// A triangle's derivatives of position by texture coordinates, (∂p/∂u, ∂p/∂v), from its
/// corners and their uv (zero where the uv are degenerate). For a blade whose u spans it
/// once, |∂p/∂u| is its width (thesis §6.2.1).
pub fn uv_derivatives(p: &[Vec3; 3], uv: &[Vec2; 3]) -> (Vec3, Vec3) {
    let (d1, d2) = (p[1] - p[0], p[2] - p[0]);
    let (t1, t2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = t1.x * t2.y - t1.y * t2.x;
    if det.abs() < 1e-12 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let inv = 1.0 / det;
    ((d1 * t2.y - d2 * t1.y) * inv, (d2 * t1.x - d1 * t2.x) * inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpfg_quaternion_rotation_direction() {
        let h = std::f64::consts::FRAC_PI_4;
        let q = Quat::new(h.cos(), DVec3::new(0.0, 0.0, h.sin()));
        let r = q.rotate(DVec3::X);
        assert!((r.x).abs() < 1e-12 && (r.y + 1.0).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn turn_pair_rotates() {
        let (mut a, mut b) = (DVec3::X, DVec3::Y);
        turn(&mut a, &mut b, 1.0, 0.0);
        assert_eq!(a, DVec3::Y);
        assert_eq!(b, -DVec3::X);
    }

    #[test]
    fn unit_divides_and_keeps_zero() {
        let v = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(v.unit(), v / v.length());
        assert_eq!(DVec3::ZERO.unit(), DVec3::ZERO);
        assert_eq!(Vec3::ZERO.unit(), Vec3::ZERO);
    }
}
