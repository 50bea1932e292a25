//! Screenshots of bundled examples drawn on the GPU match the software preview of the same
//! scene at the same size (PSNR ≥ 25 dB). Without a GPU adapter (not even Mesa's lavapipe)
//! the test says so and passes.

use sprig_material::Renderer;
use sprig_model::Model;
use sprig_scene::Scene;
use sprig_viewer::gpu::Gpu;
use std::path::{Path, PathBuf};

/// The examples compared by default; `SPRIG_VIEW_EXAMPLES=all` compares every one, or a
/// comma-separated list names them.
const EXAMPLES: &[&str] = &[
    "flowering-stem",
    "bush",
    "hairy-cylinder",
    "leaf-textures",
    "daylily",
    "monopodial-tree",
];

const SIZE: u32 = 320;
const MIN_PSNR: f64 = 25.0;

fn examples() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    match std::env::var("SPRIG_VIEW_EXAMPLES").as_deref() {
        Ok("all") => {
            let mut all: Vec<PathBuf> = std::fs::read_dir(&root)
                .expect("the examples folder")
                .filter_map(|e| Some(e.ok()?.path()))
                .filter(|p| p.join("specifications").is_file())
                .collect();
            all.sort();
            all
        }
        Ok(list) => list.split(',').map(|n| root.join(n.trim())).collect(),
        Err(_) => EXAMPLES.iter().map(|n| root.join(n)).collect(),
    }
}

fn scene(path: &Path) -> (Scene, bool) {
    let model = Model::open(path, None).unwrap_or_else(|e| panic!("{}", e.render()));
    let built = model
        .scene_for(model.derive_options(), Renderer::OpenGl)
        .unwrap_or_else(|e| panic!("{}", e.render()));
    (built.scene, model.settings.antialiasing)
}

/// Pixels of the image that are not the background (within 2 levels).
fn covered(img: &image::RgbImage, background: [f32; 3]) -> usize {
    let bg = sprig_preview::downsample(
        &sprig_preview::raster::Frame::new(1, 1, background),
        1,
        1,
        1,
    )
    .get_pixel(0, 0)
    .0;
    img.pixels()
        .filter(|p| p.0.iter().zip(bg).any(|(&a, b)| a.abs_diff(b) > 2))
        .count()
}

/// The GPU, or None (the test passes, saying why) where there is no adapter.
fn gpu() -> Option<Gpu> {
    match Gpu::new() {
        Ok(gpu) => Some(gpu),
        Err(sprig_viewer::Error::NoAdapter(e)) => {
            eprintln!("skipped: no GPU adapter (install mesa-vulkan-drivers): {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn screenshots_match_the_preview() {
    let Some(gpu) = gpu() else { return };
    eprintln!("GPU: {}", gpu.name());
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-screenshots");
    std::fs::create_dir_all(&out).expect("a folder for the screenshots");
    let mut failures = Vec::new();
    for path in examples() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let (scene, antialiasing) = scene(&path);
        let supersample = if antialiasing { 4 } else { 2 };
        let (preview, shot) = pair(&gpu, &scene, supersample, false);
        preview
            .save(out.join(format!("{name}-preview.png")))
            .unwrap();
        shot.save(out.join(format!("{name}-view.png"))).unwrap();
        let p = sprig_preview::psnr(&preview, &shot).expect("equal sizes");
        let drawn = covered(&shot, scene.background);
        eprintln!(
            "{name}: PSNR {p:.2} dB, {drawn} of {} pixels drawn",
            SIZE * SIZE
        );
        // Two blank images would match: the plant must be there.
        if drawn < (SIZE * SIZE / 200) as usize || p < MIN_PSNR {
            failures.push(format!("{name}: PSNR {p:.2} dB, {drawn} pixels drawn"));
        }
    }
    eprintln!("screenshots in {}", out.display());
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The preview's image of `scene` and the viewer's screenshot, at [`SIZE`]², filled or
/// as a wireframe.
fn pair(
    gpu: &Gpu,
    scene: &Scene,
    supersample: u32,
    wireframe: bool,
) -> (image::RgbImage, image::RgbImage) {
    let opts = sprig_preview::Options {
        width: SIZE,
        height: SIZE,
        supersample,
        wireframe,
        ..Default::default()
    };
    let preview = sprig_preview::render(scene, &opts);
    let shot = sprig_viewer::screenshot(gpu, scene, &opts, sprig_viewer::Look::Preview)
        .unwrap_or_else(|e| panic!("{e}"));
    (preview, shot)
}

/// PSNR of the preview-look screenshot at one sample a pixel against the preview with 16
/// (`--supersample 4`).
fn one_sample_against_sixteen(gpu: &Gpu, scene: &Scene) -> f64 {
    let opts = |supersample| sprig_preview::Options {
        width: SIZE,
        height: SIZE,
        supersample,
        ..Default::default()
    };
    let reference = sprig_preview::render(scene, &opts(4));
    let shot = sprig_viewer::screenshot(gpu, scene, &opts(1), sprig_viewer::Look::Preview)
        .unwrap_or_else(|e| panic!("{e}"));
    sprig_preview::psnr(&reference, &shot).expect("equal sizes")
}

/// Hairs thinner than a pixel, drawn at one sample a pixel, are widened to a pixel and
/// blended by the share they cover: their screenshot stays close to the preview's with 16
/// samples a pixel, where drawn as wide as they are they would break up into the few
/// pixels whose centres they cross (the hairy cylinder 22.8 dB, the prairie crocus 22.7;
/// with the blending 29.8 and 33.5 on lavapipe).
#[test]
fn thin_hairs_are_smoothed() {
    let Some(gpu) = gpu() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for (name, least) in [("hairy-cylinder", 27.0), ("prairie-crocus", 29.0)] {
        let (scene, _) = scene(&root.join(name));
        let p = one_sample_against_sixteen(&gpu, &scene);
        eprintln!("{name}: one sample a pixel against 16: PSNR {p:.2} dB");
        assert!(p >= least, "{name}: PSNR {p:.2} dB, less than {least}");
    }
}

/// A hair segment whose middle is behind the eye (the camera inside the tuft) is drawn as
/// wide as it is, clipped, as the preview draws it; it is not taken for a thin hair and
/// made transparent (which drew the hair across the view's corner as nothing: 17.3 dB
/// against 16 samples a pixel, 30.9 with the fix, on lavapipe).
#[test]
fn hairs_reaching_behind_the_eye_are_drawn() {
    let Some(gpu) = gpu() else { return };
    let tuft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/hair-tuft");
    let view = std::fs::read_to_string(tuft.join("tuft.v")).expect("the tuft's view file");
    let inside = view.replace("viewpoint: 0,0.7,-2.6", "viewpoint: 0.05,0.55,-0.25");
    assert_ne!(view, inside, "the view file names its viewpoint");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-screenshots");
    std::fs::create_dir_all(&out).expect("a folder for the view file");
    let v = out.join("inside-the-tuft.v");
    std::fs::write(&v, inside).expect("the view file written");
    let model = Model::open(&tuft, Some(&v)).unwrap_or_else(|e| panic!("{}", e.render()));
    let scene = model
        .scene_for(model.derive_options(), Renderer::OpenGl)
        .unwrap_or_else(|e| panic!("{}", e.render()))
        .scene;
    let p = one_sample_against_sixteen(&gpu, &scene);
    eprintln!("inside the tuft: PSNR {p:.2} dB against 16 samples a pixel");
    assert!(p >= 25.0, "PSNR {p:.2} dB");
}

#[test]
fn wireframes_match_the_preview() {
    let Some(gpu) = gpu() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-screenshots");
    std::fs::create_dir_all(&out).expect("a folder for the screenshots");
    for name in ["flowering-stem", "daylily"] {
        let (scene, _) = scene(&root.join(name));
        let (preview, shot) = pair(&gpu, &scene, 2, true);
        let (_, filled) = pair(&gpu, &scene, 2, false);
        shot.save(out.join(format!("{name}-wireframe-view.png")))
            .unwrap();
        let p = sprig_preview::psnr(&preview, &shot).expect("equal sizes");
        let (edges, faces) = (
            covered(&shot, scene.background),
            covered(&filled, scene.background),
        );
        eprintln!("{name} wireframe: PSNR {p:.2} dB, {edges} pixels drawn ({faces} filled)");
        assert!(p >= MIN_PSNR, "{name}: PSNR {p:.2} dB");
        // Edges, not faces: the background shows between them.
        assert!(
            edges > 100 && edges < faces,
            "{name}: {edges} vs {faces} pixels"
        );
    }
}

#[test]
fn impossible_sizes_are_errors_not_panics() {
    let Some(gpu) = gpu() else { return };
    let scene = Scene::default();
    let shot = |width, height, supersample| {
        sprig_viewer::screenshot(
            &gpu,
            &scene,
            &sprig_viewer::Options {
                width,
                height,
                supersample,
                ..Default::default()
            },
            sprig_viewer::Look::Preview,
        )
    };
    let e = shot(100, 100, 0).unwrap_err().to_string();
    assert!(e.contains("1 to 4"), "{e}");
    let e = shot(16384, 16384, 4).unwrap_err().to_string();
    assert!(e.contains("64.0 GiB"), "{e}");
    // Beyond any GPU's texture size (within the sample budget).
    let e = shot(16384, 100, 4).unwrap_err().to_string();
    assert!(e.contains("pixels along each side"), "{e}");
    // An empty scene is the background.
    let img = shot(8, 8, 1).unwrap();
    assert_eq!(covered(&img, scene.background), 0);
}
