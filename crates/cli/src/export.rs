//! `sprig export`: the scene for another renderer or tool, the format chosen by the
//! output's extension: `.glb`/`.gltf` (glTF 2.0), `.usda`/`.usdz` (OpenUSD), `.obj` (with `.mtl`), `.xml` (Mitsuba 3,
//! the path tracer's prepared scene).

use crate::common::ModelArgs;
use crate::render::{RenderArgs, prepared};
use sprig_export::{Format, GltfOptions, HairStyle, Metadata};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// The file to write: `.glb` or `.gltf` (glTF 2.0), `.usda` or `.usdz` (OpenUSD), `.obj` (materials in `.mtl`
    /// beside it), `.xml` (a Mitsuba 3 scene, meshes as PLY files beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// How glTF files draw hairs: `tubes` (instanced), `lines`, or `off`.
    #[arg(long, default_value = "tubes", value_parser = parse_hairs)]
    hairs: HairStyle,
    /// Sides of a hair's tube in glTF.
    #[arg(long, default_value_t = 4)]
    hair_sides: usize,
    /// Texels on a side of the textures that materials varying over texture space
    /// (outlines, veins, venation, image textures and blends of them) are baked into for
    /// glTF and USD; 0: not baked (a colour instead).
    #[arg(long, default_value_t = 512)]
    bake_size: u32,
    /// Sides of the tubes, discs and spheres that lines and round primitives become
    /// (glTF, OBJ).
    #[arg(long, default_value_t = 8)]
    round_sides: usize,
}

fn parse_hairs(s: &str) -> Result<HairStyle, String> {
    match s {
        "tubes" => Ok(HairStyle::Tubes),
        "lines" => Ok(HairStyle::Lines),
        "off" => Ok(HairStyle::Off),
        _ => Err(format!("`{s}`: expected tubes, lines or off")),
    }
}

pub fn run(mut args: Args) -> Result<(), String> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() == Some("xml") {
        return mitsuba(args);
    }
    let Some(format) = Format::of(&args.output) else {
        return Err(format!(
            "error: `{}`: the format is chosen by the extension: .glb, .gltf (glTF 2.0), .usda or .usdz (OpenUSD), .obj (Wavefront OBJ) or .xml (Mitsuba 3)",
            args.output.display()
        ));
    };
    let t0 = Instant::now();
    args.model.seed = args.render.lsystem_seed();
    let renderer = match format {
        Format::Glb | Format::Gltf => sprig_material::Renderer::Gltf,
        Format::Obj => sprig_material::Renderer::Sprig,
        Format::Usda | Format::Usdz => sprig_material::Renderer::Usd,
    };
    let (_, mut built) = args.model.scene(renderer)?;
    if args.render.no_hairs() {
        built.scene.hairs.clear();
    }
    let scene = &built.scene;
    let baker = (args.bake_size > 0 && format != Format::Obj).then(|| {
        let b = ShadeBaker(sprig_render::bake::ShadeBaker::new(scene));
        if !args.model.quiet {
            for w in &b.0.warnings {
                eprintln!("warning: {w}");
            }
        }
        b
    });
    let baker = baker.as_ref().map(|b| b as &dyn sprig_export::Baker);
    let summary = match format {
        Format::Obj => {
            write_obj(scene, &args.output, args.round_sides)?;
            format!(
                "{} triangles, {} hairs",
                scene.triangle_count(),
                scene.hairs.len()
            )
        }
        Format::Usda | Format::Usdz => {
            let opts = sprig_export::UsdOptions {
                round_sides: args.round_sides,
                bake_size: args.bake_size,
                metadata: metadata(&args.model, &built),
            };
            let w = if format == Format::Usdz {
                sprig_export::write_usdz(scene, &args.output, &opts, baker)
            } else {
                sprig_export::write_usda(scene, &args.output, &opts, baker)
            };
            report("OpenUSD", w, args.model.quiet)?
        }
        Format::Glb | Format::Gltf => {
            let opts = GltfOptions {
                binary: format == Format::Glb,
                round_sides: args.round_sides,
                hairs: args.hairs,
                hair_sides: args.hair_sides,
                bake_size: args.bake_size,
                metadata: metadata(&args.model, &built),
            };
            let w = sprig_export::write_gltf(scene, &args.output, &opts, baker);
            report("glTF 2.0", w, args.model.quiet)?
        }
    };
    if !args.model.quiet {
        eprintln!(
            "{}: {summary} ({:.2} s)",
            args.output.display(),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// An exporter's warnings printed and its summary: `FORMAT, N triangles, …`.
fn report(
    format: &str,
    written: Result<sprig_export::Written, String>,
    quiet: bool,
) -> Result<String, String> {
    let w = written.map_err(|e| format!("error: {e}"))?;
    if !quiet {
        for warning in &w.warnings {
            eprintln!("warning: {warning}");
        }
    }
    Ok(format!(
        "{format}, {} triangles, {} materials, {} hairs",
        w.triangles, w.materials, w.hairs
    ))
}

/// The path tracer's shading baking textures for the exporters.
struct ShadeBaker(sprig_render::bake::ShadeBaker);

impl sprig_export::Baker for ShadeBaker {
    fn varies(&self, root: u32) -> bool {
        self.0.varies(root)
    }

    fn per_mesh(&self, root: u32) -> bool {
        self.0.per_mesh(root)
    }

    fn bake(
        &self,
        root: u32,
        mesh: &sprig_scene::Mesh,
        side: sprig_scene::Side,
        size: u32,
    ) -> Option<(u32, Vec<[f32; 3]>)> {
        self.0.bake(root, mesh, side, size).map(|b| (b.size, b.rgb))
    }

    fn bake_normals(
        &self,
        root: u32,
        mesh: &sprig_scene::Mesh,
        size: u32,
    ) -> Option<(u32, Vec<[f32; 3]>)> {
        self.0
            .bake_normals(root, mesh, size)
            .map(|b| (b.size, b.rgb))
    }
}

/// Where the scene came from, for the files' metadata.
fn metadata(model: &ModelArgs, built: &sprig_model::Built) -> Metadata {
    Metadata {
        name: model.path.display().to_string(),
        seed: model.seed.map(|s| s as u64),
        modules: built.modules,
        steps: built.steps,
    }
}

/// OBJ with its MTL beside it (as `sprig mesh` writes them).
pub fn write_obj(
    scene: &sprig_scene::Scene,
    output: &Path,
    round_sides: usize,
) -> Result<(), String> {
    let mtl = output.with_extension("mtl");
    let mtl_name = mtl
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene.mtl".into());
    let opts = sprig_export::ObjOptions {
        mtl_name,
        round_sides: round_sides.clamp(3, 256),
    };
    let create = |p: &Path| {
        std::fs::File::create(p)
            .map(|f| std::io::BufWriter::with_capacity(1 << 20, f))
            .map_err(|e| format!("error: cannot write `{}`: {e}", p.display()))
    };
    let (mut obj, mut m) = (create(output)?, create(&mtl)?);
    sprig_export::write_obj(scene, &opts, &mut obj, &mut m)
        .and_then(|_| obj.flush())
        .and_then(|_| m.flush())
        .map_err(|e| format!("error: cannot write `{}`: {e}", output.display()))
}

fn mitsuba(mut args: Args) -> Result<(), String> {
    let settings = args.render.settings(None)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .map_err(|e| format!("error: cannot start the worker threads: {e}"))?;
    let p = prepared(&mut args.model, &args.render, &settings, &pool)?;
    let warnings = sprig_render::mitsuba::write_mitsuba(&p, &settings, &args.output)
        .map_err(|e| format!("error: {e}"))?;
    if !args.model.quiet {
        for w in warnings {
            eprintln!("warning: {w}");
        }
        eprintln!("{}: Mitsuba 3 scene", args.output.display());
    }
    Ok(())
}
