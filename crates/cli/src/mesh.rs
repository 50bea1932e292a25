//! `sprig mesh`: the scene as OBJ + MTL.

use crate::common::{ModelArgs, SeedArg};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
    /// The OBJ file to write; its materials go beside it with the extension `.mtl`.
    #[arg(short, long)]
    output: PathBuf,
    /// Sides of the tubes, discs and spheres that lines and round primitives become.
    #[arg(long, default_value_t = 8, allow_hyphen_values = true,
          value_parser = clap::value_parser!(u32).range(crate::common::ROUND_SIDES))]
    round_sides: u32,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let t0 = Instant::now();
    let (_, built) = args.model.scene(sprig_material::Renderer::Sprig)?;
    let scene = &built.scene;
    let opts = sprig_export::ExportOptions {
        round_sides: args.round_sides as usize,
        ..Default::default()
    };
    sprig_export::Exporter::export(&sprig_export::Obj, scene, &args.output, &opts, None)
        .map_err(|e| format!("error: {e}"))?;
    if !args.model.quiet {
        eprintln!(
            "{}: {} triangles in {} meshes and {} placed surfaces, {} lines, {} spheres, {} discs, {} hairs ({} modules, {:.2} s)",
            args.output.display(),
            scene.triangle_count(),
            scene.meshes.len(),
            scene.instances.len(),
            scene.lines.len(),
            scene.spheres.len(),
            scene.discs.len(),
            scene.hairs.len(),
            built.modules,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
