//! End-to-end tests: the `sprig` binary on the bundled examples.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sprig(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sprig"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("sprig runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn derives_the_bundled_tree() {
    let o = sprig(&["derive", "examples/monopodial-tree", "--stats"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.starts_with("!(10)F(1)[&(45)!(7.07)F(0.6)[-(45)@v"),
        "{out}"
    );
    // cpfg's line breaking: no line starts a module past 70 counted characters.
    assert!(out.lines().all(|l| l.len() < 120));
    assert!(
        stderr(&o).contains("10 steps, 8175 modules"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn every_bundled_example_derives() {
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let dir = entry.unwrap().path();
        let o = sprig(&["derive", dir.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {}", dir.display(), stderr(&o));
        assert!(!stdout(&o).trim().is_empty(), "{}", dir.display());
    }
}

#[test]
fn steps_seed_and_homomorphism() {
    let o = sprig(&["derive", "examples/bush", "-n", "2", "--homomorphism"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out: String = stdout(&o).split_whitespace().collect();
    assert!(
        out.contains("F(1)") && out.contains("@O(0.6)") && !out.contains('I'),
        "{out}"
    );
    let a = stdout(&sprig(&["derive", "examples/bush", "--seed", "1"]));
    let b = stdout(&sprig(&["derive", "examples/bush", "--seed", "1"]));
    let c = stdout(&sprig(&["derive", "examples/bush", "--seed", "2"]));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn thesis_algorithms_keep_material_and_hair_modules() {
    let o = sprig(&["derive", "examples/gradient-cylinder"]);
    let out: String = stdout(&o).split_whitespace().collect();
    // @Mt("GL", "%a", r, g, 0, s, s, s, "%h"): strings are indices 0, 1, 2 of the file's
    // string literals; red and green change along the cylinder.
    assert!(out.starts_with(";(1)!(40)@Gs@Mt(0,1,0,1,0,"), "{out}");
    assert!(out.contains("@Mt(3,4,0.5,0.5,0,"), "{out}");
    assert!(out.ends_with("f(1)@Gc@Ge"), "{out}");
    let o = sprig(&["derive", "examples/hairy-cylinder"]);
    let out: String = stdout(&o).split_whitespace().collect();
    assert!(out.starts_with("@Gs@Hf(1)@Hl(0.2"), "{out}");
    assert!(out.contains("@Hp(0.5,0.5)"), "{out}");
}

#[test]
fn errors_name_file_line_and_column() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.l");
    std::fs::write(
        &bad,
        "Lsystem: 1\nderivation length: 2\nAxiom: A\nA --> B(x +)\nendlsystem\n",
    )
    .unwrap();
    let o = sprig(&["derive", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("bad.l:4:12: error: expected an expression, found `)`"),
        "{err}"
    );
    assert!(err.contains("A --> B(x +)"), "{err}");
    let o = sprig(&["derive", dir.join("missing.l").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.l"), "{}", stderr(&o));
}

#[test]
fn a_folder_with_several_lsystems_needs_a_name() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-two-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for n in ["a.l", "b.l"] {
        std::fs::write(dir.join(n), "Lsystem: 1\nAxiom: A\nendlsystem\n").unwrap();
    }
    std::fs::write(dir.join("panel.l"), "panel name: x\n").unwrap();
    let o = sprig(&["derive", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("a.l, b.l"), "{}", stderr(&o));
}

#[test]
fn explosions_stop_at_the_limit() {
    let dir = std::env::temp_dir().join(format!("sprig-cli-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("big.l");
    std::fs::write(
        &f,
        "Lsystem: 1\nderivation length: 64\nAxiom: F\nF --> FF\nendlsystem\n",
    )
    .unwrap();
    let o = sprig(&["derive", f.to_str().unwrap(), "--max-modules", "100000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("100000 modules"), "{}", stderr(&o));
}
