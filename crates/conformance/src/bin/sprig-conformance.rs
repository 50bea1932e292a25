//! `sprig-conformance [SUITE_DIR] [FILTER]`: derives every model of the suite and prints
//! one line per model. `sprig-conformance geometry [SUITE_DIR] [FILTER]` builds every
//! model's scene and compares it with cpfg's geometry.

use sprig_conformance::geometry::{Verdict, run_geometry};
use sprig_conformance::{Case, Outcome, cases, run_case};
use std::path::{Path, PathBuf};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let geometry = args.first().is_some_and(|a| a == "geometry");
    if geometry {
        args.remove(0);
    }
    let root = args
        .first()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/cpfg-conformance"));
    let filter = args.get(1).cloned();
    let all = match cases(&root) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let chosen: Vec<&Case> = all
        .iter()
        .filter(|c| filter.as_ref().is_none_or(|f| c.id.contains(f.as_str())))
        .collect();
    if geometry {
        geometry_report(&root, &chosen);
    } else {
        strings_report(&root, &chosen);
    }
}

fn strings_report(root: &Path, chosen: &[&Case]) {
    let (mut plain_ok, mut homo_ok, mut homo_n) = (0, 0, 0);
    for case in chosen {
        let r = run_case(root, case);
        let show = |o: &Outcome| match o {
            Outcome::Pass => "ok".to_string(),
            Outcome::Differs(d) => format!("DIFFERS {d}"),
            Outcome::Failed(d) => format!("FAILED {d}"),
        };
        if r.plain == Outcome::Pass {
            plain_ok += 1;
        }
        if let Some(h) = &r.homo {
            homo_n += 1;
            if *h == Outcome::Pass {
                homo_ok += 1;
            }
        }
        println!(
            "{}\tplain: {}\thomo: {}",
            r.id,
            show(&r.plain),
            r.homo.as_ref().map_or("-".into(), show)
        );
    }
    println!(
        "plain {plain_ok}/{}, homomorphism {homo_ok}/{homo_n}",
        chosen.len()
    );
}

fn geometry_report(root: &Path, chosen: &[&Case]) {
    let (mut pass, mut compared, mut prims) = (0, 0, 0);
    for case in chosen {
        let t0 = std::time::Instant::now();
        let r = run_geometry(root, case);
        let verdict = match &r.verdict {
            Verdict::Pass => {
                pass += 1;
                compared += 1;
                "ok".to_string()
            }
            Verdict::Differs(d) => {
                compared += 1;
                format!("DIFFERS {d}")
            }
            Verdict::NoTriangles => "no triangles in cpfg".to_string(),
            Verdict::Failed(e) => format!("FAILED {e}"),
        };
        if r.primitives_match() {
            prims += 1;
        }
        let p = r.primitives;
        println!(
            "{}\t{verdict}\ttriangles {}/{} area {:.6}/{:.6}\tlines {}/{} spheres {}/{} discs {}/{} polygons {}/{}\t{:.2} s",
            r.id,
            r.sprig.count,
            r.cpfg.count,
            r.sprig.area,
            r.cpfg.area,
            p[0].0,
            p[0].1,
            p[1].0,
            p[1].1,
            p[2].0,
            p[2].1,
            p[3].0,
            p[3].1,
            t0.elapsed().as_secs_f64()
        );
    }
    println!(
        "geometry {pass}/{compared} within tolerance; primitive counts equal for {prims}/{}",
        chosen.len()
    );
}
