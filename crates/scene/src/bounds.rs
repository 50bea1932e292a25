//! Axis-aligned bounding boxes.

use crate::Vec3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            min: [f32::INFINITY; 3],
            max: [f32::NEG_INFINITY; 3],
        }
    }
}

impl Bounds {
    pub fn is_empty(&self) -> bool {
        (0..3).any(|k| self.min[k] > self.max[k])
    }

    pub fn extend(&mut self, p: Vec3) {
        for (k, x) in p.into_iter().enumerate() {
            if x.is_finite() {
                self.min[k] = self.min[k].min(x);
                self.max[k] = self.max[k].max(x);
            }
        }
    }

    pub fn extend_points(&mut self, ps: &[Vec3]) {
        for &p in ps {
            self.extend(p);
        }
    }

    pub fn extend_sphere(&mut self, c: Vec3, r: f32) {
        let r = r.abs();
        self.extend([c[0] - r, c[1] - r, c[2] - r]);
        self.extend([c[0] + r, c[1] + r, c[2] + r]);
    }

    pub fn union(&mut self, o: &Bounds) {
        if !o.is_empty() {
            self.extend(o.min);
            self.extend(o.max);
        }
    }

    pub fn center(&self) -> Vec3 {
        [
            (self.min[0] + self.max[0]) / 2.0,
            (self.min[1] + self.max[1]) / 2.0,
            (self.min[2] + self.max[2]) / 2.0,
        ]
    }

    pub fn diagonal(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let d = [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
}
