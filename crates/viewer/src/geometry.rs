//! The scene as the GPU draws it: the preview's triangles (`sprig_preview::triangles`) as
//! unindexed vertices, each with what the fragment shader needs to shade it as the
//! preview's `Shader` would: the colour indices of its two sides (colour table or
//! colormap) or, for shade trees, the OpenGL material at each corner of its triangle
//! (evaluated here on the CPU, interpolated across the triangle on the GPU).

use crate::shade_tree::Programs;
use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3};
use sprig_preview::camera::View;
use sprig_preview::raster::Fragment;
use sprig_preview::shade::{GlTree, Shader};
use sprig_preview::{Shading, Triangle};
use sprig_scene::vector::uv_derivatives;
use sprig_scene::{LightKind, MaterialColor, Scene, Side};
use std::collections::HashMap;

/// Vertex kinds (the low two bits of [`Vertex::flags`]), as `shader.wgsl` names them.
pub const TABLE: u32 = 0;
pub const COLORMAP: u32 = 1;
pub const COLORMAP_SURFACE: u32 = 2;
pub const TREE: u32 = 3;
/// Never lit (pixel lines and hairs).
pub const UNLIT: u32 = 4;
/// A hair's ribbon, whose normal is the hair's tangent (Kajiya–Kay).
pub const HAIR: u32 = 8;
/// The back side of a surface (the leaf BDF's back colour).
pub const BACK: u32 = 16;
/// An edge of a wireframe (`Group::Wire`): its normal holds its colour.
pub const WIRE: u32 = 32;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// Colour index seen from the front (`front[0]`), or for [`TREE`] the triangle's
    /// three corner materials (entries of [`Geometry::materials`]).
    pub front: [u32; 3],
    /// Colour index seen from the back (`back[0]`).
    pub back: [u32; 3],
    pub flags: u32,
    pub uv: [f32; 2],
    /// The material's program (start and length, `crate::shade_tree::Programs`), for
    /// [`TREE`] vertices; empty for others.
    pub program: [u32; 2],
}

/// A material as the shader reads it (`Material` in `shader.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// w: shininess.
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub emission: [f32; 4],
}

impl From<&MaterialColor> for GpuMaterial {
    fn from(m: &MaterialColor) -> Self {
        let v = |c: [f32; 3], w: f32| [c[0], c[1], c[2], w];
        GpuMaterial {
            ambient: v(m.ambient, m.shininess),
            diffuse: v(m.diffuse, 1.0),
            specular: v(m.specular, 0.0),
            emission: v(m.emission, 0.0),
        }
    }
}

/// A light as the shader reads it (`Light` in `shader.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    pub kind: [f32; 4],
    pub v: [f32; 4],
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub attenuation: [f32; 4],
}

/// How the materials look shades a triangle: each group is drawn by its own fragment
/// shader (`fs`, `fs_hairs`, each program shape's `fs_materials`), so that plants
/// without shade trees pay nothing for them and no shader branches on the material.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Group {
    /// Colour tables and colormaps, as the preview shades them.
    Plain,
    /// Hairs without a material or with a `hair` node of constants (Kajiya–Kay).
    Hair,
    /// Shade trees of program shape k (`shade_tree::Programs::shapes`).
    Shape(u32),
    /// Wireframe edges (vertex pairs, [`WIRE`]), drawn in order on top of everything.
    Wire,
}

/// Everything the GPU draws a scene with, for one view.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// The triangles' vertices, group by group (`groups`: how many vertices each, in
    /// order).
    pub vertices: Vec<Vertex>,
    pub groups: Vec<(Group, usize)>,
    /// The colour table's entries first (`table_len` of them), then shade trees'.
    pub materials: Vec<GpuMaterial>,
    pub table_len: u32,
    pub lights: Vec<GpuLight>,
    /// The first light's direction (colormap lighting).
    pub light_direction: [f32; 3],
    pub shading: Shading,
    /// The nearest and farthest camera depth of any vertex.
    pub depths: (f64, f64),
}

fn four(c: [f32; 3], w: f32) -> [f32; 4] {
    [c[0], c[1], c[2], w]
}

/// Deduplicated material entries after the colour table.
struct Materials {
    list: Vec<GpuMaterial>,
    index: HashMap<[u32; 16], u32>,
}

impl Materials {
    fn add(&mut self, m: &MaterialColor) -> u32 {
        let g = GpuMaterial::from(m);
        let key: [u32; 16] = bytemuck::cast(g);
        *self.index.entry(key).or_insert_with(|| {
            self.list.push(g);
            // The table has at most 65 536 entries and vertices at most a few hundred
            // million corners, far below u32::MAX.
            (self.list.len() - 1) as u32
        })
    }
}

/// How [`build`] draws: the lighting, and whether as a wireframe.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Drawing {
    /// `None`: as the scene's render mode says.
    pub shading: Option<Shading>,
    /// Each triangle's edges instead of the triangle, in the colour of its colour index,
    /// as `sprig preview --wireframe` (and cpfg's `render mode: wireframe`) draws them.
    pub wireframe: bool,
}

/// Builds the vertices of every triangle the preview would draw of `scene` in `view`
/// (`ss` samples a pixel along each axis), lit and shaded as `drawing` says. Shade
/// trees draw with `programs` (the scene's, compiled).
pub fn build(
    scene: &Scene,
    view: &View,
    ss: u32,
    drawing: Drawing,
    programs: &Programs,
) -> Geometry {
    let shading = drawing.shading;
    let shading = shading.unwrap_or_else(|| sprig_preview::shading_for(scene));
    let shader = Shader::new(scene, shading);
    let table_len = scene.colors.len().max(1);
    let mut materials = Materials {
        // The colour table's entries come first, indexed by colour index.
        list: (0..table_len)
            .map(|i| GpuMaterial::from(&scene.colors.get(i as u16)))
            .collect(),
        index: HashMap::new(),
    };
    // Flat shade trees by root node: one entry each.
    let mut flat: HashMap<u32, u32> = HashMap::new();
    let mut groups: std::collections::BTreeMap<Group, Vec<Vertex>> = Default::default();
    let (first, corners) = if drawing.wireframe {
        (Group::Wire, 6)
    } else {
        (Group::Plain, 3)
    };
    groups.insert(first, Vec::with_capacity(scene.triangle_count() * corners));
    let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
    sprig_preview::triangles(scene, view, ss, &mut |t: &Triangle| {
        if t.twin && t.side == Side::Back {
            // Drawn as its front twin seen from behind (the GPU does not cull faces): half
            // the triangles of two-sided surfaces.
            return;
        }
        let look = scene
            .appearances
            .get(t.appearance as usize)
            .copied()
            .unwrap_or_default();
        if drawing.wireframe {
            let vertices = groups.entry(Group::Wire).or_default();
            push_edges(
                vertices,
                t,
                scene.colors.get(look.color).diffuse,
                view,
                &mut near,
                &mut far,
            );
            return;
        }
        let lit = if t.lit { 0 } else { UNLIT };
        let hair = if t.hair_tangent.is_some() { HAIR } else { 0 };
        let back_side = if t.side == Side::Back { BACK } else { 0 };
        let program = programs
            .program(look.material)
            .map_or([0; 2], |(a, n)| [a, n]);
        let (kind, front, back) = match shader.material(&look) {
            Some(GlTree::Flat(m)) => {
                let root = look.material.unwrap_or(u32::MAX);
                let e = *flat.entry(root).or_insert_with(|| materials.add(m));
                (TREE, [e; 3], [e; 3])
            }
            Some(tree) => {
                let e = corner_materials(tree, t, t.side).map(|m| materials.add(&m));
                let b = if t.twin {
                    corner_materials(tree, t, Side::Back).map(|m| materials.add(&m))
                } else {
                    e
                };
                (TREE, e, b)
            }
            None => {
                let (f, b) = (
                    Shader::index(&look, t.side, true) as u32,
                    Shader::index(&look, t.side, false) as u32,
                );
                let kind = match (scene.colors.colormap, t.surface) {
                    (true, true) => COLORMAP_SURFACE,
                    (true, false) => COLORMAP,
                    (false, _) => TABLE,
                };
                (kind, [f; 3], [b; 3])
            }
        };
        let plain_hair = programs
            .program(look.material)
            .is_none_or(|p| programs.is_plain_hair(p));
        let shape = look.material.and_then(|r| programs.shape_of.get(&r));
        let group = match (kind, t.hair_tangent.is_some(), shape) {
            (_, true, _) if plain_hair => Group::Hair,
            // Shapes are far fewer than u32::MAX (each a distinct program).
            (TREE, _, Some(&k)) => Group::Shape(k as u32),
            (_, true, _) => Group::Hair,
            _ => Group::Plain,
        };
        let vertices = groups.entry(group).or_default();
        for v in &t.vertices {
            let z = view.camera_space(v.position).z;
            near = near.min(z);
            far = far.max(z);
            vertices.push(Vertex {
                position: v.position,
                normal: t.hair_tangent.unwrap_or(v.normal),
                front,
                back,
                flags: kind | lit | hair | back_side,
                uv: v.uv,
                program,
            });
        }
    });
    let lights = shader
        .lights()
        .iter()
        .map(|l| {
            let (kind, v) = match l.kind {
                LightKind::Directional { towards } => (0.0, towards),
                LightKind::Point { position } | LightKind::Spot { position, .. } => (1.0, position),
            };
            GpuLight {
                kind: [kind, 0.0, 0.0, 0.0],
                v: four(v, 0.0),
                ambient: four(l.ambient, 0.0),
                diffuse: four(l.diffuse, 0.0),
                specular: four(l.specular, 0.0),
                attenuation: four(l.attenuation, 0.0),
            }
        })
        .collect();
    let depths = if near <= far {
        let margin = (far - near) * 0.01 + 1e-3 * far.abs().max(1.0);
        (near - margin, far + margin)
    } else {
        (0.0, 1.0)
    };
    let counts = groups.iter().map(|(g, v)| (*g, v.len())).collect();
    let vertices = groups.into_values().flatten().collect();
    Geometry {
        vertices,
        groups: counts,
        materials: materials.list,
        table_len: table_len as u32,
        lights,
        light_direction: shader.light_direction().into(),
        shading,
        depths,
    }
}

/// A triangle's three edges as pairs of [`WIRE`] vertices of colour `color` (linear), the
/// camera depths they span widening `near..far`.
fn push_edges(
    out: &mut Vec<Vertex>,
    t: &Triangle,
    color: [f32; 3],
    view: &View,
    near: &mut f64,
    far: &mut f64,
) {
    for k in 0..3 {
        for v in [&t.vertices[k], &t.vertices[(k + 1) % 3]] {
            let z = view.camera_space(v.position).z;
            *near = near.min(z);
            *far = far.max(z);
            out.push(Vertex {
                position: v.position,
                normal: color,
                front: [0; 3],
                back: [0; 3],
                flags: WIRE,
                uv: v.uv,
                program: [0; 2],
            });
        }
    }
}

/// The OpenGL material of a shade tree at the corners of a triangle, as the preview's
/// shader evaluates it at a pixel there, on `side` (the triangle's own, or for a front
/// face with a twin, the back: what the twin, its normals turned over, would show).
fn corner_materials(tree: &GlTree, t: &Triangle, side: Side) -> [MaterialColor; 3] {
    let turn = if side == t.side { 1.0 } else { -1.0 };
    let p = t.vertices.map(|v| Vec3::from(v.position));
    let uv = t.vertices.map(|v| Vec2::from(v.uv));
    let (dpdu, dpdv) = uv_derivatives(&p, &uv);
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let face = turn * n / n.length().max(1e-30);
    t.vertices.map(|v| {
        tree.at(&Fragment {
            position: v.position,
            normal: (turn * Vec3::from(v.normal)).into(),
            face_normal: face.into(),
            front_facing: side == Side::Front,
            uv: v.uv,
            dpdu: dpdu.into(),
            dpdv: dpdv.into(),
        })
    })
}
