//! glTF 2.0 (`.glb`, or `.gltf` with its `.bin` beside it): the scene for Blender, game
//! engines and the web.
//!
//! - **Meshes** with normals, texture coordinates and tangents, one primitive per
//!   material. A two-sided surface (back faces in the scene) whose sides look alike is
//!   written once with a `doubleSided` material; where the back has its own colour the
//!   back faces are written too, with their normals turned over.
//! - **Materials** from the colour table or from material modules through
//!   [`crate::pbr::PbrMaterials`], the `GLTF` backend of the material dispatcher.
//! - **Repeated surfaces** (the prototypes of `~` surfaces) as nodes sharing a mesh.
//! - **Hairs** as tubes instanced with `EXT_mesh_gpu_instancing`: one tube per template
//!   and radius-to-length ratio (ratios 5 % apart, so a hair's radius is within 2.5 % of
//!   its own), placed by translation, rotation and a uniform scale (its length); or, with
//!   [`HairStyle::Lines`], one line strip per hair.
//! - **Lines, spheres and discs** tessellated.
//! - The L-system's name, seed and counts in the asset's `extras`.

mod buffer;

use crate::Written;
use crate::pbr::Pbr;
use crate::surfaces::{Looks, MaterialKey, Prim, split};
use buffer::Buffers;
use gltf_json as json;
use json::validation::Checked::Valid;
use sprig_material::Renderer;
use sprig_scene::tessellate::{self, Vertex};
use sprig_scene::{AppearanceId, Mesh, Scene, Side};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How hairs are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HairStyle {
    /// Tubes of `hair_sides` sides, instanced.
    Tubes,
    /// One line strip per hair (no width).
    Lines,
    /// Left out.
    Off,
}

/// What the asset's `extras` tell of where the scene came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metadata {
    /// The L-system file.
    pub name: String,
    pub seed: Option<u64>,
    pub modules: usize,
    pub steps: u32,
}

/// The glTF 2.0 exporter: `.glb`, or `.gltf` with its `.bin` beside it.
#[derive(Debug, Clone, Copy)]
pub struct Gltf {
    pub binary: bool,
}

impl crate::Exporter for Gltf {
    fn export(
        &self,
        scene: &Scene,
        path: &Path,
        opts: &crate::ExportOptions,
        baker: Option<&dyn crate::Baker>,
    ) -> Result<Written, String> {
        write_gltf(scene, path, opts, self.binary, baker)
    }
}

/// Writes the scene to `path` (`.glb` where `binary`, else `.gltf` + `.bin`); `baker`
/// bakes the materials that vary over texture space (without one they fall back to a
/// colour).
pub fn write_gltf(
    scene: &Scene,
    path: &Path,
    opts: &crate::ExportOptions,
    binary: bool,
    baker: Option<&dyn crate::Baker>,
) -> Result<Written, String> {
    let mut w = Writer::new(scene, opts, baker);
    w.meshes();
    w.prototypes();
    w.primitives();
    match opts.hairs {
        HairStyle::Tubes => w.hair_tubes(),
        HairStyle::Lines => w.hair_lines(),
        HairStyle::Off => {}
    }
    w.finish(path, binary)
}

struct Writer<'s> {
    scene: &'s Scene,
    opts: &'s crate::ExportOptions,
    root: json::Root,
    buf: Buffers,
    looks: Looks<'s>,
    materials: HashMap<MaterialKey, json::Index<json::Material>>,
    /// Image textures by file and whether they clamp at the edges.
    textures: HashMap<(PathBuf, bool), Option<json::Index<json::Texture>>>,
    nodes: Vec<json::Index<json::Node>>,
    written: Written,
    uses_transmission: bool,
    uses_specular: bool,
    uses_instancing: bool,
}

impl<'s> Writer<'s> {
    fn new(
        scene: &'s Scene,
        opts: &'s crate::ExportOptions,
        baker: Option<&'s dyn crate::Baker>,
    ) -> Self {
        Writer {
            scene,
            opts,
            root: json::Root::default(),
            buf: Buffers::default(),
            looks: Looks::with_baker(scene, Renderer::Gltf, baker, opts.bake_size),
            materials: HashMap::new(),
            textures: HashMap::new(),
            nodes: Vec::new(),
            written: Written::default(),
            uses_transmission: false,
            uses_specular: false,
            uses_instancing: false,
        }
    }

    fn material(&mut self, key: MaterialKey) -> json::Index<json::Material> {
        if let Some(&m) = self.materials.get(&key) {
            return m;
        }
        let (a, side, double, bake) = key;
        let pbr = self.looks.of(key);
        let baked = if bake > 0 {
            format!("_baked{bake}")
        } else {
            String::new()
        };
        let m = self.push_material(&pbr, double, format!("a{a}{}{baked}", side_suffix(side)));
        self.materials.insert(key, m);
        m
    }

    fn texture(&mut self, file: &Path, clamp: bool) -> Option<json::Index<json::Texture>> {
        let key = (file.to_path_buf(), clamp);
        if let Some(t) = self.textures.get(&key) {
            return *t;
        }
        let t = self.load_texture(file, clamp);
        self.textures.insert(key, t);
        t
    }

    /// A baked texture, embedded.
    fn png_texture(&mut self, png: &[u8]) -> json::Index<json::Texture> {
        let view = self.buf.view(&mut self.root, png, None);
        self.image_texture(view, "image/png", None, false)
    }

    fn image_texture(
        &mut self,
        view: json::Index<json::buffer::View>,
        mime: &str,
        name: Option<String>,
        clamp: bool,
    ) -> json::Index<json::Texture> {
        let wrap = if clamp {
            json::texture::WrappingMode::ClampToEdge
        } else {
            json::texture::WrappingMode::Repeat
        };
        let image = self.root.push(json::Image {
            buffer_view: Some(view),
            mime_type: Some(json::image::MimeType(mime.into())),
            name,
            uri: None,
            extensions: None,
            extras: None,
        });
        let sampler = self.root.push(json::texture::Sampler {
            mag_filter: Some(Valid(json::texture::MagFilter::Linear)),
            min_filter: Some(Valid(json::texture::MinFilter::LinearMipmapLinear)),
            wrap_s: Valid(wrap),
            wrap_t: Valid(wrap),
            ..Default::default()
        });
        self.root.push(json::Texture {
            name: None,
            sampler: Some(sampler),
            source: image,
            extensions: None,
            extras: None,
        })
    }

    fn load_texture(&mut self, file: &Path, clamp: bool) -> Option<json::Index<json::Texture>> {
        let ext = file
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let mime = match ext.as_deref() {
            Some("png") => "image/png",
            Some("jpg" | "jpeg") => "image/jpeg",
            _ => {
                self.written.warnings.push(format!(
                    "glTF takes PNG and JPEG textures only: `{}` is left out",
                    file.display()
                ));
                return None;
            }
        };
        let bytes = match std::fs::read(file) {
            Ok(b) => b,
            Err(e) => {
                self.written
                    .warnings
                    .push(format!("cannot read the texture `{}`: {e}", file.display()));
                return None;
            }
        };
        let view = self.buf.view(&mut self.root, &bytes, None);
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        Some(self.image_texture(view, mime, name, clamp))
    }

    fn push_material(
        &mut self,
        p: &Pbr,
        double: bool,
        name: String,
    ) -> json::Index<json::Material> {
        let texture = match &p.baked {
            Some(png) => Some(self.png_texture(png)),
            None => p.texture.clone().and_then(|f| self.texture(&f, p.clamp)),
        };
        let mut ext = json::extensions::material::Material::default();
        if let Some((ior, color)) = p.specular_ior() {
            self.uses_specular = true;
            ext.specular = Some(json::extensions::material::Specular {
                specular_factor: json::extensions::material::SpecularFactor(1.0),
                specular_texture: None,
                specular_color_factor: json::extensions::material::SpecularColorFactor(color),
                specular_color_texture: None,
                extras: None,
            });
            ext.ior = Some(json::extensions::material::Ior {
                ior: json::extensions::material::IndexOfRefraction(ior),
                extras: None,
            });
        }
        let mut base_color = p.base_color;
        if let Some((factor, base, color, _)) = p.diffuse_transmission() {
            self.uses_transmission = true;
            // A texture carries the base's gain itself (baked so, `Looks::bake`).
            if texture.is_none() {
                base_color[..3].copy_from_slice(&base);
            } else if p.baked.is_none() {
                let w = format!(
                    "glTF: a translucent material's image texture cannot carry KHR_materials_diffuse_transmission's gain; its reflection is {:.0} % darker (bake it: --bake-size)",
                    factor * 100.0
                );
                if !self.written.warnings.contains(&w) {
                    self.written.warnings.push(w);
                }
            }
            ext.others.insert(
                DIFFUSE_TRANSMISSION.into(),
                serde_json::json!({
                    "diffuseTransmissionFactor": factor,
                    "diffuseTransmissionColorFactor": color,
                }),
            );
        }
        let normal_texture = p.normals.as_ref().and_then(|n| {
            let png = crate::png::encode_normals(n.0, &n.1, true).ok()?;
            Some(json::material::NormalTexture {
                index: self.png_texture(&png),
                scale: 1.0,
                tex_coord: 0,
                extensions: None,
                extras: None,
            })
        });
        let has_ext = ext.specular.is_some() || ext.ior.is_some() || !ext.others.is_empty();
        self.root.push(json::Material {
            alpha_mode: Valid(if p.blend {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            double_sided: double,
            name: Some(name),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(
                    base_color.map(|c| c.clamp(0.0, 1.0)),
                ),
                base_color_texture: texture.map(|index| json::texture::Info {
                    index,
                    tex_coord: 0,
                    extensions: None,
                    extras: None,
                }),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(p.roughness.clamp(0.0, 1.0)),
                ..Default::default()
            },
            emissive_factor: json::material::EmissiveFactor(p.emissive),
            normal_texture,
            extensions: has_ext.then_some(ext),
            ..Default::default()
        })
    }

    /// A glTF mesh of one scene mesh, a primitive per material.
    fn mesh(
        &mut self,
        mesh: &Mesh,
        mesh_id: usize,
        name: String,
    ) -> Option<json::Index<json::Mesh>> {
        let prims: Vec<(json::Index<json::Material>, Prim)> = split(mesh, mesh_id, &self.looks)
            .into_iter()
            .map(|(key, p)| (self.material(key), p))
            .collect();
        self.push_mesh(prims, name, true)
    }

    /// A mesh of these primitives; `count`: its triangles are the scene's (not a hair
    /// tube's, written once for many hairs).
    fn push_mesh(
        &mut self,
        prims: Vec<(json::Index<json::Material>, Prim)>,
        name: String,
        count: bool,
    ) -> Option<json::Index<json::Mesh>> {
        if prims.is_empty() {
            return None;
        }
        let mut primitives = Vec::new();
        for (material, p) in prims {
            if count {
                self.written.triangles += p.indices.len() / 3;
            }
            primitives.push(self.buf.primitive(
                &mut self.root,
                &p,
                material,
                json::mesh::Mode::Triangles,
            ));
        }
        Some(self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some(name),
            primitives,
            weights: None,
        }))
    }

    fn node(&mut self, node: json::Node) {
        let n = self.root.push(node);
        self.nodes.push(n);
    }

    fn meshes(&mut self) {
        for k in 0..self.scene.meshes.len() {
            let mesh = &self.scene.meshes[k];
            if let Some(m) = self.mesh(mesh, k, format!("mesh{k}")) {
                self.node(plain_node(m, format!("mesh{k}")));
            }
        }
    }

    /// Placed surfaces: one mesh per prototype and set of appearances, one node per
    /// placement.
    fn prototypes(&mut self) {
        // Each mesh made with its triangles, counted again for every node that places it.
        type Made = (json::Index<json::Mesh>, usize);
        let mut made: HashMap<(usize, AppearanceId, Vec<AppearanceId>), Made> = HashMap::new();
        for (k, inst) in self.scene.instances.iter().enumerate() {
            let Some(proto) = self.scene.prototypes.get(inst.prototype) else {
                continue;
            };
            let key = (
                inst.prototype,
                inst.appearance,
                inst.part_appearances.clone(),
            );
            let mesh = match made.get(&key) {
                Some(&(m, triangles)) => {
                    self.written.triangles += triangles;
                    m
                }
                None => {
                    let before = self.written.triangles;
                    let mut local = proto.clone();
                    for a in &mut local.appearances {
                        *a = inst
                            .part_appearances
                            .get(*a as usize)
                            .copied()
                            .unwrap_or(inst.appearance);
                    }
                    let id = self.scene.meshes.len() + k;
                    let Some(m) = self.mesh(&local, id, format!("surface{}", inst.prototype))
                    else {
                        continue;
                    };
                    made.insert(key, (m, self.written.triangles - before));
                    m
                }
            };
            let [a, b, c] = inst.linear;
            let t = inst.translation;
            let matrix = [
                a[0], a[1], a[2], 0.0, b[0], b[1], b[2], 0.0, c[0], c[1], c[2], 0.0, t[0], t[1],
                t[2], 1.0,
            ];
            self.node(json::Node {
                matrix: Some(matrix),
                ..plain_node(mesh, format!("surface{k}"))
            });
        }
    }

    /// Lines, spheres and discs, tessellated, one mesh.
    fn primitives(&mut self) {
        let sides = self.opts.round_sides.clamp(3, 256);
        let mut by_look: Vec<(AppearanceId, Vec<[Vertex; 3]>)> = Vec::new();
        let mut add = |a: AppearanceId, tris: Vec<[Vertex; 3]>| match by_look
            .iter_mut()
            .find(|(x, _)| *x == a)
        {
            Some((_, v)) => v.extend(tris),
            None => by_look.push((a, tris)),
        };
        for l in &self.scene.lines {
            let mut t = Vec::new();
            let (r0, r1) = (l.width_start / 2.0, l.width_end / 2.0);
            tessellate::cylinder(l.start, l.end, r0, r1, sides, &mut t);
            add(l.appearance, t);
        }
        for s in &self.scene.spheres {
            let mut t = Vec::new();
            tessellate::sphere(s.center, s.radius, sides / 2 + 1, sides, &mut t);
            add(s.appearance, t);
        }
        for d in &self.scene.discs {
            let mut t = Vec::new();
            tessellate::disc(d.center, d.normal, d.radius, sides * 2, &mut t);
            add(d.appearance, t);
        }
        let prims: Vec<_> = by_look
            .into_iter()
            .map(|(a, tris)| {
                (
                    self.material((a, Side::Front, true, 0)),
                    Prim::from_vertices(&tris),
                )
            })
            .filter(|(_, p)| !p.indices.is_empty())
            .collect();
        if let Some(m) = self.push_mesh(prims, "primitives".into(), true) {
            self.node(plain_node(m, "primitives".into()));
        }
    }

    fn finish(mut self, path: &Path, binary: bool) -> Result<Written, String> {
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: None,
            name: Some("sprig".into()),
            nodes: std::mem::take(&mut self.nodes),
        });
        self.root.scene = Some(scene);
        let mut used = Vec::new();
        if self.uses_specular {
            used.push("KHR_materials_specular".to_string());
            used.push("KHR_materials_ior".to_string());
        }
        if self.uses_transmission {
            used.push(DIFFUSE_TRANSMISSION.to_string());
        }
        if self.uses_instancing {
            used.push(INSTANCING.to_string());
        }
        self.root.extensions_used = used;
        let meta = &self.opts.metadata;
        self.root.asset = json::Asset {
            generator: Some(format!("sprig {}", env!("CARGO_PKG_VERSION"))),
            extras: serde_json::value::to_raw_value(&serde_json::json!({
                "lsystem": meta.name,
                "seed": meta.seed,
                "modules": meta.modules,
                "steps": meta.steps,
                "hairs": self.written.hairs,
            }))
            .ok(),
            ..Default::default()
        };
        self.written.materials = self.root.materials.len();
        self.written.warnings.append(&mut self.looks.warnings);
        let files = self.buf.write(self.root, path, binary)?;
        self.written.files = files;
        Ok(self.written)
    }
}

fn side_suffix(side: Side) -> &'static str {
    match side {
        Side::Front => "",
        Side::Back => "_back",
    }
}

fn plain_node(mesh: json::Index<json::Mesh>, name: String) -> json::Node {
    json::Node {
        mesh: Some(mesh),
        name: Some(name),
        ..Default::default()
    }
}

const DIFFUSE_TRANSMISSION: &str = "KHR_materials_diffuse_transmission";
const INSTANCING: &str = "EXT_mesh_gpu_instancing";

mod hairs;

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_scene::MeshKind;

    /// A square in the xy plane whose uv runs with x and y (v up, sprig's convention).
    fn square() -> Scene {
        let mut s = Scene::default();
        s.appearances.push(Default::default());
        let mut m = Mesh::new(MeshKind::Polygon);
        let t = [1.0, 0.0, 0.0, 1.0];
        for (p, uv) in [
            ([0.0, 0.0, 0.0], [0.0, 0.0]),
            ([1.0, 0.0, 0.0], [1.0, 0.0]),
            ([1.0, 1.0, 0.0], [1.0, 1.0]),
            ([0.0, 1.0, 0.0], [0.0, 1.0]),
        ] {
            m.vertex(p, [0.0, 0.0, 1.0], uv, t);
        }
        m.triangle([0, 1, 2], Side::Front, 0, 0);
        m.triangle([0, 2, 3], Side::Front, 0, 0);
        s.meshes.push(m);
        s
    }

    fn floats(bin: &[u8], j: &serde_json::Value, accessor: u64, n: usize) -> Vec<Vec<f32>> {
        let a = &j["accessors"][accessor as usize];
        let view = &j["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let count = a["count"].as_u64().unwrap() as usize;
        (0..count)
            .map(|i| {
                (0..n)
                    .map(|k| {
                        let at = offset + 4 * (i * n + k);
                        f32::from_le_bytes(bin[at..at + 4].try_into().unwrap())
                    })
                    .collect()
            })
            .collect()
    }

    /// v turns over (glTF's images run down), and with it the tangent's w.
    #[test]
    fn texture_coordinates_follow_gltf_convention() {
        let dir = std::env::temp_dir().join(format!("sprig-gltf-uv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("square.gltf");
        let w = write_gltf(
            &square(),
            &path,
            &crate::ExportOptions::default(),
            false,
            None,
        )
        .unwrap();
        assert_eq!(w.triangles, 2);
        let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let bin = std::fs::read(dir.join("square.bin")).unwrap();
        let attrs = &j["meshes"][0]["primitives"][0]["attributes"];
        let pos = floats(&bin, &j, attrs["POSITION"].as_u64().unwrap(), 3);
        let uv = floats(&bin, &j, attrs["TEXCOORD_0"].as_u64().unwrap(), 2);
        let tan = floats(&bin, &j, attrs["TANGENT"].as_u64().unwrap(), 4);
        for ((p, uv), t) in pos.iter().zip(&uv).zip(&tan) {
            assert_eq!(uv[0], p[0]);
            assert_eq!(
                uv[1],
                1.0 - p[1],
                "the top of the square is the image's top row"
            );
            assert_eq!(t[3], -1.0);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
