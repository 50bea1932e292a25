//! Vectors and quaternions in f64 with the operation order cpfg uses, so that turtle
//! positions agree with cpfg's to the last printed digit.

pub type V3 = [f64; 3];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// Multiplies by the reciprocal of the length, as cpfg normalises.
pub fn normalize(a: V3) -> V3 {
    scale(a, 1.0 / norm(a))
}

/// The "turn pair" of cpfg's rotations: A' = cA + sB, B' = cB − sA (with the old A).
pub fn turn(a: &mut V3, b: &mut V3, s: f64, c: f64) {
    let old_a = *a;
    for k in 0..3 {
        a[k] = c * old_a[k] + s * b[k];
        b[k] = c * b[k] + (-s) * old_a[k];
    }
}

/// A quaternion (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quat {
    pub w: f64,
    pub v: V3,
}

impl Quat {
    pub fn new(w: f64, v: V3) -> Self {
        Quat { w, v }
    }

    fn mul(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - dot(self.v, o.v),
            v: add(
                add(scale(o.v, self.w), scale(self.v, o.w)),
                cross(self.v, o.v),
            ),
        }
    }

    fn inverse(self) -> Quat {
        let n = self.w * self.w + dot(self.v, self.v);
        Quat {
            w: self.w / n,
            v: scale(self.v, -1.0 / n),
        }
    }

    /// cpfg's rotation by a quaternion: q⁻¹ (0, v) q — a rotation by minus the angle that
    /// the usual q (0, v) q⁻¹ gives.
    pub fn rotate(self, v: V3) -> V3 {
        self.inverse().mul(Quat { w: 0.0, v }).mul(self).v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpfg_quaternion_rotation_direction() {
        let h = std::f64::consts::FRAC_PI_4;
        let q = Quat::new(h.cos(), [0.0, 0.0, h.sin()]);
        let r = q.rotate([1.0, 0.0, 0.0]);
        assert!((r[0]).abs() < 1e-12 && (r[1] + 1.0).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn turn_pair_rotates() {
        let (mut a, mut b) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        turn(&mut a, &mut b, 1.0, 0.0);
        assert_eq!(a, [0.0, 1.0, 0.0]);
        assert_eq!(b, [-1.0, 0.0, 0.0]);
    }
}
