//! End-to-end: `sprig render` and `sprig export` on the bundled examples.

mod common;

use common::{scratch, sprig, stderr};

fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

#[test]
fn render_writes_a_lit_plant_as_png_and_exr() {
    let d = scratch("render-png-exr");
    let (png, exr) = (d.join("plant.png"), d.join("plant.exr"));
    let o = sprig(&[
        "render",
        "examples/flowering-stem",
        "-o",
        path(&png),
        "--exr",
        path(&exr),
        "--size",
        "96x80",
        "--spp",
        "8",
        "--accel",
        "bvh",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("8 samples per pixel"), "{}", stderr(&o));
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(img.dimensions(), (96, 80));
    // The sky-blue background and a green plant: some pixels are clearly greener than
    // the background corner.
    let bg = *img.get_pixel(0, 0);
    assert!(bg[2] > bg[1] && bg[2] > 150, "background {bg:?}");
    let green = img
        .pixels()
        .filter(|p| p[1] as i32 > p[0] as i32 + 30 && p[1] as i32 > p[2] as i32 + 10)
        .count();
    assert!(green > 50, "{green} green pixels");
    let linear = exr::prelude::read_first_rgba_layer_from_file(
        &exr,
        |size, _| {
            let (w, h) = (size.width(), size.height());
            (w, h, vec![0.0; 3 * w * h])
        },
        // Blocks may be decoded in any order: each pixel goes where it belongs.
        |(w, _, px): &mut (usize, usize, Vec<f32>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            let i = 3 * (pos.y() * *w + pos.x());
            px[i..i + 3].copy_from_slice(&[r, g, b]);
        },
    )
    .expect("an EXR");
    let (w, h, px) = &linear.layer_data.channel_data.pixels;
    assert_eq!((*w, *h), (96, 80));
    assert!(px.iter().all(|c| c.is_finite() && *c >= 0.0));
    // Linear radiance: the background's blue is brighter than its red.
    assert!(px[2] > px[0]);
}

#[test]
fn the_same_seed_gives_the_same_image_on_one_or_two_threads() {
    let d = scratch("render-threads");
    let mut images = Vec::new();
    for threads in ["1", "2"] {
        let out = d.join(format!("t{threads}.png"));
        let o = sprig(&[
            "render",
            "examples/flowering-stem",
            "-o",
            path(&out),
            "--size",
            "48x48",
            "--spp",
            "4",
            "--seed",
            "9",
            "--threads",
            threads,
            "-q",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        images.push(image::open(&out).expect("a PNG").to_rgb8().into_raw());
    }
    assert_eq!(images[0], images[1]);
}

#[test]
fn a_time_limit_still_writes_the_image_and_says_how_many_samples_it_holds() {
    let d = scratch("render-time-limit");
    let out = d.join("partial.png");
    let o = sprig(&[
        "render",
        "examples/flowering-stem",
        "-o",
        path(&out),
        "--size",
        "32x32",
        "--spp",
        "1000000",
        "--time-limit",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("(time limit)"), "{}", stderr(&o));
    assert!(out.exists());
}

#[test]
fn bad_render_options_are_clear_errors() {
    for (args, says) in [
        (vec!["--sky", "1,2"], "three numbers"),
        (vec!["--spp", "0"], "--spp"),
        (
            vec!["--direct", "--ambient", "0.1,0.1,0.1"],
            "exclude each other",
        ),
        (vec!["--accel", "optix"], "backend"),
        (vec!["--sun", "0,0,0"], "the direction is zero"),
        (
            vec!["--sun-size", "0"],
            "--sun-size: the sun's angular diameter",
        ),
        (
            vec!["--clamp-indirect=-1"],
            "--clamp-indirect: the indirect clamp",
        ),
        (vec!["--ground", "1,-1,1"], "no negative components"),
        (vec!["--sky-photo", "sky.png:-1"], "scale is a number"),
        (vec!["--time-limit", "inf"], "number of seconds"),
        (vec!["--exposure", "nan"], "the exposure is a number"),
        (vec!["--size", "0x10"], "1 to 16384 pixels"),
        (vec!["-m", "12=x.map"], "the map number is 1 to 11"),
        (vec!["--set", "leaf_bdf"], "SHADER.PARAM=VALUE"),
    ] {
        let mut a = vec!["render", "examples/flowering-stem", "-o", "/dev/null"];
        a.extend(args);
        let o = sprig(&a);
        assert!(!o.status.success(), "{a:?}");
        let e = stderr(&o);
        assert!(e.contains(says), "{a:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

#[test]
fn export_writes_a_mitsuba_scene_with_ply_meshes() {
    let d = scratch("export-mitsuba");
    let xml = d.join("scene.xml");
    let o = sprig(&[
        "export",
        "examples/flowering-stem",
        "-o",
        path(&xml),
        "--sky",
        "uniform:0.2,0.24,0.32",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&xml).expect("the XML");
    assert!(text.starts_with("<scene version=\"3.0.0\">"));
    assert!(text.contains("<integrator type=\"path\">"));
    assert!(text.contains("type=\"ply\""));
    assert!(text.contains("<emitter type=\"constant\">"), "{text}");
    // Every mesh the XML names exists, and their faces add up to the scene's triangles.
    let mut faces = 0;
    for name in text.split("filename\" value=\"").skip(1) {
        let file = &name[..name.find('"').expect("a closing quote")];
        if !file.ends_with(".ply") {
            continue;
        }
        let bytes = std::fs::read(d.join(file)).expect("the PLY file");
        let head = String::from_utf8_lossy(&bytes[..bytes.len().min(400)]).into_owned();
        assert!(head.starts_with("ply\nformat binary_little_endian"));
        let n: usize = head
            .split("element face ")
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .and_then(|s| s.parse().ok())
            .expect("a face count");
        faces += n;
    }
    assert_eq!(faces, 3952);
}

/// Mitsuba scenes carry baked textures (as EXR bitmaps) for materials that vary over
/// texture space, and Phong materials as `roughplastic`.
#[test]
fn export_writes_textures_and_rough_plastic_for_mitsuba() {
    let d = scratch("export-mitsuba-textures");
    let xml = d.join("leaves.xml");
    let o = sprig(&["export", "examples/leaf-textures", "-o", path(&xml)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&xml).expect("the XML");
    let bitmaps: Vec<&str> = text
        .split("<texture type=\"bitmap\" name=\"reflectance\"><string name=\"filename\" value=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(bitmaps.len() >= 5, "{text}");
    for b in bitmaps {
        assert!(b.ends_with(".exr") && d.join(b).is_file(), "{b}");
    }
    // The rims' transparency (fuzzy, 6°) as a mask whose opacity is baked: below 1 on
    // the rim, 1 in the blade's middle; and said to be approximated.
    assert!(stderr(&o).contains("`mask`"), "{}", stderr(&o));
    let opacity = text
        .split("<texture type=\"bitmap\" name=\"opacity\"><string name=\"filename\" value=\"")
        .nth(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .expect("a baked opacity");
    let map = exr::prelude::read_first_rgba_layer_from_file(
        d.join(opacity),
        |size, _| (size.width(), vec![0.0; size.width() * size.height()]),
        // Blocks may be decoded in any order: each pixel goes where it belongs.
        |(w, px): &mut (usize, Vec<f32>), pos, (r, _g, _b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = r
        },
    )
    .expect("an EXR");
    let (w, px) = &map.layer_data.channel_data.pixels;
    let at = |u: f32, v: f32| px[(v * *w as f32) as usize * w + (u * *w as f32) as usize];
    assert!((at(0.5, 0.5) - 1.0).abs() < 1e-6, "{}", at(0.5, 0.5));
    assert!(px.iter().any(|&o| o < 0.7), "no rim");
    // A leaf without transparency gets no mask.
    let xml = d.join("backlit.xml");
    let o = sprig(&["export", "examples/backlit-leaf", "-o", path(&xml)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!std::fs::read_to_string(&xml).unwrap().contains("mask"));
    let xml = d.join("lupine.xml");
    let o = sprig(&["export", "examples/lupine-leaves", "-o", path(&xml)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&xml).expect("the XML");
    assert!(text.contains("<bsdf type=\"roughplastic\">"), "{text}");
    assert!(stderr(&o).contains("roughplastic"), "{}", stderr(&o));
}

/// Ctrl-C during a render stops it and still writes what it computed (issue 16's check).
#[cfg(unix)]
#[test]
fn an_interrupted_render_keeps_its_samples() {
    use std::io::{BufRead, BufReader, Read};
    use std::process::{Command, Stdio};
    let d = scratch("render-interrupted");
    let (png, exr) = (d.join("partial.png"), d.join("partial.exr"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_sprig"))
        .args(["render", "examples/flowering-stem", "-o", path(&png)])
        .args(["--exr", path(&exr), "--size", "48x48", "--spp", "1000000"])
        .current_dir(common::root())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sprig runs");
    let mut err = BufReader::new(child.stderr.take().expect("stderr is piped"));
    // The scene is built (its statistics line) before the render starts and Ctrl-C is
    // caught; give the render a moment to finish a pass or two.
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        if err.read_line(&mut line).expect("stderr reads") == 0 {
            panic!("sprig ended before rendering: {seen}");
        }
        seen += &line;
        if line.contains("built in") {
            break;
        }
    }
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    err.read_to_string(&mut seen).expect("stderr reads");
    let status = child.wait().expect("sprig ends");
    assert!(status.success(), "{status}: {seen}");
    assert!(seen.contains("(interrupted)"), "{seen}");
    let held: u32 = seen
        .split(" samples per pixel")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no sample count in: {seen}"));
    assert!(held > 0 && held < 1_000_000, "{seen}");
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(img.dimensions(), (48, 48));
    assert!(exr.exists());
}
