//! The scene as the GPU draws it: the preview's triangles (`sprig_preview::surfaces`;
//! hairs from `sprig_preview::hair_segments`, widened on the GPU) as vertices (shared
//! by indices in the `Plain` group, unindexed in the others), each with what the
//! fragment shader needs to shade it as the preview's `Shader` would: the colour
//! indices of its two sides (colour table or colormap) or, for shade trees, the OpenGL
//! material at each corner of its triangle (evaluated here on the CPU, interpolated
//! across the triangle on the GPU).

use crate::shade_tree::Programs;
use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec2, Vec3};
use sprig_preview::camera::View;
use sprig_preview::raster::Fragment;
use sprig_preview::shade::{GlTree, Shader};
use sprig_preview::{HairSegment, Shading, Triangle};
use sprig_scene::vector::uv_derivatives;
use sprig_scene::{LightKind, LineStyle, MaterialColor, Scene, Side};
use std::collections::{BTreeMap, HashMap};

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
/// Where a vertex drawn unindexed keeps its corner of the triangle (0, 1 or 2; two bits),
/// from which `vs` gives the barycentric coordinates a shade tree's corner materials are
/// mixed by. Zero in the [`Group::Plain`] group's shared vertices, whose fragments read
/// no barycentrics.
pub const CORNER_SHIFT: u32 = 8;
/// A corner of a hair segment's ribbon: `position` is the segment's middle, the corner
/// lies at `position - uv.y * normal` (uv.y: plus or minus half the segment's length),
/// pushed sideways by the vertex shader to face the viewer (uv.x: the signed radius there).
pub const HAIR_RIBBON: u32 = 64;

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// Colour index seen from the front (`front[0]`), or for [`TREE`] the triangle's
    /// three corner materials (entries of [`Geometry::materials`]).
    pub front: [u32; 3],
    /// Colour index seen from the back (`back[0]`), or for [`TREE`] the corner materials
    /// seen from the back (a front face drawn for its twin too: `Mesh::twins`).
    pub back: [u32; 3],
    pub flags: u32,
    pub uv: [f32; 2],
    /// The material's program (start and length, `crate::shade_tree::Programs`), for
    /// [`TREE`] vertices; empty for others.
    pub program: [u32; 2],
    /// For [`HAIR_RIBBON`] corners, the radius of the segment's thinner end: the same at
    /// its six corners, which so choose the same pass (`gpu::Pass`); zero for others.
    pub thinnest: f32,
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
    /// Hairs with shade trees of program shape k.
    HairShape(u32),
    /// Wireframe edges (vertex pairs, [`WIRE`]), drawn in order on top of everything.
    Wire,
}

impl Group {
    /// Whether the group's triangles are hairs' ribbons (widened on the GPU and drawn
    /// in two passes, `gpu::Pass`).
    pub fn is_hair(self) -> bool {
        matches!(self, Group::Hair | Group::HairShape(_))
    }
}

/// Everything the GPU draws a scene with, built for one view (and good for every view
/// where not `view_dependent`).
#[derive(Debug, Clone)]
pub struct Geometry {
    /// The triangles' vertices, group by group (`groups`: how many vertices each, in
    /// order).
    pub vertices: Vec<Vertex>,
    pub groups: Vec<(Group, usize)>,
    /// The [`Group::Plain`] group's triangles, three indices each into its vertices
    /// (which come first): a mesh's vertex is shared by the triangles around it that
    /// give it the same attributes. Every other group is drawn unindexed.
    pub plain_indices: Vec<u32>,
    /// The colour table's entries first (`table_len` of them), then shade trees'.
    pub materials: Vec<GpuMaterial>,
    pub table_len: u32,
    pub lights: Vec<GpuLight>,
    /// The first light's direction (colormap lighting).
    pub light_direction: [f32; 3],
    pub shading: Shading,
    /// A sphere holding every vertex, wherever the vertex shader moves it: each view's
    /// depth range ([`Geometry::depths`]).
    pub bounds: Sphere,
    /// Whether some vertices hold the view they were built for (lines as ribbons,
    /// discs facing the viewer, hairs in a wireframe): built again when the
    /// camera moves.
    pub view_dependent: bool,
}

/// Whether the scene's surfaces (all but its hairs) depend on the view: lines as ribbons,
/// discs facing the viewer.
fn view_dependent_surfaces(scene: &Scene) -> bool {
    (!scene.lines.is_empty() && scene.line_style != LineStyle::Cylinder)
        || scene.discs.iter().any(|d| d.facing_viewer)
}

fn four(c: [f32; 3], w: f32) -> [f32; 4] {
    [c[0], c[1], c[2], w]
}

/// A ball in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub centre: DVec3,
    pub radius: f64,
}

impl Geometry {
    /// The camera depths from the nearest to the farthest any vertex can have in `view`
    /// (with a margin): the depth range of parallel views, which hold for every view the
    /// camera is orbited to without building the vertices again.
    pub fn depths(bounds: &Sphere, view: &View) -> (f64, f64) {
        // In f64 throughout: a plant far from the origin keeps its margin.
        let z = (bounds.centre - view.eye()).dot(view.forward());
        let r = bounds.radius;
        let margin = 0.01 * r + 1e-3 * (z.abs() + r).max(1.0);
        (z - r - margin, z + r + margin)
    }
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
/// trees draw with `programs` (the scene's, compiled). Hairs are their segments, which
/// the vertex shader turns to face the viewer (`HAIR_RIBBON`), so that they need not be
/// built again when the camera moves (except as a wireframe: ribbons, as the preview
/// draws them).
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
    let mut b = Builder {
        scene,
        shader: &shader,
        programs,
        materials: Materials {
            // The colour table's entries come first, indexed by colour index.
            list: (0..table_len)
                .map(|i| GpuMaterial::from(&scene.colors.get(i as u16)))
                .collect(),
            index: HashMap::new(),
        },
        flat: HashMap::new(),
        groups: Default::default(),
        plain_indices: Vec::new(),
        shared: Vec::new(),
        shared_mesh: u32::MAX,
        lo: DVec3::INFINITY,
        hi: DVec3::NEG_INFINITY,
        widest: 0.0,
        view_dependent: view_dependent_surfaces(scene),
    };
    let (first, corners) = if drawing.wireframe {
        (Group::Wire, 6)
    } else {
        (Group::Plain, 3)
    };
    b.groups
        .insert(first, Vec::with_capacity(scene.triangle_count() * corners));
    if drawing.wireframe {
        b.view_dependent |= !scene.hairs.is_empty();
        sprig_preview::triangles(scene, view, ss, &mut |t: &Triangle| b.edges(t));
    } else {
        sprig_preview::surfaces(scene, view, ss, &mut |t: &Triangle| b.triangle(t));
        sprig_preview::hair_segments(scene, &mut |h: &HairSegment| b.hair(h));
    }
    let Builder {
        materials,
        groups,
        plain_indices,
        lo,
        hi,
        widest,
        view_dependent,
        ..
    } = b;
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
    let bounds = if lo.cmple(hi).all() {
        let centre = (lo + hi) / 2.0;
        Sphere {
            centre,
            radius: (hi - centre).length() + widest as f64,
        }
    } else {
        Sphere {
            centre: DVec3::ZERO,
            radius: 0.0,
        }
    };
    let counts = groups.iter().map(|(g, v)| (*g, v.len())).collect();
    let vertices = groups.into_values().flatten().collect();
    Geometry {
        vertices,
        groups: counts,
        plain_indices,
        materials: materials.list,
        table_len: table_len as u32,
        lights,
        light_direction: shader.light_direction().into(),
        shading,
        bounds,
        view_dependent,
    }
}

/// What [`build`] accumulates.
struct Builder<'a> {
    scene: &'a Scene,
    shader: &'a Shader<'a>,
    programs: &'a Programs,
    materials: Materials,
    /// Flat shade trees by root node: one entry each.
    flat: HashMap<u32, u32>,
    groups: BTreeMap<Group, Vec<Vertex>>,
    /// [`Geometry::plain_indices`].
    plain_indices: Vec<u32>,
    /// For each vertex of mesh `shared_mesh`, the Plain vertex last made of it
    /// (`u32::MAX`: none yet).
    shared: Vec<u32>,
    shared_mesh: u32,
    /// The box of the vertices' positions.
    lo: DVec3,
    hi: DVec3,
    /// The widest hair's radius (its ribbon's corners lie that far from its vertices).
    widest: f32,
    view_dependent: bool,
}

/// What a triangle's vertices carry besides their corners, and its group.
struct TriangleShading {
    group: Group,
    front: [u32; 3],
    back: [u32; 3],
    flags: u32,
    program: [u32; 2],
}

impl Builder<'_> {
    fn edges(&mut self, t: &Triangle) {
        if t.twin && t.side == Side::Back {
            return; // the same edges as its front twin's
        }
        let look = self.look(t.appearance);
        let color = self.scene.colors.get(look.color).diffuse;
        let vertices = self.groups.entry(Group::Wire).or_default();
        push_edges(vertices, t, color);
        for v in &t.vertices {
            self.widen(v.position);
        }
    }

    fn look(&self, appearance: u32) -> sprig_scene::Appearance {
        self.scene
            .appearances
            .get(appearance as usize)
            .copied()
            .unwrap_or_default()
    }

    /// How triangle `t` is shaded: its group and what its vertices carry.
    fn shading(&mut self, t: &Triangle) -> TriangleShading {
        let look = self.look(t.appearance);
        let lit = if t.lit { 0 } else { UNLIT };
        let hair = if t.hair_tangent.is_some() { HAIR } else { 0 };
        let back_side = if t.side == Side::Back { BACK } else { 0 };
        let programs = self.programs;
        let program = programs
            .program(look.material)
            .map_or([0; 2], |(a, n)| [a, n]);
        let (kind, front, back) = match self.shader.material(&look) {
            Some(GlTree::Flat(m)) => {
                let root = look.material.unwrap_or(u32::MAX);
                let materials = &mut self.materials;
                let e = *self.flat.entry(root).or_insert_with(|| materials.add(m));
                (TREE, [e; 3], [e; 3])
            }
            Some(tree) => {
                // The back's corners are the front's: `GlTree::at` reads the texture
                // coordinates and the footprint, neither the normal nor the side (were
                // it to, a twinned front face would evaluate the back here too).
                let e = corner_materials(tree, t).map(|m| self.materials.add(&m));
                (TREE, e, e)
            }
            None => {
                let (f, b) = (
                    Shader::index(&look, t.side, true) as u32,
                    Shader::index(&look, t.side, false) as u32,
                );
                let kind = match (self.scene.colors.colormap, t.surface) {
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
            (TREE, true, Some(&k)) => Group::HairShape(k as u32),
            (TREE, false, Some(&k)) => Group::Shape(k as u32),
            (_, true, _) => Group::Hair,
            _ => Group::Plain,
        };
        TriangleShading {
            group,
            front,
            back,
            flags: kind | lit | hair | back_side,
            program,
        }
    }

    fn widen(&mut self, p: [f32; 3]) {
        let p = DVec3::from(glam::Vec3::from(p));
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    fn triangle(&mut self, t: &Triangle) {
        if t.twin && t.side == Side::Back {
            // Drawn as its front twin seen from behind (the GPU does not cull faces): half
            // the triangles of two-sided surfaces.
            return;
        }
        let s = self.shading(t);
        for v in &t.vertices {
            self.widen(v.position);
        }
        // Corner materials (trees) are mixed by barycentrics: such vertices are not shared.
        let shareable = s.flags & 3 != TREE;
        for (k, v) in t.vertices.iter().enumerate() {
            let corner = if shareable {
                0
            } else {
                (k as u32) << CORNER_SHIFT
            };
            let vertex = Vertex {
                position: v.position,
                normal: t.hair_tangent.unwrap_or(v.normal),
                front: s.front,
                back: s.back,
                flags: s.flags | corner,
                uv: v.uv,
                program: s.program,
                thinnest: 0.0,
            };
            let mesh_vertex = t.mesh_corners.filter(|_| shareable).map(|(m, c)| (m, c[k]));
            self.push(s.group, vertex, mesh_vertex);
        }
    }

    /// Adds a triangle's corner to `group`: for the Plain group an index, to the vertex
    /// made of the same mesh vertex before where that has the same attributes, else to a
    /// new one.
    fn push(&mut self, group: Group, vertex: Vertex, mesh_vertex: Option<(u32, u32)>) {
        let vertices = self.groups.entry(group).or_default();
        if group != Group::Plain {
            vertices.push(vertex);
            return;
        }
        if let Some((mesh, _)) = mesh_vertex
            && mesh != self.shared_mesh
        {
            self.shared_mesh = mesh;
            self.shared.clear();
        }
        let slot = mesh_vertex.map(|(_, v)| v as usize);
        if let Some(i) = slot {
            if self.shared.len() <= i {
                self.shared.resize(i + 1, u32::MAX);
            }
            let last = self.shared[i];
            if vertices.get(last as usize) == Some(&vertex) {
                self.plain_indices.push(last);
                return;
            }
        }
        // Vertices are far fewer than u32::MAX (checked where they are uploaded).
        let index = vertices.len() as u32;
        vertices.push(vertex);
        self.plain_indices.push(index);
        if let Some(i) = slot {
            self.shared[i] = index;
        }
    }

    /// A hair segment as two triangles over its centre line, which the vertex shader
    /// widens into the ribbon `sprig_preview::hair_ribbon` would build for the view:
    /// each corner's end, the side it is pushed to and how far (`uv`: the signed half
    /// width, and the distance along the tangent to the segment's middle, where the
    /// ribbon's direction to the eye is taken).
    fn hair(&mut self, h: &HairSegment) {
        let Some(tangent) = h.tangent() else {
            return; // no length: the preview draws nothing either
        };
        let ends = [h.from, h.to];
        let (from, to) = (glam::Vec3::from(h.from), glam::Vec3::from(h.to));
        let half_length = 0.5 * (to - from).length();
        let middle = (0.5 * (from + to)).to_array();
        let thinnest = h.radii[0].min(h.radii[1]);
        // The triangle whose shading the segment takes (its corners: the centre line).
        // A shade tree's OpenGL material is the ribbon's in any view: `GlTree::at` reads
        // the texture coordinates and their derivatives, zero on a ribbon as here.
        let t = Triangle {
            vertices: [0, 0, 1].map(|e| sprig_preview::raster::Vertex {
                position: ends[e],
                normal: tangent,
                uv: [0.0; 2],
            }),
            appearance: h.appearance,
            side: Side::Front,
            lit: false,
            surface: false,
            hair_tangent: Some(tangent),
            twin: false,
            mesh_corners: None,
        };
        let s = self.shading(&t);
        for p in ends {
            self.widen(p);
        }
        self.widest = self.widest.max(h.radii[0].max(h.radii[1]));
        let vertices = self.groups.entry(s.group).or_default();
        for tri in sprig_preview::RIBBON_CORNERS {
            for (k, (end, side)) in tri.into_iter().enumerate() {
                vertices.push(Vertex {
                    position: middle,
                    normal: tangent,
                    front: s.front,
                    back: s.back,
                    flags: s.flags | HAIR_RIBBON | (k as u32) << CORNER_SHIFT,
                    uv: [
                        side * h.radii[end],
                        if end == 0 { half_length } else { -half_length },
                    ],
                    program: s.program,
                    thinnest,
                });
            }
        }
    }
}

/// A triangle's three edges as pairs of [`WIRE`] vertices of colour `color` (linear).
fn push_edges(out: &mut Vec<Vertex>, t: &Triangle, color: [f32; 3]) {
    for k in 0..3 {
        for v in [&t.vertices[k], &t.vertices[(k + 1) % 3]] {
            out.push(Vertex {
                position: v.position,
                normal: color,
                front: [0; 3],
                back: [0; 3],
                flags: WIRE,
                uv: v.uv,
                program: [0; 2],
                thinnest: 0.0,
            });
        }
    }
}

/// The OpenGL material of a shade tree at the corners of a triangle, as the preview's
/// shader evaluates it at a pixel there.
fn corner_materials(tree: &GlTree, t: &Triangle) -> [MaterialColor; 3] {
    let p = t.vertices.map(|v| Vec3::from(v.position));
    let uv = t.vertices.map(|v| Vec2::from(v.uv));
    let (dpdu, dpdv) = uv_derivatives(&p, &uv);
    let n = (p[1] - p[0]).cross(p[2] - p[0]);
    let face = n / n.length().max(1e-30);
    t.vertices.map(|v| {
        tree.at(&Fragment {
            position: v.position,
            normal: v.normal,
            face_normal: face.into(),
            front_facing: t.side == Side::Front,
            uv: v.uv,
            dpdu: dpdu.into(),
            dpdv: dpdv.into(),
        })
    })
}
