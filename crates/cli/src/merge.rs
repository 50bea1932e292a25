//! `sprig merge`: joins the OpenEXR parts of one render (tiles from `sprig render --tile`,
//! or whole renders with other `--seed`s) into one image, each pixel weighted by its
//! samples (`sprig_render::film::merge`). Tiles merge into exactly the image one machine
//! renders.

use sprig_render::settings::Exposure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The parts: OpenEXR files written by `sprig render --tile K/N -o PART.exr` or by
    /// `sprig render --exr` (any number, in any order).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The image to write: `.png` (tone-mapped: exposure, clamp, sRGB) or `.exr` (linear,
    /// with the merged sample counts).
    #[arg(short, long)]
    output: PathBuf,
    /// Multiplies the radiance before it is written to a PNG.
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    exposure: Exposure,
    /// Also write the merged linear radiance as OpenEXR.
    #[arg(long)]
    exr: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), String> {
    let film = sprig_render::film::merge(&args.parts).map_err(|e| format!("error: {e}"))?;
    let exr = args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if exr {
        film.write_exr(&args.output)
            .map_err(|e| format!("error: {e}"))?;
    } else {
        film.to_rgb8(args.exposure.0)
            .save(&args.output)
            .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
    }
    if let Some(path) = &args.exr {
        film.write_exr(path).map_err(|e| format!("error: {e}"))?;
    }
    let (lo, hi) = film.sample_range();
    let missing = film.count.iter().filter(|&&n| n == 0).count();
    if missing > 0 {
        eprintln!(
            "warning: {missing} pixels have no samples in any part (a tile is missing?): black"
        );
    }
    eprintln!(
        "{}: {}x{} from {} parts, {lo} to {hi} samples per pixel",
        args.output.display(),
        film.width,
        film.height,
        args.parts.len()
    );
    Ok(())
}
