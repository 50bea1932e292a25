//! Leaf venation patterns by space colonization: Runions, Fuhrer, Lane, Federl,
//! Rolland-Lagan & Prusinkiewicz, "Modeling and visualization of leaf venation patterns",
//! SIGGRAPH 2005 (the thesis's [88], §6.2.4 "Particle Vein Systems").
//!
//! The thesis had to grow these patterns outside the renderer and prepare them by hand
//! (Appendix A), because a pattern cannot be point-sampled before it has been grown as a
//! whole. This crate grows one per leaf from the leaf's own width function and length, so
//! the veins fit the blade the L-system draws, in that blade's plane: x across (0 on the
//! axis, |x| ≤ W(y/L)/2), y along (0 at the base, L at the tip), the leaf's units.
//!
//! The algorithm follows the paper's feedback loop between auxin sources and veins:
//! the blade grows at its margin (uniformly scaled here, paper §3 "marginal growth"), new
//! sources are placed by dart throwing at a birth distance from sources and veins, each
//! vein node grows by a step D toward the sources in its Voronoi cell, and sources are
//! removed when veins come within the kill distance d_k. Open patterns (trees) remove a
//! source when any node reaches it; closed patterns use the relative-neighbourhood rule,
//! so several veins approach one source and meet there, forming loops (areoles). Vein
//! widths follow the pipe model (paper §4, Murray/Macdonald): wⁿ = Σ w_childⁿ.
//!
//! Spatial search is a uniform grid written by hand (see `grid`): the points rescale
//! every growth step, which a kd-tree (kiddo) or R-tree (rstar) would have to be rebuilt
//! for, and a grid keeps query order fixed, so the pattern depends on the seed only. The
//! whole simulation is single-threaded for the same reason: one seed, one pattern, on
//! any machine.

mod grid;
mod growth;
mod output;
mod rng;
pub mod texture;

pub use texture::{TextureParams, TextureWriteError, VeinTextures, blade_picture, rasterize};

use grid::Grid;
pub use growth::Growth;
use growth::{Stage, on_blade};
pub use output::write_set;
use rng::SplitMix64;
use std::io::{self, Write};

/// Sources the parameters may ask for at most: beyond this a pattern is a mistake in
/// units (a kill distance in millimetres on a blade in metres), not a leaf, and would
/// take minutes and gigabytes.
pub const MAX_SOURCES: f64 = 1e7;

/// Impossible parameters, each naming the parameter and the range it must lie in.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VenationError {
    #[error("{name} = {} is out of range: it must be {range}", *.value as f32)]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    #[error(
        "the width function must have at least 2 samples, all finite and ≥ 0, and be positive somewhere (got {0})"
    )]
    WidthFunction(String),
    #[error("the growth profile must have samples, all finite and > 0 (got {0})")]
    Growth(String),
    #[error(
        "the parameters would place about {estimate:.3e} sources (birth distance {birth_distance} on a blade of area {area}); at most {max:.0e} are allowed"
    )]
    TooManySources {
        estimate: f64,
        birth_distance: f32,
        area: f64,
        max: f64,
    },
}

/// The blade's outline at its final size: widths W(v) sampled uniformly over v ∈ [0, 1]
/// (the same width function as the leaf's generalized cylinder, so the veins fit it) and
/// its length L.
#[derive(Debug, Clone, PartialEq)]
pub struct Blade {
    widths: Vec<f32>,
    length: f32,
}

impl Blade {
    /// A blade from sampled widths (first sample at the base, last at the tip).
    pub fn new(mut widths: Vec<f32>, length: f32) -> Result<Self, VenationError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(VenationError::OutOfRange {
                name: "length",
                value: length as f64,
                range: "finite and > 0",
            });
        }
        if widths.len() < 2 {
            return Err(VenationError::WidthFunction(format!(
                "{} samples",
                widths.len()
            )));
        }
        // A function meant to reach 0 at the tip often lands a rounding error below it
        // (sin π, a B-spline's end): such widths are 0, not a mistake.
        let tiny = 1e-6 * widths.iter().fold(0.0f32, |m, w| m.max(w.abs()));
        for w in widths.iter_mut().filter(|w| **w < 0.0 && **w >= -tiny) {
            *w = 0.0;
        }
        if let Some(w) = widths.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(VenationError::WidthFunction(format!("a width of {w}")));
        }
        if widths.iter().all(|&w| w == 0.0) {
            return Err(VenationError::WidthFunction("widths all 0".into()));
        }
        Ok(Self { widths, length })
    }

    /// A blade from a width function sampled at `samples` points over v ∈ [0, 1].
    pub fn from_fn(
        length: f32,
        samples: usize,
        width: impl Fn(f32) -> f32,
    ) -> Result<Self, VenationError> {
        let n = samples.max(2);
        Self::new(
            (0..n).map(|i| width(i as f32 / (n - 1) as f32)).collect(),
            length,
        )
    }

    pub fn length(&self) -> f32 {
        self.length
    }

    /// W(v) by linear interpolation between samples.
    pub fn width_at(&self, v: f32) -> f32 {
        let n = self.widths.len();
        let t = v.clamp(0.0, 1.0) * (n - 1) as f32;
        let i = (t as usize).min(n - 2);
        let f = t - i as f32;
        self.widths[i] * (1.0 - f) + self.widths[i + 1] * f
    }

    pub fn max_width(&self) -> f32 {
        self.widths.iter().copied().fold(0.0, f32::max)
    }

    /// Area at the final size, by the trapezoid rule.
    pub fn area(&self) -> f64 {
        let n = self.widths.len();
        let h = self.length as f64 / (n - 1) as f64;
        self.widths
            .windows(2)
            .map(|w| 0.5 * (w[0] as f64 + w[1] as f64) * h)
            .sum()
    }

    /// Whether (x, y) lies in the blade scaled by `scale` (a growth stage). Uniform
    /// scaling maps the outline onto itself, so a point inside stays inside as the blade
    /// grows: every node lies in the blade at every stage.
    pub fn contains(&self, p: [f32; 2], scale: f32) -> bool {
        let len = self.length * scale;
        if !(p[1] >= 0.0 && p[1] <= len) {
            return false;
        }
        p[0].abs() <= 0.5 * scale * self.width_at(p[1] / len)
    }
}

/// Open patterns are trees (dicots' free-ending veinlets); closed ones have loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pattern {
    #[default]
    Open,
    Closed,
}

/// Parameters of the simulation. Distances are in the leaf's units; the defaults suit a
/// blade of length about 1 (scale them with the leaf). The paper's main knob is the ratio
/// of birth distance to kill distance: the smaller d_k, the denser the veins.
#[derive(Debug, Clone, PartialEq)]
pub struct VenationParams {
    /// Open or closed (default `Open`).
    pub pattern: Pattern,
    /// Growth step D of a vein node per iteration (default 0.005).
    pub step: f32,
    /// Kill distance d_k: a vein node this close reaches a source (default 0.01). It must
    /// be at least D, or a node oscillates around its source without reaching it.
    pub kill_distance: f32,
    /// Birth distance of a new source to the other sources (default 0.04).
    pub birth_distance_sources: f32,
    /// Birth distance of a new source to vein nodes (default 0.04); must exceed d_k, or a
    /// source would be killed as it is born.
    pub birth_distance_veins: f32,
    /// Closed patterns only: the radius within which a source looks for the nodes of its
    /// relative neighbourhood (default 0.08, twice the birth distance); the nearest node
    /// is always among them, however far.
    pub influence_radius: f32,
    /// Growth steps from the primordium to the final blade (default 200); one vein
    /// iteration per step.
    pub steps: u32,
    /// Darts thrown per step (default 40); each becomes a source if it lands inside the
    /// blade and far enough from sources and veins.
    pub darts_per_step: u32,
    /// Size of the primordium as a fraction of the final blade (default 0.1); the blade
    /// grows exponentially (a constant relative rate) from it to 1.
    pub initial_scale: f32,
    /// Uniform growth, or a profile of relative rates along the axis (default uniform).
    pub growth: Growth,
    /// Pipe model exponent n in wⁿ = Σ w_childⁿ (default 2.5; the paper's range is 2–3).
    pub pipe_exponent: f32,
    /// Width of a vein tip (default 0.001).
    pub tip_width: f32,
    /// Seed of the dart throwing (default 1).
    pub seed: u64,
}

impl Default for VenationParams {
    fn default() -> Self {
        Self {
            pattern: Pattern::Open,
            step: 0.005,
            kill_distance: 0.01,
            birth_distance_sources: 0.04,
            birth_distance_veins: 0.04,
            influence_radius: 0.08,
            steps: 200,
            darts_per_step: 40,
            initial_scale: 0.1,
            growth: Growth::Uniform,
            pipe_exponent: 2.5,
            tip_width: 0.001,
            seed: 1,
        }
    }
}

fn positive(name: &'static str, v: f32) -> Result<(), VenationError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(VenationError::OutOfRange {
            name,
            value: v as f64,
            range: "finite and > 0",
        })
    }
}

impl VenationParams {
    /// Parameters for `blade` from the three distances a user thinks in (the leaf's
    /// units): kill distance d_k, birth distance (to sources and veins alike) and growth
    /// step D. Vein nodes ride on the growing tissue and add D per step, which covers the
    /// final length about 2.5·D per step on a blade growing tenfold: `L / D` steps (at
    /// least 100) let the veins keep up with the tip. Darts per step: enough to offer
    /// about four darts per source the blade can hold (area / birth²) over the growth.
    pub fn for_blade(
        blade: &Blade,
        pattern: Pattern,
        kill_distance: f32,
        birth_distance: f32,
        step: f32,
    ) -> Self {
        let steps = (blade.length() / step).ceil();
        let steps = if steps.is_finite() {
            steps.clamp(100.0, 100_000.0) as u32
        } else {
            100
        };
        let slots = blade.area() / (birth_distance as f64).powi(2);
        let darts = (4.0 * slots / steps as f64).ceil();
        let darts = if darts.is_finite() {
            darts.clamp(40.0, 1e6) as u32
        } else {
            40
        };
        VenationParams {
            pattern,
            step,
            kill_distance,
            birth_distance_sources: birth_distance,
            birth_distance_veins: birth_distance,
            influence_radius: 2.0 * birth_distance,
            steps,
            darts_per_step: darts,
            ..VenationParams::default()
        }
    }

    /// Checks the parameters against a blade.
    pub fn validate(&self, blade: &Blade) -> Result<(), VenationError> {
        self.validate_ranges()?;
        // Sources are at least b_s apart: at most about one per b_s² of blade.
        let area = blade.area();
        let b = self.birth_distance_sources.min(self.birth_distance_veins) as f64;
        let estimate = area / (b * b);
        if estimate > MAX_SOURCES {
            return Err(VenationError::TooManySources {
                estimate,
                birth_distance: b as f32,
                area,
                max: MAX_SOURCES,
            });
        }
        Ok(())
    }

    /// The checks that need no blade: each parameter in its range.
    pub fn validate_ranges(&self) -> Result<(), VenationError> {
        positive("kill_distance", self.kill_distance)?;
        positive("step", self.step)?;
        positive("birth_distance_sources", self.birth_distance_sources)?;
        positive("birth_distance_veins", self.birth_distance_veins)?;
        positive("influence_radius", self.influence_radius)?;
        positive("tip_width", self.tip_width)?;
        if self.kill_distance < self.step {
            return Err(VenationError::OutOfRange {
                name: "kill_distance",
                value: self.kill_distance as f64,
                range: "≥ step (D), or nodes circle their sources",
            });
        }
        if self.kill_distance >= self.birth_distance_veins {
            return Err(VenationError::OutOfRange {
                name: "kill_distance",
                value: self.kill_distance as f64,
                range: "< birth_distance_veins",
            });
        }
        if self.steps == 0 || self.steps > 1_000_000 {
            return Err(VenationError::OutOfRange {
                name: "steps",
                value: self.steps as f64,
                range: "in 1..=1000000",
            });
        }
        if self.darts_per_step > 10_000_000 {
            return Err(VenationError::OutOfRange {
                name: "darts_per_step",
                value: self.darts_per_step as f64,
                range: "in 0..=10000000",
            });
        }
        if !(self.initial_scale > 0.0 && self.initial_scale <= 1.0) {
            return Err(VenationError::OutOfRange {
                name: "initial_scale",
                value: self.initial_scale as f64,
                range: "in (0, 1]",
            });
        }
        if !(2.0..=3.0).contains(&self.pipe_exponent) {
            return Err(VenationError::OutOfRange {
                name: "pipe_exponent",
                value: self.pipe_exponent as f64,
                range: "in [2, 3]",
            });
        }
        self.growth.validate()
    }
}

/// A grown pattern in the blade's plane. Nodes are created after their parents, so the
/// tree edge of node k > 0 is `edges[k - 1]`; closed patterns append their loop edges
/// (two veins meeting at a source) after those n − 1 tree edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Venation {
    /// x, y, and the width of the vein ending at the node (pipe model).
    pub nodes: Vec<[f32; 3]>,
    /// (parent, child).
    pub edges: Vec<(u32, u32)>,
    pub root: u32,
}

impl Venation {
    /// The tree edges: each node but the root is the child of exactly one.
    pub fn tree_edges(&self) -> &[(u32, u32)] {
        &self.edges[..self.nodes.len().saturating_sub(1)]
    }

    /// The loop edges of a closed pattern.
    pub fn loop_edges(&self) -> &[(u32, u32)] {
        &self.edges[self.nodes.len().saturating_sub(1)..]
    }

    /// `{"nodes": [[x, y, width], …], "edges": [[parent, child], …], "root": i}`, the
    /// format of issue 12's `graph.json`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "nodes": self.nodes,
            "edges": self.edges.iter().map(|&(a, b)| [a, b]).collect::<Vec<_>>(),
            "root": self.root,
        })
    }

    pub fn write_graph_json(&self, w: impl Write) -> io::Result<()> {
        serde_json::to_writer(w, &self.to_json()).map_err(io::Error::other)
    }
}

struct Source {
    pos: [f32; 2],
    /// Where it sits on the final blade (see `growth`).
    mat: [f32; 2],
    alive: bool,
    /// Closed patterns: the latest node of each vein that reached the source, the first
    /// vein's first.
    reached: Vec<u32>,
    /// Closed patterns: the tips of the veins growing toward it.
    approach: Vec<u32>,
    /// The nearest node and its squared distance, kept up to date from the new nodes
    /// while it is within `near_radius` (u32::MAX: not known).
    nearest: u32,
    nd2: f32,
    /// Closed patterns: the nodes of its relative neighbourhood and the radius they were
    /// found in, kept while no node came within it, the nearest node stayed, and growth
    /// has not shrunk the radius (in working units) by a tenth (`dirty`: to be found
    /// again). Recomputing it every iteration cost seven times as much.
    neighbourhood: Vec<u32>,
    radius: f32,
    dirty: bool,
}

fn dist2(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Grows a venation pattern on `blade`.
pub fn grow(blade: &Blade, params: &VenationParams) -> Result<Venation, VenationError> {
    grow_observed(blade, params, &mut |_, _, _| {})
}

/// What `grow_observed` shows each growth stage: the stage, the nodes in working
/// coordinates and the scale that takes them to the stage's (see `grow_observed`).
type Observer<'a> = dyn FnMut(&Stage, &[[f32; 2]], f32) + 'a;

/// `grow`, showing `observe` every growth stage's blade and nodes after the veins grew.
fn grow_observed(
    blade: &Blade,
    params: &VenationParams,
    observe: &mut Observer,
) -> Result<Venation, VenationError> {
    params.validate(blade)?;
    let p = params;
    let half = 0.5 * blade.max_width();
    let birth = p.birth_distance_sources.min(p.birth_distance_veins);
    let min_cell = least_cell(2.0 * half * blade.length, p);
    let mut rng = SplitMix64::new(p.seed);

    // Working coordinates w. Under uniform growth every point lies at σ·w, w its place
    // on the final blade: the simulation runs on the final blade with its distances
    // divided by σ, so nothing moves and the grids keep what was put in them (refilled
    // only when σ has doubled, to keep their cells near the birth distance). Under a
    // growth profile w is where the point lies now, and the grids are refilled every
    // step.
    let uniform = p.growth == Growth::Uniform;
    let mut pos: Vec<[f32; 2]> = vec![[0.0, 0.0]];
    let mut mat: Vec<[f32; 2]> = vec![[0.0, 0.0]];
    let mut parent: Vec<u32> = vec![u32::MAX];
    let mut loops: Vec<(u32, u32)> = Vec::new();
    let mut sources: Vec<Source> = Vec::new();
    // The sources still alive, in the order they were born.
    let mut live: Vec<u32> = Vec::new();
    let mut grids: Option<(Grid, Grid, f32)> = None; // nodes, sources, σ when filled

    let closed = p.pattern == Pattern::Closed;
    let mut dir: Vec<[f32; 2]> = Vec::new();
    let mut touched: Vec<u32> = Vec::new();
    let mut influence: Vec<(u32, u32)> = Vec::new(); // (node, source), closed only
    let mut cand: Vec<(f32, u32)> = Vec::new();
    let mut rn: Vec<u32> = Vec::new();
    let mut known_nodes = 0usize;

    for step in 0..p.steps {
        // Marginal growth: every point rides on its tissue to this stage.
        let t = if p.steps == 1 {
            1.0
        } else {
            step as f32 / (p.steps - 1) as f32
        };
        let stage = Stage::new(blade, &p.growth, p.initial_scale, t);
        let unit = stage.uniform_scale().unwrap_or(1.0);
        live.retain(|&i| sources[i as usize].alive);
        if !uniform {
            for (q, m) in pos.iter_mut().zip(&mat) {
                *q = stage.place(*m);
            }
            for &i in &live {
                let s = &mut sources[i as usize];
                s.pos = stage.place(s.mat);
                if s.nearest != u32::MAX {
                    s.nd2 = dist2(s.pos, pos[s.nearest as usize]);
                }
            }
        }
        // Distances of this step in working units.
        let w = |d: f32| d / unit;
        let (step_w, kill_w) = (w(p.step), w(p.kill_distance));
        let (bs_w, bv_w) = (w(p.birth_distance_sources), w(p.birth_distance_veins));
        let (kd2, bs2, bv2) = (kill_w * kill_w, bs_w * bs_w, bv_w * bv_w);
        let refill = match &grids {
            None => true,
            Some((_, _, filled)) => !uniform || unit >= 2.0 * filled,
        };
        if refill {
            let cell = w(birth).max(min_cell);
            let (h, l) = (half, blade.length);
            let mut nodes = Grid::new(-h, 2.0 * h, l, cell);
            let mut srcs = Grid::new(-h, 2.0 * h, l, cell);
            for (i, &q) in pos.iter().enumerate() {
                nodes.insert(q, i as u32);
            }
            for &i in &live {
                srcs.insert(sources[i as usize].pos, i);
            }
            grids = Some((nodes, srcs, unit));
        }
        // Set just above; the grids exist from the first step on.
        let (node_grid, source_grid, _) = grids.as_mut().expect("filled above");
        // A source's nearest node changes only when a new node comes closer. Sources
        // whose nearest node is within `near_radius` learn of closer ones from the new
        // nodes (every closer node lies within that radius of them).
        let near_radius = 2.0 * node_grid.cell();
        let near2 = near_radius * near_radius;

        // Dart throwing, in the blade as it is now.
        let (half_now, len) = stage.extent(blade);
        for _ in 0..p.darts_per_step {
            let now = [
                (rng.next_f32() - 0.5) * 2.0 * half_now,
                rng.next_f32() * len,
            ];
            let Some(m) = stage.material(now).filter(|&m| on_blade(blade, m)) else {
                continue;
            };
            let q = [w(now[0]), w(now[1])];
            let mut ok = true;
            source_grid.for_each_near(q, bs_w, |i| {
                let s = &sources[i as usize];
                ok &= !s.alive || dist2(s.pos, q) >= bs2;
            });
            if ok {
                node_grid.for_each_near(q, bv_w, |i| {
                    ok &= dist2(pos[i as usize], q) >= bv2;
                });
            }
            if ok {
                let id = sources.len() as u32;
                sources.push(Source {
                    pos: q,
                    mat: m,
                    alive: true,
                    reached: Vec::new(),
                    approach: Vec::new(),
                    nearest: u32::MAX,
                    nd2: f32::INFINITY,
                    neighbourhood: Vec::new(),
                    radius: 0.0,
                    dirty: true,
                });
                live.push(id);
                source_grid.insert(q, id);
            }
        }

        // Each node's direction: the mean of unit vectors to its sources.
        dir.resize(pos.len(), [0.0, 0.0]);
        touched.clear();
        influence.clear();
        let add = |dir: &mut Vec<[f32; 2]>, touched: &mut Vec<u32>, n: u32, s: [f32; 2]| {
            let v = pos[n as usize];
            let (dx, dy) = (s[0] - v[0], s[1] - v[1]);
            let l = (dx * dx + dy * dy).sqrt();
            if l <= 0.0 {
                return;
            }
            let d = &mut dir[n as usize];
            if d[0] == 0.0 && d[1] == 0.0 {
                touched.push(n);
            }
            d[0] += dx / l;
            d[1] += dy / l;
            // A sum exactly cancelling to zero would push `n` twice; nudge it.
            if d[0] == 0.0 && d[1] == 0.0 {
                d[0] = f32::MIN_POSITIVE;
            }
        };
        for (c, &q) in pos.iter().enumerate().skip(known_nodes) {
            source_grid.for_each_near(q, near_radius, |si| {
                let s = &mut sources[si as usize];
                let d2 = dist2(s.pos, q);
                if s.alive && s.nearest != u32::MAX && d2 < s.nd2 {
                    s.nearest = c as u32;
                    s.nd2 = d2;
                    s.dirty = true;
                }
            });
        }
        let new_nodes = known_nodes..pos.len();
        known_nodes = pos.len();
        // In working coordinates uniform growth moves nothing, so a source's nearest
        // node changes only to a new one: far sources compare the few new nodes with the
        // one they know, exactly, where a search of the grid would cross many empty
        // cells. A growth profile changes the order of distances: then every source
        // searches.
        let compare_new = uniform && new_nodes.len() <= 4096;
        for &i in &live {
            let s = &mut sources[i as usize];
            if s.nearest != u32::MAX && s.nd2 > near2 && compare_new {
                for c in new_nodes.clone() {
                    let d2 = dist2(s.pos, pos[c]);
                    if d2 < s.nd2 {
                        s.nearest = c as u32;
                        s.nd2 = d2;
                        s.dirty = true;
                    }
                }
            } else if (s.nearest == u32::MAX || s.nd2 > near2 || !uniform)
                && let Some((n, d2)) = node_grid.nearest(s.pos, &pos)
            {
                s.dirty |= s.nearest != n || !uniform;
                s.nearest = n;
                s.nd2 = d2;
            }
        }
        if closed {
            // A node new within a source's influence radius may change its relative
            // neighbourhood (one beyond it changes the nearest node, marked above).
            let infl = w(p.influence_radius);
            for &q in &pos[new_nodes.clone()] {
                source_grid.for_each_near(q, infl, |si| {
                    let s = &mut sources[si as usize];
                    s.dirty |= dist2(s.pos, q) <= infl * infl;
                });
            }
        }
        for &si in &live {
            let s = &mut sources[si as usize];
            if s.nearest == u32::MAX {
                continue;
            }
            let (nearest, nd2) = (s.nearest, s.nd2);
            if !closed {
                if nd2 >= kd2 {
                    add(&mut dir, &mut touched, nearest, s.pos);
                }
                continue;
            }
            // Relative neighbourhood: v is in it unless some node u is closer to both
            // v and s than they are to each other. Checked against the members found so
            // far, in order of distance (the paper's approximation keeps it local).
            let r = w(p.influence_radius).max(nd2.sqrt());
            if s.dirty || !uniform || r < 0.9 * s.radius {
                cand.clear();
                s.radius = r;
                let r2 = r * r;
                node_grid.for_each_near(s.pos, r, |i| {
                    let d2 = dist2(pos[i as usize], s.pos);
                    if d2 <= r2 {
                        cand.push((d2, i));
                    }
                });
                cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                s.neighbourhood.clear();
                for &(d2, i) in &cand {
                    let v = pos[i as usize];
                    if s.neighbourhood
                        .iter()
                        .all(|&u| dist2(pos[u as usize], v) >= d2)
                    {
                        s.neighbourhood.push(i);
                    }
                }
                s.dirty = false;
            }
            rn.clear();
            rn.extend_from_slice(&s.neighbourhood);
            for &a in &s.approach {
                if !rn.contains(&a) {
                    rn.push(a);
                }
            }
            for &n in &rn {
                if dist2(pos[n as usize], s.pos) >= kd2 {
                    add(&mut dir, &mut touched, n, s.pos);
                    influence.push((n, si));
                }
            }
        }

        // Grow: one new node per influenced node, if it stays in the blade.
        touched.sort_unstable();
        let first_new = pos.len();
        let mut child_of: Vec<(u32, u32)> = Vec::with_capacity(touched.len());
        for &n in &touched {
            let d = std::mem::take(&mut dir[n as usize]);
            let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if l < 1e-6 {
                continue;
            }
            let v = pos[n as usize];
            let q = [v[0] + step_w * d[0] / l, v[1] + step_w * d[1] / l];
            let now = [q[0] * unit, q[1] * unit];
            let Some(m) = stage.material(now).filter(|&m| on_blade(blade, m)) else {
                continue;
            };
            // A node pulled by sources on several sides can keep its influences while its
            // new child is no closer to them, and would grow the same child again each
            // iteration (a star of coincident nodes); a node already there stops it.
            let mut crowded = false;
            node_grid.for_each_near(q, 0.5 * step_w, |i| {
                crowded |= dist2(pos[i as usize], q) < 0.25 * step_w * step_w;
            });
            if crowded {
                continue;
            }
            let id = pos.len() as u32;
            pos.push(q);
            mat.push(m);
            parent.push(n);
            node_grid.insert(q, id);
            child_of.push((n, id));
        }

        if closed {
            // The veins growing toward a source move on to their new tips.
            for &(n, si) in &influence {
                if let Ok(j) = child_of.binary_search_by_key(&n, |&(a, _)| a) {
                    let c = child_of[j].1;
                    let s = &mut sources[si as usize];
                    s.approach.retain(|&a| a != n);
                    if !s.approach.contains(&c) {
                        s.approach.push(c);
                    }
                }
            }
        }

        // Kill: only new nodes can come within d_k (growth only spreads points apart).
        for (c, &q) in pos.iter().enumerate().skip(first_new) {
            let c = c as u32;
            source_grid.for_each_near(q, kill_w, |si| {
                let s = &mut sources[si as usize];
                if !s.alive || dist2(s.pos, q) >= kd2 {
                    return;
                }
                if !closed {
                    s.alive = false;
                    return;
                }
                s.approach.retain(|&a| a != c);
                // A vein that has reached the source and grows on past it is the same
                // vein: its next node replaces its last. Only a second vein closes a loop,
                // joined to the first vein's node (the paper's veins meeting at a source).
                let pc = parent[c as usize];
                if let Some(k) = s.reached.iter().position(|&r| r == pc) {
                    s.reached[k] = c;
                    return;
                }
                // Joined to the nearest vein that reached it; one that reached it long
                // ago has been carried away by growth, and a joint to it would be a long
                // straight chord (fans of them, with many veins), not a vein: none then.
                let near = s
                    .reached
                    .iter()
                    .map(|&r| (dist2(pos[r as usize], q), r))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((d2, r)) = near
                    && d2 <= 9.0 * kd2
                {
                    loops.push((r, c));
                }
                s.reached.push(c);
            });
        }
        if closed {
            for &i in &live {
                let s = &mut sources[i as usize];
                if !s.reached.is_empty() && s.approach.is_empty() {
                    s.alive = false;
                }
            }
        }
        observe(&stage, &pos, unit);
    }

    Ok(finish(pos, parent, loops, p))
}

/// Widths by the pipe model, from the tips down: a node is created after its parent, so
/// one pass in reverse creation order sees every child before its parent.
fn finish(
    pos: Vec<[f32; 2]>,
    parent: Vec<u32>,
    loops: Vec<(u32, u32)>,
    p: &VenationParams,
) -> Venation {
    let n = p.pipe_exponent;
    let mut sum = vec![0.0f64; pos.len()];
    let mut width = vec![0.0f32; pos.len()];
    for i in (0..pos.len()).rev() {
        let w = if sum[i] == 0.0 {
            p.tip_width as f64
        } else {
            sum[i].powf(1.0 / n as f64)
        };
        width[i] = w as f32;
        if parent[i] != u32::MAX {
            sum[parent[i] as usize] += w.powf(n as f64);
        }
    }
    let mut edges: Vec<(u32, u32)> = (1..pos.len() as u32)
        .map(|c| (parent[c as usize], c))
        .collect();
    edges.extend(loops);
    Venation {
        nodes: pos
            .iter()
            .zip(&width)
            .map(|(q, &w)| [q[0], q[1], w])
            .collect(),
        edges,
        root: 0,
    }
}

/// The smallest cell of the growth's search grids over a blade of `area` (its bounding
/// rectangle's): a few million cells at most, and a few for each source the growth can
/// place (a blade far larger than its darts, one 500 000 wide that fuzzing found, had
/// millions of empty cells built at each refill). Queries are exact for any cell.
fn least_cell(area: f32, p: &VenationParams) -> f32 {
    let darts = (p.steps as f64 * p.darts_per_step as f64).max(1.0);
    let area = area as f64;
    (area / 4e6).max(area / (4.0 * darts)).sqrt() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_a_few_cells_a_dart() {
        let p = VenationParams {
            steps: 20,
            darts_per_step: 10,
            ..VenationParams::default()
        };
        // A blade 500 000 by 1: at most 4 cells for each of its 200 darts.
        let cell = least_cell(5e5, &p);
        assert!(5e5 / (cell * cell) <= 800.0 * 1.001, "{cell}");
        // An ordinary blade and growth: the bound is far below any birth distance.
        assert!(least_cell(0.6, &VenationParams::default()) < 0.005);
    }

    /// Issue 12's check, at every stage of growth rather than only the last: each node
    /// is the image of a point on the final blade (inside the stage's outline).
    #[test]
    fn every_node_lies_inside_the_blade_at_every_stage() {
        let blade = Blade::from_fn(1.0, 17, |v| 0.5 * (std::f32::consts::PI * v).sin()).unwrap();
        for growth in [Growth::Uniform, Growth::basipetal(), Growth::acropetal()] {
            let p = VenationParams {
                growth: growth.clone(),
                steps: 60,
                ..VenationParams::default()
            };
            let mut stages = 0;
            let v = grow_observed(&blade, &p, &mut |stage, nodes, unit| {
                stages += 1;
                for &q in nodes {
                    let q = [q[0] * unit, q[1] * unit];
                    let m = stage.material(q).expect("within the stage's length");
                    assert!(on_blade(&blade, m), "{growth:?}: {q:?} ({m:?})");
                    let back = stage.place(m);
                    assert!(dist2(back, q) < 1e-9, "{growth:?}: {q:?} ≠ {back:?}");
                }
            })
            .unwrap();
            assert_eq!(stages, 60);
            assert!(v.nodes.len() > 100, "{growth:?}: {} nodes", v.nodes.len());
        }
    }

    #[test]
    fn a_growth_profile_changes_the_pattern() {
        let blade = Blade::from_fn(1.0, 17, |v| 0.5 * (std::f32::consts::PI * v).sin()).unwrap();
        let uniform = grow(&blade, &VenationParams::default()).unwrap();
        let basipetal = grow(
            &blade,
            &VenationParams {
                growth: Growth::basipetal(),
                ..VenationParams::default()
            },
        )
        .unwrap();
        assert_ne!(uniform, basipetal);
    }
}
