//! `sprig preview`: a quick picture from the software rasterizer (cpfg's OpenGL window).

use crate::common::{ModelArgs, SeedArg};
use sprig_preview::{Options, Shading};
use sprig_render::settings::ImageSize;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
    /// The PNG file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Image size in pixels.
    #[arg(long, default_value = "800x800", allow_hyphen_values = true)]
    size: ImageSize,
    /// Draw triangle edges only.
    #[arg(long)]
    wireframe: bool,
    /// Lighting: `unlit` (flat colours), `flat` (one normal a triangle) or `smooth`
    /// (interpolated normals); by default as the view file's `render mode:` says.
    #[arg(long, allow_hyphen_values = true)]
    shading: Option<Shading>,
    /// Samples per pixel along each axis (antialiasing; 1 to 4); default 2, or 4 where
    /// the view file says `antialiasing: on` (cpfg's soft lines and hairs, thesis App. B).
    #[arg(long, allow_hyphen_values = true)]
    supersample: Option<u32>,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let t0 = Instant::now();
    sprig_export::output_folder(&args.output).map_err(|e| format!("error: {e}"))?;
    let (model, built) = args.model.scene(sprig_material::Renderer::OpenGl)?;
    let supersample = args
        .supersample
        .unwrap_or(if model.settings.antialiasing { 4 } else { 2 });
    let opts = Options {
        width: args.size.width,
        height: args.size.height,
        shading: args.shading,
        wireframe: args.wireframe,
        supersample,
    };
    opts.check().map_err(|e| format!("error: {e}"))?;
    let image = sprig_preview::render(&built.scene, &opts);
    image
        .save(&args.output)
        .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
    if !args.model.quiet {
        eprintln!(
            "{}: {}x{}, {} triangles, {} lines, {} hairs ({} modules, {:.2} s)",
            args.output.display(),
            args.size.width,
            args.size.height,
            built.scene.triangle_count(),
            built.scene.lines.len(),
            built.scene.hairs.len(),
            built.modules,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
