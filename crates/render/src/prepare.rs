//! From a [`Scene`] to what the path tracer traces: triangles (meshes, placed surfaces,
//! lines as tubes, discs) with their shading data, spheres, hairs as curve segments,
//! materials resolved from the colour table, textures loaded, an optional ground plane,
//! and the accelerator.

use crate::accel::{self, Accelerator, Backend, CurveSegment, Geometry};
use crate::bsdf::Material;
use crate::camera::RayCamera;
use crate::math::{Vec2, Vec3};
use crate::texture::Texture;
use crate::venation::TextureSource;
use sprig_scene::tessellate::{self, Vertex};
use sprig_scene::{Appearance, AppearanceId, HairTemplate, LineStyle, MaterialColor, Scene, Side};
use std::collections::HashMap;

/// Shading data of one triangle (in the order of the accelerator's primitive ids).
#[derive(Debug, Clone, Copy)]
pub struct TriInfo {
    pub p: [Vec3; 3],
    pub n: [Vec3; 3],
    pub uv: [Vec2; 3],
    /// Unit geometric normal of the front side.
    pub ng: Vec3,
    pub front: u32,
    pub back: u32,
}

/// ∂p/∂u and ∂p/∂v of a triangle (bump maps, outlines).
pub use sprig_scene::vector::uv_derivatives;

#[derive(Debug, Clone, Copy)]
pub struct SphereInfo {
    pub center: Vec3,
    pub radius: f32,
    pub material: u32,
    /// The sphere light it is, if it emits.
    pub light: Option<usize>,
}

/// A ground plane under the plant (thesis Fig. 5.9: light reflected from the ground).
#[derive(Debug, Clone, Copy)]
pub struct Ground {
    pub albedo: Vec3,
}

pub struct RenderScene {
    pub accel: Box<dyn Accelerator>,
    /// Shade trees of material-module materials (`Material::tree`).
    pub trees: Vec<crate::shade::ShadeTree>,
    pub backend: Backend,
    pub tris: Vec<TriInfo>,
    pub spheres: Vec<SphereInfo>,
    /// Hair segments (thesis Ch. 7), in the order of the accelerator's curve ids (after
    /// triangles and spheres): the geometry the shading point's tangent and normal come
    /// from. 32 bytes each.
    pub curves: Vec<CurveSegment>,
    /// The material of each curve segment (4 bytes each; the hair BSDF comes from it at
    /// the hit, [`Material::hair_params`]).
    pub curve_materials: Vec<u32>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub any_transparent: bool,
    /// Some material lets shadow rays through when no path tracing carries light through
    /// it (a leaf's transmittance under `--direct` and `--ambient`).
    pub any_translucent: bool,
    pub bounds: (Vec3, Vec3),
    /// Problems met (textures that could not be read …).
    pub warnings: Vec<String>,
}

impl RenderScene {
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    pub fn hair_segment_count(&self) -> usize {
        self.curves.len()
    }

    /// A line for `--stats`-like reports: primitives by kind and the ray-tracing
    /// backend, with its size where it knows it (`…, ray tracing: Embree` or `…, ray
    /// tracing: the built-in BVH (0.3 MiB)`).
    pub fn stats(&self) -> String {
        let name = match self.accel.name() {
            "BVH" => "the built-in BVH",
            other => other,
        };
        let mut line = format!(
            "{} triangles, {} spheres, {} hair segments, ray tracing: {name}",
            self.tris.len(),
            self.spheres.len(),
            self.curves.len()
        );
        if let Some(b) = self.accel.memory_bytes() {
            line += &format!(" ({:.1} MiB)", b as f64 / (1 << 20) as f64);
        }
        line
    }

    /// The curve segment a primitive id names, with its index, if it is one.
    pub fn curve(&self, primitive: u32) -> Option<(usize, &CurveSegment)> {
        let k = (primitive as usize).checked_sub(self.tris.len() + self.spheres.len())?;
        self.curves.get(k).map(|c| (k, c))
    }
}

/// A renderer material from a colour table entry: Phong where it has a specular colour
/// and exponent, else Lambert; emission and transparency kept.
pub fn material_of(c: &MaterialColor, colormap: bool) -> Material {
    let d = Vec3::from(c.diffuse);
    let mut m = if !colormap && c.shininess > 0.0 && Vec3::from(c.specular).max_element() > 0.0 {
        Material::phong(d, Vec3::from(c.specular), c.shininess, 1.0)
    } else {
        Material::lambert(d.min(Vec3::ONE))
    };
    m.ambient = if colormap { d } else { Vec3::from(c.ambient) };
    m.emission = Vec3::from(c.emission);
    m.transparency = c.transparency.clamp(0.0, 1.0);
    m
}

struct Builder<'s> {
    scene: &'s Scene,
    geometry: Geometry,
    tris: Vec<TriInfo>,
    materials: Vec<Material>,
    keys: HashMap<(u16, Option<u16>), u32>,
    looks: HashMap<AppearanceId, (u32, u32)>,
    /// Render materials of material-module trees, by root node.
    trees: HashMap<u32, u32>,
    shade: crate::shade::Compiler<'s>,
    shade_trees: Vec<crate::shade::ShadeTree>,
}

impl Builder<'_> {
    fn material(&mut self, color: u16, texture: Option<u16>) -> u32 {
        if let Some(&m) = self.keys.get(&(color, texture)) {
            return m;
        }
        let mut m = material_of(&self.scene.colors.get(color), self.scene.colors.colormap);
        m.texture = texture.filter(|&t| t > 0).map(|t| t as u32 - 1);
        self.materials.push(m);
        let id = self.materials.len() as u32 - 1;
        self.keys.insert((color, texture), id);
        id
    }

    /// The material a material module created (both sides).
    fn tree_material(&mut self, root: u32) -> u32 {
        if let Some(&m) = self.trees.get(&root) {
            return m;
        }
        let (mut m, tree) = sprig_material::CreateMaterial::create_material(
            &mut self.shade,
            sprig_material::NodeId(root),
        );
        m.tree = Some(self.shade_trees.len() as u32);
        self.shade_trees.push(tree);
        self.materials.push(m);
        let id = self.materials.len() as u32 - 1;
        self.trees.insert(root, id);
        id
    }

    /// Front and back materials of an appearance.
    fn look(&mut self, a: AppearanceId) -> (u32, u32) {
        if let Some(&l) = self.looks.get(&a) {
            return l;
        }
        let ap: Appearance = self
            .scene
            .appearances
            .get(a as usize)
            .copied()
            .unwrap_or_default();
        let l = match ap.material {
            Some(root) => {
                let m = self.tree_material(root);
                (m, m)
            }
            None => (
                self.material(ap.color, ap.texture),
                self.material(ap.back_color, ap.texture),
            ),
        };
        self.looks.insert(a, l);
        l
    }

    fn triangle(&mut self, p: [Vec3; 3], n: [Vec3; 3], uv: [Vec2; 3], look: (u32, u32)) {
        let ng = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        if ng == Vec3::ZERO || !p.iter().all(|v| v.is_finite()) {
            return;
        }
        let n = n.map(|x| {
            let x = x.normalize_or_zero();
            if x == Vec3::ZERO { ng } else { x }
        });
        self.geometry.triangles.push(p);
        self.tris.push(TriInfo {
            p,
            n,
            uv,
            ng,
            front: look.0,
            back: look.1,
        });
    }

    fn tessellated(&mut self, tris: &[[Vertex; 3]], look: (u32, u32)) {
        for t in tris {
            let p = t.map(|v| Vec3::from(v.position));
            let n = t.map(|v| Vec3::from(v.normal));
            self.triangle(p, n, [Vec2::ZERO; 3], look);
        }
    }
}

/// Builds the render scene. `camera` gives pixel sizes for `line style: pixel`; `ground`
/// adds a plane under the plant's lowest point.
pub fn prepare(
    scene: &Scene,
    camera: &RayCamera,
    ground: Option<Ground>,
    backend: Backend,
) -> Result<RenderScene, String> {
    let mut b = Builder {
        scene,
        geometry: Geometry::default(),
        tris: Vec::new(),
        materials: Vec::new(),
        keys: HashMap::new(),
        looks: HashMap::new(),
        trees: HashMap::new(),
        shade: crate::shade::Compiler::new(
            &scene.materials,
            scene.asset_dir.clone(),
            scene.textures.len() as u32,
        ),
        shade_trees: Vec::new(),
    };
    for mesh in scene.world_meshes() {
        for (i, t) in mesh.triangles.iter().enumerate() {
            // Two-sided surfaces are traced once; their back faces give the back material.
            if mesh.sides[i] == Side::Back {
                continue;
            }
            let at = |k: usize| t[k] as usize;
            let p = [0, 1, 2].map(|k| Vec3::from(mesh.positions[at(k)]));
            let n = [0, 1, 2].map(|k| Vec3::from(mesh.normals[at(k)]));
            let uv = [0, 1, 2].map(|k| Vec2::from(mesh.uvs[at(k)]));
            let look = b.look(mesh.appearances[i]);
            b.triangle(p, n, uv, look);
        }
    }
    let mut tris = Vec::new();
    for l in &scene.lines {
        let (mut w0, mut w1) = (l.width_start, l.width_end);
        if scene.line_style == LineStyle::Pixel {
            let depth = |p: [f32; 3]| (Vec3::from(p) - camera.eye()).dot(camera.forward());
            w0 *= camera.pixel_size(depth(l.start)).max(1e-9);
            w1 *= camera.pixel_size(depth(l.end)).max(1e-9);
        }
        tris.clear();
        tessellate::cylinder(l.start, l.end, w0 / 2.0, w1 / 2.0, 8, &mut tris);
        let look = b.look(l.appearance);
        b.tessellated(&tris, look);
    }
    for d in &scene.discs {
        tris.clear();
        tessellate::disc(d.center, d.normal, d.radius, 24, &mut tris);
        let look = b.look(d.appearance);
        b.tessellated(&tris, look);
    }
    let mut spheres = Vec::new();
    for s in &scene.spheres {
        if s.radius.is_nan() || s.radius <= 0.0 || !s.center.iter().all(|x| x.is_finite()) {
            continue;
        }
        let material = b.look(s.appearance).0;
        b.geometry.spheres.push((Vec3::from(s.center), s.radius));
        spheres.push(SphereInfo {
            center: Vec3::from(s.center),
            radius: s.radius,
            material,
            light: None,
        });
    }
    let straight = HairTemplate::straight();
    let mut curve_materials = Vec::new();
    for hair in &scene.hairs {
        let template = scene
            .hair_templates
            .get(hair.template as usize)
            .unwrap_or(&straight);
        let material = b.look(hair.appearance).0;
        hair_segments(hair.vertices(template), &mut b.geometry.curves);
        curve_materials.resize(b.geometry.curves.len(), material);
    }
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for t in &b.geometry.triangles {
        for p in t {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    for &(c, r) in &b.geometry.spheres {
        lo = lo.min(c - r);
        hi = hi.max(c + r);
    }
    for s in &b.geometry.curves {
        let r = s.r0.max(s.r1);
        lo = lo.min(s.p0.min(s.p1) - r);
        hi = hi.max(s.p0.max(s.p1) + r);
    }
    if let Some(g) = ground.filter(|_| lo.x.is_finite()) {
        let size = (hi - lo).length().max(1e-3) * 50.0;
        let c = (lo + hi) / 2.0;
        let y = lo.y;
        let corner = |x: f32, z: f32| Vec3::new(c.x + x * size, y, c.z + z * size);
        let m = {
            b.materials
                .push(Material::lambert(g.albedo.clamp(Vec3::ZERO, Vec3::ONE)));
            b.materials.len() as u32 - 1
        };
        let up = [Vec3::Y; 3];
        let (q0, q1, q2, q3) = (
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        );
        b.triangle([q0, q2, q1], up, [Vec2::ZERO; 3], (m, m));
        b.triangle([q0, q3, q2], up, [Vec2::ZERO; 3], (m, m));
    }
    let mut warnings: Vec<String> = std::mem::take(&mut b.shade.warnings);
    let sources: Vec<TextureSource> = scene
        .textures
        .iter()
        .map(|p| TextureSource::File(p.clone()))
        .chain(b.shade.textures.iter().cloned())
        .collect();
    let textures = crate::venation::textures(&b.shade.venations, &sources, &mut warnings);
    let any_transparent = b
        .materials
        .iter()
        .any(|m| m.transparency > 0.0 || m.shadow.is_some() || m.straight > 0.0);
    let any_translucent = b.materials.iter().any(|m| m.translucent != Vec3::ZERO);
    let unusable = b.geometry.unusable();
    if unusable > 0 {
        warnings.push(format!(
            "{unusable} primitives have coordinates that are not finite or beyond {:e}; \
             they are left out of the render",
            accel::LIMIT
        ));
    }
    let accel = accel::build(&b.geometry, backend)?;
    Ok(RenderScene {
        accel,
        trees: b.shade_trees,
        backend,
        tris: b.tris,
        spheres,
        curves: b.geometry.curves,
        curve_materials,
        materials: b.materials,
        textures,
        any_transparent,
        any_translucent,
        bounds: (lo, hi),
        warnings,
    })
}

/// Appends a hair's segments: one cone frustum per pair of consecutive vertices (radius
/// per vertex, thesis §7.2). Vertices that are not finite, with a negative or non-finite
/// radius, and segments of zero length are skipped (a hair with a bad vertex loses only
/// the segments at it).
fn hair_segments(vertices: impl Iterator<Item = (Vec3, f32)>, out: &mut Vec<CurveSegment>) {
    let mut prev: Option<(Vec3, f32)> = None;
    for (p, r) in vertices {
        let ok = p.is_finite() && r.is_finite() && r >= 0.0;
        if let (Some((p0, r0)), true) = (prev, ok)
            && p != p0
            && (r0 > 0.0 || r > 0.0)
        {
            out.push(CurveSegment {
                p0,
                p1: p,
                r0,
                r1: r,
            });
        }
        prev = ok.then_some((p, r));
    }
}

/// Adds emissive spheres for sphere lights (so that rays see them) and returns the scene
/// rebuilt; `lights[k]` becomes the sphere with `light == Some(k)`.
pub fn add_sphere_lights(
    rs: &mut RenderScene,
    lights: &[crate::light::SphereLight],
) -> Result<(), String> {
    if lights.is_empty() {
        return Ok(());
    }
    let mut g = Geometry {
        triangles: rs.tris.iter().map(|t| t.p).collect(),
        spheres: rs.spheres.iter().map(|s| (s.center, s.radius)).collect(),
        curves: rs.curves.clone(),
    };
    for (k, l) in lights.iter().enumerate() {
        let mut m = Material::lambert(Vec3::ZERO);
        m.emission = l.radiance;
        rs.materials.push(m);
        g.spheres.push((l.center, l.radius));
        rs.spheres.push(SphereInfo {
            center: l.center,
            radius: l.radius,
            material: rs.materials.len() as u32 - 1,
            light: Some(k),
        });
    }
    rs.accel = accel::build(&g, rs.backend)?;
    Ok(())
}
