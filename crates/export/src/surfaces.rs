//! What the mesh exporters share: a scene mesh split into parts by material (each
//! source vertex once per part, normals turned over on back faces), and the PBR
//! material of every appearance's side.

use crate::Baker;
use crate::pbr::{Pbr, PbrMaterials, Sided};
use sprig_material::{CreateMaterial, Renderer};
use sprig_scene::tessellate::Vertex;
use sprig_scene::{AppearanceId, Mesh, Scene, Side};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

/// A material's key: appearance, side, whether it is drawn from both sides, and its
/// baked texture (0: none; else [`Looks::bake`]'s number).
pub type MaterialKey = (AppearanceId, Side, bool, u32);

/// One primitive's vertices, gathered from a mesh (each source vertex once).
#[derive(Default)]
pub struct Prim {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    pub tangents: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
    remap: HashMap<u32, u32>,
}

impl Prim {
    pub fn push_triangle(&mut self, mesh: &Mesh, i: usize, has_uv: bool) {
        let t = mesh.triangles[i];
        let face = mesh.face_normal(i);
        if face == [0.0; 3] {
            return; // degenerate
        }
        let flip = mesh.sides[i] == Side::Back;
        for (k, &v) in t.iter().enumerate() {
            if let Some(&j) = self.remap.get(&v) {
                self.indices.push(j);
                continue;
            }
            let j = self.positions.len() as u32;
            self.remap.insert(v, j);
            let n = unit_or(mesh.corner_normal(i, k), face);
            self.positions.push(mesh.positions[v as usize]);
            self.normals.push(n);
            if has_uv {
                self.uvs.push(mesh.uvs[v as usize]);
                let t4 = mesh.tangents.get(v as usize).copied().unwrap_or([0.0; 4]);
                self.tangents.push(tangent(t4, n, flip));
            }
            self.indices.push(j);
        }
    }

    pub fn from_vertices(tris: &[[Vertex; 3]]) -> Prim {
        let mut p = Prim::default();
        for t in tris {
            let face = face_normal(t.map(|v| v.position));
            if face == [0.0; 3] {
                continue;
            }
            for v in t {
                p.indices.push(p.positions.len() as u32);
                p.positions.push(v.position);
                p.normals.push(unit_or(v.normal, face));
            }
        }
        p
    }
}

fn face_normal(p: [[f32; 3]; 3]) -> [f32; 3] {
    let [a, b, c] = p.map(glam::Vec3::from);
    (b - a).cross(c - a).normalize_or_zero().into()
}

/// `n` made unit length, or `fallback` where it cannot be.
fn unit_or(n: [f32; 3], fallback: [f32; 3]) -> [f32; 3] {
    let v = glam::Vec3::from(n);
    if v.is_finite() && v.length_squared() > 1e-12 {
        v.normalize().into()
    } else {
        fallback
    }
}

/// A unit tangent perpendicular to `n` with w = ±1 (glTF's rule): the scene's, where it
/// has one, else any; turned over with the back faces' normals (so that the bitangent
/// w·n×t stays the direction of increasing v).
fn tangent(t: [f32; 4], n: [f32; 3], flip: bool) -> [f32; 4] {
    let n = glam::Vec3::from(n);
    let d = glam::Vec3::new(t[0], t[1], t[2]);
    let d = (d - n * d.dot(n))
        .try_normalize()
        .unwrap_or_else(|| n.any_orthonormal_vector());
    let w = if t[3] < 0.0 { -1.0 } else { 1.0 };
    let w = if flip { -w } else { w };
    [d.x, d.y, d.z, w]
}

/// What was baked for a material on a mesh: its colour (PNG) and its bumps.
#[derive(Clone)]
struct Bake {
    color: Option<Arc<Vec<u8>>>,
    normals: Option<Arc<(u32, Vec<[f32; 3]>)>>,
}

/// The PBR materials of a scene's appearances (material modules compiled once), with the
/// textures baked for those that vary over texture space.
pub struct Looks<'s> {
    scene: &'s Scene,
    modules: HashMap<u32, Sided>,
    baker: Option<&'s dyn Baker>,
    bake_size: u32,
    renderer: Renderer,
    /// Baked textures, numbered from 1 in [`MaterialKey`]s.
    bakes: RefCell<Vec<Bake>>,
    /// By material root, side and mesh (`usize::MAX` where the bake is the same on any).
    bake_index: RefCell<HashMap<(u32, Side, usize), u32>>,
    /// What the format could not say of the material modules.
    pub warnings: Vec<String>,
}

impl<'s> Looks<'s> {
    /// `baker`: bakes materials that vary over texture space into `bake_size`² textures
    /// (without one, they fall back to what [`PbrMaterials`] says of them).
    pub fn with_baker(
        scene: &'s Scene,
        renderer: Renderer,
        baker: Option<&'s dyn Baker>,
        bake_size: u32,
    ) -> Self {
        let mut backend = PbrMaterials::new(&scene.materials, &scene.asset_dir, renderer);
        let mut modules = HashMap::new();
        let mut warnings = Vec::new();
        for (root, _) in scene.materials.materials() {
            modules.insert(root.0, backend.create_material(*root));
            // What the PBR mapping left out of a material that is baked is in its bake.
            let baked = baker.is_some_and(|b| b.varies(root.0));
            for w in backend.warnings.drain(..) {
                if !baked && !warnings.contains(&w) {
                    warnings.push(w);
                }
            }
        }
        Looks {
            scene,
            modules,
            baker,
            bake_size,
            renderer,
            bakes: RefCell::new(Vec::new()),
            bake_index: RefCell::new(HashMap::new()),
            warnings,
        }
    }

    /// The baked texture for an appearance's side on `mesh` (number `mesh_id`), 0 where
    /// its material does not vary or there is no baker.
    pub fn bake(&self, a: AppearanceId, side: Side, mesh: &Mesh, mesh_id: usize) -> u32 {
        let Some(baker) = self.baker else { return 0 };
        let Some(root) = self
            .scene
            .appearances
            .get(a as usize)
            .and_then(|l| l.material)
        else {
            return 0;
        };
        if !baker.varies(root) {
            return 0;
        }
        let on = if baker.per_mesh(root) {
            mesh_id
        } else {
            usize::MAX
        };
        if let Some(&id) = self.bake_index.borrow().get(&(root, side, on)) {
            return id;
        }
        // glTF's diffuse transmission takes its reflection from the base colour × (1 − f):
        // the texture carries 1/(1 − f) (`Pbr::diffuse_transmission`).
        let gain = match self.renderer {
            Renderer::Gltf => self
                .pbr(a, side)
                .diffuse_transmission()
                .map_or(1.0, |(.., gain)| gain),
            _ => 1.0,
        };
        let color = baker
            .bake(root, mesh, side, self.bake_size)
            .map(|(size, rgb)| {
                (
                    size,
                    rgb.into_iter()
                        .map(|c| c.map(|x| x * gain))
                        .collect::<Vec<_>>(),
                )
            })
            .and_then(|(size, rgb)| crate::png::encode_srgb(size, &rgb).ok())
            .map(Arc::new);
        let normals = baker.bake_normals(root, mesh, self.bake_size).map(Arc::new);
        let id = if color.is_none() && normals.is_none() {
            0
        } else {
            let mut bakes = self.bakes.borrow_mut();
            bakes.push(Bake { color, normals });
            bakes.len() as u32
        };
        self.bake_index.borrow_mut().insert((root, side, on), id);
        id
    }

    /// The material of a key: the appearance's side, with its baked texture.
    pub fn of(&self, (a, side, _, bake): MaterialKey) -> Pbr {
        let mut p = self.pbr(a, side);
        if bake > 0
            && let Some(b) = self.bakes.borrow().get(bake as usize - 1)
        {
            if let Some(png) = &b.color {
                p.baked = Some(png.clone());
                p.texture = None;
                p.base_color = [1.0, 1.0, 1.0, p.base_color[3]];
            }
            p.normals = b.normals.clone();
        }
        p
    }

    /// The material of an appearance's side.
    pub fn pbr(&self, a: AppearanceId, side: Side) -> Pbr {
        let Some(look) = self.scene.appearances.get(a as usize) else {
            return Pbr::default();
        };
        if let Some(m) = look.material.and_then(|r| self.modules.get(&r)) {
            return match side {
                Side::Back => m.back.clone().unwrap_or_else(|| m.front.clone()),
                Side::Front => m.front.clone(),
            };
        }
        let index = match side {
            Side::Front => look.color,
            Side::Back => look.back_color,
        };
        let mut p = Pbr::from_color(&self.scene.colors.get(index));
        if let Some(t) = look.texture
            && let Some(file) = self.scene.textures.get(t as usize - 1)
        {
            p.texture = Some(file.clone());
        }
        p
    }
}

/// A mesh's triangles by material: a two-sided surface whose sides look alike is kept
/// once (its key says double-sided), else each side is a part of its own. `mesh_id`
/// tells meshes apart for textures baked per mesh.
pub fn split(mesh: &Mesh, mesh_id: usize, looks: &Looks) -> Vec<(MaterialKey, Prim)> {
    let has_uv = mesh.uvs.len() == mesh.positions.len();
    let two_sided = mesh.sides.contains(&Side::Back);
    let mut groups: Vec<(MaterialKey, Prim)> = Vec::new();
    let mut index: HashMap<MaterialKey, usize> = HashMap::new();
    let mut alike: HashMap<AppearanceId, bool> = HashMap::new();
    for i in 0..mesh.triangles.len() {
        let (a, side) = (mesh.appearances[i], mesh.sides[i]);
        let double = two_sided
            && *alike.entry(a).or_insert_with(|| {
                let front = looks.bake(a, Side::Front, mesh, mesh_id);
                let back = looks.bake(a, Side::Back, mesh, mesh_id);
                looks.of((a, Side::Front, true, front)) == looks.of((a, Side::Back, true, back))
            });
        if double && side == Side::Back {
            continue;
        }
        let key = (a, side, double, looks.bake(a, side, mesh, mesh_id));
        let g = *index.entry(key).or_insert_with(|| {
            groups.push((key, Prim::default()));
            groups.len() - 1
        });
        groups[g].1.push_triangle(mesh, i, has_uv);
    }
    groups.retain(|(_, p)| !p.indices.is_empty());
    groups
}
