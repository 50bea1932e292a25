//! A top-down binary BVH build by binned SAH (Wald 2007, "On fast construction of
//! SAH-based bounding volume hierarchies"): each node's references are split along the
//! axis and bin boundary of least surface-area cost, recursively, down to one reference
//! a leaf (the collapse to wide nodes decides which subtrees become leaves). The
//! references themselves are partitioned, so that every pass reads memory in order, and
//! one pass bins all three axes; large nodes are split on several threads.

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;

/// Bins per axis.
const BINS: usize = 32;
/// Nodes with fewer references are built on the thread that split their parent.
const PARALLEL_MIN: usize = 1 << 14;

/// A reference: its box and the value a leaf names (48 bytes; the centre is computed
/// where it is needed, which costs less than the memory to keep it).
#[derive(Clone, Copy)]
struct Item {
    bounds: Aabb,
    value: u32,
}

impl Item {
    #[inline(always)]
    fn centre(&self) -> Vec3A {
        (self.bounds.min + self.bounds.max) * 0.5
    }
}

/// A binary tree over `boxes`: leaves hold one reference each, named by its value in
/// `refs` (what the collapse in `build.rs` reads).
pub fn build(boxes: Vec<Aabb>, refs: Vec<u32>) -> Bvh2 {
    let mut items: Vec<Item> = boxes
        .iter()
        .zip(&refs)
        .map(|(b, &value)| Item { bounds: *b, value })
        .collect();
    drop((boxes, refs));
    let mut nodes = Vec::with_capacity(2 * items.len());
    nodes.push(Bvh2Node::default());
    if !items.is_empty() {
        let (bounds, centres) = extent(&items);
        subtree(&mut items, bounds, centres, &mut nodes, 0);
    }
    Bvh2 {
        nodes,
        uses_spatial_splits: true,
        ..Bvh2::default()
    }
}

/// Writes the subtree over `items` (bounds and centre bounds given) with its root at
/// `slot` (already in `nodes`), its other nodes appended.
fn subtree(
    items: &mut [Item],
    bounds: Aabb,
    centres: Aabb,
    nodes: &mut Vec<Bvh2Node>,
    slot: usize,
) {
    if let [one] = items {
        nodes[slot] = Bvh2Node {
            aabb: one.bounds,
            prim_count: 1,
            first_index: one.value,
            ..Bvh2Node::default()
        };
        return;
    }
    let mid = split(items, &centres);
    let (left, right) = items.split_at_mut(mid);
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
    let ((lb, lc), (rb, rc)) = (extent(left), extent(right));
    if left.len() + right.len() < PARALLEL_MIN {
        subtree(left, lb, lc, nodes, first);
        subtree(right, rb, rc, nodes, first + 1);
        return;
    }
    let alone = |part: &mut [Item], b: Aabb, c: Aabb| {
        let mut v = Vec::with_capacity(2 * part.len());
        v.push(Bvh2Node::default());
        subtree(part, b, c, &mut v, 0);
        v
    };
    let (l, r) = rayon::join(|| alone(left, lb, lc), || alone(right, rb, rc));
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

/// The bounds of the items' boxes and of their centres.
fn extent(items: &[Item]) -> (Aabb, Aabb) {
    let (mut b, mut c) = (Aabb::empty(), Aabb::empty());
    for it in items {
        b = b.union(&it.bounds);
        c.extend(it.centre());
    }
    (b, c)
}

/// The bins of all three axes, filled in one pass.
struct Bins {
    count: [[u32; BINS]; 3],
    bounds: [[Aabb; BINS]; 3],
}

/// Reorders `items` into two non-empty parts by the cheapest binned split; returns where
/// the second starts. Items whose centres coincide are halved by count.
fn split(items: &mut [Item], centres: &Aabb) -> usize {
    let extent = centres.max - centres.min;
    let scale = Vec3A::select(
        extent.cmpgt(Vec3A::ZERO),
        Vec3A::splat(BINS as f32) / extent,
        Vec3A::ZERO,
    );
    let mut bins = Bins {
        count: [[0; BINS]; 3],
        bounds: [[Aabb::empty(); BINS]; 3],
    };
    for it in items.iter() {
        let k = bin3(it.centre(), centres.min, scale);
        for (axis, &b) in k.iter().enumerate() {
            bins.count[axis][b] += 1;
            bins.bounds[axis][b] = bins.bounds[axis][b].union(&it.bounds);
        }
    }
    let mut best: Option<(f32, usize, usize)> = None; // cost, axis, bin boundary
    for axis in (0..3).filter(|&a| extent[a] > 0.0) {
        if let Some((cost, k)) = sweep(&bins.count[axis], &bins.bounds[axis])
            && best.is_none_or(|b| cost < b.0)
        {
            best = Some((cost, axis, k));
        }
    }
    let Some((_, axis, k)) = best else {
        return items.len() / 2;
    };
    let mut mid = 0;
    for j in 0..items.len() {
        if bin(items[j].centre()[axis], centres.min[axis], scale[axis]) < k {
            items.swap(mid, j);
            mid += 1;
        }
    }
    mid
}

/// The cheapest boundary of one axis' bins (cost, first bin of the right side), if any
/// leaves both sides non-empty.
fn sweep(count: &[u32; BINS], bounds: &[Aabb; BINS]) -> Option<(f32, usize)> {
    let mut right_area = [0f32; BINS];
    let mut right_count = [0u32; BINS];
    let (mut acc, mut n) = (Aabb::empty(), 0);
    for k in (1..BINS).rev() {
        acc = acc.union(&bounds[k]);
        n += count[k];
        right_area[k] = acc.half_area();
        right_count[k] = n;
    }
    let mut best: Option<(f32, usize)> = None;
    let (mut acc, mut n) = (Aabb::empty(), 0);
    for k in 1..BINS {
        acc = acc.union(&bounds[k - 1]);
        n += count[k - 1];
        if n == 0 || right_count[k] == 0 {
            continue;
        }
        let cost = acc.half_area() * n as f32 + right_area[k] * right_count[k] as f32;
        if best.is_none_or(|b| cost < b.0) {
            best = Some((cost, k));
        }
    }
    best
}

#[inline(always)]
fn bin(x: f32, lo: f32, scale: f32) -> usize {
    (((x - lo) * scale) as usize).min(BINS - 1)
}

#[inline(always)]
fn bin3(x: Vec3A, lo: Vec3A, scale: Vec3A) -> [usize; 3] {
    let b = (x - lo) * scale;
    [0, 1, 2].map(|a| (b[a] as usize).min(BINS - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_reference_in_one_leaf_and_boxes_nest() {
        // More than PARALLEL_MIN, so that subtrees are built apart and placed; a third
        // of them at z = 0, many with equal centres.
        let n = 2 * PARALLEL_MIN as u32;
        let boxes: Vec<Aabb> = (0..n)
            .map(|i| {
                let x = (i % 20) as f32;
                let y = ((i / 20) % 20) as f32;
                let z = (i / 400) as f32 * if i % 3 == 0 { 0.0 } else { 1.0 };
                Aabb::new(Vec3A::new(x, y, z), Vec3A::new(x + 0.5, y + 0.5, z + 0.5))
            })
            .collect();
        let refs: Vec<u32> = (0..n).map(|i| 7 * i).collect();
        let bvh = build(boxes.clone(), refs.clone());
        let mut seen = Vec::new();
        let mut todo = vec![0usize];
        while let Some(i) = todo.pop() {
            let n = bvh.nodes[i];
            if n.prim_count > 0 {
                assert_eq!(n.prim_count, 1);
                let r = n.first_index;
                let b = boxes[(r / 7) as usize];
                assert_eq!((n.aabb.min, n.aabb.max), (b.min, b.max));
                seen.push(r);
                continue;
            }
            for c in [n.first_index as usize, n.first_index as usize + 1] {
                let k = bvh.nodes[c].aabb;
                assert!(n.aabb.min.cmple(k.min).all() && n.aabb.max.cmpge(k.max).all());
                todo.push(c);
            }
        }
        seen.sort_unstable();
        assert_eq!(seen, refs);
    }
}
