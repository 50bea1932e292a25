//! A top-down binary BVH build by binned SAH (Wald 2007, "On fast construction of
//! SAH-based bounding volume hierarchies"): each node's references are split along the
//! axis and bin boundary of least surface-area cost, recursively, down to one reference
//! a leaf (the collapse to wide nodes decides which subtrees become leaves). Large nodes
//! are split on several threads.

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;

/// Bins per axis.
const BINS: usize = 32;
/// Nodes with fewer references are built on the thread that split their parent.
const PARALLEL_MIN: usize = 1 << 14;

/// A binary tree over `boxes`: leaves hold one reference each, named by its value in
/// `refs` (what the collapse in `build.rs` reads).
pub fn build(boxes: &[Aabb], refs: &[u32]) -> Bvh2 {
    let centres: Vec<Vec3A> = boxes.iter().map(|b| b.center()).collect();
    let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
    let input = Input {
        boxes,
        refs,
        centres: &centres,
    };
    let mut nodes = Vec::with_capacity(2 * boxes.len());
    nodes.push(Bvh2Node::default());
    subtree(&input, &mut order, &mut nodes, 0);
    Bvh2 {
        nodes,
        uses_spatial_splits: true,
        ..Bvh2::default()
    }
}

struct Input<'a> {
    boxes: &'a [Aabb],
    refs: &'a [u32],
    centres: &'a [Vec3A],
}

/// Writes the subtree over `order` with its root at `slot` (already in `nodes`), its
/// other nodes appended.
fn subtree(input: &Input, order: &mut [u32], nodes: &mut Vec<Bvh2Node>, slot: usize) {
    let (bounds, centres) = extent(input, order);
    if order.len() == 1 {
        nodes[slot] = Bvh2Node {
            aabb: bounds,
            prim_count: 1,
            first_index: input.refs[order[0] as usize],
            ..Bvh2Node::default()
        };
        return;
    }
    let mid = split(input, order, &centres);
    let (left, right) = order.split_at_mut(mid);
    // The children sit side by side: the left one at `first`, the right one after it.
    let first = nodes.len();
    nodes[slot] = Bvh2Node {
        aabb: bounds,
        prim_count: 0,
        first_index: first as u32,
        ..Bvh2Node::default()
    };
    nodes.push(Bvh2Node::default());
    nodes.push(Bvh2Node::default());
    if left.len() + right.len() < PARALLEL_MIN {
        subtree(input, left, nodes, first);
        subtree(input, right, nodes, first + 1);
        return;
    }
    let alone = |part: &mut [u32]| {
        let mut v = Vec::with_capacity(2 * part.len());
        v.push(Bvh2Node::default());
        subtree(input, part, &mut v, 0);
        v
    };
    let (l, r) = rayon::join(|| alone(left), || alone(right));
    place(l, first, nodes);
    place(r, first + 1, nodes);
}

/// Moves a subtree built alone into `nodes`: its root to `slot`, the rest appended (its
/// node k at offset + k, and its inner nodes' child indices moved the same).
fn place(sub: Vec<Bvh2Node>, slot: usize, nodes: &mut Vec<Bvh2Node>) {
    let offset = nodes.len() as u32 - 1;
    let fix = |mut n: Bvh2Node| {
        if n.prim_count == 0 {
            n.first_index += offset;
        }
        n
    };
    let mut it = sub.into_iter();
    if let Some(root) = it.next() {
        nodes[slot] = fix(root);
    }
    nodes.extend(it.map(fix));
}

/// The bounds of the references' boxes and of their centres.
fn extent(input: &Input, order: &[u32]) -> (Aabb, Aabb) {
    let (mut b, mut c) = (Aabb::empty(), Aabb::empty());
    for &i in order {
        b = b.union(&input.boxes[i as usize]);
        c.extend(input.centres[i as usize]);
    }
    (b, c)
}

/// Reorders `order` into two non-empty parts by the cheapest binned split; returns where
/// the second starts. References whose centres coincide are halved by count.
fn split(input: &Input, order: &mut [u32], centres: &Aabb) -> usize {
    let extent = centres.max - centres.min;
    let mut best: Option<(f32, usize, usize)> = None; // cost, axis, bin boundary
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let mut count = [0u32; BINS];
        let mut bins = [Aabb::empty(); BINS];
        for &i in order.iter() {
            let k = bin(input.centres[i as usize][axis], centres.min[axis], scale);
            count[k] += 1;
            bins[k] = bins[k].union(&input.boxes[i as usize]);
        }
        // Right-to-left areas and counts, then the left-to-right sweep.
        let mut right_area = [0f32; BINS];
        let mut right_count = [0u32; BINS];
        let (mut acc, mut n) = (Aabb::empty(), 0);
        for k in (1..BINS).rev() {
            acc = acc.union(&bins[k]);
            n += count[k];
            right_area[k] = acc.half_area();
            right_count[k] = n;
        }
        let (mut acc, mut n) = (Aabb::empty(), 0);
        for k in 1..BINS {
            acc = acc.union(&bins[k - 1]);
            n += count[k - 1];
            if n == 0 || right_count[k] == 0 {
                continue;
            }
            let cost = acc.half_area() * n as f32 + right_area[k] * right_count[k] as f32;
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, k));
            }
        }
    }
    let Some((_, axis, k)) = best else {
        return order.len() / 2;
    };
    let scale = BINS as f32 / extent[axis];
    let (lo, c) = (centres.min[axis], input.centres);
    let mut mid = 0;
    for j in 0..order.len() {
        if bin(c[order[j] as usize][axis], lo, scale) < k {
            order.swap(mid, j);
            mid += 1;
        }
    }
    mid
}

#[inline(always)]
fn bin(x: f32, lo: f32, scale: f32) -> usize {
    (((x - lo) * scale) as usize).min(BINS - 1)
}
