//! End-to-end: material modules (thesis Ch. 4) through `sprig materials`, `render` and
//! `preview`, and their errors at the module's place in the L-system file.

mod common;

use common::{root, scratch, sprig, stderr};
use std::path::Path;

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn algorithm_1_makes_a_material_per_step_for_each_renderer() {
    let o = sprig(&["materials", "examples/gradient-cylinder"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.starts_with("# 101 materials for SPRIG from 101 material modules"),
        "{out}"
    );
    // The first step is green, the last red; the GL modules are skipped for SPRIG.
    assert!(out.contains("\"diffuse\" 0 1 0\n"), "{out}");
    assert!(out.contains("\"diffuse\" 1 0 0\n"), "{out}");
    assert!(!out.contains("\"coefficient\" 0\n"));
    assert!(text(&o.stderr).contains("skipped for SPRIG"));
    let gl = sprig(&[
        "materials",
        "examples/gradient-cylinder",
        "--renderer",
        "OPENGL",
        "-v",
    ]);
    assert!(gl.status.success());
    assert!(text(&gl.stdout).starts_with("# 202 materials for OPENGL"));
}

fn mean_rgb(img: &image::RgbImage, y0: u32, y1: u32) -> [f64; 3] {
    let mut s = [0.0f64; 3];
    let mut n = 0.0f64;
    for y in y0..y1 {
        for x in 0..img.width() {
            let p = img.get_pixel(x, y);
            if p[0] as u32 + p[1] as u32 > 40 {
                for k in 0..3 {
                    s[k] += p[k] as f64;
                }
                n += 1.0;
            }
        }
    }
    s.map(|v| v / n.max(1.0))
}

#[test]
fn the_gradient_cylinder_goes_from_green_to_red_in_both_renderers() {
    let d = scratch("materials-gradient");
    for (cmd, file) in [("render", "sprig.png"), ("preview", "gl.png")] {
        let out = d.join(file);
        let mut args = vec![
            cmd,
            "examples/gradient-cylinder",
            "-o",
            out.to_str().unwrap(),
            "--size",
            "120x120",
        ];
        if cmd == "render" {
            args.extend(["--spp", "8"]);
        }
        let o = sprig(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let img = image::open(&out).unwrap().to_rgb8();
        // The cylinder stands upright: its lower part green, its upper part red.
        let (low, high) = (mean_rgb(&img, 70, 85), mean_rgb(&img, 35, 50));
        assert!(low[1] > low[0] * 1.5, "{cmd}: low {low:?}");
        assert!(
            high[0] - high[1] > low[0] - low[1] + 60.0,
            "{cmd}: high {high:?}, low {low:?}"
        );
    }
}

fn model(d: &Path, production: &str) {
    std::fs::write(
        d.join("m.l"),
        format!("Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> {production} F\nendlsystem\n"),
    )
    .unwrap();
    std::fs::write(d.join("m.v"), "material modules: on\n").unwrap();
}

#[test]
fn material_module_errors_name_the_module_in_the_file() {
    let d = scratch("materials-errors");
    for (production, says) in [
        ("@Mt(\"marble\", 1)", "unknown shader `marble`"),
        (
            "@Mt(\"lambert\", 1, 0, 0, 5)",
            "too many values for `lambert`",
        ),
        (
            "@Mt(\"phong\", 0,0,0, 1,1,1, 0,0,0, \"x\")",
            "the string \"x\" is given where the float `coefficient`",
        ),
        (
            "@Mt(\"material\", \"%m\", \"%m\") @Ms(\"lambert\")",
            "without a sub-material module",
        ),
        ("@Mt(\"lambert\", \"%d\")", "material table"),
        (
            "@Mt(\"phong\", colour = (1, 0, 0))",
            "no parameter `colour`",
        ),
        ("@Mt(\"outline\", 0)", "`width` of `outline` is 0"),
        (
            "@Mt(\"parallel_veins\", 0)",
            "`veins` of `parallel_veins` is 0",
        ),
        (
            "@Mt(\"parallel_veins\", 10000000)",
            "`veins` of `parallel_veins` is 10000000; it takes 1 to 10000",
        ),
        (
            "@Mt(\"parallel_veins\", 10, -0.01)",
            "`vein_width` of `parallel_veins` is -0.01",
        ),
        (
            "@Mt(\"parallel_veins\", 1000, 0.01, 1.6, 20, 9)",
            "`branchings` of `parallel_veins` is 9",
        ),
        (
            "@Mt(\"outline\", 0.1, \"leafWidth.func\")",
            "width function `leafWidth.func` is not in the model's folder",
        ),
    ] {
        model(&d, production);
        let o = sprig(&["materials", d.join("m.l").to_str().unwrap()]);
        assert!(!o.status.success(), "{production}");
        let e = text(&o.stderr);
        assert!(e.contains(says), "{production}: {e}");
        // At the shader name's literal: line 4, column 11 (after `A --> @Mt(`).
        assert!(e.contains("m.l:4:11"), "{production}: {e}");
        assert!(!e.contains("panicked"));
    }
}

#[test]
fn named_arguments_and_repeated_materials_are_stored_once() {
    let d = scratch("materials-named");
    std::fs::write(
        d.join("m.l"),
        "Lsystem: 1\nderivation length: 3\nAxiom: A\nA --> A A\nhomomorphism\nA --> @Mt(\"phong\", diffuse = (0.2, 0.6, 0.1), coefficient = 30) F\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(d.join("m.v"), "material modules: on\n").unwrap();
    let o = sprig(&["materials", d.join("m.l").to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.starts_with("# 1 material for SPRIG from 8 material modules (1 nodes stored)"),
        "{out}"
    );
    assert!(
        out.contains("\"diffuse\" 0.2 0.6 0.1") && out.contains("\"coefficient\" 30"),
        "{out}"
    );
}

#[test]
fn material_functions_read_the_material_table() {
    let d = scratch("materials-functions");
    // Record 1: opaque, ambient 25, diffuse 128, no emission, specular 255, shininess 20.
    std::fs::write(
        d.join("t.mat"),
        [
            1u8, 0, 25, 25, 25, 128, 128, 128, 0, 0, 0, 255, 255, 255, 20,
        ],
    )
    .unwrap();
    std::fs::write(
        d.join("a.l"),
        "Lsystem: 1\nderivation length: 1\nStart: { printf(\"%g %g %g %g\\n\", ambR(1), difG(1), spcB(1), coef(1)); }\nAxiom: A\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(
        d.join("specifications"),
        "model:\n\tgenerate:\n\t\tcpfg -M t.mat a.l\n",
    )
    .unwrap();
    let o = sprig(&["derive", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // printf's text goes out with the string (stdout).
    let all = text(&o.stdout) + &text(&o.stderr);
    assert!(all.contains("0.0980392 0.501961 1 20"), "{all}");
}

#[test]
fn the_lupine_leaf_production_prints_the_material_of_figure_4_8() {
    let d = scratch("materials-lupine");
    // Material 1: specular 0.18 0.27 0.15 (bytes 46 69 38), read by "%s".
    std::fs::write(
        d.join("l.mat"),
        [1u8, 0, 0, 0, 0, 128, 128, 128, 0, 0, 0, 46, 69, 38, 20],
    )
    .unwrap();
    std::fs::write(
        d.join("l.l"),
        "Lsystem: 1\nderivation length: 1\nAxiom: ;(1) Leaf(0.056)\n\
         Leaf(relativeDistance) : 0 <= relativeDistance && relativeDistance <= 1 {\n\
         \tr = 0.663296; g = 0.708069; b = 0.079677;\n\
         \tbumpiness = 2.3 - 2 * relativeDistance;\n\
         \tcoefficient = 20 - relativeDistance * 18;\n\
         \tspecular_scale = 0.2 + 0.8 * relativeDistance; } -->\n\
         \t@Mt(\"material\", \"%m\", \"%m\")\n\
         \t\t@Ms(\"bumpmap\", \"%m\", \"%m\")\n\
         \t\t\t@Ms(\"texture_bumpmap_normal\", \"bumpy.png\", 3, bumpiness, 1)\n\
         \t\t\t@Ms(\"phong\", 0,0,0, r,g,b, \"%s\", coefficient, specular_scale)\n\
         \t\t@Ms(\"shadow_scale\", 0.2, 0.25, 0.2) F\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(d.join("l.v"), "material modules: on\n").unwrap();
    std::fs::write(
        d.join("specifications"),
        "model:\n\tgenerate:\n\t\tcpfg -M l.mat l.l l.v\n",
    )
    .unwrap();
    let o = sprig(&["materials", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    for want in [
        "\"surface\" \"bumpmap\" {",
        "\"bump_scale\" 2.188",
        "\"coefficient\" 18.992",
        "\"specular_scale\" 0.2448",
        "\"scale\" 0.2 0.25 0.2",
    ] {
        assert!(out.contains(want), "{want} in\n{out}");
    }
    // "%s" gives what the table holds (46 69 38 of 255: 0.18 0.27 0.149 to the digits
    // the bytes carry), marked as the display-referred colour it is; not linearized.
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("\"specular\""))
        .unwrap_or_default();
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .take(3)
        .filter_map(|x| x.parse().ok())
        .collect();
    assert_eq!(v.len(), 3, "{line}");
    for (got, want) in v.iter().zip([0.18, 0.27, 0.149]) {
        assert!((got - want).abs() < 0.001, "{line}");
    }
    assert!(line.ends_with("/* sRGB */"), "{line}");
}

#[test]
fn the_lupine_example_gives_each_leaf_its_own_shade_tree() {
    let o = sprig(&["materials", "examples/lupine-leaves"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.starts_with("# 10 materials for SPRIG from 10 material modules"),
        "{out}"
    );
    // Bumpiness 2.3 − 2d from the lowest leaf (d = 0) to the highest (d = 1).
    assert!(
        out.contains("\"bump_scale\" 2.3\n") && out.contains("\"bump_scale\" 0.3"),
        "{out}"
    );
    assert_eq!(out.matches("\"shadow\" \"shadow_scale\"").count(), 10);
}

#[test]
fn set_overrides_a_shader_parameter_and_bad_ones_are_clear_errors() {
    let o = sprig(&[
        "materials",
        "examples/poppy",
        "--set",
        "leaf_bdf.cone_angle=0",
        "--set",
        "leaf_bdf.translucency=0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("\"cone_angle\" 0\n"), "{out}");
    assert!(out.contains("\"translucency\" 0.5\n"), "{out}");
    assert!(!out.contains("\"cone_angle\" 8\n"), "{out}");
    let bad = sprig(&["materials", "examples/poppy", "--set", "leaf_bdf.fuzz=1"]);
    assert!(!bad.status.success());
    let e = text(&bad.stderr);
    assert!(e.contains("`leaf_bdf` has no parameter `fuzz`"), "{e}");
}

#[test]
fn the_translucency_examples_render() {
    let d = scratch("translucency-examples");
    for (model, extra) in [
        ("examples/poppy", "--sun=0.25,0.5,-1"),
        ("examples/backlit-leaf", "--no-sky"),
    ] {
        let out = d.join("x.png");
        let o = sprig(&[
            "render",
            model,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "48x48",
            "--spp",
            "2",
            extra,
        ]);
        assert!(o.status.success(), "{model}: {}", text(&o.stderr));
        // No warnings: the examples' leaf BDFs give back at most what they receive.
        assert!(
            !text(&o.stderr).contains("warning"),
            "{model}: {}",
            text(&o.stderr)
        );
        let img = image::open(&out).unwrap().to_rgb8();
        assert!(
            img.pixels().any(|p| p[0] > 40 || p[1] > 40),
            "{model}: black image"
        );
    }
}

#[test]
fn a_leaf_giving_back_more_than_it_receives_is_warned_about() {
    let d = scratch("materials-leaf-energy");
    let render = |production: &str| {
        model(&d, production);
        let out = d.join("m.png");
        let o = sprig(&[
            "render",
            d.join("m.l").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "16x16",
            "--spp",
            "1",
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stderr)
    };
    let e = render("@Mt(\"leaf_bdf\", diffuse = (0.9, 0.9, 0.9), translucency = 1)");
    assert!(
        e.contains("reflectance plus transmittance is") && e.contains("scales it down to 1"),
        "{e}"
    );
    // The defaults (measured green-leaf optics) are fine.
    let e = render("@Mt(\"leaf_bdf\")");
    assert!(!e.contains("reflectance plus transmittance"), "{e}");
}

#[test]
fn the_daylily_builds_figure_6_9s_tree_and_renders_its_rims_and_veins() {
    let o = sprig(&["materials", "examples/daylily"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.starts_with("# 9 materials for SPRIG"), "{out}");
    for want in [
        "\"weight\" \"outline\" {",
        "\"a\" \"transmission\" {",
        "\"b\" \"leaf_bdf\" {",
        "\"weight\" \"parallel_veins\" {",
        "\"width_decay\" 1.6",
        "\"shadow\" \"shadow_scale\" {",
    ] {
        assert!(out.contains(want), "{want} in\n{out}");
    }
    // Every leaf's pattern has its own seed (the module's place in the string).
    let seeds: std::collections::BTreeSet<&str> =
        out.lines().filter(|l| l.contains("\"seed\"")).collect();
    assert_eq!(seeds.len(), 9, "{out}");
    let d = scratch("daylily-render");
    let png = d.join("d.png");
    let r = sprig(&[
        "render",
        "examples/daylily",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "48x48",
        "--spp",
        "2",
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(
        !text(&r.stderr).contains("not available"),
        "{}",
        text(&r.stderr)
    );
}

/// The RMSE of two PNGs (0..1 per channel).
fn rmse(a: &Path, b: &Path) -> f64 {
    let (a, b) = (
        image::open(a).unwrap().to_rgb8(),
        image::open(b).unwrap().to_rgb8(),
    );
    let n = a.as_raw().len() as f64;
    let sum: f64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| ((*x as f64 - *y as f64) / 255.0).powi(2))
        .sum();
    (sum / n).sqrt()
}

#[test]
fn veins_averaged_over_the_footprint_halve_the_error_at_16_spp() {
    // A blade 1.5 wide with 40 veins thinner than a pixel, seen from 12 units away.
    let d = scratch("veins-aa");
    for f in ["leaf.con", "space.png"] {
        std::fs::copy(common::root().join("examples/daylily").join(f), d.join(f)).unwrap();
    }
    std::fs::write(
        d.join("aa.l"),
        "Lsystem: 1\nderivation length: 1\nAxiom: @Tx(1) @Mt(\"lambert\", \"%m\") \
         @Ms(\"blend\", \"%m\", 0.9, 0.95, 0.6, 0.1, 0.3, 0.05) \
         @Ms(\"parallel_veins\", 40, 0.006, 1, 20, 0, 0, jitter = 0.3, seed = 3) \
         @#(1) !(1.5) @Gs f(2) @Gc(2) f(2) @Gc(2) f(2) @Gc(2) @Ge(2)\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(
        d.join("aa.v"),
        "material modules: on\ncontour: 1 leaf.con\ntexture: F: space.png I: T: 1\n\
         line style: cylinder\ncontour sides: 12\nviewpoint: -12,3,0\n\
         view reference point: 0,3,0\nprojection: perspective\nviewing angle: 30\n\
         background color: 0 0 0\nlight: V: -1 0.3 0 D: 1 1 1\n",
    )
    .unwrap();
    std::fs::write(
        d.join("specifications"),
        "aa.l\naa.v\nmodel:\n\tgenerate:\n\t\tcpfg aa.l aa.v\n",
    )
    .unwrap();
    let render = |name: &str, spp: &str, filter: bool| {
        let out = d.join(name);
        let mut args = vec![
            "render",
            d.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "64x64",
            "--spp",
            spp,
            "--direct",
            "--no-sky",
        ];
        if !filter {
            args.push("--no-texture-filter");
        }
        let o = sprig(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        out
    };
    let reference = render("ref.png", "512", false);
    let filtered = rmse(&reference, &render("f16.png", "16", true));
    let point = rmse(&reference, &render("p16.png", "16", false));
    // Measured: 0.0046 filtered, 0.0188 point-sampled.
    assert!(
        filtered > 0.0 && filtered <= 0.5 * point,
        "filtered {filtered}, point {point}"
    );
}

/// A view file's `shader:` file is found whichever way the model folder is named: by a
/// relative path, an absolute one, or `.` (it was joined to the folder twice).
#[test]
fn a_shader_file_is_found_from_a_relative_model_path() {
    let dir = scratch("relative-shader");
    let model = dir.join("m");
    std::fs::create_dir_all(&model).unwrap();
    for entry in std::fs::read_dir(root().join("examples/leaf-textures")).unwrap() {
        let p = entry.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, model.join(p.file_name().unwrap())).unwrap();
        }
    }
    std::fs::copy(
        root().join("crates/material/src/default.shaders"),
        model.join("own.shaders"),
    )
    .unwrap();
    let view = std::fs::read_dir(&model)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "v"))
        .unwrap();
    let mut text = std::fs::read_to_string(&view).unwrap();
    text.push_str("\nshader: own.shaders\n");
    std::fs::write(&view, text).unwrap();
    let abs = model.to_str().unwrap().to_string();
    for (cwd, name) in [(&dir, "m"), (&model, "."), (&dir, abs.as_str())] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_sprig"))
            .args(["materials", name])
            .current_dir(cwd)
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
}
