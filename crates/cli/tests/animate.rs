//! `sprig animate` end to end (issue 15): the animation file's frames, one image each,
//! independent of each other (a frame drawn alone is the frame drawn in sequence), and
//! clear errors.

mod common;

use common::{scratch, sprig, stderr};
use std::path::Path;

/// A model folder whose cpfg command names an animation file.
fn model(dir: &Path, animation: &str) {
    std::fs::write(
        dir.join("plant.l"),
        "Lsystem: 1\nderivation length: 6\nAxiom: A\nA --> F[+A][-A]FA\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("plant.v"),
        "projection: parallel\nviewpoint: 0,0,10\nview reference point: 0,0,0\n",
    )
    .unwrap();
    std::fs::write(dir.join("plant.a"), animation).unwrap();
    std::fs::write(
        dir.join("specifications"),
        "model:\n\tgenerate:\n\t\tcpfg -a plant.l plant.v plant.a\n",
    )
    .unwrap();
}

fn run(args: &[&str]) -> String {
    let o = sprig(args);
    assert!(o.status.success(), "{}", stderr(&o));
    stderr(&o)
}

#[test]
fn the_animation_file_picks_the_frames_and_each_stands_alone() {
    let d = scratch("animate");
    model(
        &d,
        "first frame: 1\nlast frame: -1\nstep: 2\ndouble buffer: on\n",
    );
    let out = d.join("frames/f%02d.png");
    let (m, o) = (d.to_string_lossy(), out.to_string_lossy());
    let e = run(&["animate", &m, "-o", &o, "--size", "48x48", "-q"]);
    assert!(e.is_empty(), "{e}");
    let names: Vec<String> = {
        let mut v: Vec<String> = std::fs::read_dir(d.join("frames"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names, ["f01.png", "f03.png", "f05.png"]);
    let frame = |p: &Path| image::open(p).unwrap().to_rgb8();
    // Frames differ as the plant grows.
    assert_ne!(
        frame(&d.join("frames/f01.png")),
        frame(&d.join("frames/f05.png"))
    );
    // Frame 3 alone (as one machine of many would draw it) equals frame 3 of the run,
    // with the path tracer too.
    let alone = d.join("alone/f%02d.png");
    run(&[
        "animate",
        &m,
        "-o",
        &alone.to_string_lossy(),
        "--size",
        "48x48",
        "--frames",
        "3",
        "-q",
    ]);
    assert_eq!(
        frame(&d.join("alone/f03.png")),
        frame(&d.join("frames/f03.png"))
    );
    assert!(!d.join("alone/f01.png").exists());
    let traced = |name: &str, frames: &str| {
        let p = d.join(name).join("t%d.png");
        run(&[
            "animate",
            &m,
            "-o",
            &p.to_string_lossy(),
            "--engine",
            "render",
            "--size",
            "24x24",
            "--spp",
            "4",
            "--frames",
            frames,
            "-q",
        ]);
        frame(&d.join(name).join("t3.png"))
    };
    assert_eq!(traced("seq", "1..5"), traced("one", "3"));
}

#[test]
fn frame_intervals_and_bad_input() {
    let d = scratch("animate-bad");
    model(&d, "frame intervals: 2, 4-6 rotate 0 30 0\n");
    let m = d.to_string_lossy().into_owned();
    let out = d.join("i%d.png");
    let e = run(&[
        "animate",
        &m,
        "-o",
        &out.to_string_lossy(),
        "--size",
        "32x32",
    ]);
    assert!(e.contains("4 frames (steps 2 to 6)"), "{e}");
    // No frame number in the pattern: every frame would overwrite one file.
    let o = sprig(&["animate", &m, "-o", "/tmp/frame.png"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("needs a `%d`"), "{}", stderr(&o));
    // A located error in the animation file.
    std::fs::write(d.join("plant.a"), "step: 1\nframe intervals: 1-3 spin 2\n").unwrap();
    let o = sprig(&["animate", &m, "-o", &out.to_string_lossy()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("plant.a:2: `1-3 spin 2`"),
        "{}",
        stderr(&o)
    );
    // Steps past the derivation: nothing to draw, said so.
    std::fs::write(d.join("plant.a"), "first frame: 1\n").unwrap();
    let o = sprig(&[
        "animate",
        &m,
        "-o",
        &out.to_string_lossy(),
        "--frames",
        "40..50",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no frames to draw"), "{}", stderr(&o));
}
