//! The translucent outline of a blade (thesis §6.2.1): a rim of constant width w_abs in
//! object space along both edges. At a distance l along the blade, whose width there is
//! W(l), the rim covers w_tex = w_abs / W(l) of the u domain from either edge.
//!
//! The width is measured across u, as the thesis does, so the rim narrows where the edge
//! turns sharply away from the axis (at the base of a blade); [`Outline::weight`] can
//! instead measure it perpendicular to the edge, given the slope of the width.

/// An outline of width `width` (object space) with a transition of `softness` times the
/// width, centred on the rim's inner boundary, over which the weight falls from 1 to 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    pub width: f32,
    pub softness: f32,
}

impl Outline {
    /// The weight at `u` across a blade `blade_width` wide (object space): 1 on the rim, 0
    /// inside, a smooth step between. `slope` is dW/dl, the rate at which the blade widens
    /// along its axis (object space over object space): with `Some`, the rim is measured
    /// perpendicular to the edge (each edge leans by W'/2), else across u (the thesis).
    /// `footprint` is the shading point's extent in u (half-width): the step widens to it,
    /// so that a rim far away does not alias.
    pub fn weight(&self, u: f32, blade_width: f32, slope: Option<f32>, footprint: f32) -> f32 {
        // NaN widths (a degenerate triangle) give no rim either.
        let positive = |x: f32| x > 0.0;
        if !positive(blade_width) || !positive(self.width) {
            return 0.0;
        }
        let lean = slope.map_or(1.0, |s| (1.0 + 0.25 * s * s).sqrt());
        let rim = self.width * lean / blade_width;
        let d = u.min(1.0 - u);
        let half = (0.5 * self.softness * rim).max(footprint.abs()).max(1e-7);
        1.0 - smoothstep((d - (rim - half)) / (2.0 * half))
    }
}

/// 0 below 0, 1 above 1, 3x² − 2x³ between.
fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rim_is_the_asked_width_in_object_space() {
        let o = Outline {
            width: 0.05,
            softness: 0.0,
        };
        // A blade 0.5 wide: the rim is 0.1 of u from each edge.
        for (u, w) in [
            (0.0, 1.0),
            (0.09, 1.0),
            (0.11, 0.0),
            (0.5, 0.0),
            (0.91, 1.0),
        ] {
            assert_eq!(o.weight(u, 0.5, None, 0.0), w, "u {u}");
        }
        // Twice as wide: half as much of u.
        assert_eq!(o.weight(0.06, 1.0, None, 0.0), 0.0);
        assert_eq!(o.weight(0.04, 1.0, None, 0.0), 1.0);
    }

    #[test]
    fn the_step_is_smooth_and_monotone() {
        let o = Outline {
            width: 0.1,
            softness: 0.5,
        };
        let mut last = 1.0;
        for i in 0..=100 {
            let w = o.weight(i as f32 / 200.0, 1.0, None, 0.0);
            assert!(w <= last + 1e-6, "{i}");
            last = w;
        }
        // Half way at the rim's boundary.
        assert!((o.weight(0.1, 1.0, None, 0.0) - 0.5).abs() < 1e-5);
        assert_eq!(o.weight(0.0, 1.0, None, 0.0), 1.0);
        assert_eq!(o.weight(0.5, 1.0, None, 0.0), 0.0);
    }

    #[test]
    fn perpendicular_width_widens_the_rim_where_the_edge_leans() {
        let o = Outline {
            width: 0.05,
            softness: 0.0,
        };
        // Edges leaning at 45° (W' = 2): across u the rim is √2 wider.
        let across = 0.05 * 2f32.sqrt();
        assert_eq!(o.weight(across - 0.001, 1.0, Some(2.0), 0.0), 1.0);
        assert_eq!(o.weight(across + 0.001, 1.0, Some(2.0), 0.0), 0.0);
        assert_eq!(o.weight(across - 0.001, 1.0, None, 0.0), 0.0);
    }

    #[test]
    fn a_wide_footprint_blurs_the_step_and_degenerate_blades_have_no_rim() {
        let o = Outline {
            width: 0.05,
            softness: 0.0,
        };
        let w = o.weight(0.05, 1.0, None, 0.02);
        assert!(w > 0.2 && w < 0.8, "{w}");
        assert_eq!(o.weight(0.0, 0.0, None, 0.0), 0.0);
        assert_eq!(o.weight(0.0, f32::NAN, None, 0.0), 0.0);
    }
}
