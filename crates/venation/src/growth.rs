//! Marginal growth (Runions et al. 2005, §3): the blade grows from a primordium to its
//! final size while veins and sources ride on its tissue.
//!
//! Every point of the pattern has *material* coordinates, where it sits on the final
//! blade (x_f across, v_f ∈ [0, 1] along). At growth stage t ∈ [0, 1] the tissue at v_f
//! is scaled by σ(v_f, t) = s₀^((1 − t)·r(v_f)), with s₀ the primordium's relative size
//! and r the relative growth rate along the axis (1 everywhere: uniform growth). A point
//! then lies at
//!
//! x = x_f · σ(v_f, t),   y = L · ∫₀^{v_f} σ(v, t) dv,
//!
//! so a region growing faster (larger r) starts smaller and ends where the final blade
//! has it. The map is one to one at every stage (σ > 0), so a point inside the final
//! outline is inside the blade at every stage, and the outline at stage t is the image of
//! the final one.

use crate::{Blade, VenationError};

/// How the blade grows from its primordium to its final size.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Growth {
    /// Every part at the same relative rate: the blade keeps its shape (the paper's
    /// uniform marginal growth).
    #[default]
    Uniform,
    /// Relative growth rates r(v) sampled uniformly over v ∈ [0, 1] (base to tip), all
    /// above 0; r = 1 is the uniform rate. Larger r near the base (basipetal growth, as in
    /// many dicot leaves whose tips mature first) lets late veins spread near the base.
    Profile(Vec<f32>),
}

impl Growth {
    /// Basipetal growth: the base grows three times as fast as the tip (r from 1.5 to 0.5).
    pub fn basipetal() -> Self {
        Growth::Profile(vec![1.5, 0.5])
    }

    /// Acropetal growth: the tip grows three times as fast as the base.
    pub fn acropetal() -> Self {
        Growth::Profile(vec![0.5, 1.5])
    }

    pub fn validate(&self) -> Result<(), VenationError> {
        let Growth::Profile(r) = self else {
            return Ok(());
        };
        if r.is_empty() {
            return Err(VenationError::Growth("no samples".into()));
        }
        match r.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            Some(bad) => Err(VenationError::Growth(format!("a rate of {bad}"))),
            None => Ok(()),
        }
    }
}

/// Samples of the stage tables: enough that the piecewise-linear map is smooth at the
/// scale of any vein step.
const SAMPLES: usize = 257;

/// The blade at one growth stage: maps between material and current coordinates.
pub(crate) enum Stage {
    /// σ everywhere.
    Uniform { sigma: f32, length: f32 },
    Profile {
        length: f32,
        /// σ(v_i, t) and Y(v_i, t) = ∫₀^{v_i} σ, at v_i = i / (SAMPLES − 1).
        sigma: Vec<f32>,
        cumulative: Vec<f32>,
    },
}

impl Stage {
    /// The stage t of a blade growing from relative size `initial` by `growth`.
    pub(crate) fn new(blade: &Blade, growth: &Growth, initial: f32, t: f32) -> Self {
        let length = blade.length();
        let rates = match growth {
            Growth::Uniform => {
                return Stage::Uniform {
                    sigma: initial.powf(1.0 - t),
                    length,
                };
            }
            Growth::Profile(r) => r,
        };
        let sigma: Vec<f32> = (0..SAMPLES)
            .map(|i| {
                let v = i as f32 / (SAMPLES - 1) as f32;
                initial.powf((1.0 - t) * sample(rates, v))
            })
            .collect();
        let h = 1.0 / (SAMPLES - 1) as f32;
        let mut cumulative = Vec::with_capacity(SAMPLES);
        let mut sum = 0.0f64;
        cumulative.push(0.0);
        for w in sigma.windows(2) {
            sum += 0.5 * (w[0] + w[1]) as f64 * h as f64;
            cumulative.push(sum as f32);
        }
        Stage::Profile {
            length,
            sigma,
            cumulative,
        }
    }

    /// σ, where the blade grows uniformly.
    pub(crate) fn uniform_scale(&self) -> Option<f32> {
        match self {
            Stage::Uniform { sigma, .. } => Some(*sigma),
            Stage::Profile { .. } => None,
        }
    }

    /// Where the tissue at material coordinates (x_f, v_f) lies now.
    pub(crate) fn place(&self, m: [f32; 2]) -> [f32; 2] {
        match self {
            Stage::Uniform { sigma, length } => [m[0] * sigma, m[1] * length * sigma],
            Stage::Profile {
                length,
                sigma,
                cumulative,
            } => {
                let (i, f) = cell(m[1]);
                let s = lerp(sigma[i], sigma[i + 1], f);
                // Y is the integral of the piecewise-linear σ: exact within the sample.
                let h = 1.0 / (SAMPLES - 1) as f32;
                let y = cumulative[i] + h * f * (sigma[i] + 0.5 * f * (sigma[i + 1] - sigma[i]));
                [m[0] * s, y * length]
            }
        }
    }

    /// The material coordinates of the tissue now at `p`; `None` outside the blade's
    /// length at this stage.
    pub(crate) fn material(&self, p: [f32; 2]) -> Option<[f32; 2]> {
        match self {
            Stage::Uniform { sigma, length } => {
                let v = p[1] / (length * sigma);
                (0.0..=1.0).contains(&v).then(|| [p[0] / sigma, v])
            }
            Stage::Profile {
                length,
                sigma,
                cumulative,
            } => {
                let y = p[1] / length;
                let last = *cumulative.last()?;
                if !(0.0..=last).contains(&y) {
                    return None;
                }
                // The sample whose interval holds y, then Y's quadratic solved in it.
                let i = cumulative
                    .partition_point(|&c| c <= y)
                    .clamp(1, SAMPLES - 1)
                    - 1;
                let (s0, s1) = (sigma[i], sigma[i + 1]);
                let h = 1.0 / (SAMPLES - 1) as f32;
                let dy = (y - cumulative[i]) / h;
                // dy = s0·f + (s1 − s0)·f²/2, f ∈ [0, 1].
                let a = 0.5 * (s1 - s0);
                let f = if a.abs() < 1e-7 * s0 {
                    dy / s0
                } else {
                    (-s0 + (s0 * s0 + 4.0 * a * dy).max(0.0).sqrt()) / (2.0 * a)
                };
                let f = f.clamp(0.0, 1.0);
                let v = (i as f32 + f) * h;
                Some([p[0] / lerp(s0, s1, f), v.clamp(0.0, 1.0)])
            }
        }
    }

    /// The blade's extent now: its greatest half-width and its length.
    pub(crate) fn extent(&self, blade: &Blade) -> (f32, f32) {
        match self {
            Stage::Uniform { sigma, length } => (0.5 * blade.max_width() * sigma, length * sigma),
            Stage::Profile {
                length,
                sigma,
                cumulative,
            } => {
                let half = (0..SAMPLES)
                    .map(|i| 0.5 * sigma[i] * blade.width_at(i as f32 / (SAMPLES - 1) as f32))
                    .fold(0.0, f32::max);
                // Widths are linear between the blade's own samples, which may fall
                // between these: allow for the difference.
                (half * 1.01 + 1e-6, cumulative[SAMPLES - 1] * length)
            }
        }
    }
}

/// Whether material coordinates lie on the final blade.
pub(crate) fn on_blade(blade: &Blade, m: [f32; 2]) -> bool {
    (0.0..=1.0).contains(&m[1]) && m[0].abs() <= 0.5 * blade.width_at(m[1])
}

fn cell(v: f32) -> (usize, f32) {
    let t = v.clamp(0.0, 1.0) * (SAMPLES - 1) as f32;
    let i = (t as usize).min(SAMPLES - 2);
    (i, t - i as f32)
}

fn lerp(a: f32, b: f32, f: f32) -> f32 {
    a + (b - a) * f
}

/// r(v) by linear interpolation between uniform samples (one sample: constant).
fn sample(r: &[f32], v: f32) -> f32 {
    if r.len() == 1 {
        return r[0];
    }
    let t = v.clamp(0.0, 1.0) * (r.len() - 1) as f32;
    let i = (t as usize).min(r.len() - 2);
    lerp(r[i], r[i + 1], t - i as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blade() -> Blade {
        Blade::from_fn(2.0, 9, |v| 0.5 + 0.3 * v).unwrap()
    }

    #[test]
    fn material_coordinates_round_trip() {
        for growth in [Growth::Uniform, Growth::basipetal(), Growth::acropetal()] {
            for t in [0.0, 0.3, 1.0] {
                let s = Stage::new(&blade(), &growth, 0.1, t);
                for m in [[0.0, 0.0], [0.1, 0.25], [-0.2, 0.5], [0.05, 0.999]] {
                    let p = s.place(m);
                    let back = s.material(p).unwrap();
                    assert!(
                        (back[0] - m[0]).abs() < 1e-4 && (back[1] - m[1]).abs() < 1e-4,
                        "{growth:?} t {t}: {m:?} → {p:?} → {back:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_final_stage_is_the_blade_and_faster_parts_start_smaller() {
        let s = Stage::new(&blade(), &Growth::basipetal(), 0.1, 1.0);
        let p = s.place([0.1, 0.5]);
        assert!(
            (p[0] - 0.1).abs() < 1e-5 && (p[1] - 1.0).abs() < 1e-4,
            "{p:?}"
        );
        // Early on, the fast-growing base holds less of the blade's length than the tip.
        let s = Stage::new(&blade(), &Growth::basipetal(), 0.1, 0.0);
        let mid = s.place([0.0, 0.5])[1];
        let tip = s.place([0.0, 1.0])[1];
        assert!(mid < 0.5 * tip, "base half {mid} of {tip}");
    }

    #[test]
    fn bad_profiles_are_errors() {
        assert!(Growth::Profile(vec![]).validate().is_err());
        assert!(Growth::Profile(vec![1.0, 0.0]).validate().is_err());
        assert!(Growth::Profile(vec![f32::NAN]).validate().is_err());
        assert!(Growth::basipetal().validate().is_ok());
    }
}
