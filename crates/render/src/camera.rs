//! Camera rays from the view file's camera (cpfg-view notes §3): perspective with the
//! vertical viewing angle, or parallel framed on the view volume as cpfg frames it.

use crate::math::Vec3;
use sprig_scene::{Bounds, Camera, Projection};

#[derive(Debug, Clone, Copy)]
pub struct RayCamera {
    origin: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    perspective: bool,
    /// Half extents of the image plane at distance 1 (perspective) or in world units
    /// (parallel), and the window's centre (parallel).
    half: (f32, f32),
    centre: (f32, f32),
    /// Parallel rays start this far behind the eye, so that nothing is clipped.
    back: f32,
    width: f32,
    height: f32,
}

impl RayCamera {
    pub fn new(c: &Camera, volume: &Bounds, scene: &Bounds, width: u32, height: u32) -> RayCamera {
        let (r, u, f) = c.basis();
        let (w, h) = (width as f32, height as f32);
        let aspect = h / w;
        let (perspective, half, centre) = match c.projection {
            Projection::Perspective => {
                let t = (c.fov.clamp(0.01, 179.0).to_radians() / 2.0).tan();
                (true, (t / aspect, t), (0.0, 0.0))
            }
            Projection::Parallel => {
                let [cx, cy, hw, hh] = c.parallel_window(volume, aspect);
                (false, (hw, hh), (cx, cy))
            }
        };
        let eye = Vec3::from(c.eye);
        let back = if scene.is_empty() {
            0.0
        } else {
            (Vec3::from(scene.center()) - eye).length() + scene.diagonal()
        };
        RayCamera {
            origin: eye,
            right: Vec3::from(r),
            up: Vec3::from(u),
            forward: Vec3::from(f),
            perspective,
            half,
            centre,
            back,
            width: w,
            height: h,
        }
    }

    /// The camera magnified by `zoom` about the image centre, then its image moved by
    /// `shift` pixels (right, down), as `sprig_preview::camera::View::zoomed` moves a
    /// viewer's image: so that a render of a viewer's zoomed and panned view shows what
    /// its window shows. A perspective camera's image plane moves off its axis (the eye
    /// and the direction stay), a parallel camera's window moves. (The Mitsuba writer
    /// takes perspective cameras as centred: it is given the view file's.)
    pub fn zoomed(mut self, zoom: f64, shift: [f64; 2]) -> RayCamera {
        let zoom = if zoom.is_finite() && zoom > 0.0 {
            zoom as f32
        } else {
            1.0
        };
        self.half = (self.half.0 / zoom, self.half.1 / zoom);
        // Image-plane units a pixel spans (the same along both axes).
        let unit = 2.0 * self.half.1 / self.height.max(1.0);
        self.centre = (
            self.centre.0 - shift[0] as f32 * unit,
            self.centre.1 + shift[1] as f32 * unit,
        );
        self
    }

    /// A pixel's ray cone (Amanatidis et al. 2019): its width at the camera and its spread
    /// per unit of distance (a perspective camera's pixel angle; parallel rays keep the
    /// pixel's width).
    pub fn pixel_cone(&self) -> (f32, f32) {
        let per_pixel = 2.0 * self.half.1 / self.height.max(1.0);
        if self.perspective {
            (0.0, per_pixel)
        } else {
            (per_pixel, 0.0)
        }
    }

    /// The ray through film position (x, y), in pixels from the top left.
    pub fn ray(&self, x: f32, y: f32) -> (Vec3, Vec3) {
        let sx = 2.0 * x / self.width - 1.0;
        let sy = 1.0 - 2.0 * y / self.height;
        if self.perspective {
            let d = self.forward
                + self.right * (self.centre.0 + sx * self.half.0)
                + self.up * (self.centre.1 + sy * self.half.1);
            (self.origin, d.normalize())
        } else {
            let o = self.origin
                + self.right * (self.centre.0 + sx * self.half.0)
                + self.up * (self.centre.1 + sy * self.half.1)
                - self.forward * self.back;
            (o, self.forward)
        }
    }

    /// World size of a pixel at distance `d` along the view (for lines `pixels` wide).
    pub fn pixel_size(&self, d: f32) -> f32 {
        if self.perspective {
            2.0 * self.half.1 * d.max(0.0) / self.height
        } else {
            2.0 * self.half.1 / self.height
        }
    }

    pub fn eye(&self) -> Vec3 {
        self.origin
    }

    pub fn up(&self) -> Vec3 {
        self.up
    }

    pub fn right(&self) -> Vec3 {
        self.right
    }

    pub fn is_perspective(&self) -> bool {
        self.perspective
    }

    /// Perspective: the vertical field of view in degrees.
    pub fn fov_y(&self) -> f32 {
        2.0 * self.half.1.atan().to_degrees()
    }

    /// Parallel: the window's centre (camera units) and half extents; perspective: the
    /// image plane's centre and half extents at distance 1 (centred unless
    /// [`RayCamera::zoomed`] moved it).
    pub fn window(&self) -> ((f32, f32), (f32, f32)) {
        (self.centre, self.half)
    }

    /// Parallel: how far behind the eye rays start.
    pub fn back(&self) -> f32 {
        self.back
    }

    pub fn forward(&self) -> Vec3 {
        self.forward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perspective_and_parallel_rays() {
        let cam = Camera {
            eye: [0.0, 0.0, 10.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            projection: Projection::Perspective,
            fov: 90.0,
            ..Camera::default()
        };
        let b = Bounds {
            min: [-1.0; 3],
            max: [1.0; 3],
        };
        let rc = RayCamera::new(&cam, &b, &b, 200, 100);
        let (o, d) = rc.ray(100.0, 50.0);
        assert_eq!(o, Vec3::new(0.0, 0.0, 10.0));
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        // The top edge at 45° up.
        let (_, d) = rc.ray(100.0, 0.0);
        assert!((d.y - d.z.abs()).abs() < 1e-5, "{d:?}");
        let par = RayCamera::new(
            &Camera {
                projection: Projection::Parallel,
                ..cam
            },
            &b,
            &b,
            100,
            100,
        );
        // The box ±1 fills the view: the corner pixel's ray passes x = −1, y = 1.
        let (o, d) = par.ray(0.0, 0.0);
        assert!((o.x + 1.0).abs() < 1e-5 && (o.y - 1.0).abs() < 1e-5 && o.z > 10.0);
        assert_eq!(d, Vec3::new(0.0, 0.0, -1.0));
        // Pixel cones: 90° over 100 pixels spreads tan 45° · 2 / 100 per unit; the
        // parallel view's 2 units over 100 pixels are 0.02 wide at any distance.
        let (w, s) = rc.pixel_cone();
        assert!(w == 0.0 && (s - 0.02).abs() < 1e-6, "{s}");
        let (w, s) = par.pixel_cone();
        assert!((w - 0.02).abs() < 1e-6 && s == 0.0, "{w}");
    }

    #[test]
    fn zoomed_cameras_magnify_about_the_centre_and_move_by_pixels() {
        let cam = Camera {
            eye: [0.0, 0.0, 10.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            projection: Projection::Perspective,
            fov: 90.0,
            ..Camera::default()
        };
        let b = Bounds {
            min: [-1.0; 3],
            max: [1.0; 3],
        };
        for projection in [Projection::Perspective, Projection::Parallel] {
            let cam = Camera { projection, ..cam };
            let plain = RayCamera::new(&cam, &b, &b, 200, 100);
            // Twice the magnification, the image moved 20 pixels right and 10 down: the
            // pixel 20 right and 10 below the centre looks where the centre looked, and
            // 50 pixels further right where the plain camera's 25 pixels did.
            let z = plain.zoomed(2.0, [20.0, 10.0]);
            let same = |a: (Vec3, Vec3), b: (Vec3, Vec3)| {
                (a.1 - b.1).length() < 1e-5
                    && (a.0.x - b.0.x).abs() < 1e-4
                    && (a.0.y - b.0.y).abs() < 1e-4
            };
            assert!(
                same(z.ray(120.0, 60.0), plain.ray(100.0, 50.0)),
                "{projection:?}"
            );
            assert!(
                same(z.ray(170.0, 60.0), plain.ray(125.0, 50.0)),
                "{projection:?}"
            );
            assert_eq!(
                z.pixel_cone().0 + z.pixel_cone().1,
                (plain.pixel_cone().0 + plain.pixel_cone().1) / 2.0
            );
        }
    }
}
