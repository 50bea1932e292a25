//! Growing about 10⁵ vein nodes on one core (issue 12 item 6: under 1 s): the poplar
//! example's ovate blade of length 1, with the distances `sprig venation` would take for
//! `--kill-distance 0.0005 --birth-distance 0.003 --step 0.00025` (open) and the same for
//! a closed pattern, whose relative neighbourhoods cost more per node.

use criterion::{Criterion, criterion_group, criterion_main};
use sprig_venation::{Blade, Pattern, VenationParams, grow};
use std::hint::black_box;
use std::time::Duration;

/// W(v) of an ovate blade widest a fifth of the way up, pointed at the tip.
fn blade() -> Blade {
    Blade::from_fn(1.0, 257, |v| {
        let widest = 0.2;
        let t = if v < widest {
            0.4 + 0.6 * (v / widest).sqrt()
        } else {
            1.0 - ((v - widest) / (1.0 - widest)).powf(1.4)
        };
        0.78 * t.max(0.0)
    })
    .expect("a valid blade")
}

fn benches(c: &mut Criterion) {
    let blade = blade();
    for pattern in [Pattern::Open, Pattern::Closed] {
        let p = VenationParams::for_blade(&blade, pattern, 0.0005, 0.003, 0.00025);
        let n = grow(&blade, &p).expect("valid parameters").nodes.len();
        eprintln!("{pattern:?}: {n} nodes, {} steps", p.steps);
        let mut g = c.benchmark_group("venation");
        g.sample_size(10).measurement_time(Duration::from_secs(8));
        g.bench_function(format!("{pattern:?}_{n}_nodes"), |b| {
            b.iter(|| grow(black_box(&blade), black_box(&p)).expect("valid parameters"))
        });
        g.finish();
    }
}

criterion_group!(venation, benches);
criterion_main!(venation);
