//! Material modules' cost in the path tracer (issue 5): 1000 leaves, each with its own
//! phong material, against the same leaves sharing one. Rendering (160², 8 spp, one
//! core) should be at most 10 % slower with unique materials. The same leaves with the
//! leaf BDF (thesis Algorithm 3: translucent; translucent and fuzzy) show what its lobes
//! cost against phong. 200 strap blades (generalized cylinders) with Fig. 6.10's tree,
//! an outline and parallel veins (thesis §6.2), against the same blades with a plain
//! leaf BDF: the procedural textures should cost at most 15 %.

use criterion::{Criterion, criterion_group, criterion_main};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn model(dir: &std::path::Path, material: &str) -> sprig_render::Prepared {
    std::fs::create_dir_all(dir).expect("a scratch folder");
    let l = format!(
        "Lsystem: 1\nderivation length: 1001\nAxiom: B(0)\n\
         B(i) : i < 1000 --> [ /(i * 137.5) &(60) {material} \
         {{ .f(1) +(40) f(1) .-(80) f(1) . }} ] f(0.01) B(i + 1)\nendlsystem\n"
    );
    std::fs::write(dir.join("leaves.l"), l).expect("writes the L-system");
    std::fs::write(dir.join("leaves.v"), "material modules: on\n").expect("writes the view");
    let m = sprig_model::Model::open(&dir.join("leaves.l"), None).expect("loads");
    let built = m.scene(m.derive_options()).expect("builds");
    let settings = settings();
    sprig_render::prepare(&built.scene, &settings).expect("prepares")
}

/// 200 blades swept from an open contour, v fitted once along each, with `material`.
fn blades(dir: &std::path::Path, material: &str) -> sprig_render::Prepared {
    std::fs::create_dir_all(dir).expect("a scratch folder");
    let l = format!(
        "Lsystem: 1\nderivation length: 214\nAxiom: B(0)\n\
         B(i) : i < 200 --> [ /(i * 137.5) &(20 + i % 40) @Tx(1) {material} \
         @#(1) !(0.2) @Gs S(1) ] f(0.01) B(i + 1)\n\
         S(k) : k <= 12 --> &(2) !(0.25 - 0.018 * k) f(0.4) @Gc(2) S(k + 1)\n\
         S(k) : k > 12 --> @Ge(2)\nendlsystem\n"
    );
    std::fs::write(dir.join("b.l"), l).expect("writes the L-system");
    std::fs::write(
        dir.join("b.con"),
        "cver 1 3\nname: strap\npoints: 5 7\ntype: or\nsamples: 8\n\
         -1 0.1 0 2\n-0.5 0.02 0 1\n0 0 0 1\n0.5 0.02 0 1\n1 0.1 0 2\n",
    )
    .expect("writes the contour");
    // The invisible texture that fits texture space along each blade.
    image::RgbImage::from_pixel(1, 1, image::Rgb([255, 255, 255]))
        .save(dir.join("t.png"))
        .expect("writes the texture");
    std::fs::write(
        dir.join("b.v"),
        "material modules: on\ncontour: 1 b.con\ntexture: F: t.png I: T: 1\n\
         line style: cylinder\ncontour sides: 12\nviewpoint: 0,3.5,-5\n\
         view reference point: 0,2.2,0\nprojection: perspective\nviewing angle: 50\n",
    )
    .expect("writes the view");
    let m = sprig_model::Model::open(&dir.join("b.l"), None).expect("loads");
    let built = m.scene(m.derive_options()).expect("builds");
    sprig_render::prepare(&built.scene, &settings()).expect("prepares")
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
    let phong = |green: &str| format!("@Mt(\"phong\", 0,0,0, 0.1, {green}, 0.1, 0.2,0.2,0.2, 20)");
    let unique = model(&tmp.join("unique"), &phong("0.3 + i * 0.0004"));
    let shared = model(&tmp.join("shared"), &phong("0.5"));
    let leaf = model(&tmp.join("leaf"), "@Mt(\"leaf_bdf\", transparency = 0)");
    let fuzzy = model(
        &tmp.join("fuzzy"),
        "@Mt(\"leaf_bdf\", transparency = 0.25, cone_angle = 15)",
    );
    let plain = blades(&tmp.join("plain"), "@Mt(\"leaf_bdf\", transparency = 0)");
    let veined = blades(
        &tmp.join("veined"),
        "@Mt(\"blend\", \"%m\", \"%m\", \"%m\") @Ms(\"outline\", 0.02) \
         @Ms(\"transmission\", 0.6, 0.94, 0.1, 0.5) @Ms(\"leaf_bdf\", \"%m\", transparency = 0) \
         @Ms(\"blend\", \"%m\", 0.5, 0.66, 0.22, 0.12, 0.32, 0.05) \
         @Ms(\"parallel_veins\", 16, 0.008, 1.6, 20, 0, 0)",
    );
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
        ("1000 leaves, leaf_bdf", &leaf),
        ("1000 leaves, leaf_bdf with fuzzy translucency", &fuzzy),
        ("200 blades, leaf_bdf", &plain),
        (
            "200 blades, outline and parallel veins (Fig. 6.10)",
            &veined,
        ),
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
