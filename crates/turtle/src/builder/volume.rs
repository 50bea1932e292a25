//! cpfg's view volume (cpfg-view notes §3.3): the box starts inverted, min = (1,1,1) and
//! max = (0,0,0), and each point updates min or else max per axis. The first point (the
//! turtle's start) therefore always lies inside, and parallel views frame exactly what cpfg
//! frames.

use glam::DVec3;
use sprig_scene::Bounds;

#[derive(Debug, Clone, Copy)]
pub(super) struct ViewVolume {
    min: DVec3,
    max: DVec3,
    any: bool,
}

impl Default for ViewVolume {
    fn default() -> Self {
        ViewVolume {
            min: DVec3::ONE,
            max: DVec3::ZERO,
            any: false,
        }
    }
}

impl ViewVolume {
    pub(super) fn add(&mut self, p: DVec3) {
        self.any = true;
        for (k, x) in p.to_array().into_iter().enumerate() {
            if !x.is_finite() {
                continue;
            }
            if x < self.min[k] {
                self.min[k] = x;
            } else if x > self.max[k] {
                self.max[k] = x;
            }
        }
    }

    /// The box; empty when nothing was recorded.
    pub(super) fn bounds(&self) -> Bounds {
        if !self.any {
            return Bounds::default();
        }
        Bounds {
            min: self.min.as_vec3().into(),
            max: self.max.as_vec3().into(),
        }
    }
}
