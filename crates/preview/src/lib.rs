//! `sprig preview`: a fast software rasterizer, the analogue of cpfg's OpenGL window and
//! the renderer shader files name `OPENGL`. It frames the plant as cpfg does, follows the
//! view file's render mode (unlit colours, flat or smooth lighting with the view file's
//! lights), colours faces from the colormap or material table, draws lines with their
//! width (pixels, ribbons or tubes, as the line style says), optionally as wireframe, with
//! supersampling.

pub mod camera;
pub mod raster;
pub mod shade;

use camera::View;
use glam::DVec3;
use raster::{Frame, Vertex};
use sprig_scene::tessellate;
use sprig_scene::vector::f64x3;
use sprig_scene::{AppearanceId, LineStyle, MeshKind, RenderMode, Scene, Side, Vec3};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// Flat colours, no light (cpfg's `filled`, `interpolated`, `fast`).
    Unlit,
    /// Lit, one normal per triangle (`flat`).
    Flat,
    /// Lit, normals interpolated across triangles (`shaded`, `shadows`).
    Smooth,
}

/// A shading name that is not `unlit`, `flat` or `smooth`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}`: use unlit, flat or smooth")]
pub struct UnknownShading(pub String);

/// `unlit`, `flat` or `smooth`.
impl std::str::FromStr for Shading {
    type Err = UnknownShading;
    fn from_str(s: &str) -> Result<Shading, UnknownShading> {
        match s {
            "unlit" => Ok(Shading::Unlit),
            "flat" => Ok(Shading::Flat),
            "smooth" => Ok(Shading::Smooth),
            _ => Err(UnknownShading(s.into())),
        }
    }
}

#[derive(Debug, Clone)]
pub struct Options {
    pub width: u32,
    pub height: u32,
    /// `None`: as the scene's render mode says.
    pub shading: Option<Shading>,
    /// Draw triangle edges only.
    pub wireframe: bool,
    /// Samples per pixel along each axis (2 gives 4 samples a pixel).
    pub supersample: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            width: 800,
            height: 800,
            shading: None,
            wireframe: false,
            supersample: 2,
        }
    }
}

/// The most memory a preview's samples may take (colour and depth, 16 bytes a sample).
pub const MAX_SAMPLE_BYTES: u64 = 8 << 30;

impl Options {
    /// Whether the preview can be drawn: supersampling 1 to 4, and samples within
    /// [`MAX_SAMPLE_BYTES`] (a 16384² preview at 4×4 would need 64 GiB).
    pub fn check(&self) -> Result<(), String> {
        if !(1..=4).contains(&self.supersample) {
            return Err(format!(
                "the supersampling is 1 to 4 samples along each axis, not {}",
                self.supersample
            ));
        }
        let ss = self.supersample as u64;
        let bytes = self.width as u64 * ss * self.height as u64 * ss * 16;
        if bytes > MAX_SAMPLE_BYTES {
            return Err(format!(
                "a {}x{} preview supersampled {ss}x{ss} needs {:.1} GiB for its samples, more \
                 than the {} GiB allowed; lower the size or the supersampling",
                self.width,
                self.height,
                bytes as f64 / (1u64 << 30) as f64,
                MAX_SAMPLE_BYTES >> 30
            ));
        }
        Ok(())
    }
}

/// The shading a render mode asks for. Without a colour table, unlit modes would show
/// grey silhouettes, so such scenes are lit.
pub fn shading_for(scene: &Scene) -> Shading {
    match scene.render_mode {
        RenderMode::Flat => Shading::Flat,
        RenderMode::Shaded | RenderMode::Shadows => Shading::Smooth,
        _ if scene.colors.is_empty() => Shading::Smooth,
        _ => Shading::Unlit,
    }
}

/// Sides of the polygons of tubes, spheres and discs.
const ROUND_SIDES: usize = 12;

/// Renders the scene to an RGB image (sRGB, 8 bits). Callers check the options first
/// ([`Options::check`]); supersampling is clamped to 1–4 here.
pub fn render(scene: &Scene, opts: &Options) -> image::RgbImage {
    let ss = opts.supersample.clamp(1, 4);
    let (w, h) = (opts.width.max(1) * ss, opts.height.max(1) * ss);
    let view = View::new(&scene.camera, &scene.view_volume, w, h);
    let mut frame = Frame::new(w as usize, h as usize, scene.background);
    let shading = opts.shading.unwrap_or_else(|| shading_for(scene));
    let wireframe = opts.wireframe || scene.render_mode == RenderMode::Wireframe;
    let shader = shade::Shader::new(scene, shading);
    let unlit = shader.with_shading(Shading::Unlit);
    triangles(scene, &view, ss, &mut |t: &Triangle| {
        let look = scene
            .appearances
            .get(t.appearance as usize)
            .copied()
            .unwrap_or_default();
        let shader = if t.lit { &shader } else { &unlit };
        if wireframe {
            let p = t.vertices.map(|v| view.project(v.position));
            let c = scene.colors.get(look.color).diffuse;
            for k in 0..3 {
                if let (Some(a), Some(b)) = (p[k], p[(k + 1) % 3]) {
                    raster::line(&mut frame, a, b, c);
                }
            }
            return;
        }
        raster::triangle(&mut frame, &view, t.vertices, &mut |frag| {
            shader.shade(frag, &look, t.side, t.surface, &view)
        });
    });
    downsample(&frame, opts.width.max(1), opts.height.max(1), ss)
}

/// A triangle as the preview draws it: a mesh's, or one of the triangles lines, spheres,
/// discs and hairs are drawn with.
#[derive(Debug, Clone, Copy)]
pub struct Triangle {
    pub vertices: [Vertex; 3],
    pub appearance: AppearanceId,
    pub side: Side,
    /// Lit (`false`: pixel lines and hairs, always drawn in their flat colour).
    pub lit: bool,
    /// A bicubic surface's (colormaps light them with their own rule).
    pub surface: bool,
    /// A hair's ribbon: the hair's unit tangent there (the GPU viewer shades hairs by
    /// it; the preview draws them flat).
    pub hair_tangent: Option<Vec3>,
    /// Whether the mesh holds its twin, the other side's face over the same corners
    /// (`Mesh::twins`): the GPU viewer draws the front face from both sides instead of
    /// the two (the preview draws both).
    pub twin: bool,
    /// For a mesh's triangle: the mesh (counted in the order [`surfaces`] gives them) and
    /// its corners' vertex indices, so that the GPU viewer can share vertices between
    /// triangles; `None` for triangles made here (lines, spheres, discs, hair ribbons).
    pub mesh_corners: Option<(u32, [u32; 3])>,
}

/// Every triangle the preview draws of the scene, in drawing order, for `view` (lines drawn
/// as ribbons face it, and discs that face the viewer) with `ss` samples along each axis a
/// pixel (pixel lines are as wide as `ss` samples a pixel). The GPU viewer draws the same.
pub fn triangles(scene: &Scene, view: &View, ss: u32, out: &mut dyn FnMut(&Triangle)) {
    surfaces(scene, view, ss, out);
    hair_segments(scene, &mut |h: &HairSegment| hair_ribbon(view, h, out));
}

/// The triangles of [`triangles`] but the hairs': meshes, lines, spheres, discs.
pub fn surfaces(scene: &Scene, view: &View, ss: u32, out: &mut dyn FnMut(&Triangle)) {
    for (m, mesh) in scene.world_meshes().enumerate() {
        let patch = mesh.kind == MeshKind::Patch;
        let twins = mesh.twins();
        for (i, t) in mesh.triangles.iter().enumerate() {
            let mut tri = [Vertex {
                position: [0.0; 3],
                normal: [0.0; 3],
                uv: [0.0; 2],
            }; 3];
            for (k, v) in tri.iter_mut().enumerate() {
                *v = Vertex {
                    position: mesh.positions[t[k] as usize],
                    normal: mesh.corner_normal(i, k),
                    uv: mesh.uvs.get(t[k] as usize).copied().unwrap_or_default(),
                };
            }
            out(&Triangle {
                vertices: tri,
                appearance: mesh.appearances[i],
                side: mesh.sides[i],
                lit: true,
                surface: patch,
                hair_tangent: None,
                twin: twins[i],
                // Meshes are far fewer than u32::MAX (each holds at least one triangle).
                mesh_corners: Some((m as u32, *t)),
            });
        }
    }
    let mut tris = Vec::new();
    for l in &scene.lines {
        tris.clear();
        let lit = match scene.line_style {
            LineStyle::Cylinder => {
                tessellate::cylinder(
                    l.start,
                    l.end,
                    l.width_start / 2.0,
                    l.width_end / 2.0,
                    ROUND_SIDES,
                    &mut tris,
                );
                true
            }
            LineStyle::Polygon => {
                ribbon(
                    view,
                    l.start,
                    l.end,
                    l.width_start,
                    l.width_end,
                    false,
                    &mut tris,
                );
                true
            }
            LineStyle::Pixel => {
                let (a, b) = (l.width_start * ss as f32, l.width_end * ss as f32);
                ribbon(view, l.start, l.end, a, b, true, &mut tris);
                false
            }
        };
        for t in &tris {
            out(&Triangle {
                vertices: *t,
                appearance: l.appearance,
                side: Side::Front,
                lit,
                surface: false,
                hair_tangent: None,
                twin: false,
                mesh_corners: None,
            });
        }
    }
    for s in &scene.spheres {
        tris.clear();
        tessellate::sphere(s.center, s.radius, ROUND_SIDES / 2, ROUND_SIDES, &mut tris);
        for t in &tris {
            out(&Triangle {
                vertices: *t,
                appearance: s.appearance,
                side: Side::Front,
                lit: true,
                surface: false,
                hair_tangent: None,
                twin: false,
                mesh_corners: None,
            });
        }
    }
    for d in &scene.discs {
        tris.clear();
        let normal = if d.facing_viewer {
            view.to_eye(d.center).as_vec3().into()
        } else {
            d.normal
        };
        tessellate::disc(d.center, normal, d.radius, 2 * ROUND_SIDES, &mut tris);
        for t in &tris {
            out(&Triangle {
                vertices: *t,
                appearance: d.appearance,
                side: Side::Front,
                lit: true,
                surface: false,
                hair_tangent: None,
                twin: false,
                mesh_corners: None,
            });
        }
    }
}

/// A straight piece of a hair (thesis §7.2.2), between two of its vertices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairSegment {
    pub from: Vec3,
    pub to: Vec3,
    /// The hair's radius at `from` and at `to`.
    pub radii: [f32; 2],
    pub appearance: AppearanceId,
}

impl HairSegment {
    /// The unit direction from `from` to `to` (None for a segment of no length).
    pub fn tangent(&self) -> Option<Vec3> {
        let t = glam::Vec3::from(self.to) - glam::Vec3::from(self.from);
        (t.length() > 0.0).then(|| (t / t.length()).into())
    }
}

/// Every segment of every hair, hair after hair, root to tip.
pub fn hair_segments(scene: &Scene, out: &mut dyn FnMut(&HairSegment)) {
    for h in &scene.hairs {
        let Some(t) = scene.hair_templates.get(h.template as usize) else {
            continue;
        };
        let points: Vec<(Vec3, f32)> = h.vertices(t).map(|(p, r)| (p.into(), r)).collect();
        for w in points.windows(2) {
            let ((from, r0), (to, r1)) = (w[0], w[1]);
            out(&HairSegment {
                from,
                to,
                radii: [r0, r1],
                appearance: h.appearance,
            });
        }
    }
}

/// A hair segment as the preview draws it: a ribbon facing the viewer, as wide as the
/// hair (thinner than a pixel, it covers part of the pixels' samples, so the
/// supersampling gives the soft lines cpfg's antialiasing does), two triangles.
pub fn hair_ribbon(view: &View, h: &HairSegment, out: &mut dyn FnMut(&Triangle)) {
    let mut tris = Vec::new();
    let [r0, r1] = h.radii;
    ribbon(view, h.from, h.to, 2.0 * r0, 2.0 * r1, false, &mut tris);
    let hair_tangent = h.tangent();
    for t in &tris {
        out(&Triangle {
            vertices: *t,
            appearance: h.appearance,
            side: Side::Front,
            lit: false,
            surface: false,
            hair_tangent,
            twin: false,
            mesh_corners: None,
        });
    }
}

/// A flat ribbon from `p` to `q` facing the viewer, `w0` and `w1` wide: world units, or
/// pixels when `pixels` (cpfg's pixel lines, at least one pixel wide).
fn ribbon(
    view: &View,
    p: Vec3,
    q: Vec3,
    w0: f32,
    w1: f32,
    pixels: bool,
    out: &mut Vec<[Vertex; 3]>,
) {
    let (a, b) = (f64x3(p), f64x3(q));
    let e = view.to_eye(((glam::Vec3::from(p) + glam::Vec3::from(q)) / 2.0).into());
    let side = (b - a).cross(e);
    let n = side.length();
    if n < 1e-30 {
        return;
    }
    let side = side / n;
    let half = |w: f32, at: Vec3| {
        if pixels {
            (w.max(1.0) as f64) / 2.0 / view.pixels_per_unit(view.camera_space(at))
        } else {
            w as f64 / 2.0
        }
    };
    let (h0, h1) = (half(w0, p), half(w1, q));
    let at = |c: DVec3, h: f64, s: f64| Vertex {
        position: (c + side * h * s).as_vec3().into(),
        normal: e.as_vec3().into(),
        uv: [0.0; 2],
    };
    let (ends, halves) = ([a, b], [h0, h1]);
    out.extend(RIBBON_CORNERS.map(|t| t.map(|(end, s)| at(ends[end], halves[end], s as f64))));
}

/// The corners of a ribbon's two triangles: which end of it (0: `p`, 1: `q`) and to which
/// side (−1 or 1, times the side vector). The GPU viewer widens hair segments so.
pub const RIBBON_CORNERS: [[(usize, f32); 3]; 2] = [
    [(0, -1.0), (0, 1.0), (1, 1.0)],
    [(0, -1.0), (1, 1.0), (1, -1.0)],
];

/// Averages `ss`×`ss` samples per pixel and encodes sRGB.
pub fn downsample(frame: &Frame, w: u32, h: u32, ss: u32) -> image::RgbImage {
    let mut img = image::RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for dy in 0..ss {
                for dx in 0..ss {
                    let i = ((y * ss + dy) * frame.width as u32 + x * ss + dx) as usize;
                    for (a, c) in acc.iter_mut().zip(frame.color[i]) {
                        *a += c;
                    }
                }
            }
            let n = (ss * ss) as f32;
            let px = acc.map(|c| (linear_to_srgb(c / n) * 255.0 + 0.5).clamp(0.0, 255.0) as u8);
            img.put_pixel(x, y, image::Rgb(px));
        }
    }
    img
}

fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Peak signal-to-noise ratio of two 8-bit RGB images over their channels, in dB
/// (infinite where they are equal; `None` where their sizes differ): how golden images
/// and the GPU viewer's screenshots are compared with the preview's, never byte for byte.
pub fn psnr(a: &image::RgbImage, b: &image::RgbImage) -> Option<f64> {
    if a.dimensions() != b.dimensions() {
        return None;
    }
    let n = a.as_raw().len().max(1) as f64;
    let sum: f64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum();
    if sum == 0.0 {
        return Some(f64::INFINITY);
    }
    Some(10.0 * (255.0f64 * 255.0 / (sum / n)).log10())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psnr_is_infinite_for_equal_images_and_falls_with_noise() {
        let a = image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 30]));
        assert_eq!(psnr(&a, &a), Some(f64::INFINITY));
        let mut b = a.clone();
        b.put_pixel(0, 0, image::Rgb([10, 20, 30 + 51]));
        // MSE = 51² / 48: PSNR = 10 log10(255² · 48 / 51²) = 30.79 dB.
        let p = psnr(&a, &b).unwrap_or(0.0);
        assert!((p - 30.79).abs() < 0.01, "{p}");
        assert_eq!(psnr(&a, &image::RgbImage::new(2, 2)), None);
    }

    #[test]
    fn previews_beyond_the_memory_budget_are_refused() {
        let ok = Options::default();
        assert!(ok.check().is_ok());
        let huge = Options {
            width: 16384,
            height: 16384,
            supersample: 4,
            ..Options::default()
        };
        let e = huge.check().unwrap_err();
        assert!(
            e.contains("64.0 GiB") && e.contains("lower the size"),
            "{e}"
        );
        let e = Options {
            supersample: 100,
            ..Options::default()
        }
        .check()
        .unwrap_err();
        assert!(e.contains("1 to 4") && e.contains("100"), "{e}");
    }

    #[test]
    fn shadings_parse_by_name() {
        assert_eq!("unlit".parse(), Ok(Shading::Unlit));
        assert_eq!("flat".parse(), Ok(Shading::Flat));
        assert_eq!("smooth".parse(), Ok(Shading::Smooth));
        let e = "Smooth".parse::<Shading>().unwrap_err();
        assert_eq!(e.to_string(), "`Smooth`: use unlit, flat or smooth");
    }
}
