//! `sprig export` to glTF and OpenUSD end to end (issue 14): every bundled example passes
//! the Khronos glTF-Validator and usd-core's validators (where `.ci/run` installed them),
//! counts survive the round trip, bad output paths are clear errors.

mod common;

use common::{root, scratch, sprig, stderr};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// `sprig export examples/NAME -o OUT [EXTRA…]`, which must succeed; its summary line.
fn export(name: &str, out: &Path, extra: &[&str]) -> String {
    let model = format!("examples/{name}");
    let out = out.to_string_lossy();
    let mut args = vec!["export", model.as_str(), "-o", &out];
    args.extend_from_slice(extra);
    let o = sprig(&args);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    stderr(&o)
}

/// The JSON of a `.glb` or `.gltf`.
fn gltf_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap();
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        assert_eq!(&bytes[16..20], b"JSON");
        bytes[20..20 + len].to_vec()
    } else {
        bytes
    };
    serde_json::from_slice(&text).unwrap()
}

/// Runs the validator on the files, or says why it cannot (None).
fn validate(files: &[std::path::PathBuf]) -> Option<Vec<Value>> {
    let modules = root().join("target/gltf-validator/node_modules");
    if !modules.join("gltf-validator").is_dir() {
        // CI installs it (.ci/run): there a missing validator is a failure, not a skip.
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but the glTF validator is not installed in target/gltf-validator"
        );
        eprintln!(
            "skipped: the glTF validator is not installed (`npm install --prefix target/gltf-validator gltf-validator@2.0.0-dev.3.10`, as .ci/run does)"
        );
        return None;
    }
    let out = Command::new("node")
        .arg(root().join("scripts/gltf-validate.js"))
        .args(files)
        .env("NODE_PATH", &modules)
        .output();
    let Ok(out) = out else {
        eprintln!("skipped: node is not installed");
        return None;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    Some(
        text.lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect(),
    )
}

fn examples() -> Vec<String> {
    let mut examples: Vec<_> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("specifications").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    examples.sort();
    assert!(examples.len() >= 20, "{examples:?}");
    examples
}

/// usd-core's validators on the files (`scripts/usd-validate.py`), or None where
/// usd-core is not installed.
fn validate_usd(files: &[std::path::PathBuf]) -> Option<Vec<Value>> {
    let python = root().join("target/usd-venv/bin/python");
    let has = Command::new(&python)
        .args(["-c", "import pxr.UsdValidation"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but usd-core is not installed in target/usd-venv"
        );
        eprintln!(
            "skipped: usd-core is not installed (`python3 -m venv target/usd-venv && target/usd-venv/bin/pip install usd-core`, as .ci/run does)"
        );
        return None;
    }
    Some(usd_validate_with(&python, files))
}

/// `scripts/usd-validate.py` run by `python`: a report per file.
fn usd_validate_with(python: &Path, files: &[std::path::PathBuf]) -> Vec<Value> {
    let out = Command::new(python)
        .arg(root().join("scripts/usd-validate.py"))
        .args(files)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A Python with PyPI's `bpy`, whose USD has MaterialX (usd-core's has not), if any.
fn blender_python() -> Option<std::path::PathBuf> {
    [
        std::env::var_os("SPRIG_BPY_PYTHON").map(std::path::PathBuf::from),
        Some(root().join("target/bpy-venv/bin/python")),
    ]
    .into_iter()
    .flatten()
    .find(|p| {
        Command::new(p)
            .args(["-c", "import bpy"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// The hairs of an export's summary line (`…, N hairs (…)`).
fn hair_count(summary: &str) -> u64 {
    let before = summary.find(" hairs").expect("a hair count");
    summary[..before]
        .split_whitespace()
        .last()
        .and_then(|n| n.parse().ok())
        .expect("a hair count")
}

/// usd-core's reports: no errors or warnings, a mesh, and a curve per hair sprig made.
fn assert_valid(reports: &[Value], hairs: &[u64]) {
    assert_eq!(reports.len(), hairs.len());
    for (r, n) in reports.iter().zip(hairs) {
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
        assert_eq!(r["hair_curves"].as_u64(), Some(*n), "{r}");
        assert!(r["meshes"].as_u64().unwrap() > 0, "{r}");
    }
}

#[test]
fn every_example_exports_to_usd_that_usd_core_validates() {
    let dir = scratch("usd-examples");
    let mut files = Vec::new();
    let mut hairs = Vec::new();
    for name in examples() {
        let out = dir.join(format!("{name}.usda"));
        let summary = export(&name, &out, &["--bake-size", "32"]);
        assert!(summary.contains("OpenUSD"), "{name}: {summary}");
        hairs.push(hair_count(&summary));
        files.push(out);
    }
    let Some(reports) = validate_usd(&files) else {
        return;
    };
    assert_valid(&reports, &hairs);
    // The hairy examples have hairs: the counts are not all zero.
    assert!(
        hairs.iter().filter(|&&n| n > 1000).count() >= 5,
        "{hairs:?}"
    );
    // Translucent leaves carry a MaterialX standard_surface, which only a USD with
    // MaterialX checks: Blender's, where bpy is installed.
    for name in ["backlit-leaf", "poplar", "trillium"] {
        let text = std::fs::read_to_string(dir.join(format!("{name}.usda"))).unwrap();
        assert!(text.contains("ND_standard_surface_surfaceshader"), "{name}");
        assert!(text.contains("bool inputs:thin_walled = 1"), "{name}");
    }
    let Some(blender) = blender_python() else {
        eprintln!("skipped: the MaterialX check needs bpy (Blender's USD has MaterialX)");
        return;
    };
    let reports = usd_validate_with(&blender, &files);
    assert_eq!(reports.len(), files.len());
    for r in &reports {
        assert_eq!(r["materialx"], true, "{r}");
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
}

/// `.usdc` (the crate file written by hand) for every example: usd-core opens it, its
/// validators pass it, and its layer is the `.usda`'s: both export the same text.
#[test]
fn every_example_exports_to_usdc_that_reads_back_as_its_usda() {
    let dir = scratch("usdc-examples");
    let (mut files, mut hairs) = (Vec::new(), Vec::new());
    for name in examples() {
        let text = dir.join(format!("{name}.usda"));
        let binary = dir.join(format!("{name}.usdc"));
        export(&name, &text, &["--bake-size", "32"]);
        let summary = export(&name, &binary, &["--bake-size", "32"]);
        assert!(summary.contains(": OpenUSD, "), "{name}: {summary}");
        let bytes = std::fs::read(&binary).unwrap();
        assert!(bytes.starts_with(b"PXR-USDC\0\x08\0"), "{name}");
        hairs.push(hair_count(&summary));
        files.push(binary);
    }
    let Some(reports) = validate_usd(&files) else {
        return;
    };
    assert_valid(&reports, &hairs);
    // The same layer: usd-core exports both as the same text.
    let script = "import sys\nfrom pxr import Sdf\nfor b in sys.argv[1:]:\n    \
        a = Sdf.Layer.FindOrOpen(b[:-1] + 'a').ExportToString()\n    \
        print(b, a == Sdf.Layer.FindOrOpen(b).ExportToString())\n";
    let out = Command::new(root().join("target/usd-venv/bin/python"))
        .arg("-c")
        .arg(script)
        .args(&files)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), files.len(), "{text}{}", stderr(&out));
    for line in text.lines() {
        assert!(line.ends_with(" True"), "not the .usda's layer: {line}");
    }
}

#[test]
fn every_example_exports_to_gltf_that_the_validator_passes() {
    let dir = scratch("gltf-examples");
    let mut files = Vec::new();
    let examples = examples();
    for (k, name) in examples.iter().enumerate() {
        // One as `.gltf` + `.bin`, the rest as `.glb`.
        let ext = if k == 0 { "gltf" } else { "glb" };
        let out = dir.join(format!("{name}.{ext}"));
        let summary = export(name, &out, &["--bake-size", "32"]);
        assert!(summary.contains("glTF 2.0"), "{name}: {summary}");
        files.push(out);
    }
    let Some(reports) = validate(&files) else {
        return;
    };
    assert_eq!(reports.len(), files.len());
    for r in &reports {
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
}

/// Triangles of the meshes the nodes place, hair tubes left out, and the hairs the
/// instancing nodes place.
fn counts(j: &Value) -> (u64, u64) {
    let tris = |mesh: &Value| -> u64 {
        mesh["primitives"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["mode"].as_u64().unwrap_or(4) == 4)
            .map(|p| {
                j["accessors"][p["indices"].as_u64().unwrap() as usize]["count"]
                    .as_u64()
                    .unwrap()
                    / 3
            })
            .sum()
    };
    let (mut triangles, mut hairs) = (0, 0);
    for node in j["nodes"].as_array().unwrap() {
        let Some(m) = node["mesh"].as_u64() else {
            continue;
        };
        match node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"].as_u64() {
            Some(a) => hairs += j["accessors"][a as usize]["count"].as_u64().unwrap(),
            None => triangles += tris(&j["meshes"][m as usize]),
        }
    }
    (triangles, hairs)
}

#[test]
fn counts_survive_the_round_trip() {
    let dir = scratch("gltf-counts");
    for name in ["hair-tuft", "lupine-leaves", "backlit-leaf"] {
        let out = dir.join(format!("{name}.glb"));
        let summary = export(name, &out, &[]);
        let obj = dir.join(format!("{name}.obj"));
        let m = sprig(&[
            "mesh",
            &format!("examples/{name}"),
            "-o",
            &obj.to_string_lossy(),
        ]);
        let mesh_summary = stderr(&m);
        let number_before = |s: &str, what: &str| -> u64 {
            let i = s.find(what).unwrap_or_else(|| panic!("`{what}` in {s}"));
            s[..i].split_whitespace().last().unwrap().parse().unwrap()
        };
        let j = gltf_json(&out);
        let (triangles, hairs) = counts(&j);
        assert_eq!(
            triangles,
            number_before(&summary, " triangles"),
            "{summary}"
        );
        assert_eq!(
            hairs,
            number_before(&mesh_summary, " hairs"),
            "{mesh_summary}"
        );
        assert_eq!(hairs, number_before(&summary, " hairs"), "{summary}");
        assert_eq!(
            j["materials"].as_array().unwrap().len() as u64,
            number_before(&summary, " materials")
        );
        // Two-sided surfaces are written once: no more triangles than the scene's.
        assert!(triangles <= number_before(&mesh_summary, " triangles"));
        assert!(triangles > 0);
        assert!(
            j["asset"]["extras"]["lsystem"]
                .as_str()
                .unwrap()
                .contains(name)
        );
        assert!(j["asset"]["extras"]["modules"].as_u64().unwrap() > 0);
    }
}

#[test]
fn translucent_leaves_carry_diffuse_transmission() {
    let dir = scratch("gltf-leaf");
    let out = dir.join("leaf.gltf");
    export("backlit-leaf", &out, &[]);
    assert!(dir.join("leaf.bin").is_file());
    let j = gltf_json(&out);
    let used: Vec<&str> = j["extensionsUsed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    assert!(
        used.contains(&"KHR_materials_diffuse_transmission"),
        "{used:?}"
    );
    let t = j["materials"]
        .as_array()
        .unwrap()
        .iter()
        .find_map(|m| m["extensions"]["KHR_materials_diffuse_transmission"].as_object())
        .expect("a material with diffuse transmission");
    let f = t["diffuseTransmissionFactor"].as_f64().unwrap();
    assert!(f > 0.1 && f <= 1.0, "{f}");
}

#[test]
fn bad_output_paths_are_clear_errors() {
    let o = sprig(&["export", "examples/signal", "-o", "/tmp/plant.fbx"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains(".glb") && e.contains(".obj") && e.contains(".xml"),
        "{e}"
    );
    // Every exporter, one interface: a clear error for a path it cannot write, and its
    // summary where it can.
    let dir = scratch("every-format");
    for (ext, name) in [
        ("obj", "Wavefront OBJ"),
        ("glb", "glTF 2.0"),
        ("gltf", "glTF 2.0"),
        ("usda", "OpenUSD"),
        ("usdc", "OpenUSD"),
        ("usdz", "OpenUSD"),
        ("xml", "Mitsuba 3"),
    ] {
        let bad = format!("/nonexistent-folder/plant.{ext}");
        let o = sprig(&["export", "examples/signal", "-o", &bad]);
        assert!(!o.status.success(), "{ext}");
        let e = stderr(&o);
        assert!(
            e.starts_with("error: cannot")
                && e.contains("/nonexistent-folder/")
                && !e.contains("panicked"),
            "{ext}: {e}"
        );
        let out = dir.join(format!("s.{ext}"));
        let summary = export("signal", &out, &["--bake-size", "8"]);
        assert!(summary.contains(&format!(": {name}, ")), "{ext}: {summary}");
        assert!(out.is_file(), "{ext}");
    }
    assert!(dir.join("s.mtl").is_file());
    assert!(dir.join("s-meshes").is_dir());
}

/// Outlines, parallel veins, venation and image textures are baked into textures (no
/// fallback warnings), in glTF and in USD; `--bake-size 0` falls back with warnings.
#[test]
fn procedural_materials_are_baked() {
    let dir = scratch("gltf-bake");
    let glb = dir.join("leaves.glb");
    let summary = export("leaf-textures", &glb, &["--bake-size", "64"]);
    assert!(!summary.contains("cannot express"), "{summary}");
    let j = gltf_json(&glb);
    let images = j["images"].as_array().map_or(0, Vec::len);
    assert!(images >= 5, "{images} images");
    let textured = j["materials"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["pbrMetallicRoughness"]["baseColorTexture"].is_object())
        .count();
    assert!(textured >= 5, "{textured}");
    let usda = dir.join("leaves.usda");
    export("trillium", &usda, &["--bake-size", "64"]);
    let text = std::fs::read_to_string(&usda).unwrap();
    assert!(text.contains("UsdUVTexture") && text.contains("leaves-textures/"));
    let pngs = std::fs::read_dir(dir.join("leaves-textures"))
        .unwrap()
        .count();
    assert!(pngs >= 1);
    // Bump maps become normal maps.
    let lupine = dir.join("lupine.glb");
    let summary = export("lupine-leaves", &lupine, &["--bake-size", "32"]);
    assert!(!summary.contains("bumpmap"), "{summary}");
    let j = gltf_json(&lupine);
    assert!(
        j["materials"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["normalTexture"].is_object()),
        "a normal map"
    );
    let lupine = dir.join("lupine.usda");
    export("lupine-leaves", &lupine, &["--bake-size", "32"]);
    let text = std::fs::read_to_string(&lupine).unwrap();
    assert!(text.contains("inputs:normal.connect") && text.contains("sourceColorSpace = \"raw\""));
    let summary = export("leaf-textures", &glb, &["--bake-size", "0"]);
    assert!(
        summary.contains("cannot express the `outline` node"),
        "{summary}"
    );
}

/// `.usdz` packages the text and its baked textures (stored, 64-byte aligned), which
/// usd-core's validators, its package rules among them, pass.
#[test]
fn usdz_packages_validate() {
    let dir = scratch("usdz");
    let (mut files, mut hairs) = (Vec::new(), Vec::new());
    for name in ["trillium", "hair-tuft"] {
        let out = dir.join(format!("{name}.usdz"));
        let summary = export(name, &out, &["--bake-size", "32"]);
        assert!(summary.contains("OpenUSD"), "{summary}");
        let before = summary.find(" hairs").expect("a hair count");
        hairs.push(
            summary[..before]
                .split_whitespace()
                .last()
                .unwrap()
                .to_string(),
        );
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.starts_with(b"PK\x03\x04"));
        assert!(!dir.join(format!("{name}.usdz-parts")).exists());
        files.push(out);
    }
    let Some(reports) = validate_usd(&files) else {
        return;
    };
    for r in &reports {
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
    assert_eq!(reports[1]["hair_curves"].to_string(), hairs[1]);
    assert_ne!(hairs[1], "0");
}
