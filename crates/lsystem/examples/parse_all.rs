use sprig_lsystem::preprocess::{DiskLoader, Options, preprocess};
use sprig_lsystem::source::SourceSet;
use std::path::Path;
fn main() {
    let root = Path::new("/work/shared/cpfg-conformance");
    let index = std::fs::read_to_string(root.join("index.tsv")).unwrap();
    let mut bad = 0;
    for line in index.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let args: Vec<&str> = f[3].split_whitespace().collect();
        let lfile = args.iter().find(|a| a.ends_with(".l")).unwrap();
        let path = root.join(f[2]).join(lfile);
        let mut sources = SourceSet::new();
        match preprocess(&path, &DiskLoader, &Options::default(), &mut sources) {
            Err(d) => {
                bad += 1;
                println!("{}: PP {:?}", f[0], d[0].message);
            }
            Ok((pp, w)) => {
                for d in &w {
                    println!("{}: ppwarn {}", f[0], d.headline(&sources));
                }
                let parsed = sprig_lsystem::syntax::parse(&pp.text);
                let errs: Vec<_> = parsed.issues.iter().filter(|i| !i.warning).collect();
                if !errs.is_empty() {
                    bad += 1;
                }
                for i in parsed.issues.iter().take(3) {
                    let o = pp.origin(i.at);
                    println!(
                        "{}: {} {} {}",
                        f[0],
                        if i.warning { "warn" } else { "ERR" },
                        sources.describe(o),
                        i.message
                    );
                }
            }
        }
    }
    println!("bad {bad}");
}
