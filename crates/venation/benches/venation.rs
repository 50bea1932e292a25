//! Growing about 10⁵ vein nodes on one core (issue 12 item 6: under 1 s). An elliptic
//! blade of length 1, with D and d_k small enough for that many nodes.

use criterion::{Criterion, criterion_group, criterion_main};
use sprig_venation::{Blade, Pattern, VenationParams, grow};
use std::hint::black_box;
use std::time::Duration;

/// Open: about 10⁵ nodes (D = 0.0003, d_k = 0.0006, birth distances 0.0035, 2000 darts
/// per step, 400 steps). Closed patterns cost more per node (every source weighs its
/// relative neighbourhood), so they are timed on a coarser pattern of about 7·10⁴ nodes.
fn params(pattern: Pattern) -> VenationParams {
    let (step, birth, darts) = match pattern {
        Pattern::Open => (0.0003, 0.0035, 2000),
        Pattern::Closed => (0.0008, 0.008, 400),
    };
    VenationParams {
        pattern,
        step,
        kill_distance: 2.0 * step,
        birth_distance_sources: birth,
        birth_distance_veins: birth,
        influence_radius: 2.0 * birth,
        steps: 400,
        darts_per_step: darts,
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
