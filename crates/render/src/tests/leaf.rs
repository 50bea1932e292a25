//! The leaf BDF in whole renders (thesis Ch. 5): front and back lighting (Fig. 5.2, 5.4),
//! translucency, fuzzy translucency against a checkerboard (§5.3.2, Fig. 5.6),
//! translucent shadows through two layers (§5.3.1), path splitting (`samples`).

use super::*;
use sprig_material::{Node, Value};

fn node(shader: &str, params: &[(&str, Value)]) -> Node {
    Node::new(shader, params.iter().map(|(n, v)| (*n, v.clone())))
}

fn rgb(r: f32, g: f32, b: f32) -> Value {
    Value::linear([r, g, b])
}

/// Appearance `k` of `s` gets the material tree `root` (interned in `s.materials`).
fn give(s: &mut Scene, k: usize, n: Node) {
    let root = s.materials.intern(n);
    s.materials.add_material(root);
    s.appearances[k].material = Some(root.0);
}

/// A 2 × 2 leaf in the plane z = 0 (its front faces +z), filling the view of a camera
/// on the +z axis.
fn leaf_scene(params: &[(&str, Value)]) -> Scene {
    let mut s = base(0.5);
    give(&mut s, 0, node("leaf_bdf", params));
    let mut m = Mesh::new(MeshKind::Polygon);
    quad(
        &mut m,
        [
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ],
        [0.0, 0.0, 1.0],
    );
    s.meshes.push(m);
    s.camera = camera([0.0, 0.0, 4.0], [0.0, 0.0, 0.0], 20.0);
    s
}

fn settings(sun: Option<Vec3>, sky: SkySetting, spp: u32, size: u32) -> RenderSettings {
    RenderSettings {
        width: size,
        height: size,
        spp,
        background: Some(Background::Color(Vec3::ZERO)),
        lights: LightSettings {
            sun: sun.map_or(SunSetting::Off, |d| SunSetting::Direction(d.normalize())),
            sky,
            ..LightSettings::default()
        },
        ..RenderSettings::default()
    }
}

fn lum(c: Vec3) -> f32 {
    crate::math::luminance(c)
}

/// Fig. 5.2 and 5.4: with the default parameters (transmittance above reflectance) a
/// leaf is brighter lit from behind than from the front; a specular highlight shows only
/// when it is lit from the front.
#[test]
fn a_leaf_is_brighter_lit_from_behind_and_has_no_highlight_then() {
    let s = leaf_scene(&[]);
    let front = mean(&run(
        &s,
        &settings(Some(Vec3::new(0.8, 0.3, 1.0)), SkySetting::Off, 16, 16),
    ));
    let back = mean(&run(
        &s,
        &settings(Some(Vec3::new(0.8, 0.3, -1.0)), SkySetting::Off, 16, 16),
    ));
    assert!(
        lum(back) > 1.15 * lum(front),
        "back {back:?}, front {front:?}"
    );
    // The backlit leaf is the more saturated (value and saturation adjust the front).
    let sat = |c: Vec3| (c.max_element() - c.min_element()) / c.max_element();
    assert!(sat(back) > sat(front), "back {back:?}, front {front:?}");

    let shiny = leaf_scene(&[
        ("specular", rgb(0.5, 0.5, 0.5)),
        ("specular_power", Value::Float(200.0)),
    ]);
    let ratio = |sun: Vec3| {
        let f = run(&shiny, &settings(Some(sun), SkySetting::Off, 16, 33));
        lum(f.pixel(16, 16)) / lum(f.pixel(1, 1))
    };
    let lit_front = ratio(Vec3::Z);
    let lit_back = ratio(-Vec3::Z);
    assert!(lit_front > 2.0, "no highlight from the front: {lit_front}");
    assert!(
        (lit_back - 1.0).abs() < 0.1,
        "a highlight from behind: {lit_back}"
    );
}

/// Translucency 0: the sun behind the leaf adds nothing; what is seen is the sky's
/// light reflected on the front.
#[test]
fn without_translucency_a_backlit_leaf_shows_only_front_light() {
    let s = leaf_scene(&[("translucency", Value::Float(0.0))]);
    let sun = Some(Vec3::new(0.3, 0.2, -1.0));
    let dark = mean(&run(&s, &settings(sun, SkySetting::Off, 16, 8)));
    assert!(dark.max_element() < 1e-6, "{dark:?}");
    // A sky on the front side only (z > 0 is "up" for the gradient's zenith).
    let sky = SkySetting::Constant(Vec3::splat(0.5));
    let with_sun = mean(&run(&s, &settings(sun, sky.clone(), 64, 8)));
    let sky_only = mean(&run(&s, &settings(None, sky, 64, 8)));
    assert!(
        (with_sun - sky_only).abs().max_element() < 0.02 * sky_only.max_element(),
        "{with_sun:?} vs {sky_only:?}"
    );
}

/// An emissive checkerboard at distance `d` behind a black, fully transparent leaf of
/// cone angle `cone`: the gradient energy (sum of squared neighbour differences) of the
/// image seen through it.
fn gradient_energy(cone: f32, d: f32) -> f64 {
    let mut s = leaf_scene(&[
        ("diffuse", rgb(0.0, 0.0, 0.0)),
        ("specular", rgb(0.0, 0.0, 0.0)),
        ("translucency", Value::Float(1.0)),
        ("transparency", Value::Float(1.0)),
        ("cone_angle", Value::Float(cone)),
        ("samples", Value::Int(4)),
    ]);
    s.colors.set(
        258,
        MaterialColor {
            emission: [1.0; 3],
            ..MaterialColor::flat([0.0; 3])
        },
    );
    s.colors.set(259, MaterialColor::flat([0.0; 3]));
    for c in [258, 259] {
        s.appearances.push(Appearance {
            color: c,
            back_color: c,
            ..Appearance::default()
        });
    }
    let mut board = Mesh::new(MeshKind::Polygon);
    let cell = 0.25;
    for i in 0..12 {
        for j in 0..12 {
            let (x, y) = (-1.5 + i as f32 * cell, -1.5 + j as f32 * cell);
            let b = board.positions.len() as u32;
            for c in [[x, y], [x + cell, y], [x + cell, y + cell], [x, y + cell]] {
                board.vertex(
                    [c[0], c[1], -d],
                    [0.0, 0.0, 1.0],
                    [0.0; 2],
                    [1.0, 0.0, 0.0, 1.0],
                );
            }
            let a = 1 + ((i + j) % 2) as u32;
            board.triangle([b, b + 1, b + 2], Side::Front, a, 0);
            board.triangle([b, b + 2, b + 3], Side::Front, a, 0);
        }
    }
    s.meshes.push(board);
    s.camera = camera([0.0, 0.0, 20.0], [0.0, 0.0, 0.0], 4.0);
    let f = run(&s, &settings(None, SkySetting::Off, 64, 48));
    let mut e = 0.0f64;
    for y in 0..f.height - 1 {
        for x in 0..f.width - 1 {
            let l = lum(f.pixel(x, y)) as f64;
            e += (lum(f.pixel(x + 1, y)) as f64 - l).powi(2);
            e += (lum(f.pixel(x, y + 1)) as f64 - l).powi(2);
        }
    }
    e
}

/// §5.3.2, Fig. 5.6: seen through a transparent leaf with cone angle 0 the board is
/// sharp; it blurs as the cone opens and as the board moves away from the leaf.
#[test]
fn fuzzy_translucency_blurs_with_cone_angle_and_distance() {
    let by_cone: Vec<f64> = [0.0, 3.0, 8.0, 20.0]
        .iter()
        .map(|&c| gradient_energy(c, 0.4))
        .collect();
    assert!(by_cone[0] > 100.0, "the sharp board: {by_cone:?}");
    assert!(by_cone.windows(2).all(|w| w[1] < w[0]), "{by_cone:?}");
    let by_distance: Vec<f64> = [0.05, 0.3, 1.0]
        .iter()
        .map(|&d| gradient_energy(6.0, d))
        .collect();
    assert!(
        by_distance.windows(2).all(|w| w[1] < w[0]),
        "{by_distance:?}"
    );
}

/// §5.3.1: the ground behind two layers with shadow scales s1 and s2 receives s1·s2 of
/// the light (and s1 or s2 behind one of them), in direct lighting and in path tracing.
/// The layers (at heights 1 and 1.6, x in ±0.5) are black; the sun shines along (1, 1, 0),
/// so their shadows fall on x ∈ [−1.5, −0.5] and [−2.1, −1.1].
#[test]
fn shadows_through_two_layers_multiply() {
    let (s1, s2) = (0.5f32, 0.4f32);
    let mut s = base(0.5);
    for (k, scale) in [(1usize, s1), (2, s2)] {
        s.appearances.push(s.appearances[0]);
        let black = s
            .materials
            .intern(node("lambert", &[("diffuse", rgb(0.0, 0.0, 0.0))]));
        let shadow = s
            .materials
            .intern(node("shadow_scale", &[("scale", rgb(scale, scale, scale))]));
        give(
            &mut s,
            k,
            node(
                "material",
                &[
                    ("surface", Value::Node(black)),
                    ("shadow", Value::Node(shadow)),
                ],
            ),
        );
    }
    let mut m = Mesh::new(MeshKind::Polygon);
    quad(
        &mut m,
        [
            [-4.0, 0.0, 4.0],
            [4.0, 0.0, 4.0],
            [4.0, 0.0, -4.0],
            [-4.0, 0.0, -4.0],
        ],
        [0.0, 1.0, 0.0],
    );
    for (k, h) in [(1u32, 1.0f32), (2, 1.6)] {
        let b = m.positions.len() as u32;
        for c in [[-0.5, 2.0], [0.5, 2.0], [0.5, -2.0], [-0.5, -2.0]] {
            m.vertex(
                [c[0], h, c[1]],
                [0.0, 1.0, 0.0],
                [0.0; 2],
                [1.0, 0.0, 0.0, 1.0],
            );
        }
        m.triangle([b, b + 1, b + 2], Side::Front, k, 0);
        m.triangle([b, b + 2, b + 3], Side::Front, k, 0);
    }
    s.meshes.push(m);
    s.camera = Camera {
        up: [0.0, 0.0, -1.0],
        ..camera([0.0, 10.0, 0.0], [0.0, 0.0, 0.0], 28.0)
    };
    let w = 160u32;
    // The pixel column that sees the ground at world x (the camera's right is +x).
    let column = |x: f32| {
        let half = 10.0 * (14f32).to_radians().tan();
        ((x / half + 1.0) / 2.0 * w as f32) as u32
    };
    for mode in [Mode::Direct, Mode::Path] {
        let mut set = settings(Some(Vec3::new(1.0, 1.0, 0.0)), SkySetting::Off, 64, w);
        set.mode = mode;
        let f = run(&s, &set);
        let at = |x: f32| {
            let c = column(x);
            let mut sum = Vec3::ZERO;
            for y in 75..85 {
                for dx in 0..3 {
                    sum += f.pixel(c - 1 + dx, y);
                }
            }
            sum / 30.0
        };
        let open = at(2.0);
        for (x, want) in [(-1.3, s1 * s2), (-1.8, s2), (-0.85, s1)] {
            let got = at(x) / open;
            assert!(
                (got - Vec3::splat(want)).abs().max_element() < 0.03,
                "{mode:?} at x = {x}: {got:?}, want {want}"
            );
        }
    }
}

/// `samples` splits a path at its first scattering: the image has the same mean and
/// less noise.
#[test]
fn splitting_at_the_first_hit_keeps_the_mean_and_lowers_the_noise() {
    let sky = SkySetting::Gradient {
        zenith: Vec3::new(0.3, 0.4, 0.8),
        horizon: Vec3::splat(0.8),
    };
    let render = |samples: i32| {
        let s = leaf_scene(&[("samples", Value::Int(samples))]);
        run(
            &s,
            &settings(Some(Vec3::new(0.3, 0.2, -1.0)), sky.clone(), 4, 24),
        )
    };
    let (one, eight) = (render(1), render(8));
    let (m1, m8) = (mean(&one), mean(&eight));
    assert!(
        (m1 - m8).abs().max_element() < 0.03 * m8.max_element(),
        "{m1:?} vs {m8:?}"
    );
    let spread = |f: &Film, m: Vec3| {
        let mut v = 0.0f32;
        for y in 0..f.height {
            for x in 0..f.width {
                v += (lum(f.pixel(x, y)) - lum(m)).powi(2);
            }
        }
        v
    };
    assert!(spread(&eight, m8) < 0.5 * spread(&one, m1));
}

/// §5.2: the side seen picks the diffuse colour: `diffuse` on the front (the face's
/// front side, by its geometric normal), `back_diffuse` behind.
#[test]
fn the_back_of_a_leaf_shows_its_back_colour() {
    let mut s = leaf_scene(&[
        ("diffuse", rgb(0.1, 0.4, 0.05)),
        ("back_diffuse", rgb(0.5, 0.1, 0.05)),
        ("translucency", Value::Float(0.0)),
    ]);
    let front = mean(&run(
        &s,
        &settings(Some(Vec3::new(0.8, 0.3, 1.0)), SkySetting::Off, 8, 8),
    ));
    s.camera = camera([0.0, 0.0, -4.0], [0.0, 0.0, 0.0], 20.0);
    let back = mean(&run(
        &s,
        &settings(Some(Vec3::new(0.8, 0.3, -1.0)), SkySetting::Off, 8, 8),
    ));
    assert!(front.y > 2.0 * front.x, "front {front:?}");
    assert!(back.x > 2.0 * back.y, "back {back:?}");
}
