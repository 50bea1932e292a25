//! Building the wide BVH in three passes:
//! 1. **References with splits.** Long thin triangles (a leaf's strips, a needle) have
//!    boxes far larger than themselves; each such triangle is given several tighter boxes,
//!    each a piece of the triangle clipped to a slab (`obvhs::splits`, after Ernst and
//!    Greiner 2007, "Early split clipping"; what spatial splits achieve inside a build,
//!    decided before it). A triangle then lies in several leaves.
//! 2. **A binary BVH** over the references, top-down by binned SAH (`sah.rs`). (It
//!    replaced `obvhs`'s PLOC with reinsertion, whose trees took 7–13 % longer to trace
//!    on the canopy's sun rays (1–2 % on its camera rays); the canopy's build on one thread takes about
//!    2.0 s instead of 1.6 s, on two about the same.)
//! 3. **Collapse to eight-wide nodes**: bottom-up, the SAH-optimal plan of which binary
//!    nodes become wide nodes, leaves, or slots of their parents' nodes (`plan.rs`);
//!    top-down, the nodes and leaves as planned, a leaf's triangles packed four to a
//!    block.

use super::node::{Bounds, Child, Node};
use super::plan::{Costs, Plan};
use super::tri4::{Ids4, LANES, Tri4};
use super::{KIND_PRIMS, LEAF, MAX_INDEX, leaf_child};
use crate::accel::Prim;
use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::triangle::Triangle;
use obvhs::{Boundable, splits::split_aabbs_preset};

/// The most triangles in a leaf (in blocks of four: up to three blocks), and the most
/// other primitives. With the planned collapse (`plan.rs`) leaves of up to three blocks
/// traced the rays benchmark's one-ray-at-a-time sets 10–15 % faster than one-block
/// leaves, the other sets the same; up to eight blocks gained no more and slowed the
/// coherent sets 3–6 %.
const MAX_LEAF_TRIANGLES: u32 = 12;
const MAX_LEAF_PRIMS: u32 = 4;

/// What the build makes.
pub struct Built {
    pub nodes: Vec<Node>,
    pub tris: Vec<Tri4>,
    pub tri_ids: Vec<Ids4>,
    pub prims: Vec<Prim>,
    pub prim_ids: Vec<u32>,
    pub root: Child,
    /// Stack entries a traversal can need.
    pub max_stack: usize,
    /// Primitives left out for non-finite bounds.
    pub skipped: usize,
}

/// The binary tree with what the collapse needs of each node.
struct Binary {
    bvh: Bvh2,
    /// Which nodes become leaves, wide nodes, or slots of their parents'.
    plan: Plan,
}

/// Builds over `prims` (primitive id = index; triangles first).
pub fn build(prims: &[Prim]) -> Result<Built, String> {
    let (groups, skipped) = references(prims);
    let refs: Vec<u32> = groups.iter().flat_map(|g| g.1.iter().copied()).collect();
    if refs.is_empty() {
        return Ok(Built {
            nodes: Vec::new(),
            tris: Vec::new(),
            tri_ids: Vec::new(),
            prims: Vec::new(),
            prim_ids: Vec::new(),
            root: super::node::EMPTY,
            max_stack: 0,
            skipped,
        });
    }
    // Room for the most the tree can need, in huge pages (incoherent rays read nodes and
    // blocks at random, and would miss the TLB on nearly every read with 4 KiB pages);
    // pages never written are never backed.
    let (triangles, others) = refs_by_kind(prims, &refs);
    let mut out = Built {
        nodes: crate::accel::huge::vec(refs.len() + 1),
        tris: crate::accel::huge::vec(triangles),
        tri_ids: Vec::with_capacity(triangles),
        prims: Vec::with_capacity(others),
        prim_ids: Vec::with_capacity(others),
        root: 0,
        max_stack: 0,
        skipped,
    };
    let mut tops = Vec::new();
    for (boxes, refs) in groups {
        let binary = Binary::new(binary_tree(boxes, refs), prims);
        tops.push(collapse(&binary, prims, &mut out)?);
    }
    out.root = match tops[..] {
        [(c, _)] if c & LEAF == 0 => c,
        _ => {
            out.nodes.push(Node::new(&tops));
            (out.nodes.len() - 1) as Child
        }
    };
    out.max_stack = stack_bound(&out.nodes, out.root);
    Ok(out)
}

/// How many references are of triangles and how many of other primitives.
fn refs_by_kind(prims: &[Prim], refs: &[u32]) -> (usize, usize) {
    let triangles = refs
        .iter()
        .filter(|&&r| matches!(prims[r as usize], Prim::Triangle { .. }))
        .count();
    (triangles, refs.len() - triangles)
}

/// Reference boxes and the primitive each one is of, built into one tree.
type Group = (Vec<Aabb>, Vec<u32>);

/// The binary tree over a group's references (binned SAH, `sah.rs`).
fn binary_tree(boxes: Vec<Aabb>, refs: Vec<u32>) -> Bvh2 {
    super::sah::build(boxes, refs)
}

/// The references in one group, or two: those far larger than the scene their centres
/// span (a ground plane under a plant) apart, so that every ray towards the ground meets
/// its box at the root. (PLOC, the binary build before, ordered primitives by Morton
/// codes over the bounds of all boxes: a ground 100 times the plant's size left the plant
/// a hundredth of the grid on two axes, and its tree traced at a third of the speed.)
fn by_size(boxes: Vec<Aabb>, refs: Vec<u32>) -> Vec<Group> {
    let mut centres = Aabb::empty();
    for b in &boxes {
        centres.extend(b.center());
    }
    let limit = 0.5 * centres.diagonal().length();
    let large = |b: &Aabb| b.diagonal().length() > limit;
    if limit <= 0.0 || !boxes.iter().any(large) || boxes.iter().all(large) {
        return vec![(boxes, refs)];
    }
    let (mut small, mut big) = ((Vec::new(), Vec::new()), (Vec::new(), Vec::new()));
    for (b, r) in boxes.into_iter().zip(refs) {
        let group = if large(&b) { &mut big } else { &mut small };
        group.0.push(b);
        group.1.push(r);
    }
    vec![small, big]
}

/// Reference boxes and the primitive each one is of, in one group or two (see
/// [`by_size`]); the triangles of the first group split where that tightens them.
/// Primitives with non-finite bounds, or beyond `accel::LIMIT`, are left out (and counted).
fn references(prims: &[Prim]) -> (Vec<Group>, usize) {
    let mut boxes = Vec::new();
    let mut refs = Vec::new();
    let mut skipped = 0;
    for (i, p) in prims.iter().enumerate() {
        let b = p.aabb();
        if crate::accel::usable(&b) {
            boxes.push(b);
            refs.push(i as u32);
        } else {
            skipped += 1;
        }
    }
    let mut groups = by_size(boxes, refs);
    // The large primitives (a ground plane) stay whole: split like the rest, its two
    // triangles became thousands of references, a tree every ray towards the ground
    // descended (the canopy rendered 1.6× Embree's time with a ground, 1.4× without).
    if let Some(first) = groups.first_mut() {
        split_triangles(prims, first);
    }
    (groups, skipped)
}

/// Splits the references of long thin triangles (obvhs' early split clipping, the
/// pre-build counterpart of SBVH's spatial splits); other primitives' stay as they are.
fn split_triangles(prims: &[Prim], (boxes, refs): &mut Group) {
    let mut tri_boxes = Vec::new();
    let mut tri_refs = Vec::new();
    let mut other_boxes = Vec::new();
    let mut other_refs = Vec::new();
    // split_aabbs_preset indexes its triangles by the references' values.
    let mut triangles = Vec::new();
    for (b, &r) in boxes.iter().zip(refs.iter()) {
        if let Prim::Triangle { v0, e1, e2 } = prims[r as usize] {
            if triangles.len() <= r as usize {
                triangles.resize(r as usize + 1, Triangle::default());
            }
            triangles[r as usize] = Triangle {
                v0: v0.into(),
                v1: (v0 + e1).into(),
                v2: (v0 + e2).into(),
            };
            tri_boxes.push(*b);
            tri_refs.push(r);
        } else {
            other_boxes.push(*b);
            other_refs.push(r);
        }
    }
    if !tri_boxes.is_empty() {
        let (mut largest, mut sum) = (0f32, 0f64);
        for b in &tri_boxes {
            largest = largest.max(b.half_area());
            sum += b.half_area() as f64;
        }
        let average = (sum / tri_boxes.len() as f64) as f32;
        split_aabbs_preset(&mut tri_boxes, &mut tri_refs, &triangles, average, largest);
    }
    tri_boxes.extend(other_boxes);
    tri_refs.extend(other_refs);
    *boxes = tri_boxes;
    *refs = tri_refs;
}

impl Binary {
    /// The tree and its plan, from each node's reference count and kinds (bit 0:
    /// triangles below, bit 1: other primitives).
    fn new(bvh: Bvh2, prims: &[Prim]) -> Binary {
        let n = bvh.nodes.len();
        let order = post_order(&bvh);
        let mut count = vec![0u32; n];
        let mut kinds = vec![0u8; n];
        for &i in &order {
            let node = &bvh.nodes[i];
            if node.prim_count > 0 {
                count[i] = node.prim_count;
                kinds[i] = leaf_prims(node).fold(0, |k, p| k | kind(&prims[p as usize]));
            } else {
                let (l, r) = children(&bvh, i);
                count[i] = count[l] + count[r];
                kinds[i] = kinds[l] | kinds[r];
            }
        }
        let plan = Plan::new(n, &order, |i| {
            let node = &bvh.nodes[i];
            let area = node.aabb.half_area();
            let leaf = match kinds[i] {
                // A split triangle may be in a subtree twice, and in its leaf once.
                1 if count[i] <= 2 * MAX_LEAF_TRIANGLES => {
                    let unique = if node.prim_count > 0 {
                        count[i]
                    } else {
                        gather(&bvh, i).len() as u32
                    };
                    if unique <= MAX_LEAF_TRIANGLES {
                        area * unique.div_ceil(LANES as u32) as f32
                    } else {
                        f32::INFINITY
                    }
                }
                2 if count[i] <= MAX_LEAF_PRIMS => area * count[i] as f32,
                _ => f32::INFINITY,
            };
            Costs {
                area,
                leaf,
                children: (node.prim_count == 0).then(|| children(&bvh, i)),
            }
        });
        Binary { bvh, plan }
    }

    fn bounds(&self, i: usize) -> Bounds {
        let a = self.bvh.nodes[i].aabb;
        Bounds {
            min: a.min,
            max: a.max,
        }
    }
}

/// The primitives of a subtree, each once (a split triangle may be in it twice).
fn gather(bvh: &Bvh2, i: usize) -> Vec<u32> {
    let mut out = Vec::new();
    let mut todo = vec![i];
    while let Some(i) = todo.pop() {
        let node = &bvh.nodes[i];
        if node.prim_count > 0 {
            out.extend(leaf_prims(node));
        } else {
            let (l, r) = children(bvh, i);
            todo.extend([l, r]);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The primitives of a binary leaf. The binary tree's leaves hold one reference each and
/// name its value (our primitive id) directly, not its position in `primitive_indices`.
fn leaf_prims(node: &obvhs::bvh2::node::Bvh2Node) -> std::ops::Range<u32> {
    node.first_index..node.first_index + node.prim_count
}

fn kind(p: &Prim) -> u8 {
    if matches!(p, Prim::Triangle { .. }) {
        1
    } else {
        2
    }
}

fn children(bvh: &Bvh2, i: usize) -> (usize, usize) {
    let f = bvh.nodes[i].first_index as usize;
    (f, f + 1)
}

/// The binary nodes, each after its children.
fn post_order(bvh: &Bvh2) -> Vec<usize> {
    let mut order = Vec::with_capacity(bvh.nodes.len());
    let mut todo = vec![0usize];
    while let Some(i) = todo.pop() {
        order.push(i);
        if bvh.nodes[i].prim_count == 0 {
            let (l, r) = children(bvh, i);
            todo.extend([l, r]);
        }
    }
    order.reverse();
    order
}

/// Top-down: each wide node takes the roots among which the plan shares its eight slots;
/// the nodes are numbered in the order they are made, so every child comes after its
/// parent. Returns the top (a node, or a leaf for a tiny tree).
fn collapse(b: &Binary, prims: &[Prim], out: &mut Built) -> Result<(Child, Bounds), String> {
    if b.plan.is_leaf(0) {
        return Ok((leaf(b, 0, prims, out)?, b.bounds(0)));
    }
    let top = out.nodes.len() as Child;
    // (binary node, wide parent, slot)
    let mut todo = vec![(0usize, usize::MAX, 0usize)];
    while let Some((i, parent, slot)) = todo.pop() {
        let kids = b.plan.slots(i, |k| children(&b.bvh, k));
        let index = out.nodes.len();
        if index as u64 >= MAX_INDEX as u64 {
            return Err("the scene has too many primitives for the built-in BVH".into());
        }
        let mut entries = Vec::with_capacity(kids.len());
        for (s, &k) in kids.iter().enumerate() {
            let c = if b.plan.is_leaf(k) {
                leaf(b, k, prims, out)?
            } else {
                todo.push((k, index, s));
                0
            };
            entries.push((c, b.bounds(k)));
        }
        out.nodes.push(Node::new(&entries));
        if parent != usize::MAX {
            out.nodes[parent].child[slot] = index as Child;
        }
    }
    Ok((top, b.bounds(0)))
}

/// A leaf of a binary subtree: its triangles packed in blocks, or its other primitives.
/// The subtree holds one kind: `Binary::new` gives a subtree mixing both no finite cost as
/// a leaf, so the plan never makes it one, and the binary tree's own leaves hold one
/// reference each.
fn leaf(b: &Binary, i: usize, prims: &[Prim], out: &mut Built) -> Result<Child, String> {
    let ids = gather(&b.bvh, i);
    let first_kind = kind(&prims[ids[0] as usize]);
    debug_assert!(ids.iter().all(|&p| kind(&prims[p as usize]) == first_kind));
    if first_kind == 1 {
        let first = out.tris.len();
        for chunk in ids.chunks(LANES) {
            let tris: Vec<([Vec3A; 3], u32)> = chunk
                .iter()
                .map(|&p| match prims[p as usize] {
                    Prim::Triangle { v0, e1, e2 } => ([v0.into(), e1.into(), e2.into()], p),
                    // Unreachable: the leaf holds one kind (checked above).
                    _ => ([Vec3A::NAN; 3], u32::MAX),
                })
                .collect();
            let (block, ids) = Tri4::new(&tris);
            out.tris.push(block);
            out.tri_ids.push(ids);
        }
        leaf_child(first, out.tris.len() - first, 0)
    } else {
        let first = out.prims.len();
        for &p in &ids {
            out.prims.push(prims[p as usize]);
            out.prim_ids.push(p);
        }
        leaf_child(first, ids.len(), KIND_PRIMS)
    }
}

/// The deepest stack a traversal can need: along any path, each node leaves at most all
/// but one of its children on the stack.
fn stack_bound(nodes: &[Node], root: Child) -> usize {
    if root & LEAF != 0 || nodes.is_empty() {
        return 1;
    }
    let inner = |n: &Node| {
        n.child
            .into_iter()
            .filter(|&c| c != super::node::EMPTY && c & LEAF == 0)
    };
    // Post-order from the root: `need` of every child before its parent's.
    let mut need = vec![0usize; nodes.len()];
    let mut todo = vec![(root as usize, false)];
    while let Some((i, done)) = todo.pop() {
        let n = &nodes[i];
        if done {
            let kids = n.child.iter().filter(|&&c| c != super::node::EMPTY).count();
            let deepest = inner(n).map(|c| need[c as usize]).max().unwrap_or(0);
            need[i] = kids.saturating_sub(1) + deepest;
        } else {
            todo.push((i, true));
            todo.extend(inner(n).map(|c| (c as usize, false)));
        }
    }
    need[root as usize] + 1
}
