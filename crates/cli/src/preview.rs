//! `sprig preview`: a quick picture from the software rasterizer (cpfg's OpenGL window).

use crate::common::{ModelArgs, parse_image_size};
use sprig_preview::{Options, Shading};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// The PNG file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Image size in pixels.
    #[arg(long, default_value = "800x800", value_parser = parse_image_size)]
    size: (u32, u32),
    /// Draw triangle edges only.
    #[arg(long)]
    wireframe: bool,
    /// One normal per triangle (else as the view file's render mode says).
    #[arg(long)]
    flat: bool,
    /// Samples per pixel along each axis (antialiasing; 1 to 4).
    #[arg(long, default_value_t = 2)]
    supersample: u32,
}

pub fn run(args: Args) -> Result<(), String> {
    let t0 = Instant::now();
    let (_, built) = args.model.scene()?;
    let opts = Options {
        width: args.size.0,
        height: args.size.1,
        shading: if args.flat { Some(Shading::Flat) } else { None },
        wireframe: args.wireframe,
        supersample: args.supersample.clamp(1, 4),
    };
    let image = sprig_preview::render(&built.scene, &opts);
    image
        .save(&args.output)
        .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
    if !args.model.quiet {
        eprintln!(
            "{}: {}x{}, {} triangles, {} lines ({} modules, {:.2} s)",
            args.output.display(),
            args.size.0,
            args.size.1,
            built.scene.triangle_count(),
            built.scene.lines.len(),
            built.modules,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
