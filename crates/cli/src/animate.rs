//! `sprig animate`: a growth animation, cpfg's animation mode as image files. The frames
//! are the derivation steps the animation file (`-a` of the model's cpfg command, or
//! `--animation`) picks (`sprig_companion::animation`); each is derived from the axiom
//! and drawn on its own, so any frame, on any machine, is the same picture
//! (`--frames A..B` for one machine's share).

use crate::common::ModelArgs;
use crate::render::RenderArgs;
use indicatif::{ProgressBar, ProgressStyle};
use sprig_companion::{Animation, Frame};
use sprig_render::settings::Exposure;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// The frames' file names: a pattern with a C-style `%d` or `%04d` that becomes the
    /// frame's derivation step, e.g. `frames/frame%04d.png`.
    #[arg(short, long, allow_hyphen_values = true)]
    output: String,
    /// `preview` (the rasterizer, quick) or `render` (the path tracer). (`--renderer`
    /// names, as in every command, whose shader descriptions the materials use.)
    #[arg(long, default_value = "preview", value_parser = parse_engine, allow_hyphen_values = true)]
    engine: Engine,
    /// The animation file (instead of the one the model's cpfg command names with `-a`).
    #[arg(long)]
    animation: Option<PathBuf>,
    /// Only the frames of these derivation steps, `A..B` (both included) or `N`.
    #[arg(long, value_parser = parse_frames, allow_hyphen_values = true)]
    frames: Option<(u32, u32)>,
    /// Multiplies the radiance before it is written (`--engine render`).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    exposure: Exposure,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Engine {
    Preview,
    Render,
}

fn parse_engine(s: &str) -> Result<Engine, String> {
    match s {
        "preview" => Ok(Engine::Preview),
        "render" => Ok(Engine::Render),
        _ => Err(format!("`{s}`: expected preview or render")),
    }
}

fn parse_frames(s: &str) -> Result<(u32, u32), String> {
    let n = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}`: expected A..B or N (derivation steps)"))
    };
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (n(a)?, n(b.trim_start_matches('='))?),
        None => (n(s)?, n(s)?),
    };
    if b < a {
        return Err(format!("`{s}`: the range ends before it begins"));
    }
    Ok((a, b))
}

/// `pattern` with its `%d`/`%0Nd` replaced by `step`; an error where it has none (all
/// frames would overwrite one file) or another conversion.
/// The widest `%0Nd` a frame pattern may ask for.
const MAX_FRAME_WIDTH: usize = 16;

fn frame_path(pattern: &str, step: u32) -> Result<PathBuf, String> {
    let Some(start) = pattern.find('%') else {
        return Err(format!(
            "error: `{pattern}`: the output needs a `%d` or `%04d` for the frame number"
        ));
    };
    let rest = &pattern[start + 1..];
    let width_len = rest.bytes().take_while(u8::is_ascii_digit).count();
    if rest.as_bytes().get(width_len) != Some(&b'd') || rest[width_len + 1..].contains('%') {
        return Err(format!(
            "error: `{pattern}`: the output takes one `%d` or `%0Nd` for the frame number"
        ));
    }
    // A frame number has at most 10 digits; a wider field is a typo (and Rust's
    // formatting refuses widths past 65 535).
    let width: usize = rest[..width_len].parse().unwrap_or(usize::MAX);
    if width > MAX_FRAME_WIDTH && width_len > 0 {
        return Err(format!(
            "error: `{pattern}`: the frame number's width is at most {MAX_FRAME_WIDTH} digits"
        ));
    }
    let width = if width_len == 0 { 0 } else { width };
    Ok(PathBuf::from(format!(
        "{}{step:0width$}{}",
        &pattern[..start],
        &rest[width_len + 1..]
    )))
}

pub fn run(mut args: Args) -> Result<(), String> {
    let t0 = Instant::now();
    frame_path(&args.output, 0)?;
    args.model.seed = args.render.lsystem_seed();
    let (model, opts) = args.model.load()?;
    let animation = animation(&args, &model)?;
    let length = opts
        .steps
        .unwrap_or(model.lsystem.program.main().derivation_length.max(0) as u32);
    let frames: Vec<Frame> = animation
        .frames(length)
        .into_iter()
        .filter(|f| args.frames.is_none_or(|(a, b)| (a..=b).contains(&f.step)))
        .collect();
    if frames.is_empty() {
        return Err(format!(
            "error: no frames to draw (derivation length {length}{})",
            args.frames
                .map(|(a, b)| format!(", --frames {a}..{b}"))
                .unwrap_or_default()
        ));
    }
    let settings = args.render.settings(None)?;
    let renderer = args.model.renderer.unwrap_or(match args.engine {
        Engine::Preview => sprig_material::Renderer::OpenGl,
        Engine::Render => sprig_material::Renderer::Sprig,
    });
    let bar = if args.model.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(frames.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {msg}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let cancel = AtomicBool::new(false);
    // Each frame's warnings once for the whole animation (the derivation's of the longest
    // frame: its counts include the shorter frames' places).
    let mut warnings = std::collections::BTreeSet::new();
    let mut derivation_warnings: (u32, Vec<String>) = (0, Vec::new());
    for frame in &frames {
        let path = frame_path(&args.output, frame.step)?;
        bar.set_message(path.display().to_string());
        let mut o = opts.clone();
        o.steps = Some(frame.step);
        let mut built = model.scene_for(o, renderer).map_err(|e| e.render())?;
        warnings.extend(std::mem::take(&mut built.warnings));
        if frame.step >= derivation_warnings.0 {
            derivation_warnings = (frame.step, std::mem::take(&mut built.derivation_warnings));
        }
        if args.render.no_hairs() {
            built.scene.hairs.clear();
        }
        turn_view(&mut built.scene.camera, frame);
        let image = match args.engine {
            Engine::Preview => {
                let options = sprig_preview::Options {
                    width: settings.width,
                    height: settings.height,
                    shading: None,
                    wireframe: false,
                    supersample: if model.settings.antialiasing { 4 } else { 2 },
                };
                options.check().map_err(|e| format!("error: {e}"))?;
                sprig_preview::render(&built.scene, &options)
            }
            Engine::Render => {
                let prepared = sprig_render::prepare(&built.scene, &settings)
                    .map_err(|e| format!("error: {e}"))?;
                sprig_render::render(&prepared, &settings, &cancel, &mut |_| {})
                    .to_rgb8(args.exposure.0)
            }
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("error: cannot create `{}`: {e}", dir.display()))?;
        }
        image
            .save(&path)
            .map_err(|e| format!("error: cannot write `{}`: {e}", path.display()))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    if !args.model.quiet {
        let warnings: Vec<String> = warnings.into_iter().collect();
        crate::common::print_warnings(&derivation_warnings.1, &warnings);
        eprintln!(
            "{} frames (steps {} to {}) in {:.2} s",
            frames.len(),
            frames[0].step,
            frames[frames.len() - 1].step,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// The animation file: `--animation`, else the cpfg command's `-a`, else cpfg's defaults.
fn animation(args: &Args, model: &sprig_model::Model) -> Result<Animation, String> {
    let path = match (&args.animation, &model.files.args.animation) {
        (Some(p), _) => p.clone(),
        (None, Some(name)) => model.files.dir.join(name),
        (None, None) => return Ok(Animation::default()),
    };
    let a = sprig_companion::read_animation(&path).map_err(|e| format!("error: {e}"))?;
    if !args.model.quiet {
        for w in &a.warnings {
            eprintln!("warning: {w}");
        }
        if !a.clear_between_frames {
            eprintln!(
                "warning: {}: `clear between frames: off` superimposes cpfg's frames; sprig draws each frame alone",
                Path::new(&path).display()
            );
        }
    }
    Ok(a)
}

/// A frame interval's `rotate` and `scale` (cpfg turns and scales the object after each
/// frame): the camera turns the other way about the view's target and comes nearer.
fn turn_view(camera: &mut sprig_scene::Camera, frame: &Frame) {
    use glam::{EulerRot, Quat, Vec3};
    let [rx, ry, rz] = frame.rotate.map(f32::to_radians);
    let turn = Quat::from_euler(EulerRot::XYZ, rx, ry, rz).inverse();
    let target = Vec3::from(camera.target);
    let scale = (frame.scale[0] * frame.scale[1] * frame.scale[2])
        .abs()
        .cbrt()
        .max(1e-6);
    let eye = target + turn * (Vec3::from(camera.eye) - target) / scale;
    camera.eye = eye.to_array();
    camera.up = (turn * Vec3::from(camera.up)).to_array();
    camera.scale *= scale;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_take_the_step() {
        assert_eq!(
            frame_path("frames/frame%04d.png", 7).unwrap(),
            PathBuf::from("frames/frame0007.png")
        );
        assert_eq!(frame_path("f%d.png", 12).unwrap(), PathBuf::from("f12.png"));
        assert!(
            frame_path("frame.png", 1)
                .unwrap_err()
                .contains("needs a `%d`")
        );
        assert!(frame_path("f%s.png", 1).is_err());
        assert!(frame_path("f%d-%d.png", 1).is_err());
    }

    #[test]
    fn frame_ranges() {
        assert_eq!(parse_frames("3..5"), Ok((3, 5)));
        assert_eq!(parse_frames("4"), Ok((4, 4)));
        assert!(parse_frames("5..3").is_err());
        assert!(parse_frames("a..b").is_err());
    }
}
