//! From world coordinates to pixels, for a parallel or perspective camera.

use glam::{DMat4, DVec3, DVec4};
use sprig_scene::vector::{Unit, f64x3};
use sprig_scene::{Bounds, Camera, Projection, Vec3};

/// A camera ready to project points.
#[derive(Debug, Clone, Copy)]
pub struct View {
    eye: DVec3,
    right: DVec3,
    up: DVec3,
    /// Unit vector from the eye towards the target.
    forward: DVec3,
    perspective: bool,
    /// Pixels per world unit at distance 1 (perspective) or at any distance (parallel).
    focal: f64,
    /// Camera-space point at the image centre (parallel views framed on the view volume).
    offset: [f64; 2],
    width: f64,
    height: f64,
    /// Pixels the image is moved by (right, down): a viewer's panning.
    shift: [f64; 2],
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
    /// The camera for a `width`×`height` image; parallel views are framed on `volume` (or
    /// the camera's `box:`) as cpfg frames them.
    pub fn new(c: &Camera, volume: &Bounds, width: u32, height: u32) -> View {
        let (right, up, forward) = c.basis();
        let (w, h) = (width as f64, height as f64);
        let (perspective, focal, offset) = match c.projection {
            Projection::Perspective => (
                true,
                (h / 2.0) / (c.fov.clamp(0.01, 179.0).to_radians() as f64 / 2.0).tan(),
                [0.0, 0.0],
            ),
            Projection::Parallel => {
                let [cx, cy, hw, _] = c.parallel_window(volume, (h / w) as f32);
                (
                    false,
                    (w / 2.0) / (hw as f64).max(1e-30),
                    [cx as f64, cy as f64],
                )
            }
        };
        View {
            eye: f64x3(c.eye),
            right: f64x3(right),
            up: f64x3(up),
            forward: f64x3(forward),
            perspective,
            focal,
            offset,
            width: w,
            height: h,
            shift: [0.0, 0.0],
            near: 1e-4,
        }
    }

    /// The view magnified by `zoom` about the image centre, then moved by `shift` pixels
    /// (right, down): a viewer's zoom and pan of the camera's framing.
    pub fn zoomed(mut self, zoom: f64, shift: [f64; 2]) -> View {
        self.focal *= zoom;
        self.shift = [self.shift[0] + shift[0], self.shift[1] + shift[1]];
        self
    }

    /// The point in camera coordinates (x right, y up, z forward).
    pub fn camera_space(&self, p: Vec3) -> DVec3 {
        let d = f64x3(p) - self.eye;
        DVec3::new(d.dot(self.right), d.dot(self.up), d.dot(self.forward))
    }

    /// Camera coordinates to the screen; `None` behind the near plane (perspective).
    pub fn project_camera(&self, c: DVec3) -> Option<ScreenPoint> {
        let (x, y) = if self.perspective {
            if c[2] < self.near {
                return None;
            }
            (c[0] * self.focal / c[2], c[1] * self.focal / c[2])
        } else {
            (
                (c[0] - self.offset[0]) * self.focal,
                (c[1] - self.offset[1]) * self.focal,
            )
        };
        Some(ScreenPoint {
            x: self.width / 2.0 + x + self.shift[0],
            y: self.height / 2.0 - y + self.shift[1],
            depth: c[2],
        })
    }

    pub fn project(&self, p: Vec3) -> Option<ScreenPoint> {
        self.project_camera(self.camera_space(p))
    }

    /// The eye (perspective views).
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// The unit viewing direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// World to clip coordinates as a GPU takes them (x right and y up in −1..1 across
    /// the image, reversed depth: 1 nearest), projecting as [`View::project`] does.
    /// Perspective views put depth 1 at the near plane and 0 at infinity (near/z), so the
    /// GPU clips at the near plane as the rasterizer does; parallel views map camera depths
    /// `depths.0` (nearest) to `depths.1` onto 1 to 0.
    pub fn clip_matrix(&self, depths: (f64, f64)) -> DMat4 {
        let (sx, sy) = (
            self.focal / (self.width / 2.0),
            self.focal / (self.height / 2.0),
        );
        // Rows of the world-to-camera transform.
        let row = |axis: DVec3| DVec4::new(axis.x, axis.y, axis.z, -axis.dot(self.eye));
        let (r, u, f) = (row(self.right), row(self.up), row(self.forward));
        let w = DVec4::new(0.0, 0.0, 0.0, 1.0);
        let mut rows = if self.perspective {
            [r * sx, u * sy, w * self.near, f]
        } else {
            let (near, far) = depths;
            let span = (far - near).max(1e-30);
            [
                (r - w * self.offset[0]) * sx,
                (u - w * self.offset[1]) * sy,
                (w * far - f) / span,
                w,
            ]
        };
        // The shift in clip units (y up), times w so that it survives the division.
        let (dx, dy) = (
            self.shift[0] / (self.width / 2.0),
            -self.shift[1] / (self.height / 2.0),
        );
        rows[0] += rows[3] * dx;
        rows[1] += rows[3] * dy;
        DMat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose()
    }

    pub fn is_perspective(&self) -> bool {
        self.perspective
    }

    /// The direction from a point towards the eye (unit).
    pub fn to_eye(&self, p: Vec3) -> DVec3 {
        if self.perspective {
            (self.eye - f64x3(p)).unit()
        } else {
            -self.forward
        }
    }

    /// The image's width and height in pixels.
    pub fn size(&self) -> (f64, f64) {
        (self.width, self.height)
    }

    /// Pixels covered by a world length at a point (for line widths and discs).
    pub fn pixels_per_unit(&self, c: DVec3) -> f64 {
        if self.perspective {
            self.focal / c[2].max(self.near)
        } else {
            self.focal
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_scene::{Bounds, Camera, Projection};

    /// The clip matrix lands points where `project` puts them, for both projections.
    #[test]
    fn the_clip_matrix_projects_as_project_does() {
        for projection in [Projection::Perspective, Projection::Parallel] {
            let camera = Camera {
                projection,
                eye: [3.0, 2.0, 10.0],
                target: [0.5, 1.0, 0.0],
                ..Camera::default()
            };
            let volume = Bounds {
                min: [-2.0, -1.0, -2.0],
                max: [2.0, 4.0, 2.0],
            };
            let plain = View::new(&camera, &volume, 320, 200);
            for view in [plain, plain.zoomed(1.7, [12.0, -30.0])] {
                let m = view.clip_matrix((5.0, 15.0));
                for p in [[0.0, 0.0, 0.0], [1.0, 3.0, -1.5], [-2.0, 0.5, 1.0]] {
                    let s = view.project(p).unwrap();
                    let c = m * DVec4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
                    let (x, y) = (c.x / c.w, c.y / c.w);
                    let px = (x + 1.0) / 2.0 * 320.0;
                    let py = (1.0 - y) / 2.0 * 200.0;
                    assert!((px - s.x).abs() < 1e-6 && (py - s.y).abs() < 1e-6, "{p:?}");
                    let z = c.z / c.w;
                    assert!(z > 0.0 && z < 1.0, "{projection:?} {p:?}: depth {z}");
                }
            }
        }
    }
}
