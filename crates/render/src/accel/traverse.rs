//! Interleaved traversal of the compressed wide BVH (Ylitie, Karras and Laine 2017,
//! "Efficient incoherent ray traversal on GPUs", Algorithm 1: node groups and primitive
//! groups with a stack of groups), written as a state machine that advances one step — one
//! node or one primitive — at a time. Several rays advance in turn, and each prefetches
//! what its next step reads, so that the cache misses of incoherent rays (diffuse
//! bounces, shadows) overlap instead of following one another.

use super::{Bvh, Hit, Query};
use glam::{UVec2, Vec3A};
use obvhs::ray::Ray;

/// Rays in flight per batch.
pub const LANES: usize = 16;

const STACK: usize = 64;
const NO_HIT: u32 = u32::MAX;

#[derive(Clone, Copy)]
struct Lane {
    ray: Ray,
    oct_inv4: u32,
    node_group: UVec2,
    prim_group: UVec2,
    best: u32,
    u: f32,
    v: f32,
    sp: usize,
    active: bool,
    stack: [UVec2; STACK],
}

/// For each of the 8 child slots, which octant order the ray visits children in
/// ((7 − octant) in each byte), as the CWBVH nodes encode it.
fn octant_inv4(d: Vec3A) -> u32 {
    (if d.x < 0.0 { 0 } else { 0x0404_0404 })
        | (if d.y < 0.0 { 0 } else { 0x0202_0202 })
        | (if d.z < 0.0 { 0 } else { 0x0101_0101 })
}

fn first_bit_high(x: u32) -> u32 {
    31 - x.leading_zeros()
}

/// Prefetches the two cache lines from `p` on.
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint; it never faults, whatever the address.
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
        _mm_prefetch::<_MM_HINT_T0>((p as *const i8).wrapping_add(64));
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

impl Lane {
    fn new(q: &Query) -> Lane {
        let origin = Vec3A::from(q.origin);
        let dir = super::positive_zeros(Vec3A::from(q.dir));
        let ok = origin.is_finite() && dir.is_finite() && dir != Vec3A::ZERO && q.tmax > 0.0;
        Lane {
            ray: Ray::new(
                if ok { origin } else { Vec3A::ZERO },
                if ok { dir } else { Vec3A::Y },
                0.0,
                if ok { q.tmax } else { 0.0 },
            ),
            oct_inv4: octant_inv4(dir),
            node_group: UVec2::new(0, 0x8000_0000),
            prim_group: UVec2::ZERO,
            best: NO_HIT,
            u: 0.0,
            v: 0.0,
            sp: 0,
            active: ok,
            stack: [UVec2::ZERO; STACK],
        }
    }

    /// The node the next node step visits, from a group with hits.
    fn next_child(&self, group: UVec2) -> u32 {
        let hits = group.y;
        let off = first_bit_high(hits);
        let slot = (off - 24) ^ (self.oct_inv4 & 0xff);
        let rel = (hits & !(u32::MAX << slot)).count_ones();
        group.x + rel
    }

    /// Prefetches what the next step reads.
    fn prefetch_next(&self, bvh: &Bvh) {
        if self.prim_group.y != 0 {
            let k = first_bit_high(self.prim_group.y);
            if let Some(p) = bvh.prims.get((self.prim_group.x + k) as usize) {
                prefetch(p);
            }
            return;
        }
        let group = if self.node_group.y & 0xff00_0000 != 0 {
            self.node_group
        } else if self.sp > 0 {
            self.stack[self.sp - 1]
        } else {
            return;
        };
        if let Some(n) = bvh.bvh.nodes.get(self.next_child(group) as usize) {
            prefetch(n);
        }
    }

    /// One step: the primitive tests of a group, or a node visit (then, with nothing left in the
    /// current groups, a group from the stack). Clears `active` when done.
    #[inline]
    fn step(&mut self, bvh: &Bvh, shadow: bool) {
        if self.prim_group.y != 0 {
            // The group's primitives lie side by side (the first one was prefetched):
            // all of them in one step.
            while self.prim_group.y != 0 {
                let k = first_bit_high(self.prim_group.y);
                self.prim_group.y &= !(1 << k);
                let i = self.prim_group.x + k;
                let (t, u, v) = bvh.prims[i as usize].intersect(&self.ray);
                if t < self.ray.tmax {
                    self.ray.tmax = t;
                    self.best = i;
                    self.u = u;
                    self.v = v;
                    if shadow {
                        self.active = false;
                        return;
                    }
                }
            }
        } else if self.node_group.y & 0xff00_0000 != 0 {
            let group = self.node_group;
            let child = self.next_child(group);
            self.node_group.y &= !(1 << first_bit_high(group.y));
            if self.node_group.y & 0xff00_0000 != 0 {
                if self.sp < STACK {
                    self.stack[self.sp] = self.node_group;
                    self.sp += 1;
                } else {
                    // Deeper than any BVH of ours; rather a missed branch than a crash.
                    debug_assert!(false, "CWBVH traversal stack overflow");
                }
            }
            let node = &bvh.bvh.nodes[child as usize];
            let hitmask = node.intersect_ray(&self.ray, self.oct_inv4);
            self.node_group = UVec2::new(
                node.child_base_idx,
                (hitmask & 0xff00_0000) | node.imask as u32,
            );
            self.prim_group = UVec2::new(node.primitive_base_idx, hitmask & 0x00ff_ffff);
        } else {
            self.node_group = UVec2::ZERO;
        }
        if self.prim_group.y == 0 && self.node_group.y & 0xff00_0000 == 0 {
            if self.sp == 0 {
                self.active = false;
                return;
            }
            self.sp -= 1;
            self.node_group = self.stack[self.sp];
        }
        self.prefetch_next(bvh);
    }
}

/// Starts the next query that has a ray to trace; answers the others (no hit) on the way.
fn start(bvh: &Bvh, queries: &mut [Query], next: &mut usize) -> Option<(usize, Lane)> {
    while *next < queries.len() {
        let i = *next;
        *next += 1;
        let l = Lane::new(&queries[i]);
        if l.active {
            l.prefetch_next(bvh);
            return Some((i, l));
        }
        queries[i].hit = None;
    }
    None
}

fn answer(bvh: &Bvh, l: &Lane) -> Option<Hit> {
    (l.best != NO_HIT).then(|| Hit {
        primitive: bvh.ids[l.best as usize],
        t: l.ray.tmax,
        u: l.u,
        v: l.v,
    })
}

/// Traverses the queries [`LANES`] at a time, in turn; a lane whose ray is done takes
/// the next query at once, so that the lanes stay full until the batch runs out.
pub fn run(bvh: &Bvh, queries: &mut [Query], shadow: bool) {
    if bvh.prims.is_empty() || bvh.bvh.nodes.is_empty() {
        for q in queries.iter_mut() {
            q.hit = None;
        }
        return;
    }
    let mut next = 0;
    let mut lanes: [Option<(usize, Lane)>; LANES] = [None; LANES];
    for slot in lanes.iter_mut() {
        *slot = start(bvh, queries, &mut next);
    }
    let mut busy = lanes.iter().filter(|l| l.is_some()).count();
    while busy > 0 {
        for slot in lanes.iter_mut() {
            let Some((i, l)) = slot else { continue };
            l.step(bvh, shadow);
            if !l.active {
                queries[*i].hit = answer(bvh, l);
                *slot = start(bvh, queries, &mut next);
                if slot.is_none() {
                    busy -= 1;
                }
            }
        }
    }
}
