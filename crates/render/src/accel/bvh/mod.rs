//! sprig's own BVH, built to trace incoherent rays on a CPU as Embree does: eight-wide
//! nodes with float boxes (`node.rs`), triangles four to a leaf block for SIMD tests
//! (`tri4.rs`), a build with split references, a binned SAH binary tree (`sah.rs`) and
//! its SAH-optimal collapse (`plan.rs`, `build.rs`), and ordered traversal compiled for
//! AVX2 where the processor has it (`traverse.rs`). Spheres and curve segments (hairs)
//! sit in leaves of their own.

mod build;
mod node;
mod plan;
mod sah;
mod traverse;
mod tri4;

use super::{Accelerator, Geometry, Hit, Prim, Query};
use crate::math::Vec3;
use glam::Vec3A;
use node::{Child, Node};
use std::time::{Duration, Instant};
use tri4::Tri4;

/// A child reference's leaf bit; below it, the kind, the count less one (3 bits) and the
/// first block or primitive (27 bits).
pub(super) const LEAF: u32 = 1 << 31;
const KIND_SHIFT: u32 = 30;
const COUNT_SHIFT: u32 = 27;
pub(super) const KIND_PRIMS: u32 = 1;
/// One more than the largest node, block or primitive index a child can hold.
pub(super) const MAX_INDEX: u32 = 1 << COUNT_SHIFT;

pub(super) fn leaf_child(first: usize, count: usize, kind: u32) -> Result<Child, String> {
    debug_assert!((1..=8).contains(&count));
    if first + count > MAX_INDEX as usize {
        return Err(format!(
            "the scene has too many primitives for the built-in BVH (more than {MAX_INDEX} \
             leaf blocks); use Embree (`--accel embree`)"
        ));
    }
    Ok(LEAF | kind << KIND_SHIFT | ((count - 1) as u32) << COUNT_SHIFT | first as u32)
}

/// (first, count, kind) of a leaf reference.
#[inline(always)]
pub(super) fn leaf_parts(c: Child) -> (usize, usize, u32) {
    (
        (c & (MAX_INDEX - 1)) as usize,
        ((c >> COUNT_SHIFT) & 7) as usize + 1,
        (c >> KIND_SHIFT) & 1,
    )
}

/// The wide BVH over a scene's primitives.
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<Tri4>,
    tri_ids: Vec<tri4::Ids4>,
    prims: Vec<Prim>,
    prim_ids: Vec<u32>,
    root: Child,
    max_stack: usize,
    /// Whether the traversal compiled for AVX2 and FMA runs here.
    avx2: bool,
    /// Primitives left out for non-finite bounds.
    pub skipped: usize,
    pub build_time: Duration,
}

impl Bvh {
    pub fn build(g: &Geometry) -> Result<Bvh, String> {
        let t0 = Instant::now();
        let prims = super::prims(g);
        let built = build::build(&prims)?;
        drop(prims);
        Ok(Bvh {
            nodes: built.nodes,
            tris: built.tris,
            tri_ids: built.tri_ids,
            prims: built.prims,
            prim_ids: built.prim_ids,
            root: built.root,
            max_stack: built.max_stack,
            avx2: avx2(),
            skipped: built.skipped,
            build_time: t0.elapsed(),
        })
    }
}

fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("popcnt")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("lzcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Prefetches what a child reference points at.
#[inline(always)]
fn prefetch_child(bvh: &Bvh, c: Child) {
    if c & LEAF == 0 {
        if let Some(n) = bvh.nodes.get(c as usize) {
            // The node's four cache lines.
            let p = n as *const node::Node as *const u8;
            super::prefetch(p);
            super::prefetch(p.wrapping_add(128));
        }
    } else {
        let (first, count, kind) = leaf_parts(c);
        if kind != KIND_PRIMS
            && let Some(block) = bvh.tris.get(first)
        {
            // Every cache line of the leaf's blocks (a block is 144 bytes).
            let p = block as *const Tri4 as *const u8;
            let end = p.wrapping_add(count * std::mem::size_of::<Tri4>() - 1);
            let lines = (end as usize / 64 - p as usize / 64 + 1).min(PREFETCH_LINES);
            for k in 0..lines {
                super::prefetch_line(p.wrapping_add(64 * k));
            }
        }
    }
}

/// The most cache lines prefetched for a leaf.
const PREFETCH_LINES: usize = 8;

impl Accelerator for Bvh {
    fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        let mut q = [Query::new(origin, dir, tmax)];
        traverse::trace(self, &mut q, traverse::Mode::Closest);
        q[0].hit
    }

    fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        let mut q = [Query::new(origin, dir, tmax)];
        traverse::trace(self, &mut q, traverse::Mode::Any);
        q[0].hit.is_some()
    }

    /// Traversed interleaved (`traverse.rs`), so that the rays' memory waits overlap.
    fn intersect_batch(&self, queries: &mut [Query]) {
        traverse::trace(self, queries, traverse::Mode::Closest);
    }

    fn occluded_batch(&self, queries: &mut [Query]) {
        traverse::trace(self, queries, traverse::Mode::Any);
    }

    fn all_hits(&self, origin: Vec3, dir: Vec3, tmax: f32, visit: &mut dyn FnMut(&Hit) -> bool) {
        traverse::all_hits(self, Vec3A::from(origin), Vec3A::from(dir), tmax, visit);
    }

    fn build_time(&self) -> Duration {
        self.build_time
    }

    fn name(&self) -> &'static str {
        "BVH"
    }

    fn memory_bytes(&self) -> Option<usize> {
        use std::mem::size_of_val;
        Some(
            size_of_val(self.nodes.as_slice())
                + size_of_val(self.tris.as_slice())
                + size_of_val(self.tri_ids.as_slice())
                + size_of_val(self.prims.as_slice())
                + size_of_val(self.prim_ids.as_slice()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::CurveSegment;
    use obvhs::ray::Ray;

    fn r(i: u32, d: u32) -> f32 {
        sobol_burley::sample(i, d, 11)
    }

    /// Small triangles, long thin ones (split into several references), spheres and
    /// bent hairs, in a 10-unit cube.
    fn geometry() -> Geometry {
        let mut g = Geometry::default();
        for i in 0..4000 {
            let c = Vec3::new(r(i, 0), r(i, 1), r(i, 2)) * 10.0;
            let long = if i % 7 == 0 { 8.0 } else { 0.4 };
            g.triangles.push([
                c,
                c + Vec3::new(long, 0.3 * r(i, 3), 0.1),
                c + Vec3::new(0.0, 0.3, 0.2 + long * r(i, 4) * 0.2),
            ]);
        }
        for i in 0..200 {
            let c = Vec3::new(r(i, 5), r(i, 6), r(i, 7)) * 10.0;
            g.spheres.push((c, 0.05 + 0.2 * r(i, 8)));
        }
        // Left out of the tree (ids stay as they are).
        g.triangles[5] = [Vec3::NAN; 3];
        for i in 0..300 {
            let p = Vec3::new(r(i, 9), r(i, 10), r(i, 11)) * 10.0;
            let q = p + Vec3::new(r(i, 12) - 0.5, 1.0, r(i, 13) - 0.5);
            g.curves.push(CurveSegment {
                p0: p,
                p1: q,
                r0: 0.05,
                r1: 0.02,
            });
        }
        g
    }

    /// Random rays, then runs of eight of one direction (shadow rays towards one light),
    /// some with a ray that cannot hit (no direction or a NaN origin).
    fn rays() -> Vec<Query> {
        let mut rays = random_rays();
        for i in 0..1600 {
            let g = 3000 + i / 8;
            let d = Vec3::new(r(g, 26), r(g, 27), r(g, 28)) * 2.0 - Vec3::ONE;
            let o = Vec3::new(r(i, 29), r(i, 30), r(i, 31)) * 12.0 - Vec3::ONE;
            let q = match (g % 9, i % 8) {
                (0, 3) => Query::new(Vec3::splat(f32::NAN), d, f32::INFINITY),
                (1, 5) => Query::new(o, Vec3::ZERO, f32::INFINITY),
                (2, _) => Query::new(o, Vec3::new(d.x, 0.0, -0.0), 4.0),
                _ => Query::new(o, d, if g % 4 == 0 { 3.0 } else { f32::INFINITY }),
            };
            rays.push(q);
        }
        rays
    }

    fn random_rays() -> Vec<Query> {
        (0..3000)
            .map(|i| {
                let o = Vec3::new(r(i, 20), r(i, 21), r(i, 22)) * 12.0 - Vec3::ONE;
                let z = 2.0 * r(i, 23) - 1.0;
                let phi = std::f32::consts::TAU * r(i, 24);
                let s = (1.0 - z * z).sqrt();
                let mut d = Vec3::new(s * phi.cos(), z, s * phi.sin());
                if i % 5 == 0 {
                    d = Vec3::new(d.x, 0.0, -0.0).normalize_or(Vec3::X); // zero components
                }
                Query::new(
                    o,
                    d * (0.5 + r(i, 25)),
                    if i % 3 == 0 { 4.0 } else { f32::INFINITY },
                )
            })
            .collect()
    }

    /// Every primitive tested against every ray: the answers the BVH must give.
    fn brute(prims: &[Prim], q: &Query) -> Vec<(u32, f32)> {
        if !q.origin.is_finite() || q.dir == Vec3::ZERO {
            return Vec::new(); // no ray: nothing hit
        }
        let ray = Ray::new(
            Vec3A::from(q.origin),
            super::super::positive_zeros(Vec3A::from(q.dir)),
            0.0,
            q.tmax,
        );
        let mut hits: Vec<(u32, f32)> = prims
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let (t, _, _) = p.intersect(&ray);
                (t < q.tmax).then_some((i as u32, t))
            })
            .collect();
        hits.sort_by(|a, b| a.1.total_cmp(&b.1));
        hits
    }

    #[test]
    fn answers_as_testing_every_primitive_does() {
        let g = geometry();
        let prims = super::super::prims(&g);
        let mut paths = vec![Bvh::build(&g).unwrap()];
        let mut lanes = Bvh::build(&g).unwrap();
        lanes.avx2 = false;
        paths.push(lanes);
        let queries = rays();
        let (mut hits, mut shared) = (0, 0);
        for bvh in &paths {
            let mut closest = queries.clone();
            let mut shadow = queries.clone();
            bvh.intersect_batch(&mut closest);
            bvh.occluded_batch(&mut shadow);
            for (k, q) in queries.iter().enumerate() {
                let want = brute(&prims, q);
                let one = bvh.intersect(q.origin, q.dir, q.tmax);
                assert_eq!(one, closest[k].hit, "ray {k}: one ray and a batch differ");
                assert_eq!(bvh.occluded(q.origin, q.dir, q.tmax), !want.is_empty());
                assert_eq!(shadow[k].hit.is_some(), !want.is_empty(), "ray {k}");
                match (want.first(), closest[k].hit) {
                    (None, None) => {}
                    (Some(&(id, t)), Some(h)) => {
                        hits += 1;
                        // Ties (a shared edge) may answer either primitive.
                        assert!(
                            (h.t - t).abs() <= 1e-5 * t.max(1.0),
                            "ray {k}: {h:?} vs {t}"
                        );
                        if h.primitive != id {
                            let tie = want.iter().any(|&(j, s)| j == h.primitive && s == h.t);
                            assert!(tie, "ray {k}: {} instead of {id}", h.primitive);
                        }
                    }
                    (w, h) => panic!("ray {k}: want {w:?}, got {h:?}"),
                }
                let mut all = Vec::new();
                bvh.all_hits(q.origin, q.dir, q.tmax, &mut |h| {
                    all.push(h.primitive);
                    true
                });
                all.sort_unstable();
                let mut ids: Vec<u32> = want.iter().map(|w| w.0).collect();
                ids.sort_unstable();
                assert_eq!(all, ids, "ray {k}: all hits, each once");
                shared += (all.len() > 1) as usize;
            }
        }
        assert!(
            hits > 1000 && shared > 100,
            "{hits} hits, {shared} with several"
        );
    }

    #[test]
    fn tiny_empty_and_hostile_scenes() {
        let empty = Bvh::build(&Geometry::default()).unwrap();
        assert!(empty.intersect(Vec3::ZERO, Vec3::X, 1.0).is_none());
        let mut g = Geometry::default();
        g.triangles.push([
            Vec3::new(0.0, -1.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(0.0, 0.0, 1.0),
        ]);
        // Left out, not a panic: a non-finite triangle and an enormous sphere.
        g.triangles
            .push([Vec3::splat(f32::NAN), Vec3::ONE, Vec3::X]);
        g.spheres.push((Vec3::ZERO, f32::INFINITY));
        g.spheres.push((Vec3::new(5.0, 0.0, 0.0), 2e19));
        g.spheres.push((Vec3::new(0.0, 0.0, 5e17), 1e17));
        let one = Bvh::build(&g).unwrap();
        assert_eq!(one.skipped, 3);
        let h = one
            .intersect(Vec3::new(-2.0, 0.0, 0.0), Vec3::X, 10.0)
            .unwrap();
        assert_eq!(h.primitive, 0);
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!(
            one.intersect(Vec3::new(-2.0, 0.0, 0.0), -Vec3::X, 10.0)
                .is_none()
        );
        assert!(
            one.intersect(Vec3::splat(f32::NAN), Vec3::X, 10.0)
                .is_none()
        );
        assert!(
            one.intersect(Vec3::new(-2.0, 0.0, 0.0), Vec3::ZERO, 10.0)
                .is_none()
        );
    }
}
