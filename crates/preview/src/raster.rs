//! Triangle rasterization with a depth buffer: edge functions over each triangle's pixel
//! box, near-plane clipping for perspective views, per-pixel interpolated normals.

use crate::camera::{ScreenPoint, View};
use glam::DVec3;
use sprig_scene::Vec3;
use sprig_scene::vector::{f64x3, uv_derivatives};

/// A vertex to rasterize: world position and shading normal.
pub use sprig_scene::tessellate::Vertex;

/// The frame being drawn: colour and depth per pixel.
pub struct Frame {
    pub width: usize,
    pub height: usize,
    pub color: Vec<[f32; 3]>,
    pub depth: Vec<f32>,
}

impl Frame {
    pub fn new(width: usize, height: usize, background: [f32; 3]) -> Frame {
        Frame {
            width,
            height,
            color: vec![background; width * height],
            depth: vec![f32::INFINITY; width * height],
        }
    }
}

/// What the shader of a pixel gets.
pub struct Fragment {
    pub position: Vec3,
    pub normal: Vec3,
    /// The geometric normal of the triangle (from its vertex order).
    pub face_normal: Vec3,
    /// The triangle faces the viewer with its front (vertex order counter-clockwise on
    /// screen).
    pub front_facing: bool,
    /// Texture coordinates, and the triangle's derivatives of position by them (zero
    /// without a texture space).
    pub uv: [f32; 2],
    pub dpdu: Vec3,
    pub dpdv: Vec3,
}

fn face_normal(t: &[Vertex; 3]) -> Vec3 {
    let [a, b, c] = t.map(|v| f64x3(v.position));
    let n = (b - a).cross(c - a);
    (n / n.length().max(1e-30)).as_vec3().into()
}

/// The point with barycentric weights `w`.
fn lerp3(p: [Vec3; 3], w: [f64; 3]) -> Vec3 {
    let [a, b, c] = p.map(f64x3);
    (a * w[0] + b * w[1] + c * w[2]).as_vec3().into()
}

/// Draws one triangle; `shade` gives the colour of each covered pixel.
pub fn triangle(
    frame: &mut Frame,
    view: &View,
    tri: [Vertex; 3],
    shade: &mut dyn FnMut(&Fragment) -> [f32; 3],
) {
    let cam = tri.map(|v| view.camera_space(v.position));
    if view.is_perspective() && cam.iter().any(|c| c[2] < view.near) {
        clip_near(frame, view, tri, cam, shade);
        return;
    }
    let (Some(a), Some(b), Some(c)) = (
        view.project_camera(cam[0]),
        view.project_camera(cam[1]),
        view.project_camera(cam[2]),
    ) else {
        return;
    };
    fill(frame, view.is_perspective(), [a, b, c], tri, shade);
}

/// Splits a triangle crossing the near plane into the part in front of it.
fn clip_near(
    frame: &mut Frame,
    view: &View,
    tri: [Vertex; 3],
    cam: [DVec3; 3],
    shade: &mut dyn FnMut(&Fragment) -> [f32; 3],
) {
    let near = view.near * 1.0001;
    let mut poly: Vec<(Vertex, DVec3)> = Vec::with_capacity(4);
    for i in 0..3 {
        let (p, q) = ((tri[i], cam[i]), (tri[(i + 1) % 3], cam[(i + 1) % 3]));
        let (pin, qin) = (p.1[2] >= near, q.1[2] >= near);
        if pin {
            poly.push(p);
        }
        if pin != qin {
            let t = (near - p.1[2]) / (q.1[2] - p.1[2]);
            let mix = |a: Vec3, b: Vec3| -> Vec3 {
                let a = f64x3(a);
                (a + (f64x3(b) - a) * t).as_vec3().into()
            };
            let c = p.1 + (q.1 - p.1) * t;
            poly.push((
                Vertex {
                    position: mix(p.0.position, q.0.position),
                    normal: mix(p.0.normal, q.0.normal),
                    uv: [0, 1]
                        .map(|k| (p.0.uv[k] as f64 + (q.0.uv[k] - p.0.uv[k]) as f64 * t) as f32),
                },
                c,
            ));
        }
    }
    for k in 1..poly.len().saturating_sub(1) {
        let vs = [poly[0], poly[k], poly[k + 1]];
        let s = vs.map(|(_, c)| view.project_camera(c));
        if let [Some(a), Some(b), Some(c)] = s {
            fill(frame, true, [a, b, c], vs.map(|(v, _)| v), shade);
        }
    }
}

fn fill(
    frame: &mut Frame,
    perspective: bool,
    s: [ScreenPoint; 3],
    tri: [Vertex; 3],
    shade: &mut dyn FnMut(&Fragment) -> [f32; 3],
) {
    let area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    // Screen y points down, so a counter-clockwise triangle in the world has negative area.
    let front_facing = area < 0.0;
    let face = face_normal(&tri);
    let (dpdu, dpdv) = uv_derivatives(
        &tri.map(|v| glam::Vec3::from(v.position)),
        &tri.map(|v| glam::Vec2::from(v.uv)),
    );
    let min_x = s
        .iter()
        .map(|p| p.x)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let max_x = s
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min(frame.width as f64 - 1.0);
    let min_y = s
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let max_y = s
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min(frame.height as f64 - 1.0);
    if max_x < 0.0 || max_y < 0.0 {
        return;
    }
    let (max_x, max_y) = (max_x as usize, max_y as usize);
    // Faces seen from behind lose against faces seen from the front at the same depth, so
    // the front and back faces of a two-sided surface do not fight.
    let bias = if front_facing { 0.0 } else { 1e-5 };
    let inv_depth = s.map(|p| 1.0 / p.depth.max(1e-12));
    for y in min_y..=max_y {
        let py = y as f64 + 0.5;
        for x in min_x..=max_x {
            let px = x as f64 + 0.5;
            let w0 = ((s[1].x - px) * (s[2].y - py) - (s[2].x - px) * (s[1].y - py)) / area;
            let w1 = ((s[2].x - px) * (s[0].y - py) - (s[0].x - px) * (s[2].y - py)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            // Perspective-correct weights.
            let w = if perspective {
                let q = [w0 * inv_depth[0], w1 * inv_depth[1], w2 * inv_depth[2]];
                let sum = q[0] + q[1] + q[2];
                [q[0] / sum, q[1] / sum, q[2] / sum]
            } else {
                [w0, w1, w2]
            };
            let depth = (w[0] * s[0].depth + w[1] * s[1].depth + w[2] * s[2].depth) as f32;
            let depth = depth * (1.0 + bias as f32) + bias as f32;
            let i = y * frame.width + x;
            if depth >= frame.depth[i] {
                continue;
            }
            let uv = [0, 1].map(|k| {
                (w[0] * tri[0].uv[k] as f64
                    + w[1] * tri[1].uv[k] as f64
                    + w[2] * tri[2].uv[k] as f64) as f32
            });
            let frag = Fragment {
                position: lerp3(tri.map(|v| v.position), w),
                normal: lerp3(tri.map(|v| v.normal), w),
                face_normal: face,
                front_facing,
                uv,
                dpdu: dpdu.into(),
                dpdv: dpdv.into(),
            };
            frame.depth[i] = depth;
            frame.color[i] = shade(&frag);
        }
    }
}

/// A one-pixel line on top of everything (wireframe).
pub fn line(frame: &mut Frame, a: ScreenPoint, b: ScreenPoint, color: [f32; 3]) {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let steps = dx.abs().max(dy.abs()).ceil().clamp(1.0, 100_000.0) as usize;
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (x, y) = (a.x + dx * t, a.y + dy * t);
        if x >= 0.0 && y >= 0.0 && (x as usize) < frame.width && (y as usize) < frame.height {
            let i = y as usize * frame.width + x as usize;
            frame.color[i] = color;
        }
    }
}
