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
}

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
        }
    }

    pub(crate) fn clear(&mut self) {
        for c in &mut self.cells {
            c.clear();
        }
    }

    fn coords(&self, p: [f32; 2]) -> (usize, usize) {
        let cx = ((p[0] - self.x0) * self.inv_cell).max(0.0) as usize;
        let cy = (p[1] * self.inv_cell).max(0.0) as usize;
        (cx.min(self.nx - 1), cy.min(self.ny - 1))
    }

    pub(crate) fn insert(&mut self, p: [f32; 2], id: u32) {
        let (cx, cy) = self.coords(p);
        self.cells[cy * self.nx + cx].push(id);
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

    /// The nearest point to `p` for which `keep` holds, as (id, squared distance), by
    /// rings of cells around `p`'s cell: once the best distance is within the ring's
    /// inner radius no farther ring can hold anything closer.
    pub(crate) fn nearest(
        &self,
        p: [f32; 2],
        pos: &[[f32; 2]],
        keep: impl Fn(u32) -> bool,
    ) -> Option<(u32, f32)> {
        let (cx, cy) = self.coords(p);
        let (cx, cy) = (cx as isize, cy as isize);
        let mut best: Option<(u32, f32)> = None;
        let max_ring = self.nx.max(self.ny) as isize;
        for ring in 0..=max_ring {
            if let Some((_, d2)) = best {
                let inner = (ring - 1).max(0) as f32 * self.cell;
                if d2 <= inner * inner {
                    break;
                }
            }
            let y_lo = (cy - ring).max(0);
            let y_hi = (cy + ring).min(self.ny as isize - 1);
            for y in y_lo..=y_hi {
                let edge_row = y == cy - ring || y == cy + ring;
                let step = if edge_row { 1 } else { 2 * ring.max(1) };
                let mut x = cx - ring;
                while x <= cx + ring {
                    if x >= 0 && (x as usize) < self.nx {
                        for &id in &self.cells[y as usize * self.nx + x as usize] {
                            if !keep(id) {
                                continue;
                            }
                            let q = pos[id as usize];
                            let d2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
                            if best.is_none_or(|(_, b)| d2 < b) {
                                best = Some((id, d2));
                            }
                        }
                    }
                    x += step;
                }
            }
        }
        best
    }
}
