//! Triangles for the primitives that stay primitives in the scene: lines (tapered
//! cylinders), spheres and discs — for rasterizers and exporters that want triangles.

use crate::Vec3;

/// A vertex of a tessellated primitive: position and normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    pub position: Vec3,
    pub normal: Vec3,
}

type V = [f64; 3];

fn v(p: Vec3) -> V {
    p.map(f64::from)
}

fn f(p: V) -> Vec3 {
    p.map(|x| x as f32)
}

fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: V) -> V {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if l == 0.0 {
        a
    } else {
        [a[0] / l, a[1] / l, a[2] / l]
    }
}

/// Two unit vectors perpendicular to `d` and to each other.
fn basis(d: V) -> (V, V) {
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let a = normalize(cross(d, helper));
    let b = cross(d, a);
    (a, b)
}

/// A tapered cylinder from `p` (radius `r0`) to `q` (radius `r1`) with `sides` faces.
pub fn cylinder(p: Vec3, q: Vec3, r0: f32, r1: f32, sides: usize, out: &mut Vec<[Vertex; 3]>) {
    let (p, q) = (v(p), v(q));
    let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if len == 0.0 {
        return;
    }
    let axis = [d[0] / len, d[1] / len, d[2] / len];
    let (a, b) = basis(axis);
    let ring = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / sides as f64;
        let (s, c) = t.sin_cos();
        [
            a[0] * c + b[0] * s,
            a[1] * c + b[1] * s,
            a[2] * c + b[2] * s,
        ]
    };
    let at = |c: V, dir: V, r: f64| [c[0] + dir[0] * r, c[1] + dir[1] * r, c[2] + dir[2] * r];
    for k in 0..sides {
        let (n0, n1) = (ring(k), ring(k + 1));
        let vx = |c: V, n: V, r: f32| Vertex {
            position: f(at(c, n, r as f64)),
            normal: f(n),
        };
        let (a0, a1, b0, b1) = (vx(p, n0, r0), vx(p, n1, r0), vx(q, n0, r1), vx(q, n1, r1));
        out.push([a0, a1, b1]);
        out.push([a0, b1, b0]);
    }
}

/// A UV sphere.
pub fn sphere(center: Vec3, r: f32, rings: usize, sectors: usize, out: &mut Vec<[Vertex; 3]>) {
    let c = v(center);
    let point = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        let ph = std::f64::consts::TAU * j as f64 / sectors as f64;
        let n = [th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()];
        Vertex {
            position: f([
                c[0] + n[0] * r as f64,
                c[1] + n[1] * r as f64,
                c[2] + n[2] * r as f64,
            ]),
            normal: f(n),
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
    let c = v(center);
    let n = normalize(v(normal));
    let (a, b) = basis(n);
    let rim = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / sides as f64;
        let (s, co) = t.sin_cos();
        let r = r as f64;
        Vertex {
            position: f([
                c[0] + (a[0] * co + b[0] * s) * r,
                c[1] + (a[1] * co + b[1] * s) * r,
                c[2] + (a[2] * co + b[2] * s) * r,
            ]),
            normal: f(n),
        }
    };
    let mid = Vertex {
        position: center,
        normal: f(n),
    };
    for k in 0..sides {
        out.push([mid, rim(k), rim(k + 1)]);
    }
}
