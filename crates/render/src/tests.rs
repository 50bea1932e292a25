//! Physics tests of the whole renderer: white furnace, a sphere light's irradiance against
//! the analytic value, error falling with the sample count, the same image on any thread
//! count, interruption keeping what was computed.

use super::*;
use sprig_scene::{
    Appearance, Camera, ColorTable, MaterialColor, Mesh, MeshKind, Projection, Side,
};
use std::sync::atomic::{AtomicBool, Ordering};

/// A scene with a colour table whose entry 257 is `albedo` (grey).
fn base(albedo: f32) -> Scene {
    let mut s = Scene {
        colors: ColorTable::new(false, vec![MaterialColor::flat([albedo; 3]); 300]),
        ..Scene::default()
    };
    s.appearances.push(Appearance {
        color: 257,
        back_color: 257,
        ..Appearance::default()
    });
    s
}

fn quad(mesh: &mut Mesh, corners: [[f32; 3]; 4], normal: [f32; 3]) {
    let b = mesh.positions.len() as u32;
    for c in corners {
        mesh.vertex(c, normal, [0.0, 0.0], [1.0, 0.0, 0.0, 1.0]);
    }
    mesh.triangle([b, b + 1, b + 2], Side::Front, 0, 0);
    mesh.triangle([b, b + 2, b + 3], Side::Front, 0, 0);
}

fn camera(eye: [f32; 3], target: [f32; 3], fov: f32) -> Camera {
    Camera {
        eye,
        target,
        up: [0.0, 1.0, 0.0],
        projection: Projection::Perspective,
        fov,
        ..Camera::default()
    }
}

/// A white furnace: a uniform white sky from every direction, no sun, the sky as the
/// background; `size`² pixels.
fn furnace(size: u32, spp: u32, max_depth: u32) -> RenderSettings {
    RenderSettings {
        width: size,
        height: size,
        spp,
        max_depth,
        background: Some(Background::Sky),
        lights: LightSettings {
            sun: SunSetting::Off,
            sky: SkySetting::Uniform(Vec3::ONE),
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    }
}

/// A furnace's image: white on average within 1 %, every pixel within 10 %.
fn assert_white(film: &Film) {
    let m = mean(film);
    assert!(
        (m - Vec3::ONE).abs().max_element() < 0.01,
        "furnace mean {m:?}"
    );
    let mut worst = 0.0f32;
    for y in 0..film.height {
        for x in 0..film.width {
            worst = worst.max((film.pixel(x, y) - Vec3::ONE).abs().max_element());
        }
    }
    assert!(worst < 0.1, "worst pixel off by {worst}");
}

/// The sun from (−0.5, 0.6, 0.6) and the default sky, `size`² pixels.
fn sun_lit(size: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: size,
        height: size,
        spp,
        lights: LightSettings {
            sun: SunSetting::Direction(Vec3::new(-0.5, 0.6, 0.6)),
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    }
}

fn run(scene: &Scene, s: &RenderSettings) -> Film {
    let p = prepare(scene, s).unwrap();
    render(&p, s, &AtomicBool::new(false), &mut |_| {})
}

fn mean(film: &Film) -> Vec3 {
    let mut m = Vec3::ZERO;
    for y in 0..film.height {
        for x in 0..film.width {
            m += film.pixel(x, y);
        }
    }
    m / (film.width * film.height) as f32
}

/// A white sphere and a folded white sheet (which sees itself) in a uniform white sky:
/// every pixel converges to 1.
#[test]
fn white_furnace() {
    let mut s = base(1.0);
    s.spheres.push(sprig_scene::Sphere {
        center: [0.6, 0.0, 0.0],
        radius: 0.5,
        appearance: 0,
        module: 0,
    });
    let mut m = Mesh::new(MeshKind::Polygon);
    quad(
        &mut m,
        [
            [-1.0, -0.5, -0.5],
            [-0.2, -0.5, -0.5],
            [-0.2, 0.5, -0.5],
            [-1.0, 0.5, -0.5],
        ],
        [0.0, 0.0, 1.0],
    );
    quad(
        &mut m,
        [
            [-1.0, -0.5, -0.5],
            [-1.0, 0.5, -0.5],
            [-1.0, 0.5, 0.5],
            [-1.0, -0.5, 0.5],
        ],
        [1.0, 0.0, 0.0],
    );
    for k in 0..m.triangles.len() {
        let t = m.triangles[k];
        m.triangle([t[0], t[2], t[1]], Side::Back, 0, 0);
    }
    s.meshes.push(m);
    s.camera = camera([0.0, 0.0, 4.0], [0.0, 0.0, 0.0], 40.0);
    let settings = furnace(24, 256, 64);
    let film = run(&s, &settings);
    assert_white(&film);
}

/// A fur of lossless hairs (bent, tapering, crossing each other) in a uniform white sky:
/// light bounces between hairs as long as it likes and every pixel still converges to
/// 1, for both hair models (the integrator's hair vertices, spawn points and shadow
/// rays neither lose nor make light).
#[test]
fn hairs_in_a_white_furnace() {
    use crate::hair_bsdf::{HairModel, HairParams};
    use crate::hair_chiang::ChiangParams;
    let mut s = base(1.0);
    s.hair_templates.push(sprig_scene::HairTemplate {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.0, 0.4, 0.0],
            [0.15, 0.7, 0.0],
            [0.4, 0.9, 0.1],
        ],
        radius_scales: vec![1.0, 0.8, 0.6, 0.4],
    });
    for k in 0..1500u32 {
        let [a, b, c, d] = sobol_burley::sample_4d(k, 0, 7);
        let lean = glam::Quat::from_rotation_arc(
            glam::Vec3::Y,
            glam::Vec3::new(c - 0.5, 1.0, d - 0.5).normalize(),
        );
        let twist = glam::Quat::from_axis_angle(glam::Vec3::Y, std::f32::consts::TAU * c);
        s.hairs.push(sprig_scene::Hair {
            base: [a - 0.5, -0.4, b - 0.5],
            rotation: (lean * twist).to_array(),
            length: 0.8,
            radius: 0.004,
            template: 0,
            site: sprig_scene::HairSite::Front,
            appearance: 0,
        });
    }
    s.camera = camera([0.0, 0.0, 1.6], [0.0, 0.0, 0.0], 40.0);
    let settings = furnace(16, 256, 1000);
    let kajiya_kay = HairParams::new(Vec3::ONE, Vec3::ZERO, 20.0, 0.0);
    let chiang = HairParams {
        model: HairModel::Chiang(ChiangParams::from_color(Vec3::ONE, 0.3, 1.55, 2.0)),
        ..kajiya_kay
    };
    for (params, tolerance) in [(chiang, 0.01), (kajiya_kay, 0.03)] {
        let mut p = prepare(&s, &settings).unwrap();
        assert!(p.scene.hair_segment_count() == 4500);
        for m in &p.scene.curve_materials {
            p.scene.materials[*m as usize].hair = Some(params);
        }
        let film = render(&p, &settings, &AtomicBool::new(false), &mut |_| {});
        let m = mean(&film);
        assert!(
            (m - Vec3::ONE).abs().max_element() < tolerance,
            "{:?}: furnace mean {m:?}",
            params.model
        );
    }
}

/// A white plane lit by a sphere light straight above: radiance (1/π) · E with
/// E = π L (r/d)².
#[test]
fn sphere_light_irradiance_is_analytic() {
    let mut s = base(1.0);
    let mut m = Mesh::new(MeshKind::Polygon);
    quad(
        &mut m,
        [
            [-5.0, 0.0, 5.0],
            [5.0, 0.0, 5.0],
            [5.0, 0.0, -5.0],
            [-5.0, 0.0, -5.0],
        ],
        [0.0, 1.0, 0.0],
    );
    s.meshes.push(m);
    s.camera = Camera {
        up: [0.0, 0.0, -1.0],
        ..camera([0.0, 1.0, 0.0], [0.0, 0.0, 0.0], 5.0)
    };
    let (r, d) = (0.5f32, 2.0f32);
    let radiance = 3.0;
    s.lights.push(sprig_scene::Light {
        kind: LightKind::Point {
            position: [0.0, d, 0.0],
        },
        ambient: [0.0; 3],
        diffuse: [1.0; 3],
        specular: [0.0; 3],
        attenuation: [1.0, 0.0, 0.0],
    });
    let settings = RenderSettings {
        width: 8,
        height: 8,
        spp: 256,
        mode: Mode::Direct,
        lights: LightSettings {
            sky: SkySetting::Off,
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    };
    let mut p = prepare(&s, &settings).unwrap();
    // Put the sphere light where the test wants it.
    p.lights.spheres[0] = SphereLight {
        center: Vec3::new(0.0, d, 0.0),
        radius: r,
        radiance: Vec3::splat(radiance),
    };
    let film = render(&p, &settings, &AtomicBool::new(false), &mut |_| {});
    let want = radiance * (r / d).powi(2);
    let got = mean(&film).x;
    assert!(
        (got - want).abs() < 0.01 * want,
        "radiance {got}, analytic {want}"
    );
}

/// A small plant-like scene under sun and sky for convergence tests.
fn leaves() -> Scene {
    let mut s = base(0.6);
    let mut m = Mesh::new(MeshKind::Polygon);
    for k in 0..6 {
        let y = k as f32 * 0.3;
        let a = k as f32 * 1.1;
        let (c, sn) = (a.cos(), a.sin());
        quad(
            &mut m,
            [
                [0.0, y, 0.0],
                [c, y + 0.2, sn],
                [c + 0.3 * -sn, y + 0.4, sn + 0.3 * c],
                [0.3 * -sn, y + 0.2, 0.3 * c],
            ],
            [0.0, 1.0, 0.0],
        );
    }
    s.meshes.push(m);
    s.camera = camera([0.5, 1.0, 4.0], [0.0, 0.8, 0.0], 45.0);
    s
}

fn settings(spp: u32) -> RenderSettings {
    RenderSettings {
        width: 32,
        height: 32,
        spp,
        lights: LightSettings {
            sun: SunSetting::Direction(Vec3::new(0.4, 1.0, 0.3)),
            ground: Some(Vec3::splat(0.3)),
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    }
}

fn rmse(a: &Film, b: &Film) -> f64 {
    let mut e = 0.0f64;
    for y in 0..a.height {
        for x in 0..a.width {
            let d = a.pixel(x, y) - b.pixel(x, y);
            e += d.length_squared() as f64;
        }
    }
    (e / (a.width * a.height * 3) as f64).sqrt()
}

#[test]
fn error_falls_with_the_sample_count() {
    let s = leaves();
    let reference = run(&s, &settings(2048));
    let errors: Vec<f64> = [4, 16, 64, 256]
        .iter()
        .map(|&n| rmse(&run(&s, &settings(n)), &reference))
        .collect();
    // Monte Carlo error falls as 1/√spp: a factor 2 for four times the samples (the
    // stratified sampler does at least as well).
    for w in errors.windows(2) {
        assert!(w[1] < w[0] * 0.62, "errors {errors:?}");
    }
}

#[test]
fn same_image_on_any_thread_count() {
    let s = leaves();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| run(&s, &settings(8)));
    let b = three.install(|| run(&s, &settings(8)));
    assert_eq!(a.sum, b.sum);
    // Another seed gives another image.
    let c = run(
        &s,
        &RenderSettings {
            seed: 9,
            ..settings(8)
        },
    );
    assert_ne!(a.sum, c.sum);
}

#[test]
fn cancelling_keeps_what_was_computed() {
    let s = leaves();
    let p = prepare(&s, &settings(64)).unwrap();
    let cancel = AtomicBool::new(false);
    let mut passes = 0;
    let film = render(&p, &settings(64), &cancel, &mut |pr| {
        passes += 1;
        // Passes of 1, 2, 4 … samples.
        if pr.samples >= 3 {
            cancel.store(true, Ordering::Relaxed);
        }
    });
    let (lo, hi) = film.sample_range();
    assert_eq!((lo, hi, passes), (3, 3, 2));
    assert!(mean(&film).max_element() > 0.0);
}

#[test]
fn direct_and_ambient_modes() {
    let s = leaves();
    let path = mean(&run(&s, &settings(64)));
    let direct = mean(&run(
        &s,
        &RenderSettings {
            mode: Mode::Direct,
            ..settings(64)
        },
    ));
    let ambient = mean(&run(
        &s,
        &RenderSettings {
            mode: Mode::Ambient(Vec3::splat(0.2)),
            ..settings(64)
        },
    ));
    // Indirect light only adds; a constant ambient term adds too.
    assert!(
        direct.x < path.x && direct.x < ambient.x,
        "{direct:?} {path:?} {ambient:?}"
    );
}

/// The batched path tracer gives exactly what the one-path-at-a-time one gives.
#[test]
fn batched_paths_equal_single_paths() {
    let s = leaves();
    let settings = settings(1);
    let p = prepare(&s, &settings).unwrap();
    let integrator = Integrator {
        scene: &p.scene,
        lights: &p.lights,
        max_depth: 8,
        mode: Mode::Path,
        background: p.background,
        clamp: f32::INFINITY,
        cone: p.camera.pixel_cone(),
    };
    let mut paths = Vec::new();
    let mut single = Vec::new();
    let mut rays = 0;
    for i in 0..300u32 {
        let (x, y) = ((i % 32) as f32 + 0.5, (i / 32) as f32 * 3.0 + 0.5);
        let (o, d) = p.camera.ray(x, y);
        let mut sampler = sampler::PixelSampler::new(i, 0, 0);
        paths.push(integrator.start(o, d, sampler));
        single.push(integrator.radiance(o, d, &mut sampler, &mut rays));
    }
    integrator.radiance_batch(&mut paths, &mut rays);
    for (a, b) in paths.iter().zip(&single) {
        assert_eq!(a.l, *b);
    }
    assert!(single.iter().any(|l| l.max_element() > 0.0));
}

/// `--clamp-indirect` limits light after a bounce only: direct light is unchanged, and a
/// tiny clamp leaves little more than the direct light.
#[test]
fn clamping_touches_only_indirect_light() {
    let s = leaves();
    let free = run(&s, &settings(16));
    let clamped = run(
        &s,
        &RenderSettings {
            clamp_indirect: Some(1e-4),
            ..settings(16)
        },
    );
    let direct = run(
        &s,
        &RenderSettings {
            mode: Mode::Direct,
            ..settings(16)
        },
    );
    let (f, c, d) = (mean(&free), mean(&clamped), mean(&direct));
    assert!(
        c.x < f.x && c.x < d.x * 1.2 + 1e-3,
        "free {f:?}, clamped {c:?}, direct {d:?}"
    );
    // Camera rays and direct light are never clamped: above the direct-only image's
    // mean minus noise (sky light by BSDF sampling at the first hit counts as direct).
    assert!(c.x > 0.8 * d.x, "clamped {c:?}, direct {d:?}");
}

mod hair;
mod leaf;
