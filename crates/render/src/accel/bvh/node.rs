//! The eight-wide node with quantized child boxes, and its ray test. Each child box is
//! stored as 8-bit offsets on a per-node grid whose cell sizes are powers of two (as in
//! Ylitie et al. 2017 and Embree's compressed BVH8): a node takes 128 bytes, two cache
//! lines, where float boxes would take 224. The boxes are rounded outwards, so a ray that
//! hits a primitive always hits every box around it.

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
    /// The grid's origin (the lowest corner of the node's box).
    pub origin: [f32; 3],
    /// The grid's cell size on each axis, a power of two.
    pub scale: [f32; 3],
    /// The children's box corners in grid cells, per axis.
    pub lo: [[u8; WIDTH]; 3],
    pub hi: [[u8; WIDTH]; 3],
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
        let mut min = Vec3A::splat(f32::INFINITY);
        let mut max = Vec3A::splat(f32::NEG_INFINITY);
        for (_, b) in children {
            min = min.min(b.min);
            max = max.max(b.max);
        }
        let mut node = Node {
            origin: min.into(),
            scale: [1.0; 3],
            lo: [[u8::MAX; WIDTH]; 3],
            hi: [[0; WIDTH]; 3],
            child: [EMPTY; WIDTH],
        };
        for axis in 0..3 {
            node.scale[axis] = cell_size(max[axis] - min[axis]);
        }
        for (i, (c, b)) in children.iter().enumerate() {
            node.child[i] = *c;
            for axis in 0..3 {
                let (o, s) = (node.origin[axis], node.scale[axis]);
                node.lo[axis][i] = quantize_down(b.min[axis], o, s);
                node.hi[axis][i] = quantize_up(b.max[axis], o, s);
            }
        }
        node
    }
}

/// The smallest power of two with 255 cells covering `extent` (with a margin for the
/// rounding of origin + q · cell).
fn cell_size(extent: f32) -> f32 {
    let e = (extent.max(0.0) * (1.0 + 4.0 * f32::EPSILON)).max(f32::MIN_POSITIVE) / 255.0;
    let exp = e.log2().ceil().clamp(-126.0, 127.0);
    let mut s = 2f32.powi(exp as i32);
    while s * 255.0 < extent {
        s *= 2.0;
    }
    s
}

fn quantize_down(x: f32, origin: f32, cell: f32) -> u8 {
    let mut q = ((x - origin) / cell).floor().clamp(0.0, 255.0) as u8;
    while q > 0 && origin + q as f32 * cell > x {
        q -= 1;
    }
    q
}

fn quantize_up(x: f32, origin: f32, cell: f32) -> u8 {
    let mut q = ((x - origin) / cell).ceil().clamp(0.0, 255.0) as u8;
    while q < 255 && origin + q as f32 * cell < x {
        q += 1;
    }
    q
}

/// What a ray's node tests need, computed once per ray.
#[derive(Debug, Clone, Copy)]
pub struct RayBoxes {
    pub origin: [f32; 3],
    /// 1/d, with components too near zero made large but finite (no 0 · ∞).
    pub inv: [f32; 3],
    /// Whether d < 0 on each axis: the near planes are then the boxes' upper ones.
    pub neg: [bool; 3],
}

/// Larger than any 1/d we use: coordinates up to `accel::LIMIT` keep every product finite.
const INV_LIMIT: f32 = 1e18;

impl RayBoxes {
    pub fn new(origin: Vec3A, dir: Vec3A) -> RayBoxes {
        let inv = dir.to_array().map(|d| {
            let i = 1.0 / d;
            if i.is_finite() {
                i.clamp(-INV_LIMIT, INV_LIMIT)
            } else if d.is_sign_negative() {
                -INV_LIMIT
            } else {
                INV_LIMIT
            }
        });
        RayBoxes {
            origin: origin.into(),
            inv,
            neg: inv.map(|i| i < 0.0),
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
fn planes<'a>(node: &'a Node, ray: &RayBoxes, axis: usize) -> (&'a [u8; WIDTH], &'a [u8; WIDTH]) {
    if ray.neg[axis] {
        (&node.hi[axis], &node.lo[axis])
    } else {
        (&node.lo[axis], &node.hi[axis])
    }
}

/// (cell size / d, (origin − o) / d) of an axis: t = q · a + b for a plane at cell q.
#[inline(always)]
fn slab(node: &Node, ray: &RayBoxes, axis: usize) -> (f32, f32) {
    (
        node.scale[axis] * ray.inv[axis],
        (node.origin[axis] - ray.origin[axis]) * ray.inv[axis],
    )
}

#[inline(always)]
fn intersect_lanes(node: &Node, ray: &RayBoxes, tmin: f32, tmax: f32) -> (u32, [f32; WIDTH]) {
    let mut near = [tmin; WIDTH];
    let mut far = [tmax; WIDTH];
    for axis in 0..3 {
        let (a, b) = slab(node, ray, axis);
        let (qn, qf) = planes(node, ray, axis);
        for i in 0..WIDTH {
            let tn = qn[i] as f32 * a + b;
            let tf = qf[i] as f32 * a + b;
            near[i] = if tn > near[i] { tn } else { near[i] };
            far[i] = if tf < far[i] { tf } else { far[i] };
        }
    }
    let mut mask = 0u32;
    for i in 0..WIDTH {
        let hit = near[i] <= far[i] * FAR_SCALE && node.child[i] != EMPTY;
        mask |= (hit as u32) << i;
    }
    (mask, near)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn intersect_avx2(node: &Node, ray: &RayBoxes, tmin: f32, tmax: f32) -> (u32, [f32; WIDTH]) {
    use std::arch::x86_64::*;
    let cells = |q: &[u8; WIDTH]| {
        // SAFETY: reads the eight bytes of `q`.
        let q8 = unsafe { _mm_loadl_epi64(q.as_ptr() as *const __m128i) };
        _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(q8))
    };
    let mut near = _mm256_set1_ps(tmin);
    let mut far = _mm256_set1_ps(tmax);
    for axis in 0..3 {
        let (a, b) = slab(node, ray, axis);
        let (a, b) = (_mm256_set1_ps(a), _mm256_set1_ps(b));
        let (qn, qf) = planes(node, ray, axis);
        let tn = _mm256_add_ps(_mm256_mul_ps(cells(qn), a), b);
        let tf = _mm256_add_ps(_mm256_mul_ps(cells(qf), a), b);
        near = _mm256_max_ps(tn, near);
        far = _mm256_min_ps(tf, far);
    }
    let far = _mm256_mul_ps(far, _mm256_set1_ps(FAR_SCALE));
    let hit = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32;
    // SAFETY: `child` is eight u32s.
    let child = unsafe { _mm256_loadu_si256(node.child.as_ptr() as *const __m256i) };
    let empty = _mm256_cmpeq_epi32(child, _mm256_set1_epi32(EMPTY as i32));
    let empty = _mm256_movemask_ps(_mm256_castsi256_ps(empty)) as u32;
    let mut out = [0f32; WIDTH];
    // SAFETY: `out` holds eight floats.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), near) };
    (hit & !empty, out)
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
    fn quantized_boxes_hold_the_boxes() {
        let boxes = [
            b([0.1, -3.0, 7.0], [0.2, 5.0, 7.0]),
            b([-1e-3, 1e4, -2.5], [1e-3, 1.00001e4, 2.5]),
            b([3.0, 3.0, 3.0], [3.0, 3.0, 3.0]),
        ];
        let children: Vec<(Child, Bounds)> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| (i as u32, *b))
            .collect();
        let n = Node::new(&children);
        for (i, bx) in boxes.iter().enumerate() {
            for axis in 0..3 {
                let lo = n.origin[axis] + n.lo[axis][i] as f32 * n.scale[axis];
                let hi = n.origin[axis] + n.hi[axis][i] as f32 * n.scale[axis];
                assert!(lo <= bx.min[axis] && hi >= bx.max[axis], "{i} {axis}");
            }
        }
        assert_eq!(n.child[3], EMPTY);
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
