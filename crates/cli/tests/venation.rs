//! `sprig venation` end to end (issue 12 item 3): the six files, the graph's shape, the
//! textures' sizes, and bad input refused before anything is written.

mod common;

use common::{scratch, sprig, stderr};
use std::path::Path;

const WIDTH: &str = "examples/poplar/poplarWidth.func";

fn graph(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("graph.json")).expect("graph.json");
    serde_json::from_str(&text).expect("graph.json is JSON")
}

fn run(dir: &Path, extra: &[&str]) -> std::process::Output {
    let out = dir.to_string_lossy().into_owned();
    let mut args = vec!["venation", "--width-function", WIDTH, "--length", "1"];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["-o", &out]);
    sprig(&args)
}

#[test]
fn writes_the_textures_the_picture_and_the_graph() {
    let dir = scratch("venation-open");
    let o = run(&dir, &["--size", "96x128", "--kill-distance", "0.01"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("vein nodes"), "{}", stderr(&o));
    for (name, colour) in [
        ("mask.png", image::ColorType::L8),
        ("color.png", image::ColorType::Rgb8),
        ("bump.png", image::ColorType::L16),
        ("specular.png", image::ColorType::L8),
    ] {
        let img = image::open(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((img.width(), img.height()), (96, 128), "{name}");
        assert_eq!(img.color(), colour, "{name}");
    }
    assert!(image::open(dir.join("pattern.png")).is_ok());
    // An open pattern is a tree rooted at the base: n − 1 edges, inside the blade.
    let g = graph(&dir);
    let nodes = g["nodes"].as_array().unwrap();
    let edges = g["edges"].as_array().unwrap();
    assert!(nodes.len() > 100, "{} nodes", nodes.len());
    assert_eq!(edges.len(), nodes.len() - 1);
    let root = g["root"].as_u64().unwrap() as usize;
    assert_eq!(nodes[root][0].as_f64(), Some(0.0));
    assert_eq!(nodes[root][1].as_f64(), Some(0.0));
    for n in nodes {
        let (x, y) = (n[0].as_f64().unwrap(), n[1].as_f64().unwrap());
        assert!(x.abs() < 0.5 && (0.0..=1.0).contains(&y), "{n}");
    }
}

#[test]
fn closed_patterns_have_loops_and_seeds_differ() {
    let a = scratch("venation-closed-1");
    let b = scratch("venation-closed-2");
    for (dir, seed) in [(&a, "1"), (&b, "2")] {
        let o = run(dir, &["--closed", "--seed", seed, "--size", "32x32"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let (ga, gb) = (graph(&a), graph(&b));
    let n = ga["nodes"].as_array().unwrap().len();
    assert!(ga["edges"].as_array().unwrap().len() > n, "no loops");
    assert_ne!(ga, gb);
}

#[test]
fn bad_input_is_refused_and_nothing_is_written() {
    let base = scratch("venation-bad");
    let negative = base.join("negative.func");
    std::fs::write(
        &negative,
        "fver 1 1\nname: n\nsamples: 5\nflip: off\npoints: 4\n0 -0.5\n0.3 -0.4\n0.6 -0.3\n1 -0.2\n",
    )
    .unwrap();
    let negative = negative.to_string_lossy().into_owned();
    let cases: [(&[&str], &str); 6] = [
        (&["--length", "0"], "length"),
        (&["--kill-distance", "0"], "kill_distance"),
        (&["--kill-distance", "-1"], "kill_distance"),
        (&["--size", "0x10"], "1 to"),
        (&["--size", "100000x100000"], "1 to"),
        (&["--growth", "sideways"], "sideways"),
    ];
    for (i, (extra, expected)) in cases.iter().enumerate() {
        let dir = base.join(format!("out{i}"));
        let o = run(&dir, extra);
        assert!(!o.status.success(), "{extra:?} succeeded");
        let e = stderr(&o);
        assert!(e.contains(expected), "{extra:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!dir.exists(), "{extra:?} wrote {}", dir.display());
    }
    let dir = base.join("missing");
    let o = sprig(&[
        "venation",
        "--width-function",
        "no/such.func",
        "--length",
        "1",
        "-o",
        &dir.to_string_lossy(),
    ]);
    assert!(stderr(&o).contains("no/such.func"), "{}", stderr(&o));
    assert!(!dir.exists());
    let dir = base.join("negative");
    let o = sprig(&[
        "venation",
        "--width-function",
        &negative,
        "--length",
        "1",
        "-o",
        &dir.to_string_lossy(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("width"), "{}", stderr(&o));
    assert!(!dir.exists());
}
