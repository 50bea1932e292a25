//! Ordered depth-first traversal of the wide BVH (as Embree's single-ray kernels do): a
//! node's eight boxes in one test, the children hit pushed nearest last, so the nearest is
//! visited next; a stack entry keeps its entry distance, and is dropped when popped if a
//! hit found since lies nearer. Rays of a batch advance in turn, one node or leaf a step,
//! each prefetching what its next step reads: incoherent rays wait on memory, and their
//! waits then overlap (as sprig's traversal of the compressed BVH did before).

use super::node::{self, Child, EMPTY, RayBoxes};
use super::{Bvh, KIND_PRIMS, LEAF, leaf_parts};
use crate::accel::{Hit, Query, positive_zeros};
use glam::Vec3A;
use obvhs::ray::Ray;

#[derive(Clone, Copy, Default)]
pub struct Entry {
    child: Child,
    t: f32,
}

/// Rays in flight per batch.
const LANES: usize = 8;

/// What a traversal asks: the nearest hit, or any hit.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Closest,
    Any,
}

/// One ray's traversal: its ray, best hit, the next child to visit and its stack (a slice
/// of the batch's stack storage from `base`).
#[derive(Clone, Copy)]
struct Lane {
    query: usize,
    boxes: RayBoxes,
    origin: Vec3A,
    dir: Vec3A,
    tmax: f32,
    best: Option<Hit>,
    next: Child,
    base: usize,
    sp: usize,
}

impl Lane {
    /// The lane of a query, or None for a ray that cannot hit anything.
    fn new(bvh: &Bvh, query: usize, q: &Query, base: usize) -> Option<Lane> {
        let origin = Vec3A::from(q.origin);
        let dir = positive_zeros(Vec3A::from(q.dir));
        let ok = origin.is_finite() && dir.is_finite() && dir != Vec3A::ZERO && q.tmax > 0.0;
        (ok && !bvh.nodes.is_empty()).then(|| Lane {
            query,
            boxes: RayBoxes::new(origin, dir),
            origin,
            dir,
            tmax: q.tmax,
            best: None,
            next: bvh.root,
            base,
            sp: base,
        })
    }

    /// The nearest stacked child not beyond the best hit, as `next` (EMPTY when none).
    #[inline(always)]
    fn pop(&mut self, stack: &[Entry]) {
        self.next = EMPTY;
        while self.sp > self.base {
            self.sp -= 1;
            let e = stack[self.sp];
            if e.t <= self.tmax {
                self.next = e.child;
                return;
            }
        }
    }

    /// The whole traversal of one ray, with nothing to interleave: from a node, straight on
    /// to its nearest child hit.
    #[inline(always)]
    fn single<const AVX2: bool>(&mut self, bvh: &Bvh, stack: &mut [Entry], mode: Mode) {
        while self.next != EMPTY {
            let child = self.next;
            if child & LEAF != 0 {
                if !self.leaf(bvh, stack, child, mode) {
                    return;
                }
                continue;
            }
            self.node::<AVX2, true>(bvh, stack, child, mode);
        }
    }

    /// Tests leaf `child`, keeps a nearer hit and takes `next` from the stack; false when
    /// a shadow ray has found its hit.
    #[inline(always)]
    fn leaf(&mut self, bvh: &Bvh, stack: &[Entry], child: Child, mode: Mode) -> bool {
        if let Some(h) = leaf(bvh, child, self.origin, self.dir, self.tmax, mode) {
            self.tmax = h.t;
            self.best = Some(h);
            if mode == Mode::Any {
                return false;
            }
        }
        self.pop(stack);
        true
    }

    /// Tests node `child` and chooses `next`: its only child hit, the nearest of several
    /// (the others stacked, prefetched if `PREFETCH`), or the nearest stacked entry.
    #[inline(always)]
    fn node<const AVX2: bool, const PREFETCH: bool>(
        &mut self,
        bvh: &Bvh,
        stack: &mut [Entry],
        child: Child,
        mode: Mode,
    ) {
        let n = &bvh.nodes[child as usize];
        let (mask, near) = node::intersect::<AVX2>(n, &self.boxes, 0.0, self.tmax);
        if mask == 0 {
            self.pop(stack);
        } else if mask & (mask - 1) == 0 {
            self.next = n.child[mask.trailing_zeros() as usize];
        } else {
            self.push::<PREFETCH>(bvh, stack, n, mask, &near, mode);
        }
    }

    /// Stacks the children hit (in distance order for closest hits) and takes the nearest
    /// as `next`. A ray traced alone prefetches them; interleaved rays need not, as each
    /// prefetches its next child and the other rays' steps hide the wait.
    #[inline(always)]
    fn push<const PREFETCH: bool>(
        &mut self,
        bvh: &Bvh,
        stack: &mut [Entry],
        n: &node::Node,
        mut mask: u32,
        near: &[f32; node::WIDTH],
        mode: Mode,
    ) {
        let base = self.sp;
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let e = Entry {
                child: n.child[i],
                t: near[i],
            };
            if PREFETCH {
                super::prefetch_child(bvh, e.child);
            }
            // Insertion by distance, farthest deepest: the nearest ends on top.
            let mut j = self.sp;
            // Shadow rays take the children in slot order: any hit will do, and sorting
            // them (nearest or farthest first) visited as many nodes and leaves.
            while mode == Mode::Closest && j > base && stack[j - 1].t < e.t {
                stack[j] = stack[j - 1];
                j -= 1;
            }
            stack[j] = e;
            self.sp += 1;
        }
        self.sp -= 1;
        self.next = stack[self.sp].child;
    }

    /// Visits `next` (a node or a leaf) and chooses the one after it. Returns false when
    /// the ray is done.
    #[inline(always)]
    fn step<const AVX2: bool, const INTERLEAVED: bool>(
        &mut self,
        bvh: &Bvh,
        stack: &mut [Entry],
        mode: Mode,
    ) -> bool {
        let child = self.next;
        if child & LEAF != 0 {
            if !self.leaf(bvh, stack, child, mode) {
                return false;
            }
        } else {
            self.node::<AVX2, false>(bvh, stack, child, mode);
        }
        if self.next == EMPTY {
            return false;
        }
        if INTERLEAVED {
            // Other rays step before this one's next: time for its memory to arrive.
            super::prefetch_child(bvh, self.next);
        }
        true
    }
}

/// Answers a batch of queries: the nearest hit of each (or, in `Mode::Any`, some hit),
/// with t in (0, tmax).
pub fn trace(bvh: &Bvh, queries: &mut [Query], mode: Mode) {
    #[cfg(target_arch = "x86_64")]
    if bvh.avx2 {
        // SAFETY: `avx2` is set only where the processor reports AVX2 and FMA.
        return unsafe { trace_avx2(bvh, queries, mode) };
    }
    run::<false>(bvh, queries, mode)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn trace_avx2(bvh: &Bvh, queries: &mut [Query], mode: Mode) {
    run::<true>(bvh, queries, mode)
}

/// Starts the next query with a ray to trace; answers the others (no hit) on the way.
fn start(bvh: &Bvh, queries: &mut [Query], next: &mut usize, base: usize) -> Option<Lane> {
    while *next < queries.len() {
        let i = *next;
        *next += 1;
        if let Some(l) = Lane::new(bvh, i, &queries[i], base) {
            super::prefetch_child(bvh, l.next);
            return Some(l);
        }
        queries[i].hit = None;
    }
    None
}

/// Stack entries a single ray keeps on the thread's stack (a batch, or a deeper tree,
/// takes a vector).
const SMALL_STACK: usize = 1024;

#[inline(always)]
fn run<const AVX2: bool>(bvh: &Bvh, queries: &mut [Query], mode: Mode) {
    let depth = bvh.max_stack.max(1);
    let lanes = LANES.min(queries.len());
    if let [q] = queries {
        // One ray: nothing to interleave with.
        q.hit = None;
        if let Some(mut l) = Lane::new(bvh, 0, q, 0) {
            // The stack is zeroed for each ray: as small as the tree allows (1024 entries
            // took longer to clear than a ray that misses everything takes to trace).
            if depth <= 128 {
                l.single::<AVX2>(bvh, &mut [Entry::default(); 128], mode);
            } else if depth <= SMALL_STACK {
                l.single::<AVX2>(bvh, &mut [Entry::default(); SMALL_STACK], mode);
            } else {
                l.single::<AVX2>(bvh, &mut vec![Entry::default(); depth], mode);
            }
            q.hit = l.best;
        }
        return;
    }
    if depth * lanes <= SMALL_STACK {
        let mut stack = [Entry::default(); SMALL_STACK];
        interleave::<AVX2>(bvh, queries, mode, &mut stack, depth, lanes);
    } else {
        let mut stack = vec![Entry::default(); depth * lanes];
        interleave::<AVX2>(bvh, queries, mode, &mut stack, depth, lanes);
    }
}

#[inline(always)]
fn interleave<const AVX2: bool>(
    bvh: &Bvh,
    queries: &mut [Query],
    mode: Mode,
    stack: &mut [Entry],
    depth: usize,
    lanes: usize,
) {
    let mut next = 0;
    let mut slots: [Option<Lane>; LANES] = [None; LANES];
    for (k, slot) in slots.iter_mut().enumerate().take(lanes) {
        *slot = start(bvh, queries, &mut next, k * depth);
    }
    let mut busy = slots.iter().filter(|l| l.is_some()).count();
    while busy > 0 {
        for (k, slot) in slots.iter_mut().enumerate() {
            let Some(l) = slot else { continue };
            if l.step::<AVX2, true>(bvh, stack, mode) {
                continue;
            }
            queries[l.query].hit = l.best;
            *slot = start(bvh, queries, &mut next, k * depth);
            if slot.is_none() {
                busy -= 1;
            }
        }
    }
}

/// The nearest hit in a leaf (in `Mode::Any`, the first found, its primitive unnamed).
#[inline(always)]
fn leaf(bvh: &Bvh, child: Child, origin: Vec3A, dir: Vec3A, tmax: f32, mode: Mode) -> Option<Hit> {
    let (first, count, kind) = leaf_parts(child);
    let (o, d) = (&origin.to_array(), &dir.to_array());
    let mut best: Option<Hit> = None;
    let mut tmax = tmax;
    if kind == KIND_PRIMS {
        let mut ray = Ray::new(origin, dir, 0.0, tmax);
        for i in first..first + count {
            ray.tmax = tmax;
            let (t, u, v) = bvh.prims[i].intersect(&ray);
            if t < tmax {
                tmax = t;
                best = Some(Hit {
                    primitive: bvh.prim_ids[i],
                    t,
                    u,
                    v,
                });
            }
        }
    } else {
        for (b, ids) in bvh.tris[first..first + count]
            .iter()
            .zip(&bvh.tri_ids[first..first + count])
        {
            if let Some(h) = b.intersect(o, d, 0.0, tmax) {
                if mode == Mode::Any {
                    // Only whether something was hit matters (`Query::blocked`): the ids,
                    // kept apart, would cost a cache miss.
                    return Some(Hit {
                        primitive: 0,
                        t: h.t,
                        u: 0.0,
                        v: 0.0,
                    });
                }
                tmax = h.t;
                best = Some(Hit {
                    primitive: ids[h.lane],
                    t: h.t,
                    u: h.u,
                    v: h.v,
                });
            }
        }
    }
    best
}

/// Every hit with t in (0, tmax), each primitive once; `visit` returns false to stop.
pub fn all_hits(
    bvh: &Bvh,
    origin: Vec3A,
    dir: Vec3A,
    tmax: f32,
    visit: &mut dyn FnMut(&Hit) -> bool,
) {
    let dir = positive_zeros(dir);
    if bvh.nodes.is_empty()
        || !(origin.is_finite() && dir.is_finite() && dir != Vec3A::ZERO && tmax > 0.0)
    {
        return;
    }
    let boxes = RayBoxes::new(origin, dir);
    let (o, d) = (origin.to_array(), dir.to_array());
    // A split triangle lies in several leaves: report it once.
    let mut seen: Vec<u32> = Vec::new();
    let mut todo = vec![bvh.root];
    let mut report = |h: Hit, seen: &mut Vec<u32>| -> bool {
        if seen.contains(&h.primitive) {
            return true;
        }
        seen.push(h.primitive);
        visit(&h)
    };
    while let Some(child) = todo.pop() {
        if child & LEAF == 0 {
            let n = &bvh.nodes[child as usize];
            let (mut mask, _) = node::intersect::<false>(n, &boxes, 0.0, tmax);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                todo.push(n.child[i]);
            }
            continue;
        }
        let (first, count, kind) = leaf_parts(child);
        if kind == KIND_PRIMS {
            let ray = Ray::new(origin, dir, 0.0, tmax);
            for i in first..first + count {
                let (t, u, v) = bvh.prims[i].intersect(&ray);
                let h = Hit {
                    primitive: bvh.prim_ids[i],
                    t,
                    u,
                    v,
                };
                if t < tmax && !report(h, &mut seen) {
                    return;
                }
            }
        } else {
            for (b, ids) in bvh.tris[first..first + count]
                .iter()
                .zip(&bvh.tri_ids[first..first + count])
            {
                let mut go = true;
                b.intersect_all(&o, &d, 0.0, tmax, &mut |h| {
                    if go {
                        let hit = Hit {
                            primitive: ids[h.lane],
                            t: h.t,
                            u: h.u,
                            v: h.v,
                        };
                        go = report(hit, &mut seen);
                    }
                });
                if !go {
                    return;
                }
            }
        }
    }
}
