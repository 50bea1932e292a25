//! `sprig-view` takes the model options of `sprig`'s commands (`sprig_model::command_line`):
//! limits, colormaps and `--set` reach the loading as they do for `sprig render`.

use std::path::Path;
use std::process::Command;

fn sprig_view(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .output()
        .expect("sprig-view runs")
}

#[test]
fn the_model_options_reach_the_loading() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-options.png");
    let out = out.to_str().expect("a UTF-8 path");
    // The traced screenshot needs no GPU. A memory limit the canopy outgrows stops it.
    let o = sprig_view(&[
        "examples/canopy",
        "--screenshot",
        out,
        "--trace",
        "1",
        "--size",
        "8x8",
        "--max-memory",
        "1K",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("--max-memory"), "{err}");
    // A missing colormap is the warning `sprig` gives, and the screenshot is still drawn.
    let o = sprig_view(&[
        "examples/flowering-stem",
        "--screenshot",
        out,
        "--trace",
        "1",
        "--size",
        "8x8",
        "-m",
        "no-such.map",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("colormap") && err.contains("does not exist"),
        "{err}"
    );
    // `--set` where the view file has material modules off: `sprig`'s warning.
    let o = sprig_view(&[
        "examples/flowering-stem",
        "--screenshot",
        out,
        "--trace",
        "1",
        "--size",
        "8x8",
        "--set",
        "phong.shininess=5",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("--set has no effect"), "{err}");
}
