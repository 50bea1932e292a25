//! Triangle meshes with what shading, texturing, veins and hairs need to know about them.

use crate::{AppearanceId, Instance, Vec3};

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
    fn area_vector(&self, i: usize) -> [f64; 3] {
        let [a, b, c] = self.triangles[i].map(|k| self.positions[k as usize].map(f64::from));
        let (u, v) = (sub(b, a), sub(c, a));
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    }

    /// The area of triangle `i`.
    pub fn triangle_area(&self, i: usize) -> f64 {
        let n = self.area_vector(i);
        0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
    }

    /// The surface area, counting each surface once (the back faces of a two-sided surface
    /// repeat the front ones).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .filter(|&i| self.sides[i] == Side::Front)
            .map(|i| self.triangle_area(i))
            .sum()
    }

    /// The geometric normal of triangle `i` (from its vertex order), unit length.
    pub fn face_normal(&self, i: usize) -> Vec3 {
        let n = self.area_vector(i);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len == 0.0 {
            return [0.0, 0.0, 0.0];
        }
        [
            (n[0] / len) as f32,
            (n[1] / len) as f32,
            (n[2] / len) as f32,
        ]
    }

    /// Per-vertex tangents from the texture coordinates (the direction of increasing u, made
    /// perpendicular to the normal; w = ±1 gives the direction of increasing v as
    /// w·normal×tangent), accumulated over the front faces.
    pub fn compute_tangents(&mut self) {
        let n = self.positions.len();
        let mut tu = vec![[0.0f64; 3]; n];
        let mut tv = vec![[0.0f64; 3]; n];
        for (i, t) in self.triangles.iter().enumerate() {
            if self.sides[i] != Side::Front {
                continue;
            }
            let [a, b, c] = t.map(|k| k as usize);
            let p = |k: usize| self.positions[k].map(f64::from);
            let q = |k: usize| self.uvs[k].map(f64::from);
            let (e1, e2) = (sub(p(b), p(a)), sub(p(c), p(a)));
            let (d1, d2) = (sub2(q(b), q(a)), sub2(q(c), q(a)));
            let det = d1[0] * d2[1] - d2[0] * d1[1];
            if det.abs() < 1e-20 {
                continue;
            }
            let r = 1.0 / det;
            let su: [f64; 3] = std::array::from_fn(|k| (e1[k] * d2[1] - e2[k] * d1[1]) * r);
            let sv: [f64; 3] = std::array::from_fn(|k| (e2[k] * d1[0] - e1[k] * d2[0]) * r);
            for k in [a, b, c] {
                for j in 0..3 {
                    tu[k][j] += su[j];
                    tv[k][j] += sv[j];
                }
            }
        }
        self.tangents = (0..n)
            .map(|i| {
                let nv = self.normals[i].map(f64::from);
                let d = tu[i][0] * nv[0] + tu[i][1] * nv[1] + tu[i][2] * nv[2];
                let t: [f64; 3] = std::array::from_fn(|k| tu[i][k] - nv[k] * d);
                let len = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
                if len < 1e-20 {
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let b = [
                    nv[1] * t[2] - nv[2] * t[1],
                    nv[2] * t[0] - nv[0] * t[2],
                    nv[0] * t[1] - nv[1] * t[0],
                ];
                let w = if b[0] * tv[i][0] + b[1] * tv[i][1] + b[2] * tv[i][2] < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                [
                    (t[0] / len) as f32,
                    (t[1] / len) as f32,
                    (t[2] / len) as f32,
                    w,
                ]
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
        let cof = [cross(b, c), cross(c, a), cross(a, b)];
        let det = a[0] * cof[0][0] + a[1] * cof[0][1] + a[2] * cof[0][2];
        let flip = if det < 0.0 { -1.0 } else { 1.0 };
        for n in &mut m.normals {
            let v = [
                cof[0][0] * n[0] + cof[1][0] * n[1] + cof[2][0] * n[2],
                cof[0][1] * n[0] + cof[1][1] * n[1] + cof[2][1] * n[2],
                cof[0][2] * n[0] + cof[1][2] * n[1] + cof[2][2] * n[2],
            ];
            *n = normalize([v[0] * flip, v[1] * flip, v[2] * flip]);
        }
        for t in &mut m.tangents {
            let d = normalize(inst.apply_vector([t[0], t[1], t[2]]));
            *t = [d[0], d[1], d[2], t[3]];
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

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(v: Vec3) -> Vec3 {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l == 0.0 {
        v
    } else {
        [v[0] / l, v[1] / l, v[2] / l]
    }
}
