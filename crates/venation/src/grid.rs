//! A uniform grid over the final blade's bounding box. Written by hand rather than taken
//! from kiddo or rstar because the points move: marginal growth rescales every node and
//! source each step, so a tree would be rebuilt per step anyway, while the grid is cleared
//! and refilled in O(n) and takes the nodes of one growth iteration by a push each. Its
//! cells keep insertion order, so queries visit points in a fixed order and the pattern
//! does not depend on anything but the seed.

pub(crate) struct Grid {
    cell: f32,
    inv_cell: f32,
    x0: f32,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    /// Points per block of `BLOCK` × `BLOCK` cells: the nearest-point search skips
    /// empty blocks whole. Sources far from every vein (most of them, early in growth)
    /// would otherwise scan thousands of empty cells each, every iteration.
    blocks: Vec<u32>,
    bx: usize,
}

const BLOCK: usize = 8;

impl Grid {
    /// Covers x ∈ [x0, x0 + nx·cell], y ∈ [0, ny·cell].
    pub(crate) fn new(x0: f32, width: f32, height: f32, cell: f32) -> Self {
        let nx = ((width / cell).ceil() as usize).max(1);
        let ny = ((height / cell).ceil() as usize).max(1);
        Self {
            cell,
            inv_cell: 1.0 / cell,
            x0,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
            blocks: vec![0; nx.div_ceil(BLOCK) * ny.div_ceil(BLOCK)],
            bx: nx.div_ceil(BLOCK),
        }
    }

    pub(crate) fn cell(&self) -> f32 {
        self.cell
    }

    fn coords(&self, p: [f32; 2]) -> (usize, usize) {
        let cx = ((p[0] - self.x0) * self.inv_cell).max(0.0) as usize;
        let cy = (p[1] * self.inv_cell).max(0.0) as usize;
        (cx.min(self.nx - 1), cy.min(self.ny - 1))
    }

    pub(crate) fn insert(&mut self, p: [f32; 2], id: u32) {
        let (cx, cy) = self.coords(p);
        self.cells[cy * self.nx + cx].push(id);
        self.blocks[(cy / BLOCK) * self.bx + cx / BLOCK] += 1;
    }

    /// Calls `f` for every id in the cells that overlap the disk (p, r); the caller
    /// filters by the exact distance.
    pub(crate) fn for_each_near(&self, p: [f32; 2], r: f32, mut f: impl FnMut(u32)) {
        let lo = self.coords([p[0] - r, p[1] - r]);
        let hi = self.coords([p[0] + r, p[1] + r]);
        for cy in lo.1..=hi.1 {
            for cx in lo.0..=hi.0 {
                for &id in &self.cells[cy * self.nx + cx] {
                    f(id);
                }
            }
        }
    }

    /// The nearest point to `p`, as (id, squared distance), by rings of blocks around
    /// `p`'s block: once the best distance is within the ring's inner radius no
    /// farther ring can hold anything closer.
    pub(crate) fn nearest(&self, p: [f32; 2], pos: &[[f32; 2]]) -> Option<(u32, f32)> {
        let (cx, cy) = self.coords(p);
        let (bx, by) = ((cx / BLOCK) as isize, (cy / BLOCK) as isize);
        let (nbx, nby) = (self.bx as isize, (self.ny.div_ceil(BLOCK)) as isize);
        let block = BLOCK as f32 * self.cell;
        let mut best: Option<(u32, f32)> = None;
        for ring in 0..=nbx.max(nby) {
            if let Some((_, d2)) = best {
                let inner = (ring - 1).max(0) as f32 * block;
                if d2 <= inner * inner {
                    break;
                }
            }
            for y in (by - ring).max(0)..=(by + ring).min(nby - 1) {
                let edge_row = y == by - ring || y == by + ring;
                let step = if edge_row { 1 } else { 2 * ring.max(1) };
                let mut x = bx - ring;
                while x <= bx + ring {
                    if x >= 0
                        && x < nbx
                        && self.blocks[y as usize * self.bx + x as usize] > 0
                        && best.is_none_or(|(_, b)| {
                            let dx = gap(p[0], self.x0 + x as f32 * block, block);
                            let dy = gap(p[1], y as f32 * block, block);
                            dx * dx + dy * dy < b
                        })
                    {
                        self.nearest_in_block(x as usize, y as usize, p, pos, &mut best);
                    }
                    x += step;
                }
            }
        }
        best
    }

    fn nearest_in_block(
        &self,
        bx: usize,
        by: usize,
        p: [f32; 2],
        pos: &[[f32; 2]],
        best: &mut Option<(u32, f32)>,
    ) {
        // A cell's nearest possible point: skip cells that cannot beat the best.
        for cy in by * BLOCK..((by + 1) * BLOCK).min(self.ny) {
            let dy = gap(p[1], cy as f32 * self.cell, self.cell);
            for cx in bx * BLOCK..((bx + 1) * BLOCK).min(self.nx) {
                let cell = &self.cells[cy * self.nx + cx];
                if cell.is_empty() {
                    continue;
                }
                if let Some((_, b)) = *best {
                    let dx = gap(p[0], self.x0 + cx as f32 * self.cell, self.cell);
                    if dx * dx + dy * dy >= b {
                        continue;
                    }
                }
                for &id in cell {
                    let q = pos[id as usize];
                    let d2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
                    if best.is_none_or(|(_, b)| d2 < b) {
                        *best = Some((id, d2));
                    }
                }
            }
        }
    }
}

/// The distance from `p` to the interval [lo, lo + size] along one axis.
fn gap(p: f32, lo: f32, size: f32) -> f32 {
    (lo - p).max(p - lo - size).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block search finds what a scan of every point finds.
    #[test]
    fn nearest_is_the_nearest() {
        let mut rng = crate::rng::SplitMix64::new(5);
        let pos: Vec<[f32; 2]> = (0..500)
            .map(|_| [rng.next_f32() - 0.5, rng.next_f32() * 2.0])
            .collect();
        let mut g = Grid::new(-0.5, 1.0, 2.0, 0.01);
        for (i, &p) in pos.iter().enumerate() {
            g.insert(p, i as u32);
        }
        for _ in 0..200 {
            let q = [rng.next_f32() - 0.5, rng.next_f32() * 2.0];
            let d2 = |p: &[f32; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            let scan = pos.iter().map(d2).fold(f32::INFINITY, f32::min);
            let (i, found) = g.nearest(q, &pos).unwrap();
            assert_eq!(found, scan);
            assert_eq!(d2(&pos[i as usize]), scan);
        }
        assert!(
            Grid::new(-0.5, 1.0, 2.0, 0.01)
                .nearest([0.0, 0.0], &pos)
                .is_none()
        );
    }
}
