//! Triangles for the primitives that stay primitives in the scene: lines (tapered
//! cylinders), spheres and discs — for rasterizers and exporters that want triangles.

use crate::Vec3;
use crate::vector::{Unit, f64x3};
use glam::DVec3;

/// A vertex of a tessellated primitive: position, normal and texture coordinates (zero
/// for the round primitives, which have no texture space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    pub position: Vec3,
    pub normal: Vec3,
    pub uv: [f32; 2],
}

/// Two unit vectors perpendicular to `d` and to each other.
fn basis(d: DVec3) -> (DVec3, DVec3) {
    let helper = if d.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let a = d.cross(helper).unit();
    (a, d.cross(a))
}

/// A tapered cylinder from `p` (radius `r0`) to `q` (radius `r1`) with `sides` faces.
pub fn cylinder(p: Vec3, q: Vec3, r0: f32, r1: f32, sides: usize, out: &mut Vec<[Vertex; 3]>) {
    let (p, q) = (f64x3(p), f64x3(q));
    let d = q - p;
    let len = d.length();
    if len == 0.0 {
        return;
    }
    let (a, b) = basis(d / len);
    let ring = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / sides as f64;
        let (s, c) = t.sin_cos();
        a * c + b * s
    };
    for k in 0..sides {
        let (n0, n1) = (ring(k), ring(k + 1));
        let vx = |c: DVec3, n: DVec3, r: f32| Vertex {
            position: (c + n * r as f64).as_vec3().into(),
            normal: n.as_vec3().into(),
            uv: [0.0; 2],
        };
        let (a0, a1, b0, b1) = (vx(p, n0, r0), vx(p, n1, r0), vx(q, n0, r1), vx(q, n1, r1));
        out.push([a0, a1, b1]);
        out.push([a0, b1, b0]);
    }
}

/// A UV sphere.
pub fn sphere(center: Vec3, r: f32, rings: usize, sectors: usize, out: &mut Vec<[Vertex; 3]>) {
    let c = f64x3(center);
    let point = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        let ph = std::f64::consts::TAU * j as f64 / sectors as f64;
        let n = DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
        Vertex {
            position: (c + n * r as f64).as_vec3().into(),
            normal: n.as_vec3().into(),
            uv: [0.0; 2],
        }
    };
    for i in 0..rings {
        for j in 0..sectors {
            let (a, b, cc, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            out.push([a, b, cc]);
            out.push([a, cc, d]);
        }
    }
}

/// A disc facing `normal`.
pub fn disc(center: Vec3, normal: Vec3, r: f32, sides: usize, out: &mut Vec<[Vertex; 3]>) {
    let c = f64x3(center);
    let n = f64x3(normal).unit();
    let (a, b) = basis(n);
    let rim = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / sides as f64;
        let (s, co) = t.sin_cos();
        let r = r as f64;
        Vertex {
            position: (c + (a * co + b * s) * r).as_vec3().into(),
            normal: n.as_vec3().into(),
            uv: [0.0; 2],
        }
    };
    let mid = Vertex {
        position: center,
        normal: n.as_vec3().into(),
        uv: [0.0; 2],
    };
    for k in 0..sides {
        out.push([mid, rim(k), rim(k + 1)]);
    }
}
