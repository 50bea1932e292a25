//! Hairs in whole renders (thesis Ch. 7, §7.4): rays hit them at the analytic distance,
//! a tuft casts a shadow, white hairs in a white sky converge to white (the hair BSDF in
//! the path tracer), and a tuft shows where it stands in a small image (saved as a PNG
//! under `$SPRIG_TEST_IMAGES` when that is set, to look at).

use super::*;
use glam::Quat;
use sprig_material::{Node, Value};
use sprig_scene::{Hair, HairSite, HairTemplate};

/// A hair of the scene's template 0 at `base`, its template's +y turned onto `dir`.
fn hair(base: [f32; 3], dir: Vec3, length: f32, radius: f32) -> Hair {
    Hair {
        base,
        rotation: Quat::from_rotation_arc(Vec3::Y, dir.normalize()).to_array(),
        length,
        radius,
        template: 0,
        site: HairSite::Front,
        appearance: 0,
    }
}

/// A curved template: three segments bending towards +x, tapering to a third.
fn curl() -> HairTemplate {
    HairTemplate {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [0.0, 0.4, 0.0],
            [0.15, 0.75, 0.0],
            [0.4, 1.0, 0.0],
        ],
        radius_scales: vec![1.0, 0.8, 0.6, 0.33],
    }
}

/// A white floor quad in y = 0, 6 × 6 about the origin, its front facing up.
fn floor(s: &mut Scene) {
    let mut m = Mesh::new(MeshKind::Polygon);
    quad(
        &mut m,
        [
            [-3.0, 0.0, 3.0],
            [3.0, 0.0, 3.0],
            [3.0, 0.0, -3.0],
            [-3.0, 0.0, -3.0],
        ],
        [0.0, 1.0, 0.0],
    );
    s.meshes.push(m);
}

#[test]
fn rays_hit_hairs_at_the_analytic_distance() {
    let mut s = base(0.5);
    s.hair_templates.push(curl());
    // Along +y from the origin, length 2, radius 0.1: the first segment runs from y = 0
    // to 0.8, its radius from 0.1 to 0.08.
    s.hairs.push(hair([0.0; 3], Vec3::Y, 2.0, 0.1));
    // Along +x from (0, 0, 3), template 1 (straight), length 4, radius 0.05.
    s.hair_templates.push(HairTemplate::straight());
    s.hairs.push(Hair {
        template: 1,
        ..hair([0.0, 0.0, 3.0], Vec3::X, 4.0, 0.05)
    });
    s.camera = camera([0.0, 1.0, 8.0], [0.0, 1.0, 0.0], 30.0);
    let p = prepare(&s, &RenderSettings::default()).unwrap();
    let rs = &p.scene;
    assert_eq!(rs.hair_segment_count(), 3 + 1);
    assert_eq!(rs.curve_materials.len(), 4);
    // Halfway up the first segment the radius is 0.09.
    let h = rs
        .accel
        .intersect(Vec3::new(0.0, 0.4, -5.0), Vec3::Z, f32::INFINITY)
        .expect("the hair is hit");
    assert!((h.t - (5.0 - 0.09)).abs() < 1e-4, "t {}", h.t);
    let (k, seg) = rs.curve(h.primitive).expect("a curve segment");
    assert_eq!(k, 0);
    assert!((h.u - 0.5).abs() < 1e-3 && (seg.p1 - Vec3::new(0.0, 0.8, 0.0)).length() < 1e-5);
    // The straight hair, from above at x = 1.
    let h = rs
        .accel
        .intersect(Vec3::new(1.0, 2.0, 3.0), -Vec3::Y, f32::INFINITY)
        .expect("the second hair is hit");
    assert!((h.t - 1.95).abs() < 1e-4, "t {}", h.t);
    assert_eq!(rs.curve(h.primitive).map(|c| c.0), Some(3));
    // Past the tip: nothing.
    assert!(
        rs.accel
            .intersect(Vec3::new(4.5, 2.0, 3.0), -Vec3::Y, f32::INFINITY)
            .is_none()
    );
    // Shadow rays are blocked by hairs.
    assert!(rs.accel.occluded(Vec3::new(0.0, 0.4, -5.0), Vec3::Z, 10.0));
}

/// A point light above a floor, a dense layer of horizontal hairs between; a camera low
/// over the floor (below the hairs) sees the floor under them. Direct light only.
/// `see_through`: the hairs' colour has transparency 0.5 (which hairs ignore), so shadow
/// rays go through the path that collects every hit (`all_hits`).
fn shadow_scene(with_hairs: bool, see_through: bool) -> (Scene, RenderSettings) {
    let mut s = base(1.0);
    let mut entries = vec![MaterialColor::flat([1.0; 3]); 300];
    entries[258].transparency = 0.5;
    s.colors = ColorTable::new(false, entries);
    s.appearances.push(Appearance {
        color: 258,
        back_color: 258,
        ..Appearance::default()
    });
    floor(&mut s);
    s.hair_templates.push(HairTemplate::straight());
    if with_hairs {
        // 41 hairs along x, 0.05 apart in z, radius 0.02: 80 % of the light blocked.
        for i in 0..41 {
            let z = -1.0 + 0.05 * i as f32;
            s.hairs.push(Hair {
                appearance: if see_through { 1 } else { 0 },
                ..hair([-1.0, 1.5, z], Vec3::X, 2.0, 0.02)
            });
        }
    }
    s.lights.push(sprig_scene::Light {
        kind: LightKind::Point {
            position: [0.0, 3.0, 0.0],
        },
        ambient: [0.0; 3],
        diffuse: [1.0; 3],
        specular: [0.0; 3],
        attenuation: [1.0, 0.0, 0.0],
    });
    s.camera = camera([0.0, 0.6, 4.0], [0.0, 0.0, 0.0], 6.0);
    let settings = RenderSettings {
        width: 16,
        height: 16,
        spp: 16,
        mode: Mode::Direct,
        lights: LightSettings {
            sun: SunSetting::FromView,
            sky: SkySetting::Off,
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    };
    (s, settings)
}

#[test]
fn a_tuft_casts_a_shadow() {
    // The view file's point light is made to give the same irradiance at the scene's
    // centre, which the hairs move: the same radiance for all.
    let floor_light = |s: &Scene, settings: &RenderSettings| {
        let mut p = prepare(s, settings).unwrap();
        p.lights.spheres[0].radiance = Vec3::splat(300.0);
        let m = mean(&render(&p, settings, &AtomicBool::new(false), &mut |_| {})).x;
        (m, p.scene.any_transparent)
    };
    let (lit, settings) = shadow_scene(false, false);
    let (a, _) = floor_light(&lit, &settings);
    assert!(a > 0.0, "{a}");
    for see_through in [false, true] {
        let (b, any_transparent) = floor_light(&shadow_scene(true, see_through).0, &settings);
        assert_eq!(any_transparent, see_through);
        // Light passes between the hairs: 20 % straight down, about 22 % from the
        // floor's points to the whole light (traced: 21 to 24 %).
        assert!(
            (b / a - 0.22).abs() < 0.04,
            "lit {a}, under the hairs {b} ({see_through})"
        );
    }
}

/// A tuft of white diffuse hairs in a uniform white sky (the furnace): whatever light
/// bounces between the hairs, every pixel converges to 1 (the hair BSDF's albedo is 1
/// and the integrator weighs it by |sin θ| and its pdf consistently).
#[test]
fn white_hairs_in_a_white_furnace() {
    let mut s = base(1.0);
    s.hair_templates.push(curl());
    for i in 0..7 {
        for j in 0..7 {
            let (x, z) = (i as f32 * 0.12 - 0.36, j as f32 * 0.12 - 0.36);
            let dir = Vec3::new(x, 1.0, z);
            s.hairs.push(hair([x, -0.5, z], dir, 1.0, 0.04));
        }
    }
    s.camera = camera([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], 40.0);
    let settings = furnace(16, 128, 64);
    assert_white(&run(&s, &settings));
}

/// A tuft of curled, brownish hairs with a `hair` shade node, lit by the sun and sky
/// against black: pixels over the tuft are lit, pixels beside it stay black.
#[test]
fn a_tuft_shows_where_it_stands() {
    let mut s = base(0.5);
    let n = Node::new(
        "hair",
        [
            ("diffuse", Value::linear([0.5, 0.3, 0.15])),
            ("specular", Value::linear([0.3, 0.3, 0.3])),
            ("specular_power", Value::Float(30.0)),
            ("backscatter", Value::Float(0.3)),
        ],
    );
    let root = s.materials.intern(n);
    s.materials.add_material(root);
    s.appearances[0].material = Some(root.0);
    s.hair_templates.push(curl());
    // 200 hairs from a disc of radius 0.3 about the origin, leaning outwards, twisted.
    for k in 0..200u32 {
        let (u, v) = (sobol_burley::sample(k, 0, 1), sobol_burley::sample(k, 1, 1));
        let (r, a) = (0.3 * u.sqrt(), std::f32::consts::TAU * v);
        let (x, z) = (r * a.cos(), r * a.sin());
        let dir = Vec3::new(x, 0.6, z);
        let twist = Quat::from_axis_angle(Vec3::Y, a);
        let mut h = hair([x, -0.6, z], dir, 1.0, 0.01);
        h.rotation = (Quat::from_array(h.rotation) * twist).to_array();
        s.hairs.push(h);
    }
    s.background = [0.0; 3];
    s.camera = camera([0.0, 0.0, 3.5], [0.0, 0.0, 0.0], 40.0);
    let settings = sun_lit(96, 32);
    let p = prepare(&s, &settings).unwrap();
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    assert!(p.scene.materials[0].hair.is_some());
    let film = render(&p, &settings, &AtomicBool::new(false), &mut |_| {});
    if let Some(dir) = std::env::var_os("SPRIG_TEST_IMAGES") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        let img = film.to_rgb8(1.0);
        img.save(dir.join("hair_tuft.png")).unwrap();
        let big = image::imageops::resize(&img, 384, 384, image::imageops::FilterType::Nearest);
        big.save(dir.join("hair_tuft_x4.png")).unwrap();
    }
    // The tuft spans about x ∈ [−0.7, 0.7], y ∈ [−0.6, 0.4] at z = 0; the view is
    // 2·3.5·tan 20° ≈ 2.55 wide: columns ~22 to ~74, rows ~30 to ~70 of 96.
    let lit = |x0: u32, x1: u32, y0: u32, y1: u32| {
        let mut n = 0;
        for y in y0..y1 {
            for x in x0..x1 {
                n += (film.pixel(x, y).max_element() > 0.02) as u32;
            }
        }
        n as f32 / ((x1 - x0) * (y1 - y0)) as f32
    };
    let centre = lit(40, 56, 40, 60);
    let corners = lit(0, 12, 0, 12) + lit(84, 96, 84, 96);
    assert!(centre > 0.3, "centre {centre}");
    assert_eq!(corners, 0.0);
}

/// 10⁵ hair segments: what each costs in the render scene (curve, material) and the
/// accelerator (primitive, id maps, nodes). Printed with `--nocapture`.
#[test]
fn hair_segments_are_compact() {
    let mut s = base(0.5);
    s.hair_templates.push(curl());
    for k in 0..100_000u32 / 3 + 1 {
        let (u, v) = (
            sobol_burley::sample(k & 0xffff, 0, 2 + (k >> 16)),
            sobol_burley::sample(k & 0xffff, 1, 2 + (k >> 16)),
        );
        s.hairs
            .push(hair([u * 10.0, 0.0, v * 10.0], Vec3::Y, 0.2, 0.002));
    }
    s.camera = camera([5.0, 2.0, 20.0], [5.0, 0.0, 5.0], 40.0);
    let p = prepare(&s, &RenderSettings::default()).unwrap();
    let rs = &p.scene;
    let n = rs.hair_segment_count();
    assert_eq!(n, 3 * s.hairs.len());
    let scene_bytes = std::mem::size_of_val(rs.curves.as_slice())
        + std::mem::size_of_val(rs.curve_materials.as_slice());
    let accel_bytes = rs.accel.memory_bytes().unwrap_or(0);
    let (a, b) = (scene_bytes as f64 / n as f64, accel_bytes as f64 / n as f64);
    eprintln!(
        "{}: {a:.1} bytes/segment in the scene, {b:.1} in the accelerator",
        rs.stats()
    );
    assert!(rs.stats().contains(&format!("{n} hair segments")));
    assert_eq!(a, 36.0);
    assert!(b < 160.0, "{b} bytes per segment in the accelerator");
}

/// Backlit hairs (thesis §7.4, Fig. 7.7's halo) glow when they scatter forward
/// (Goldman's κ < 0) and hardly when they scatter back (κ > 0); lit from the front, the
/// other way round.
#[test]
fn backscatter_decides_the_backlit_halo() {
    let glow = |kappa: f32, towards_sun: Vec3| {
        let mut s = base(0.5);
        let n = Node::new(
            "hair",
            [
                ("diffuse", Value::linear([0.8; 3])),
                ("specular", Value::linear([0.0; 3])),
                ("backscatter", Value::Float(kappa)),
            ],
        );
        let root = s.materials.intern(n);
        s.materials.add_material(root);
        s.appearances[0].material = Some(root.0);
        s.hair_templates.push(HairTemplate::straight());
        for i in 0..9 {
            let x = -0.8 + 0.2 * i as f32;
            s.hairs.push(hair([x, -1.0, 0.0], Vec3::Y, 2.0, 0.03));
        }
        s.background = [0.0; 3];
        s.camera = camera([0.0, 0.0, 4.0], [0.0, 0.0, 0.0], 40.0);
        let settings = RenderSettings {
            width: 24,
            height: 24,
            spp: 16,
            mode: Mode::Direct,
            lights: LightSettings {
                sun: SunSetting::Direction(towards_sun),
                sky: SkySetting::Off,
                ..LightSettings::default()
            },
            ..RenderSettings::default()
        };
        mean(&run(&s, &settings)).x
    };
    let behind = Vec3::new(0.0, 0.2, -1.0).normalize();
    let (forward, back) = (glow(-0.8, behind), glow(0.8, behind));
    assert!(forward > 5.0 * back && back > 0.0, "{forward} vs {back}");
    let front = Vec3::new(0.0, 0.2, 1.0).normalize();
    let (forward, back) = (glow(-0.8, front), glow(0.8, front));
    assert!(back > 5.0 * forward, "{back} vs {forward}");
}

/// Chiang et al.'s hair (`model` 1) in the white furnace: a white hair (no absorption)
/// loses no energy, so a tuft in a white sky converges to white as the Kajiya–Kay one
/// does (the integrator's h, |sin θ| weight and pdf agree with the BSDF's).
#[test]
fn white_chiang_hairs_in_a_white_furnace() {
    let mut s = base(1.0);
    let root = s.materials.intern(chiang_node([1.0; 3], 0.3));
    s.materials.add_material(root);
    s.appearances[0].material = Some(root.0);
    s.hair_templates.push(curl());
    for i in 0..7 {
        for j in 0..7 {
            let (x, z) = (i as f32 * 0.12 - 0.36, j as f32 * 0.12 - 0.36);
            s.hairs
                .push(hair([x, -0.5, z], Vec3::new(x, 1.0, z), 1.0, 0.04));
        }
    }
    s.camera = camera([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], 40.0);
    let settings = furnace(16, 128, 64);
    let p = prepare(&s, &settings).unwrap();
    assert!(matches!(
        p.scene.materials[0].hair.map(|h| h.model),
        Some(crate::hair_bsdf::HairModel::Chiang(_))
    ));
    let m = mean(&render(&p, &settings, &AtomicBool::new(false), &mut |_| {}));
    assert!((m - Vec3::ONE).abs().max_element() < 0.01, "mean {m:?}");
}

/// A `hair` node with `model` 1 (Chiang et al. 2016), colour `diffuse`.
fn chiang_node(diffuse: [f32; 3], roughness: f32) -> Node {
    Node::new(
        "hair",
        [
            ("diffuse", Value::linear(diffuse)),
            ("model", Value::Int(1)),
            ("roughness", Value::Float(roughness)),
        ],
    )
}

/// A sunlit tuft of brownish hairs rendered with Chiang's model: every pixel finite and
/// non-negative, and the image's mean within a factor of 3 of Kajiya–Kay's with the same
/// colour (the models differ in lobes, not in how much light a brown tuft returns).
#[test]
fn a_chiang_tuft_is_finite_and_comparable() {
    let render_tuft = |n: Node| {
        let mut s = base(0.5);
        let root = s.materials.intern(n);
        s.materials.add_material(root);
        s.appearances[0].material = Some(root.0);
        s.hair_templates.push(curl());
        for k in 0..200u32 {
            let (u, v) = (sobol_burley::sample(k, 0, 1), sobol_burley::sample(k, 1, 1));
            let (r, a) = (0.3 * u.sqrt(), std::f32::consts::TAU * v);
            let (x, z) = (r * a.cos(), r * a.sin());
            s.hairs
                .push(hair([x, -0.6, z], Vec3::new(x, 0.6, z), 1.0, 0.01));
        }
        s.background = [0.0; 3];
        s.camera = camera([0.0, 0.0, 3.5], [0.0, 0.0, 0.0], 40.0);
        let settings = sun_lit(32, 32);
        run(&s, &settings)
    };
    let brown = [0.5, 0.3, 0.15];
    let chiang = render_tuft(chiang_node(brown, 0.3));
    for y in 0..chiang.height {
        for x in 0..chiang.width {
            let c = chiang.pixel(x, y);
            assert!(
                c.is_finite() && c.min_element() >= 0.0,
                "pixel ({x}, {y}) {c}"
            );
        }
    }
    let kk = render_tuft(Node::new("hair", [("diffuse", Value::linear(brown))]));
    if let Some(dir) = std::env::var_os("SPRIG_TEST_IMAGES") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (film, name) in [(&chiang, "hair_tuft_chiang"), (&kk, "hair_tuft_kk")] {
            let img = film.to_rgb8(1.0);
            let big = image::imageops::resize(&img, 256, 256, image::imageops::FilterType::Nearest);
            big.save(dir.join(format!("{name}_x8.png"))).unwrap();
        }
    }
    let (a, b) = (mean(&chiang).x, mean(&kk).x);
    eprintln!("tuft mean red: Chiang {a}, Kajiya–Kay {b}");
    assert!(a > b / 3.0 && a < 3.0 * b, "Chiang {a} vs Kajiya–Kay {b}");
}
