//! The headless refinement (`sprig-view MODEL --screenshot FILE --trace SPP`) is the path
//! tracer's image of the viewer's camera: for the view file's camera it must match what
//! `sprig render` makes of the same model at the same size and samples (the same
//! settings, prepared and rendered through `sprig-render` as the render command does), and
//! it needs no GPU.

use sprig_material::Renderer;
use sprig_model::Model;
use sprig_render::transport_args::TransportArgs;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicBool;

const SIZE: u32 = 96;
const SPP: u32 = 4;
const MIN_PSNR: f64 = 30.0;

/// What `sprig render MODEL --size SIZExSIZE --spp SPP -o …` writes: the scene built for
/// the path tracer, prepared through the view file's camera, tone-mapped at exposure 1.
fn sprig_render(
    path: &Path,
    lights: &sprig_render::LightSettings,
    transport: &TransportArgs,
    exposure: f32,
) -> image::RgbImage {
    let model = Model::open(path, None).unwrap_or_else(|e| panic!("{}", e.render()));
    let built = model
        .scene_for(model.derive_options(), Renderer::Sprig)
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let settings = transport.apply(sprig_render::RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: SPP,
        lights: lights.clone(),
        ..Default::default()
    });
    let prepared = sprig_render::prepare(&built.scene, &settings).expect("prepared");
    sprig_render::render(&prepared, &settings, &AtomicBool::new(false), &mut |_| {})
        .to_rgb8(exposure)
}

#[test]
fn the_traced_screenshot_is_what_sprig_render_makes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-trace");
    std::fs::create_dir_all(&out).expect("a folder for the images");
    for name in ["flowering-stem", "hairy-cylinder"] {
        let model = root.join(name);
        let png = out.join(format!("{name}-view-trace.png"));
        let exr = out.join(format!("{name}-view-trace.exr"));
        let run = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
            .arg(&model)
            .args(["--screenshot"])
            .arg(&png)
            .args(["--size", &format!("{SIZE}x{SIZE}")])
            .args(["--trace", &SPP.to_string()])
            .arg("--exr")
            .arg(&exr)
            .arg("--quiet")
            .output()
            .expect("sprig-view runs");
        assert!(
            run.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let traced = image::open(&png).expect("the traced PNG").to_rgb8();
        let reference = sprig_render(&model, &Default::default(), &Default::default(), 1.0);
        reference
            .save(out.join(format!("{name}-render.png")))
            .unwrap();
        let p = sprig_preview::psnr(&traced, &reference).expect("equal sizes");
        eprintln!("{name}: PSNR {p:.2} dB against sprig render ({SIZE}x{SIZE}, {SPP} spp)");
        assert!(p >= MIN_PSNR, "{name}: PSNR {p:.2} dB");
        // The plant is there, not only the background.
        let bg = traced.get_pixel(0, 0);
        let drawn = traced.pixels().filter(|p| *p != bg).count();
        assert!(
            drawn > (SIZE * SIZE / 100) as usize,
            "{name}: {drawn} pixels drawn"
        );
        // The EXR holds every sample.
        let film = sprig_render::film::merge(std::slice::from_ref(&exr)).expect("the EXR");
        assert_eq!((film.width, film.height), (SIZE, SIZE));
        assert_eq!(film.sample_range(), (SPP, SPP));
        assert_eq!(
            film.to_rgb8(1.0),
            traced,
            "{name}: the EXR is the PNG's radiance"
        );
    }
}

/// `sprig-view MODEL --screenshot PNG --trace SPP --size SIZExSIZE` with `extra` options.
fn traced(model: &Path, png: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(model)
        .arg("--screenshot")
        .arg(png)
        .args([
            "--size",
            &format!("{SIZE}x{SIZE}"),
            "--trace",
            &SPP.to_string(),
        ])
        .args(extra)
        .arg("--quiet")
        .output()
        .expect("sprig-view runs")
}

/// The refinement's lights and exposure are `sprig render`'s options: `--sun`,
/// `--no-sky`, `--ground`, `--exposure` give the image `sprig render` makes with them,
/// unlike the default lights' or exposure's; an impossible one is an error.
#[test]
fn the_refinement_takes_sprig_renders_light_options() {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/flowering-stem");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-trace");
    std::fs::create_dir_all(&out).expect("a folder for the images");
    let png = out.join("flowering-stem-lights.png");
    let options = [
        "--sun",
        "1,0.2,0.5",
        "--no-sky",
        "--ground",
        "0.3,0.3,0.3",
        "--exposure",
        "0.7",
    ];
    let run = |extra: &[&str]| traced(&model, &png, extra);
    let done = run(&options);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let traced = image::open(&png).expect("the traced PNG").to_rgb8();
    let lights = sprig_render::light_args::LightArgs {
        sun: Some("1,0.2,0.5".parse().unwrap()),
        no_sky: true,
        ground: Some("0.3,0.3,0.3".parse().unwrap()),
        ..Default::default()
    }
    .lights();
    let p = sprig_preview::psnr(
        &traced,
        &sprig_render(&model, &lights, &Default::default(), 0.7),
    )
    .expect("equal sizes");
    let q = sprig_preview::psnr(
        &traced,
        &sprig_render(&model, &Default::default(), &Default::default(), 0.7),
    )
    .expect("equal sizes");
    let dim = sprig_preview::psnr(
        &traced,
        &sprig_render(&model, &lights, &Default::default(), 1.0),
    )
    .expect("sizes");
    assert!(
        dim < p - 3.0,
        "the exposure took effect: {dim:.2} dB at exposure 1"
    );
    eprintln!("with the options: PSNR {p:.2} dB against sprig render with them, {q:.2} without");
    assert!(
        p >= MIN_PSNR && q < p - 3.0,
        "{p:.2} dB, {q:.2} dB without the options"
    );
    let bad = run(&["--sun", "0,0,0"]);
    let text = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && text.contains("error"), "{text}");
}

/// The refinement's light transport is `sprig render`'s options too: `--max-depth 1
/// --accel bvh --clamp-indirect 2` give the image `sprig render` makes with them (direct
/// light only: unlike the default depth's); an impossible one is an error.
#[test]
fn the_refinement_takes_sprig_renders_transport_options() {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/flowering-stem");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-trace");
    std::fs::create_dir_all(&out).expect("a folder for the images");
    let png = out.join("flowering-stem-transport.png");
    let run = |extra: &[&str]| traced(&model, &png, extra);
    let done = run(&[
        "--max-depth",
        "1",
        "--accel",
        "bvh",
        "--clamp-indirect",
        "2",
    ]);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let traced = image::open(&png).expect("the traced PNG").to_rgb8();
    let transport = TransportArgs {
        max_depth: 1,
        accel: Some(sprig_render::accel::Backend::Bvh),
        clamp_indirect: Some(2.0),
        ..Default::default()
    };
    let lights = sprig_render::LightSettings::default();
    let p = sprig_preview::psnr(&traced, &sprig_render(&model, &lights, &transport, 1.0))
        .expect("equal sizes");
    let q = sprig_preview::psnr(
        &traced,
        &sprig_render(&model, &lights, &Default::default(), 1.0),
    )
    .expect("equal sizes");
    eprintln!("with the options: PSNR {p:.2} dB against sprig render with them, {q:.2} without");
    assert!(
        p >= MIN_PSNR && q < p - 3.0,
        "{p:.2} dB, {q:.2} dB without the options"
    );
    for bad in [["--clamp-indirect", "-1"], ["--accel", "fastest"]] {
        let out = run(&bad);
        let text = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && text.contains("error"),
            "{bad:?}: {text}"
        );
    }
}
