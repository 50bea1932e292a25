//! Polygons `{ . }` (cpfg-gencyl notes §3): vertices at `.` and after every `F` and `f`
//! while the polygon is open; cpfg's triangulation is a fan from the first vertex, with the
//! turtle's up vector at the first vertex as the normal. Polygons are two-sided.

use super::SceneBuilder;
use crate::{Drawing, State};
use glam::DVec3;
use sprig_scene::{Mesh, MeshKind, Side};

#[derive(Debug, Clone)]
pub(super) struct Polygon {
    module: u32,
    vertices: Vec<(DVec3, DVec3, DVec3, Drawing)>,
}

impl Polygon {
    pub(super) fn new(module: u32) -> Self {
        Polygon {
            module,
            vertices: Vec::new(),
        }
    }

    pub(super) fn add(&mut self, s: &State, _origin: u32) {
        self.vertices.push((s.position, s.up, s.left, s.drawing));
    }

    pub(super) fn build(self, b: &mut SceneBuilder) {
        if self.vertices.len() < 3 {
            return;
        }
        let (_, up, left, drawing) = self.vertices[0];
        let heading = up.cross(left);
        let appearance = b.appearance(&drawing);
        let mut mesh = Mesh::new(MeshKind::Polygon);
        // Planar texture coordinates: the first vertex's left and heading axes, fitted to
        // the polygon's extent.
        let coords: Vec<[f64; 2]> = self
            .vertices
            .iter()
            .map(|(p, ..)| [-p.dot(left), p.dot(heading)])
            .collect();
        let lo = coords
            .iter()
            .fold([f64::MAX; 2], |m, c| [m[0].min(c[0]), m[1].min(c[1])]);
        let hi = coords
            .iter()
            .fold([f64::MIN; 2], |m, c| [m[0].max(c[0]), m[1].max(c[1])]);
        let span = [(hi[0] - lo[0]).max(1e-30), (hi[1] - lo[1]).max(1e-30)];
        let tangent = (-left).as_vec3().extend(1.0).into();
        for ((p, ..), c) in self.vertices.iter().zip(&coords) {
            let uv = [
                ((c[0] - lo[0]) / span[0]) as f32,
                ((c[1] - lo[1]) / span[1]) as f32,
            ];
            mesh.vertex(p.as_vec3().into(), up.as_vec3().into(), uv, tangent);
            b.volume.add(*p);
        }
        // Newell's area vector decides the winding that faces along up.
        let mut area = DVec3::ZERO;
        let n = self.vertices.len();
        for i in 0..n {
            let (p, q) = (self.vertices[i].0, self.vertices[(i + 1) % n].0);
            area[0] += (p[1] - q[1]) * (p[2] + q[2]);
            area[1] += (p[2] - q[2]) * (p[0] + q[0]);
            area[2] += (p[0] - q[0]) * (p[1] + q[1]);
        }
        let flip = area.length() > 0.0 && area.dot(up) < 0.0;
        for i in 2..n as u32 {
            let t = if flip { [0, i, i - 1] } else { [0, i - 1, i] };
            mesh.triangle(t, Side::Front, appearance, self.module);
        }
        for i in 2..n as u32 {
            let t = if flip { [0, i - 1, i] } else { [0, i, i - 1] };
            mesh.triangle(t, Side::Back, appearance, self.module);
        }
        b.scene.meshes.push(mesh);
    }
}
