//! Bicubic surfaces `~x`, `~x(s)`, `~x(sx,sy,sz)` (cpfg-gencyl notes §4): each surface of
//! the view file is tessellated once in its local coordinates (a prototype mesh, front and
//! back) and placed by an instance: world = P + sx·x·L + sy·y·H + sz·z·U, each scale the
//! parameter times the turtle's scale. The turtle's jump to the end point is the turtle's.

use super::SceneBuilder;
use glam::DVec3;
use sprig_lsystem::Module;
use sprig_scene::vector::f32x3;
use sprig_scene::{Appearance, Instance, Mesh, MeshKind, Side};

impl SceneBuilder {
    pub(super) fn place_surface(&mut self, id: &Module, origin: u32) {
        let Some(k) = self
            .geometry
            .surfaces
            .iter()
            .position(|s| s.id == id.symbol)
        else {
            self.warn(format!(
                "surface `{}` is not defined (no `surface: {} FILE SCALE` in the view file); `~{}` draws nothing",
                id.symbol as char, id.symbol as char, id.symbol as char
            ));
            return;
        };
        let proto = self.prototype(k);
        let st = self.turtle.state;
        let p = |i: usize| id.param(i) * st.scale;
        let s = match id.param_count() {
            0 => DVec3::splat(st.scale as f64),
            1 | 2 => DVec3::splat(p(0) as f64),
            _ => DVec3::new(p(0) as f64, p(1) as f64, p(2) as f64),
        };
        let col = |v: DVec3, k: f64| (v * k).as_vec3().into();
        let def = &self.geometry.surfaces[k];
        let texture = def
            .texture
            .or((st.drawing.texture > 0).then_some(st.drawing.texture));
        let base = Appearance {
            color: st.drawing.color,
            back_color: st.drawing.back_color,
            texture,
            material: st.drawing.material,
        };
        let appearance = self.scene.appearance(base);
        let mut part_appearances = Vec::new();
        if self.geometry.patch_colors {
            for patch in &def.surface.patches {
                let pick = |c: u32, turtle: u16| {
                    if c != 0 {
                        (256 + c.min(2559)) as u16
                    } else {
                        turtle
                    }
                };
                part_appearances.push(self.scene.appearance(Appearance {
                    color: pick(patch.top_color, base.color),
                    back_color: pick(patch.bottom_color, base.back_color),
                    ..base
                }));
            }
        }
        // cpfg's view volume takes the patches' control points, placed.
        let points: Vec<DVec3> = def
            .surface
            .patches
            .iter()
            .flat_map(|patch| patch.points.iter())
            .map(|&q| {
                let l = def.surface.local(q, def.size);
                st.position
                    + st.left * (s.x * l[0])
                    + st.heading * (s.y * l[1])
                    + st.up * (s.z * l[2])
            })
            .collect();
        for q in points {
            self.volume.add(q);
        }
        self.scene.instances.push(Instance {
            prototype: proto,
            linear: [col(st.left, s.x), col(st.heading, s.y), col(st.up, s.z)],
            translation: st.position.as_vec3().into(),
            appearance,
            part_appearances,
            module: origin,
        });
        let (sp, tp) = self.geometry.surfaces[k].precision;
        let patches = self.geometry.surfaces[k].surface.patches.len();
        self.place_surface_hairs(self.scene.instances.len() - 1, (sp, tp, patches), origin);
    }

    /// The prototype mesh of surface `k`, tessellated on first use.
    fn prototype(&mut self, k: usize) -> usize {
        if let Some(p) = self.prototypes[k] {
            return p;
        }
        let def = &self.geometry.surfaces[k];
        let (sp, tp) = def.precision;
        let sm = def.surface.tessellate(def.size, sp, tp, def.per_surface_uv);
        let mut mesh = Mesh::new(MeshKind::Patch);
        for i in 0..sm.positions.len() {
            let uv = sm.uvs[i];
            mesh.vertex(
                f32x3(sm.positions[i]),
                f32x3(sm.normals[i]),
                [uv[0] as f32, uv[1] as f32],
                [0.0, 0.0, 0.0, 1.0],
            );
        }
        // The appearance field names the patch (see `Instance::part_appearances`).
        for (t, &p) in sm.triangles.iter().zip(&sm.patch_of) {
            mesh.triangle(*t, Side::Front, p, 0);
        }
        for (t, &p) in sm.triangles.iter().zip(&sm.patch_of) {
            mesh.triangle([t[0], t[2], t[1]], Side::Back, p, 0);
        }
        mesh.compute_tangents();
        self.scene.prototypes.push(mesh);
        let idx = self.scene.prototypes.len() - 1;
        self.prototypes[k] = Some(idx);
        idx
    }
}
