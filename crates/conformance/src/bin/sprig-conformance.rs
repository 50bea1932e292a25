//! `sprig-conformance [SUITE_DIR]`: runs the suite and prints one line per model.

use sprig_conformance::{Outcome, cases, run_case};
use std::path::PathBuf;

fn main() {
    let root = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/cpfg-conformance"));
    let filter = std::env::args().nth(2);
    let all = match cases(&root) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let (mut plain_ok, mut homo_ok, mut homo_n, mut n) = (0, 0, 0, 0);
    for case in all
        .iter()
        .filter(|c| filter.as_ref().is_none_or(|f| c.id.contains(f.as_str())))
    {
        let r = run_case(&root, case);
        n += 1;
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
    println!("plain {plain_ok}/{n}, homomorphism {homo_ok}/{homo_n}");
}
