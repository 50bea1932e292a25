//! Point-diffusion textures (thesis §7.2.1) at fill 0.1: the thesis's 100×100 and a
//! 1000×1000 one, to see that the cost is linear in elements (one scanline pass, four
//! neighbours and one random draw each). Throughput is in elements.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_hair::PointDiffusion;
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("point_diffusion");
    g.measurement_time(Duration::from_secs(3));
    for size in [100u32, 1000] {
        g.throughput(Throughput::Elements(u64::from(size) * u64::from(size)));
        g.bench_function(format!("{size}x{size}_fill_0.1"), |b| {
            b.iter(|| PointDiffusion::new(black_box(size), black_box(size), 0.1, 7))
        });
    }
    g.finish();
}

criterion_group!(diffusion, benches);
criterion_main!(diffusion);
