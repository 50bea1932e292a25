//! `sprig export`: the scene for another renderer or tool, through the exporter the
//! output's extension names ([`sprig_export::Format`]): `.glb`/`.gltf` (glTF 2.0),
//! `.usda`/`.usdc`/`.usdz` (OpenUSD), `.obj` (with `.mtl`), `.xml` (Mitsuba 3, the path tracer's
//! prepared scene).

use crate::common::ModelArgs;
use crate::render::RenderArgs;
use sprig_export::{ExportOptions, Exporter, Format, HairStyle, Metadata};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// The file to write: `.glb` or `.gltf` (glTF 2.0), `.usda`, `.usdc` or `.usdz` (OpenUSD), `.obj` (materials in `.mtl`
    /// beside it), `.xml` (a Mitsuba 3 scene, meshes as PLY files beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// How glTF files draw hairs: `tubes` (instanced), `lines`, or `off`.
    #[arg(long, default_value = "tubes", value_parser = parse_hairs, allow_hyphen_values = true)]
    hairs: HairStyle,
    /// Sides of a hair's tube in glTF.
    #[arg(long, default_value_t = 4, allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(3..=64))]
    hair_sides: u32,
    /// Texels on a side of the textures that materials varying over texture space
    /// (outlines, veins, venation, image textures and blends of them) are baked into for
    /// glTF and USD; 0: not baked (a colour instead).
    #[arg(long, default_value_t = 512, allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(0..=8192))]
    bake_size: u32,
    /// Sides of the tubes, discs and spheres that lines and round primitives become
    /// (glTF, OBJ).
    #[arg(long, default_value_t = 8, allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(crate::common::ROUND_SIDES))]
    round_sides: u32,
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
    let Some(format) = Format::of(&args.output) else {
        return Err(format!(
            "error: `{}`: the format is chosen by the extension: {}",
            args.output.display(),
            Format::list()
        ));
    };
    let t0 = Instant::now();
    args.model.seed = args.render.lsystem_seed();
    let exporter: Box<dyn Exporter> = match format {
        Format::Obj => Box::new(sprig_export::Obj),
        Format::Glb | Format::Gltf => Box::new(sprig_export::Gltf {
            binary: format == Format::Glb,
        }),
        Format::Usda | Format::Usdc | Format::Usdz => Box::new(sprig_export::Usd { format }),
        Format::Mitsuba => Box::new(sprig_render::mitsuba::Mitsuba {
            settings: args.render.settings(None)?,
        }),
    };
    let (_, mut built) = args.model.scene(format.renderer())?;
    if args.render.no_hairs() {
        built.scene.hairs.clear();
    }
    let scene = &built.scene;
    let baker = (args.bake_size > 0 && format.bakes()).then(|| {
        let b = sprig_render::bake::ShadeBaker::new(scene);
        if !args.model.quiet {
            for w in &b.warnings {
                eprintln!("warning: {w}");
            }
        }
        b
    });
    let opts = ExportOptions {
        round_sides: args.round_sides as usize,
        hairs: args.hairs,
        hair_sides: args.hair_sides as usize,
        bake_size: args.bake_size,
        metadata: metadata(&args.model, &built),
    };
    let baker = baker.as_ref().map(|b| b as &dyn sprig_export::Baker);
    let w = exporter
        .export(scene, &args.output, &opts, baker)
        .map_err(|e| format!("error: {e}"))?;
    if !args.model.quiet {
        for warning in &w.warnings {
            eprintln!("warning: {warning}");
        }
        eprintln!(
            "{}: {}, {} triangles, {} materials, {} hairs ({:.2} s)",
            args.output.display(),
            format.name(),
            w.triangles,
            w.materials,
            w.hairs,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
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
