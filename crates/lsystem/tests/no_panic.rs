//! No input may panic: random bytes and mutated L-systems are read, compiled and derived
//! (with small limits) and must end with a value or an error.

use proptest::prelude::*;
use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};

/// Reads, compiles and derives `text`; any outcome but a panic is fine.
fn exercise(text: &str) {
    let t0 = std::time::Instant::now();
    if std::env::var_os("SPRIG_FUZZ_TRACE").is_some() {
        let _ = std::fs::write("/tmp/last_case.l", text);
    }
    exercise_inner(text);
    if t0.elapsed().as_secs_f64() > 0.5 {
        eprintln!("SLOW {:.1}s: {text:?}", t0.elapsed().as_secs_f64());
    }
}

fn exercise_inner(text: &str) {
    exercise_at("fuzz.l", text);
}

fn exercise_at(name: &str, text: &str) {
    let Ok(ls) = LSystem::from_source(name, text, &LoadOptions::default()) else {
        return;
    };
    let steps = ls
        .program
        .systems
        .first()
        .map_or(0, |s| s.derivation_length.clamp(0, 6) as u32);
    let opts = DeriveOptions {
        steps: Some(steps),
        max_modules: 20_000,
        max_bytes: 1 << 20,
        max_loop_iterations: 10_000,
        capture_printf: true,
        ..DeriveOptions::default()
    };
    if let Ok(mut d) = ls.derive(opts) {
        let _ = d.run();
        let _ = d.homomorphism_string();
        let _ = d.string().to_text();
    }
}

/// Real-looking models to mutate: the thesis's examples and the kinds of constructs the
/// conformance models use.
const SEEDS: &[&str] = &[
    include_str!("../../../examples/bush/bush.l"),
    include_str!("../../../examples/monopodial-tree/tree.l"),
    include_str!("../../../examples/signal/signal.l"),
    include_str!("../../../examples/gradient-cylinder/cylinder.l"),
    include_str!("../../../examples/hairy-cylinder/cylinder.l"),
    "#define N 3\n#define F2(x) F(x)F(x)\nLsystem: 1\nseed: 4\nderivation length: N\nconsider: AB[]\n\
     define: { array a[2][2] = {1,2,3,4}; }\nStart: {i = 0; srand(2);}\nEndEach: {i = i + 1;}\n\
     Axiom: A(1)[B(2)]?P(0,0)\nA(x) < B(y) > [C] : {z = x + nran(0, 1);} z > 0 || y {w = a[1][0];} --> F2(w) B(y % 3) : 2\n\
     B(y) --> % : ran(1)\nA(x) : x ? (x*1) : 2 --> A(x+1) ?(2, 0.5) C $\ndecomposition\nmaximum depth: 3\nC --> DD\n\
     homomorphism\nmaximum depth: 2\nD --> [@Gc(2)~l(1)]\nendlsystem\nLsystem: 2\nAxiom: C\nC --> E\nendlsystem\n",
];

fn mutate(seed: &str, edits: &[(usize, u8, u8)]) -> String {
    let mut b: Vec<u8> = seed.bytes().collect();
    for &(pos, kind, byte) in edits {
        if b.is_empty() {
            b.push(byte);
            continue;
        }
        let at = pos % b.len();
        match kind % 4 {
            0 => {
                b.remove(at);
            }
            1 => b.insert(at, byte),
            2 => b[at] = byte,
            _ => {
                // Duplicate a slice: repeats lines, brackets, blocks.
                let end = (at + (byte as usize % 16)).min(b.len());
                let piece = b[at..end].to_vec();
                b.splice(at..at, piece);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

const ALPHABET: &[u8] = b"ABFf+-[]()<>:*{};,=%?$@!#&^/\\|.~\"'0123456789xyz\n\t -->elsystem:axiomderivationlength:#define#include";

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        exercise(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_lsystem_text_never_panics(idx in proptest::collection::vec(0..ALPHABET.len(), 0..300)) {
        let text: String = idx.iter().map(|&i| ALPHABET[i] as char).collect();
        exercise(&format!("Lsystem: 1\nderivation length: 3\nAxiom: {text}\n{text}\nendlsystem\n"));
    }

    #[test]
    fn mutated_models_never_panic(seed in 0..SEEDS.len(), edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..12)) {
        exercise(&mutate(SEEDS[seed], &edits));
    }

    #[test]
    fn mutated_models_with_grammar_bytes_never_panic(seed in 0..SEEDS.len(), edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..ALPHABET.len()), 1..12)) {
        let edits: Vec<(usize, u8, u8)> = edits.into_iter().map(|(p, k, i)| (p, k, ALPHABET[i])).collect();
        exercise(&mutate(SEEDS[seed], &edits));
    }
}

/// Inputs the fuzzer (`fuzz/`) once crashed on.
#[test]
fn fuzz_regressions_never_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("fuzz/regressions") {
        let bytes = std::fs::read(entry.expect("a file").path()).expect("readable");
        exercise(&String::from_utf8_lossy(&bytes));
        n += 1;
    }
    assert!(n > 0);
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!(
        "Lsystem: 1\nderivation length: 1\nAxiom: A({}1{})\nendlsystem\n",
        "(".repeat(5000),
        ")".repeat(5000)
    );
    let e = LSystem::from_source("deep.l", &deep, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("nested"), "{e}");
    let macros = format!(
        "#define f(x) x\nLsystem: 1\nAxiom: A({}1{})\nendlsystem\n",
        "f(".repeat(3000),
        ")".repeat(3000)
    );
    assert!(LSystem::from_source("deep.l", &macros, &LoadOptions::default()).is_err());
    let blocks = format!(
        "Lsystem: 1\nStart: {}\nAxiom: A\nendlsystem\n",
        "{if (1) ".repeat(3000)
    );
    assert!(LSystem::from_source("deep.l", &blocks, &LoadOptions::default()).is_err());
}

#[test]
fn exploding_decomposition_stops() {
    let text = "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B\ndecomposition\nmaximum depth: 200\nB --> BB\nendlsystem\n";
    let ls = LSystem::from_source("x.l", text, &LoadOptions::default()).unwrap();
    let mut d = ls
        .derive(DeriveOptions {
            max_modules: 100_000,
            ..DeriveOptions::default()
        })
        .unwrap();
    let e = d.run().unwrap_err();
    assert!(e.to_string().contains("100000 modules"), "{e}");
    let text = "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B\nhomomorphism\nmaximum depth: 200\nB --> BB\nendlsystem\n";
    let ls = LSystem::from_source("x.l", text, &LoadOptions::default()).unwrap();
    let mut d = ls
        .derive(DeriveOptions {
            max_modules: 100_000,
            ..DeriveOptions::default()
        })
        .unwrap();
    // The homomorphism has no code, so the derivation itself does not expand it.
    d.run().unwrap();
    assert!(d.homomorphism_string().is_err());
    assert!(d.interpretation_pass().is_err());
}

/// The real vlab models of the conformance suite, when it is there, each mutated many
/// times (deterministically) and derived.
#[test]
fn mutated_conformance_models_never_panic() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/cpfg-conformance/models");
    let Ok(dirs) = std::fs::read_dir(&root) else {
        eprintln!(
            "conformance models not found at {}: skipped",
            root.display()
        );
        return;
    };
    let mut rng = sprig_lsystem::rng::Rand48::from_srand48(2026);
    let mut draw = |n: usize| (rng.next_f64() * n as f64) as usize;
    let mut runs = 0;
    for dir in dirs.flatten() {
        let Ok(files) = std::fs::read_dir(dir.path()) else {
            continue;
        };
        for f in files.flatten() {
            let path = f.path();
            if path.extension().is_none_or(|e| e != "l")
                || path.file_name().is_some_and(|n| n == "panel.l")
            {
                continue;
            }
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            for _ in 0..12 {
                let edits: Vec<(usize, u8, u8)> = (0..1 + draw(6))
                    .map(|_| (draw(1 << 20), draw(4) as u8, ALPHABET[draw(ALPHABET.len())]))
                    .collect();
                let mutated = mutate(&text, &edits);
                // With its own path, so that `#include`s of the model resolve.
                exercise_at(path.to_str().unwrap_or("model.l"), &mutated);
                runs += 1;
            }
        }
    }
    assert!(runs > 1000, "{runs} runs");
}
