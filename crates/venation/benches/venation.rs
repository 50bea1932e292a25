//! Growing about 10⁵ vein nodes on one core (issue 12 item 6: under 1 s). An elliptic
//! blade of length 1, open pattern, with D and d_k small enough for that many nodes.

use criterion::{Criterion, criterion_group, criterion_main};
use sprig_venation::{Blade, Pattern, VenationParams, grow};
use std::hint::black_box;
use std::time::Duration;

fn params(pattern: Pattern) -> VenationParams {
    VenationParams {
        pattern,
        step: 0.0008,
        kill_distance: 0.0016,
        birth_distance_sources: 0.008,
        birth_distance_veins: 0.008,
        influence_radius: 0.016,
        steps: 400,
        darts_per_step: 400,
        ..VenationParams::default()
    }
}

fn benches(c: &mut Criterion) {
    let blade =
        Blade::from_fn(1.0, 65, |v| 0.6 * (std::f32::consts::PI * v).sin().max(0.0)).unwrap();
    for pattern in [Pattern::Open, Pattern::Closed] {
        let p = params(pattern);
        let n = grow(&blade, &p).unwrap().nodes.len();
        eprintln!("{pattern:?}: {n} nodes");
        let mut g = c.benchmark_group("venation");
        g.sample_size(10).measurement_time(Duration::from_secs(5));
        g.bench_function(format!("{pattern:?}_{n}_nodes"), |b| {
            b.iter(|| grow(black_box(&blade), black_box(&p)).unwrap())
        });
        g.finish();
    }
}

criterion_group!(venation, benches);
criterion_main!(venation);
