//! `sprig mesh`: the scene as OBJ + MTL.

use crate::common::{ModelArgs, SeedArg};
use sprig_export::{ObjOptions, write_obj};
use std::io::Write;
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
    #[arg(long, default_value_t = 8)]
    round_sides: usize,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let t0 = Instant::now();
    let (_, built) = args.model.scene(sprig_material::Renderer::Sprig)?;
    let scene = &built.scene;
    let mtl = args.output.with_extension("mtl");
    let mtl_name = mtl
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene.mtl".into());
    let opts = ObjOptions {
        mtl_name,
        round_sides: args.round_sides.clamp(3, 256),
    };
    let create = |p: &PathBuf| {
        std::fs::File::create(p)
            .map(|f| std::io::BufWriter::with_capacity(1 << 20, f))
            .map_err(|e| format!("error: cannot write `{}`: {e}", p.display()))
    };
    let (mut obj, mut m) = (create(&args.output)?, create(&mtl)?);
    write_obj(scene, &opts, &mut obj, &mut m)
        .and_then(|_| obj.flush())
        .and_then(|_| m.flush())
        .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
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
