//! Which binary nodes become eight-wide nodes, which become leaves and which are opened
//! into their parent's slots: the SAH-optimal choice by dynamic programming over the
//! binary tree (Ylitie, Karras and Laine 2017, "Efficient incoherent ray traversal on
//! GPUs through compressed wide BVHs"). For each binary node n and slot count i ≤ 8,
//! C(n, i) is the least cost of n's subtree as a forest of at most i roots:
//!
//! - C(n, 1) = min(leaf cost, A(n)·c_node + D(n, 8)), a leaf only where its primitives fit;
//! - C(n, i) = min(C(n, 1), D(n, i)) for i > 1, where D(n, i) = min over k of
//!   C(left, k) + C(right, i − k) (D grows no larger with i, so this is the
//!   recurrence's min over fewer roots too).
//!
//! The greedy collapse it replaced (open the largest inner child until eight, leaves
//! fixed by a binary SAH) left 100 k of the canopy's 129 k nodes holding only two to seven
//! leaves, an extra dependent memory read for each ray that reached them.

use super::node::WIDTH;

/// What the dynamic programme decided for each binary node.
pub struct Plan {
    /// Whether n, as one root, is a leaf (else an eight-wide node).
    leaf: Vec<bool>,
    /// pick[n][i − 1] for i > 1: 0 where n is best one root of i slots, else k, the slots
    /// its left child's forest takes (pick[n][0] is always 0: one slot, one root).
    pick: Vec<[u8; WIDTH]>,
    /// The k of D(n, 8): how n's slots are shared where n is made a node.
    split: Vec<u8>,
}

/// What the plan needs of one binary node.
pub struct Costs {
    /// Surface area (half).
    pub area: f32,
    /// Its subtree's cost as a leaf, ∞ where it cannot be one.
    pub leaf: f32,
    /// Its children, None for a binary leaf.
    pub children: Option<(usize, usize)>,
}

/// SAH cost of one eight-wide node's visit, relative to a leaf block's test. A node is
/// a dependent memory read the ray waits on, where a leaf's blocks are read together
/// (prefetched as one): 3 traced the canopy's one-at-a-time rays 3–11 % faster than 2,
/// which was 0–6 % faster than 1 (single runs), the batched sets the same; 4 and 5 were
/// no better.
pub const COST_NODE: f32 = 3.0;

impl Plan {
    /// Plans over `n` binary nodes, node 0 the root, visited in `order`: a post-order,
    /// each node right after its right child's subtree, which comes right after its left
    /// child's (so that the children's costs are the top two of a stack).
    pub fn new(n: usize, order: &[usize], costs: impl Fn(usize) -> Costs) -> Plan {
        let mut leaf = vec![true; n];
        let mut pick = vec![[0u8; WIDTH]; n];
        let mut split = vec![0u8; n];
        // C(·, 1..=8) of the subtrees done whose parents are not.
        let mut done: Vec<[f32; WIDTH]> = Vec::new();
        for &m in order {
            let c = costs(m);
            if c.children.is_none() {
                done.push([c.leaf; WIDTH]);
                continue;
            }
            // The order's invariant: m's children are the last two done.
            let (Some(right), Some(left)) = (done.pop(), done.pop()) else {
                debug_assert!(false, "not a post-order");
                return Plan { leaf, pick, split };
            };
            // D(m, i) and its best k, for i = 2..=8.
            let mut dist = [(f32::INFINITY, 0u8); WIDTH + 1];
            for (i, d) in dist.iter_mut().enumerate().skip(2) {
                for k in 1..i {
                    let v = left[k - 1] + right[i - k - 1];
                    if v < d.0 {
                        *d = (v, k as u8);
                    }
                }
            }
            let node = c.area * COST_NODE + dist[WIDTH].0;
            split[m] = dist[WIDTH].1;
            leaf[m] = c.leaf <= node;
            let one = c.leaf.min(node);
            let mut cost = [one; WIDTH];
            for i in 2..=WIDTH {
                let (d, k) = dist[i];
                if d < one {
                    (cost[i - 1], pick[m][i - 1]) = (d, k);
                }
            }
            done.push(cost);
        }
        Plan { leaf, pick, split }
    }

    /// Whether binary node `m`, as one root, is a leaf.
    pub fn is_leaf(&self, m: usize) -> bool {
        self.leaf[m]
    }

    /// The roots filling the slots of the wide node made of binary node `m` (not a leaf):
    /// its children's forests, eight slots shared as planned.
    pub fn slots(&self, m: usize, children: impl Fn(usize) -> (usize, usize)) -> Vec<usize> {
        let mut out = Vec::with_capacity(WIDTH);
        let mut todo = vec![(m, WIDTH, true)];
        while let Some((n, i, whole)) = todo.pop() {
            // `whole`: n's own node is being filled, so it is split whatever it is as a root.
            let k = if whole {
                self.split[n]
            } else {
                self.pick[n][i - 1]
            } as usize;
            if k == 0 {
                out.push(n);
                continue;
            }
            let (l, r) = children(n);
            // Right pushed first: the left's roots come first in slot order.
            todo.push((r, i - k, false));
            todo.push((l, k, false));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A binary tree: children (None for a leaf), area and leaf cost of each node, node 0
    /// the root.
    struct Tree {
        kids: Vec<Option<(usize, usize)>>,
        area: Vec<f32>,
        leaf: Vec<f32>,
    }

    /// A random tree of `leaves` binary leaves (a simple LCG from `seed`): some subtrees
    /// too large to be leaves (∞), areas shrinking towards the leaves.
    fn tree(leaves: usize, seed: u64) -> Tree {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut rand = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as f32 / (1u64 << 31) as f32
        };
        let mut t = Tree {
            kids: vec![None],
            area: vec![1.0],
            leaf: vec![0.0],
        };
        // Split a random leaf until there are `leaves`.
        let mut open = vec![0usize];
        while open.len() < leaves {
            let at = (rand() * open.len() as f32) as usize % open.len();
            let m = open.swap_remove(at);
            let (l, r) = (t.kids.len(), t.kids.len() + 1);
            t.kids[m] = Some((l, r));
            for _ in 0..2 {
                t.kids.push(None);
                t.area.push(t.area[m] * (0.3 + 0.6 * rand()));
                t.leaf.push(0.0);
            }
            open.extend([l, r]);
        }
        // Leaf costs: the area times its blocks (a block per binary leaf below), ∞ above
        // three blocks.
        fn blocks(t: &Tree, m: usize) -> usize {
            t.kids[m].map_or(1, |(l, r)| blocks(t, l) + blocks(t, r))
        }
        for m in 0..t.kids.len() {
            let b = blocks(&t, m);
            t.leaf[m] = if b <= 3 {
                t.area[m] * b as f32
            } else {
                f32::INFINITY
            };
        }
        t
    }

    fn post_order(t: &Tree, m: usize, out: &mut Vec<usize>) {
        if let Some((l, r)) = t.kids[m] {
            post_order(t, l, out);
            post_order(t, r, out);
        }
        out.push(m);
    }

    fn plan(t: &Tree) -> Plan {
        let mut order = Vec::new();
        post_order(t, 0, &mut order);
        Plan::new(t.kids.len(), &order, |m| Costs {
            area: t.area[m],
            leaf: t.leaf[m],
            children: t.kids[m],
        })
    }

    /// The cost of the trees the plan builds, checking each node's slots.
    fn planned_cost(t: &Tree, p: &Plan, m: usize) -> f32 {
        if p.is_leaf(m) {
            assert!(t.leaf[m].is_finite(), "node {m} cannot be a leaf");
            return t.leaf[m];
        }
        let slots = p.slots(m, |k| t.kids[k].expect("only inner nodes are opened"));
        assert!((2..=WIDTH).contains(&slots.len()), "{} slots", slots.len());
        t.area[m] * COST_NODE + slots.iter().map(|&k| planned_cost(t, p, k)).sum::<f32>()
    }

    /// Every way to fill slots below `m` (m a root, or opened into them): (slots, cost).
    fn options(t: &Tree, m: usize) -> Vec<(usize, f32)> {
        let mut out = vec![(1, best_root(t, m))];
        if let Some((l, r)) = t.kids[m] {
            for (a, ca) in options(t, l) {
                for (b, cb) in options(t, r) {
                    if a + b <= WIDTH {
                        out.push((a + b, ca + cb));
                    }
                }
            }
        }
        out
    }

    /// The least cost of `m` as one root, by trying every way to fill its node's slots.
    fn best_root(t: &Tree, m: usize) -> f32 {
        let Some((l, r)) = t.kids[m] else {
            return t.leaf[m];
        };
        let mut best = t.leaf[m];
        for (a, ca) in options(t, l) {
            for (b, cb) in options(t, r) {
                if a + b <= WIDTH {
                    best = best.min(t.area[m] * COST_NODE + ca + cb);
                }
            }
        }
        best
    }

    /// On random trees the plan's trees cost what trying every collapse finds least.
    #[test]
    fn the_plan_is_the_least_cost_collapse() {
        for seed in 0..300 {
            let leaves = 2 + seed as usize % 13;
            let t = tree(leaves, seed);
            let p = plan(&t);
            let planned = planned_cost(&t, &p, 0);
            let best = best_root(&t, 0);
            assert!(
                (planned - best).abs() <= 1e-5 * best,
                "seed {seed}: planned {planned}, least {best}"
            );
        }
    }

    /// Eight leaves under a root too large to be a leaf: one node holding all eight.
    #[test]
    fn a_balanced_tree_of_eight_leaves_is_one_full_node() {
        // Every inner node has half its parent's area; only the eight leaves fit a leaf.
        let area: Vec<f32> = (0..15usize)
            .map(|m| 0.5f32.powi((m + 1).ilog2() as i32))
            .collect();
        let t = Tree {
            kids: (0..15)
                .map(|m| (m < 7).then_some((2 * m + 1, 2 * m + 2)))
                .collect(),
            leaf: (0..15)
                .map(|m| if m >= 7 { area[m] } else { f32::INFINITY })
                .collect(),
            area,
        };
        let p = plan(&t);
        assert!(!p.is_leaf(0));
        assert_eq!(
            p.slots(0, |k| t.kids[k].unwrap()),
            (7..15).collect::<Vec<_>>()
        );
    }
}
