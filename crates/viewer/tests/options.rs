//! `sprig-view` takes the model options of `sprig`'s commands (`sprig_model::command_line`):
//! limits, colormaps and `--set` reach the loading as they do for `sprig render`.

use std::path::Path;
use std::process::Command;

/// A traced 8×8 screenshot of `model` (no GPU needed) with `extra` options: whether it
/// succeeded, and its stderr.
fn traced(model: &str, extra: &[&str]) -> (bool, String) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-options.png");
    let o = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(model)
        .arg("--screenshot")
        .arg(&out)
        .args(["--trace", "1", "--size", "8x8"])
        .args(extra)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .output()
        .expect("sprig-view runs");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn the_model_options_reach_the_loading() {
    // A memory limit the canopy outgrows stops it.
    let (ok, err) = traced("examples/canopy", &["--max-memory", "1K"]);
    assert!(!ok, "{err}");
    assert!(err.contains("--max-memory"), "{err}");
    // A missing colormap is the warning `sprig` gives, and the screenshot is still drawn.
    let (ok, err) = traced("examples/flowering-stem", &["-m", "no-such.map"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("colormap") && err.contains("does not exist"),
        "{err}"
    );
    // `--set` where the view file has material modules off: `sprig`'s warning.
    let (ok, err) = traced("examples/flowering-stem", &["--set", "phong.shininess=5"]);
    assert!(ok, "{err}");
    assert!(err.contains("--set has no effect"), "{err}");
}
