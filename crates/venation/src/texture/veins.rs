//! The veins as capsules in the blade's plane, a uniform grid over them, and what one
//! pixel sees of them: its antialiased coverage, the width of the vein covering it most,
//! and the height of the bump map's troughs there.
//!
//! Rasterization gathers per pixel (each pixel asks its cell which veins may reach it)
//! rather than scattering per vein: pixels are then independent, so rows can go to any
//! thread and the result does not depend on how many there are.

use super::lattice::Lattice;
use crate::Venation;

/// Depth of a vein's trough relative to the thickest vein's: (w / w_max)^this. Below 1 so
/// thin veins still leave visible troughs (a linear law would make the finest veinlets,
/// a few percent of the midrib's width, vanish from the bump map); not far below, because
/// a trough's walls slope by depth / radius ∝ w^(this − 1): at 0.5 the veinlets' walls
/// were four times as steep as the midrib's and caught the sun as white scratches.
pub(crate) const DEPTH_EXPONENT: f32 = 0.8;

/// One vein segment, with what a pixel's test needs precomputed.
#[derive(Clone, Copy, Debug)]
struct Segment {
    a: [f32; 2],
    /// b − a.
    d: [f32; 2],
    /// 1 / |b − a|², or 0 for a segment of zero length (a disc).
    inv_len2: f32,
    /// Unit normal, the direction across the vein (any unit vector for a disc).
    n: [f32; 2],
    /// The vein's width (pipe model; the width of the vein ending at the child node).
    w: f32,
    /// Trough radius, from the centre line.
    r: f32,
    /// Trough depth, in [0, 1].
    depth: f32,
    /// The square of `reach` for the grid's largest footprint: a pixel farther than
    /// this sees nothing of the segment, which most of a cell's list is, so they are
    /// rejected before any square root or division.
    reach2: f32,
}

/// What one pixel sees of the veins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sample {
    /// Box-filtered coverage in [0, 1], the largest over the veins.
    pub coverage: f32,
    /// Width of the vein giving that coverage (0 where none covers the pixel).
    pub width: f32,
    /// Bump height in [0, 1]: 1 far from veins, the lowest trough's floor on them.
    pub height: f32,
}

/// The pixel's extent in the blade plane, across (x) and along (y).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Footprint {
    pub sx: f32,
    pub sy: f32,
}

/// Veins binned by the cells their influence (coverage or trough) can reach.
#[derive(Debug)]
pub(crate) struct VeinGrid {
    segments: Vec<Segment>,
    origin: [f32; 2],
    inv_cell: f32,
    cols: usize,
    rows: usize,
    /// Cell c's segments are `items[start[c]..start[c + 1]]`, in segment order.
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Overlap of [d − f/2, d + f/2] with [−w/2, w/2], over f: the fraction of a pixel of
/// footprint f, centred at distance d from a vein's centre line, that the vein covers.
/// That is a box filter across the vein, exact for a straight edge and the direction
/// in which a vein's coverage changes fastest.
pub(crate) fn coverage(d: f32, f: f32, w: f32) -> f32 {
    let lo = (d - 0.5 * f).max(-0.5 * w);
    let hi = (d + 0.5 * f).min(0.5 * w);
    ((hi - lo) / f).clamp(0.0, 1.0)
}

/// The trough's profile over t² (t = distance / radius): (1 − t²)² inside, 0 at the
/// rim and beyond. Flat at the centre and at the rim, so a trough has a rounded floor
/// and meets the blade without a crease, as the shape-burst gradient softened by a blur
/// that Appendix A's bump map was made of; and a function of t², so no square root is
/// needed for it.
pub(crate) fn trough2(t2: f32) -> f32 {
    let u = (1.0 - t2).max(0.0);
    u * u
}

impl Segment {
    fn new(a: [f32; 2], b: [f32; 2], w: f32, trough_radius: f32, max_width: f32) -> Self {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let (inv_len2, n) = if len2 > 0.0 {
            let l = len2.sqrt();
            (1.0 / len2, [-d[1] / l, d[0] / l])
        } else {
            (0.0, [1.0, 0.0])
        };
        let depth = if max_width > 0.0 {
            (w / max_width).clamp(0.0, 1.0).powf(DEPTH_EXPONENT)
        } else {
            0.0
        };
        Self {
            a,
            d,
            inv_len2,
            n,
            w,
            r: trough_radius * w,
            depth,
            reach2: 0.0,
        }
    }

    /// The reach of the segment's influence for pixels of footprint at most `f`: its
    /// coverage's half width and its (widened, see `sample`) trough's radius.
    fn reach(&self, f: f32) -> f32 {
        (0.5 * (self.w + f)).max((self.r * self.r + f * f).sqrt())
    }

    /// Adds the segment's coverage and trough to `out`, for a pixel of footprint `fp` at
    /// offset `o` (squared length `d2`) from the segment's nearest point. Without
    /// branches: a pixel's few segments in reach are each as likely to cover it as not.
    fn apply(&self, d2: f32, o: [f32; 2], fp: Footprint, out: &mut Sample) {
        let d = d2.sqrt();
        // Beside the vein the offset's direction is the normal; on its centre line there
        // is none, and the segment's own stands in.
        let (ax, ay) = if d > 0.0 {
            (o[0].abs() / d, o[1].abs() / d)
        } else {
            (self.n[0].abs(), self.n[1].abs())
        };
        // A footprint of 0 (a row where the blade has no width) would divide by zero.
        let f = (ax * fp.sx + ay * fp.sy)
            .max(1e-6 * (fp.sx + fp.sy))
            .max(f32::MIN_POSITIVE);
        let c = coverage(d, f, self.w);
        let wider = c == out.coverage && self.w > out.width;
        if c > out.coverage || (c > 0.0 && wider) {
            out.coverage = c;
            out.width = self.w;
        }
        let inv = 1.0 / (self.r * self.r + f * f);
        let depth = self.depth * (self.r * self.r * inv).sqrt();
        out.height = out.height.min(1.0 - depth * trough2(d2 * inv));
    }

    /// The vector from the segment's nearest point to p.
    fn offset(&self, p: [f32; 2]) -> [f32; 2] {
        let (px, py) = (p[0] - self.a[0], p[1] - self.a[1]);
        let t = ((px * self.d[0] + py * self.d[1]) * self.inv_len2).clamp(0.0, 1.0);
        [px - t * self.d[0], py - t * self.d[1]]
    }
}

/// The segments of a pattern: every edge, tree and loop, with the width of its child
/// node, so veins taper toward their tips. Edges with an index past the nodes are the
/// caller's to reject (`rasterize` validates them).
fn segments(venation: &Venation, trough_radius: f32) -> (Vec<Segment>, f32) {
    let max_width = venation.nodes.iter().map(|n| n[2]).fold(0.0f32, f32::max);
    let segs = venation
        .edges
        .iter()
        .filter_map(|&(p, c)| {
            let (a, b) = (
                venation.nodes.get(p as usize)?,
                venation.nodes.get(c as usize)?,
            );
            Some(Segment::new(
                [a[0], a[1]],
                [b[0], b[1]],
                b[2],
                trough_radius,
                max_width,
            ))
        })
        .filter(|s| s.w > 0.0)
        .collect();
    (segs, max_width)
}

impl VeinGrid {
    /// Bins `segments` over the rectangle `lo`..`hi` of the blade plane (the region
    /// pixels will ask about), for pixels of footprint at most `max_footprint` across any
    /// direction, in cells of size `cell` (`None`: chosen by `cell_size`).
    fn new(
        mut segments: Vec<Segment>,
        lo: [f32; 2],
        hi: [f32; 2],
        max_footprint: f32,
        cell: Option<f32>,
    ) -> Self {
        let reach: Vec<f32> = segments.iter().map(|s| s.reach(max_footprint)).collect();
        for (s, &r) in segments.iter_mut().zip(&reach) {
            s.reach2 = r * r;
        }
        let (ex, ey) = ((hi[0] - lo[0]).max(1e-6), (hi[1] - lo[1]).max(1e-6));
        let cell = cell.unwrap_or_else(|| cell_size(&reach, ex * ey));
        let cols = ((ex / cell).ceil() as usize).max(1);
        let rows = ((ey / cell).ceil() as usize).max(1);
        let mut grid = Self {
            segments: Vec::new(),
            origin: lo,
            inv_cell: 1.0 / cell,
            cols,
            rows,
            start: vec![0; cols * rows + 1],
            items: Vec::new(),
        };
        let (segments, reach) = grid.spatial_order(segments, reach);
        grid.segments = segments;
        grid.bin(&reach);
        grid
    }

    /// Cells a segment's bounding box, grown by `reach`, overlaps: (columns, rows).
    fn cells_of(
        &self,
        s: &Segment,
        reach: f32,
    ) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let x0 = s.a[0].min(s.a[0] + s.d[0]) - reach;
        let x1 = s.a[0].max(s.a[0] + s.d[0]) + reach;
        let y0 = s.a[1].min(s.a[1] + s.d[1]) - reach;
        let y1 = s.a[1].max(s.a[1] + s.d[1]) + reach;
        let (c0, c1) = (self.col(x0), self.col(x1));
        let (r0, r1) = (self.row(y0), self.row(y1));
        (c0..c1 + 1, r0..r1 + 1)
    }

    /// The segments (and their reaches) sorted by the cell of their midpoint, row by row.
    /// A pattern's nodes come in order of growth, scattered over the blade; in this order
    /// the segments a cell lists lie together in memory, and reading them was, before,
    /// mostly waiting for cache misses. The order changes no output: coverage combines by
    /// max, height by min, and ties in coverage go to the wider vein.
    fn spatial_order(&self, segments: Vec<Segment>, reach: Vec<f32>) -> (Vec<Segment>, Vec<f32>) {
        let key = |s: &Segment| {
            let m = [s.a[0] + 0.5 * s.d[0], s.a[1] + 0.5 * s.d[1]];
            self.row(m[1]) * self.cols + self.col(m[0])
        };
        let mut order: Vec<(usize, u32)> = segments
            .iter()
            .enumerate()
            .map(|(i, s)| (key(s), i as u32))
            .collect();
        order.sort_unstable();
        order
            .iter()
            .map(|&(_, i)| (segments[i as usize], reach[i as usize]))
            .unzip()
    }

    /// Counting sort into compressed rows: one pass to count each cell's segments, one to
    /// place them, so each cell's list is in segment order whatever the pattern.
    fn bin(&mut self, reach: &[f32]) {
        let mut count = vec![0u32; self.cols * self.rows];
        for (s, &r) in self.segments.iter().zip(reach) {
            let (cs, rs) = self.cells_of(s, r);
            for row in rs {
                for c in cs.clone() {
                    count[row * self.cols + c] += 1;
                }
            }
        }
        let mut total = 0u32;
        for (i, &c) in count.iter().enumerate() {
            self.start[i] = total;
            total += c;
        }
        self.start[count.len()] = total;
        self.items = vec![0; total as usize];
        let mut next: Vec<u32> = self.start[..count.len()].to_vec();
        for (k, (s, &r)) in self.segments.iter().zip(reach).enumerate() {
            let (cs, rs) = self.cells_of(s, r);
            for row in rs {
                for c in cs.clone() {
                    let slot = &mut next[row * self.cols + c];
                    self.items[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
    }

    // Truncation is ⌊⌋ once clamped at 0, and `f32::floor` is a libm call without
    // SSE4.1; NaN casts to 0.
    fn col(&self, x: f32) -> usize {
        (((x - self.origin[0]) * self.inv_cell).max(0.0) as usize).min(self.cols - 1)
    }

    fn row(&self, y: f32) -> usize {
        (((y - self.origin[1]) * self.inv_cell).max(0.0) as usize).min(self.rows - 1)
    }

    /// What the pixel centred at blade point `p` with footprint `fp` sees of the veins.
    ///
    /// Coverage: the box filter of `coverage` with the pixel's footprint across the vein,
    /// f = |n_x|·sx + |n_y|·sy, n the unit vector from the vein's nearest point to p (the
    /// vein's normal beside it, radial around its round ends). Veins combine by max.
    ///
    /// Height: a vein of width w digs a trough of radius R = trough_radius·w and depth
    /// (w / w_max)^`DEPTH_EXPONENT` with the `trough2` profile; veins combine by min. A
    /// trough narrower than a pixel would alias, so its radius is widened to √(R² + f²)
    /// and its depth scaled by R / √(R² + f²), which keeps its volume about the same.
    pub(crate) fn sample(&self, p: [f32; 2], fp: Footprint) -> Sample {
        let cell = self.row(p[1]) * self.cols + self.col(p[0]);
        let list = &self.items[self.start[cell] as usize..self.start[cell + 1] as usize];
        let mut out = Sample {
            coverage: 0.0,
            width: 0.0,
            height: 1.0,
        };
        // Two passes per chunk of the list: the cheap distance test first, keeping the
        // segments in reach without a branch, then the full test on those only. About
        // half a cell's segments are out of reach, and branching on that, unpredictably,
        // cost more than the tests.
        let mut near = [(0u32, 0.0f32, [0.0f32; 2]); 32];
        for chunk in list.chunks(near.len()) {
            let mut n = 0;
            for &k in chunk {
                let s = &self.segments[k as usize];
                let o = s.offset(p);
                let d2 = o[0] * o[0] + o[1] * o[1];
                near[n] = (k, d2, o);
                n += usize::from(d2 < s.reach2);
            }
            for &(k, d2, o) in &near[..n] {
                self.segments[k as usize].apply(d2, o, fp, &mut out);
            }
        }
        out
    }
}

/// Troughs at least this many lattice spacings in radius are sampled on a lattice
/// rather than at every pixel (see `Veins`); the profile sampled 8 times along its
/// radius interpolates to within about 2 % of its depth.
const LATTICE_TROUGH: f32 = 8.0;

/// All the veins of a pattern, for sampling at pixels.
///
/// A thick vein's trough is wide (the midrib's three widths on each side cover a fifth
/// of the blade) and every pixel in it sees the dozens of segments along the vein that
/// reach it; those were most of a texture set's time. Such troughs are smooth over many
/// pixels, so they are evaluated on a lattice of about two pixels' spacing and
/// interpolated. Thin veins' troughs and every vein's coverage stay exact per pixel.
#[derive(Debug)]
pub(crate) struct Veins {
    fine: VeinGrid,
    /// The wide troughs' heights on a lattice; `None` without wide troughs.
    wide: Option<Lattice<1>>,
    /// The thickest vein's width; 0 without veins.
    pub max_width: f32,
}

impl Veins {
    /// The veins of `venation` for pixels over `lo`..`hi` of footprint at most
    /// `max_footprint` (sx + sy at the widest row).
    pub(crate) fn new(
        venation: &Venation,
        trough_radius: f32,
        lo: [f32; 2],
        hi: [f32; 2],
        max_footprint: f32,
    ) -> Self {
        let (segs, max_width) = segments(venation, trough_radius);
        let h = max_footprint;
        let is_wide = |s: &Segment| s.r >= LATTICE_TROUGH * h;
        let wide: Vec<Segment> = segs.iter().copied().filter(is_wide).collect();
        let mut fine = segs;
        for s in fine.iter_mut().filter(|s| is_wide(s)) {
            // Coverage only: the lattice has its trough.
            s.r = 0.0;
            s.depth = 0.0;
        }
        let wide = (!wide.is_empty()).then(|| {
            let grid = VeinGrid::new(wide, lo, hi, 2.0 * h, None);
            let fp = Footprint { sx: h, sy: h };
            Lattice::new(lo, hi, h, |x, y| [grid.sample([x, y], fp).height])
        });
        Self {
            fine: VeinGrid::new(fine, lo, hi, max_footprint, None),
            wide,
            max_width,
        }
    }

    /// What the pixel centred at blade point `p` with footprint `fp` sees of the veins
    /// (see `VeinGrid::sample`).
    pub(crate) fn sample(&self, p: [f32; 2], fp: Footprint) -> Sample {
        let mut s = self.fine.sample(p, fp);
        if let Some(wide) = &self.wide {
            s.height = s.height.min(wide.at(p[0], p[1])[0]);
        }
        s
    }
}

/// A cell about the size of the typical (median) segment's reach, so a pixel's list
/// holds the few veins near it, but no finer than a few cells per segment on average,
/// which would spend memory on empty cells (bounded at 2^24 cells).
fn cell_size(reach: &[f32], area: f32) -> f32 {
    let mut r: Vec<f32> = reach.to_vec();
    let median = if r.is_empty() {
        0.0
    } else {
        let m = r.len() / 2;
        *r.select_nth_unstable_by(m, f32::total_cmp).1
    };
    let by_count = (area / (4.0 * reach.len().max(1) as f32)).sqrt();
    let floor = (area / (1u32 << 24) as f32).sqrt();
    median.max(by_count).max(floor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_is_a_box_filter() {
        // A pixel wholly inside, wholly outside, and half over the edge.
        assert_eq!(coverage(0.0, 0.1, 1.0), 1.0);
        assert_eq!(coverage(2.0, 0.1, 1.0), 0.0);
        assert!((coverage(0.5, 0.1, 1.0) - 0.5).abs() < 1e-6);
        // A vein thinner than the pixel covers its share of it.
        assert!((coverage(0.0, 1.0, 0.25) - 0.25).abs() < 1e-6);
    }

    /// The grid finds every vein that matters: its samples equal those of one cell
    /// holding every segment, on a grown pattern, at pixels across the blade.
    #[test]
    fn the_grid_misses_no_vein() {
        let blade = crate::Blade::from_fn(1.0, 33, |v| {
            0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
        })
        .unwrap();
        let p = crate::VenationParams {
            pattern: crate::Pattern::Closed,
            ..Default::default()
        };
        let v = crate::grow(&blade, &p).unwrap();
        let (lo, hi) = ([-0.3, 0.0], [0.3, 1.0]);
        let (segs, _) = segments(&v, 3.0);
        let fine = VeinGrid::new(segs.clone(), lo, hi, 0.004, None);
        let one = VeinGrid::new(segs, lo, hi, 0.004, Some(2.0));
        assert!(fine.cols * fine.rows > 100, "{}×{}", fine.cols, fine.rows);
        let fp = Footprint {
            sx: 0.0015,
            sy: 0.0025,
        };
        for j in 0..200 {
            for i in 0..60 {
                let q = [-0.3 + (i as f32 + 0.5) * 0.01, (j as f32 + 0.5) * 0.005];
                assert_eq!(fine.sample(q, fp), one.sample(q, fp), "at {q:?}");
            }
        }
    }

    #[test]
    fn trough_is_smooth_and_bounded() {
        assert_eq!(trough2(0.0), 1.0);
        assert_eq!(trough2(1.0), 0.0);
        assert_eq!(trough2(9.0), 0.0);
        // Monotone, with a flat floor and a flat rim.
        let mut last = 1.0;
        for i in 1..=100 {
            let t = i as f32 / 100.0;
            let v = trough2(t * t);
            assert!(v <= last && v >= 0.0);
            last = v;
        }
        assert!(1.0 - trough2(0.01 * 0.01) < 1e-3);
        assert!(trough2(0.99 * 0.99) < 1e-3);
    }
}
