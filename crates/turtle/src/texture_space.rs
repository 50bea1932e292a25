//! Texture space on generalized cylinders (thesis §6.1, Eq. 6.1–6.5).
//!
//! u runs across the contour (edge to edge on open contours, around on closed ones). v runs
//! along the cylinder, by axis length (`M: a`, Eq. 6.2) or by mid-arc length over the
//! surface (`M: s`, Eq. 6.4), and is scaled in one of two ways:
//!
//! * one pass, aspect ratio R: v = Dec(a·R) (Eq. 6.1, 6.3) — computed while the cylinder is
//!   built;
//! * two passes, tile factor T: v = Dec(m / m_max · T) (Eq. 6.5) — computed once the whole
//!   cylinder, and so m_max, is known.
//!
//! Meshes store v *before* `Dec`, so that a renderer that wraps texture coordinates shows
//! exactly the thesis's texture while no face is interpolated backwards across a wrap; a
//! texture fitted once (T = 1) ends at v = 1, not at 0. [`dec`] gives the thesis's numbers.

use glam::DVec3;

/// How v follows the cylinder (the texture subcommand `M:`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VAlong {
    /// `M: a`: the axis length.
    #[default]
    Axis,
    /// `M: s`: the mid-arc length over the surface.
    Surface,
}

/// How v is scaled (the texture subcommands `R:` and `T:`; the last one given wins).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VScale {
    /// One pass with aspect ratio R (cpfg's `R:`, default 1).
    AspectRatio(f64),
    /// Two passes with tile factor T (`T:`): the texture repeats T times from base to tip.
    TileFactor(f64),
}

impl Default for VScale {
    fn default() -> Self {
        VScale::AspectRatio(1.0)
    }
}

/// The fractional part, Dec() of the thesis.
pub fn dec(x: f64) -> f64 {
    x - x.floor()
}

/// The v coordinate (before `Dec`) at every rim of a cylinder whose segments have the given
/// lengths (axis or mid-arc lengths, as `along` chose): one more value than segments.
pub fn v_coordinates(lengths: &[f64], scale: VScale) -> Vec<f64> {
    let mut cumulative = Vec::with_capacity(lengths.len() + 1);
    let mut total = 0.0;
    cumulative.push(0.0);
    for &l in lengths {
        total += l;
        cumulative.push(total);
    }
    match scale {
        VScale::AspectRatio(r) => cumulative.iter().map(|a| a * r).collect(),
        VScale::TileFactor(t) => {
            if total <= 0.0 {
                return vec![0.0; cumulative.len()];
            }
            cumulative.iter().map(|m| m / total * t).collect()
        }
    }
}

/// u at each point of a contour: arc length from the first point over the whole length
/// (for a closed contour, the length includes the segment back to the first point, so the
/// last u before the seam is below 1 and the seam repeats the first point at u = 1).
pub fn u_coordinates(points: &[[f64; 3]], closed: bool) -> Vec<f64> {
    let mut u = Vec::with_capacity(points.len() + 1);
    let mut total = 0.0;
    u.push(0.0);
    for w in points.windows(2) {
        total += DVec3::from(w[0]).distance(w[1].into());
        u.push(total);
    }
    if closed && points.len() > 1 {
        total += DVec3::from(points[points.len() - 1]).distance(points[0].into());
        u.push(total);
    }
    if total > 0.0 {
        for x in &mut u {
            *x /= total;
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thesis Fig. 6.4: 12 segments of length 0.2.
    #[test]
    fn thesis_figure_6_4() {
        let lengths = [0.2; 12];
        let one = v_coordinates(&lengths, VScale::AspectRatio(1.0));
        let after = |v: &[f64], n: usize| dec(v[n]);
        assert!((after(&one, 1) - 0.2).abs() < 1e-9);
        assert!((after(&one, 6) - 0.2).abs() < 1e-9);
        assert!((after(&one, 12) - 0.4).abs() < 1e-9);
        let two = v_coordinates(&lengths, VScale::TileFactor(1.0));
        assert!((two[1] - 1.0 / 12.0).abs() < 1e-12);
        assert!((two[6] - 0.5).abs() < 1e-12);
        // Fitted once, the texture ends at v = 1 (Dec would wrap it to 0).
        assert_eq!(two[12], 1.0);
    }

    #[test]
    fn u_runs_edge_to_edge_or_around() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(u_coordinates(&pts, false), [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
        assert_eq!(u_coordinates(&pts, true), [0.0, 0.25, 0.5, 0.75, 1.0]);
    }
}
