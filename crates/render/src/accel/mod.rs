//! Ray tracing behind sprig's own interface, [`Accelerator`]: closest hit, any hit
//! (shadows) and all hits along a ray (translucent shadows). [`Bvh`] implements it with
//! sprig's own eight-wide BVH over triangles, spheres and curve segments (hairs), built and
//! traversed as Embree does on a CPU (`bvh/`). Where `build.rs` found
//! Embree 3 (`cfg(sprig_embree)`), [`Backend::Embree`] implements it on Intel's Embree
//! (`embree.rs`).

use crate::math::{Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::aabb::Aabb;
use obvhs::ray::Ray;
use std::time::Duration;

mod bvh;
#[cfg(sprig_embree)]
mod embree;
pub(crate) mod huge;

pub use bvh::Bvh;

/// A curve segment (a hair piece): a cone frustum from `p0` (radius `r0`) to `p1` (`r1`),
/// without caps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveSegment {
    pub p0: Vec3,
    pub p1: Vec3,
    pub r0: f32,
    pub r1: f32,
}

/// What the accelerator is built from. Primitive ids run over triangles, then spheres,
/// then curve segments.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    pub triangles: Vec<[Vec3; 3]>,
    pub spheres: Vec<(Vec3, f32)>,
    pub curves: Vec<CurveSegment>,
}

impl Geometry {
    /// Primitives whose bounds are not finite or reach beyond [`LIMIT`]: the built-in BVH
    /// leaves them out (no ray hits them).
    pub fn unusable(&self) -> usize {
        each_prim(self).filter(|p| !usable(&p.aabb())).count()
    }
}

/// The largest coordinate a primitive's bounds may have: beyond it, the box tests' slab
/// products could overflow (and the build's Morton codes lose every other position).
pub const LIMIT: f32 = 1e18;

pub(crate) fn usable(b: &Aabb) -> bool {
    b.min.cmpge(Vec3A::splat(-LIMIT)).all() && b.max.cmple(Vec3A::splat(LIMIT)).all()
}

/// A ray's hit: the primitive, the distance, and (u, v): barycentrics of vertices 1 and 2
/// for triangles, the axial parameter and angle for curves, nothing for spheres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub primitive: u32,
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

pub trait Accelerator: Send + Sync {
    /// The closest hit with `t` in (0, tmax).
    fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit>;
    /// Whether anything lies on the ray before `tmax`.
    fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool;
    /// Every hit before `tmax`, in no particular order; `visit` returns false to stop.
    fn all_hits(&self, origin: Vec3, dir: Vec3, tmax: f32, visit: &mut dyn FnMut(&Hit) -> bool);
    /// Closest hits of a batch of rays (a backend may trace them together).
    fn intersect_batch(&self, queries: &mut [Query]) {
        for q in queries {
            q.hit = self.intersect(q.origin, q.dir, q.tmax);
        }
    }
    /// Shadow queries of a batch: `hit` is `Some` when the ray is blocked.
    fn occluded_batch(&self, queries: &mut [Query]) {
        for q in queries {
            q.hit = self.occluded(q.origin, q.dir, q.tmax).then(|| q.blocked());
        }
    }
    /// Sets up the calling thread for queries (once per tile; cheap).
    fn prepare_thread(&self) {}
    /// How long building it took.
    fn build_time(&self) -> Duration;
    /// The backend's name, for messages.
    fn name(&self) -> &'static str;
    /// Bytes the structure holds (nodes, primitives, id maps), where the backend knows.
    fn memory_bytes(&self) -> Option<usize> {
        None
    }
}

/// Which ray-tracing backend to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// sprig's own eight-wide BVH (`bvh/`): always available.
    Bvh,
    /// Intel's Embree 3: built where `build.rs` finds it (Debian's `libembree-dev`).
    Embree,
}

impl Backend {
    /// The best backend this build has: Embree when compiled in.
    pub const fn best() -> Backend {
        if cfg!(sprig_embree) {
            Backend::Embree
        } else {
            Backend::Bvh
        }
    }

    pub fn available(self) -> bool {
        self == Backend::Bvh || cfg!(sprig_embree)
    }
}

impl Default for Backend {
    fn default() -> Self {
        Backend::best()
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Backend, String> {
        match s.to_ascii_lowercase().as_str() {
            "bvh" | "obvhs" => Ok(Backend::Bvh),
            "embree" => Ok(Backend::Embree),
            _ => Err(format!(
                "unknown ray-tracing backend `{s}` (expected bvh or embree)"
            )),
        }
    }
}

/// Why `--accel embree` fails where Embree was not found at build time.
#[cfg(not(sprig_embree))]
pub const NO_EMBREE: &str = "this sprig was built without Embree: install it \
     (`sudo apt install libembree-dev`) and rebuild sprig, which then uses it; \
     or use the built-in BVH (`--accel bvh`)";

/// Builds the accelerator of a backend over the geometry.
pub fn build(g: &Geometry, backend: Backend) -> Result<Box<dyn Accelerator>, String> {
    match backend {
        Backend::Bvh => Ok(Box::new(Bvh::build(g)?)),
        #[cfg(sprig_embree)]
        Backend::Embree => Ok(Box::new(embree::EmbreeAccel::build(g)?)),
        #[cfg(not(sprig_embree))]
        Backend::Embree => Err(NO_EMBREE.into()),
    }
}

/// A primitive as the BVH build reads it and its leaves keep spheres and curves: plain
/// `Vec3`s, 40 bytes (a hair scene has millions of curve segments).
#[derive(Debug, Clone, Copy)]
enum Prim {
    Triangle { v0: Vec3, e1: Vec3, e2: Vec3 },
    Sphere { c: Vec3, r: f32 },
    Curve(CurveSegment),
}

impl Boundable for Prim {
    fn aabb(&self) -> Aabb {
        match *self {
            Prim::Triangle { v0, e1, e2 } => {
                let (v0, a, b) = (Vec3A::from(v0), Vec3A::from(v0 + e1), Vec3A::from(v0 + e2));
                Aabb {
                    min: v0.min(a).min(b),
                    max: v0.max(a).max(b),
                }
            }
            Prim::Sphere { c, r } => Aabb {
                min: Vec3A::from(c) - Vec3A::splat(r),
                max: Vec3A::from(c) + Vec3A::splat(r),
            },
            Prim::Curve(s) => {
                let r = s.r0.max(s.r1);
                let (p, q) = (Vec3A::from(s.p0), Vec3A::from(s.p1));
                Aabb {
                    min: p.min(q) - Vec3A::splat(r),
                    max: p.max(q) + Vec3A::splat(r),
                }
            }
        }
    }
}

impl Prim {
    /// (t, u, v) of the ray's intersection, or t = ∞.
    #[inline]
    fn intersect(&self, ray: &Ray) -> (f32, f32, f32) {
        match *self {
            Prim::Triangle { v0, e1, e2 } => {
                triangle(ray, Vec3A::from(v0), Vec3A::from(e1), Vec3A::from(e2))
            }
            Prim::Sphere { c, r } => (sphere(ray, Vec3A::from(c), r), 0.0, 0.0),
            Prim::Curve(s) => curve(ray, &s),
        }
    }
}

/// Möller–Trumbore, both sides.
#[inline]
fn triangle(ray: &Ray, v0: Vec3A, e1: Vec3A, e2: Vec3A) -> (f32, f32, f32) {
    const MISS: (f32, f32, f32) = (f32::INFINITY, 0.0, 0.0);
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return MISS;
    }
    let inv = 1.0 / det;
    let s = ray.origin - v0;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return MISS;
    }
    let q = s.cross(e1);
    let v = ray.direction.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return MISS;
    }
    let t = e2.dot(q) * inv;
    if t > ray.tmin && t < ray.tmax {
        (t, u, v)
    } else {
        MISS
    }
}

/// The nearer root in range, computed with the numerically stable form (Haines et al.,
/// Ray Tracing Gems ch. 7).
#[inline]
fn sphere(ray: &Ray, c: Vec3A, r: f32) -> f32 {
    let d = ray.direction;
    let a = d.dot(d);
    let f = ray.origin - c;
    let b = -f.dot(d);
    let l = f + (b / a) * d;
    let disc = r * r - l.dot(l);
    if disc < 0.0 {
        return f32::INFINITY;
    }
    let q = b + b.signum() * (a * disc).sqrt();
    let c0 = f.dot(f) - r * r;
    let (mut t0, mut t1) = (c0 / q, q / a);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    for t in [t0, t1] {
        if t > ray.tmin && t < ray.tmax {
            return t;
        }
    }
    f32::INFINITY
}

/// A cone frustum along p0 → p1 without caps: the quadratic of the infinite cone, then
/// the axial range. Only hits where the ray enters the surface count (the quadratic's
/// f(t) = distance² − radius² falling, f' = 2at + b < 0): rays leaving a hair start
/// outside it, and a ray that starts inside a neighbouring segment of a bent hair (at a
/// joint) must not hit that segment's inner wall. Returns (t, axial parameter, 0).
#[inline]
fn curve(ray: &Ray, s: &CurveSegment) -> (f32, f32, f32) {
    const MISS: (f32, f32, f32) = (f32::INFINITY, 0.0, 0.0);
    let p0 = Vec3A::from(s.p0);
    let axis = Vec3A::from(s.p1) - p0;
    let len = axis.length();
    if len <= 0.0 {
        return MISS;
    }
    let w = axis / len;
    let k = (s.r1 - s.r0) / len;
    let d = ray.direction;
    // Solve from the ray's point nearest the segment's middle: from a far origin the
    // quadratic's constant term |op|² − r² would lose a thin hair's r² to rounding.
    let shift = (p0 + 0.5 * axis - ray.origin).dot(d) / d.dot(d);
    let o = ray.origin + shift * d - p0;
    let (dw, ow) = (d.dot(w), o.dot(w));
    let (dp, op) = (d - dw * w, o - ow * w);
    // |op + t dp|² = (r0 + k (ow + t dw))²
    let rr = s.r0 + k * ow;
    let a = dp.dot(dp) - k * k * dw * dw;
    let b = 2.0 * (op.dot(dp) - k * rr * dw);
    let c = op.dot(op) - rr * rr;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || a.abs() < 1e-20 {
        return MISS;
    }
    let sq = disc.sqrt();
    let q = -0.5 * (b + b.signum() * sq);
    let (mut t0, mut t1) = (q / a, c / q);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    for t in [t0, t1] {
        if t + shift > ray.tmin && t + shift < ray.tmax && 2.0 * a * t + b < 0.0 {
            let h = ow + t * dw;
            if (0.0..=len).contains(&h) && s.r0 + k * h >= 0.0 {
                return (t + shift, h / len, 0.0);
            }
        }
    }
    MISS
}

/// The geometry's primitives in id order: triangles, spheres, curve segments.
fn prims(g: &Geometry) -> Vec<Prim> {
    let mut prims: Vec<Prim> =
        Vec::with_capacity(g.triangles.len() + g.spheres.len() + g.curves.len());
    prims.extend(each_prim(g));
    prims
}

fn each_prim(g: &Geometry) -> impl Iterator<Item = Prim> + '_ {
    let triangles = g.triangles.iter().map(|[a, b, c]| Prim::Triangle {
        v0: *a,
        e1: *b - *a,
        e2: *c - *a,
    });
    let spheres = g.spheres.iter().map(|&(c, r)| Prim::Sphere { c, r });
    triangles
        .chain(spheres)
        .chain(g.curves.iter().map(|&s| Prim::Curve(s)))
}

/// `d` with −0.0 components made +0.0 (x + 0 = +0 for x = ±0, x otherwise): the node
/// test picks a box's near and far planes by `d < 0` but multiplies by 1/d = −∞ for −0,
/// and missed whole subtrees for rays such as `-Vec3::Y`.
#[inline]
pub(crate) fn positive_zeros(d: Vec3A) -> Vec3A {
    d + Vec3A::ZERO
}

/// A query of a batch: a ray and its answer. (`repr(C)`: with the answer last, a query
/// is written from a path's ray by direct stores; in Rust's order the compiler copied
/// it through the stack, and the copy stalled on store forwarding, 2 % of a render.)
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct Query {
    pub origin: Vec3,
    pub dir: Vec3,
    pub tmax: f32,
    /// Closest hit (or, for shadow queries, whether anything was hit: `Some` with t).
    pub hit: Option<Hit>,
}

impl Query {
    /// The answer of a shadow query whose ray is blocked (only `is_some` matters).
    pub fn blocked(&self) -> Hit {
        Hit {
            primitive: 0,
            t: self.tmax,
            u: 0.0,
            v: 0.0,
        }
    }

    pub fn new(origin: Vec3, dir: Vec3, tmax: f32) -> Query {
        Query {
            origin,
            dir,
            tmax,
            hit: None,
        }
    }
}

/// Prefetches the two cache lines from `p` on.
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    prefetch_line(p);
    prefetch_line((p as *const u8).wrapping_add(64));
}

/// Prefetches one cache line.
#[inline(always)]
pub(crate) fn prefetch_line<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint; it never faults, whatever the address.
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Bvh {
        Bvh::build(&Geometry {
            triangles: vec![
                [
                    Vec3::new(-1.0, -1.0, 0.0),
                    Vec3::new(1.0, -1.0, 0.0),
                    Vec3::new(0.0, 1.0, 0.0),
                ],
                [
                    Vec3::new(-1.0, -1.0, 2.0),
                    Vec3::new(1.0, -1.0, 2.0),
                    Vec3::new(0.0, 1.0, 2.0),
                ],
            ],
            spheres: vec![(Vec3::new(5.0, 0.0, 0.0), 1.0)],
            curves: vec![CurveSegment {
                p0: Vec3::new(-5.0, -1.0, 0.0),
                p1: Vec3::new(-5.0, 1.0, 0.0),
                r0: 0.5,
                r1: 0.25,
            }],
        })
        .unwrap()
    }

    #[test]
    fn closest_any_and_all_hits() {
        let b = scene();
        let o = Vec3::new(0.0, 0.0, -3.0);
        let h = b.intersect(o, Vec3::Z, f32::INFINITY).unwrap();
        assert_eq!(h.primitive, 0);
        assert!((h.t - 3.0).abs() < 1e-5);
        assert!((h.u - 0.25).abs() < 1e-5 && (h.v - 0.5).abs() < 1e-5);
        assert!(b.occluded(o, Vec3::Z, 10.0));
        assert!(!b.occluded(o, Vec3::Z, 2.5));
        let mut all = Vec::new();
        b.all_hits(o, Vec3::Z, 100.0, &mut |h| {
            all.push(h.primitive);
            true
        });
        all.sort();
        assert_eq!(all, vec![0, 1]);
        // Sphere and curve.
        let h = b
            .intersect(Vec3::new(5.0, 0.0, -3.0), Vec3::Z, f32::INFINITY)
            .unwrap();
        assert_eq!(h.primitive, 2);
        assert!((h.t - 2.0).abs() < 1e-5);
        let h = b
            .intersect(Vec3::new(-5.0, 0.0, -3.0), Vec3::Z, f32::INFINITY)
            .unwrap();
        assert_eq!(h.primitive, 3);
        // At the middle the radius is 0.375.
        assert!((h.t - (3.0 - 0.375)).abs() < 1e-4, "{}", h.t);
        assert!((h.u - 0.5).abs() < 1e-4);
        assert!(
            b.intersect(Vec3::new(-5.0, 1.5, -3.0), Vec3::Z, f32::INFINITY)
                .is_none()
        );
        assert!(b.intersect(o, -Vec3::Z, f32::INFINITY).is_none());
    }

    /// Curves are hit from outside only: a ray from inside a segment passes it.
    #[test]
    fn curves_are_entered_not_left() {
        let seg = CurveSegment {
            p0: Vec3::new(0.0, -1.0, 0.0),
            p1: Vec3::new(0.0, 1.0, 0.0),
            r0: 0.5,
            r1: 0.25,
        };
        let b = Bvh::build(&Geometry {
            curves: vec![seg],
            ..Geometry::default()
        })
        .unwrap();
        // (Oblique rays from below would enter through the open end and meet only the
        // inner wall: hairs are closed by their neighbours, not by caps.)
        for d in [Vec3::Z, -Vec3::X, Vec3::new(0.8, 0.3, 0.5).normalize()] {
            assert!(b.intersect(Vec3::ZERO, d, f32::INFINITY).is_none(), "{d}");
            let h = b.intersect(-d * 3.0, d, f32::INFINITY).expect("entered");
            assert!(h.t < 3.0);
        }
    }

    /// Directions with −0.0 components (`-Vec3::Y` is (−0, −1, −0)) find what (0, −1, 0)
    /// finds.
    #[test]
    fn negative_zero_directions_hit() {
        let seg = CurveSegment {
            p0: Vec3::new(0.0, 0.0, 3.0),
            p1: Vec3::new(4.0, 0.0, 3.0),
            r0: 0.05,
            r1: 0.05,
        };
        let b = Bvh::build(&Geometry {
            curves: vec![seg],
            ..Geometry::default()
        })
        .unwrap();
        let o = Vec3::new(1.0, 2.0, 3.0);
        let h = b.intersect(o, -Vec3::Y, f32::INFINITY).expect("hit");
        assert!((h.t - 1.95).abs() < 1e-4);
        assert!(b.occluded(o, -Vec3::Y, 10.0));
        let mut n = 0;
        b.all_hits(o, -Vec3::Y, 10.0, &mut |_| {
            n += 1;
            true
        });
        assert_eq!(n, 1);
    }
}

/// The Embree backend answers as the built-in one: same primitive ids, distances and
/// (u, v), spheres and hair curves included, for closest, any and all hits, one at a
/// time and in streams.
#[cfg(all(test, sprig_embree))]
mod embree_tests {
    use super::*;

    fn r(i: u32, d: u32) -> f32 {
        sobol_burley::sample(i, d, 5)
    }

    /// Triangles, spheres and bent tapering hairs (polylines whose segments share
    /// their joints) in a 10³ box.
    fn geometry() -> Geometry {
        let mut g = Geometry::default();
        for i in 0..2000 {
            let c = Vec3::new(r(i, 0), r(i, 1), r(i, 2)) * 10.0;
            g.triangles.push([
                c,
                c + Vec3::new(0.5, 0.0, 0.1),
                c + Vec3::new(0.0, 0.4, 0.2),
            ]);
        }
        g.spheres.push((Vec3::new(5.0, 5.0, 5.0), 1.0));
        g.spheres.push((Vec3::new(2.0, 8.0, 3.0), 0.5));
        for h in 0..300 {
            let mut p = Vec3::new(r(h, 9), r(h, 10), r(h, 11)) * 10.0;
            let mut dir = Vec3::new(r(h, 12), r(h, 13), r(h, 14)) * 2.0 - Vec3::ONE;
            let (mut rad, n) = (0.05 + 0.1 * r(h, 15), 4);
            for k in 0..n {
                dir = (dir + Vec3::new(0.3, 0.2 * k as f32, -0.1)).normalize();
                let q = p + dir * 0.8;
                let r1 = rad * 0.8;
                g.curves.push(CurveSegment {
                    p0: p,
                    p1: q,
                    r0: rad,
                    r1,
                });
                (p, rad) = (q, r1);
            }
        }
        g
    }

    /// Rays from random places in random directions, and rays that start on the axis
    /// of a hair at a joint (inside two segments at once) going out sideways.
    fn rays(g: &Geometry) -> Vec<Query> {
        let mut qs: Vec<Query> = (0..3000)
            .map(|i| {
                let o = Vec3::new(r(i, 3), r(i, 4), r(i, 5)) * 10.0;
                let z = 2.0 * r(i, 6) - 1.0;
                let phi = std::f32::consts::TAU * r(i, 7);
                let s = (1.0 - z * z).sqrt();
                let d = Vec3::new(s * phi.cos(), z, s * phi.sin());
                Query::new(o, d, if i % 4 == 0 { 1.5 } else { f32::INFINITY })
            })
            .collect();
        for (k, c) in g.curves.iter().enumerate().step_by(4) {
            let side = (c.p1 - c.p0).normalize().any_orthonormal_vector();
            // Just short of the joint (exactly on its plane is a tie of the two
            // backends' inclusive and exclusive ends).
            let near_joint = c.p1 - (c.p1 - c.p0) * 0.02;
            qs.push(Query::new(near_joint, side, f32::INFINITY));
            let tmax = if k % 8 == 0 { 3.0 } else { 10.0 };
            qs.push(Query::new(near_joint - side * 3.0, side, tmax));
        }
        qs
    }

    /// How deep the ray goes into the segment, over its radius there (f64, sampled):
    /// near 0 for a ray that grazes it, where the two backends' rounding may disagree.
    fn depth(c: &CurveSegment, q: &Query) -> f64 {
        let (o, d) = (q.origin.as_dvec3(), q.dir.as_dvec3());
        let (p0, ax) = (c.p0.as_dvec3(), (c.p1 - c.p0).as_dvec3());
        let mid = (p0 + 0.5 * ax - o).dot(d);
        let reach = ax.length() + 2.0 * c.r0.max(c.r1) as f64;
        (0..=4000)
            .map(|i| {
                let t = mid + reach * (i as f64 / 2000.0 - 1.0);
                let p = o + d * t;
                let h = (p - p0).dot(ax) / ax.length_squared();
                let r = c.r0 as f64 + (c.r1 - c.r0) as f64 * h;
                let inside = (0.0..=1.0).contains(&h) && t > 0.0 && t < q.tmax as f64;
                if inside {
                    (r - (p - p0 - ax * h).length()) / r
                } else {
                    -1.0
                }
            })
            .fold(-1.0, f64::max)
    }

    #[test]
    fn embree_agrees_with_the_bvh() {
        let g = geometry();
        let bvh = build(&g, Backend::Bvh).unwrap();
        let emb = build(&g, Backend::Embree).unwrap();
        let qs = rays(&g);
        let first_curve = g.triangles.len() + g.spheres.len();
        let (mut hits, mut hair_hits, mut grazes) = (0, 0, 0);
        for (i, q) in qs.iter().enumerate() {
            let (o, d, tmax) = (q.origin, q.dir, q.tmax);
            let all = |acc: &dyn Accelerator| {
                let mut v = Vec::new();
                acc.all_hits(o, d, tmax, &mut |h| {
                    v.push(h.primitive);
                    true
                });
                v.sort();
                v
            };
            let (all_a, all_b) = (all(bvh.as_ref()), all(emb.as_ref()));
            let differ: Vec<u32> = all_a
                .iter()
                .filter(|p| !all_b.contains(p))
                .chain(all_b.iter().filter(|p| !all_a.contains(p)))
                .copied()
                .collect();
            // Only hairs that the ray grazes may be found by one backend alone.
            for &p in &differ {
                let c = (p as usize).checked_sub(first_curve).map(|k| &g.curves[k]);
                let depth = c.map_or(1.0, |c| depth(c, q));
                assert!(depth < 1e-3, "ray {i}: {all_a:?} {all_b:?} (depth {depth})");
            }
            grazes += !differ.is_empty() as u32;
            let (a, b) = (bvh.intersect(o, d, tmax), emb.intersect(o, d, tmax));
            let (pa, pb) = (a.map(|h| h.primitive), b.map(|h| h.primitive));
            if !differ.is_empty() && pa != pb {
                assert!(
                    [pa, pb].iter().flatten().any(|p| differ.contains(p)),
                    "ray {i}"
                );
                continue;
            }
            assert_eq!(pa, pb, "ray {i}");
            if let (Some(a), Some(b)) = (a, b) {
                hits += 1;
                hair_hits += (a.primitive as usize >= first_curve) as u32;
                assert!(
                    (a.t - b.t).abs() < 1e-3 * a.t.max(1.0),
                    "ray {i}: {a:?} {b:?}"
                );
                assert!(
                    (a.u - b.u).abs() < 1e-3 && (a.v - b.v).abs() < 1e-3,
                    "ray {i}"
                );
            }
            if differ.is_empty() {
                assert_eq!(
                    bvh.occluded(o, d, tmax),
                    emb.occluded(o, d, tmax),
                    "ray {i}"
                );
            }
        }
        assert!(hits > 800 && hair_hits > 100, "{hits} {hair_hits}");
        assert!(grazes <= qs.len() as u32 / 500, "{grazes} grazing rays");
    }

    /// Directions need not be unit vectors: t is in their units, in both backends.
    #[test]
    fn embree_takes_directions_of_any_length() {
        let g = geometry();
        let (bvh, emb) = (
            build(&g, Backend::Bvh).unwrap(),
            build(&g, Backend::Embree).unwrap(),
        );
        let mut hairs = 0;
        for q in rays(&g).iter().take(1500) {
            let (a, b) = (
                bvh.intersect(q.origin, q.dir, q.tmax),
                emb.intersect(q.origin, q.dir, q.tmax),
            );
            for scale in [0.5f32, 3.0] {
                let d = q.dir * scale;
                let (sa, sb) = (
                    bvh.intersect(q.origin, d, q.tmax / scale),
                    emb.intersect(q.origin, d, q.tmax / scale),
                );
                for (which, x, y) in [("bvh", a, sa), ("embree", b, sb)] {
                    assert_eq!(
                        x.map(|h| h.primitive),
                        y.map(|h| h.primitive),
                        "{which}: {q:?} × {scale}"
                    );
                    if let (Some(x), Some(y)) = (x, y) {
                        assert!(
                            (x.t - y.t * scale).abs() < 1e-3 * x.t.max(1.0),
                            "{which}: {x:?} {y:?} × {scale}"
                        );
                        hairs += (x.primitive as usize >= g.triangles.len() + 2) as u32;
                    }
                }
            }
        }
        assert!(hairs > 50, "{hairs}");
    }

    /// Embree's ray streams answer as its single queries, and so as the built-in
    /// backend (but for grazing rays), invalid rays among them.
    #[test]
    fn embree_streams_agree_with_the_bvh() {
        let g = geometry();
        let (bvh, emb) = (
            build(&g, Backend::Bvh).unwrap(),
            build(&g, Backend::Embree).unwrap(),
        );
        let mut qs = rays(&g);
        qs[7].dir = Vec3::ZERO;
        let mut shadows = qs.clone();
        emb.intersect_batch(&mut qs);
        emb.occluded_batch(&mut shadows);
        let mut hits = 0;
        let mut agree = 0;
        for (q, s) in qs.iter().zip(&shadows) {
            let want = emb.intersect(q.origin, q.dir, q.tmax);
            assert_eq!(
                q.hit.map(|h| h.primitive),
                want.map(|h| h.primitive),
                "{q:?}"
            );
            assert_eq!(s.hit.is_some(), want.is_some());
            hits += want.is_some() as u32;
            let bvh_hit = bvh.intersect(q.origin, q.dir, q.tmax);
            agree += (bvh_hit.map(|h| h.primitive) == want.map(|h| h.primitive)) as usize;
        }
        assert!(hits > 800 && agree + 10 > qs.len(), "{hits} {agree}");
        assert!(qs[7].hit.is_none() && shadows[7].hit.is_none());
    }
}

/// Without Embree, asking for it says what to install.
#[cfg(all(test, not(sprig_embree)))]
mod no_embree_tests {
    use super::*;

    #[test]
    fn asking_for_embree_without_it_says_what_to_install() {
        assert_eq!(Backend::best(), Backend::Bvh);
        assert!(!Backend::Embree.available());
        let e = build(&Geometry::default(), Backend::Embree).err().unwrap();
        assert!(e.contains("sudo apt install libembree-dev"), "{e}");
    }
}
