//! OpenUSD as text (`.usda`): the scene for film pipelines (Houdini, Omniverse, Blender).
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

use crate::pbr::Pbr;
use crate::surfaces::{Looks, MaterialKey, Prim, split};
use crate::{Metadata, Written};
use sprig_material::Renderer;
use sprig_scene::tessellate::{self, Vertex};
use sprig_scene::{AppearanceId, Mesh, Scene, Side};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct UsdOptions {
    /// Sides of tubes, discs and spheres.
    pub round_sides: usize,
    /// Baked textures' size (texels on a side).
    pub bake_size: u32,
    pub metadata: Metadata,
}

impl Default for UsdOptions {
    fn default() -> Self {
        UsdOptions {
            round_sides: 8,
            bake_size: 512,
            metadata: Metadata::default(),
        }
    }
}

/// The OpenUSD exporter: `.usda` text with its textures beside it, or a `.usdz` package.
#[derive(Debug, Clone, Copy)]
pub struct Usd {
    /// `.usdz` rather than `.usda`.
    pub package: bool,
}

impl crate::Exporter for Usd {
    fn export(
        &self,
        scene: &Scene,
        path: &Path,
        o: &crate::ExportOptions,
    ) -> Result<Written, String> {
        let opts = UsdOptions {
            round_sides: o.round_sides,
            bake_size: o.bake_size,
            metadata: o.metadata.clone(),
        };
        if self.package {
            write_usdz(scene, path, &opts, o.baker)
        } else {
            write_usda(scene, path, &opts, o.baker)
        }
    }
}

/// Writes the scene to `path` as USD text; `baker` bakes the materials that vary over
/// texture space (without one they fall back to a colour).
pub fn write_usda(
    scene: &Scene,
    path: &Path,
    opts: &UsdOptions,
    baker: Option<&dyn crate::Baker>,
) -> Result<Written, String> {
    let file = std::fs::File::create(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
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
    w.header(&mut out).map_err(io)?;
    w.meshes(&mut out).map_err(io)?;
    w.instances(&mut out).map_err(io)?;
    w.primitives(&mut out).map_err(io)?;
    w.hairs(&mut out).map_err(io)?;
    w.write_materials(&mut out).map_err(io)?;
    writeln!(out, "}}").map_err(io)?;
    out.flush().map_err(io)?;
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
    opts: &UsdOptions,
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
    opts: &'s UsdOptions,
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

fn vec3s(out: &mut impl Write, v: impl Iterator<Item = [f32; 3]>) -> std::io::Result<()> {
    write!(out, "[")?;
    for (k, p) in v.enumerate() {
        if k > 0 {
            write!(out, ", ")?;
        }
        write!(out, "({}, {}, {})", p[0], p[1], p[2])?;
    }
    write!(out, "]")
}

fn list<T: std::fmt::Display>(
    out: &mut impl Write,
    v: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    write!(out, "[")?;
    for (k, x) in v.enumerate() {
        if k > 0 {
            write!(out, ", ")?;
        }
        write!(out, "{x}")?;
    }
    write!(out, "]")
}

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

/// A string as a USD string literal.
fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

impl UsdWriter<'_> {
    fn header(&self, out: &mut impl Write) -> std::io::Result<()> {
        let m = &self.opts.metadata;
        writeln!(out, "#usda 1.0")?;
        writeln!(out, "(")?;
        writeln!(out, "    customLayerData = {{")?;
        writeln!(
            out,
            "        string generator = \"sprig {}\"",
            env!("CARGO_PKG_VERSION")
        )?;
        writeln!(out, "        string lsystem = {}", quoted(&m.name))?;
        if let Some(seed) = m.seed {
            writeln!(out, "        int64 seed = {seed}")?;
        }
        writeln!(out, "        int64 modules = {}", m.modules)?;
        writeln!(out, "        int steps = {}", m.steps)?;
        writeln!(out, "        int64 hairs = {}", self.scene.hairs.len())?;
        writeln!(out, "    }}")?;
        writeln!(out, "    defaultPrim = \"plant\"")?;
        writeln!(out, "    metersPerUnit = 1")?;
        writeln!(out, "    upAxis = \"Y\"")?;
        writeln!(out, ")")?;
        writeln!(out)?;
        writeln!(out, "def Xform \"plant\" (")?;
        writeln!(out, "    kind = \"component\"")?;
        writeln!(out, ")")?;
        writeln!(out, "{{")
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
        out: &mut impl Write,
        name: &str,
        parts: &[(MaterialKey, Prim)],
        double: bool,
        indent: &str,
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
        writeln!(out, "{indent}def Mesh \"{name}\" (")?;
        writeln!(
            out,
            "{indent}    prepend apiSchemas = [\"MaterialBindingAPI\"]"
        )?;
        writeln!(out, "{indent})")?;
        writeln!(out, "{indent}{{")?;
        writeln!(
            out,
            "{indent}    uniform bool doubleSided = {}",
            double as u8
        )?;
        let [lo, hi] = extent(&points);
        write!(out, "{indent}    float3[] extent = ")?;
        vec3s(out, [lo, hi].into_iter())?;
        writeln!(out)?;
        write!(out, "{indent}    int[] faceVertexCounts = ")?;
        list(out, std::iter::repeat_n(3, faces))?;
        writeln!(out)?;
        write!(out, "{indent}    int[] faceVertexIndices = ")?;
        let mut base = 0u32;
        let mut all = Vec::with_capacity(faces * 3);
        for (_, p) in parts {
            all.extend(p.indices.iter().map(|i| i + base));
            base += p.positions.len() as u32;
        }
        list(out, all.iter())?;
        writeln!(out)?;
        write!(out, "{indent}    normal3f[] normals = ")?;
        vec3s(
            out,
            parts.iter().flat_map(|(_, p)| p.normals.iter().copied()),
        )?;
        writeln!(out, " (")?;
        writeln!(out, "{indent}        interpolation = \"vertex\"")?;
        writeln!(out, "{indent}    )")?;
        write!(out, "{indent}    point3f[] points = ")?;
        vec3s(out, points.iter().copied())?;
        writeln!(out)?;
        if has_uv {
            write!(out, "{indent}    texCoord2f[] primvars:st = [")?;
            for (k, uv) in parts.iter().flat_map(|(_, p)| p.uvs.iter()).enumerate() {
                if k > 0 {
                    write!(out, ", ")?;
                }
                write!(out, "({}, {})", uv[0], uv[1])?;
            }
            writeln!(out, "] (")?;
            writeln!(out, "{indent}        interpolation = \"vertex\"")?;
            writeln!(out, "{indent}    )")?;
        }
        writeln!(
            out,
            "{indent}    uniform token subdivisionScheme = \"none\""
        )?;
        writeln!(
            out,
            "{indent}    uniform token subsetFamily:materialBind:familyType = \"nonOverlapping\""
        )?;
        let mut first = 0usize;
        for (k, (key, p)) in parts.iter().enumerate() {
            let n = p.indices.len() / 3;
            let material = self.material(*key);
            writeln!(out, "{indent}    def GeomSubset \"part{k}\" (")?;
            writeln!(
                out,
                "{indent}        prepend apiSchemas = [\"MaterialBindingAPI\"]"
            )?;
            writeln!(out, "{indent}    )")?;
            writeln!(out, "{indent}    {{")?;
            writeln!(out, "{indent}        uniform token elementType = \"face\"")?;
            writeln!(
                out,
                "{indent}        uniform token familyName = \"materialBind\""
            )?;
            write!(out, "{indent}        int[] indices = ")?;
            list(out, first..first + n)?;
            writeln!(out)?;
            writeln!(out, "{indent}        rel material:binding = <{material}>")?;
            writeln!(out, "{indent}    }}")?;
            first += n;
        }
        writeln!(out, "{indent}}}")?;
        Ok(faces)
    }

    /// A scene mesh as one or two Mesh prims (double-sided parts, single-sided parts).
    fn mesh(
        &mut self,
        out: &mut impl Write,
        mesh: &Mesh,
        mesh_id: usize,
        name: &str,
        indent: &str,
    ) -> std::io::Result<usize> {
        let parts = split(mesh, mesh_id, &self.looks);
        let (double, single): (Vec<_>, Vec<_>) = parts.into_iter().partition(|(k, _)| k.2);
        let a = self.mesh_prim(out, &format!("{name}_two_sided"), &double, true, indent)?;
        let b = self.mesh_prim(out, name, &single, false, indent)?;
        Ok(a + b)
    }

    fn meshes(&mut self, out: &mut impl Write) -> std::io::Result<()> {
        let scene = self.scene;
        for (k, mesh) in scene.meshes.iter().enumerate() {
            self.written.triangles += self.mesh(out, mesh, k, &format!("mesh{k}"), "    ")?;
        }
        Ok(())
    }

    /// Placed surfaces: a PointInstancer whose prototypes are the surfaces with their
    /// colours.
    fn instances(&mut self, out: &mut impl Write) -> std::io::Result<()> {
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
        writeln!(out, "    def PointInstancer \"surfaces\"")?;
        writeln!(out, "    {{")?;
        let mut tris = Vec::with_capacity(protos.len());
        for (k, (proto, appearance, parts)) in protos.iter().enumerate() {
            let mut local = scene.prototypes[*proto].clone();
            for a in &mut local.appearances {
                *a = parts.get(*a as usize).copied().unwrap_or(*appearance);
            }
            writeln!(out, "        def Xform \"prototype{k}\"")?;
            writeln!(out, "        {{")?;
            let id = scene.meshes.len() + k;
            tris.push(self.mesh(out, &local, id, "surface", "            ")?);
            writeln!(out, "        }}")?;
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
            orientations.push(r.normalize());
            scales.push(s.to_array());
        }
        write!(out, "        int[] protoIndices = ")?;
        list(out, index.iter())?;
        writeln!(out)?;
        write!(out, "        point3f[] positions = ")?;
        vec3s(out, positions.into_iter())?;
        writeln!(out)?;
        write!(out, "        quath[] orientations = [")?;
        for (k, q) in orientations.iter().enumerate() {
            if k > 0 {
                write!(out, ", ")?;
            }
            write!(out, "({}, {}, {}, {})", q.w, q.x, q.y, q.z)?;
        }
        writeln!(out, "]")?;
        write!(out, "        float3[] scales = ")?;
        vec3s(out, scales.into_iter())?;
        writeln!(out)?;
        let targets: Vec<String> = (0..protos.len())
            .map(|k| format!("</plant/surfaces/prototype{k}>"))
            .collect();
        writeln!(out, "        rel prototypes = [{}]", targets.join(", "))?;
        writeln!(out, "    }}")
    }

    fn primitives(&mut self, out: &mut impl Write) -> std::io::Result<()> {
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
        self.written.triangles += self.mesh_prim(out, "primitives", &parts, true, "    ")?;
        Ok(())
    }

    /// One BasisCurves prim per appearance: a linear curve per hair, its widths the
    /// hair's diameters at its vertices.
    fn hairs(&mut self, out: &mut impl Write) -> std::io::Result<()> {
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
            let mut counts: Vec<usize> = Vec::with_capacity(hairs.len());
            for &i in &hairs {
                let h = &scene.hairs[i];
                let t = &scene.hair_templates[h.template as usize];
                let before = points.len();
                for (p, r) in h.vertices(t) {
                    points.push(p.into());
                    widths.push(2.0 * r);
                }
                counts.push(points.len() - before);
            }
            writeln!(out, "    def BasisCurves \"hairs_a{appearance}\" (")?;
            writeln!(out, "        prepend apiSchemas = [\"MaterialBindingAPI\"]")?;
            writeln!(out, "    )")?;
            writeln!(out, "    {{")?;
            writeln!(out, "        uniform token type = \"linear\"")?;
            writeln!(out, "        uniform token wrap = \"nonperiodic\"")?;
            write!(out, "        int[] curveVertexCounts = ")?;
            list(out, counts.iter())?;
            writeln!(out)?;
            let [lo, hi] = extent(&points);
            let pad = widths.iter().copied().fold(0.0f32, f32::max) / 2.0;
            write!(out, "        float3[] extent = ")?;
            vec3s(out, [lo.map(|x| x - pad), hi.map(|x| x + pad)].into_iter())?;
            writeln!(out)?;
            write!(out, "        point3f[] points = ")?;
            vec3s(out, points.into_iter())?;
            writeln!(out)?;
            write!(out, "        float[] widths = ")?;
            list(out, widths.iter())?;
            writeln!(out, " (")?;
            writeln!(out, "            interpolation = \"vertex\"")?;
            writeln!(out, "        )")?;
            writeln!(out, "        rel material:binding = <{material}>")?;
            writeln!(out, "    }}")?;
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

    fn write_materials(&mut self, out: &mut impl Write) -> std::io::Result<()> {
        let keys = self.materials.clone();
        if keys.is_empty() {
            return Ok(());
        }
        writeln!(out, "    def Scope \"Materials\"")?;
        writeln!(out, "    {{")?;
        for (key, name) in keys {
            let pbr = self.looks.of(key);
            let text = self.preview_surface(&name, &pbr);
            write!(out, "{text}")?;
        }
        writeln!(out, "    }}")
    }

    fn preview_surface(&mut self, name: &str, p: &Pbr) -> String {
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
        let mut s = String::new();
        let c = p.base_color;
        let _ = writeln!(s, "        def Material \"{name}\"");
        let _ = writeln!(s, "        {{");
        let _ = writeln!(
            s,
            "            token outputs:surface.connect = <{path}/surface.outputs:surface>"
        );
        if let Some(split) = p.diffuse_transmission() {
            s.push_str(&standard_surface(&path, p, split, texture.as_deref()));
        }
        let _ = writeln!(s, "            def Shader \"surface\"");
        let _ = writeln!(s, "            {{");
        let _ = writeln!(
            s,
            "                uniform token info:id = \"UsdPreviewSurface\""
        );
        if texture.is_some() {
            let _ = writeln!(
                s,
                "                color3f inputs:diffuseColor.connect = <{path}/texture.outputs:rgb>"
            );
        } else {
            let _ = writeln!(
                s,
                "                color3f inputs:diffuseColor = ({}, {}, {})",
                c[0], c[1], c[2]
            );
        }
        let _ = writeln!(
            s,
            "                float inputs:roughness = {}",
            p.roughness
        );
        let _ = writeln!(s, "                float inputs:metallic = 0");
        if let Some(sp) = p.specular {
            let _ = writeln!(s, "                int inputs:useSpecularWorkflow = 1");
            let _ = writeln!(
                s,
                "                color3f inputs:specularColor = ({}, {}, {})",
                sp[0], sp[1], sp[2]
            );
        }
        if c[3] < 1.0 {
            let _ = writeln!(s, "                float inputs:opacity = {}", c[3]);
        }
        let e = p.emissive;
        if e != [0.0; 3] {
            let _ = writeln!(
                s,
                "                color3f inputs:emissiveColor = ({}, {}, {})",
                e[0], e[1], e[2]
            );
        }
        if normals.is_some() {
            let _ = writeln!(
                s,
                "                normal3f inputs:normal.connect = <{path}/normals.outputs:rgb>"
            );
        }
        let _ = writeln!(s, "                token outputs:surface");
        let _ = writeln!(s, "            }}");
        if let Some(file) = &normals {
            let _ = writeln!(s, "            def Shader \"normals\"");
            let _ = writeln!(s, "            {{");
            let _ = writeln!(
                s,
                "                uniform token info:id = \"UsdUVTexture\""
            );
            let _ = writeln!(s, "                asset inputs:file = @./{file}@");
            let _ = writeln!(s, "                token inputs:sourceColorSpace = \"raw\"");
            let _ = writeln!(
                s,
                "                float2 inputs:st.connect = <{path}/st.outputs:result>"
            );
            let _ = writeln!(s, "                float4 inputs:scale = (2, 2, 2, 1)");
            let _ = writeln!(s, "                float4 inputs:bias = (-1, -1, -1, 0)");
            let _ = writeln!(s, "                float3 outputs:rgb");
            let _ = writeln!(s, "            }}");
        }
        if texture.is_some() || normals.is_some() {
            let _ = writeln!(s, "            def Shader \"st\"");
            let _ = writeln!(s, "            {{");
            let _ = writeln!(
                s,
                "                uniform token info:id = \"UsdPrimvarReader_float2\""
            );
            let _ = writeln!(s, "                string inputs:varname = \"st\"");
            let _ = writeln!(s, "                float2 outputs:result");
            let _ = writeln!(s, "            }}");
        }
        if let Some(file) = texture {
            let _ = writeln!(s, "            def Shader \"texture\"");
            let _ = writeln!(s, "            {{");
            let _ = writeln!(
                s,
                "                uniform token info:id = \"UsdUVTexture\""
            );
            let _ = writeln!(s, "                asset inputs:file = @./{file}@");
            let _ = writeln!(
                s,
                "                float2 inputs:st.connect = <{path}/st.outputs:result>"
            );
            let wrap = if p.clamp && p.baked.is_none() {
                "clamp"
            } else {
                "repeat"
            };
            let _ = writeln!(s, "                token inputs:wrapS = \"{wrap}\"");
            let _ = writeln!(s, "                token inputs:wrapT = \"{wrap}\"");
            let _ = writeln!(
                s,
                "                float4 inputs:scale = ({}, {}, {}, 1)",
                c[0], c[1], c[2]
            );
            let _ = writeln!(s, "                float3 outputs:rgb");
            let _ = writeln!(s, "            }}");
        }
        let _ = writeln!(s, "        }}");
        s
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
    path: &str,
    p: &Pbr,
    (f, base, color, gain): (f32, [f32; 3], [f32; 3], f32),
    texture: Option<&str>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "            token outputs:mtlx:surface.connect = <{path}/mtlx_surface.outputs:out>"
    );
    let _ = writeln!(s, "            def Shader \"mtlx_surface\"");
    let _ = writeln!(s, "            {{");
    let _ = writeln!(
        s,
        "                uniform token info:id = \"ND_standard_surface_surfaceshader\""
    );
    let c3 = |c: [f32; 3]| format!("({}, {}, {})", c[0], c[1], c[2]);
    match texture {
        Some(_) => {
            let _ = writeln!(s, "                float inputs:base = {gain}");
            let _ = writeln!(
                s,
                "                color3f inputs:base_color.connect = <{path}/mtlx_texture.outputs:out>"
            );
        }
        None => {
            let _ = writeln!(s, "                float inputs:base = 1");
            let _ = writeln!(
                s,
                "                color3f inputs:base_color = {}",
                c3(base)
            );
        }
    }
    match p.specular_ior() {
        Some((ior, color)) => {
            let _ = writeln!(s, "                float inputs:specular = 1");
            let _ = writeln!(
                s,
                "                color3f inputs:specular_color = {}",
                c3(color)
            );
            let _ = writeln!(s, "                float inputs:specular_IOR = {ior}");
        }
        None => {
            let _ = writeln!(s, "                float inputs:specular = 0");
        }
    }
    let _ = writeln!(
        s,
        "                float inputs:specular_roughness = {}",
        p.roughness
    );
    let _ = writeln!(s, "                float inputs:subsurface = {f}");
    let _ = writeln!(
        s,
        "                color3f inputs:subsurface_color = {}",
        c3(color)
    );
    let _ = writeln!(s, "                bool inputs:thin_walled = 1");
    let a = p.base_color[3];
    if a < 1.0 {
        let _ = writeln!(s, "                color3f inputs:opacity = {}", c3([a; 3]));
    }
    if p.emissive != [0.0; 3] {
        let _ = writeln!(s, "                float inputs:emission = 1");
        let _ = writeln!(
            s,
            "                color3f inputs:emission_color = {}",
            c3(p.emissive)
        );
    }
    let _ = writeln!(s, "                token outputs:out");
    let _ = writeln!(s, "            }}");
    if let Some(file) = texture {
        let _ = writeln!(s, "            def Shader \"mtlx_texture\"");
        let _ = writeln!(s, "            {{");
        let _ = writeln!(
            s,
            "                uniform token info:id = \"ND_image_color3\""
        );
        let _ = writeln!(
            s,
            "                asset inputs:file = @./{file}@ (\n                    colorSpace = \"srgb_texture\"\n                )"
        );
        let mode = if p.clamp && p.baked.is_none() {
            "clamp"
        } else {
            "periodic"
        };
        let _ = writeln!(s, "                string inputs:uaddressmode = \"{mode}\"");
        let _ = writeln!(s, "                string inputs:vaddressmode = \"{mode}\"");
        let _ = writeln!(s, "                color3f outputs:out");
        let _ = writeln!(s, "            }}");
    }
    s
}
