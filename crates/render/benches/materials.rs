//! Material modules' cost in the path tracer (issue 5): 1000 leaves, each with its own
//! phong material, against the same leaves sharing one. Rendering (160², 8 spp, one
//! core) should be at most 10 % slower with unique materials.

use criterion::{Criterion, criterion_group, criterion_main};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn model(dir: &std::path::Path, diffuse_green: &str) -> sprig_render::Prepared {
    std::fs::create_dir_all(dir).expect("a scratch folder");
    let l = format!(
        "Lsystem: 1\nderivation length: 1001\nAxiom: B(0)\n\
         B(i) : i < 1000 --> [ /(i * 137.5) &(60) @Mt(\"phong\", 0,0,0, 0.1, {diffuse_green}, 0.1, 0.2,0.2,0.2, 20) \
         {{ .f(1) +(40) f(1) .-(80) f(1) . }} ] f(0.01) B(i + 1)\nendlsystem\n"
    );
    std::fs::write(dir.join("leaves.l"), l).expect("writes the L-system");
    std::fs::write(dir.join("leaves.v"), "material modules: on\n").expect("writes the view");
    let m = sprig_model::Model::open(&dir.join("leaves.l"), None).expect("loads");
    let built = m.scene(m.derive_options()).expect("builds");
    let settings = settings();
    sprig_render::prepare(&built.scene, &settings).expect("prepares")
}

fn settings() -> sprig_render::RenderSettings {
    sprig_render::RenderSettings {
        width: 160,
        height: 160,
        spp: 8,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let tmp = std::env::temp_dir().join(format!("sprig-bench-materials-{}", std::process::id()));
    let unique = model(&tmp.join("unique"), "0.3 + i * 0.0004");
    let shared = model(&tmp.join("shared"), "0.5");
    eprintln!(
        "materials: {} unique, {} shared",
        unique.scene.materials.len(),
        shared.scene.materials.len()
    );
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let mut g = c.benchmark_group("materials");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    for (name, p) in [
        ("1000 leaves, unique materials", &unique),
        ("1000 leaves, one shared material", &shared),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                one.install(|| {
                    sprig_render::render(p, &settings(), &AtomicBool::new(false), &mut |_| {})
                })
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&tmp);
}

criterion_group!(benches, bench);
criterion_main!(benches);
