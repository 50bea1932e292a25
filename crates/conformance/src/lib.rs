//! The cpfg conformance suite runner: derives every model of `cpfg-conformance/` and
//! compares with the strings cpfg derived, with the suite's tolerance (symbols and
//! parameter counts equal, parameters within a relative 1e-5).

pub mod geometry;

use sprig_lsystem::{DeriveOptions, ModuleString};
use sprig_model::{Model, ModelFiles, parse_cpfg_command};
use std::path::{Path, PathBuf};

/// One row of `index.tsv`.
#[derive(Debug, Clone)]
pub struct Case {
    pub id: String,
    pub folder: PathBuf,
    pub args: String,
    pub homo_expected: bool,
    pub note: String,
}

/// The outcome of one comparison.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Pass,
    /// The strings differ: where and how.
    Differs(String),
    /// sprig could not derive the model.
    Failed(String),
}

#[derive(Debug, Clone)]
pub struct CaseResult {
    pub id: String,
    pub plain: Outcome,
    /// `None` when cpfg wrote no homomorphism string for the model.
    pub homo: Option<Outcome>,
}

/// Reads `index.tsv`.
pub fn cases(root: &Path) -> Result<Vec<Case>, String> {
    let text = std::fs::read_to_string(root.join("index.tsv"))
        .map_err(|e| format!("{}: {e}", root.join("index.tsv").display()))?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() < 6 {
            continue;
        }
        out.push(Case {
            id: f[0].to_string(),
            folder: root.join(f[2]),
            args: f[3].to_string(),
            homo_expected: f[5] == "yes",
            note: f.get(7).unwrap_or(&"").to_string(),
        });
    }
    Ok(out)
}

/// Derives one case and compares it with cpfg's strings.
pub fn run_case(root: &Path, case: &Case) -> CaseResult {
    let expected = |suffix: &str| {
        std::fs::read_to_string(root.join("expected").join(format!("{}{suffix}", case.id)))
    };
    let fail = |msg: String| CaseResult {
        id: case.id.clone(),
        plain: Outcome::Failed(msg.clone()),
        homo: case.homo_expected.then_some(Outcome::Failed(msg)),
    };
    let (model, opts, scratch) = match load_case(case) {
        Ok(x) => x,
        Err(e) => return fail(e),
    };
    let result = (|| {
        let mut d = model
            .derivation(opts)
            .map_err(|e| first_line(&e.to_string()))?;
        d.run().map_err(|e| first_line(&e.to_string()))?;
        let plain = match expected(".str") {
            Ok(text) => compare(&d.string(), &text),
            Err(e) => Outcome::Failed(format!("no expected string: {e}")),
        };
        let homo = if case.homo_expected {
            Some(match (d.homomorphism_string(), expected(".homo.str")) {
                (Ok(h), Ok(text)) => compare(&h, &text),
                (Err(e), _) => Outcome::Failed(first_line(&e.to_string())),
                (_, Err(e)) => Outcome::Failed(format!("no expected string: {e}")),
            })
        } else {
            None
        };
        Ok::<_, String>((plain, homo))
    })();
    let _ = std::fs::remove_dir_all(&scratch);
    match result {
        Ok((plain, homo)) => CaseResult {
            id: case.id.clone(),
            plain,
            homo,
        },
        Err(e) => fail(e),
    }
}

/// Loads a case's model with the suite's limits; models that write files do so in a
/// scratch copy of the folder (returned, for removal), never in the suite.
pub fn load_case(case: &Case) -> Result<(Model, DeriveOptions, PathBuf), String> {
    let args = parse_cpfg_command(&format!("cpfg {}", case.args))
        .ok_or("bad cpfg arguments in index.tsv")?;
    let l = args
        .lsystem
        .as_ref()
        .ok_or("no L-system in the cpfg arguments")?;
    let files = ModelFiles {
        dir: case.folder.clone(),
        lsystem: case.folder.join(l),
        view: args.view.as_ref().map(|v| case.folder.join(v)),
        args: args.clone(),
    };
    let model = Model::load(files, None).map_err(|e| first_line(&e.to_string()))?;
    let mut opts = model.derive_options();
    opts.max_modules = 20_000_000;
    opts.capture_printf = true;
    let scratch = std::env::temp_dir().join(format!(
        "sprig-conformance-{}-{}",
        std::process::id(),
        case.id
    ));
    if copy_dir(&case.folder, &scratch).is_ok() {
        opts.model_dir = Some(scratch.clone());
    }
    Ok((model, opts, scratch))
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").to_string()
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        if e.file_type()?.is_file() {
            std::fs::copy(e.path(), to.join(e.file_name()))?;
        }
    }
    Ok(())
}

/// Compares a derived string with cpfg's text: symbols and parameter counts equal,
/// parameters within a relative tolerance of 1e-5.
pub fn compare(got: &ModuleString, expected_text: &str) -> Outcome {
    let expected = match ModuleString::parse_text(expected_text) {
        Ok(s) => s,
        Err(e) => return Outcome::Failed(format!("cannot read the expected string: {e}")),
    };
    let mut a = got.iter();
    let mut b = expected.iter();
    let mut k = 0usize;
    loop {
        match (a.next(), b.next()) {
            (None, None) => return Outcome::Pass,
            (Some(x), Some(y)) => {
                let same = x.symbol == y.symbol
                    && x.param_count() == y.param_count()
                    && x.params().zip(y.params()).all(|(p, q)| close(p, q));
                if !same {
                    return Outcome::Differs(format!(
                        "module {k}: sprig `{x:?}`, cpfg `{y:?}` ({} vs {} modules)",
                        got.len(),
                        expected.len()
                    ));
                }
            }
            (Some(x), None) => {
                return Outcome::Differs(format!(
                    "sprig has more modules ({} vs {}); first extra `{x:?}` at {k}",
                    got.len(),
                    expected.len()
                ));
            }
            (None, Some(y)) => {
                return Outcome::Differs(format!(
                    "sprig has fewer modules ({} vs {}); cpfg goes on with `{y:?}` at {k}",
                    got.len(),
                    expected.len()
                ));
            }
        }
        k += 1;
    }
}

fn close(p: f32, q: f32) -> bool {
    if p == q || (p.is_nan() && q.is_nan()) {
        return true;
    }
    let (p, q) = (p as f64, q as f64);
    (p - q).abs() <= 1e-5 * p.abs().max(q.abs())
}
