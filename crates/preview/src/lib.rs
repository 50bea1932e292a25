//! `sprig preview`: a fast software rasterizer, the analogue of cpfg's OpenGL window and
//! the renderer shader files name `OPENGL`. Flat or smooth shading with the view file's
//! lights, colours from the colormap or material table, lines with their width, optional
//! wireframe, supersampling.

pub mod camera;
pub mod raster;
pub mod shade;

use camera::View;
use raster::{Frame, Vertex};
use sprig_scene::tessellate;
use sprig_scene::{Appearance, AppearanceId, Scene, Side};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// One normal per triangle.
    Flat,
    /// Normals interpolated across triangles.
    Smooth,
}

#[derive(Debug, Clone)]
pub struct Options {
    pub width: u32,
    pub height: u32,
    pub shading: Shading,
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
            shading: Shading::Smooth,
            wireframe: false,
            supersample: 2,
        }
    }
}

/// Sides of the polygons of lines, spheres and discs.
const ROUND_SIDES: usize = 12;

/// Renders the scene to an RGB image (sRGB, 8 bits).
pub fn render(scene: &Scene, opts: &Options) -> image::RgbImage {
    let ss = opts.supersample.clamp(1, 4);
    let (w, h) = (opts.width.max(1) * ss, opts.height.max(1) * ss);
    let view = View::new(&scene.camera, w, h);
    let mut frame = Frame::new(w as usize, h as usize, scene.background);
    let shader = shade::Shader::new(scene, opts.shading);
    let draw = |frame: &mut Frame, tri: [Vertex; 3], appearance: AppearanceId, side: Side| {
        if opts.wireframe {
            let p = tri.map(|v| view.project(v.position));
            for k in 0..3 {
                if let (Some(a), Some(b)) = (p[k], p[(k + 1) % 3]) {
                    raster::line(frame, a, b, [0.9, 0.9, 0.9]);
                }
            }
            return;
        }
        let look = scene
            .appearances
            .get(appearance as usize)
            .copied()
            .unwrap_or_default();
        raster::triangle(frame, &view, tri, &mut |frag| {
            shader.shade(frag, &look, side, &view)
        });
    };
    for mesh in scene.world_meshes() {
        for (i, t) in mesh.triangles.iter().enumerate() {
            let tri = t.map(|k| Vertex {
                position: mesh.positions[k as usize],
                normal: mesh.normals[k as usize],
            });
            draw(&mut frame, tri, mesh.appearances[i], mesh.sides[i]);
        }
    }
    let mut tris = Vec::new();
    for l in &scene.lines {
        tris.clear();
        tessellate::cylinder(
            l.start,
            l.end,
            l.width_start / 2.0,
            l.width_end / 2.0,
            ROUND_SIDES,
            &mut tris,
        );
        for t in &tris {
            draw(&mut frame, *t, l.appearance, Side::Front);
        }
    }
    for s in &scene.spheres {
        tris.clear();
        tessellate::sphere(s.center, s.radius, ROUND_SIDES / 2, ROUND_SIDES, &mut tris);
        for t in &tris {
            draw(&mut frame, *t, s.appearance, Side::Front);
        }
    }
    for d in &scene.discs {
        tris.clear();
        let normal = if d.facing_viewer {
            let e = view.to_eye(d.center);
            [e[0] as f32, e[1] as f32, e[2] as f32]
        } else {
            d.normal
        };
        tessellate::disc(d.center, normal, d.radius, 2 * ROUND_SIDES, &mut tris);
        for t in &tris {
            draw(&mut frame, *t, d.appearance, Side::Front);
        }
    }
    downsample(&frame, opts.width.max(1), opts.height.max(1), ss)
}

/// Averages `ss`×`ss` samples per pixel and encodes sRGB.
fn downsample(frame: &Frame, w: u32, h: u32, ss: u32) -> image::RgbImage {
    let mut img = image::RgbImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for dy in 0..ss {
                for dx in 0..ss {
                    let i = ((y * ss + dy) * frame.width as u32 + x * ss + dx) as usize;
                    for k in 0..3 {
                        acc[k] += frame.color[i][k];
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

/// The appearance of a face as the preview sees it.
pub fn appearance_of(scene: &Scene, id: AppearanceId) -> Appearance {
    scene
        .appearances
        .get(id as usize)
        .copied()
        .unwrap_or_default()
}
