//! The cpfg conformance suite, when `../shared/cpfg-conformance` is there (CI and developer
//! machines have it; the project's own tests do not need it). Fails when fewer models pass
//! than `baseline.txt` records.

use sprig_conformance::{Outcome, cases, run_case};
use std::path::PathBuf;

fn suite_dir() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::env::var_os("SPRIG_CONFORMANCE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../../../shared/cpfg-conformance"))
}

fn baseline() -> (usize, usize) {
    let text = include_str!("../baseline.txt");
    let get = |key: &str| {
        text.lines()
            .find_map(|l| {
                l.strip_prefix(key)
                    .map(|v| v.trim().parse::<usize>().expect("a count in baseline.txt"))
            })
            .expect("a count in baseline.txt")
    };
    (get("plain "), get("homomorphism "))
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
