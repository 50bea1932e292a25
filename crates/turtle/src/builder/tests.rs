use super::*;
use crate::Settings;
use glam::{DVec3, Vec3};
use sprig_lsystem::{Derivation, DeriveOptions, LSystem, LoadOptions};
use sprig_scene::vector::Unit;
use sprig_scene::{Mesh, MeshKind, Side};
use std::collections::HashMap;

/// The builder after interpreting an axiom (no productions).
fn built(axiom: &str, geometry: GeometrySettings) -> SceneBuilder {
    let text = format!("Lsystem: 1\nderivation length: 0\nAxiom: {axiom}\nendlsystem\n");
    let ls = LSystem::from_source("t.l", &text, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut d = Derivation::new(&ls, DeriveOptions::default()).unwrap();
    let mut b = SceneBuilder::new(Turtle::new(Settings::default()), geometry);
    d.interpret(&mut b).unwrap();
    b
}

/// The scene of an axiom (no productions).
fn build(axiom: &str, geometry: GeometrySettings) -> Scene {
    built(axiom, geometry).into_scene()
}

fn cylinders() -> GeometrySettings {
    GeometrySettings {
        line_style: LineStyle::Cylinder,
        ..GeometrySettings::default()
    }
}

/// An open contour: a half circle of radius 1 from +x over +y to −x, as B-spline control
/// points dense enough that the curve stays on the circle within 0.1 %.
fn half_circle() -> Contour {
    let n = 61;
    let points = (0..n)
        .map(|i| {
            let a = std::f64::consts::PI * (i as f64 - 1.0) / (n as f64 - 3.0);
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    Contour {
        name: "half".into(),
        points,
        closed: false,
    }
}

fn gc_meshes(s: &Scene) -> Vec<&Mesh> {
    s.meshes
        .iter()
        .filter(|m| matches!(m.kind, MeshKind::GeneralizedCylinder { .. }))
        .collect()
}

#[test]
fn closed_cylinder_area_is_the_prisms() {
    // Radius 1.5 (width 3), length 4, 32 sides: cpfg's circle is inscribed.
    let s = build("!(3)@!(32)@Gsf(4)@Ge(3)", cylinders());
    let m = gc_meshes(&s);
    assert_eq!(m.len(), 1);
    let n = 32.0f64;
    let prism = n * 3.0 * (std::f64::consts::PI / n).sin() * 4.0;
    assert!(
        (m[0].area() - prism).abs() < 1e-4 * prism,
        "{} vs {prism}",
        m[0].area()
    );
    let analytic = 2.0 * std::f64::consts::PI * 1.5 * 4.0;
    assert!((m[0].area() - analytic).abs() / analytic < 0.007);
    assert_eq!(m[0].triangles.len(), 2 * 32 * 3);
    assert!(m[0].sides.iter().all(|s| *s == Side::Front));
    assert_eq!(m[0].segments.len(), 3);
    // The Hermite axis (tangents 1.2 × length) spaces the rings unevenly along a
    // straight axis; together they measure its length.
    let axis: f32 = m[0].segments.iter().map(|s| s.axis).sum();
    assert!((axis - 4.0).abs() < 1e-5, "{axis}");
    let seg = m[0].segments[1];
    assert_eq!(seg.axis, seg.mid_arc);
    let rim = n * 3.0 * (std::f64::consts::PI / n).sin();
    assert!((seg.top_rim as f64 - rim).abs() < 1e-4 && (seg.bottom_rim as f64 - rim).abs() < 1e-4);
    // Vertex normals point outwards, as the front faces do.
    for (i, t) in m[0].triangles.iter().enumerate() {
        let n = Vec3::from(m[0].face_normal(i));
        let c = m[0].positions[t[0] as usize];
        assert!(
            n.dot(Vec3::new(c[0], 0.0, c[2])) > 0.0,
            "triangle {i} faces inwards"
        );
    }
}

#[test]
fn open_contours_are_two_sided_with_edges() {
    let g = GeometrySettings {
        contours: vec![(1, half_circle())],
        ..cylinders()
    };
    let s = build("!(2)@#(1)@!(10)@Gsf(1)@Gc(2)f(1)@Ge(2)", g);
    let m = gc_meshes(&s);
    assert_eq!(m.len(), 1);
    let m = m[0];
    assert_eq!(m.kind, MeshKind::GeneralizedCylinder { open: true });
    let fronts: Vec<usize> = (0..m.triangles.len())
        .filter(|&i| m.sides[i] == Side::Front)
        .collect();
    let backs: Vec<usize> = (0..m.triangles.len())
        .filter(|&i| m.sides[i] == Side::Back)
        .collect();
    assert_eq!(fronts.len(), backs.len());
    assert_eq!(fronts.len(), 2 * 10 * 4);
    // Each strip writes its front faces, then the same faces reversed.
    for seg in &m.segments {
        let half = seg.triangles as usize / 2;
        for k in 0..half {
            let (f, b) = (
                seg.first_triangle as usize + k,
                seg.first_triangle as usize + half + k,
            );
            assert_eq!((m.sides[f], m.sides[b]), (Side::Front, Side::Back));
            let (nf, nb) = (
                Vec3::from(m.face_normal(f)).as_dvec3(),
                Vec3::from(m.face_normal(b)).as_dvec3(),
            );
            if nf.length() > 0.0 {
                assert!(
                    (nf.dot(nb) + 1.0).abs() < 1e-5,
                    "geometric normals not opposite"
                );
            }
            for c in 0..3 {
                let v = m.triangles[b][c] as usize;
                let n = m.normals[v].map(|x| -x);
                assert_eq!(
                    m.corner_normal(b, c),
                    n,
                    "back faces shade with the turned normal"
                );
                assert_eq!(m.corner_normal(f, c).map(|x| x as f64), {
                    let w = m.triangles[f][c] as usize;
                    m.normals[w].map(|x| x as f64)
                });
            }
        }
    }
    // The two outer edges run along the rims' first and last vertices.
    assert_eq!(m.edges.len(), 2);
    assert_eq!(m.edges[0].points.len(), 1 + 4);
    assert_eq!(m.edges[0].points[0], m.positions[0]);
    assert_eq!(m.edges[1].points[0], m.positions[10]);
    // u runs from edge to edge.
    assert_eq!((m.uvs[0][0], m.uvs[10][0]), (1.0, 0.0));
}

/// Edges used by one front triangle only: the boundary. A closed tube of several segments
/// has exactly its two end rims as boundary, so no cracks between segments.
#[test]
fn no_cracks_between_segments() {
    let s = build(
        "!(1)@!(8)@Gsf(1)@Gc(2)+(20)f(1)@Gc(3)&(30)!(0.5)f(1)@Ge(2)",
        cylinders(),
    );
    let m = gc_meshes(&s);
    assert_eq!(m.len(), 1);
    let m = m[0];
    let key = |p: [f32; 3]| p.map(|x| (x as f64 * 1e5).round() as i64);
    let mut edges: HashMap<([i64; 3], [i64; 3]), usize> = HashMap::new();
    for (i, t) in m.triangles.iter().enumerate() {
        assert_eq!(m.sides[i], Side::Front);
        for k in 0..3 {
            let (a, b) = (
                key(m.positions[t[k] as usize]),
                key(m.positions[t[(k + 1) % 3] as usize]),
            );
            if a == b {
                continue;
            }
            *edges
                .entry(if a < b { (a, b) } else { (b, a) })
                .or_default() += 1;
        }
    }
    let boundary = edges.values().filter(|&&n| n == 1).count();
    assert!(edges.values().all(|&n| n <= 2));
    // Two end rims of 8 sides; the rim edges between strips of a ring are shared.
    assert_eq!(boundary, 2 * 8);
    assert_eq!(m.segments.len(), 7);
}

/// The total rotation of the cylinder's frame about its axis along a helix: zero for a
/// rotation-minimizing frame, not zero for the turtle's own frame (`twist: on`).
fn helix_twist(twist: bool) -> f64 {
    let mut axiom = String::from("!(0.2)@!(6)@Gs");
    for _ in 0..72 {
        axiom.push_str("+(10)&(3)f(0.3)@Gc(2)");
    }
    axiom.push_str("@Ge(2)");
    let s = build(
        &axiom,
        GeometrySettings {
            twist,
            ..cylinders()
        },
    );
    let m = gc_meshes(&s);
    assert_eq!(m.len(), 1);
    let m = m[0];
    let ring = 7; // sides + 1 vertices a ring
    let rings = m.positions.len() / ring;
    let p = |k: usize, i: usize| Vec3::from(m.positions[k * ring + i]).as_dvec3();
    let centre = |k: usize| (0..6).map(|i| p(k, i)).sum::<DVec3>() / 6.0;
    // The ring's plane normal (its heading) and the direction to its first vertex (up).
    let frame = |k: usize| {
        let c = centre(k);
        let (a, b) = (p(k, 0) - c, p(k, 2) - c);
        let h = a.cross(b).unit();
        let next = if k + 1 < rings {
            centre(k + 1) - c
        } else {
            c - centre(k - 1)
        };
        let h = if h.dot(next) < 0.0 { -h } else { h };
        (h, a.unit())
    };
    let mut total = 0.0;
    for k in 1..rings {
        let ((h0, u0), (h1, u1)) = (frame(k - 1), frame(k));
        // u0 carried by the smallest rotation taking h0 to h1 (Rodrigues), then the
        // signed angle about h1 between it and u1.
        let axis = h0.cross(h1);
        let (s, c) = (axis.length(), h0.dot(h1));
        let carried = if s < 1e-12 {
            u0
        } else {
            let a = axis / s;
            u0 * c + a.cross(u0) * s + a * a.dot(u0) * (1.0 - c)
        };
        total += carried.cross(u1).dot(h1).atan2(carried.dot(u1));
    }
    total
}

#[test]
fn rotation_minimizing_frame_does_not_twist_along_a_helix() {
    let rmf = helix_twist(false);
    let turtle = helix_twist(true);
    eprintln!(
        "twist along the helix: rotation-minimizing {rmf:.2e} rad, turtle frame {turtle:.3} rad"
    );
    assert!(
        rmf.abs() < 0.01,
        "twist of the rotation-minimizing frame: {rmf} rad"
    );
    assert!(
        turtle.abs() > 0.2 && turtle.abs() > 20.0 * rmf.abs(),
        "the turtle's frame twists: {turtle} rad"
    );
}

/// Thesis Fig. 6.2: a half-sphere (radius 1) swept from an open half-circle contour along
/// the axis, with width 2√(1 − z²). With `M: s`, v follows the surface, so v/v_max equals
/// the meridian distance asin(z)/(π/2); with `M: a` it follows the axis, v/v_max = z.
fn half_sphere(surface: bool) -> Vec<(f64, f64)> {
    let n = 40;
    let mut axiom = String::from("!(2)@#(1)@!(16)@Tx(1)@Gs");
    for k in 1..=n {
        let z = k as f64 / n as f64;
        let w = 2.0 * (1.0 - z * z).max(0.0).sqrt();
        axiom.push_str(&format!("f({})!({w})@Gc(1)", 1.0 / n as f64));
    }
    axiom.push_str("@Ge(1)");
    let s = build(
        &axiom,
        GeometrySettings {
            contours: vec![(1, half_circle())],
            textures: vec![TextureV::TwoPass {
                tiles: 1.0,
                surface,
            }],
            ..cylinders()
        },
    );
    let m = gc_meshes(&s)[0];
    let ring = 17;
    (0..m.positions.len() / ring)
        .map(|k| {
            let z = m.positions[k * ring][1] as f64;
            (
                m.uvs[k * ring][1] as f64,
                z.clamp(0.0, 1.0).asin() / std::f64::consts::FRAC_PI_2,
            )
        })
        .collect()
}

#[test]
fn thesis_figure_6_2_surface_mapping_follows_the_surface() {
    let worst = |pairs: &[(f64, f64)]| pairs.iter().map(|(v, s)| (v - s).abs()).fold(0.0, f64::max);
    let s = half_sphere(true);
    let a = half_sphere(false);
    assert!(worst(&s) < 0.01, "M: s deviates by {}", worst(&s));
    assert!(worst(&a) > 0.1, "M: a deviates by only {}", worst(&a));
    // Fitted once: v runs from 0 to exactly 1.
    assert_eq!(s.first().unwrap().0, 0.0);
    assert!((s.last().unwrap().0 - 1.0).abs() < 1e-6);
}

/// Thesis Fig. 6.4 on a built cylinder: 12 segments of length 0.2, one pass with R = 1
/// gives Dec(v) = 0.2, 0.2, 0.4 after segments 1, 6, 12; two passes with T = 1 give 1/12,
/// 0.5, 1.
#[test]
fn thesis_figure_6_4_on_a_cylinder() {
    let axiom = format!("@Tx(1)@Gs{}@Ge(1)", "f(0.2)@Gc(1)".repeat(12));
    let v_after = |tv: TextureV| -> Vec<f64> {
        let s = build(
            &axiom,
            GeometrySettings {
                textures: vec![tv],
                ..cylinders()
            },
        );
        let m = gc_meshes(&s)[0];
        (0..=12).map(|k| m.uvs[k * 9][1] as f64).collect()
    };
    let one = v_after(TextureV::OnePass {
        aspect: 1.0,
        surface: false,
    });
    let dec = crate::texture_space::dec;
    for (n, want) in [(1, 0.2), (6, 0.2), (12, 0.4)] {
        assert!(
            (dec(one[n] + 1e-9) - want).abs() < 1e-5,
            "one pass after {n}: {}",
            one[n]
        );
    }
    let two = v_after(TextureV::TwoPass {
        tiles: 1.0,
        surface: true,
    });
    for (n, want) in [(1, 1.0 / 12.0), (6, 0.5), (12, 1.0)] {
        assert!(
            (two[n] - want).abs() < 1e-5,
            "two passes after {n}: {}",
            two[n]
        );
    }
}

#[test]
fn lines_polygons_discs_spheres_and_module_indices() {
    let s = build(
        "F(2)#(3)F;(4)[+F]{.f(1)+(90)f(1)+(90)f(1)}@O(2)@c(4)@o",
        GeometrySettings::default(),
    );
    // F(2) ends at the second F with the width then (3): a cone.
    assert_eq!(s.lines.len(), 3);
    assert_eq!((s.lines[0].width_start, s.lines[0].width_end), (1.0, 3.0));
    assert_eq!(s.lines[0].module, 0);
    assert_eq!(s.lines[1].start, [0.0, 2.0, 0.0]);
    let polys: Vec<&Mesh> = s
        .meshes
        .iter()
        .filter(|m| m.kind == MeshKind::Polygon)
        .collect();
    assert_eq!(polys.len(), 1);
    assert_eq!(polys[0].positions.len(), 4);
    assert_eq!(polys[0].triangles.len(), 4);
    assert_eq!(s.spheres.len(), 1);
    assert_eq!(s.spheres[0].radius, 1.0);
    assert_eq!(s.discs.len(), 2);
    assert_eq!(s.discs[0].radius, 2.0);
    assert!(s.discs[1].facing_viewer && s.discs[1].radius == 1.5);
    // Colour 4 (absolute 260) on everything after `;(4)`.
    let a = s.appearances[s.spheres[0].appearance as usize];
    assert_eq!(a.color, 260);
    // The polygon faces the turtle's up vector at its first vertex.
    let n = polys[0].face_normal(0);
    assert!((n[2] + 1.0).abs() < 1e-6, "{n:?}");
    // cpfg's view volume: the origin and every point the turtle visited, disc corners.
    // The discs sit at (−1, 3, 0) after the polygon; @c(4) reaches x = −3.
    assert_eq!(s.view_volume.min[0], -3.0);
}

#[test]
fn branches_continue_the_cylinder_from_the_last_control_point() {
    let s = build(
        "!(1)@Gsf(1)@Gc(1)[+(30)f(1)@Ge(1)][-(30)f(1)@Ge(1)]",
        cylinders(),
    );
    let m = gc_meshes(&s);
    // The stem, and each branch in a mesh of its own, starting where the stem ended.
    assert_eq!(m.len(), 3);
    let ring0 = |mesh: &Mesh| mesh.positions[0];
    assert_eq!(ring0(m[1]), m[0].positions[m[0].positions.len() - 9]);
    assert_eq!(ring0(m[2]), m[0].positions[m[0].positions.len() - 9]);
}

#[test]
fn pixel_style_draws_cylinders_as_lines() {
    let s = build("!(1)@Gsf(1)@Gc(4)f(1)@Ge(2)", GeometrySettings::default());
    assert!(gc_meshes(&s).is_empty());
    assert_eq!(s.lines.len(), 4 + 2);
}

#[test]
fn surfaces_are_placed_and_move_the_turtle() {
    use sprig_companion::surface::{Patch, Surface};
    let mut points = [[0.0; 3]; 16];
    for (i, p) in points.iter_mut().enumerate() {
        *p = [(i % 4) as f64 / 3.0, (i / 4) as f64 / 3.0, 0.0];
    }
    let surface = Surface {
        contact: [0.0; 3],
        end: [0.0, 1.0, 0.0],
        heading: [0.0, 1.0, 0.0],
        up: [0.0, 0.0, 1.0],
        size: 1.0,
        precision: None,
        patches: vec![Patch {
            name: "p".into(),
            top_color: 0,
            top_diffuse: 0.0,
            bottom_color: 0,
            bottom_diffuse: 0.0,
            neighbours: Default::default(),
            points,
        }],
    };
    let def = SurfaceDef {
        id: b'l',
        surface,
        size: 2.0,
        precision: (4, 4),
        texture: None,
        per_surface_uv: false,
    };
    let g = GeometrySettings {
        surfaces: vec![def],
        ..GeometrySettings::default()
    };
    let s = build("~l(3)~l", g);
    assert_eq!(s.prototypes.len(), 1);
    assert_eq!(s.prototypes[0].triangles.len(), 2 * 2 * 4 * 4);
    assert_eq!(s.instances.len(), 2);
    // Size 2 and scale 3: the local square is 2 wide, placed 3 times larger.
    let world: Vec<Mesh> = s.world_meshes().map(|m| m.into_owned()).collect();
    assert!((world[0].area() - 36.0).abs() < 1e-4, "{}", world[0].area());
    // The first surface moves the turtle 2·3 along H: the second starts there.
    assert_eq!(s.instances[1].translation, [0.0, 6.0, 0.0]);
}

/// Issue 13 item 1: hair modules are turtle state, saved by `[`, and `@Hf(1)` no longer
/// moves the turtle; a bad value is warned about and leaves the state as it was.
#[test]
fn hair_modules_are_turtle_state_saved_by_brackets() {
    let text = "Lsystem: 1\nderivation length: 0\nAxiom: @Hf(1) @Hd(4, 0.5) [ @Hd(9) @He(1) ] @Hl(-2) @Hi(30, 5, 2, 0)\nendlsystem\n";
    let ls = LSystem::from_source("t.l", text, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut d = Derivation::new(&ls, DeriveOptions::default()).unwrap();
    let mut b = SceneBuilder::new(
        Turtle::new(Settings::default()),
        GeometrySettings::default(),
    );
    d.interpret(&mut b).unwrap();
    let h = b.turtle.state.hair;
    assert_eq!(h.on, [true, false, false]);
    for site in 0..3 {
        assert_eq!(h.properties[site].density.value, 4.0);
        assert_eq!(h.properties[site].density.rng, 0.5);
        assert_eq!(h.properties[site].length.value, 1.0);
    }
    assert_eq!(h.properties[0].incline.value, 30.0);
    assert_eq!(h.properties[0].incline.function, 2);
    assert_eq!(h.properties[1].incline.value, 0.0);
    assert_eq!(b.turtle.state.position, DVec3::ZERO);
    let w = b.warnings();
    assert!(
        w.iter()
            .any(|w| w.contains("@Hl(-2)") && w.contains("negative")),
        "{w:?}"
    );
}

/// A straight closed cylinder of radius 1 and length 4 along +y, 32 sides, with `hair`
/// modules before it.
fn hairy(hair: &str, g: GeometrySettings) -> Scene {
    build(&format!("!(2)@!(32){hair}@Gsf(4)@Ge(8)"), g)
}

fn hair_direction(s: &Scene, h: &sprig_scene::Hair) -> Vec3 {
    h.rotation() * s.hair_templates[h.template as usize].axis()
}

/// Issue 13's check: hair counts proportional to density × area, within binomial bounds.
#[test]
fn hair_counts_follow_density_times_area() {
    // The 32-gon's perimeter times the length.
    let area = 32.0 * 2.0 * (std::f64::consts::PI / 32.0).sin() * 4.0;
    for density in [20.0, 50.0, 200.0] {
        let s = hairy(&format!("@Hf(1)@Hd({density})"), cylinders());
        let expected = density * area;
        let n = s.hairs.len() as f64;
        assert!(
            (n - expected).abs() < 4.0 * expected.sqrt(),
            "density {density}: {n} hairs, {expected:.0} expected"
        );
        assert!(
            s.hairs
                .iter()
                .all(|h| h.site == sprig_scene::HairSite::Front)
        );
    }
    // The same string, the same hairs; no hairs where none are turned on.
    let a = hairy("@Hf(1)@Hd(50)", cylinders());
    assert_eq!(a.hairs, hairy("@Hf(1)@Hd(50)", cylinders()).hairs);
    assert!(hairy("@Hd(50)", cylinders()).hairs.is_empty());
}

#[test]
fn hairs_stand_on_the_surface_and_incline_by_their_angle() {
    let s = hairy("@Hf(1)@Hd(30)@Hi(30)", cylinders());
    assert!(!s.hairs.is_empty());
    for h in &s.hairs {
        let p = Vec3::from(h.base);
        let radial = Vec3::new(p.x, 0.0, p.z);
        // On the 32-gon: between its inner and outer radius.
        let r = radial.length();
        assert!((0.994..=1.0001).contains(&r), "base at radius {r}");
        let angle = hair_direction(&s, h)
            .angle_between(radial.normalize())
            .to_degrees();
        assert!((angle - 30.0).abs() < 1.5, "incline {angle}");
    }
}

#[test]
fn edge_hairs_grow_only_on_the_edges_pointing_away() {
    let g = GeometrySettings {
        contours: vec![(1, half_circle())],
        ..cylinders()
    };
    let s = build("!(2)@#(1)@!(10)@He(1)@Hd(400)@Gsf(2)@Ge(4)", g);
    assert!(s.hairs.len() > 20, "{} edge hairs", s.hairs.len());
    for h in &s.hairs {
        assert_eq!(h.site, sprig_scene::HairSite::Edge);
        let p = Vec3::from(h.base);
        // On one of the mesh's two edge curves.
        let on_edge = gc_meshes(&s)[0].edges.iter().any(|e| {
            e.points.windows(2).any(|w| {
                let (a, b) = (Vec3::from(w[0]), Vec3::from(w[1]));
                let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                (a + (b - a) * t).distance(p) < 1e-4
            })
        });
        assert!(on_edge, "edge hair at {p}");
        // The edge vector h × n is tangent to the surface and points away from it: the
        // half circle, arching toward +x, ends going toward −x at both edges.
        let d = hair_direction(&s, h);
        assert!(d.x < -0.99, "edge hair at {p} points {d}");
    }
}

/// §7.3: properties change across segments without steps.
#[test]
fn hair_length_interpolates_across_segments() {
    let s = build(
        "!(2)@!(16)@Hf(1)@Hd(40)@Hl(0.1)@Gsf(1)@Hl(0.5)@Gc(4)f(1)@Hl(0.9)@Ge(4)",
        cylinders(),
    );
    assert!(s.hairs.len() > 100);
    for h in &s.hairs {
        let y = h.base[1];
        let expected = 0.1 + 0.4 * y;
        assert!(
            (h.length - expected).abs() < 0.01,
            "length {} at y {y}",
            h.length
        );
    }
}

#[test]
fn templates_are_chosen_by_their_probabilities() {
    let t = sprig_scene::HairTemplate::straight();
    let g = GeometrySettings {
        hair_templates: vec![t.clone(), t],
        hair_probabilities: vec![0.25, 0.75],
        ..cylinders()
    };
    let s = hairy("@Hf(1)@Hd(100)", g.clone());
    let n = s.hairs.len() as f64;
    let first = s.hairs.iter().filter(|h| h.template == 0).count() as f64;
    let sigma = (n * 0.25 * 0.75).sqrt();
    assert!((first - 0.25 * n).abs() < 4.0 * sigma, "{first} of {n}");
    // `@Hp` overrides the view file's.
    let s = hairy("@Hf(1)@Hd(100)@Hp(1, 0)", g);
    assert!(s.hairs.iter().all(|h| h.template == 0));
}

/// Issue 13's check: wrap and twist turn hairs by the angles asked.
#[test]
fn wrap_and_twist_turn_hairs_by_their_angles() {
    // Wrap: about n × (n × h), the hair leans sideways, around the girth.
    let s = hairy("@Hf(1)@Hd(30)@Hw(25)", cylinders());
    for h in &s.hairs {
        let p = Vec3::from(h.base);
        let radial = Vec3::new(p.x, 0.0, p.z).normalize();
        let d = hair_direction(&s, h);
        let angle = d.angle_between(radial).to_degrees();
        assert!((angle - 25.0).abs() < 1.5, "wrap {angle}");
        // Around the girth, not along the axis.
        assert!(d.y.abs() < 0.02, "{d}");
    }
    // Twist: about the hair's own direction; a bent template's tip turns by it.
    let bent = sprig_scene::HairTemplate {
        vertices: vec![[0.0; 3], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
        radius_scales: vec![1.0; 3],
    };
    let g = GeometrySettings {
        hair_templates: vec![bent.clone()],
        hair_probabilities: vec![1.0],
        ..cylinders()
    };
    let tip = |s: &Scene, h: &sprig_scene::Hair| {
        let d = hair_direction(s, h);
        let t = h.vertices(&bent).last().unwrap().0 - Vec3::from(h.base);
        (t - d * t.dot(d)).normalize()
    };
    let plain = hairy("@Hf(1)@Hd(30)", g.clone());
    let twisted = hairy("@Hf(1)@Hd(30)@Ht(70)", g);
    assert_eq!(plain.hairs.len(), twisted.hairs.len());
    for (a, b) in plain.hairs.iter().zip(&twisted.hairs) {
        let angle = tip(&plain, a).angle_between(tip(&twisted, b)).to_degrees();
        assert!((angle - 70.0).abs() < 1.0, "twist {angle}");
    }
}

#[test]
fn an_unknown_modulating_function_is_warned_about() {
    let text = "Lsystem: 1\nderivation length: 0\nAxiom: !(2)@!(8)@Hf(1)@Hd(5)@Hl(0.5, 0, 3)@Gsf(1)@Ge(2)\nendlsystem\n";
    let ls = LSystem::from_source("t.l", text, &LoadOptions::default()).unwrap();
    let mut d = Derivation::new(&ls, DeriveOptions::default()).unwrap();
    let mut b = SceneBuilder::new(Turtle::new(Settings::default()), cylinders());
    d.interpret(&mut b).unwrap();
    assert!(!b.scene().hairs.is_empty());
    let w = b.warnings();
    assert!(
        w.iter()
            .any(|w| w.contains("function 3") && w.contains("0 `function:`s")),
        "{w:?}"
    );
}

/// The builder's warnings after interpreting an axiom.
fn warnings(axiom: &str, geometry: GeometrySettings) -> Vec<String> {
    built(axiom, geometry).warnings()
}

#[test]
fn non_finite_parameters_brackets_and_unknown_ids_are_warned_about() {
    // F(sqrt(-1)) is left out (counted), so no position is NaN.
    let s = build(
        "F(1) F(sqrt(-1)) +(exp(1000)) F(1)",
        GeometrySettings::default(),
    );
    assert!(
        s.lines
            .iter()
            .all(|l| l.start.iter().chain(&l.end).all(|x| x.is_finite())),
        "{:?}",
        s.lines
    );
    let w = warnings(
        "F(1) F(sqrt(-1)) +(exp(1000)) F(1)",
        GeometrySettings::default(),
    );
    assert!(
        w.iter()
            .any(|w| w.contains("not a finite number") && w.contains("(2 times)")),
        "{w:?}"
    );
    let w = warnings("[F [F ] ] ] F", GeometrySettings::default());
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("`]` without a `[`"), "{w:?}");
    let w = warnings("[F [F [F", GeometrySettings::default());
    assert!(w.iter().any(|w| w.contains("3 `[` not closed")), "{w:?}");
    let w = warnings("@#(99) @Gs F(1) @Gc(2) F(1) @Ge(2) ~q", cylinders());
    assert!(
        w.iter().any(|w| w.contains("contour 99 is not defined")),
        "{w:?}"
    );
    assert!(
        w.iter().any(|w| w.contains("surface `q` is not defined")),
        "{w:?}"
    );
    assert!(warnings("[F] @Gs F(1) @Gc(2) @Ge(2)", cylinders()).is_empty());
    // Moves that would leave 32-bit floats are left out: no vertex is infinite.
    let s = build(
        "F(1) F(1e38) F(1e38) F(1e38) F(1e38)",
        GeometrySettings::default(),
    );
    assert_eq!(s.lines.len(), 1);
    let w = warnings(
        "F(1) F(1e38) F(1e38) F(1e38) F(1e38)",
        GeometrySettings::default(),
    );
    assert!(
        w.iter()
            .any(|w| w.contains("beyond 1e30") && w.contains("(4 times)")),
        "{w:?}"
    );
}
