//! Hairs end to end (issue 13): templates from hair L-systems, hairs in `sprig mesh`.

mod common;

use common::{scratch, sprig, stderr};

#[test]
fn hair_template_writes_the_bundled_templates() {
    let dir = scratch("hair-template");
    for name in ["curly", "straight"] {
        let out = dir.join(format!("{name}.hair"));
        let o = sprig(&[
            "hair-template",
            &format!("examples/hairy-cylinder/hairs/{name}.l"),
            "-o",
            &out.to_string_lossy(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let written = std::fs::read_to_string(&out).unwrap();
        let bundled =
            std::fs::read_to_string(format!("../../examples/hairy-cylinder/{name}.hair")).unwrap();
        assert_eq!(written, bundled, "{name}.hair is what its L-system draws");
    }
}

#[test]
fn mesh_writes_each_hair_as_a_polyline_and_counts_them() {
    let dir = scratch("hair-mesh");
    let out = dir.join("h.obj");
    let o = sprig(&[
        "mesh",
        "examples/hairy-cylinder",
        "-o",
        &out.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = stderr(&o);
    let obj = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = obj.lines().filter(|l| l.starts_with("l ")).collect();
    assert!(lines.len() > 1000, "{} hairs", lines.len());
    assert!(
        summary.contains(&format!("{} hairs", lines.len())),
        "{summary}"
    );
    assert!(obj.contains("\no hairs\n"));
    // Both templates occur: 4 and 9 vertices.
    let sizes: std::collections::BTreeSet<usize> = lines
        .iter()
        .map(|l| l.split_whitespace().count() - 1)
        .collect();
    assert_eq!(sizes.into_iter().collect::<Vec<_>>(), [4, 9]);
}

/// `sprig export` writes hairs as Mitsuba `bsplinecurve`s whose control points come in
/// threes (the polyline itself), one curve per hair, the same vertices as `sprig mesh`.
#[test]
fn export_writes_each_hair_as_a_bspline_with_tripled_vertices() {
    let dir = scratch("hair-export");
    let (xml, obj) = (dir.join("h.xml"), dir.join("h.obj"));
    let o = sprig(&["export", "examples/hair-tuft", "-o", &xml.to_string_lossy()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sprig(&["mesh", "examples/hair-tuft", "-o", &obj.to_string_lossy()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&xml).unwrap();
    assert!(text.contains("<shape type=\"bsplinecurve\">") && !text.contains("linearcurve"));
    let curves = std::fs::read_to_string(dir.join("h-meshes/hairs0.txt")).unwrap();
    let obj = std::fs::read_to_string(&obj).unwrap();
    let polylines: Vec<usize> = obj
        .lines()
        .filter(|l| l.starts_with("l "))
        .map(|l| l.split_whitespace().count() - 1)
        .collect();
    let hairs: Vec<Vec<&str>> = curves
        .split("\n\n")
        .map(|c| c.lines().filter(|l| !l.is_empty()).collect())
        .collect();
    assert_eq!(hairs.len(), polylines.len());
    for (h, &n) in hairs.iter().zip(&polylines) {
        assert_eq!(h.len(), 3 * n);
        for triple in h.chunks(3) {
            assert!(
                triple[0] == triple[1] && triple[1] == triple[2],
                "{triple:?}"
            );
            assert_eq!(triple[0].split_whitespace().count(), 4);
        }
    }
}

#[test]
fn a_hair_lsystem_without_moves_is_an_error() {
    let dir = scratch("hair-none");
    let l = dir.join("none.l");
    std::fs::write(
        &l,
        "Lsystem: 1\nderivation length: 1\nAxiom: +(10)\nendlsystem\n",
    )
    .unwrap();
    let o = sprig(&[
        "hair-template",
        &l.to_string_lossy(),
        "-o",
        &dir.join("x.hair").to_string_lossy(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("draws no hair"), "{}", stderr(&o));
}

#[test]
fn a_malformed_hair_axis_file_is_an_error_at_its_line() {
    let dir = scratch("hair-bad-axis");
    std::fs::write(
        dir.join("h.l"),
        "Lsystem: 1\nderivation length: 0\nAxiom: @Hf(1) !(1) @Gs F(1) @Ge(2)\nendlsystem\n",
    )
    .unwrap();
    std::fs::write(dir.join("h.v"), "hair: bad.hair\nline style: cylinder\n").unwrap();
    std::fs::write(dir.join("bad.hair"), "3\n0 0 0 1\n0 1 zero 1\n0 2 0 1\n").unwrap();
    std::fs::write(dir.join("specifications"), "h.l\nh.v\nbad.hair\n").unwrap();
    let o = sprig(&[
        "mesh",
        &dir.to_string_lossy(),
        "-o",
        &dir.join("x.obj").to_string_lossy(),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("bad.hair:3") && e.contains("not a number"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
}

/// Beyond the thesis: hairs on bicubic surfaces too, front and back.
#[test]
fn bicubic_surfaces_grow_hairs() {
    let dir = scratch("hair-surface");
    std::fs::copy("../../examples/flowering-stem/petal.s", dir.join("petal.s")).unwrap();
    let axiom = |hairs: &str| {
        format!("Lsystem: 1\nderivation length: 0\nAxiom: {hairs} ~p(2)\nendlsystem\n")
    };
    std::fs::write(dir.join("h.v"), "surface: p petal.s 1\n").unwrap();
    let count = |hairs: &str| {
        std::fs::write(dir.join("h.l"), axiom(hairs)).unwrap();
        let out = dir.join("h.obj");
        let o = sprig(&[
            "mesh",
            &dir.join("h.l").to_string_lossy(),
            "--view",
            &dir.join("h.v").to_string_lossy(),
            "-o",
            &out.to_string_lossy(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let obj = std::fs::read_to_string(&out).unwrap();
        obj.lines().filter(|l| l.starts_with("l ")).count()
    };
    let front = count("@Hf(1) @Hd(400) @Hl(0.1)");
    let both = count("@Hf(1) @Hb(1) @Hd(400) @Hl(0.1)");
    assert!(front > 20, "{front} hairs on the petal");
    // The back carries as many as the front, within the noise of where rows fall.
    assert!(
        (both as f64 / front as f64 - 2.0).abs() < 0.1,
        "{front} front, {both} both"
    );
    assert_eq!(count("@Hd(400)"), 0);
}
