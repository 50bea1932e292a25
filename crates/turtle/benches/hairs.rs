//! Hair placement (issue 13 item 5: 10^6 hairs placed in under 1 s on one core): a
//! generalized cylinder of 100 segments, 32 sides, radius 1 and length 10, with front
//! hairs at density 16 000 (about 10^6 hairs), and the same string without hairs for the
//! cylinder's own cost.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_lsystem::{Derivation, DeriveOptions, LSystem, LoadOptions};
use sprig_scene::LineStyle;
use sprig_turtle::{GeometrySettings, SceneBuilder, Settings, Turtle};
use std::time::Duration;

fn lsystem(hairs: &str) -> String {
    format!(
        "Lsystem: 1\nderivation length: 1\nAxiom: !(2)@!(32){hairs}@Gs X\n\
         X --> f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)\
         f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Gc(1)f(0.1)@Ge(1)\n\
         endlsystem\n"
    )
}

fn build(d: &mut Derivation) -> usize {
    let geometry = GeometrySettings {
        line_style: LineStyle::Cylinder,
        ..GeometrySettings::default()
    };
    let mut b = SceneBuilder::new(Turtle::new(Settings::default()), geometry);
    d.interpret(&mut b).expect("interpretation runs");
    b.scene().hairs.len()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("hairs");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    for (name, hairs) in [("none", ""), ("density_16000", "@Hf(1)@Hd(16000)")] {
        let text = lsystem(hairs);
        let ls = LSystem::from_source("bench.l", &text, &LoadOptions::default()).expect("valid");
        let mut d = ls
            .derive(DeriveOptions::default())
            .expect("derivation starts");
        d.run().expect("derivation runs");
        let n = build(&mut d);
        eprintln!("{name}: {n} hairs");
        g.throughput(Throughput::Elements(n.max(1) as u64));
        g.bench_function(name, |b| b.iter(|| build(&mut d)));
    }
    g.finish();
}

criterion_group!(hairs, bench);
criterion_main!(hairs);
