//! Hairs in glTF: instanced tubes (`EXT_mesh_gpu_instancing`) or lines.

use super::{INSTANCING, Prim, Writer};
use gltf_json as json;
use sprig_scene::tessellate;
use sprig_scene::{AppearanceId, HairTemplate, Side};
use std::collections::BTreeMap;

/// Radius-to-length ratios are grouped in steps of 5 %.
const RATIO_STEP: f64 = 1.05;

/// A hair's group: template, ratio step and appearance.
type Group = (u16, i32, AppearanceId);

/// The ratio step of `radius / length`.
fn ratio_step(radius: f32, length: f32) -> i32 {
    let r = (radius as f64 / length.max(1e-12) as f64).max(1e-12);
    (r.ln() / RATIO_STEP.ln()).round() as i32
}

/// A template's tube for hairs of length 1 and radius `ratio` (so that a hair's uniform
/// scale by its length gives its radius), in template space about its base.
fn tube(t: &HairTemplate, ratio: f32, sides: usize) -> Prim {
    let origin = glam::Vec3::from(t.vertices.first().copied().unwrap_or_default());
    let mut tris = Vec::new();
    for k in 1..t.vertices.len() {
        let (p, q) = (t.vertices[k - 1], t.vertices[k]);
        let (s0, s1) = (t.radius_scales[k - 1], t.radius_scales[k]);
        let local = |v: [f32; 3]| (glam::Vec3::from(v) - origin).into();
        tessellate::cylinder(local(p), local(q), ratio * s0, ratio * s1, sides, &mut tris);
    }
    Prim::from_vertices(&tris)
}

impl Writer<'_> {
    pub(super) fn hair_tubes(&mut self) {
        let scene = self.scene;
        let mut groups: BTreeMap<Group, Vec<usize>> = BTreeMap::new();
        for (i, h) in scene.hairs.iter().enumerate() {
            if scene.hair_templates.get(h.template as usize).is_some() {
                groups
                    .entry((h.template, ratio_step(h.radius, h.length), h.appearance))
                    .or_default()
                    .push(i);
            }
        }
        let sides = self.opts.hair_sides.clamp(3, 64);
        for ((template, step, appearance), hairs) in groups {
            let ratio = RATIO_STEP.powi(step) as f32;
            let prim = tube(&scene.hair_templates[template as usize], ratio, sides);
            let material = self.material((appearance, Side::Front, true, 0));
            let name = format!("hair{template}_{step}_a{appearance}");
            let Some(mesh) = self.push_mesh(vec![(material, prim)], name.clone(), false) else {
                continue;
            };
            let at = |i: &usize| &scene.hairs[*i];
            let translation: Vec<[f32; 3]> = hairs.iter().map(|i| at(i).base).collect();
            let rotation: Vec<[f32; 4]> = hairs
                .iter()
                .map(|i| at(i).rotation().normalize().to_array())
                .collect();
            let scale: Vec<[f32; 3]> = hairs.iter().map(|i| [at(i).length; 3]).collect();
            let t = self.buf.floats(&mut self.root, &translation, None, false);
            let r = self.buf.floats(&mut self.root, &rotation, None, false);
            let s = self.buf.floats(&mut self.root, &scale, None, false);
            let mut ext = json::extensions::scene::Node::default();
            ext.others.insert(
                INSTANCING.into(),
                serde_json::json!({
                    "attributes": { "TRANSLATION": t.value(), "ROTATION": r.value(), "SCALE": s.value() }
                }),
            );
            self.uses_instancing = true;
            self.written.hairs += hairs.len();
            self.node(json::Node {
                extensions: Some(ext),
                ..super::plain_node(mesh, name)
            });
        }
    }

    /// Every hair's axis as line segments, one primitive per appearance.
    pub(super) fn hair_lines(&mut self) {
        let scene = self.scene;
        let mut groups: BTreeMap<AppearanceId, Prim> = BTreeMap::new();
        for h in &scene.hairs {
            let Some(t) = scene.hair_templates.get(h.template as usize) else {
                continue;
            };
            let p = groups.entry(h.appearance).or_default();
            let first = p.positions.len() as u32;
            for (k, (v, _)) in h.vertices(t).enumerate() {
                p.positions.push(v.into());
                if k > 0 {
                    let j = first + k as u32;
                    p.indices.extend([j - 1, j]);
                }
            }
            self.written.hairs += 1;
        }
        let prims: Vec<_> = groups
            .into_iter()
            .filter(|(_, p)| !p.indices.is_empty())
            .map(|(a, p)| (self.material((a, Side::Front, true, 0)), p))
            .collect();
        if prims.is_empty() {
            return;
        }
        let mut primitives = Vec::new();
        for (material, p) in &prims {
            primitives.push(self.buf.primitive(
                &mut self.root,
                p,
                *material,
                json::mesh::Mode::Lines,
            ));
        }
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some("hairs".into()),
            primitives,
            weights: None,
        });
        self.node(super::plain_node(mesh, "hairs".into()));
    }
}
