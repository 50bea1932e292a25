//! What the GPU is given to draw (`sprig_viewer::geometry::build`; no GPU needed): a
//! two-sided surface's faces once, and hairs as segments the vertex shader widens into
//! the ribbons the preview builds, so that they need not be built again for each view.

use glam::Vec3;
use sprig_material::Renderer;
use sprig_model::Model;
use sprig_preview::camera::View;
use sprig_preview::{HairSegment, Triangle};
use sprig_scene::{Scene, Side};
use sprig_viewer::geometry::{self, Drawing, Group, HAIR_RIBBON, Vertex};
use sprig_viewer::shade_tree::Programs;
use std::path::Path;

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name);
    let model = Model::open(&path, None).unwrap_or_else(|e| panic!("{}", e.render()));
    model
        .scene_for(model.derive_options(), Renderer::OpenGl)
        .unwrap_or_else(|e| panic!("{}", e.render()))
        .scene
}

fn view(scene: &Scene) -> View {
    View::new(&scene.camera, &scene.view_volume, 320, 320)
}

/// The view with the camera moved 0.7 radians about the target.
fn orbited(scene: &Scene) -> View {
    let mut c = scene.camera;
    let (eye, target, up) = (Vec3::from(c.eye), Vec3::from(c.target), Vec3::from(c.up));
    let q = glam::Quat::from_axis_angle(up.normalize(), 0.7);
    c.eye = (target + q * (eye - target)).into();
    View::new(&c, &scene.view_volume, 320, 320)
}

/// What `vs` in `shader.wgsl` does to a vertex, on the CPU.
fn widened(v: &Vertex, view: &View) -> Vec3 {
    let (m, t) = (Vec3::from(v.position), Vec3::from(v.normal));
    if v.flags & HAIR_RIBBON == 0 {
        return m;
    }
    let p = m - v.uv[1] * t;
    let e = if view.is_perspective() {
        (view.eye().as_vec3() - m).normalize()
    } else {
        -view.forward().as_vec3()
    };
    let side = t.cross(e);
    let n = side.length();
    if n > 1e-30 {
        p + side * (v.uv[0] / n)
    } else {
        p
    }
}

#[test]
fn hairs_are_segments_that_the_vertex_shader_widens_into_the_previews_ribbons() {
    for name in ["hairy-cylinder", "hair-tuft"] {
        let scene = scene(name);
        let programs = Programs::compile(&scene);
        // Built for the view file's view, widened for it and for another.
        let g = geometry::build(&scene, &view(&scene), 1, Drawing::default(), &programs);
        for view in [view(&scene), orbited(&scene)] {
            assert!(!g.view_dependent, "{name}: built again for every view");
            let ribbons: Vec<Vec3> = g
                .vertices
                .iter()
                .filter(|v| v.flags & HAIR_RIBBON != 0)
                .map(|v| widened(v, &view))
                .collect();
            let mut preview = Vec::new();
            sprig_preview::hair_segments(&scene, &mut |h: &HairSegment| {
                sprig_preview::hair_ribbon(&view, h, &mut |t: &Triangle| {
                    preview.extend(t.vertices.map(|v| Vec3::from(v.position)))
                })
            });
            assert!(!preview.is_empty(), "{name} has hairs");
            assert_eq!(ribbons.len(), preview.len(), "{name}");
            let worst = ribbons
                .iter()
                .zip(&preview)
                .map(|(a, b)| a.distance(*b))
                .fold(0.0, f32::max);
            // Hairs here are a few thousandths across, the plants about one long.
            assert!(worst < 1e-5, "{name}: {worst}");
        }
    }
}

#[test]
fn a_two_sided_surface_is_given_once() {
    let scene = scene("daylily");
    let view = view(&scene);
    let (mut twinned_fronts, mut twinned_backs, mut all) = (0, 0, 0);
    sprig_preview::triangles(&scene, &view, 1, &mut |t: &Triangle| {
        all += 1;
        match (t.side, t.twin) {
            (Side::Front, true) => twinned_fronts += 1,
            (Side::Back, true) => twinned_backs += 1,
            _ => {}
        }
    });
    // Twins come in pairs.
    assert_eq!(twinned_fronts, twinned_backs);
    assert!(
        twinned_backs > all / 3,
        "{twinned_backs} of {all}: two-sided leaves"
    );
    let g = geometry::build(&scene, &view, 1, Drawing::default(), &Programs::default());
    let unindexed: usize = g
        .groups
        .iter()
        .filter(|(k, _)| *k != Group::Plain)
        .map(|(_, n)| n)
        .sum();
    assert_eq!(g.plain_indices.len() + unindexed, 3 * (all - twinned_backs));
    // The wireframe leaves the twins' edges out too.
    let wire = Drawing {
        wireframe: true,
        ..Drawing::default()
    };
    let g = geometry::build(&scene, &view, 1, wire, &Programs::default());
    assert_eq!(g.groups, [(Group::Wire, 6 * (all - twinned_backs))]);
}

/// The view with the camera turned `angle` radians about the target, about its right
/// axis (over the top).
fn tilted(scene: &Scene, angle: f32) -> View {
    let mut c = scene.camera;
    let (eye, target, up) = (Vec3::from(c.eye), Vec3::from(c.target), Vec3::from(c.up));
    let right = (target - eye).cross(up).normalize();
    let q = glam::Quat::from_axis_angle(right, angle);
    c.eye = (target + q * (eye - target)).into();
    c.up = (q * up).into();
    View::new(&c, &scene.view_volume, 320, 320)
}

/// The camera depths the vertices span in `view`.
fn span(g: &geometry::Geometry, view: &View) -> (f64, f64) {
    g.vertices
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            let z = view.camera_space(v.position).z;
            (a.min(z), b.max(z))
        })
}

/// Parallel views clip depth to a range; the camera orbits without the vertices being
/// built again, so each view's range holds every vertex (it held only those of the view
/// the vertices were built for: looking down on the flowering stem from above, its
/// upper part was clipped).
#[test]
fn every_view_the_camera_orbits_to_holds_every_vertex_in_its_depth_range() {
    for name in ["flowering-stem", "bush"] {
        let scene = scene(name);
        let first = view(&scene);
        assert!(
            !first.is_perspective(),
            "{name} is seen in parallel projection"
        );
        let g = geometry::build(&scene, &first, 1, Drawing::default(), &Programs::default());
        let (a, b) = span(&g, &first);
        let mut outside_first = false;
        for angle in [0.0, 0.8, 1.57, -1.57, 3.0] {
            let view = tilted(&scene, angle);
            let (near, far) = geometry::Geometry::depths(&g.bounds, &view);
            let (lo, hi) = span(&g, &view);
            assert!(
                near < lo && hi < far,
                "{name}, {angle}: {lo}..{hi} in {near}..{far}"
            );
            let margin = 0.01 * (b - a);
            outside_first |= lo < a - margin || hi > b + margin;
        }
        assert!(
            outside_first,
            "{name}: some view leaves the first view's range"
        );
    }
}

/// The Plain group's shared vertices, expanded by its indices, are the corners of the
/// triangles the preview draws (those of two-sided surfaces' back faces left out), in
/// order; and a mesh's vertices are shared by the triangles around them (where the mesh
/// shares them).
#[test]
fn plain_triangles_share_their_meshes_vertices() {
    for (name, shares) in [("flowering-stem", true), ("bush", false)] {
        let scene = scene(name);
        let view = view(&scene);
        let mut corners = Vec::new();
        sprig_preview::surfaces(&scene, &view, 1, &mut |t: &Triangle| {
            if !(t.twin && t.side == Side::Back) {
                corners.extend(t.vertices.map(|v| (v.position, v.normal, v.uv)));
            }
        });
        let g = geometry::build(&scene, &view, 1, Drawing::default(), &Programs::default());
        assert_eq!(
            g.groups.first().map(|(k, _)| *k),
            Some(Group::Plain),
            "{name}"
        );
        let plain = &g.vertices[..g.groups[0].1];
        let drawn: Vec<_> = g
            .plain_indices
            .iter()
            .map(|&i| {
                let v = plain[i as usize];
                (v.position, v.normal, v.uv)
            })
            .collect();
        assert_eq!(drawn, corners, "{name}");
        // Each shared vertex is drawn for several corners (the bush's meshes give each
        // triangle corners of its own).
        assert!(
            !shares || plain.len() * 2 < drawn.len(),
            "{name}: {} vertices for {} corners",
            plain.len(),
            drawn.len()
        );
    }
}
