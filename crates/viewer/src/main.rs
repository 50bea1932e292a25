//! `sprig-view`: a model drawn on the GPU, in a window that follows the model's files as
//! they are saved; `--screenshot FILE.png` draws one frame offscreen and writes it (no
//! window); with `--trace SPP` the screenshot is the path tracer's refinement of the view
//! instead (no GPU needed), as the window's `T` key makes it.

use clap::Parser;
use sprig_model::Model;
use sprig_model::command_line::{ModelArgs, SeedArg};
use sprig_preview::Shading;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "sprig-view",
    about = "Draw a cpfg model on the GPU (sprig's viewer)"
)]
struct Args {
    /// The model and how to load it, as `sprig`'s commands take them.
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
    /// Draw one frame offscreen into this PNG file and exit.
    #[arg(long, value_name = "FILE.png")]
    screenshot: Option<PathBuf>,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "800x800", value_parser = parse_size)]
    size: (u32, u32),
    /// Lighting: `unlit`, `flat` or `smooth`; by default as the view file's `render mode:`.
    #[arg(long)]
    shading: Option<Shading>,
    /// Draw each triangle's edges in its colour, on top of everything, as `sprig preview
    /// --wireframe` does (also where the view file says `render mode: wireframe`). In
    /// the window, `W` switches.
    #[arg(long)]
    wireframe: bool,
    /// Samples per pixel along each axis (1 to 4); default 2, or 4 where the view file
    /// says `antialiasing: on`, as `sprig preview`.
    #[arg(long)]
    supersample: Option<u32>,
    /// How materials are drawn: `materials` compiles the shade trees to GPU shaders (the
    /// path tracer's formulas per pixel, hairs by Kajiya–Kay); `preview` draws them as
    /// `sprig preview` does. In the window, `M` switches.
    #[arg(long, value_enum, default_value_t = sprig_viewer::Look::Materials)]
    look: sprig_viewer::Look,
    /// Samples per pixel of the path-traced refinement: with `--screenshot`, the
    /// screenshot is traced (the viewer's camera, the path tracer; no GPU) instead of
    /// drawn, and `--exr` may write its linear radiance; in the window, what `T` refines to.
    #[arg(long, value_name = "SPP")]
    trace: Option<u32>,
    /// With `--screenshot` and `--trace`: also write the traced image's linear radiance
    /// (OpenEXR, with each pixel's sample count).
    #[arg(long, value_name = "FILE.exr", requires = "trace")]
    exr: Option<PathBuf>,
    /// The lights of the path-traced refinement (`T`, `--trace`), as `sprig render`
    /// takes them.
    #[command(flatten)]
    lights: sprig_render::light_args::LightArgs,
    /// The refinement's path depth, ray-tracing backend, clamp and texture filtering, as
    /// `sprig render` takes them.
    #[command(flatten)]
    transport: sprig_render::transport_args::TransportArgs,
    /// Multiplies the refinement's radiance before it is shown and written as PNG (as
    /// `sprig render --exposure`).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    exposure: sprig_render::settings::Exposure,
    /// Close the window after this many frames (for tests).
    #[arg(long, hide = true)]
    exit_after: Option<u64>,
}

/// `WxH`, each 1 to 16384.
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not a size: use WIDTHxHEIGHT, e.g. 800x600");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(format!("`{s}`: width and height must be 1 to 16384 pixels"));
    }
    Ok((w, h))
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// Samples per pixel `T` refines to where `--trace` does not say.
const TRACE_SPP: u32 = 256;

/// Loads, derives and builds the model as `sprig`'s commands do (warnings printed unless
/// `--quiet`), its materials for `renderer` (or `--renderer`): the model, its scene and the
/// steps derived, or a message.
fn load(
    args: &ModelArgs,
    renderer: sprig_material::Renderer,
) -> Result<(Model, sprig_scene::Scene, u32), String> {
    let (model, built) = args.scene(renderer)?;
    Ok((model, built.scene, built.steps))
}

fn run(args: Args) -> Result<(), String> {
    if args.exr.is_some() && args.screenshot.is_none() {
        return Err(
            "error: --exr writes a traced screenshot: use it with --screenshot FILE.png \
             --trace SPP (in the window, S saves the PNG and the EXR)"
                .into(),
        );
    }
    let t0 = Instant::now();
    let mut load_args = args.model.clone();
    load_args.seed = args.seed.seed;
    let quiet = load_args.quiet;
    let renderer = if args.screenshot.is_some() && args.trace.is_some() {
        sprig_material::Renderer::Sprig
    } else {
        sprig_material::Renderer::OpenGl
    };
    let lights = args.lights.lights();
    sprig_viewer::refine::settings(1, 1, 1, &lights, &args.transport)
        .validate()
        .map_err(|e| format!("error: {e}"))?;
    let (model, scene, steps) = load(&load_args, renderer)?;
    let t_scene = t0.elapsed();
    let Some(out) = &args.screenshot else {
        // The folders of the model and of every file it reads (L-system, view file,
        // companion files, shader file, textures, hair templates, colour files).
        let mut watch: Vec<PathBuf> = Vec::new();
        let mut read = model.files_read();
        read.extend(args.model.view.clone());
        let dirs = std::iter::once(model.files.dir.clone()).chain(
            read.iter()
                .map(|f| f.parent().map(PathBuf::from).unwrap_or_default()),
        );
        for dir in dirs {
            let dir = if dir.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                dir
            };
            if !watch.contains(&dir) {
                watch.push(dir);
            }
        }
        let loader: sprig_viewer::window::Loader = std::sync::Arc::new(move |steps, renderer| {
            let mut args = load_args.clone();
            args.steps = steps;
            load(&args, renderer).map(|(_, scene, steps)| (scene, steps))
        });
        return sprig_viewer::window::run(
            scene,
            steps,
            loader,
            sprig_viewer::window::Options {
                size: args.size,
                shading: args.shading,
                wireframe: args.wireframe,
                look: args.look,
                watch,
                steps: args.model.steps,
                exit_after: args.exit_after,
                title: format!("sprig-view {}", args.model.path.display()),
                trace_spp: args.trace.unwrap_or(TRACE_SPP),
                lights,
                transport: args.transport.clone(),
                exposure: args.exposure.0,
                save_folder: PathBuf::from("."),
                save_stem: stem(&args.model.path),
            },
        );
    };
    if let Some(spp) = args.trace {
        let lit = Lit {
            lights: &lights,
            transport: &args.transport,
            exposure: args.exposure.0,
        };
        return trace(
            &scene,
            args.size,
            spp,
            &lit,
            out,
            args.exr.as_deref(),
            quiet,
        );
    }
    let gpu = sprig_viewer::gpu::Gpu::new().map_err(|e| format!("error: {e}"))?;
    let supersample = args
        .supersample
        .unwrap_or(if model.settings.antialiasing { 4 } else { 2 });
    let view_opts = sprig_viewer::Options {
        width: args.size.0,
        height: args.size.1,
        shading: args.shading,
        supersample,
        wireframe: args.wireframe,
    };
    let t1 = Instant::now();
    let image = sprig_viewer::screenshot(&gpu, &scene, &view_opts, args.look)
        .map_err(|e| format!("error: {e}"))?;
    let t_frame = t1.elapsed();
    image
        .save(out)
        .map_err(|e| format!("error: cannot write `{}`: {e}", out.display()))?;
    if !quiet {
        eprintln!(
            "{}: {}x{} on {}, {} triangles, {} lines, {} hairs (scene {:.2} s, frame {:.3} s)",
            out.display(),
            args.size.0,
            args.size.1,
            gpu.name(),
            scene.triangle_count(),
            scene.lines.len(),
            scene.hairs.len(),
            t_scene.as_secs_f64(),
            t_frame.as_secs_f64()
        );
    }
    Ok(())
}

/// The name saved refinements start with: the model's file or folder name.
fn stem(model: &std::path::Path) -> String {
    model
        .canonicalize()
        .unwrap_or_else(|_| model.to_path_buf())
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "sprig-view".into())
}

/// How a refinement is lit and tone-mapped.
struct Lit<'a> {
    lights: &'a sprig_render::LightSettings,
    transport: &'a sprig_render::transport_args::TransportArgs,
    exposure: f32,
}

/// The headless refinement: the view file's camera at `size`, traced to `spp` samples a
/// pixel as the window's `T` traces it, written as PNG (and EXR).
fn trace(
    scene: &sprig_scene::Scene,
    size: (u32, u32),
    spp: u32,
    lit: &Lit,
    png: &std::path::Path,
    exr: Option<&std::path::Path>,
    quiet: bool,
) -> Result<(), String> {
    let t0 = Instant::now();
    let settings = sprig_viewer::refine::settings(size.0, size.1, spp, lit.lights, lit.transport);
    let camera = sprig_viewer::refine::ViewCamera::of(scene);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut passes = 0;
    let (film, warnings) =
        sprig_viewer::refine::trace(scene, &camera, &settings, &cancel, &mut |_, _| passes += 1)
            .map_err(|e| format!("error: {e}"))?;
    if !quiet {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
    film.to_rgb8(lit.exposure)
        .save(png)
        .map_err(|e| format!("error: cannot write `{}`: {e}", png.display()))?;
    if let Some(exr) = exr {
        film.write_exr(exr).map_err(|e| format!("error: {e}"))?;
    }
    if !quiet {
        eprintln!(
            "{}: {}x{} traced, {} samples per pixel in {passes} passes ({:.2} s)",
            png.display(),
            size.0,
            size.1,
            film.sample_range().0,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert_eq!(parse_size("8X9"), Ok((8, 9)));
        assert!(parse_size("640").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("-5x10").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("0x10").unwrap_err().contains("1 to 16384"));
    }
}
