//! Rendering beyond one machine (issue 15): `sprig render --tile K/N` parts merged by
//! `sprig merge` are the one-piece render bit for bit; renders with other seeds merge
//! weighted by their samples.

mod common;

use common::{scratch, sprig, stderr};
use std::path::Path;

fn run(args: &[&str]) -> String {
    let o = sprig(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

/// An EXR's R, G, B and sample channels, as bits.
fn exr(path: &Path) -> (Vec<u32>, Vec<u32>) {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .expect("an EXR");
    let mut rgb = Vec::new();
    let mut samples = Vec::new();
    for c in &image.layer_data.channel_data.list {
        let name = c.name.to_string();
        let values = (0..c.sample_data.len()).map(|i| c.sample_data.value_by_flat_index(i));
        match name.as_str() {
            "samples" => samples.extend(values.map(|v| v.to_u32())),
            _ => rgb.extend(values.map(|v| v.to_f32().to_bits())),
        }
    }
    (rgb, samples)
}

const MODEL: &str = "examples/flowering-stem";

#[test]
fn four_tiles_merge_into_the_one_piece_render() {
    let d = scratch("tiles");
    let p = |n: &str| d.join(n).to_string_lossy().into_owned();
    // 37 rows: bands of 9 and 10 rows, cut inside the renderer's 16-row tiles.
    let common = ["--size", "40x37", "--spp", "6", "-q"];
    let one_png = p("one.png");
    let mut one = vec!["render", MODEL, "-o", &one_png];
    let one_exr = p("one.exr");
    one.extend(["--exr", one_exr.as_str()]);
    one.extend(common);
    run(&one);
    let mut parts = Vec::new();
    for k in 1..=4 {
        let part = p(&format!("tile{k}.exr"));
        let tile = format!("{k}/4");
        let mut args = vec!["render", MODEL, "-o", &part, "--tile", &tile];
        args.extend(common);
        run(&args);
        parts.push(part);
    }
    // In any order.
    parts.reverse();
    let mut merge = vec!["merge"];
    merge.extend(parts.iter().map(String::as_str));
    let merged_exr = p("merged.exr");
    let merged_png = p("merged.png");
    merge.extend(["-o", merged_png.as_str(), "--exr", merged_exr.as_str()]);
    let e = run(&merge);
    assert!(e.contains("from 4 parts, 6 to 6 samples"), "{e}");
    assert_eq!(exr(Path::new(&merged_exr)), exr(Path::new(&one_exr)));
    let png = |f: &str| image::open(f).unwrap().to_rgb8();
    assert_eq!(png(&merged_png), png(&p("one.png")));
    // A missing tile is said, not hidden.
    let o = sprig(&["merge", &parts[0], &parts[1], "-o", &p("gap.png")]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("have no samples"), "{}", stderr(&o));
}

#[test]
fn renders_with_other_seeds_merge_weighted_by_samples() {
    let d = scratch("passes");
    let p = |n: &str| d.join(n).to_string_lossy().into_owned();
    for (seed, spp) in [("1", "2"), ("2", "6")] {
        let exr = p(&format!("s{seed}.exr"));
        run(&[
            "render",
            MODEL,
            "-o",
            &p("s.png"),
            "--exr",
            &exr,
            "--size",
            "16x16",
            "--spp",
            spp,
            "--seed",
            seed,
            "-q",
        ]);
    }
    run(&["merge", &p("s1.exr"), &p("s2.exr"), "-o", &p("m.exr")]);
    let (a, na) = exr(Path::new(&p("s1.exr")));
    let (b, nb) = exr(Path::new(&p("s2.exr")));
    let (m, nm) = exr(Path::new(&p("m.exr")));
    assert!(na.iter().all(|&n| n == 2) && nb.iter().all(|&n| n == 6));
    assert!(nm.iter().all(|&n| n == 8));
    for ((a, b), m) in a.iter().zip(&b).zip(&m) {
        let want = (2.0 * f32::from_bits(*a) as f64 + 6.0 * f32::from_bits(*b) as f64) / 8.0;
        assert!((f32::from_bits(*m) as f64 - want).abs() <= 1e-6 * want.abs().max(1.0));
    }
}

#[test]
fn bad_tiles_and_parts_are_clear_errors() {
    let d = scratch("tiles-bad");
    let p = |n: &str| d.join(n).to_string_lossy().into_owned();
    for (tile, want) in [("0/4", "1 ≤ K ≤ N"), ("5/4", "1 ≤ K ≤ N"), ("x", "K/N")] {
        let o = sprig(&["render", MODEL, "-o", &p("t.exr"), "--tile", tile]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(want), "{tile}: {}", stderr(&o));
    }
    let o = sprig(&["render", MODEL, "-o", &p("t.png"), "--tile", "1/2"]);
    assert!(stderr(&o).contains("OpenEXR part"), "{}", stderr(&o));
    std::fs::write(d.join("junk.exr"), b"not an exr").unwrap();
    let o = sprig(&["merge", &p("junk.exr"), "-o", &p("m.png")]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot read"), "{}", stderr(&o));
}
