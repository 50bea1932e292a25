//! Shade trees baked into images over texture space, for the exporters (glTF and USD
//! have no procedural textures): the path tracer's own compiled trees ([`ShadeTree`])
//! evaluated at every texel, so an exported leaf shows the outline, veins, venation and
//! image textures the path tracer renders (thesis Ch. 6).
//!
//! A tree that reads the surface's size (an outline or veins without a width function
//! take the blade's width from |∂p/∂u|) is baked per mesh: each triangle is rasterized in
//! texture space and its texels evaluated with its derivatives; texels no triangle
//! covers take the mesh's mean derivatives. Other trees are baked once. Row 0 of an image
//! is v = 1 (image files' top row, as [`crate::texture::Texture`] reads them).

use crate::math::{Vec2, Vec3};
use crate::shade::{Compiler, Op, ShadeTree};
use crate::texture::Texture;
use crate::venation::TextureSource;
use rayon::prelude::*;
use sprig_material::CreateMaterial;
use sprig_scene::{Mesh, Scene, Side};
use std::collections::HashMap;

/// A baked image: `size`² linear RGB texels, row by row from v = 1 down.
#[derive(Debug, Clone, PartialEq)]
pub struct Baked {
    pub size: u32,
    pub rgb: Vec<[f32; 3]>,
}

/// The scene's material-module trees whose colour varies over texture space, compiled
/// once, with the textures they read (venation patterns grown).
pub struct ShadeBaker {
    trees: HashMap<u32, ShadeTree>,
    textures: Vec<Texture>,
    /// Problems met (textures that could not be read, patterns that could not grow).
    pub warnings: Vec<String>,
}

impl ShadeBaker {
    pub fn new(scene: &Scene) -> ShadeBaker {
        let base = scene.textures.len() as u32;
        let mut c = Compiler::new(&scene.materials, scene.asset_dir.clone(), base);
        let mut trees = HashMap::new();
        for (root, _) in scene.materials.materials() {
            let (_, tree) = c.create_material(*root);
            if varies(&tree) || tree.bump.is_some() {
                trees.insert(root.0, tree);
            }
        }
        let mut warnings = std::mem::take(&mut c.warnings);
        let sources: Vec<TextureSource> = scene
            .textures
            .iter()
            .map(|p| TextureSource::File(p.clone()))
            .chain(c.textures.iter().cloned())
            .collect();
        let textures = crate::venation::textures(&c.venations, &sources, &mut warnings);
        ShadeBaker {
            trees,
            textures,
            warnings,
        }
    }

    /// Whether the material rooted at `root` varies over texture space or is bumped
    /// (needs baking).
    pub fn varies(&self, root: u32) -> bool {
        self.trees.contains_key(&root)
    }

    /// Whether its bake depends on the surface it is on (one bake per mesh): its colour
    /// reads the blade's size, or its bumps (whose depth is 1 % of the surface's extent).
    pub fn per_mesh(&self, root: u32) -> bool {
        self.trees
            .get(&root)
            .is_some_and(|t| t.geometry || t.bump.is_some())
    }

    /// The tangent-space normals of a bumped material on `mesh`, `size`² texels (x along
    /// +u, y along +v, z out of the surface; row 0 at v = 1); None where it has no bumps.
    pub fn bake_normals(&self, root: u32, mesh: &Mesh, size: u32) -> Option<Baked> {
        let tree = self.trees.get(&root).filter(|t| t.bump.is_some())?;
        let size = size.clamp(1, 8192);
        let n = size as usize;
        let (du, dv) = mean_derivatives(mesh);
        // The surface as a flat square with the mesh's typical scale along u and v.
        let (pu, pv) = (Vec3::X * du.length(), Vec3::Y * dv.length());
        let mut rgb = vec![[0.0f32; 3]; n * n];
        rgb.par_chunks_mut(n).enumerate().for_each(|(y, row)| {
            for (x, texel) in row.iter_mut().enumerate() {
                let uv = Vec2::new(
                    (x as f32 + 0.5) / size as f32,
                    1.0 - (y as f32 + 0.5) / size as f32,
                );
                *texel = tree
                    .bump_normal(uv, Vec3::Z, pu, pv, &self.textures)
                    .to_array();
            }
        });
        Some(Baked { size, rgb })
    }

    /// The diffuse colour of `root` over texture space on `mesh`'s side `side`, `size`²
    /// texels; None where the material does not vary.
    pub fn bake(&self, root: u32, mesh: &Mesh, side: Side, size: u32) -> Option<Baked> {
        let tree = self.trees.get(&root).filter(|t| varies(t))?;
        let size = size.clamp(1, 8192);
        let back = side == Side::Back;
        let n = size as usize;
        let uv_of = |x: usize, y: usize| {
            Vec2::new(
                (x as f32 + 0.5) / size as f32,
                1.0 - (y as f32 + 0.5) / size as f32,
            )
        };
        let derivs = if tree.geometry {
            derivatives(mesh, size)
        } else {
            vec![None; n * n]
        };
        let mean = mean_derivatives(mesh);
        let mut rgb = vec![[0.0f32; 3]; n * n];
        rgb.par_chunks_mut(n).enumerate().for_each(|(y, row)| {
            for (x, texel) in row.iter_mut().enumerate() {
                let d = derivs[y * n + x].unwrap_or(mean);
                let b = tree.eval_on(uv_of(x, y), back, d, &self.textures);
                *texel = b.diffuse.to_array();
            }
        });
        Some(Baked { size, rgb })
    }
}

/// A tree varies over texture space where it reads a texture, an outline or veins.
pub(crate) fn varies(tree: &ShadeTree) -> bool {
    tree.ops
        .iter()
        .any(|op| matches!(op, Op::Texture(..) | Op::Outline { .. } | Op::Veins { .. }))
}

/// Each texel's (∂p/∂u, ∂p/∂v) from the front triangle covering its centre.
fn derivatives(mesh: &Mesh, size: u32) -> Vec<Option<(Vec3, Vec3)>> {
    let n = size as usize;
    let mut out = vec![None; n * n];
    if mesh.uvs.len() != mesh.positions.len() {
        return out;
    }
    for (i, t) in mesh.triangles.iter().enumerate() {
        if mesh.sides[i] != Side::Front {
            continue;
        }
        let p = t.map(|k| Vec3::from(mesh.positions[k as usize]));
        let uv = t.map(|k| Vec2::from(mesh.uvs[k as usize]));
        let d = sprig_scene::vector::uv_derivatives(&p, &uv);
        // Texel rows run down from v = 1.
        let texel = |q: Vec2| Vec2::new(q.x * size as f32, (1.0 - q.y) * size as f32);
        let q = uv.map(texel);
        let lo = q[0].min(q[1]).min(q[2]).floor().max(Vec2::ZERO);
        let hi = q[0]
            .max(q[1])
            .max(q[2])
            .ceil()
            .min(Vec2::splat(size as f32));
        let area = cross(q[1] - q[0], q[2] - q[0]);
        if area.abs() < 1e-12 {
            continue;
        }
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w0 = cross(q[1] - c, q[2] - c) / area;
                let w1 = cross(q[2] - c, q[0] - c) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 >= -1e-6 && w1 >= -1e-6 && w2 >= -1e-6 {
                    out[y * n + x] = Some(d);
                }
            }
        }
    }
    out
}

fn cross(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// The derivatives typical of the mesh's front triangles (for texels outside them).
fn mean_derivatives(mesh: &Mesh) -> (Vec3, Vec3) {
    if mesh.uvs.len() != mesh.positions.len() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    typical_derivatives(
        mesh.triangles
            .iter()
            .enumerate()
            .filter(|(i, _)| mesh.sides[*i] == Side::Front)
            .map(|(_, t)| {
                let p = t.map(|k| Vec3::from(mesh.positions[k as usize]));
                let uv = t.map(|k| Vec2::from(mesh.uvs[k as usize]));
                sprig_scene::vector::uv_derivatives(&p, &uv)
            }),
    )
}

/// Derivatives as long as the triangles' on average, in the first one's directions:
/// what outlines and veins read is their length, and surfaces turned every way (leaves
/// mirrored left and right) would cancel in a mean of the vectors.
pub(crate) fn typical_derivatives(d: impl Iterator<Item = (Vec3, Vec3)>) -> (Vec3, Vec3) {
    let (mut lu, mut lv, mut n) = (0.0f32, 0.0f32, 0.0f32);
    let mut dir: Option<(Vec3, Vec3)> = None;
    for (a, b) in d.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        lu += a.length();
        lv += b.length();
        n += 1.0;
        if dir.is_none() && a != Vec3::ZERO && b != Vec3::ZERO {
            dir = Some((a.normalize(), b.normalize()));
        }
    }
    match dir {
        Some((a, b)) if n > 0.0 => (a * (lu / n), b * (lv / n)),
        _ => (Vec3::ZERO, Vec3::ZERO),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_material::{Node, Value};
    use sprig_scene::{Appearance, MeshKind};

    /// A 1 × 1 square in z = 0 with uv along x and y, in appearance 0.
    pub(super) fn square() -> Mesh {
        let mut m = Mesh::new(MeshKind::Polygon);
        for (p, uv) in [
            ([0.0, 0.0, 0.0], [0.0, 0.0]),
            ([1.0, 0.0, 0.0], [1.0, 0.0]),
            ([1.0, 1.0, 0.0], [1.0, 1.0]),
            ([0.0, 1.0, 0.0], [0.0, 1.0]),
        ] {
            m.vertex(p, [0.0, 0.0, 1.0], uv, [1.0, 0.0, 0.0, 1.0]);
        }
        m.triangle([0, 1, 2], Side::Front, 0, 0);
        m.triangle([0, 2, 3], Side::Front, 0, 0);
        m
    }

    /// The square, its material a blend of red and green by an
    /// outline 0.1 wide (weight 1 on the rim takes a, red).
    fn scene() -> (Scene, u32) {
        let mut s = Scene::default();
        let lib = &mut s.materials;
        let mut node =
            |shader: &str, params: Vec<(&str, Value)>| lib.intern(Node::new(shader, params));
        let outline = node("outline", vec![("width", Value::Float(0.1))]);
        let green = node("lambert", vec![("diffuse", Value::linear([0.0, 1.0, 0.0]))]);
        let red = node("lambert", vec![("diffuse", Value::linear([1.0, 0.0, 0.0]))]);
        let root = node(
            "blend",
            vec![
                ("weight", Value::Node(outline)),
                ("a", Value::Node(red)),
                ("b", Value::Node(green)),
            ],
        );
        s.materials.add_material(root);
        s.appearances.push(Appearance {
            material: Some(root.0),
            ..Appearance::default()
        });
        s.meshes.push(square());
        (s, root.0)
    }

    #[test]
    fn an_outline_bakes_a_red_rim_round_a_green_blade() {
        let (s, root) = scene();
        let b = ShadeBaker::new(&s);
        assert!(
            b.varies(root) && b.per_mesh(root),
            "an outline without a width function reads the blade"
        );
        let baked = b.bake(root, &s.meshes[0], Side::Front, 40).expect("baked");
        assert_eq!((baked.size, baked.rgb.len()), (40, 1600));
        let at = |x: usize, y: usize| baked.rgb[y * 40 + x];
        let centre = at(20, 20);
        assert!(centre[1] > 0.9 && centre[0] < 0.1, "{centre:?}");
        // The rim runs along the blade's sides (across u): the first and last columns.
        for y in [5, 20, 35] {
            for x in [0, 39] {
                let rim = at(x, y);
                assert!(rim[0] > 0.5 && rim[1] < 0.5, "({x}, {y}): {rim:?}");
            }
        }
        // A material that does not vary is not baked.
        assert!(b.bake(root + 1000, &s.meshes[0], Side::Front, 8).is_none());
    }
}

#[cfg(test)]
mod normal_tests {
    use super::tests::square;
    use super::*;
    use sprig_material::{Node, Value};
    use sprig_scene::Appearance;

    /// A square bumped by a height that rises along +u: its normals lean towards −u
    /// (x < 0), not along v, and point out of the surface.
    #[test]
    fn bumps_bake_into_tangent_space_normals() {
        let dir = std::env::temp_dir().join(format!("sprig-bake-bump-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ramp = image::RgbImage::from_fn(64, 64, |x, _| image::Rgb([(x * 4) as u8; 3]));
        ramp.save(dir.join("ramp.png")).unwrap();
        let mut s = Scene {
            asset_dir: dir.clone(),
            ..Scene::default()
        };
        let lib = &mut s.materials;
        let mut node =
            |shader: &str, params: Vec<(&str, Value)>| lib.intern(Node::new(shader, params));
        let height = node(
            "texture_bumpmap_normal",
            vec![
                ("texture", Value::String("ramp.png".into())),
                ("bump_scale", Value::Float(20.0)),
            ],
        );
        let green = node("lambert", vec![("diffuse", Value::linear([0.1, 0.5, 0.1]))]);
        let root = node(
            "bumpmap",
            vec![
                ("bump", Value::Node(height)),
                ("shader", Value::Node(green)),
            ],
        );
        s.materials.add_material(root);
        s.appearances.push(Appearance {
            material: Some(root.0),
            ..Appearance::default()
        });
        let m = square();
        let b = ShadeBaker::new(&s);
        assert!(b.varies(root.0), "{:?}", b.warnings);
        assert!(
            b.bake(root.0, &m, Side::Front, 8).is_none(),
            "its colour does not vary"
        );
        let n = b.bake_normals(root.0, &m, 16).expect("bumps");
        let c = n.rgb[8 * 16 + 8];
        assert!(c[0] < -0.05 && c[1].abs() < 0.02 && c[2] > 0.9, "{c:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The exporters' baker (glTF, USD): the path tracer's shading.
impl sprig_export::Baker for ShadeBaker {
    fn varies(&self, root: u32) -> bool {
        ShadeBaker::varies(self, root)
    }

    fn per_mesh(&self, root: u32) -> bool {
        ShadeBaker::per_mesh(self, root)
    }

    fn bake(&self, root: u32, mesh: &Mesh, side: Side, size: u32) -> Option<(u32, Vec<[f32; 3]>)> {
        ShadeBaker::bake(self, root, mesh, side, size).map(|b| (b.size, b.rgb))
    }

    fn bake_normals(&self, root: u32, mesh: &Mesh, size: u32) -> Option<(u32, Vec<[f32; 3]>)> {
        ShadeBaker::bake_normals(self, root, mesh, size).map(|b| (b.size, b.rgb))
    }
}
