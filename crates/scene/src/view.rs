//! Camera and lights, as the view file gives them (cpfg manual §8.1.2–8.1.3).

use crate::vector::Unit;
use crate::{Bounds, Color, Vec3};
use glam::Vec3 as V;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    #[default]
    Parallel,
    Perspective,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub projection: Projection,
    /// Vertical field of view in degrees (perspective).
    pub fov: f32,
    /// Height of the view in world units (parallel) when there is nothing to frame.
    pub height: f32,
    /// `scale factor:`: parallel views fit the view volume, then zoom by it.
    pub scale: f32,
    /// `box:` of the view file: frames parallel views instead of the view volume.
    pub view_box: Option<Bounds>,
}

impl Camera {
    /// The camera's right and up vectors (unit), as a look-at matrix builds them.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let f = (V::from(self.target) - V::from(self.eye)).unit();
        let mut r = f.cross(self.up.into());
        if r.dot(r) < 1e-12 {
            r = f.cross(if f.y.abs() < 0.9 { V::Y } else { V::X });
        }
        let r = r.unit();
        (r.into(), r.cross(f).into(), f.into())
    }

    /// cpfg's parallel window (cpfg-view notes §3.3) for an image of aspect `height/width`:
    /// the box's eight corners in camera coordinates, fitted tightly and zoomed out by
    /// 1/scale. Returns (centre x, centre y, half width, half height) in camera units.
    pub fn parallel_window(&self, volume: &Bounds, aspect: f32) -> [f32; 4] {
        let b = self.view_box.unwrap_or(*volume);
        if b.is_empty() {
            let h = self.height / 2.0;
            return [0.0, 0.0, h / aspect.max(1e-6), h];
        }
        let (r, u, _) = self.basis();
        let (r, u, eye) = (V::from(r), V::from(u), V::from(self.eye));
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for c in 0..8 {
            let p = [0, 1, 2].map(|k| if c >> k & 1 == 1 { b.max[k] } else { b.min[k] });
            let d = V::from(p) - eye;
            let xy = [d.dot(r), d.dot(u)];
            for k in 0..2 {
                lo[k] = lo[k].min(xy[k]);
                hi[k] = hi[k].max(xy[k]);
            }
        }
        let (cx, cy) = ((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
        let (sx, sy) = ((hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0);
        let scale = if self.scale > 0.0 { self.scale } else { 1.0 };
        let mut span = sx.max(sy / aspect) / scale;
        if span.is_nan() || span <= 0.0 {
            span = 1.0;
        }
        [cx, cy, span, span * aspect]
    }
}

/// cpfg's render modes (view file `render mode:`): what a preview draws and how it lights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RenderMode {
    Wireframe,
    #[default]
    Filled,
    Flat,
    Interpolated,
    Shaded,
    Fast,
    Shadows,
}

impl RenderMode {
    /// Lit modes: cpfg's index arithmetic (colormaps) or OpenGL lighting (materials).
    pub fn lit(self) -> bool {
        matches!(
            self,
            RenderMode::Flat | RenderMode::Shaded | RenderMode::Shadows
        )
    }
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: [0.0, 0.0, 1.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            projection: Projection::Parallel,
            fov: 45.0,
            height: 2.0,
            scale: 1.0,
            view_box: None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Light travelling along -`towards`: `towards` points from the scene to the light.
    Directional {
        towards: Vec3,
    },
    Point {
        position: Vec3,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        exponent: f32,
        cutoff: f32,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub ambient: Color,
    pub diffuse: Color,
    pub specular: Color,
    /// Constant, linear and quadratic attenuation.
    pub attenuation: [f32; 3],
}
