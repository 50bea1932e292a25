//! String output (issue 15): cpfg's `%g` of float parameters, which dominates
//! `sprig derive` on parametric models. `percent_g` formats 10^5 floats of a typical
//! spread with the float formatter (`write_g6`) and with the general one (`write_g`,
//! through Rust's exact `{:e}`); `write_text` writes a parametric tree's string.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_lsystem::cfmt::{write_g, write_g6};
use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};

/// Floats as parametric models make them: lengths and widths shrinking by ratios.
fn floats() -> Vec<f32> {
    let mut x = 1.0f32;
    (0..100_000)
        .map(|i| {
            x = if x < 1e-4 { 1.7 } else { x * 0.73 };
            if i % 3 == 0 { -x * 137.5 } else { x }
        })
        .collect()
}

fn percent_g(c: &mut Criterion) {
    let xs = floats();
    let mut g = c.benchmark_group("percent_g");
    g.throughput(Throughput::Elements(xs.len() as u64));
    let mut out = Vec::with_capacity(2 << 20);
    g.bench_function("write_g6", |b| {
        b.iter(|| {
            out.clear();
            xs.iter().for_each(|&x| write_g6(x, &mut out));
            out.len()
        })
    });
    g.bench_function("write_g", |b| {
        b.iter(|| {
            out.clear();
            xs.iter().for_each(|&x| write_g(x as f64, 6, &mut out));
            out.len()
        })
    });
    g.finish();
}

const TREE: &str = "Lsystem: 1\nderivation length: 16\nAxiom: A(1,0.1)\n\
A(l,w) --> !(w)F(l)[+(27.5)/(137.5)A(l*0.73,w*0.707)]-(13.3)A(l*0.91,w*0.83)\n\
F(l) --> F(l*1.01)\nendlsystem\n";

fn write_text(c: &mut Criterion) {
    let ls = LSystem::from_source("tree.l", TREE, &LoadOptions::default()).expect("valid");
    let mut d = ls.derive(DeriveOptions::default()).expect("starts");
    d.run().expect("runs");
    let s = d.string();
    let mut g = c.benchmark_group("output");
    g.throughput(Throughput::Elements(s.len() as u64));
    g.sample_size(10);
    let mut out = Vec::with_capacity(64 << 20);
    g.bench_function("write_text", |b| {
        b.iter(|| {
            out.clear();
            sprig_lsystem::output::write_text(&s, &mut out).expect("to memory");
            out.len()
        })
    });
    g.finish();
}

criterion_group!(output, percent_g, write_text);
criterion_main!(output);
