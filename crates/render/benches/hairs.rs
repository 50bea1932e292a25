//! Ray traversal speed through fur (thesis Ch. 7: plants with up to a million hairs):
//! 25 000 curled hairs of four segments each (10⁵ curve segments) on a 10 × 10 patch,
//! traced on one core by the built-in BVH and, where sprig was built with Embree,
//! by Embree's cone curves. Two sets of rays: incoherent rays from inside
//! the fur layer (the bounces between hairs) and rays from above into it (camera and
//! sky directions), closest hit and shadow (any hit), batched as the path tracer traces.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Quat;
use sprig_render::accel::{Backend, Query};
use sprig_render::math::Vec3;
use sprig_scene::{Hair, HairSite, HairTemplate, Scene};
use std::time::Duration;

fn fur() -> Scene {
    let mut s = Scene::default();
    s.appearances.push(Default::default());
    s.hair_templates.push(HairTemplate {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.0, 0.3, 0.0],
            [0.1, 0.55, 0.0],
            [0.25, 0.75, 0.0],
            [0.45, 0.85, 0.0],
        ],
        radius_scales: vec![1.0, 0.9, 0.7, 0.5, 0.3],
    });
    for k in 0..25_000u32 {
        let [a, b, c, d] = sobol_burley::sample_4d(k & 0xffff, 0, 5 + (k >> 16));
        let lean = Quat::from_rotation_arc(
            glam::Vec3::Y,
            glam::Vec3::new(c - 0.5, 1.0, d - 0.5).normalize(),
        );
        let twist = Quat::from_axis_angle(glam::Vec3::Y, std::f32::consts::TAU * c);
        s.hairs.push(Hair {
            base: [a * 10.0, 0.0, b * 10.0],
            rotation: (lean * twist).to_array(),
            length: 0.4,
            radius: 0.004,
            template: 0,
            site: HairSite::Front,
            appearance: 0,
        });
    }
    s.camera.eye = [5.0, 6.0, 15.0];
    s.camera.target = [5.0, 0.0, 5.0];
    s.camera.fov = 40.0;
    s
}

fn direction(u: f32, v: f32) -> Vec3 {
    let z = 2.0 * u - 1.0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * v;
    Vec3::new(r * phi.cos(), z, r * phi.sin())
}

fn bench(c: &mut Criterion) {
    let scene = fur();
    for backend in [Backend::Bvh, Backend::Embree] {
        if backend.available() {
            bench_backend(c, &scene, backend);
        }
    }
}

fn bench_backend(c: &mut Criterion, scene: &Scene, backend: Backend) {
    let settings = sprig_render::RenderSettings {
        accel: backend,
        ..Default::default()
    };
    let p = sprig_render::prepare(scene, &settings).expect("the fur prepares");
    let accel = &p.scene.accel;
    eprintln!(
        "fur: {}, built in {:.3} s",
        p.scene.stats(),
        accel.build_time().as_secs_f64()
    );
    let n = 1u32 << 16;
    let inside: Vec<Query> = (0..n)
        .map(|i| {
            let [a, b, c, d] = sobol_burley::sample_4d(i, 0, 17);
            let o = Vec3::new(1.0 + 8.0 * a, 0.35 * c, 1.0 + 8.0 * b);
            Query::new(
                o,
                direction(d, sprig_render::sampler::hash(i) as f32 / 4294967296.0),
                f32::INFINITY,
            )
        })
        .collect();
    let above: Vec<Query> = (0..n)
        .map(|i| {
            let [a, b, c, d] = sobol_burley::sample_4d(i, 1, 17);
            let target = Vec3::new(1.0 + 8.0 * a, 0.2, 1.0 + 8.0 * b);
            let mut dir = direction(c, d);
            dir.y = dir.y.abs().max(0.2);
            let dir = dir.normalize();
            Query::new(target + dir * 3.0, -dir, f32::INFINITY)
        })
        .collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group(format!("hairs/{}", accel.name()));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    group.throughput(Throughput::Elements(n as u64));
    for (name, rays) in [("inside the fur", &inside), ("from above", &above)] {
        let mut q = rays.clone();
        accel.intersect_batch(&mut q);
        let hits = q.iter().filter(|q| q.hit.is_some()).count();
        eprintln!(
            "{name}: {:.0} % of the rays hit a hair",
            100.0 * hits as f64 / n as f64
        );
        group.bench_function(format!("closest hit, {name}, 10^5 segments"), |b| {
            b.iter(|| {
                one.install(|| {
                    let mut q = rays.clone();
                    accel.intersect_batch(&mut q);
                    q.iter().filter(|q| q.hit.is_some()).count()
                })
            })
        });
        group.bench_function(format!("shadow rays, {name}, 10^5 segments"), |b| {
            b.iter(|| {
                one.install(|| {
                    let mut q = rays.clone();
                    accel.occluded_batch(&mut q);
                    q.iter().filter(|q| q.hit.is_some()).count()
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
