//! Point-sampled vein weights at random (u, v) on a daylily-like pattern (24 veins, Fig.
//! 6.10's width decay and control points, sprig's default jitter), unbranched and with 3
//! branchings. The unbranched veins are 0.008 of the blade wide at the base (a fifth of
//! their spacing); the branched ones 0.004, so that the tip's 192 veins still leave gaps,
//! and 0.008 again (`_wide`).
//! Random points are the worst case: a renderer's neighbouring queries fall in the same
//! band and region. Throughput is in queries; the target is 20 M per second on one core
//! (issue 11).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_pattern::{ParallelVeins, VeinParams};
use std::hint::black_box;
use std::time::Duration;

const QUERIES: usize = 4096;

/// Uniform points in [0, 1]², from a fixed xorshift stream so every run asks the same.
fn points() -> Vec<(f32, f32)> {
    let mut x = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 40) as f32 / (1u32 << 24) as f32
    };
    (0..QUERIES).map(|_| (next(), next())).collect()
}

fn benches(c: &mut Criterion) {
    let points = points();
    let mut g = c.benchmark_group("parallel_veins");
    g.throughput(Throughput::Elements(QUERIES as u64));
    g.measurement_time(Duration::from_secs(3));
    let cases = [
        (0, 0.008, 0.0, "weight_24_veins_0_branchings"),
        (3, 0.004, 0.5, "weight_24_veins_3_branchings"),
        // The unbranched width kept: the tip's veins nearly touch, most points are near one.
        (3, 0.008, 0.5, "weight_24_veins_3_branchings_wide"),
    ];
    for (branchings, width, fade, name) in cases {
        let veins = ParallelVeins::new(&VeinParams {
            branchings,
            fade,
            ..VeinParams::fig_6_10(24, width)
        })
        .expect("valid parameters");
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &(u, v) in &points {
                    sum += veins.weight(black_box(u), black_box(v), 1.0, 0.0);
                }
                sum
            })
        });
    }
    g.finish();
}

criterion_group!(veins, benches);
criterion_main!(veins);
