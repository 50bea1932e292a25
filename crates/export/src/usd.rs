//! OpenUSD (`.usda` text, `.usdc` binary, `.usdz` packages): the scene for film pipelines
//! (Houdini, Omniverse, Blender). The scene is walked once into a [`layer::Layer`], which
//! [`layer::Text`] writes as text and [`crate_file::Crate`] as a crate file (version
//! 0.8.0, written by hand: see there why).
//!
//! - `/plant` (the default prim, Y up, 1 unit = 1 metre) holds a `Mesh` per scene mesh
//!   and sidedness, with `primvars:st`, vertex normals and a `GeomSubset` per material
//!   (family `materialBind`); two-sided surfaces whose sides look alike are written once
//!   with `doubleSided`, others with their back faces (normals turned over).
//! - Materials: `UsdPreviewSurface` from the colour table or material modules (the `USD`
//!   backend of the material dispatcher, [`crate::pbr::PbrMaterials`]): diffuse colour or
//!   a `UsdUVTexture` (the image copied beside the file), roughness, the specular colour in
//!   the specular workflow, opacity, emission. Diffuse transmission has no preview-surface
//!   input: translucent materials also get a thin-walled MaterialX `standard_surface`
//!   (`outputs:mtlx:surface`) that carries it, and a warning says their preview surface
//!   is opaque.
//! - Placed surfaces (`~`) as a `PointInstancer` over one prototype per surface and set
//!   of colours.
//! - Hairs as `BasisCurves` (linear, one curve per hair, a width per vertex).
//! - Lines, spheres and discs tessellated into one mesh.

use crate::Written;
use crate::pbr::Pbr;
use crate::surfaces::{Looks, MaterialKey, Prim, split};
use sprig_material::Renderer;
use sprig_scene::tessellate::{self, Vertex};
use sprig_scene::{AppearanceId, Mesh, Scene, Side};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

pub mod crate_file;
pub mod layer;

use crate_file::Crate;
use layer::{Attribute, Layer, LayerInfo, PrimMeta, Text, Value};

/// The OpenUSD exporter: `.usda` text or a `.usdc` crate file with its textures beside
/// it, or a `.usdz` package.
#[derive(Debug, Clone, Copy)]
pub struct Usd {
    /// [`crate::Format::Usda`], [`crate::Format::Usdc`] or [`crate::Format::Usdz`].
    pub format: crate::Format,
}

impl crate::Exporter for Usd {
    fn export(
        &self,
        scene: &Scene,
        path: &Path,
        opts: &crate::ExportOptions,
        baker: Option<&dyn crate::Baker>,
    ) -> Result<Written, String> {
        match self.format {
            crate::Format::Usdz => write_usdz(scene, path, opts, baker),
            crate::Format::Usdc => write_usdc(scene, path, opts, baker),
            _ => write_usda(scene, path, opts, baker),
        }
    }
}

/// Writes the scene to `path` as USD text; `baker` bakes the materials that vary over
/// texture space (without one they fall back to a colour).
pub fn write_usda(
    scene: &Scene,
    path: &Path,
    opts: &crate::ExportOptions,
    baker: Option<&dyn crate::Baker>,
) -> Result<Written, String> {
    let out = crate::create(path)?;
    write_layer(scene, path, opts, baker, &mut Text::new(out))
}

/// Writes the scene to `path` as a binary crate file ([`crate_file`]), the same layer
/// as [`write_usda`]'s text.
pub fn write_usdc(
    scene: &Scene,
    path: &Path,
    opts: &crate::ExportOptions,
    baker: Option<&dyn crate::Baker>,
) -> Result<Written, String> {
    let out = crate::create(path)?;
    write_layer(scene, path, opts, baker, &mut Crate::new(out))
}

/// The scene walked once into `out`, whichever file it writes.
fn write_layer(
    scene: &Scene,
    path: &Path,
    opts: &crate::ExportOptions,
    baker: Option<&dyn crate::Baker>,
    out: &mut dyn Layer,
) -> Result<Written, String> {
    let mut w = UsdWriter {
        scene,
        opts,
        looks: Looks::with_baker(scene, Renderer::Usd, baker, opts.bake_size),
        materials: Vec::new(),
        material_index: HashMap::new(),
        textures: HashMap::new(),
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        stem: path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into()),
        written: Written::default(),
        transmission_warned: false,
    };
    let io = |e: std::io::Error| format!("cannot write `{}`: {e}", path.display());
    w.header(out).map_err(io)?;
    w.meshes(out).map_err(io)?;
    w.instances(out).map_err(io)?;
    w.primitives(out).map_err(io)?;
    w.hairs(out).map_err(io)?;
    w.write_materials(out).map_err(io)?;
    out.end_prim().map_err(io)?;
    out.finish().map_err(io)?;
    w.written.files.insert(0, path.to_path_buf());
    w.written.materials = w.materials.len();
    w.written.warnings.append(&mut w.looks.warnings);
    Ok(w.written)
}

/// Writes the scene to `path` as `.usdz`: the USD text and its textures in a zip whose
/// files are stored uncompressed and start at 64-byte boundaries, the layer first (the
/// package rules usd-core's `UsdzPackageValidator` checks).
pub fn write_usdz(
    scene: &Scene,
    path: &Path,
    opts: &crate::ExportOptions,
    baker: Option<&dyn crate::Baker>,
) -> Result<Written, String> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    crate::output_folder(path)?;
    let parts = path.with_extension("usdz-parts");
    let cannot =
        |p: &Path, e: &dyn std::fmt::Display| format!("cannot write `{}`: {e}", p.display());
    std::fs::create_dir_all(&parts).map_err(|e| cannot(&parts, &e))?;
    let packed = (|| {
        let mut w = write_usda(scene, &parts.join(format!("{stem}.usda")), opts, baker)?;
        let file = std::fs::File::create(path).map_err(|e| cannot(path, &e))?;
        let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(file));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            .with_alignment(64);
        for f in &w.files {
            let name = f
                .strip_prefix(&parts)
                .unwrap_or(f)
                .to_string_lossy()
                .replace('\\', "/");
            zip.start_file(name, options)
                .map_err(|e| cannot(path, &e))?;
            let mut src = std::fs::File::open(f).map_err(|e| cannot(f, &e))?;
            std::io::copy(&mut src, &mut zip).map_err(|e| cannot(path, &e))?;
        }
        zip.finish().map_err(|e| cannot(path, &e))?;
        w.files = vec![path.to_path_buf()];
        Ok(w)
    })();
    let _ = std::fs::remove_dir_all(&parts);
    packed
}

struct UsdWriter<'s> {
    scene: &'s Scene,
    opts: &'s crate::ExportOptions,
    looks: Looks<'s>,
    /// Materials used, in order, with their prim names.
    materials: Vec<(MaterialKey, String)>,
    material_index: HashMap<MaterialKey, usize>,
    /// Textures copied beside the file: source → relative path (None: could not be).
    textures: HashMap<PathBuf, Option<String>>,
    dir: PathBuf,
    stem: String,
    written: Written,
    transmission_warned: bool,
}

/// Per-vertex primvars' metadata.
const VERTEX: &[(&str, &str)] = &[("interpolation", "vertex")];
/// Prims bound to a material.
const BOUND: &[PrimMeta] = &[PrimMeta::ApiSchemas(&["MaterialBindingAPI"])];

fn extent(points: &[[f32; 3]]) -> [[f32; 3]; 2] {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if points.is_empty() {
        return [[0.0; 3]; 2];
    }
    [lo, hi]
}

/// Indices as USD's `int[]`.
fn ints(v: impl Iterator<Item = usize>) -> Vec<i32> {
    v.map(|x| x as i32).collect()
}

impl UsdWriter<'_> {
    fn header(&self, out: &mut dyn Layer) -> std::io::Result<()> {
        let m = &self.opts.metadata;
        let generator = format!("sprig {}", env!("CARGO_PKG_VERSION"));
        let mut custom = vec![
            ("generator", Value::String(&generator)),
            ("lsystem", Value::String(&m.name)),
        ];
        if let Some(seed) = m.seed {
            custom.push(("seed", Value::Int64(seed as i64)));
        }
        custom.push(("modules", Value::Int64(m.modules as i64)));
        custom.push(("steps", Value::Int(m.steps as i32)));
        custom.push(("hairs", Value::Int64(self.scene.hairs.len() as i64)));
        out.start(&LayerInfo {
            custom,
            default_prim: "plant",
            meters_per_unit: 1.0,
            up_axis: "Y",
        })?;
        out.begin_prim("Xform", "plant", &[PrimMeta::Kind("component")])
    }

    /// The material prim's path for a key (defined at the end).
    fn material(&mut self, key: MaterialKey) -> String {
        let k = *self.material_index.entry(key).or_insert_with(|| {
            let back = if key.1 == Side::Back { "_back" } else { "" };
            let name = format!("m{}_a{}{back}", self.materials.len(), key.0);
            self.materials.push((key, name));
            self.materials.len() - 1
        });
        format!("/plant/Materials/{}", self.materials[k].1)
    }

    /// A Mesh prim of parts sharing one sidedness, a GeomSubset per part.
    fn mesh_prim(
        &mut self,
        out: &mut dyn Layer,
        name: &str,
        parts: &[(MaterialKey, Prim)],
        double: bool,
    ) -> std::io::Result<usize> {
        let points: Vec<[f32; 3]> = parts
            .iter()
            .flat_map(|(_, p)| p.positions.iter().copied())
            .collect();
        if points.is_empty() {
            return Ok(0);
        }
        let has_uv = parts.iter().all(|(_, p)| p.uvs.len() == p.positions.len());
        let faces: usize = parts.iter().map(|(_, p)| p.indices.len() / 3).sum();
        out.begin_prim("Mesh", name, BOUND)?;
        out.attribute(&Attribute::uniform(
            "bool",
            "doubleSided",
            Value::Bool(double),
        ))?;
        let bounds = extent(&points);
        out.attribute(&Attribute::new(
            "float3[]",
            "extent",
            Value::Float3s(&bounds),
        ))?;
        out.attribute(&Attribute::new(
            "int[]",
            "faceVertexCounts",
            Value::Ints(&vec![3; faces]),
        ))?;
        let mut base = 0u32;
        let mut all = Vec::with_capacity(faces * 3);
        for (_, p) in parts {
            all.extend(p.indices.iter().map(|i| (i + base) as i32));
            base += p.positions.len() as u32;
        }
        out.attribute(&Attribute::new(
            "int[]",
            "faceVertexIndices",
            Value::Ints(&all),
        ))?;
        drop(all);
        let normals: Vec<[f32; 3]> = parts
            .iter()
            .flat_map(|(_, p)| p.normals.iter().copied())
            .collect();
        out.attribute(
            &Attribute::new("normal3f[]", "normals", Value::Float3s(&normals)).with_meta(VERTEX),
        )?;
        drop(normals);
        out.attribute(&Attribute::new(
            "point3f[]",
            "points",
            Value::Float3s(&points),
        ))?;
        if has_uv {
            let uvs: Vec<[f32; 2]> = parts
                .iter()
                .flat_map(|(_, p)| p.uvs.iter().copied())
                .collect();
            out.attribute(
                &Attribute::new("texCoord2f[]", "primvars:st", Value::Float2s(&uvs))
                    .with_meta(VERTEX),
            )?;
        }
        out.attribute(&Attribute::uniform(
            "token",
            "subdivisionScheme",
            Value::Token("none"),
        ))?;
        out.attribute(&Attribute::uniform(
            "token",
            "subsetFamily:materialBind:familyType",
            Value::Token("nonOverlapping"),
        ))?;
        let mut first = 0usize;
        for (k, (key, p)) in parts.iter().enumerate() {
            let n = p.indices.len() / 3;
            let material = self.material(*key);
            out.begin_prim("GeomSubset", &format!("part{k}"), BOUND)?;
            out.attribute(&Attribute::uniform(
                "token",
                "elementType",
                Value::Token("face"),
            ))?;
            out.attribute(&Attribute::uniform(
                "token",
                "familyName",
                Value::Token("materialBind"),
            ))?;
            out.attribute(&Attribute::new(
                "int[]",
                "indices",
                Value::Ints(&ints(first..first + n)),
            ))?;
            out.relationship("material:binding", &[&material], false)?;
            out.end_prim()?;
            first += n;
        }
        out.end_prim()?;
        Ok(faces)
    }

    /// A scene mesh as one or two Mesh prims (double-sided parts, single-sided parts).
    fn mesh(
        &mut self,
        out: &mut dyn Layer,
        mesh: &Mesh,
        mesh_id: usize,
        name: &str,
    ) -> std::io::Result<usize> {
        let parts = split(mesh, mesh_id, &self.looks);
        let (double, single): (Vec<_>, Vec<_>) = parts.into_iter().partition(|(k, _)| k.2);
        let a = self.mesh_prim(out, &format!("{name}_two_sided"), &double, true)?;
        let b = self.mesh_prim(out, name, &single, false)?;
        Ok(a + b)
    }

    fn meshes(&mut self, out: &mut dyn Layer) -> std::io::Result<()> {
        let scene = self.scene;
        for (k, mesh) in scene.meshes.iter().enumerate() {
            self.written.triangles += self.mesh(out, mesh, k, &format!("mesh{k}"))?;
        }
        Ok(())
    }

    /// Placed surfaces: a PointInstancer whose prototypes are the surfaces with their
    /// colours.
    fn instances(&mut self, out: &mut dyn Layer) -> std::io::Result<()> {
        let scene = self.scene;
        if scene.instances.is_empty() {
            return Ok(());
        }
        let mut protos: Vec<(usize, AppearanceId, Vec<AppearanceId>)> = Vec::new();
        let mut index = Vec::with_capacity(scene.instances.len());
        for inst in &scene.instances {
            let key = (
                inst.prototype,
                inst.appearance,
                inst.part_appearances.clone(),
            );
            let k = protos.iter().position(|p| *p == key).unwrap_or_else(|| {
                protos.push(key);
                protos.len() - 1
            });
            index.push(k);
        }
        out.begin_prim("PointInstancer", "surfaces", &[])?;
        let mut tris = Vec::with_capacity(protos.len());
        for (k, (proto, appearance, parts)) in protos.iter().enumerate() {
            let mut local = scene.prototypes[*proto].clone();
            for a in &mut local.appearances {
                *a = parts.get(*a as usize).copied().unwrap_or(*appearance);
            }
            out.begin_prim("Xform", &format!("prototype{k}"), &[])?;
            let id = scene.meshes.len() + k;
            tris.push(self.mesh(out, &local, id, "surface")?);
            out.end_prim()?;
        }
        for &k in &index {
            self.written.triangles += tris[k];
        }
        let (mut positions, mut orientations, mut scales) = (Vec::new(), Vec::new(), Vec::new());
        for inst in &scene.instances {
            let m = glam::Affine3A::from_mat3_translation(
                glam::Mat3::from_cols_array_2d(&inst.linear),
                glam::Vec3::from(inst.translation),
            );
            let (s, r, t) = m.to_scale_rotation_translation();
            positions.push(t.to_array());
            let q = r.normalize();
            orientations.push([q.w, q.x, q.y, q.z]);
            scales.push(s.to_array());
        }
        out.attribute(&Attribute::new(
            "int[]",
            "protoIndices",
            Value::Ints(&ints(index.into_iter())),
        ))?;
        out.attribute(&Attribute::new(
            "point3f[]",
            "positions",
            Value::Float3s(&positions),
        ))?;
        out.attribute(&Attribute::new(
            "quath[]",
            "orientations",
            Value::Quaths(&orientations),
        ))?;
        out.attribute(&Attribute::new(
            "float3[]",
            "scales",
            Value::Float3s(&scales),
        ))?;
        let targets: Vec<String> = (0..protos.len())
            .map(|k| format!("/plant/surfaces/prototype{k}"))
            .collect();
        let targets: Vec<&str> = targets.iter().map(String::as_str).collect();
        out.relationship("prototypes", &targets, true)?;
        out.end_prim()
    }

    fn primitives(&mut self, out: &mut dyn Layer) -> std::io::Result<()> {
        let scene = self.scene;
        let sides = self.opts.round_sides.clamp(3, 256);
        let mut by_look: BTreeMap<AppearanceId, Vec<[Vertex; 3]>> = BTreeMap::new();
        for l in &scene.lines {
            let t = by_look.entry(l.appearance).or_default();
            tessellate::cylinder(
                l.start,
                l.end,
                l.width_start / 2.0,
                l.width_end / 2.0,
                sides,
                t,
            );
        }
        for s in &scene.spheres {
            let t = by_look.entry(s.appearance).or_default();
            tessellate::sphere(s.center, s.radius, sides / 2 + 1, sides, t);
        }
        for d in &scene.discs {
            let t = by_look.entry(d.appearance).or_default();
            tessellate::disc(d.center, d.normal, d.radius, sides * 2, t);
        }
        let parts: Vec<(MaterialKey, Prim)> = by_look
            .into_iter()
            .map(|(a, t)| ((a, Side::Front, true, 0), Prim::from_vertices(&t)))
            .filter(|(_, p)| !p.indices.is_empty())
            .collect();
        self.written.triangles += self.mesh_prim(out, "primitives", &parts, true)?;
        Ok(())
    }

    /// One BasisCurves prim per appearance: a linear curve per hair, its widths the
    /// hair's diameters at its vertices.
    fn hairs(&mut self, out: &mut dyn Layer) -> std::io::Result<()> {
        let scene = self.scene;
        let mut groups: BTreeMap<AppearanceId, Vec<usize>> = BTreeMap::new();
        for (i, h) in scene.hairs.iter().enumerate() {
            if scene.hair_templates.get(h.template as usize).is_some() {
                groups.entry(h.appearance).or_default().push(i);
            }
        }
        for (appearance, hairs) in groups {
            let material = self.material((appearance, Side::Front, true, 0));
            let mut points: Vec<[f32; 3]> = Vec::new();
            let mut widths: Vec<f32> = Vec::new();
            let mut counts: Vec<i32> = Vec::with_capacity(hairs.len());
            for &i in &hairs {
                let h = &scene.hairs[i];
                let t = &scene.hair_templates[h.template as usize];
                let before = points.len();
                for (p, r) in h.vertices(t) {
                    points.push(p.into());
                    widths.push(2.0 * r);
                }
                counts.push((points.len() - before) as i32);
            }
            out.begin_prim("BasisCurves", &format!("hairs_a{appearance}"), BOUND)?;
            out.attribute(&Attribute::uniform("token", "type", Value::Token("linear")))?;
            out.attribute(&Attribute::uniform(
                "token",
                "wrap",
                Value::Token("nonperiodic"),
            ))?;
            out.attribute(&Attribute::new(
                "int[]",
                "curveVertexCounts",
                Value::Ints(&counts),
            ))?;
            drop(counts);
            let [lo, hi] = extent(&points);
            let pad = widths.iter().copied().fold(0.0f32, f32::max) / 2.0;
            let bounds = [lo.map(|x| x - pad), hi.map(|x| x + pad)];
            out.attribute(&Attribute::new(
                "float3[]",
                "extent",
                Value::Float3s(&bounds),
            ))?;
            out.attribute(&Attribute::new(
                "point3f[]",
                "points",
                Value::Float3s(&points),
            ))?;
            drop(points);
            out.attribute(
                &Attribute::new("float[]", "widths", Value::Floats(&widths)).with_meta(VERTEX),
            )?;
            out.relationship("material:binding", &[&material], false)?;
            out.end_prim()?;
            self.written.hairs += hairs.len();
        }
        Ok(())
    }

    /// A texture copied beside the file (`STEM-textures/NAME`), its path relative to it.
    fn texture(&mut self, file: &Path) -> Option<String> {
        if let Some(t) = self.textures.get(file) {
            return t.clone();
        }
        let name = file.file_name()?.to_string_lossy().into_owned();
        let rel = format!("{}-textures/{name}", self.stem);
        let dest = self.dir.join(&rel);
        let copied = dest
            .parent()
            .map(std::fs::create_dir_all)
            .transpose()
            .and_then(|_| std::fs::copy(file, &dest));
        let t = match copied {
            Ok(_) => {
                self.written.files.push(dest);
                Some(rel)
            }
            Err(e) => {
                self.written
                    .warnings
                    .push(format!("cannot copy the texture `{}`: {e}", file.display()));
                None
            }
        };
        self.textures.insert(file.to_path_buf(), t.clone());
        t
    }

    /// A baked texture written beside the file (`STEM-textures/NAME.png`).
    fn baked_texture(&mut self, name: &str, png: &[u8]) -> Option<String> {
        let rel = format!("{}-textures/{name}.png", self.stem);
        let dest = self.dir.join(&rel);
        let written = dest
            .parent()
            .map(std::fs::create_dir_all)
            .transpose()
            .and_then(|_| std::fs::write(&dest, png));
        match written {
            Ok(()) => {
                self.written.files.push(dest);
                Some(rel)
            }
            Err(e) => {
                self.written.warnings.push(format!(
                    "cannot write the baked texture `{}`: {e}",
                    dest.display()
                ));
                None
            }
        }
    }

    fn write_materials(&mut self, out: &mut dyn Layer) -> std::io::Result<()> {
        let keys = self.materials.clone();
        if keys.is_empty() {
            return Ok(());
        }
        out.begin_prim("Scope", "Materials", &[])?;
        for (key, name) in keys {
            let pbr = self.looks.of(key);
            self.preview_surface(out, &name, &pbr)?;
        }
        out.end_prim()
    }

    fn preview_surface(&mut self, out: &mut dyn Layer, name: &str, p: &Pbr) -> std::io::Result<()> {
        if p.transmission.is_some() && !self.transmission_warned {
            self.transmission_warned = true;
            self.written.warnings.push(
                "USD's preview surface has no diffuse transmission: translucent leaves carry it in a MaterialX standard_surface (outputs:mtlx:surface); their preview surface is opaque".into(),
            );
        }
        let path = format!("/plant/Materials/{name}");
        let texture = match &p.baked {
            Some(png) => self.baked_texture(name, png),
            None => p.texture.clone().and_then(|f| self.texture(&f)),
        };
        let normals = p.normals.as_ref().and_then(|n| {
            let png = crate::png::encode_normals(n.0, &n.1, false).ok()?;
            self.baked_texture(&format!("{name}_normals"), &png)
        });
        let c = p.base_color;
        let id = |s| Attribute::uniform("token", "info:id", Value::Token(s));
        let st = format!("{path}/st.outputs:result");
        out.begin_prim("Material", name, &[])?;
        out.attribute(&Attribute::connected(
            "token",
            "outputs:surface",
            &format!("{path}/surface.outputs:surface"),
        ))?;
        if let Some(split) = p.diffuse_transmission() {
            standard_surface(out, &path, p, split, texture.as_deref())?;
        }
        out.begin_prim("Shader", "surface", &[])?;
        out.attribute(&id("UsdPreviewSurface"))?;
        let diffuse = format!("{path}/texture.outputs:rgb");
        out.attribute(&match texture {
            Some(_) => Attribute::connected("color3f", "inputs:diffuseColor", &diffuse),
            None => Attribute::new(
                "color3f",
                "inputs:diffuseColor",
                Value::Float3([c[0], c[1], c[2]]),
            ),
        })?;
        let float = |name, x| Attribute::new("float", name, Value::Float(x));
        out.attribute(&float("inputs:roughness", p.roughness))?;
        out.attribute(&float("inputs:metallic", 0.0))?;
        if let Some(sp) = p.specular {
            out.attribute(&Attribute::new(
                "int",
                "inputs:useSpecularWorkflow",
                Value::Int(1),
            ))?;
            out.attribute(&Attribute::new(
                "color3f",
                "inputs:specularColor",
                Value::Float3(sp),
            ))?;
        }
        if c[3] < 1.0 {
            out.attribute(&float("inputs:opacity", c[3]))?;
        }
        let e = p.emissive;
        if e != [0.0; 3] {
            out.attribute(&Attribute::new(
                "color3f",
                "inputs:emissiveColor",
                Value::Float3(e),
            ))?;
        }
        if normals.is_some() {
            out.attribute(&Attribute::connected(
                "normal3f",
                "inputs:normal",
                &format!("{path}/normals.outputs:rgb"),
            ))?;
        }
        out.attribute(&Attribute::declared("token", "outputs:surface"))?;
        out.end_prim()?;
        if let Some(file) = &normals {
            let file = format!("./{file}");
            out.begin_prim("Shader", "normals", &[])?;
            out.attribute(&id("UsdUVTexture"))?;
            out.attribute(&Attribute::new("asset", "inputs:file", Value::Asset(&file)))?;
            out.attribute(&Attribute::new(
                "token",
                "inputs:sourceColorSpace",
                Value::Token("raw"),
            ))?;
            out.attribute(&Attribute::connected("float2", "inputs:st", &st))?;
            out.attribute(&Attribute::new(
                "float4",
                "inputs:scale",
                Value::Float4([2.0, 2.0, 2.0, 1.0]),
            ))?;
            out.attribute(&Attribute::new(
                "float4",
                "inputs:bias",
                Value::Float4([-1.0, -1.0, -1.0, 0.0]),
            ))?;
            out.attribute(&Attribute::declared("float3", "outputs:rgb"))?;
            out.end_prim()?;
        }
        if texture.is_some() || normals.is_some() {
            out.begin_prim("Shader", "st", &[])?;
            out.attribute(&id("UsdPrimvarReader_float2"))?;
            out.attribute(&Attribute::new(
                "string",
                "inputs:varname",
                Value::String("st"),
            ))?;
            out.attribute(&Attribute::declared("float2", "outputs:result"))?;
            out.end_prim()?;
        }
        if let Some(file) = texture {
            let file = format!("./{file}");
            out.begin_prim("Shader", "texture", &[])?;
            out.attribute(&id("UsdUVTexture"))?;
            out.attribute(&Attribute::new("asset", "inputs:file", Value::Asset(&file)))?;
            out.attribute(&Attribute::connected("float2", "inputs:st", &st))?;
            let wrap = if p.clamp && p.baked.is_none() {
                "clamp"
            } else {
                "repeat"
            };
            out.attribute(&Attribute::new("token", "inputs:wrapS", Value::Token(wrap)))?;
            out.attribute(&Attribute::new("token", "inputs:wrapT", Value::Token(wrap)))?;
            out.attribute(&Attribute::new(
                "float4",
                "inputs:scale",
                Value::Float4([c[0], c[1], c[2], 1.0]),
            ))?;
            out.attribute(&Attribute::declared("float3", "outputs:rgb"))?;
            out.end_prim()?;
        }
        out.end_prim()
    }
}

/// A thin-walled MaterialX `standard_surface` for a translucent leaf or petal (the
/// material's `outputs:mtlx:surface`, beside its preview surface): in thin-walled mode
/// `subsurface` is a diffuse transmission mixed with the diffuse reflection by its
/// weight, the split `KHR_materials_diffuse_transmission` makes too
/// ([`Pbr::diffuse_transmission`]: `subsurface` = f, `base_color` and
/// `subsurface_color` its base and colour). (`transmission` is the specular, glass-like
/// kind, not a leaf's.) A texture keeps its colour and `base` carries the 1/(1 − f).
fn standard_surface(
    out: &mut dyn Layer,
    path: &str,
    p: &Pbr,
    (f, base, color, gain): (f32, [f32; 3], [f32; 3], f32),
    texture: Option<&str>,
) -> std::io::Result<()> {
    let float = |name, x| Attribute::new("float", name, Value::Float(x));
    let color3 = |name, c| Attribute::new("color3f", name, Value::Float3(c));
    out.attribute(&Attribute::connected(
        "token",
        "outputs:mtlx:surface",
        &format!("{path}/mtlx_surface.outputs:out"),
    ))?;
    out.begin_prim("Shader", "mtlx_surface", &[])?;
    out.attribute(&Attribute::uniform(
        "token",
        "info:id",
        Value::Token("ND_standard_surface_surfaceshader"),
    ))?;
    let texel = format!("{path}/mtlx_texture.outputs:out");
    match texture {
        Some(_) => {
            out.attribute(&float("inputs:base", gain))?;
            out.attribute(&Attribute::connected(
                "color3f",
                "inputs:base_color",
                &texel,
            ))?;
        }
        None => {
            out.attribute(&float("inputs:base", 1.0))?;
            out.attribute(&color3("inputs:base_color", base))?;
        }
    }
    match p.specular_ior() {
        Some((ior, color)) => {
            out.attribute(&float("inputs:specular", 1.0))?;
            out.attribute(&color3("inputs:specular_color", color))?;
            out.attribute(&float("inputs:specular_IOR", ior))?;
        }
        None => out.attribute(&float("inputs:specular", 0.0))?,
    }
    out.attribute(&float("inputs:specular_roughness", p.roughness))?;
    out.attribute(&float("inputs:subsurface", f))?;
    out.attribute(&color3("inputs:subsurface_color", color))?;
    out.attribute(&Attribute::new(
        "bool",
        "inputs:thin_walled",
        Value::Bool(true),
    ))?;
    let a = p.base_color[3];
    if a < 1.0 {
        out.attribute(&color3("inputs:opacity", [a; 3]))?;
    }
    if p.emissive != [0.0; 3] {
        out.attribute(&float("inputs:emission", 1.0))?;
        out.attribute(&color3("inputs:emission_color", p.emissive))?;
    }
    out.attribute(&Attribute::declared("token", "outputs:out"))?;
    out.end_prim()?;
    if let Some(file) = texture {
        let file = format!("./{file}");
        out.begin_prim("Shader", "mtlx_texture", &[])?;
        out.attribute(&Attribute::uniform(
            "token",
            "info:id",
            Value::Token("ND_image_color3"),
        ))?;
        out.attribute(
            &Attribute::new("asset", "inputs:file", Value::Asset(&file))
                .with_meta(&[("colorSpace", "srgb_texture")]),
        )?;
        let mode = if p.clamp && p.baked.is_none() {
            "clamp"
        } else {
            "periodic"
        };
        out.attribute(&Attribute::new(
            "string",
            "inputs:uaddressmode",
            Value::String(mode),
        ))?;
        out.attribute(&Attribute::new(
            "string",
            "inputs:vaddressmode",
            Value::String(mode),
        ))?;
        out.attribute(&Attribute::declared("color3f", "outputs:out"))?;
        out.end_prim()?;
    }
    Ok(())
}
