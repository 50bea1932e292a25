//! A full 2048² texture set (mask, colour, bump, specular) of a realistic pattern (issue
//! 12 item 2: under 0.5 s on two cores). The pattern is grown once in the setup on an
//! ovate blade of length 1 and width 0.6. The D = 0.002, d_k = 0.004 and birth
//! distances 0.02 grow only about 3·10³ nodes, so this takes D = 0.001, d_k = 0.002,
//! birth distances 0.006, 1000 darts per step over 300 steps: about 1.7·10⁴ nodes open
//! and 2.9·10⁴ closed.

use criterion::{Criterion, criterion_group, criterion_main};
use sprig_venation::{Blade, Pattern, TextureParams, VenationParams, grow, rasterize};
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let blade = Blade::from_fn(1.0, 65, |v| {
        0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
    })
    .unwrap();
    let tp = TextureParams {
        width: 2048,
        height: 2048,
        ..TextureParams::default()
    };
    for pattern in [Pattern::Open, Pattern::Closed] {
        let vp = VenationParams {
            pattern,
            step: 0.001,
            kill_distance: 0.002,
            birth_distance_sources: 0.006,
            birth_distance_veins: 0.006,
            influence_radius: 0.012,
            darts_per_step: 1000,
            steps: 300,
            ..VenationParams::default()
        };
        let v = grow(&blade, &vp).unwrap();
        let n = v.nodes.len();
        eprintln!(
            "{pattern:?}: {n} nodes, {} edges, {} rayon threads",
            v.edges.len(),
            rayon::current_num_threads()
        );
        let mut g = c.benchmark_group("textures");
        g.sample_size(10).measurement_time(Duration::from_secs(8));
        g.bench_function(format!("{pattern:?}_{n}_nodes_2048x2048"), |b| {
            b.iter(|| rasterize(black_box(&v), black_box(&blade), black_box(&tp)).unwrap())
        });
        g.finish();
    }
}

criterion_group!(textures, benches);
criterion_main!(textures);
