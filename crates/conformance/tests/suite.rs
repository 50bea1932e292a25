//! The cpfg conformance suite, when `../shared/cpfg-conformance` is there (CI and developer
//! machines have it; the project's own tests do not need it). Fails when fewer models pass
//! than `baseline.txt` records.

use sprig_conformance::geometry::{Verdict, run_geometry};
use sprig_conformance::{Outcome, cases, run_case};
use std::path::PathBuf;

fn suite_dir() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::env::var_os("SPRIG_CONFORMANCE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../../../shared/cpfg-conformance"))
}

fn count(key: &str) -> usize {
    let text = include_str!("../baseline.txt");
    text.lines()
        .find_map(|l| {
            l.strip_prefix(key)
                .map(|v| v.trim().parse::<usize>().expect("a count in baseline.txt"))
        })
        .expect("a count in baseline.txt")
}

fn baseline() -> (usize, usize) {
    (count("plain "), count("homomorphism "))
}

/// Every model becomes a scene and a preview; the triangles of those where cpfg wrote
/// some match cpfg's (bounding box within 2 % of the diagonal, area within 3 %), and the
/// counts of lines, spheres, discs and polygons agree.
#[test]
fn geometry_matches_cpfg() {
    let root = suite_dir();
    if !root.join("geometry/summary.json").is_file() {
        eprintln!("cpfg geometry not found at {}: skipped", root.display());
        return;
    }
    let all = cases(&root).expect("index.tsv");
    let (mut pass, mut compared, mut prims) = (0, 0, 0);
    let mut failed = Vec::new();
    for case in &all {
        let r = run_geometry(&root, case);
        match &r.verdict {
            Verdict::Pass => {
                pass += 1;
                compared += 1;
            }
            Verdict::Differs(d) => {
                compared += 1;
                eprintln!("  {}: {d}", r.id);
            }
            Verdict::NoTriangles => {}
            Verdict::Failed(e) => failed.push(format!("{}: {e}", r.id)),
        }
        if r.primitives_match() {
            prims += 1;
        } else {
            eprintln!(
                "  {}: primitive counts (sprig, cpfg) {:?}",
                r.id, r.primitives
            );
        }
    }
    eprintln!(
        "geometry: {pass}/{compared} within tolerance, primitive counts equal for {prims}/{}",
        all.len()
    );
    assert!(failed.is_empty(), "models without a scene: {failed:#?}");
    assert!(
        pass >= count("geometry "),
        "geometry: {pass} pass, baseline.txt records {}",
        count("geometry ")
    );
    assert!(
        prims >= count("primitives "),
        "primitives: {prims} match, baseline.txt records {}",
        count("primitives ")
    );
}

#[test]
fn conformance_suite_does_not_regress() {
    let root = suite_dir();
    if !root.join("index.tsv").is_file() {
        eprintln!(
            "cpfg conformance suite not found at {}: skipped",
            root.display()
        );
        return;
    }
    let all = cases(&root).expect("index.tsv");
    let (mut plain, mut homo, mut homo_total) = (0, 0, 0);
    let mut failures = Vec::new();
    for case in &all {
        let r = run_case(&root, case);
        match &r.plain {
            Outcome::Pass => plain += 1,
            other => failures.push(format!("{} (plain): {other:?}", r.id)),
        }
        if let Some(h) = &r.homo {
            homo_total += 1;
            match h {
                Outcome::Pass => homo += 1,
                other => failures.push(format!("{} (homomorphism): {other:?}", r.id)),
            }
        }
    }
    eprintln!(
        "conformance: plain {plain}/{}, homomorphism {homo}/{homo_total}",
        all.len()
    );
    for f in &failures {
        eprintln!("  {f}");
    }
    let (want_plain, want_homo) = baseline();
    assert!(
        plain >= want_plain,
        "plain strings: {plain} pass, baseline.txt records {want_plain}"
    );
    assert!(
        homo >= want_homo,
        "homomorphism strings: {homo} pass, baseline.txt records {want_homo}"
    );
}
