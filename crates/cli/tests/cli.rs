//! End-to-end tests: the `sprig` binary on the bundled examples.

mod common;

use common::{root, scratch, sprig, stderr, stdout};

#[test]
fn derives_the_bundled_tree() {
    let o = sprig(&["derive", "examples/monopodial-tree", "--stats"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.starts_with("!(10)F(1)[&(45)!(7.07)F(0.6)[-(45)@v"),
        "{out}"
    );
    // cpfg's line breaking: no line starts a module past 70 counted characters.
    assert!(out.lines().all(|l| l.len() < 120));
    assert!(
        stderr(&o).contains("10 steps, 8175 modules"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn every_bundled_example_derives() {
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let dir = entry.unwrap().path();
        let o = sprig(&["derive", dir.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {}", dir.display(), stderr(&o));
        assert!(!stdout(&o).trim().is_empty(), "{}", dir.display());
    }
}

#[test]
fn steps_seed_and_homomorphism() {
    let o = sprig(&["derive", "examples/bush", "-n", "2", "--homomorphism"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out: String = stdout(&o).split_whitespace().collect();
    assert!(
        out.contains("F(1)") && out.contains("@O(0.6)") && !out.contains('I'),
        "{out}"
    );
    let a = stdout(&sprig(&["derive", "examples/bush", "--seed", "1"]));
    let b = stdout(&sprig(&["derive", "examples/bush", "--seed", "1"]));
    let c = stdout(&sprig(&["derive", "examples/bush", "--seed", "2"]));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn thesis_algorithms_keep_material_and_hair_modules() {
    let o = sprig(&["derive", "examples/gradient-cylinder"]);
    let out: String = stdout(&o).split_whitespace().collect();
    // @Mt("GL", "%a", r, g, 0, s, s, s, "%h"): strings are indices 0, 1, 2 of the file's
    // string literals; red and green change along the cylinder.
    assert!(out.starts_with(";(1)!(40)@Gs@Mt(0,1,0,1,0,"), "{out}");
    assert!(out.contains("@Mt(3,4,0.5,0.5,0,"), "{out}");
    assert!(out.ends_with("f(1)@Gc@Ge"), "{out}");
    let o = sprig(&["derive", "examples/hairy-cylinder"]);
    let out: String = stdout(&o).split_whitespace().collect();
    assert!(out.starts_with("@Gs@Hf(1)@Hl(0.2"), "{out}");
    assert!(out.contains("@Hp(0.5,0.5)"), "{out}");
}

#[test]
fn errors_name_file_line_and_column() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.l");
    std::fs::write(
        &bad,
        "Lsystem: 1\nderivation length: 2\nAxiom: A\nA --> B(x +)\nendlsystem\n",
    )
    .unwrap();
    let o = sprig(&["derive", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("bad.l:4:12: error: expected an expression, found `)`"),
        "{err}"
    );
    assert!(err.contains("A --> B(x +)"), "{err}");
    let o = sprig(&["derive", dir.join("missing.l").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.l"), "{}", stderr(&o));
}

#[test]
fn a_folder_with_several_lsystems_needs_a_name() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-two-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for n in ["a.l", "b.l"] {
        std::fs::write(dir.join(n), "Lsystem: 1\nAxiom: A\nendlsystem\n").unwrap();
    }
    std::fs::write(dir.join("panel.l"), "panel name: x\n").unwrap();
    let o = sprig(&["derive", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("a.l, b.l"), "{}", stderr(&o));
}

#[test]
fn explosions_stop_at_the_limit() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("big.l");
    std::fs::write(
        &f,
        "Lsystem: 1\nderivation length: 64\nAxiom: F\nF --> FF\nendlsystem\n",
    )
    .unwrap();
    let o = sprig(&["derive", f.to_str().unwrap(), "--max-modules", "100000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("100000 modules"), "{}", stderr(&o));
}

#[test]
fn mesh_writes_obj_and_mtl_with_the_material_tables_colours() {
    let dir = scratch("mesh");
    let obj = dir.join("stem.obj");
    let o = sprig(&[
        "mesh",
        "examples/flowering-stem",
        "-o",
        obj.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&obj).unwrap();
    let mtl = std::fs::read_to_string(dir.join("stem.mtl")).unwrap();
    assert!(text.contains("mtllib stem.mtl"));
    let count = |p: &str| text.lines().filter(|l| l.starts_with(p)).count();
    assert!(count("v ") > 1000 && count("vt ") > 1000 && count("vn ") > 1000);
    // Every face names vertices that exist, with uv and normal.
    let (v, vt, vn) = (count("v "), count("vt "), count("vn "));
    for f in text.lines().filter(|l| l.starts_with("f ")) {
        for corner in f.split_whitespace().skip(1) {
            let ids: Vec<usize> = corner.split('/').map(|x| x.parse().unwrap_or(0)).collect();
            assert!(ids[0] >= 1 && ids[0] <= v, "{f}");
            assert!(ids[1] == 0 || ids[1] <= vt, "{f}");
            assert!(ids[2] >= 1 && ids[2] <= vn, "{f}");
        }
    }
    // stem.mat's leaf (material 2): diffuse (50, 140, 40)/255, as linear RGB.
    let lin = |c: f64| ((c / 255.0 + 0.055) / 1.055f64).powf(2.4);
    let want = [lin(50.0), lin(140.0), lin(40.0)];
    let kd = mtl.lines().filter_map(|l| l.strip_prefix("Kd ")).any(|l| {
        let got: Vec<f64> = l.split(' ').filter_map(|x| x.parse().ok()).collect();
        got.len() == 3 && got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6)
    });
    assert!(kd, "{mtl}");
    assert!(stderr(&o).contains("triangles"), "{}", stderr(&o));
}

#[test]
fn preview_matches_the_golden_image() {
    let dir = scratch("preview");
    let png = dir.join("stem.png");
    let o = sprig(&[
        "preview",
        "examples/flowering-stem",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "160x160",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = image::open(&png).unwrap().to_rgb8();
    assert_eq!(got.dimensions(), (160, 160));
    // The background is material 0's emission (225, 232, 240).
    assert_eq!(got.get_pixel(0, 0).0, [225, 232, 240]);
    let golden = image::open(root().join("crates/cli/tests/golden/flowering-stem.png"))
        .unwrap()
        .to_rgb8();
    let p = sprig_preview::psnr(&got, &golden).expect("the golden image's size");
    assert!(p > 35.0, "PSNR against the golden image: {p:.1} dB");
    // Green stem and leaves, pink petals.
    let c = |p: &image::Rgb<u8>| p.0.map(i32::from);
    let green = got
        .pixels()
        .map(c)
        .filter(|p| p[1] > p[0] + 40 && p[1] > p[2] + 40)
        .count();
    let pink = got
        .pixels()
        .map(c)
        .filter(|p| p[0] > 150 && p[0] > p[1] + 50)
        .count();
    assert!(green > 500 && pink > 50, "green {green}, pink {pink}");
}

#[test]
fn preview_options_and_errors() {
    let dir = scratch("options");
    let png = dir.join("wire.png");
    let o = sprig(&[
        "preview",
        "examples/bush",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "64x48",
        "--wireframe",
        "--shading",
        "flat",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(image::open(&png).unwrap().to_rgb8().dimensions(), (64, 48));
    let o = sprig(&["preview", "examples/bush", "-o", "x.png", "--size", "64"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("is not an image size"),
        "{}",
        stderr(&o)
    );
    // A broken contour file is an error naming the file and line.
    let model = dir.join("model");
    std::fs::create_dir_all(&model).unwrap();
    std::fs::write(
        model.join("a.l"),
        "Lsystem: 1\nAxiom: @#(1)@GsF@Ge\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(
        model.join("a.v"),
        "line style: cylinder\ncontour: 1 bad.con\nsurface: s missing.s 1\n",
    )
    .unwrap();
    std::fs::write(
        model.join("bad.con"),
        "cver 1 1\nname: x\npoints: 3 3\ntype: open\n0 0 0 1\nnot a number\n",
    )
    .unwrap();
    let o = sprig(&[
        "mesh",
        model.to_str().unwrap(),
        "-o",
        dir.join("a.obj").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("bad.con:6"), "{}", stderr(&o));
    // Without it, the missing surface file is a warning and the mesh is written.
    std::fs::write(
        model.join("a.v"),
        "line style: cylinder\nsurface: s missing.s 1\n",
    )
    .unwrap();
    let o = sprig(&[
        "mesh",
        model.to_str().unwrap(),
        "-o",
        dir.join("a.obj").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing.s"), "{}", stderr(&o));
}

/// The leaf BDF end to end: the backlit leaf against its golden render (64², 64 spp,
/// built-in BVH). Two seeds differ by about 48 dB; a change to the leaf's optics, lighting
/// or shadows falls far below 40.
#[test]
fn the_backlit_leaf_matches_its_golden_render() {
    let dir = scratch("backlit-leaf");
    let png = dir.join("leaf.png");
    let o = sprig(&[
        "render",
        "examples/backlit-leaf",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "64x64",
        "--spp",
        "64",
        "--accel",
        "bvh",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = image::open(&png).unwrap().to_rgb8();
    let golden = image::open(root().join("crates/cli/tests/golden/backlit-leaf.png"))
        .unwrap()
        .to_rgb8();
    let p = sprig_preview::psnr(&got, &golden).expect("the golden image's size");
    assert!(p > 40.0, "PSNR against the golden render: {p:.1} dB");
}

/// Hostile outputs and options are refused before any work, each with its reason.
#[test]
fn impossible_outputs_and_sizes_are_refused_up_front() {
    let dir = scratch("impossible-outputs");
    let d = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["render", "examples/bush", "-o", d], "it is a folder"),
        (&["preview", "examples/bush", "-o", d], "it is a folder"),
        (
            &["render", "examples/bush", "-o", "/nonexistent-folder/x.png"],
            "there is no folder",
        ),
        (
            &[
                "preview",
                "examples/bush",
                "-o",
                "x.png",
                "--size",
                "16384x16384",
                "--supersample",
                "4",
            ],
            "needs 64.0 GiB",
        ),
        (
            &[
                "render",
                "examples/bush",
                "-o",
                "x.png",
                "--view",
                "/dev/zero",
            ],
            "larger than 256 MiB",
        ),
    ];
    for (args, want) in cases {
        let o = sprig(args);
        assert!(!o.status.success(), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
}

/// A view file that the `specifications` file names but the folder lacks is warned about
/// by every command, not ignored in silence.
#[test]
fn a_missing_view_file_named_by_specifications_is_warned_about() {
    let dir = scratch("missing-view");
    for entry in std::fs::read_dir(root().join("examples/bush")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "l") {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            std::fs::write(
                dir.join("specifications"),
                format!("cpfg {name} missing.v\n"),
            )
            .unwrap();
        }
    }
    let d = dir.to_str().unwrap();
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    for args in [
        vec!["derive", d],
        vec!["preview", d, "-o", png, "--size", "8x8"],
        vec!["render", d, "-o", png, "--size", "8x8", "--spp", "1"],
    ] {
        let o = sprig(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("names the view file `missing.v`, which is not in the folder"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
}
