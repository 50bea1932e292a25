//! `sprig venation`: grows a venation pattern on a blade (thesis §6.2.4, Runions et al.
//! 2005) and writes its textures (Appendix A automated) and its graph.

use sprig_render::settings::ImageSize;
use sprig_venation::{Blade, Growth, Pattern, TextureParams, VenationError, VenationParams};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The blade's width along its length: a .func file, W(v) from the base (v = 0) to
    /// the tip (v = 1), in the leaf's units (the same file as the leaf's outline).
    #[arg(long, value_name = "F.func")]
    width_function: PathBuf,
    /// The blade's length, in the leaf's units.
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    length: f32,
    /// A closed pattern (loops, areoles) instead of an open one (trees).
    #[arg(long)]
    closed: bool,
    /// The pattern's seed (the clouds of the colour texture follow it too).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    seed: u64,
    /// Texture size, WIDTHxHEIGHT pixels (u across, v along); default 1024 along and
    /// across by the blade's aspect.
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    size: Option<ImageSize>,
    /// n in the pipe model w^n = Σ w_child^n (2 to 3).
    #[arg(
        long,
        default_value_t = 2.5,
        value_name = "E",
        allow_negative_numbers = true
    )]
    pipe_exponent: f32,
    /// A vein node this close reaches an auxin source; smaller gives denser veins
    /// (default length / 250).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    kill_distance: Option<f32>,
    /// New sources keep this far from sources and veins (default 4 × kill distance).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    birth_distance: Option<f32>,
    /// How far a vein grows per step (default kill distance / 2).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    step: Option<f32>,
    /// `uniform`, `basipetal` (the base grows fastest), `acropetal`, or a .func file of
    /// relative growth rates along v (1: uniform).
    #[arg(
        long,
        default_value = "uniform",
        value_name = "PROFILE",
        allow_hyphen_values = true
    )]
    growth: String,
    /// A vein tip's width, in the leaf's units (default length / 1000).
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    tip_width: Option<f32>,
    /// The folder to write mask.png, color.png, bump.png, specular.png, pattern.png and
    /// graph.json into (created if need be).
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

pub fn run(args: Args) -> Result<(), String> {
    let t0 = Instant::now();
    let (blade, params, textures) = args.setup().map_err(|e| format!("error: {e}"))?;
    let venation = sprig_venation::grow(&blade, &params).map_err(|e| format!("error: {e}"))?;
    let grown = t0.elapsed();
    let maps = sprig_venation::rasterize(&venation, &blade, &textures)
        .map_err(|e| format!("error: {e}"))?;
    let picture = sprig_venation::blade_picture(&venation, &blade, textures.height);
    sprig_venation::write_set(&args.output, &venation, &maps, &picture)
        .map_err(|e| format!("error: {e}"))?;
    if !args.quiet {
        eprintln!(
            "{}: {} vein nodes, {} loops, {}×{} textures (grown in {:.2} s, {:.2} s in all)",
            args.output.display(),
            venation.nodes.len(),
            venation.loop_edges().len(),
            maps.width,
            maps.height,
            grown.as_secs_f64(),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

impl Args {
    /// Everything checked before anything is grown or written.
    fn setup(&self) -> Result<(Blade, VenationParams, TextureParams), String> {
        let width = read_function(&self.width_function, "width function")?;
        let blade = Blade::new(width.sampled(257), self.length).map_err(|e| match e {
            VenationError::OutOfRange { name: "length", .. } => format!("--length: {e}"),
            e => format!("`{}`: {e}", self.width_function.display()),
        })?;
        let kill = self.kill_distance.unwrap_or(self.length / 250.0);
        let birth = self.birth_distance.unwrap_or(4.0 * kill);
        let step = self.step.unwrap_or(kill / 2.0);
        let pattern = if self.closed {
            Pattern::Closed
        } else {
            Pattern::Open
        };
        let params = VenationParams {
            growth: self.growth()?,
            pipe_exponent: self.pipe_exponent,
            tip_width: self.tip_width.unwrap_or(self.length / 1000.0),
            seed: self.seed,
            ..VenationParams::for_blade(&blade, pattern, kill, birth, step)
        };
        params.validate(&blade).map_err(|e| match e {
            VenationError::Growth(_) => format!("--growth `{}`: {e}", self.growth),
            e => e.to_string(),
        })?;
        let (width, height) = match self.size {
            Some(s) => (s.width, s.height),
            None => (
                ((1024.0 * blade.max_width() / blade.length()).round() as u32).clamp(16, 16384),
                1024,
            ),
        };
        let textures = TextureParams {
            width,
            height,
            noise_scale: 0.1 * blade.length(),
            seed: self.seed,
            ..TextureParams::default()
        };
        textures.validate().map_err(|e| e.to_string())?;
        Ok((blade, params, textures))
    }

    fn growth(&self) -> Result<Growth, String> {
        Ok(match self.growth.as_str() {
            "uniform" => Growth::Uniform,
            "basipetal" => Growth::basipetal(),
            "acropetal" => Growth::acropetal(),
            file => {
                let f = read_function(
                    Path::new(file),
                    "growth profile (or uniform, basipetal, acropetal)",
                )?;
                Growth::Profile(f.sampled(257))
            }
        })
    }
}

fn read_function(path: &Path, what: &str) -> Result<sprig_companion::Function, String> {
    if !path.is_file() {
        return Err(format!("the {what} `{}` is not a file", path.display()));
    }
    sprig_companion::read_function(path, None).map_err(|e| e.to_string())
}
