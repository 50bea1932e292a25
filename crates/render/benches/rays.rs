//! Ray traversal speed on a plant of over a million triangles (the canopy example),
//! closest hit and shadow (any hit), one core, on two sets of incoherent rays (diffuse
//! bounces, cosine-distributed about the surface normal): from random points of all
//! leaves (most of them deep inside the canopy), and from the points the camera sees
//! (the first bounce of a render); and the coherent rays a render traces first: from the
//! camera, and from what it sees towards the sun. The rays from what the camera sees
//! leave it as the integrator's do (`math::offset_origin`). The BVH build is timed too.
//! Issue 4's target: at least 2 M incoherent rays per second per core. Both backends
//! where sprig was built with Embree (found by build.rs).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sprig_render::accel::{Backend, Geometry, Query, build};
use sprig_render::math::{Frame, Vec2, Vec3, cosine_hemisphere, offset_origin};
use std::path::Path;
use std::time::Duration;

/// The scene's triangles, its camera and the direction towards its sun.
fn canopy() -> (Geometry, sprig_render::camera::RayCamera, Vec3) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/canopy");
    let model = sprig_model::Model::open(&dir, None).expect("the canopy example loads");
    let built = model
        .scene(model.derive_options())
        .expect("the canopy builds");
    let settings = sprig_render::RenderSettings {
        width: 256,
        height: 256,
        ..Default::default()
    };
    let p = sprig_render::prepare(&built.scene, &settings).expect("prepares");
    let g = Geometry {
        triangles: p.scene.tris.iter().map(|t| t.p).collect(),
        ..Geometry::default()
    };
    let sun = p.lights.suns.first().map_or(Vec3::Y, |s| s.direction);
    (g, p.camera, sun)
}

/// Camera rays through the centres of a 256² image's pixels, tile by tile (16²), and a
/// shadow ray towards the sun from each point they hit.
fn camera_and_sun_rays(
    g: &Geometry,
    camera: &sprig_render::camera::RayCamera,
    sun: Vec3,
    accel: &dyn sprig_render::accel::Accelerator,
) -> (Vec<Query>, Vec<Query>) {
    let mut cam = Vec::new();
    for tile in 0..256u32 {
        for i in 0..256u32 {
            let x = (tile % 16) * 16 + i % 16;
            let y = (tile / 16) * 16 + i / 16;
            let (o, d) = camera.ray(x as f32 + 0.5, y as f32 + 0.5);
            cam.push(Query::new(o, d, f32::INFINITY));
        }
    }
    let mut hits = cam.clone();
    accel.intersect_batch(&mut hits);
    let sun = hits
        .iter()
        .filter_map(|q| {
            let h = q.hit?;
            let t = g.triangles[h.primitive as usize];
            let mut n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or(Vec3::Y);
            // Leaving on the sun's side, as close as the integrator's origins (a fixed
            // 1e-4 offset made these rays about 10 % cheaper for the BVH than a render's).
            if n.dot(sun) < 0.0 {
                n = -n;
            }
            Some(Query::new(
                offset_origin(q.origin + q.dir * h.t, n),
                sun,
                f32::INFINITY,
            ))
        })
        .collect();
    (cam, sun)
}

/// Traces `rays` in batches of 256 (the integrator's batches hold a tile's paths);
/// returns the hit count.
fn traced_in_batches(
    accel: &dyn sprig_render::accel::Accelerator,
    rays: &[Query],
    closest: bool,
) -> usize {
    let mut hits = 0;
    let mut batch = Vec::with_capacity(256);
    for chunk in rays.chunks(256) {
        batch.clear();
        batch.extend_from_slice(chunk);
        if closest {
            accel.intersect_batch(&mut batch);
        } else {
            accel.occluded_batch(&mut batch);
        }
        hits += batch.iter().filter(|q| q.hit.is_some()).count();
    }
    hits
}

/// Diffuse bounces from what the camera sees: one jittered camera ray per pixel of a
/// 256² image; from each hit, a cosine-distributed direction on the side it was hit from.
fn first_bounce_rays(
    g: &Geometry,
    camera: &sprig_render::camera::RayCamera,
    accel: &dyn sprig_render::accel::Accelerator,
) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for i in 0..256 * 256u32 {
        let [a, b, c, d] = sobol_burley::sample_4d(i, 1, 91);
        let (x, y) = ((i % 256) as f32 + a, (i / 256) as f32 + b);
        let (o, dir) = camera.ray(x, y);
        let Some(h) = accel.intersect(o, dir, f32::INFINITY) else {
            continue;
        };
        let t = g.triangles[h.primitive as usize];
        let mut nrm = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or(Vec3::Y);
        if nrm.dot(dir) > 0.0 {
            nrm = -nrm;
        }
        let p = offset_origin(o + dir * h.t, nrm);
        out.push((
            p,
            Frame::new(nrm).to_world(cosine_hemisphere(Vec2::new(c, d))),
        ));
    }
    out
}

/// Rays leaving surface points in cosine-weighted directions about the surface normal.
fn incoherent_rays(g: &Geometry, n: usize) -> Vec<(Vec3, Vec3)> {
    (0..n)
        .map(|i| {
            let h = sprig_render::sampler::hash(i as u32) as usize;
            let t = g.triangles[h % g.triangles.len()];
            let [a, b, c, d] = sobol_burley::sample_4d(i as u32, 0, 77);
            let (u, v) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            let p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
            let mut nrm = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or(Vec3::Y);
            if i % 2 == 1 {
                nrm = -nrm;
            }
            let dir = Frame::new(nrm).to_world(cosine_hemisphere(Vec2::new(c, d)));
            (p + nrm * 1e-4, dir)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let (g, camera, sun_dir) = canopy();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let rays = incoherent_rays(&g, 1 << 16);
    let queries: Vec<Query> = rays
        .iter()
        .map(|(o, d)| Query::new(*o, *d, f32::INFINITY))
        .collect();
    for backend in [Backend::Bvh, Backend::Embree] {
        if !backend.available() {
            continue;
        }
        let accel = one
            .install(|| build(&g, backend))
            .expect("the accelerator builds");
        let name = accel.name();
        eprintln!(
            "canopy: {} triangles, {name} built in {:.2} s",
            g.triangles.len(),
            accel.build_time().as_secs_f64()
        );
        let mut group = c.benchmark_group(format!("rays/{name}"));
        group.sample_size(10);
        group.measurement_time(Duration::from_secs(6));
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_function("incoherent closest hit, 1.2M triangles", |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|(o, d)| accel.intersect(*o, *d, f32::INFINITY).is_some())
                    .count()
            })
        });
        group.bench_function("incoherent shadow rays, 1.2M triangles", |b| {
            b.iter(|| {
                rays.iter()
                    .filter(|(o, d)| accel.occluded(*o, *d, f32::INFINITY))
                    .count()
            })
        });
        group.bench_function("incoherent closest hit, batched", |b| {
            b.iter(|| {
                let mut q = queries.clone();
                accel.intersect_batch(&mut q);
                q.iter().filter(|q| q.hit.is_some()).count()
            })
        });
        group.bench_function("incoherent shadow rays, batched", |b| {
            b.iter(|| {
                let mut q = queries.clone();
                accel.occluded_batch(&mut q);
                q.iter().filter(|q| q.hit.is_some()).count()
            })
        });
        let bounce = first_bounce_rays(&g, &camera, accel.as_ref());
        let bounce_queries: Vec<Query> = bounce
            .iter()
            .map(|(o, d)| Query::new(*o, *d, f32::INFINITY))
            .collect();
        group.throughput(Throughput::Elements(bounce.len() as u64));
        group.bench_function("first-bounce closest hit, batched", |b| {
            b.iter(|| {
                let mut q = bounce_queries.clone();
                accel.intersect_batch(&mut q);
                q.iter().filter(|q| q.hit.is_some()).count()
            })
        });
        group.bench_function("first-bounce shadow rays, batched", |b| {
            b.iter(|| {
                let mut q = bounce_queries.clone();
                accel.occluded_batch(&mut q);
                q.iter().filter(|q| q.hit.is_some()).count()
            })
        });
        // What a render traces first: camera rays (one per pixel), and from their hits
        // shadow rays towards the sun (one direction for all), in the tiles' order.
        let (cam, sun) = camera_and_sun_rays(&g, &camera, sun_dir, accel.as_ref());
        group.throughput(Throughput::Elements(cam.len() as u64));
        group.bench_function("camera closest hit, batched", |b| {
            b.iter(|| traced_in_batches(accel.as_ref(), &cam, true))
        });
        group.throughput(Throughput::Elements(sun.len() as u64));
        group.bench_function("sun shadow rays, batched", |b| {
            b.iter(|| traced_in_batches(accel.as_ref(), &sun, false))
        });
        group.finish();
        let mut build_group = c.benchmark_group(format!("build/{name}"));
        build_group.sample_size(10);
        build_group.bench_function("1.2M triangles, one thread", |b| {
            b.iter(|| {
                one.install(|| build(&g, backend))
                    .expect("the accelerator builds")
                    .build_time()
            })
        });
        build_group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
