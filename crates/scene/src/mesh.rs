//! Triangle meshes with what shading, texturing, veins and hairs need to know about them.

use crate::vector::{Unit, f64x3};
use crate::{AppearanceId, Instance, Vec3};
use glam::{DVec2, DVec3, Mat3, Vec3 as V};

/// Which side of a surface a face is (thesis §2.2: open generalized cylinders and patches
/// show front and back; closed cylinders only the front).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Front,
    Back,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// Swept by the turtle from a contour; `open` contours make two-sided surfaces with
    /// edges, closed ones a tube with a seam.
    GeneralizedCylinder { open: bool },
    /// A Bezier surface (`~`), parameter domain mapped to (u, v).
    Patch,
    /// A polygon drawn with `{ . }`.
    Polygon,
    /// A background scene of the view file (`background scene:`), one-sided.
    Scenery,
}

/// One segment of a generalized cylinder (thesis Fig. 2.3): a strip of faces between two
/// rims. Lengths are in world units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Segment {
    /// A_k: length of the axis over the segment.
    pub axis: f32,
    /// M_k: length of the mid-arc (between the midpoints of the rims).
    pub mid_arc: f32,
    /// T_k and B_k: length (or circumference) of the top and bottom rims.
    pub top_rim: f32,
    pub bottom_rim: f32,
    /// The segment's triangles: `triangles[first_triangle..first_triangle + triangles]`
    /// (front faces, then back faces for open cylinders).
    pub first_triangle: u32,
    pub triangles: u32,
    /// The module that ended the segment (`@Gc`, `@Ge`, `F` …).
    pub module: u32,
}

/// An outer edge of an open generalized cylinder: a polyline along the surface rim.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EdgeCurve {
    pub points: Vec<Vec3>,
}

/// A triangle mesh. Vertices carry position, shading normal, texture coordinates and a
/// tangent (xyz, and w = ±1 for the bitangent's handedness); each triangle carries its side,
/// appearance and the module that made it. Normals are the front side's: the back faces
/// of a two-sided surface share the vertices, reverse the winding, and shade with the
/// negated normal ([`Mesh::corner_normal`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub kind: MeshKind,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<[f32; 2]>,
    pub tangents: Vec<[f32; 4]>,
    pub triangles: Vec<[u32; 3]>,
    pub sides: Vec<Side>,
    pub appearances: Vec<AppearanceId>,
    pub modules: Vec<u32>,
    /// Generalized cylinders: their segments in order.
    pub segments: Vec<Segment>,
    /// Open generalized cylinders: the two outer edges.
    pub edges: Vec<EdgeCurve>,
}

impl Mesh {
    pub fn new(kind: MeshKind) -> Mesh {
        Mesh {
            kind,
            positions: Vec::new(),
            normals: Vec::new(),
            uvs: Vec::new(),
            tangents: Vec::new(),
            triangles: Vec::new(),
            sides: Vec::new(),
            appearances: Vec::new(),
            modules: Vec::new(),
            segments: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// Adds a vertex; returns its index.
    pub fn vertex(&mut self, position: Vec3, normal: Vec3, uv: [f32; 2], tangent: [f32; 4]) -> u32 {
        self.positions.push(position);
        self.normals.push(normal);
        self.uvs.push(uv);
        self.tangents.push(tangent);
        (self.positions.len() - 1) as u32
    }

    pub fn triangle(&mut self, t: [u32; 3], side: Side, appearance: AppearanceId, module: u32) {
        self.triangles.push(t);
        self.sides.push(side);
        self.appearances.push(appearance);
        self.modules.push(module);
    }

    /// Twice the area vector of triangle `i` (the cross product of its edges), in f64.
    fn area_vector(&self, i: usize) -> DVec3 {
        let [a, b, c] = self.triangles[i].map(|k| f64x3(self.positions[k as usize]));
        (b - a).cross(c - a)
    }

    /// The area of triangle `i`.
    pub fn triangle_area(&self, i: usize) -> f64 {
        0.5 * self.area_vector(i).length()
    }

    /// The surface area, counting each surface once (the back faces of a two-sided surface
    /// repeat the front ones).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .filter(|&i| self.sides[i] == Side::Front)
            .map(|i| self.triangle_area(i))
            .sum()
    }

    /// For each triangle, whether it has a twin: the triangle of the other side over the
    /// same three vertices in the other winding, with the same appearance (the two faces
    /// of one piece of a two-sided surface, thesis §2.2). Twins are paired one to one. A
    /// renderer that draws a front face from both sides need not draw its twin.
    pub fn twins(&self) -> Vec<bool> {
        let n = self.triangles.len();
        let mut twin = vec![false; n];
        // Front faces by their smallest vertex (a counting sort: no hashing, linear time),
        // each as its rotation that starts there.
        let rotated = |t: [u32; 3]| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        };
        let vertices = self.positions.len();
        // A malformed mesh (fewer sides or appearances than triangles) pairs nothing
        // beyond them.
        let side = |i: usize| self.sides.get(i).copied();
        let look = |i: usize| self.appearances.get(i);
        // (A face with no vertex of the mesh has no place in the count: it has no twin.)
        let fronts = || {
            (0..n).filter(move |&i| {
                side(i) == Some(Side::Front) && (rotated(self.triangles[i])[0] as usize) < vertices
            })
        };
        let mut start = vec![0u32; vertices + 1];
        for i in fronts() {
            start[rotated(self.triangles[i])[0] as usize + 1] += 1;
        }
        for v in 0..vertices {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut by_vertex = vec![0u32; start[vertices] as usize];
        for i in fronts() {
            let v = rotated(self.triangles[i])[0] as usize;
            by_vertex[fill[v] as usize] = i as u32;
            fill[v] += 1;
        }
        for b in (0..n).filter(|&i| side(i) == Some(Side::Back)) {
            let [x, y, z] = self.triangles[b];
            let want = rotated([x, z, y]);
            let v = want[0] as usize;
            let Some(range) = start.get(v..v + 2) else {
                continue; // a vertex index past the positions: no front face uses it
            };
            for &f in &by_vertex[range[0] as usize..range[1] as usize] {
                let f = f as usize;
                if !twin[f] && rotated(self.triangles[f]) == want && look(f) == look(b) {
                    twin[f] = true;
                    twin[b] = true;
                    break;
                }
            }
        }
        twin
    }

    /// The geometric normal of triangle `i` (from its vertex order), unit length.
    pub fn face_normal(&self, i: usize) -> Vec3 {
        let n = self.area_vector(i);
        let len = n.length();
        if len == 0.0 {
            return [0.0, 0.0, 0.0];
        }
        (n / len).as_vec3().into()
    }

    /// Per-vertex tangents from the texture coordinates (the direction of increasing u, made
    /// perpendicular to the normal; w = ±1 gives the direction of increasing v as
    /// w·normal×tangent), accumulated over the front faces.
    pub fn compute_tangents(&mut self) {
        let n = self.positions.len();
        let mut tu = vec![DVec3::ZERO; n];
        let mut tv = vec![DVec3::ZERO; n];
        for (i, t) in self.triangles.iter().enumerate() {
            if self.sides[i] != Side::Front {
                continue;
            }
            let [a, b, c] = t.map(|k| k as usize);
            let p = |k: usize| f64x3(self.positions[k]);
            let q = |k: usize| DVec2::from(self.uvs[k].map(f64::from));
            let (e1, e2) = (p(b) - p(a), p(c) - p(a));
            let (d1, d2) = (q(b) - q(a), q(c) - q(a));
            let det = d1.x * d2.y - d2.x * d1.y;
            if det.abs() < 1e-20 {
                continue;
            }
            let r = 1.0 / det;
            let su = (e1 * d2.y - e2 * d1.y) * r;
            let sv = (e2 * d1.x - e1 * d2.x) * r;
            for k in [a, b, c] {
                tu[k] += su;
                tv[k] += sv;
            }
        }
        self.tangents = (0..n)
            .map(|i| {
                let nv = f64x3(self.normals[i]);
                let t = tu[i] - nv * tu[i].dot(nv);
                let len = t.length();
                if len < 1e-20 {
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let w = if nv.cross(t).dot(tv[i]) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                (t / len).as_vec3().extend(w).into()
            })
            .collect();
    }

    /// The shading normal of corner `k` (0..3) of triangle `i`: the vertex normal, turned
    /// over on back faces (two-sided surfaces share their vertices between the sides).
    pub fn corner_normal(&self, i: usize, k: usize) -> Vec3 {
        let n = self.normals[self.triangles[i][k] as usize];
        match self.sides[i] {
            Side::Front => n,
            Side::Back => [-n[0], -n[1], -n[2]],
        }
    }

    /// A copy placed by an instance. Normals go through the inverse transpose of the linear
    /// part, so that non-uniform scaling keeps them perpendicular to the surface.
    pub fn transformed(&self, inst: &Instance) -> Mesh {
        let mut m = self.clone();
        for p in &mut m.positions {
            *p = inst.apply(*p);
        }
        let [a, b, c] = inst.linear;
        // The cofactor matrix: the inverse transpose up to a positive or negative factor.
        let [a, b, c] = [a, b, c].map(V::from);
        let cof = Mat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
        let flip = if a.dot(cof.x_axis) < 0.0 { -1.0 } else { 1.0 };
        for n in &mut m.normals {
            *n = (cof * V::from(*n) * flip).unit().into();
        }
        for t in &mut m.tangents {
            let d = V::from(inst.apply_vector([t[0], t[1], t[2]])).unit();
            *t = d.extend(t[3]).into();
        }
        for a in &mut m.appearances {
            *a = inst
                .part_appearances
                .get(*a as usize)
                .copied()
                .unwrap_or(inst.appearance);
        }
        for k in &mut m.modules {
            *k = inst.module;
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(two_sided: bool) -> Mesh {
        let mut m = Mesh::new(MeshKind::Polygon);
        for p in [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ] {
            m.vertex(p, [0.0, 0.0, 1.0], [0.0; 2], [1.0, 0.0, 0.0, 1.0]);
        }
        m.triangle([0, 1, 2], Side::Front, 0, 0);
        m.triangle([0, 2, 3], Side::Front, 0, 0);
        if two_sided {
            // The back faces, listed from another corner and in another order.
            m.triangle([3, 2, 0], Side::Back, 0, 0);
            m.triangle([1, 0, 2], Side::Back, 0, 0);
        }
        m
    }

    #[test]
    fn twins_pair_each_face_with_its_reverse() {
        assert_eq!(quad(false).twins(), [false, false]);
        assert_eq!(quad(true).twins(), [true; 4]);
    }

    #[test]
    fn faces_of_one_winding_or_another_look_are_not_twins() {
        let mut m = quad(false);
        // The front's winding again, on the back side: not the other face of it.
        m.triangle([0, 1, 2], Side::Back, 0, 0);
        // The other winding, but another appearance.
        m.triangle([0, 3, 2], Side::Back, 7, 0);
        assert_eq!(m.twins(), [false; 4]);
        // Two backs over one front: one of them is its twin.
        let mut m = quad(true);
        m.triangle([2, 1, 0], Side::Back, 0, 0);
        assert_eq!(m.twins().iter().filter(|&&t| t).count(), 4);
        // Indices past the vertices (a malformed mesh) have no twin, and do not panic.
        let mut m = quad(false);
        m.triangle([9, 10, 11], Side::Front, 0, 0);
        m.triangle([9, 11, 10], Side::Back, 0, 0);
        assert_eq!(m.twins(), [false; 4]);
        // Nor do sides and appearances missing.
        let mut m = quad(true);
        m.sides.truncate(3);
        m.appearances.truncate(2);
        assert_eq!(m.twins(), [false; 4]);
    }
}
