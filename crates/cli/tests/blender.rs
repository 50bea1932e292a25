//! glTF files as Blender sees them (issue 14), where PyPI's `bpy` is installed: Blender's
//! own importer finds the triangles, materials and hairs sprig wrote, and a translucent
//! leaf (KHR_materials_diffuse_transmission, read by `scripts/blender/`'s add-on)
//! rendered with Cycles is brighter lit from behind than from the front, as in sprig.
//! `.ci/run` installs `bpy` (1 GB, Python 3.11 only) into `target/bpy-venv` where it
//! can; elsewhere set `SPRIG_BPY_PYTHON` to a Python with `bpy`, or the tests skip with
//! a message.

mod common;

use common::{root, scratch, sprig, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A Python that imports `bpy`, if there is one.
fn blender_python() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("SPRIG_BPY_PYTHON").map(PathBuf::from),
        Some(root().join("target/bpy-venv/bin/python")),
    ];
    let found = candidates.into_iter().flatten().find(|p| {
        Command::new(p)
            .args(["-c", "import bpy"])
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if found.is_none() {
        eprintln!("skipped: no Python with `bpy` (set SPRIG_BPY_PYTHON or make target/bpy-venv)");
    }
    found
}

/// `scripts/blender-check.py FILE [EXTRA…]`'s report.
fn blender_check(python: &Path, file: &Path, extra: &[&str]) -> Value {
    let o = Command::new(python)
        .arg(root().join("scripts/blender-check.py"))
        .arg(file)
        .args(extra)
        .output()
        .expect("python runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}\n{}", out, stderr(&o));
    let last = out
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .expect("a report");
    serde_json::from_str(last).expect("JSON")
}

/// `sprig export` to glTF; its triangles, materials and hairs.
fn export(model: &str, out: &Path) -> [u64; 3] {
    let o = sprig(&[
        "export",
        model,
        "-o",
        &out.to_string_lossy(),
        "--bake-size",
        "32",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let summary = e.lines().last().unwrap_or_default();
    let count = |what: &str| -> u64 {
        let words: Vec<&str> = summary.split([' ', ',']).collect();
        let i = words.iter().position(|w| *w == what).expect(what);
        words[i - 1].parse().expect(what)
    };
    [count("triangles"), count("materials"), count("hairs")]
}

#[test]
fn blender_imports_the_same_triangles_materials_and_hairs() {
    let Some(python) = blender_python() else {
        return;
    };
    let dir = scratch("blender-counts");
    for name in [
        "backlit-leaf",
        "flowering-stem",
        "lupine-leaves",
        "poplar",
        "hair-tuft",
    ] {
        let glb = dir.join(format!("{name}.glb"));
        let [triangles, materials, hairs] = export(&format!("examples/{name}"), &glb);
        let b = blender_check(&python, &glb, &[]);
        assert_eq!(b["materials"].as_u64(), Some(materials), "{name}: {b}");
        if hairs == 0 {
            assert_eq!(b["triangles"].as_u64(), Some(triangles), "{name}: {b}");
        } else {
            // Each hair is an instance of a tube (EXT_mesh_gpu_instancing), which
            // Blender makes an object of; the tubes' triangles come on top.
            let meshes = b["meshes"].as_u64().unwrap_or(0);
            assert!(meshes > hairs && meshes <= hairs + 4, "{name}: {b}");
            assert!(
                b["triangles"].as_u64().unwrap_or(0) > triangles,
                "{name}: {b}"
            );
        }
        if name == "backlit-leaf" || name == "poplar" {
            assert!(
                b["translucent_materials"].as_u64() >= Some(1),
                "{name}: {b}"
            );
        }
    }
}

/// The mean linear radiance of an EXR.
fn mean_radiance(exr: &Path) -> f64 {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        exr,
        |_, _| Vec::new(),
        |px: &mut Vec<f32>, _, (r, g, b, _a): (f32, f32, f32, f32)| px.extend([r, g, b]),
    )
    .expect("an EXR");
    let px = &image.layer_data.channel_data.pixels;
    px.iter().map(|&c| c as f64).sum::<f64>() / px.len() as f64
}

#[test]
fn a_translucent_leaf_is_brighter_from_behind_in_cycles_as_in_sprig() {
    let Some(python) = blender_python() else {
        return;
    };
    let dir = scratch("blender-backlit");
    let glb = dir.join("leaf.glb");
    export("examples/backlit-leaf", &glb);
    let b = blender_check(&python, &glb, &["--render", "48", "--spp", "16"]);
    let (front, back) = (b["front"].as_f64().unwrap(), b["back"].as_f64().unwrap());
    let n: Vec<f64> = b["normal"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // sprig, lit the same ways: the sun on the side of the leaf's mean normal (where
    // the example's camera is), then behind it.
    let sprig_mean = |sign: f64| {
        let sun = format!("{},{},{}", sign * n[0], sign * n[1], sign * n[2]);
        let exr = dir.join(format!("sprig{sign}.exr"));
        let o = sprig(&[
            "render",
            "examples/backlit-leaf",
            "-o",
            &dir.join("sprig.png").to_string_lossy(),
            "--exr",
            &exr.to_string_lossy(),
            "--size",
            "48x48",
            "--spp",
            "16",
            &format!("--sun={sun}"),
            "--no-sky",
            "--background",
            "0,0,0",
            "-q",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        mean_radiance(&exr)
    };
    let (sprig_front, sprig_back) = (sprig_mean(1.0), sprig_mean(-1.0));
    let (cycles, ours) = (back / front, sprig_back / sprig_front);
    eprintln!("lit from behind ÷ from the front: Cycles {cycles:.3}, sprig {ours:.3}");
    assert!(ours > 1.02, "sprig {sprig_front} {sprig_back}");
    assert!(cycles > 1.02, "Cycles {front} {back}");
    assert!(
        (cycles / ours - 1.0).abs() < 0.1,
        "Cycles {cycles}, sprig {ours}"
    );
}
