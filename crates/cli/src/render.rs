//! `sprig render`: the path tracer, with a progress bar; Ctrl-C or the time limit writes
//! the image computed so far.

use crate::common::ModelArgs;
use indicatif::{ProgressBar, ProgressStyle};
use sprig_render::light_args::LightArgs;
use sprig_render::settings::{Exposure, ImageSize, LinearRgb, Seconds};
use sprig_render::{Background, Mode, RenderSettings, SettingsError, prepare, render};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// The PNG file to write (tone-mapped: exposure, clamp, sRGB).
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the linear radiance as OpenEXR (with each pixel's sample count).
    #[arg(long)]
    exr: Option<PathBuf>,
    /// Render only tile K of N (1 ≤ K ≤ N; horizontal bands) as one job of a render
    /// shared among machines: `-o` names an OpenEXR part, which `sprig merge` joins
    /// with the others into the image one machine would make.
    #[arg(long, value_name = "K/N", value_parser = parse_tile, allow_hyphen_values = true)]
    tile: Option<(u32, u32)>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// Stop after this many seconds and write what was computed.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    time_limit: Option<Seconds>,
    /// Multiplies the radiance before it is written to the PNG.
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    exposure: Exposure,
}

/// What a render is: size, samples, light transport and lights. `sprig render` and
/// `sprig export` share them, so that an exported scene is the rendered one.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Image size in pixels.
    #[arg(long, default_value = "800x800", allow_hyphen_values = true)]
    size: ImageSize,
    /// Samples per pixel.
    #[arg(long, default_value_t = 64, allow_hyphen_values = true)]
    spp: u32,
    /// Seed of the sample sequence (the same seed gives the same image on any thread count).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    seed: u32,
    /// The L-system's seed (as `sprig derive --seed`).
    #[arg(long, allow_hyphen_values = true)]
    lsystem_seed: Option<i64>,
    #[command(flatten)]
    transport: sprig_render::transport_args::TransportArgs,
    /// Leave the hairs out (to compare a plant with and without them, thesis Fig. 7.7).
    #[arg(long)]
    no_hairs: bool,
    /// Direct light only (classic ray tracing, thesis Fig. 5.10a).
    #[arg(long)]
    direct: bool,
    /// Direct light plus this constant ambient light instead of indirect light (Fig. 5.10b).
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    ambient: Option<LinearRgb>,
    #[command(flatten)]
    lights: LightArgs,
    /// What is seen where rays miss: `sky`, or a colour `R,G,B` (default: the model's
    /// background colour).
    #[arg(long, allow_hyphen_values = true)]
    background: Option<Background>,
}

/// The option a setting out of range comes from.
fn option(e: &SettingsError) -> &'static str {
    match e {
        SettingsError::Size { .. } | SettingsError::Memory { .. } => "--size",
        SettingsError::Spp(_) => "--spp",
        SettingsError::ClampIndirect(_) => "--clamp-indirect",
        SettingsError::Ambient(_) => "--ambient",
        SettingsError::SunSize(_) => "--sun-size",
        SettingsError::SunDirection(_) => "--sun",
        SettingsError::SunRadiance(_) => "--sun-radiance",
        SettingsError::SkyColor | SettingsError::Turbidity(_) => "--sky",
        SettingsError::PhotoScale(_) => "--sky-photo",
        SettingsError::Ground(_) => "--ground",
        SettingsError::Background(_) => "--background",
    }
}

impl RenderArgs {
    /// The render settings, checked; `time_limit` from the caller.
    pub fn settings(&self, time_limit: Option<Seconds>) -> Result<RenderSettings, String> {
        let lights = self.lights.lights();
        let mode = match (self.direct, self.ambient) {
            (true, Some(_)) => {
                return Err("error: --direct and --ambient exclude each other".into());
            }
            (true, None) => Mode::Direct,
            (false, Some(a)) => Mode::Ambient(a.into()),
            (false, None) => Mode::Path,
        };
        let settings = self.transport.apply(RenderSettings {
            width: self.size.width,
            height: self.size.height,
            spp: self.spp,
            seed: self.seed,
            mode,
            background: self.background,
            lights,
            time_limit: time_limit.map(|s| s.0),
            rows: None,
            ..RenderSettings::default()
        });
        settings
            .validate()
            .map_err(|e| format!("error: {}: {e}", option(&e)))?;
        Ok(settings)
    }
}

/// Loads the model, builds its scene and prepares it for `settings`.
impl RenderArgs {
    /// The L-system's seed (`--lsystem-seed`).
    pub fn lsystem_seed(&self) -> Option<i64> {
        self.lsystem_seed
    }

    /// Whether hairs are left out (`--no-hairs`).
    pub fn no_hairs(&self) -> bool {
        self.no_hairs
    }
}

pub fn prepared(
    model: &mut ModelArgs,
    render: &RenderArgs,
    settings: &RenderSettings,
    pool: &rayon::ThreadPool,
) -> Result<sprig_render::Prepared, String> {
    model.seed = render.lsystem_seed;
    let (_, mut built) = model.scene(sprig_material::Renderer::Sprig)?;
    if render.no_hairs {
        built.scene.hairs.clear();
    }
    let prepared = pool
        .install(|| prepare(&built.scene, settings))
        .map_err(|e| format!("error: {e}"))?;
    if !model.quiet {
        for w in &prepared.warnings {
            eprintln!("warning: {w}");
        }
        eprintln!(
            "{}, built in {:.2} s",
            prepared.scene.stats(),
            prepared.scene.accel.build_time().as_secs_f64()
        );
    }
    Ok(prepared)
}

/// `K/N` with 1 ≤ K ≤ N.
fn parse_tile(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}`: expected K/N with 1 ≤ K ≤ N, e.g. 2/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (u32, u32) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

pub fn run(mut args: Args) -> Result<(), String> {
    let t0 = Instant::now();
    for out in std::iter::once(&args.output).chain(&args.exr) {
        sprig_export::output_folder(out).map_err(|e| format!("error: {e}"))?;
    }
    let mut settings = args.render.settings(args.time_limit)?;
    if let Some((k, n)) = args.tile {
        if !args
            .output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
        {
            return Err(format!(
                "error: `{}`: with --tile the output is an OpenEXR part (`.exr`) for `sprig merge`",
                args.output.display()
            ));
        }
        if n > settings.height {
            return Err(format!(
                "error: `--tile {k}/{n}`: the image has {} rows, fewer than {n} tiles",
                settings.height
            ));
        }
        settings.rows = Some(sprig_render::tile_rows(k - 1, n, settings.height));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| format!("error: cannot start the worker threads: {e}"))?;
    let prepared = prepared(&mut args.model, &args.render, &settings, &pool)?;
    let quiet = args.model.quiet;
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        // A second Ctrl-C while the image is being written is not caught: it ends sprig.
        let _ = ctrlc::set_handler(move || c.store(true, Ordering::Relaxed));
    }
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(settings.spp as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} spp  {msg}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t_render = Instant::now();
    let mut total_rays = 0u64;
    let film = pool.install(|| {
        render(&prepared, &settings, &cancel, &mut |p| {
            total_rays = p.rays;
            bar.set_position(p.samples as u64);
            let secs = p.elapsed.as_secs_f64().max(1e-9);
            bar.set_message(format!("{:.1} Mrays/s", p.rays as f64 / secs / 1e6));
        })
    });
    bar.finish_and_clear();
    let render_secs = t_render.elapsed().as_secs_f64();
    let rows = settings.rows.unwrap_or((0, settings.height));
    if settings.rows.is_some() {
        sprig_render::film::write_exr_part(&film, rows, &args.output)
            .map_err(|e| format!("error: {e}"))?;
    } else {
        let image = film.to_rgb8(args.exposure.0);
        image
            .save(&args.output)
            .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
    }
    if let Some(exr) = &args.exr {
        film.write_exr(exr).map_err(|e| format!("error: {e}"))?;
    }
    let (lo, hi) = film.sample_range_rows(rows);
    if !quiet {
        let held = if lo == hi {
            format!("{lo} samples per pixel")
        } else {
            format!("{lo} to {hi} samples per pixel")
        };
        let why = if lo >= settings.spp {
            String::new()
        } else if cancel.load(Ordering::Relaxed) {
            " (interrupted)".to_string()
        } else {
            " (time limit)".to_string()
        };
        let part = match args.tile {
            Some((k, n)) => format!(" (tile {k}/{n}: rows {} to {})", rows.0, rows.1 - 1),
            None => String::new(),
        };
        eprintln!(
            "{}: {}x{}{part}, {held}{why}, rendered in {render_secs:.2} s ({:.2} M rays/s), {:.2} s in all",
            args.output.display(),
            settings.width,
            settings.height,
            total_rays as f64 / render_secs.max(1e-9) / 1e6,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
