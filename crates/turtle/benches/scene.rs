//! Turtle interpretation into a scene (issue 3's target: a string of 10^6 modules with
//! 10^5 cylinder segments becomes a scene in under 0.5 s on one core). Throughput is in
//! triangles made.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_lsystem::{Derivation, DeriveOptions, LSystem, LoadOptions};
use sprig_scene::LineStyle;
use sprig_turtle::{GeometrySettings, SceneBuilder, Settings, Turtle};
use std::time::Duration;

/// 10^5 units of ten modules each (`@Gc(n)` is three): a generalized cylinder winding
/// through space, with colour changes, one control point a unit.
fn lsystem(strips: u32) -> String {
    format!(
        "Lsystem: 1\nderivation length: 6\nAxiom: !(0.5)@Gs X(5)\n\
         X(n) : n > 0 --> X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)X(n-1)\n\
         X(n) : n == 0 --> /(3)+(2)&(1)!(0.1);(1),(1)f(0.1)@Gc({strips})\nendlsystem\n"
    )
}

fn build(d: &mut Derivation) -> usize {
    let geometry = GeometrySettings {
        line_style: LineStyle::Cylinder,
        ..GeometrySettings::default()
    };
    let mut b = SceneBuilder::new(Turtle::new(Settings::default()), geometry);
    d.interpret(&mut b).expect("interpretation runs");
    b.scene().triangle_count()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scene");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    for strips in [1, 4] {
        let text = lsystem(strips);
        let ls = LSystem::from_source("bench.l", &text, &LoadOptions::default()).expect("valid");
        let mut d = ls
            .derive(DeriveOptions::default())
            .expect("derivation starts");
        d.run().expect("derivation runs");
        assert_eq!(d.module_count(), 1_000_004);
        let triangles = build(&mut d);
        g.throughput(Throughput::Elements(triangles as u64));
        g.bench_function(
            format!("1M modules, 100k control points, {strips} strip(s)"),
            |b| b.iter(|| build(&mut d)),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
