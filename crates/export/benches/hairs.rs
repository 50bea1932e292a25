//! Exporting a million hairs (issue 14's target: under 5 s, memory in proportion to the
//! output): 10⁶ hairs of a six-vertex template with varied lengths and radii, written as
//! glTF (instanced tubes), as USD text and as a USD crate file (one linear curve per hair).
//! The exporters use the calling thread only.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Quat;
use sprig_export::{ExportOptions, write_gltf, write_usda, write_usdc};
use sprig_scene::{Hair, HairSite, HairTemplate, Scene};
use std::time::Duration;

fn scene(n: u32) -> Scene {
    let mut s = Scene::default();
    s.appearances.push(Default::default());
    s.hair_templates.push(HairTemplate {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.0, 0.2, 0.0],
            [0.05, 0.4, 0.0],
            [0.12, 0.6, 0.02],
            [0.22, 0.78, 0.05],
            [0.35, 0.9, 0.1],
        ],
        radius_scales: vec![1.0, 0.9, 0.8, 0.6, 0.4, 0.2],
    });
    for k in 0..n {
        let [a, b, c, d] = sobol_burley::sample_4d(k & 0xffff, 0, 9 + (k >> 16));
        let lean = Quat::from_rotation_arc(
            glam::Vec3::Y,
            glam::Vec3::new(c - 0.5, 1.0, d - 0.5).normalize(),
        );
        s.hairs.push(Hair {
            base: [a * 10.0, 0.0, b * 10.0],
            rotation: lean.to_array(),
            length: 0.3 + 0.2 * c,
            radius: 0.003 + 0.002 * d,
            template: 0,
            site: HairSite::Front,
            appearance: 0,
        });
    }
    s
}

fn bench(c: &mut Criterion) {
    let s = scene(1_000_000);
    let dir = std::env::temp_dir().join("sprig-export-bench");
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let mut group = c.benchmark_group("export");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("glTF, 10^6 hairs as instanced tubes", |b| {
        b.iter(|| {
            write_gltf(
                &s,
                &dir.join("hairs.glb"),
                &ExportOptions::default(),
                true,
                None,
            )
            .expect("the glTF is written")
            .hairs
        })
    });
    group.bench_function("USD text, 10^6 hairs as curves", |b| {
        b.iter(|| {
            write_usda(&s, &dir.join("hairs.usda"), &ExportOptions::default(), None)
                .expect("the USD is written")
                .hairs
        })
    });
    group.bench_function("USD crate (usdc), 10^6 hairs as curves", |b| {
        b.iter(|| {
            write_usdc(&s, &dir.join("hairs.usdc"), &ExportOptions::default(), None)
                .expect("the USD is written")
                .hairs
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
