//! Derivation speed on the three kinds of models of issue 2:
//! (a) a bracketed D0L system, (b) a parametric model with conditions and arithmetic,
//! (c) context-sensitive signal propagation with `ignore:`.
//! Throughput is in modules produced (the sum of the string lengths of all steps).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};
use std::time::Duration;

/// (a) F -> F[+F]F[-F]F, 10 steps: 24.4 M modules.
const D0L: &str = "Lsystem: 1\nderivation length: 10\nAxiom: F\nF --> F[+F]F[-F]F\nendlsystem\n";

/// (b) An ABOP-style monopodial tree with two parameters, conditions and arithmetic.
const TREE: &str = "#define R1 0.9\n#define R2 0.6\n#define A0 45\n#define A2 45\n#define D 137.5\n#define WR 0.707\n\
Lsystem: 1\nderivation length: 19\nAxiom: A(1,10)\n\
A(l,w) : l > 0.0001 --> !(w)F(l)[&(A0)B(l*R2,w*WR)]/(D)A(l*R1,w*WR)\n\
B(l,w) : l > 0.0001 --> !(w)F(l)[-(A2)@vC(l*R2,w*WR)]C(l*R1,w*WR)\n\
C(l,w) : l > 0.0001 --> !(w)F(l)[+(A2)@vB(l*R2,w*WR)]B(l*R1,w*WR)\nendlsystem\n";

/// (c) A signal S climbs a branching structure that grows at the same time; every `a`
/// tests its left context across ignored turns and side branches.
const SIGNAL: &str = "Lsystem: 1\nderivation length: 13\nignore: +-/\nAxiom: S B\n\
B --> a[+B][-B]/aB\nS < a --> S\nS --> a\nendlsystem\n";

fn modules_produced(text: &str) -> u64 {
    let ls =
        LSystem::from_source("bench.l", text, &LoadOptions::default()).expect("valid L-system");
    let mut d = ls
        .derive(DeriveOptions::default())
        .expect("derivation starts");
    d.run().expect("derivation runs");
    d.stats().modules_produced
}

fn bench(c: &mut Criterion, name: &str, text: &str) {
    let ls =
        LSystem::from_source("bench.l", text, &LoadOptions::default()).expect("valid L-system");
    let mut g = c.benchmark_group("derive");
    g.throughput(Throughput::Elements(modules_produced(text)));
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(10));
    g.bench_function(name, |b| {
        b.iter(|| {
            let mut d = ls
                .derive(DeriveOptions {
                    final_pass: false,
                    ..DeriveOptions::default()
                })
                .expect("derivation starts");
            d.run().expect("derivation runs");
            d.module_count()
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench(c, "a_bracketed_d0l", D0L);
    bench(c, "b_parametric_tree", TREE);
    bench(c, "c_context_signal", SIGNAL);
}

criterion_group!(derive, benches);
criterion_main!(derive);
