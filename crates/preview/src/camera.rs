//! From world coordinates to pixels, for a parallel or perspective camera.

use sprig_scene::{Camera, Projection, Vec3};

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: V) -> V {
    let l = dot(a, a).sqrt();
    if l == 0.0 {
        a
    } else {
        [a[0] / l, a[1] / l, a[2] / l]
    }
}

fn v(p: Vec3) -> V {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

/// A camera ready to project points.
#[derive(Debug, Clone, Copy)]
pub struct View {
    eye: V,
    right: V,
    up: V,
    /// Unit vector from the eye towards the target.
    forward: V,
    perspective: bool,
    /// Pixels per world unit at distance 1 (perspective) or at any distance (parallel).
    focal: f64,
    width: f64,
    height: f64,
    pub near: f64,
}

/// A point on screen: pixel coordinates and the depth along the view direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenPoint {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
}

impl View {
    pub fn new(c: &Camera, width: u32, height: u32) -> View {
        let eye = v(c.eye);
        let forward = normalize(sub(v(c.target), eye));
        let mut right = cross(forward, v(c.up));
        if dot(right, right) < 1e-20 {
            // Up parallel to the view direction: any perpendicular will do.
            right = cross(
                forward,
                if forward[1].abs() < 0.9 {
                    [0.0, 1.0, 0.0]
                } else {
                    [1.0, 0.0, 0.0]
                },
            );
        }
        let right = normalize(right);
        let up = cross(right, forward);
        let (w, h) = (width as f64, height as f64);
        let (perspective, focal) = match c.projection {
            Projection::Perspective => (true, (h / 2.0) / (c.fov.to_radians() as f64 / 2.0).tan()),
            Projection::Parallel => (false, h / c.height.max(1e-12) as f64),
        };
        View {
            eye,
            right,
            up,
            forward,
            perspective,
            focal,
            width: w,
            height: h,
            near: 1e-4,
        }
    }

    /// The point in camera coordinates (x right, y up, z forward).
    pub fn camera_space(&self, p: Vec3) -> V {
        let d = sub(v(p), self.eye);
        [dot(d, self.right), dot(d, self.up), dot(d, self.forward)]
    }

    /// Camera coordinates to the screen; `None` behind the near plane (perspective).
    pub fn project_camera(&self, c: V) -> Option<ScreenPoint> {
        let (x, y) = if self.perspective {
            if c[2] < self.near {
                return None;
            }
            (c[0] * self.focal / c[2], c[1] * self.focal / c[2])
        } else {
            (c[0] * self.focal, c[1] * self.focal)
        };
        Some(ScreenPoint {
            x: self.width / 2.0 + x,
            y: self.height / 2.0 - y,
            depth: c[2],
        })
    }

    pub fn project(&self, p: Vec3) -> Option<ScreenPoint> {
        self.project_camera(self.camera_space(p))
    }

    pub fn is_perspective(&self) -> bool {
        self.perspective
    }

    /// The direction from a point towards the eye (unit).
    pub fn to_eye(&self, p: Vec3) -> V {
        if self.perspective {
            normalize(sub(self.eye, v(p)))
        } else {
            [-self.forward[0], -self.forward[1], -self.forward[2]]
        }
    }

    /// Pixels covered by a world length at a point (for line widths and discs).
    pub fn pixels_per_unit(&self, c: V) -> f64 {
        if self.perspective {
            self.focal / c[2].max(self.near)
        } else {
            self.focal
        }
    }
}
