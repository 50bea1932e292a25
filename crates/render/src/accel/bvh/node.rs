//! The eight-wide node and its ray test: the children's boxes as floats, a plane of all
//! eight children in one vector register (as Embree's BVH8 nodes). A node takes 256
//! bytes, four cache lines. (Boxes quantized to bytes, as in Ylitie et al. 2017, took half
//! the memory but twice the instructions to decode: on coherent rays, from the camera or
//! towards the sun, the built-in BVH then took 1.5–2.8× Embree's time.)

use glam::Vec3A;

/// Children per node.
pub const WIDTH: usize = 8;

/// An empty child slot.
pub const EMPTY: u32 = u32::MAX;

/// A child reference: a node index, or (top bit set) a leaf.
pub type Child = u32;

#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Node {
    /// The children's box corners, per axis and slot (empty slots: +∞ and −∞).
    pub lo: [[f32; WIDTH]; 3],
    pub hi: [[f32; WIDTH]; 3],
    pub child: [Child; WIDTH],
}

/// A box as the builder sees it.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    pub min: Vec3A,
    pub max: Vec3A,
}

impl Node {
    /// A node over `children` (at most [`WIDTH`]): their references and boxes.
    pub fn new(children: &[(Child, Bounds)]) -> Node {
        debug_assert!(!children.is_empty() && children.len() <= WIDTH);
        let mut node = Node {
            lo: [[f32::INFINITY; WIDTH]; 3],
            hi: [[f32::NEG_INFINITY; WIDTH]; 3],
            child: [EMPTY; WIDTH],
        };
        for (i, (c, b)) in children.iter().enumerate() {
            node.child[i] = *c;
            for axis in 0..3 {
                node.lo[axis][i] = b.min[axis];
                node.hi[axis][i] = b.max[axis];
            }
        }
        node
    }
}

/// What a ray's node tests need, computed once per ray.
#[derive(Debug, Clone, Copy)]
pub struct RayBoxes {
    pub origin: [f32; 3],
    /// 1/d, with components too near zero made large but finite (no 0 · ∞).
    pub inv: [f32; 3],
    /// Where each axis's near and far planes lie in a [`Node`], in floats from its start:
    /// the lower planes where d ≥ 0, the upper ones where d < 0 (chosen once per ray
    /// rather than at every node).
    pub near: [usize; 3],
    pub far: [usize; 3],
}

/// Larger than any 1/d we use: coordinates up to `accel::LIMIT` keep every product finite.
const INV_LIMIT: f32 = 1e18;

impl RayBoxes {
    pub fn new(origin: Vec3A, dir: Vec3A) -> RayBoxes {
        // In vector registers (once per ray, which a shadow ray's few steps noticed).
        let i = Vec3A::ONE / dir;
        let limit = Vec3A::splat(INV_LIMIT);
        let inv = Vec3A::select(
            i.is_finite_mask(),
            i.clamp(-limit, limit),
            limit.copysign(dir),
        );
        let neg = inv.cmplt(Vec3A::ZERO).bitmask();
        let (lo, hi) = (|a: usize| a * WIDTH, |a: usize| (3 + a) * WIDTH);
        let back = |a: usize| neg & (1 << a) != 0;
        RayBoxes {
            origin: origin.into(),
            inv: inv.into(),
            near: [0, 1, 2].map(|a| if back(a) { hi(a) } else { lo(a) }),
            far: [0, 1, 2].map(|a| if back(a) { lo(a) } else { hi(a) }),
        }
    }
}

/// 1 + 4 ulp: slab distances are rounded a few times, so the far distance is pushed out by
/// a relative bound on that error (Ize 2013, "Robust BVH ray traversal").
const FAR_SCALE: f32 = 1.0 + 4.0 * f32::EPSILON;

/// The children the ray's segment [tmin, tmax] crosses (a bit per slot) and where it enters
/// each: with AVX2 instructions (`AVX2`: only in code compiled for them, on a processor
/// that has them) or on eight-lane arrays. Both compute the same (no fused multiply-add),
/// so every processor takes the same path through a tree.
#[inline(always)]
pub fn intersect<const AVX2: bool>(
    node: &Node,
    ray: &RayBoxes,
    tmin: f32,
    tmax: f32,
) -> (u32, [f32; WIDTH]) {
    #[cfg(target_arch = "x86_64")]
    if AVX2 {
        // SAFETY: `AVX2` is true only in the traversal compiled for AVX2, which runs only
        // where the processor reports it (`Bvh::avx2`).
        return unsafe { intersect_avx2(node, ray, tmin, tmax) };
    }
    intersect_lanes(node, ray, tmin, tmax)
}

/// The slab planes of one axis, near and far, as the ray's order meets them.
#[inline(always)]
fn planes<'a>(node: &'a Node, ray: &RayBoxes, axis: usize) -> (&'a [f32; WIDTH], &'a [f32; WIDTH]) {
    (plane(node, ray.near[axis]), plane(node, ray.far[axis]))
}

/// The plane `at` floats from the node's start (`RayBoxes::near`, `far`).
#[inline(always)]
fn plane(node: &Node, at: usize) -> &[f32; WIDTH] {
    debug_assert!(at.is_multiple_of(WIDTH) && at < 6 * WIDTH);
    // SAFETY: `at` is one of the offsets `RayBoxes::new` gives, a plane of `lo` or `hi`,
    // which lie one after the other at the node's start (`repr(C)`).
    unsafe {
        &*(node as *const Node as *const f32)
            .add(at)
            .cast::<[f32; WIDTH]>()
    }
}

#[inline(always)]
fn intersect_lanes(node: &Node, ray: &RayBoxes, tmin: f32, tmax: f32) -> (u32, [f32; WIDTH]) {
    let mut near = [tmin; WIDTH];
    let mut far = [tmax; WIDTH];
    for axis in 0..3 {
        let (o, inv) = (ray.origin[axis], ray.inv[axis]);
        let (pn, pf) = planes(node, ray, axis);
        for i in 0..WIDTH {
            let tn = (pn[i] - o) * inv;
            let tf = (pf[i] - o) * inv;
            near[i] = if tn > near[i] { tn } else { near[i] };
            far[i] = if tf < far[i] { tf } else { far[i] };
        }
    }
    let mut mask = 0u32;
    for i in 0..WIDTH {
        let hit = near[i] <= far[i] * FAR_SCALE;
        mask |= (hit as u32) << i;
    }
    (mask, near)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn intersect_avx2(node: &Node, ray: &RayBoxes, tmin: f32, tmax: f32) -> (u32, [f32; WIDTH]) {
    use std::arch::x86_64::*;
    // SAFETY: reads the eight floats of a plane.
    let load = |p: &[f32; WIDTH]| unsafe { _mm256_load_ps(p.as_ptr()) };
    let mut near = _mm256_set1_ps(tmin);
    let mut far = _mm256_set1_ps(tmax);
    for axis in 0..3 {
        let o = _mm256_set1_ps(ray.origin[axis]);
        let inv = _mm256_set1_ps(ray.inv[axis]);
        let (pn, pf) = planes(node, ray, axis);
        let tn = _mm256_mul_ps(_mm256_sub_ps(load(pn), o), inv);
        let tf = _mm256_mul_ps(_mm256_sub_ps(load(pf), o), inv);
        near = _mm256_max_ps(tn, near);
        far = _mm256_min_ps(tf, far);
    }
    let far = _mm256_mul_ps(far, _mm256_set1_ps(FAR_SCALE));
    let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
    let mut out = [0f32; WIDTH];
    // SAFETY: `out` holds eight floats.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), near) };
    // Empty slots' boxes run from +∞ to −∞: no ray meets them.
    (hit, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(min: [f32; 3], max: [f32; 3]) -> Bounds {
        Bounds {
            min: Vec3A::from(min),
            max: Vec3A::from(max),
        }
    }

    #[test]
    fn empty_slots_are_never_hit() {
        let n = Node::new(&[(0, b([0.0; 3], [1.0; 3]))]);
        assert_eq!(n.child[1], EMPTY);
        for d in [
            Vec3A::X,
            -Vec3A::X,
            Vec3A::new(1.0, -2.0, 0.5),
            Vec3A::new(0.0, 0.0, -1e-30),
        ] {
            let r = RayBoxes::new(Vec3A::splat(0.5), d);
            assert_eq!(intersect::<false>(&n, &r, 0.0, f32::INFINITY).0, 1, "{d}");
            #[cfg(target_arch = "x86_64")]
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor has AVX2.
                let simd = unsafe { intersect_avx2(&n, &r, 0.0, f32::INFINITY) };
                assert_eq!(simd, intersect_lanes(&n, &r, 0.0, f32::INFINITY));
            }
        }
    }

    #[test]
    fn rays_hit_the_children_they_cross() {
        let children = [
            (0, b([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])),
            (1, b([2.0, 0.0, 0.0], [3.0, 1.0, 1.0])),
            (2, b([0.0, 2.0, 0.0], [1.0, 3.0, 1.0])),
        ];
        let n = Node::new(&children);
        // Along +x at y = z = 0.5: children 0 and 1, entering at 1 and 3.
        let r = RayBoxes::new(Vec3A::new(-1.0, 0.5, 0.5), Vec3A::X);
        let (mask, near) = intersect::<false>(&n, &r, 0.0, f32::INFINITY);
        assert_eq!(mask, 0b011);
        assert!((near[0] - 1.0).abs() < 0.05 && (near[1] - 3.0).abs() < 0.05);
        // Along −x from the far side, with d.y = d.z = 0 exactly.
        let r = RayBoxes::new(Vec3A::new(5.0, 0.5, 0.5), -Vec3A::X);
        assert_eq!(intersect::<false>(&n, &r, 0.0, f32::INFINITY).0, 0b011);
        // A segment that ends before child 1.
        assert_eq!(intersect::<false>(&n, &r, 0.0, 1.5).0, 0);
        // Along +y: children 0 and 2.
        let r = RayBoxes::new(Vec3A::new(0.5, -1.0, 0.5), Vec3A::Y);
        assert_eq!(intersect::<false>(&n, &r, 0.0, f32::INFINITY).0, 0b101);
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            for t in [0.5, 2.5, 9.0] {
                // SAFETY: the processor has AVX2.
                let simd = unsafe { intersect_avx2(&n, &r, 0.0, t) };
                assert_eq!(simd, intersect_lanes(&n, &r, 0.0, t));
            }
        }
    }
}
