//! Ordered depth-first traversal of the wide BVH (as Embree's single-ray kernels do): a
//! node's eight boxes in one test, the nearest child hit visited next and the others
//! stacked in slot order, unsorted, by one permutation and two stores with AVX2 (sorting
//! them, a branch per child, took 6–21 % longer on the rays benchmark's sets); a stack
//! entry keeps its entry distance, and is dropped when popped if a hit found since lies
//! nearer. Rays of a batch advance in turn, one node or leaf a step,
//! each prefetching what its next step reads: incoherent rays wait on memory, and their
//! waits then overlap (as sprig's traversal of the compressed BVH did before).

use super::node::{self, Child, EMPTY, RayBoxes};
use super::{Bvh, KIND_PRIMS, LEAF, leaf_parts, tri4};
use crate::accel::{Hit, Query, positive_zeros};
use glam::Vec3A;
use obvhs::ray::Ray;
use std::cell::RefCell;

#[derive(Clone, Copy, Default)]
#[repr(C)]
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
    /// A slot without a ray (never stepped).
    const IDLE: Lane = Lane {
        query: 0,
        boxes: RayBoxes {
            origin: [0.0; 3],
            inv: [0.0; 3],
            near: [0; 3],
            far: [0; 3],
        },
        origin: Vec3A::ZERO,
        dir: Vec3A::ZERO,
        tmax: 0.0,
        best: None,
        next: EMPTY,
        base: 0,
        sp: 0,
    };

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

    /// The last stacked child not beyond the best hit, as `next` (EMPTY when none).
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

    /// Tests node `child` and chooses `next`: for a closest hit the nearest child hit, for
    /// a shadow ray the last in slot order (any will do); the other children hit are
    /// stacked in slot order (prefetched if `PREFETCH`). None hit: the nearest stacked
    /// entry.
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
            return;
        }
        let next = match mode {
            Mode::Closest => nearest::<AVX2>(&near, mask),
            Mode::Any => 31 - mask.leading_zeros(),
        };
        let rest = mask & !(1 << next);
        push::<AVX2>(stack, self.sp, &n.child, &near, rest);
        if PREFETCH {
            let mut m = rest;
            while m != 0 {
                super::prefetch_child(bvh, n.child[m.trailing_zeros() as usize]);
                m &= m - 1;
            }
        }
        self.sp += rest.count_ones() as usize;
        self.next = n.child[next as usize];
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
    // WIDTH to spare: `push` in AVX2 writes a whole node's worth of entries.
    let depth = bvh.max_stack.max(1) + node::WIDTH;
    let need = depth * LANES.min(queries.len());
    STACKS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut stack) => {
            if stack.len() < need {
                stack.resize(need, Entry::default());
            }
            dispatch(bvh, queries, mode, &mut stack[..need], depth);
        }
        // Traced again from within a traversal on this thread (nothing does): a stack of
        // its own rather than a panic.
        Err(_) => dispatch(bvh, queries, mode, &mut vec![Entry::default(); need], depth),
    });
}

thread_local! {
    /// Each thread's traversal stacks, kept from call to call (a fresh one zeroed for
    /// each batch or single ray is work for nothing: entries are written before read).
    static STACKS: RefCell<Vec<Entry>> = const { RefCell::new(Vec::new()) };
}

/// [`run`] compiled for AVX2 where the processor has it.
fn dispatch(bvh: &Bvh, queries: &mut [Query], mode: Mode, stack: &mut [Entry], depth: usize) {
    #[cfg(target_arch = "x86_64")]
    if bvh.avx2 {
        // SAFETY: `avx2` is set only where the processor reports AVX2, FMA, POPCNT, BMI1,
        // BMI2 and LZCNT.
        return unsafe { trace_avx2(bvh, queries, mode, stack, depth) };
    }
    run::<false>(bvh, queries, mode, stack, depth)
}

#[cfg(target_arch = "x86_64")]
// popcnt, bmi1/2 and lzcnt come with every AVX2 processor (Haswell, Zen): without them
// the stack pointer's `count_ones` was a multiply-and-shift sequence.
#[target_feature(enable = "avx2,fma,popcnt,bmi1,bmi2,lzcnt")]
fn trace_avx2(bvh: &Bvh, queries: &mut [Query], mode: Mode, stack: &mut [Entry], depth: usize) {
    run::<true>(bvh, queries, mode, stack, depth)
}

/// Stacks the children in `mask` at `stack[at..]` with their entry distances, in slot
/// order (the last is popped first). The AVX2 form writes all eight entries without a
/// branch per child, the ones past the children in `mask` being scratch: every lane's
/// stack keeps [`node::WIDTH`] entries to spare.
#[inline(always)]
fn push<const AVX2: bool>(
    stack: &mut [Entry],
    at: usize,
    child: &[Child; node::WIDTH],
    near: &[f32; node::WIDTH],
    mut mask: u32,
) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: `AVX2` is true only in the traversal compiled for AVX2, which runs only
        // where the processor has it.
        return unsafe { push_avx2(stack, at, child, near, mask) };
    }
    let mut j = at;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        stack[j] = Entry {
            child: child[i],
            t: near[i],
        };
        j += 1;
    }
}

/// The slot of the nearest child in `mask` (not empty), the first of equals: the same
/// with AVX2 or without, so every processor takes the same path through a tree.
#[inline(always)]
fn nearest<const AVX2: bool>(near: &[f32; node::WIDTH], mask: u32) -> u32 {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: as in `push`.
        return unsafe { nearest_avx2(near, mask) };
    }
    let mut best = mask.trailing_zeros();
    let mut m = mask & (mask - 1);
    while m != 0 {
        let i = m.trailing_zeros();
        m &= m - 1;
        if near[i as usize] < near[best as usize] {
            best = i;
        }
    }
    best
}

/// The slots of each 8-bit mask's set bits in order, three bits each: what gathers a
/// node's children hit to the front of a vector.
#[cfg(target_arch = "x86_64")]
const COMPRESS: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut bit, mut k, mut packed) = (0, 0, 0u32);
        while bit < 8 {
            if mask & (1 << bit) != 0 {
                packed |= bit << (3 * k);
                k += 1;
            }
            bit += 1;
        }
        table[mask as usize] = packed;
        mask += 1;
    }
    table
};

/// [`push`] in AVX2: the children gathered to the front by a permutation from
/// [`COMPRESS`], paired with their distances, two stores.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn push_avx2(
    stack: &mut [Entry],
    at: usize,
    child: &[Child; node::WIDTH],
    near: &[f32; node::WIDTH],
    mask: u32,
) {
    use std::arch::x86_64::*;
    let out = &mut stack[at..at + node::WIDTH];
    let perm = _mm256_srlv_epi32(
        _mm256_set1_epi32(COMPRESS[(mask & 0xff) as usize] as i32),
        _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21),
    );
    // SAFETY: `child`, `near` and `out` hold eight 4-byte values each (`out`: four
    // 8-byte `Entry`s per store, `repr(C)` child then distance).
    unsafe {
        let kids = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(child.as_ptr().cast()), perm);
        let ts = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(near.as_ptr().cast()), perm);
        let lo = _mm256_unpacklo_epi32(kids, ts);
        let hi = _mm256_unpackhi_epi32(kids, ts);
        let p = out.as_mut_ptr() as *mut __m256i;
        _mm256_storeu_si256(p, _mm256_permute2x128_si256::<0x20>(lo, hi));
        _mm256_storeu_si256(p.add(1), _mm256_permute2x128_si256::<0x31>(lo, hi));
    }
}

/// [`nearest`] in AVX2: the least distance by three min steps, then its first slot.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn nearest_avx2(near: &[f32; node::WIDTH], mask: u32) -> u32 {
    use std::arch::x86_64::*;
    // SAFETY: `near` holds eight floats.
    let t = unsafe { _mm256_loadu_ps(near.as_ptr()) };
    let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    let hit = _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(mask as i32), bits), bits);
    let t = _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), t, _mm256_castsi256_ps(hit));
    let m = _mm256_min_ps(t, _mm256_permute2f128_ps::<1>(t, t));
    let m = _mm256_min_ps(m, _mm256_shuffle_ps::<0b01_00_11_10>(m, m));
    let m = _mm256_min_ps(m, _mm256_shuffle_ps::<0b10_11_00_01>(m, m));
    let at = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(t, m)) as u32 & mask;
    at.trailing_zeros()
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

/// Traces `queries` with `stack` (`depth` entries for each ray in flight).
#[inline(always)]
fn run<const AVX2: bool>(
    bvh: &Bvh,
    queries: &mut [Query],
    mode: Mode,
    stack: &mut [Entry],
    depth: usize,
) {
    if let [q] = queries {
        // One ray: nothing to interleave with.
        q.hit = None;
        if let Some(mut l) = Lane::new(bvh, 0, q, 0) {
            l.single::<AVX2>(bvh, stack, mode);
            q.hit = answer(bvh, l.best, mode);
        }
        return;
    }
    interleave::<AVX2>(bvh, queries, mode, stack, depth, LANES.min(queries.len()));
}

#[inline(always)]
fn interleave<const AVX2: bool>(
    bvh: &Bvh,
    queries: &mut [Query],
    mode: Mode,
    stack: &mut [Entry],
    depth: usize,
    lanes_n: usize,
) {
    let mut next = 0;
    // The rays in flight are `lanes[..live]`: a finished ray's slot takes the next query,
    // or, when none is left, the last ray in flight (rays are independent, so the order
    // they step in changes no answer).
    let mut lanes = [Lane::IDLE; LANES];
    let mut live = 0;
    for k in 0..lanes_n {
        if let Some(l) = start(bvh, queries, &mut next, k * depth) {
            lanes[live] = l;
            live += 1;
        }
    }
    while live > 0 {
        let mut k = 0;
        while k < live {
            let l = &mut lanes[k];
            if l.step::<AVX2, true>(bvh, stack, mode) {
                k += 1;
                continue;
            }
            queries[l.query].hit = answer(bvh, l.best, mode);
            // The finished ray's stack is free for the next.
            if let Some(n) = start(bvh, queries, &mut next, l.base) {
                *l = n;
                k += 1;
            } else {
                live -= 1;
                lanes[k] = lanes[live];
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
                    primitive: PRIM_REF | i as u32,
                    t,
                    u,
                    v,
                });
            }
        }
    } else {
        for (k, b) in bvh.tris[first..first + count].iter().enumerate() {
            if let Some(h) = b.intersect(o, d, 0.0, tmax) {
                if mode == Mode::Any {
                    // Only whether something was hit matters (`Query::blocked`).
                    return Some(Hit {
                        primitive: 0,
                        t: h.t,
                        u: 0.0,
                        v: 0.0,
                    });
                }
                tmax = h.t;
                // The block and lane stand for the primitive until the ray is done
                // (`primitive`): its id, kept apart, is then read once, where reading
                // it at every nearer hit waited on a cache miss each time. Fetched now.
                let block = first + k;
                if let Some(ids) = bvh.tri_ids.get(block) {
                    super::super::prefetch(ids);
                }
                best = Some(Hit {
                    primitive: (block * tri4::LANES + h.lane) as u32,
                    t: h.t,
                    u: h.u,
                    v: h.v,
                });
            }
        }
    }
    best
}

/// A ray's answer: its best hit with the primitive's id for the block and lane the
/// traversal kept in its place (a shadow ray's hit names no primitive).
#[inline(always)]
fn answer(bvh: &Bvh, best: Option<Hit>, mode: Mode) -> Option<Hit> {
    let mut h = best?;
    if mode == Mode::Closest {
        let r = h.primitive as usize;
        h.primitive = if h.primitive & PRIM_REF == 0 {
            bvh.tri_ids[r / tri4::LANES][r % tri4::LANES]
        } else {
            bvh.prim_ids[r & !(PRIM_REF as usize)]
        };
    }
    Some(h)
}

/// Marks a hit's `primitive` as an index into `prim_ids` (spheres, curves) during the
/// traversal; without it, a block and lane of `tri_ids`.
const PRIM_REF: u32 = 1 << 31;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every mask of eight slots, with distances that tie: the AVX2 forms stack the same
    /// entries and pick the same nearest slot as the plain ones, so a tree is walked the
    /// same way on every processor.
    #[test]
    fn avx2_and_plain_forms_choose_alike() {
        #[cfg(target_arch = "x86_64")]
        if !std::is_x86_feature_detected!("avx2") {
            return;
        }
        let child: [Child; node::WIDTH] = std::array::from_fn(|i| 100 + i as u32);
        for round in 0..4u32 {
            let near: [f32; node::WIDTH] =
                std::array::from_fn(|i| ((i as u32 * 7 + round * 3) % 5) as f32);
            for mask in 1..256u32 {
                let nearest_plain = nearest::<false>(&near, mask);
                assert_eq!(mask >> nearest_plain & 1, 1);
                let min = (0..8)
                    .filter(|i| mask >> i & 1 == 1)
                    .map(|i| near[i])
                    .fold(f32::INFINITY, f32::min);
                assert_eq!(near[nearest_plain as usize], min);
                let mut plain = [Entry::default(); 2 * node::WIDTH];
                push::<false>(&mut plain, 3, &child, &near, mask);
                let n = 3 + mask.count_ones() as usize;
                let slots: Vec<u32> = plain[3..n].iter().map(|e| e.child - 100).collect();
                let want: Vec<u32> = (0..8).filter(|i| mask >> i & 1 == 1).collect();
                assert_eq!(slots, want, "slot order");
                #[cfg(target_arch = "x86_64")]
                {
                    assert_eq!(nearest::<true>(&near, mask), nearest_plain, "{mask:b}");
                    let mut simd = [Entry::default(); 2 * node::WIDTH];
                    push::<true>(&mut simd, 3, &child, &near, mask);
                    for (a, b) in plain[3..n].iter().zip(&simd[3..n]) {
                        assert_eq!((a.child, a.t), (b.child, b.t), "{mask:b}");
                    }
                }
            }
        }
    }
}
