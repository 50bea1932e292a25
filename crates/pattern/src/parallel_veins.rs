//! Parallel veins (thesis §6.2.3, Algorithm 4, Fig. 6.6–6.12): parallelodromous venation
//! as a procedural texture, point-sampled on the fly so that any level of detail costs
//! the same and nothing is baked to an image.
//!
//! Texture space is split into *bands* (rows in v) and *vein regions* (columns in u,
//! Fig. 6.7). Band 0 holds `veins` regions of equal width; each branching adds a band in
//! which every region splits in two, so the vein count doubles at each branch point. The
//! branch points are jittered away from uniform spacing (the thesis sets them "at
//! non-uniform intervals") but are shared by all veins of a band, as Algorithm 4's single
//! band search implies.
//!
//! One vein runs through each region, inside its *shoulder*, the central
//! [`SHOULDER`] of the region. Its path is a uniform cubic B-spline whose control points
//! are jittered across the shoulder; the B-spline's convex hull keeps the vein inside it
//! (Fig. 6.8), which an interpolating spline would not.
//!
//! After a branch point a *transition region* lets the two children leave their parent's
//! position smoothly. The thesis offsets the shading point's u by
//! (2x³ − 3x² + 1)(l_child − l_parent) with x = (v − t_start)/(t_end − t_start) (it prints
//! the denominator reversed, which would run x from 0 to −1). Shifting u by an offset that
//! depends on v only is the same as shifting the vein by minus that offset, so sprig moves
//! the vein centres instead, which lets it filter (below). It reads l_child as the child's
//! path at this v and l_parent as the parent's centre at the branch point, so the centre
//! is a convex blend of the two: it starts exactly on the parent and ends exactly on its
//! own path, with no jump at either end, and never leaves the parent's region.
//!
//! The thesis's hit test returns 1 inside a vein's bounds; it mentions soft edges and
//! fading toward the tip as the weighted variant it used. sprig returns that weight, and,
//! since "supersampling of veins is often required to prevent aliasing", averages it over
//! the shading point's footprint analytically instead of asking for 20 rays per pixel.
//!
//! Fig. 6.10 calls the shader as `@Ms("parallel_veins", veinNumber, veinWidth, 1.6, 20, 0,
//! 0, "leafWidth.func")`. The thesis does not name the four bare values; sprig reads them
//! as `width_decay` = 1.6, `control_points` = 20, `branchings` = 0 and `fade` = 0 (the
//! daylily of Fig. 6.11 has unbranched veins that do not fade; the hyacinth of Fig. 6.12
//! branches and fades). The jitter is then a named parameter whose default,
//! [`DEFAULT_JITTER`], is not 0, so that the daylily's veins are "slightly wavy" as
//! described ([`VeinParams::fig_6_10`]).

use thiserror::Error;

/// The most veins at the base.
pub const MAX_VEINS: u32 = 10_000;
/// The most control points along a vein.
pub const MAX_CONTROL_POINTS: u32 = 10_000;
/// The most branchings.
pub const MAX_BRANCHINGS: u32 = 12;
/// The most veins after the last branching (`veins` × 2^`branchings`).
pub const MAX_FINAL_VEINS: u32 = 65_536;
/// The jitter when the shader call does not give one: enough for a visibly wavy vein
/// (Fig. 6.11), a small part of the shoulder.
pub const DEFAULT_JITTER: f32 = 0.3;
/// The shoulder's share of its vein region. Below 1, so that neighbouring veins never
/// touch however much they are jittered.
pub const SHOULDER: f32 = 0.7;
/// The transition region's share of its band, from the branch point. Half the band: the
/// children settle well before the next branching, since the parent of a transition must
/// itself have settled.
const TRANSITION: f32 = 0.5;
/// How far a branch point may move from uniform spacing, as a share of the spacing. Below
/// 0.5, so that the branch points keep their order and no band is empty.
const BRANCH_JITTER: f32 = 0.3;
/// The most control values kept in a table (256 KB); beyond, each is drawn when needed.
/// A daylily's 24 veins × 20 control points need 480, a hyacinth's 3 branchings 7 200.
const TABLE_LIMIT: u64 = 1 << 16;

/// Values before the bounds in [`ParallelVeins::packed`].
pub const PACKED_HEADER: usize = 12;
/// Values a band takes in [`ParallelVeins::packed`].
pub const PACKED_BAND: usize = 8;

/// The parameters of a vein pattern, as the shader call gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VeinParams {
    /// Veins at the base of the blade (v = 0).
    pub veins: u32,
    /// Vein width at the base, in object space, as the shader's `veinWidth` (and the
    /// outline's width, §6.2.1); [`ParallelVeins::weight`] divides it by the blade's
    /// width at the shading point. With no width function, pass a blade width of 1: the
    /// width is then in u units.
    pub width: f32,
    /// The width shrinks along the blade as `width · width_decay^(−v)`: veins at the tip
    /// are 1/`width_decay` as wide as at the base; 1 keeps it constant, below 1 widens.
    pub width_decay: f32,
    /// Control points of each vein path, at uniform intervals of v over the whole blade
    /// (not per band), so the waviness keeps its wavelength whatever the branching; a
    /// band uses the ones over its part of v. At least 4, one cubic segment.
    pub control_points: u32,
    /// Branchings: the vein count doubles at each.
    pub branchings: u32,
    /// Fading toward the tip: the weight is multiplied by 1 − `fade` · v², so 0 is none
    /// and 1 fades the veins out at the tip.
    pub fade: f32,
    /// How far the control points move across the shoulder, as a share of its half-width:
    /// 0 is a straight vein, 1 uses the whole shoulder.
    pub jitter: f32,
    /// The pattern's seed: the same seed gives the same pattern, on every machine and
    /// every version of sprig.
    pub seed: u64,
}

impl VeinParams {
    /// Fig. 6.10's daylily call: `veins` veins `width` wide, the thesis's bare values
    /// (width decay 1.6, 20 control points, no branching, no fading) and sprig's default
    /// jitter.
    pub fn fig_6_10(veins: u32, width: f32) -> Self {
        VeinParams {
            veins,
            width,
            width_decay: 1.6,
            control_points: 20,
            branchings: 0,
            fade: 0.0,
            jitter: DEFAULT_JITTER,
            seed: 0,
        }
    }
}

/// A parameter of `parallel_veins` outside what it takes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VeinError {
    #[error("`veins` of `parallel_veins` is {0}; it takes 1 to {MAX_VEINS}")]
    Veins(u32),
    #[error("`vein_width` of `parallel_veins` is {0}; it takes a finite number above 0")]
    Width(f32),
    #[error("`width_decay` of `parallel_veins` is {0}; it takes a finite number above 0")]
    WidthDecay(f32),
    #[error("`control_points` of `parallel_veins` is {0}; it takes 4 to {MAX_CONTROL_POINTS}")]
    ControlPoints(u32),
    #[error(
        "`branchings` of `parallel_veins` is {branchings}; with {veins} veins it takes 0 to \
         {max} (each doubles the veins, to at most {MAX_FINAL_VEINS}, and at most \
         {MAX_BRANCHINGS} branchings)"
    )]
    Branchings {
        branchings: u32,
        veins: u32,
        max: u32,
    },
    #[error("`fade` of `parallel_veins` is {0}; it takes 0 to 1")]
    Fade(f32),
    #[error("`jitter` of `parallel_veins` is {0}; it takes 0 to 1")]
    Jitter(f32),
}

/// A vein pattern, ready to be sampled. The control points come from a counter-based
/// generator keyed by the seed, so any one can be drawn alone: a small pattern keeps
/// them all in a table, a large one draws those a query needs, and memory never grows
/// with veins × control points (65 536 × 10 000 would be 2.6 GB). Queries allocate
/// nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelVeins {
    /// The v at which each band starts, then 1: `branchings + 2` values, strictly rising.
    bounds: Vec<f32>,
    bands: Vec<Band>,
    veins: u32,
    width: f32,
    /// ln(width_decay), so the width law is one `exp`.
    ln_decay: f32,
    control_points: u32,
    fade: f32,
    jitter: f32,
    /// The key of the control points' random stream, drawn from the seed.
    key: u64,
    /// Every control value, region after region, or none when there are more than
    /// [`TABLE_LIMIT`]: a cache of [`ParallelVeins::control`].
    table: Vec<f32>,
    /// Each region's path at the end of its band (the last band's excepted): where its
    /// children start.
    ends: Vec<f32>,
}

/// What a query needs of its band, worked out once.
#[derive(Debug, Clone, PartialEq)]
struct Band {
    /// Where the transition region starts and ends (the band starts with it). Band 0 has
    /// none: one from −1 to 0, over before the blade begins.
    start: f32,
    transition_end: f32,
    /// 1 / (transition_end − start).
    inv_transition: f32,
    regions: u32,
    region_width: f32,
    /// How far a path strays from its region's centre: jitter × shoulder half-width.
    amplitude: f32,
    /// The band's first region in the numbering of all bands' regions in a row.
    first_region: usize,
    /// The widest vein half-width in the band on a blade 1 wide.
    widest: f32,
}

/// One query's band and what depends on v alone there, shared by every vein.
struct At {
    index: usize,
    /// The B-spline segment and its basis weights at v.
    segment: usize,
    basis: [f32; 4],
    blend: f32,
    half: f32,
}

impl ParallelVeins {
    /// Checks the parameters and places the branch points.
    pub fn new(p: &VeinParams) -> Result<ParallelVeins, VeinError> {
        if p.veins == 0 || p.veins > MAX_VEINS {
            return Err(VeinError::Veins(p.veins));
        }
        if !(p.width > 0.0 && p.width.is_finite()) {
            return Err(VeinError::Width(p.width));
        }
        if !(p.width_decay > 0.0 && p.width_decay.is_finite()) {
            return Err(VeinError::WidthDecay(p.width_decay));
        }
        if !(4..=MAX_CONTROL_POINTS).contains(&p.control_points) {
            return Err(VeinError::ControlPoints(p.control_points));
        }
        let max = (0..=MAX_BRANCHINGS)
            .rev()
            .find(|&b| u64::from(p.veins) << b <= u64::from(MAX_FINAL_VEINS))
            .unwrap_or(0);
        if p.branchings > max {
            return Err(VeinError::Branchings {
                branchings: p.branchings,
                veins: p.veins,
                max,
            });
        }
        if !(0.0..=1.0).contains(&p.fade) {
            return Err(VeinError::Fade(p.fade));
        }
        if !(0.0..=1.0).contains(&p.jitter) {
            return Err(VeinError::Jitter(p.jitter));
        }

        let mut rng = SplitMix64(p.seed);
        let key = rng.next();
        let count = p.branchings as usize + 1;
        let spacing = 1.0 / count as f32;
        let mut bounds = Vec::with_capacity(count + 1);
        bounds.push(0.0);
        for b in 1..count {
            let jitter = BRANCH_JITTER * spacing * rng.signed();
            bounds.push(b as f32 * spacing + jitter);
        }
        bounds.push(1.0);
        let ln_decay = p.width_decay.ln();
        let bands = (0..count)
            .map(|b| {
                let (bottom, top) = (bounds[b], bounds[b + 1]);
                let (start, transition_end) = match b {
                    0 => (-1.0, 0.0),
                    _ => (bottom, bottom + TRANSITION * (top - bottom)),
                };
                let regions = p.veins << b;
                let region_width = 1.0 / regions as f32;
                let half = |v: f32| 0.5 * p.width * (-ln_decay * v).exp();
                Band {
                    start,
                    transition_end,
                    inv_transition: 1.0 / (transition_end - start),
                    regions,
                    region_width,
                    amplitude: p.jitter * 0.5 * SHOULDER * region_width,
                    first_region: p.veins as usize * ((1 << b) - 1),
                    widest: half(bottom).max(half(top)),
                }
            })
            .collect();
        let mut pv = ParallelVeins {
            bounds,
            bands,
            veins: p.veins,
            width: p.width,
            ln_decay,
            control_points: p.control_points,
            fade: p.fade,
            jitter: p.jitter,
            key,
            table: Vec::new(),
            ends: Vec::new(),
        };
        let regions = u64::from(p.veins) * ((2u64 << p.branchings) - 1);
        let values = regions * u64::from(p.control_points);
        if p.jitter > 0.0 && values <= TABLE_LIMIT {
            pv.table = (0..values).map(|i| pv.control(i)).collect();
        }
        pv.ends = (0..count - 1)
            .flat_map(|b| (0..p.veins << b).map(move |k| (b, k)))
            .map(|(b, k)| pv.path(b, k, pv.bounds[b + 1]))
            .collect();
        Ok(pv)
    }

    /// The vein weight at (u, v) on a blade `blade_width` wide there (object space, as
    /// [`crate::Outline::weight`]): 1 at a vein's centre, falling smoothly
    /// (1 − 3t² + 2t³ of the distance over the half-width) to 0 at its bounds, times the
    /// fading. `footprint` is the shading point's half-extent in u: the weight is averaged
    /// over [u − footprint, u + footprint], exactly, so veins thinner than a pixel average
    /// to their coverage instead of aliasing; 0 samples the point.
    ///
    /// Where veins overlap (children leaving their parent) the nearest one counts, so two
    /// coinciding children look like their parent, not like a vein twice as strong.
    #[inline]
    pub fn weight(&self, u: f32, v: f32, blade_width: f32, footprint: f32) -> f32 {
        // NaN widths (a degenerate triangle) and coordinates give no vein either.
        if !(blade_width > 0.0 && u.is_finite() && v.is_finite()) {
            return 0.0;
        }
        let v = v.clamp(0.0, 1.0);
        let index = self.band(v);
        let band = &self.bands[index];
        let inv_blade = 1.0 / blade_width;
        let widest = band.widest * inv_blade;
        let fp = if footprint.is_finite() {
            footprint.abs()
        } else {
            0.0
        };
        // Algorithm 4's shoulder test (line 8), for every vein that might reach the
        // interval: a vein's centre strays from its region's centre by the path's
        // amplitude, or in a transition by the blend toward its parent, half a region
        // away and jittered over a shoulder twice as wide. With the band's widest
        // half-width, so that most points, far from any vein, need not know the width.
        let blend = self.blend(band, v);
        let reach = band.amplitude + blend * (0.5 * band.region_width + band.amplitude);
        let extent = reach + widest + fp;
        let n = band.regions as f32;
        let x = u * n;
        if extent < 0.5 * band.region_width && x >= 0.0 && x < n {
            // The common case, settled veins narrower than their regions: only the vein
            // of u's own region can reach it.
            let k = x as u32;
            if (x - k as f32 - 0.5).abs() * band.region_width > extent {
                return 0.0;
            }
            if fp == 0.0 {
                let c = if blend == 0.0 {
                    self.path(index, k, v)
                } else {
                    self.centre(index, k, v)
                };
                return self.point((u - c).abs(), v, widest, inv_blade);
            }
        } else if blend > 0.0 && widest + fp < band.region_width && x >= 0.0 && x < n {
            // In a transition, a pair of children stays inside its parent's region (each
            // is a blend of its own path and the parent's start), so away from the
            // region's bounds only the pair of u's parent region can reach it.
            let pair = 0.5 * x;
            let m = pair as u32;
            let from_bounds = (pair - m as f32).min(1.0 - (pair - m as f32));
            if from_bounds * 2.0 * band.region_width > widest + fp {
                let parent = self.parent(index, 2 * m);
                let keep = 1.0 - blend;
                let first = (2 * m) as f32 + 0.5;
                let centre = |c: f32| keep * c * band.region_width + blend * parent;
                let r = keep * band.amplitude + widest + fp;
                if (u - centre(first)).abs() > r && (u - centre(first + 1.0)).abs() > r {
                    return 0.0;
                }
                if fp == 0.0 {
                    let (segment, basis) = self.basis(v);
                    let at = At {
                        index,
                        segment,
                        basis,
                        blend,
                        half: 0.0,
                    };
                    let d = |k: u32| (u - self.centre_at(&at, k)).abs();
                    return self.point(d(2 * m).min(d(2 * m + 1)), v, widest, inv_blade);
                }
            }
        }
        self.near(u, v, index, blend, extent, inv_blade, fp)
    }

    /// The point-sampled weight `d` from the nearest vein centre, given the band's widest
    /// half-width: the width law's `exp` only where that vein may reach.
    #[inline]
    fn point(&self, d: f32, v: f32, widest: f32, inv_blade: f32) -> f32 {
        let fade = 1.0 - self.fade * v * v;
        if !(d < widest && fade > 0.0) {
            return 0.0;
        }
        let half = 0.5 * self.width * inv_blade * (-self.ln_decay * v).exp();
        if half <= 0.0 {
            return 0.0;
        }
        profile(d / half) * fade
    }

    /// [`ParallelVeins::weight`] where the shortcuts do not apply (a footprint, veins
    /// wider than their regions, u near a parent region's bound in a transition): every
    /// vein that may reach [u − fp, u + fp]. Apart, so that the shortcuts, which answer
    /// most queries, stay compact.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn near(
        &self,
        u: f32,
        v: f32,
        index: usize,
        blend: f32,
        extent: f32,
        inv_blade: f32,
        fp: f32,
    ) -> f32 {
        let band = &self.bands[index];
        let widest = band.widest * inv_blade;
        let n = band.regions as f32;
        let x = u * n;
        let (lo, hi) = (x - extent * n - 0.5, x + extent * n - 0.5);
        if !(hi >= 0.0 && widest.is_finite()) {
            return 0.0;
        }
        // ⌈lo⌉ and ⌊hi⌋ by hand: `ceil` and `floor` are calls into libm on x86-64's
        // baseline (no SSE4.1).
        let first = if lo <= 0.0 {
            0
        } else {
            let t = lo as u32;
            t + u32::from((t as f32) < lo)
        };
        let last = (hi as u32).min(band.regions - 1);
        if first > last {
            return 0.0;
        }
        let fade = 1.0 - self.fade * v * v;
        let (segment, basis) = self.basis(v);
        let mut at = At {
            index,
            segment,
            basis,
            blend,
            half: 0.0,
        };
        if fp > 0.0 {
            at.half = 0.5 * self.width * inv_blade * (-self.ln_decay * v).exp();
            // Below a thousandth of the half-width the footprint is a point.
            if fp > 1e-3 * at.half && at.half > 0.0 && fade > 0.0 {
                return self.filtered(&at, first, last, u, fp) * fade;
            }
        }
        // A point sample: the nearest vein, and the width only if it may reach u.
        let mut nearest = f32::INFINITY;
        for k in first..=last {
            if blend > 0.0 {
                // The same test for this vein alone, its parent known.
                let mid = (k as f32 + 0.5) * band.region_width;
                let blended = mid + blend * (self.parent(index, k) - mid);
                if (u - blended).abs() > (1.0 - blend) * band.amplitude + widest {
                    continue;
                }
            }
            nearest = nearest.min((u - self.centre_at(&at, k)).abs());
        }
        self.point(nearest, v, widest, inv_blade)
    }

    /// The weight averaged over [u − fp, u + fp] of the veins `first` to `last`, those
    /// that may reach it. The weight is the nearest vein's profile (all veins at v are
    /// equally wide), so each vein is integrated over the part of the interval nearer to
    /// it than to its neighbours. Where a vein outside the range is nearest, the weight is
    /// 0 either way.
    #[inline(never)]
    fn filtered(&self, at: &At, first: u32, last: u32, u: f32, fp: f32) -> f32 {
        let (a, z) = (u - fp, u + fp);
        let half = at.half;
        let mut sum = 0.0;
        let mut below = f32::NEG_INFINITY;
        let mut c = self.centre_at(at, first);
        for k in first..=last {
            let (above, next) = if k < last {
                let next = self.centre_at(at, k + 1);
                (0.5 * (c + next), next)
            } else {
                (f32::INFINITY, c)
            };
            let (lo, hi) = (a.max(below), z.min(above));
            if hi > lo {
                sum += half * (integral((hi - c) / half) - integral((lo - c) / half));
            }
            below = above;
            c = next;
        }
        (sum / (z - a)).clamp(0.0, 1.0)
    }

    /// The pattern as one array of floats for a GPU shader to sample (the viewer's
    /// `pv_weight` in WGSL, which runs [`ParallelVeins::weight`]'s point-sampled
    /// formulas on it), or `None` where it would take more than `max_words` values.
    /// Layout ([`PACKED_HEADER`] values first): band count, control points, width,
    /// ln(width_decay), fade, jitter, then the offsets (from the start) of the bounds,
    /// the bands ([`PACKED_BAND`] values each: start, transition end, 1 / transition,
    /// regions, region width, amplitude, first region, widest), the ends and the
    /// control table (every control value, region after region; empty when the veins
    /// are straight). Counts and indices are whole numbers below 2^24, exact in f32.
    pub fn packed(&self, max_words: usize) -> Option<Vec<f32>> {
        let regions = self
            .bands
            .last()
            .map_or(0, |b| b.first_region + b.regions as usize);
        let table = if self.jitter > 0.0 {
            regions * self.control_points as usize
        } else {
            0
        };
        let bounds_at = PACKED_HEADER;
        let bands_at = bounds_at + self.bounds.len();
        let ends_at = bands_at + PACKED_BAND * self.bands.len();
        let table_at = ends_at + self.ends.len();
        let total = table_at + table;
        if total > max_words || regions >= 1 << 24 {
            return None;
        }
        let mut out = Vec::with_capacity(total);
        out.extend([
            self.bands.len() as f32,
            self.control_points as f32,
            self.width,
            self.ln_decay,
            self.fade,
            self.jitter,
            bounds_at as f32,
            bands_at as f32,
            ends_at as f32,
            table_at as f32,
            0.0,
            0.0,
        ]);
        out.extend(&self.bounds);
        for b in &self.bands {
            out.extend([
                b.start,
                b.transition_end,
                b.inv_transition,
                b.regions as f32,
                b.region_width,
                b.amplitude,
                b.first_region as f32,
                b.widest,
            ]);
        }
        out.extend(&self.ends);
        if table > 0 {
            if self.table.len() == table {
                out.extend(&self.table);
            } else {
                out.extend((0..table as u64).map(|i| self.control(i)));
            }
        }
        Some(out)
    }

    /// The vein centres at v, in u, from the first edge to the other.
    pub fn centres(&self, v: f32) -> Vec<f32> {
        let v = v.clamp(0.0, 1.0);
        let band = self.band(v);
        (0..self.bands[band].regions)
            .map(|k| self.centre(band, k, v))
            .collect()
    }

    /// The v of each branch point, from the base.
    pub fn branch_points(&self) -> &[f32] {
        &self.bounds[1..self.bounds.len() - 1]
    }

    /// Algorithm 4's first binary search: the band holding v (in [0, 1]). The second, for
    /// the region, is a division: the regions of a band are equally wide.
    fn band(&self, v: f32) -> usize {
        self.bounds[1..self.bounds.len() - 1].partition_point(|&b| b <= v)
    }

    /// How much of the parent's position a vein of `band` keeps at v (inside the band):
    /// 2x³ − 3x² + 1 through the transition, 1 at the branch point, 0 from its end on.
    fn blend(&self, band: &Band, v: f32) -> f32 {
        if v >= band.transition_end {
            return 0.0;
        }
        let x = ((v - band.start) * band.inv_transition).max(0.0);
        (2.0 * x - 3.0) * x * x + 1.0
    }

    /// The centre of vein `k` of `band` at v (inside the band), transition included.
    fn centre(&self, band: usize, k: u32, v: f32) -> f32 {
        let (segment, basis) = self.basis(v);
        let at = At {
            index: band,
            segment,
            basis,
            blend: self.blend(&self.bands[band], v),
            half: 0.0,
        };
        self.centre_at(&at, k)
    }

    /// [`ParallelVeins::centre`] with the band's values at v.
    #[inline]
    fn centre_at(&self, at: &At, k: u32) -> f32 {
        let l = self.spline(at.index, k, at.segment, at.basis);
        if at.blend == 0.0 {
            return l;
        }
        l + at.blend * (self.parent(at.index, k) - l)
    }

    /// Where the parent of vein `k` of `band` (not 0) ends: its children's start.
    fn parent(&self, band: usize, k: u32) -> f32 {
        self.ends[self.bands[band - 1].first_region + (k / 2) as usize]
    }

    /// The B-spline path of vein `k` of `band` at v in [0, 1], ignoring transitions: its
    /// region's centre, plus the amplitude times a convex combination of four control
    /// values in [−1, 1], so it never leaves `centre ± jitter · shoulder half-width`.
    fn path(&self, band: usize, k: u32, v: f32) -> f32 {
        let (segment, basis) = self.basis(v);
        self.spline(band, k, segment, basis)
    }

    /// The uniform cubic B-spline's segment at v and its four basis weights: the same for
    /// every vein, as the control points lie at the same v on all of them. The weights
    /// are positive and sum to 1 (the convex hull).
    fn basis(&self, v: f32) -> (usize, [f32; 4]) {
        let segments = self.control_points - 3;
        let s = v * segments as f32;
        let j = (s as u32).min(segments - 1);
        let t = s - j as f32;
        let (t2, t3) = (t * t, t * t * t);
        let u = 1.0 - t;
        let sixth = 1.0 / 6.0;
        let basis = [
            u * u * u * sixth,
            (3.0 * t3 - 6.0 * t2 + 4.0) * sixth,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * sixth,
            t3 * sixth,
        ];
        (j as usize, basis)
    }

    /// [`ParallelVeins::path`] with the segment and basis at v.
    #[inline(always)]
    fn spline(&self, band: usize, k: u32, segment: usize, basis: [f32; 4]) -> f32 {
        let b = &self.bands[band];
        let centre = (k as f32 + 0.5) * b.region_width;
        if self.jitter == 0.0 {
            return centre;
        }
        let index = (b.first_region + k as usize) * self.control_points as usize + segment;
        let p = match self.table.get(index..index + 4) {
            Some(p) => [p[0], p[1], p[2], p[3]],
            None => [0, 1, 2, 3].map(|i| self.control((index + i) as u64)),
        };
        let spline = basis[0] * p[0] + basis[1] * p[1] + basis[2] * p[2] + basis[3] * p[3];
        centre + b.amplitude * spline
    }

    /// Control value `index` in [−1, 1]: element `index` of the splitmix64 sequence keyed
    /// by the seed, so any one is drawn in a few instructions without storing the rest.
    fn control(&self, index: u64) -> f32 {
        let z = self
            .key
            .wrapping_add(index.wrapping_add(1).wrapping_mul(GOLDEN));
        to_signed(mix(z))
    }
}

/// The soft profile across a vein, t the distance over the half-width: 1 − smoothstep(t),
/// flat at the centre and at the bounds so that neither shows a crease.
fn profile(t: f32) -> f32 {
    if t >= 1.0 {
        0.0
    } else {
        1.0 - t * t * (3.0 - 2.0 * t)
    }
}

/// ∫₀ˢ profile(|x|) dx: odd, ½ beyond the bounds.
fn integral(s: f32) -> f32 {
    let a = s.abs().min(1.0);
    let i = a * (1.0 + a * a * (0.5 * a - 1.0));
    i.copysign(s)
}

// The generator is written here, not taken from a crate: a pattern is part of a model's
// look, and must not change when a dependency changes its algorithm or its seeding.
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// splitmix64's output function (Steele, Lea & Flood 2014).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The top 24 bits as a float in [−1, 1].
fn to_signed(x: u64) -> f32 {
    (x >> 40) as f32 * (2.0 / ((1u32 << 24) - 1) as f32) - 1.0
}

/// splitmix64 as a sequence, for the few values drawn at construction.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN);
        mix(self.0)
    }

    fn signed(&mut self) -> f32 {
        to_signed(self.next())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(veins: u32, width: f32, branchings: u32, jitter: f32) -> VeinParams {
        VeinParams {
            veins,
            width,
            width_decay: 1.0,
            control_points: 20,
            branchings,
            fade: 0.0,
            jitter,
            seed: 7,
        }
    }

    fn veins(p: VeinParams) -> ParallelVeins {
        ParallelVeins::new(&p).expect("valid parameters")
    }

    /// A v in the settled part of each band (after its transition).
    fn settled(pv: &ParallelVeins, band: usize) -> f32 {
        let (end, top) = (pv.bands[band].transition_end, pv.bounds[band + 1]);
        let start = if band == 0 { pv.bounds[0] } else { end };
        0.5 * (start + top)
    }

    #[test]
    fn the_vein_count_doubles_at_each_branching() {
        let pv = veins(params(5, 0.002, 3, 0.5));
        assert_eq!(pv.branch_points().len(), 3);
        for band in 0..4 {
            let v = settled(&pv, band);
            let expected = 5 << band;
            assert_eq!(pv.centres(v).len(), expected, "band {band}");
            // Count the veins as runs of weight above ½ along a line of constant v.
            let mut runs = 0;
            let mut inside = false;
            for i in 0..=40_000 {
                let w = pv.weight(i as f32 / 40_000.0, v, 1.0, 0.0);
                if w > 0.5 && !inside {
                    runs += 1;
                }
                inside = w > 0.5;
            }
            assert_eq!(runs, expected, "band {band} at v {v}");
        }
    }

    #[test]
    fn the_branch_points_are_not_uniform() {
        let pv = veins(params(3, 0.01, 4, 0.0));
        let b = pv.branch_points();
        assert!(b.windows(2).all(|w| w[0] < w[1]), "{b:?}");
        let spacing: Vec<f32> = b.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            spacing.iter().any(|s| (s - 0.2).abs() > 0.01),
            "{spacing:?}"
        );
        assert_eq!(pv.band(0.0), 0);
        assert_eq!(pv.band(1.0), 4);
        assert_eq!(pv.band(b[1]), 2);
        assert_eq!(pv.band(b[1] - 1e-4), 1);
    }

    #[test]
    fn every_vein_stays_in_its_shoulder() {
        for seed in 0..8 {
            let pv = veins(VeinParams {
                seed,
                ..params(3, 0.01, 3, 1.0)
            });
            for band in 0..4 {
                let n = 3u32 << band;
                let region = 1.0 / n as f32;
                let half = 0.5 * SHOULDER * region;
                for k in 0..n {
                    let mid = (k as f32 + 0.5) * region;
                    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                    for i in 0..=5_000 {
                        let v = i as f32 / 5_000.0;
                        let l = pv.path(band, k, v);
                        assert!((l - mid).abs() <= half * (1.0 + 1e-5), "seed {seed}");
                        (lo, hi) = (lo.min(l), hi.max(l));
                        // The vein itself: on its path once settled, and inside its
                        // parent's region while it leaves the parent.
                        if v >= pv.bounds[band] && v < pv.bounds[band + 1] {
                            let c = pv.centre(band, k, v);
                            if v >= pv.bands[band].transition_end {
                                assert_eq!(c, l);
                            } else {
                                let parent = (k / 2) as f32 * 2.0 * region;
                                assert!(c >= parent && c <= parent + 2.0 * region);
                            }
                        }
                    }
                    // Full jitter uses most of the shoulder: the bound is not idle.
                    assert!(hi - lo > 0.5 * half, "seed {seed} band {band} vein {k}");
                }
            }
        }
    }

    #[test]
    fn no_jump_at_branch_points_or_transition_ends() {
        let pv = veins(params(5, 0.002, 3, 0.5));
        let leaves = 5u32 << 3;
        // Follow each final vein down through its ancestors: a continuous line.
        let track = |leaf: u32, v: f32| {
            let band = pv.band(v);
            pv.centre(band, leaf >> (3 - band), v)
        };
        let dv = 2e-5;
        let steps = (1.0 / dv) as u32;
        let mut largest = 0.0f32;
        for leaf in 0..leaves {
            let mut last = track(leaf, 0.0);
            for i in 1..=steps {
                let c = track(leaf, i as f32 * dv);
                largest = largest.max((c - last).abs());
                last = c;
            }
        }
        // Without the transition a child would start on its own path: a jump of about a
        // quarter of its region, hundreds of times the largest step.
        let jumps: Vec<f32> = (1..4)
            .flat_map(|band| {
                let start = pv.bounds[band];
                (0..5u32 << band).map(move |k| (band, k, start))
            })
            .map(|(band, k, start)| {
                (pv.path(band, k, start) - pv.path(band - 1, k / 2, start)).abs()
            })
            .collect();
        let jump = jumps.iter().sum::<f32>() / jumps.len() as f32;
        assert!(largest < 2e-4, "largest step {largest}");
        assert!(jump > 50.0 * largest, "jump {jump}, largest step {largest}");
        // And at each end of each transition exactly.
        for band in 1..4 {
            let (start, end) = (pv.bounds[band], pv.bands[band].transition_end);
            for k in 0..5u32 << band {
                let parent = pv.centre(band - 1, k / 2, start - 1e-6);
                assert!((pv.centre(band, k, start) - parent).abs() < 1e-5);
                let settled = pv.path(band, k, end);
                assert!((pv.centre(band, k, end - 1e-6) - settled).abs() < 1e-5);
            }
        }
    }

    /// The distance from a centre at which the point weight falls to ½: a quarter of the
    /// vein's width with this profile.
    fn half_weight_distance(pv: &ParallelVeins, v: f32) -> f32 {
        let c = pv.centres(v)[1];
        let (mut lo, mut hi) = (0.0, 0.1);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if pv.weight(c + mid, v, 1.0, 0.0) > 0.5 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    #[test]
    fn widths_shrink_along_v_by_width_decay() {
        let pv = veins(VeinParams {
            width_decay: 1.6,
            ..params(4, 0.02, 0, 0.3)
        });
        let base = half_weight_distance(&pv, 0.0);
        assert!((base - 0.02 / 4.0).abs() < 1e-5, "{base}");
        let mut last = base;
        for i in 1..=10 {
            let v = i as f32 / 10.0;
            let d = half_weight_distance(&pv, v);
            assert!(d < last, "v {v}");
            assert!(
                (d / base - 1.6f32.powf(-v)).abs() < 1e-3,
                "v {v}: {}",
                d / base
            );
            last = d;
        }
        // A blade twice as wide halves the vein in texture space.
        let c = pv.centres(0.0)[0];
        assert!(pv.weight(c + 0.006, 0.0, 1.0, 0.0) > 0.0);
        assert_eq!(pv.weight(c + 0.006, 0.0, 2.0, 0.0), 0.0);
        // width_decay 1 keeps the width.
        let constant = veins(params(4, 0.02, 0, 0.3));
        let d = half_weight_distance(&constant, 1.0);
        assert!((d - base).abs() < 1e-5);
    }

    #[test]
    fn fading_falls_monotonically_toward_the_tip() {
        let pv = veins(VeinParams {
            fade: 0.8,
            ..params(6, 0.01, 2, 0.4)
        });
        let mut last = f32::INFINITY;
        for i in 0..=200 {
            let v = i as f32 / 200.0;
            let w = pv.weight(pv.centres(v)[3], v, 1.0, 0.0);
            assert!(w <= last, "v {v}");
            assert!((w - (1.0 - 0.8 * v * v)).abs() < 1e-5, "v {v}");
            last = w;
        }
        assert!((last - 0.2).abs() < 1e-5);
        let none = veins(params(6, 0.01, 2, 0.4));
        assert_eq!(none.weight(none.centres(1.0)[3], 1.0, 1.0, 0.0), 1.0);
    }

    #[test]
    fn the_weight_is_one_at_a_centre_and_zero_away_from_veins() {
        let pv = veins(params(8, 0.01, 2, 0.5));
        for i in 0..=100 {
            let v = i as f32 / 100.0;
            let centres = pv.centres(v);
            for &c in &centres {
                assert_eq!(pv.weight(c, v, 1.0, 0.0), 1.0, "v {v} c {c}");
            }
            // The region boundaries are farther from every vein than its jitter and
            // half-width once the veins have settled.
            let band = pv.band(v);
            if band == 0 || v >= pv.bands[band].transition_end {
                let n = centres.len();
                for k in 0..=n {
                    let u = k as f32 / n as f32;
                    assert_eq!(pv.weight(u, v, 1.0, 0.0), 0.0, "v {v} u {u}");
                }
            }
        }
        assert_eq!(pv.weight(0.5, 0.5, 0.0, 0.0), 0.0);
        assert_eq!(pv.weight(0.5, 0.5, f32::NAN, 0.0), 0.0);
        assert_eq!(pv.weight(f32::NAN, 0.5, 1.0, 0.0), 0.0);
    }

    #[test]
    fn point_samples_match_a_search_over_every_vein() {
        // The shortcuts (one region, one pair of children, the general range) against the
        // definition: the nearest of all the veins at v.
        let cases = [
            (params(6, 0.01, 2, 0.6), 1.0),
            (
                VeinParams {
                    width_decay: 1.6,
                    fade: 0.5,
                    ..params(24, 0.008, 3, 0.3)
                },
                0.7,
            ),
            // Veins wider than their regions overlap their neighbours.
            (params(3, 0.2, 3, 1.0), 1.0),
            (params(5, 0.01, 1, 0.0), 3.0),
        ];
        let mut rng = SplitMix64(11);
        for (p, blade) in cases {
            let pv = veins(p);
            for _ in 0..20_000 {
                let u = 0.5 + 0.55 * rng.signed();
                let v = 0.5 + 0.5 * rng.signed();
                let half = 0.5 * p.width / blade * p.width_decay.powf(-v);
                let nearest = pv
                    .centres(v)
                    .iter()
                    .map(|c| (u - c).abs())
                    .fold(f32::INFINITY, f32::min);
                let expected = profile(nearest / half) * (1.0 - p.fade * v * v);
                let w = pv.weight(u, v, blade, 0.0);
                assert!(
                    (w - expected).abs() < 1e-4,
                    "{p:?} u {u} v {v}: {w} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn a_wide_footprint_averages_to_the_mean_coverage() {
        // Each vein covers half its width (the profile's integral), so [0, 1] averages to
        // veins × width / 2.
        let pv = veins(VeinParams {
            width_decay: 1.6,
            ..params(24, 0.002, 3, 0.5)
        });
        for band in 0..4 {
            let v = settled(&pv, band);
            let half = 0.5 * 0.002 * 1.6f32.powf(-v);
            let mean = (24 << band) as f32 * half;
            let w = pv.weight(0.5, v, 1.0, 0.5);
            assert!((w - mean).abs() < 1e-3 * mean, "band {band}: {w} vs {mean}");
        }
    }

    #[test]
    fn the_filtered_weight_is_the_average_of_point_samples() {
        // Also where children overlap their parent, at the start of transitions.
        let pv = veins(params(6, 0.01, 2, 0.6));
        let mut vs: Vec<f32> = (1..3).map(|b| pv.bounds[b] + 1e-3).collect();
        vs.extend([0.1, 0.37, 0.62, 0.9]);
        vs.push(0.5 * (pv.bounds[2] + pv.bands[2].transition_end));
        let mut rng = SplitMix64(3);
        for &v in &vs {
            for _ in 0..20 {
                let u = 0.5 + 0.5 * rng.signed();
                let fp = 0.002 + 0.05 * (0.5 + 0.5 * rng.signed());
                let samples = 4000;
                let mean = (0..samples)
                    .map(|i| {
                        let x = u - fp + 2.0 * fp * (i as f32 + 0.5) / samples as f32;
                        pv.weight(x, v, 1.0, 0.0)
                    })
                    .sum::<f32>()
                    / samples as f32;
                let w = pv.weight(u, v, 1.0, fp);
                assert!(
                    (w - mean).abs() < 2e-3,
                    "v {v} u {u} fp {fp}: {w} vs {mean}"
                );
            }
        }
        // A footprint far below the vein width is a point sample.
        let c = pv.centres(0.3)[2];
        assert!((pv.weight(c, 0.3, 1.0, 1e-7) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_pattern_depends_on_the_seed_only() {
        let p = params(10, 0.01, 2, 0.5);
        let (a, b) = (veins(p), veins(p));
        let c = veins(VeinParams { seed: 8, ..p });
        assert_eq!(a, b);
        for v in [0.05, 0.3, 0.6, 0.95] {
            assert_eq!(a.centres(v), b.centres(v));
            assert_ne!(a.centres(v), c.centres(v));
        }
        assert_ne!(a.branch_points(), c.branch_points());
        // The table is a cache: drawing each control value when needed gives the same.
        assert!(!a.table.is_empty());
        let drawn = ParallelVeins {
            table: Vec::new(),
            ..a.clone()
        };
        for v in [0.05, 0.3, 0.6, 0.95] {
            assert_eq!(a.centres(v), drawn.centres(v));
        }
        // The generator is pinned: these values must never change.
        assert_eq!(mix(GOLDEN), 0xE220_A839_7B1D_CDAF);
        let mut rng = SplitMix64(0);
        assert_eq!(rng.next(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn fig_6_10_reads_the_bare_values() {
        let p = VeinParams::fig_6_10(24, 0.01);
        assert_eq!(
            (p.width_decay, p.control_points, p.branchings, p.fade),
            (1.6, 20, 0, 0.0)
        );
        assert!(p.jitter > 0.0);
        let pv = veins(p);
        assert!(pv.branch_points().is_empty());
        assert_eq!(pv.centres(0.5).len(), 24);
    }

    #[test]
    fn parameters_out_of_range_are_refused_with_their_range() {
        let ok = params(24, 0.01, 0, 0.3);
        let err = |p: VeinParams| ParallelVeins::new(&p).unwrap_err();
        let cases = [
            (
                err(VeinParams { veins: 0, ..ok }),
                "`veins` of `parallel_veins` is 0; it takes 1 to 10000",
            ),
            (
                err(VeinParams {
                    veins: 10_001,
                    ..ok
                }),
                "`veins` of `parallel_veins` is 10001; it takes 1 to 10000",
            ),
            (
                err(VeinParams { width: 0.0, ..ok }),
                "`vein_width` of `parallel_veins` is 0; it takes a finite number above 0",
            ),
            (
                err(VeinParams {
                    width: f32::INFINITY,
                    ..ok
                }),
                "`vein_width` of `parallel_veins` is inf; it takes a finite number above 0",
            ),
            (
                err(VeinParams {
                    width_decay: -1.0,
                    ..ok
                }),
                "`width_decay` of `parallel_veins` is -1; it takes a finite number above 0",
            ),
            (
                err(VeinParams {
                    control_points: 3,
                    ..ok
                }),
                "`control_points` of `parallel_veins` is 3; it takes 4 to 10000",
            ),
            (
                err(VeinParams {
                    control_points: 10_001,
                    ..ok
                }),
                "`control_points` of `parallel_veins` is 10001; it takes 4 to 10000",
            ),
            (
                err(VeinParams {
                    branchings: 12,
                    ..ok
                }),
                "`branchings` of `parallel_veins` is 12; with 24 veins it takes 0 to 11 (each \
                 doubles the veins, to at most 65536, and at most 12 branchings)",
            ),
            (
                err(VeinParams {
                    veins: 1,
                    branchings: 13,
                    ..ok
                }),
                "`branchings` of `parallel_veins` is 13; with 1 veins it takes 0 to 12 (each \
                 doubles the veins, to at most 65536, and at most 12 branchings)",
            ),
            (
                err(VeinParams { fade: 1.5, ..ok }),
                "`fade` of `parallel_veins` is 1.5; it takes 0 to 1",
            ),
            (
                err(VeinParams {
                    jitter: f32::NAN,
                    ..ok
                }),
                "`jitter` of `parallel_veins` is NaN; it takes 0 to 1",
            ),
            (
                err(VeinParams { jitter: -0.1, ..ok }),
                "`jitter` of `parallel_veins` is -0.1; it takes 0 to 1",
            ),
        ];
        for (e, message) in cases {
            assert_eq!(e.to_string(), message);
        }
        // The limits themselves are accepted.
        for p in [
            VeinParams {
                veins: 10_000,
                branchings: 2,
                ..ok
            },
            VeinParams {
                veins: 16,
                branchings: 12,
                control_points: 4,
                ..ok
            },
            VeinParams {
                control_points: 10_000,
                fade: 1.0,
                jitter: 1.0,
                ..ok
            },
        ] {
            let pv = veins(p);
            let v = 0.99;
            let c = pv.centres(v);
            assert_eq!(c.len() as u32, p.veins << p.branchings);
            assert!(pv.weight(c[c.len() / 2], v, 1.0, 0.0) > 0.0);
        }
    }
}
