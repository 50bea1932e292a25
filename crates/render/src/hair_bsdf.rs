//! Hair shading (thesis §7.4): "a slightly modified Kajiya model that accounts for
//! backscattering, similar to the model proposed by Goldman". A hair is a thin cylinder
//! of unit tangent `T`; angles θ are measured from `T`, and every direction points away
//! from the hair.
//!
//! * Diffuse (Kajiya & Kay 1989, §3.2): a Lambertian cylinder reflects in proportion to
//!   sin θi, which here is the projected-width factor |sin θi| the integrator multiplies
//!   by (the role cos θ plays on surfaces); the scattering function itself is constant.
//! * Specular (Kajiya & Kay 1989): light leaves on the cone of mirror directions,
//!   θo = π − θi; the lobe is `max(0, sin θi sin θo − cos θi cos θo)^p`, the cosine of the
//!   angle between ωo and that cone (Kajiya and Kay's `(T·L)(T·E) + sin(T,L) sin(T,E)` with
//!   both directions pointing away from the hair).
//! * Backscattering (Goldman 1997, "Fake fur rendering", §4): with κ = `backscatter`,
//!   `f = (1 + κ)/2 · f_reflect + (1 − κ)/2 · f_transmit`, where light is reflected when ωi
//!   lies on the viewer's side of the plane through `T` perpendicular to ωo's component
//!   normal to the hair, and transmitted when it lies behind it. κ = 1 sends everything
//!   back towards the light, κ = −1 everything forward.
//!
//! # Normalization
//!
//! Write ωi = cos θ T + sin θ (cos φ n + sin φ b) with n the normal component of ωo, so the
//! reflect half is cos φ > 0; dω = sin θ dθ dφ. Let `w = 1 + κ sgn(cos φ)` (sgn 0 = 0), so
//! that ∫₀^{2π} w dφ = π(1 + κ) + π(1 − κ) = 2π whatever κ. Then
//!
//! * diffuse `f_d = Kd · w / π²`: its albedo is
//!   ∫ f_d |sin θ| dω = Kd/π² · ∫₀^{2π} w dφ · ∫₀^π sin² θ dθ = Kd/π² · 2π · π/2 = **Kd**
//!   exactly, for every ωo and every κ (a white diffuse hair passes the furnace test);
//! * specular `f_s = Ks · w / (2π C_p) · max(0, cos β)^p` with β = θi − (π − θo) and
//!   C_p = ∫_{−π/2}^{π/2} cos^p β dβ = √π Γ((p+1)/2) / Γ(p/2 + 1): its albedo is
//!   Ks/(2π C_p) · 2π · ∫ cos^p β sin² θi dθi ≤ Ks (sin² ≤ 1 and the range of β is at most
//!   (−π/2, π/2)), approaching Ks (p+1)/(p+2) for ωo perpendicular to the hair.
//!
//! Kd + Ks is scaled down per channel where it exceeds 1 ([`HairParams::new`]), so the
//! albedo never exceeds 1. Both terms are symmetric in (ωi, ωo) (w depends on the sign of
//! ωi⊥·ωo⊥, β on θi + θo), so the model is reciprocal.
//!
//! # Sampling
//!
//! A lobe is chosen by the luminances of Kd and Ks, then a side by (1 ± κ)/2 and φ
//! uniformly within it (exactly the φ-dependence w of both lobes). The diffuse lobe
//! samples cos θ from the semicircle density (2/π) sin θ, the x coordinate of a uniform
//! point on the unit disc, which makes its solid-angle pdf `w sin θ / π²` proportional to
//! f_d |sin θ| (f/pdf = Kd exactly). The specular lobe samples β from a Cauchy density of
//! width 1/√(p+1) truncated to the valid range: not exact, but its tails are heavier than
//! cos^p's, so f/pdf stays bounded.

use crate::math::{Vec2, Vec3, concentric_disc, luminance};
use std::f32::consts::{FRAC_PI_2, PI, TAU};

/// The parameters of the `hair` shade node (thesis §7.4), after clamping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairParams {
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Kajiya–Kay's specular exponent p.
    pub power: f32,
    /// Goldman's κ in [−1, 1].
    pub backscatter: f32,
    /// Which model hairs shade with (the `hair` node's `model`).
    pub model: HairModel,
}

/// The `hair` node's `model`: 0, this module's Kajiya–Kay with backscatter (the
/// default), or 1, Chiang et al. 2016 ([`crate::hair_chiang`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum HairModel {
    #[default]
    KajiyaKay,
    Chiang(crate::hair_chiang::ChiangParams),
}

impl HairParams {
    /// Clamps colours to ≥ 0 with diffuse + specular ≤ 1 per channel (scaled down as
    /// `Material::phong` does), the exponent to ≥ 0 and κ to [−1, 1].
    pub fn new(diffuse: Vec3, specular: Vec3, power: f32, backscatter: f32) -> HairParams {
        let (d, s) = (diffuse.max(Vec3::ZERO), specular.max(Vec3::ZERO));
        let k = Vec3::ONE / (d + s).max(Vec3::ONE);
        HairParams {
            diffuse: d * k,
            specular: s * k,
            power: if power.is_finite() {
                power.max(0.0)
            } else {
                0.0
            },
            backscatter: if backscatter.is_nan() {
                0.0
            } else {
                backscatter.clamp(-1.0, 1.0)
            },
            model: HairModel::KajiyaKay,
        }
    }

    /// The same colours, shaded by `model`.
    pub fn with_model(self, model: HairModel) -> HairParams {
        HairParams { model, ..self }
    }
}

/// A sampled direction: `f` is the scattering function (without the |sin θi| factor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairSample {
    pub wi: Vec3,
    pub f: Vec3,
    pub pdf: f32,
}

/// The hair BSDF at one shading point.
#[derive(Debug, Clone, Copy)]
pub struct HairBsdf {
    /// Unit tangent.
    t: Vec3,
    p: HairParams,
    /// 1 / (2π C_p).
    spec_norm: f32,
    /// The truncated Cauchy's width.
    width: f32,
    /// The probability of sampling the specular lobe.
    p_spec: f32,
}

impl HairBsdf {
    /// `tangent` need not be normalized (a zero one becomes +y).
    pub fn new(tangent: Vec3, params: HairParams) -> HairBsdf {
        let (ld, ls) = (luminance(params.diffuse), luminance(params.specular));
        HairBsdf {
            t: tangent.normalize_or(Vec3::Y),
            p: params,
            spec_norm: 1.0 / (TAU * cos_power_integral(params.power)),
            width: 1.0 / (params.power + 1.0).sqrt(),
            p_spec: if ld + ls > 0.0 { ls / (ld + ls) } else { 0.0 },
        }
    }

    pub fn params(&self) -> &HairParams {
        &self.p
    }

    /// |sin θ| of a direction: the hair's projected width seen from it, the factor the
    /// integrator weighs incident light by.
    pub fn sin_theta(&self, w: Vec3) -> f32 {
        (1.0 - self.t.dot(w).powi(2)).max(0.0).sqrt()
    }

    /// Goldman's side weight `1 + κ sgn(ωo⊥ · ωi⊥)`.
    fn side_weight(&self, wo: Vec3, wi: Vec3) -> f32 {
        let d = wo.dot(wi) - self.t.dot(wo) * self.t.dot(wi);
        let s = if d > 0.0 {
            1.0
        } else if d < 0.0 {
            -1.0
        } else {
            0.0
        };
        1.0 + self.p.backscatter * s
    }

    /// The range of β = θi − (π − θo) in which the specular lobe lives.
    fn beta_range(theta_o: f32) -> (f32, f32) {
        ((-FRAC_PI_2).max(theta_o - PI), FRAC_PI_2.min(theta_o))
    }

    /// The specular lobe's angular part, cos^p of the angle to the mirror cone.
    fn cone(&self, wo: Vec3, wi: Vec3) -> f32 {
        let c = self.sin_theta(wi) * self.sin_theta(wo) - self.t.dot(wi) * self.t.dot(wo);
        if c <= 0.0 { 0.0 } else { c.powf(self.p.power) }
    }

    /// The scattering function f(ωo, ωi) (Kajiya–Kay with Goldman's κ, normalized as the
    /// module documentation derives).
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let w = self.side_weight(wo, wi);
        let diffuse = self.p.diffuse * (w / (PI * PI));
        if self.p.specular == Vec3::ZERO {
            return diffuse;
        }
        diffuse + self.p.specular * (w * self.spec_norm * self.cone(wo, wi))
    }

    /// The density of [`Self::sample`] over the sphere (solid angle).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let w = self.side_weight(wo, wi);
        let sin_i = self.sin_theta(wi);
        let diffuse = w * sin_i / (PI * PI);
        if self.p_spec <= 0.0 {
            return diffuse;
        }
        let theta_o = self.t.dot(wo).clamp(-1.0, 1.0).acos();
        let theta_i = self.t.dot(wi).clamp(-1.0, 1.0).acos();
        let beta = theta_i - (PI - theta_o);
        let (a, b) = Self::beta_range(theta_o);
        let spec = if beta >= a && beta <= b {
            self.cauchy_pdf(beta, a, b) * w / (TAU * sin_i.max(1e-6))
        } else {
            0.0
        };
        (1.0 - self.p_spec) * diffuse + self.p_spec * spec
    }

    fn cauchy_pdf(&self, beta: f32, a: f32, b: f32) -> f32 {
        let s = self.width;
        let mass = (b / s).atan() - (a / s).atan();
        if mass <= 0.0 {
            return 0.0;
        }
        1.0 / (s * (1.0 + (beta / s).powi(2)) * mass)
    }

    /// A direction from `u_lobe` (lobe, side and azimuth, by successive rescaling) and `u`
    /// (the polar angle), with f and the pdf of [`Self::pdf`].
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<HairSample> {
        if self.p.diffuse == Vec3::ZERO && self.p.specular == Vec3::ZERO {
            return None;
        }
        let specular = u_lobe < self.p_spec;
        let u1 = if specular {
            u_lobe / self.p_spec
        } else {
            (u_lobe - self.p_spec) / (1.0 - self.p_spec)
        };
        let reflect_p = 0.5 * (1.0 + self.p.backscatter);
        let reflect = u1 < reflect_p;
        let u2 = if reflect {
            u1 / reflect_p
        } else {
            (u1 - reflect_p) / (1.0 - reflect_p)
        };
        let phi = (u2.clamp(0.0, 1.0) - 0.5) * PI + if reflect { 0.0 } else { PI };
        let cos_t = if specular {
            let theta_o = self.t.dot(wo).clamp(-1.0, 1.0).acos();
            let (a, b) = Self::beta_range(theta_o);
            let s = self.width;
            let (ta, tb) = ((a / s).atan(), (b / s).atan());
            let beta = (s * (ta + u.x * (tb - ta)).tan()).clamp(a, b);
            (PI - theta_o + beta).cos()
        } else {
            concentric_disc(u).x
        };
        let (n, b) = self.normal_frame(wo);
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let wi = (self.t * cos_t + (n * phi.cos() + b * phi.sin()) * sin_t).normalize_or_zero();
        let pdf = self.pdf(wo, wi);
        (pdf > 0.0 && wi != Vec3::ZERO).then(|| HairSample {
            wi,
            f: self.eval(wo, wi),
            pdf,
        })
    }

    /// ωo's unit component normal to the hair (any normal where ωo runs along it) and the
    /// binormal T × n.
    fn normal_frame(&self, wo: Vec3) -> (Vec3, Vec3) {
        let n = (wo - self.t * self.t.dot(wo))
            .try_normalize()
            .unwrap_or_else(|| self.t.any_orthonormal_vector());
        (n, self.t.cross(n))
    }
}

/// C_p = ∫_{−π/2}^{π/2} cos^p β dβ = √π Γ((p+1)/2) / Γ(p/2 + 1) (C_0 = π, C_1 = 2,
/// C_2 = π/2).
pub fn cos_power_integral(p: f32) -> f32 {
    let p = p.max(0.0) as f64;
    let ln = 0.5 * std::f64::consts::PI.ln() + ln_gamma(0.5 * (p + 1.0)) - ln_gamma(0.5 * p + 1.0);
    ln.exp() as f32
}

/// ln Γ(x) for x > 0: the recurrence Γ(x) = Γ(x + 1)/x up to x ≥ 8, then Stirling's
/// series to the x⁻⁵ term (error below 1e-10 there).
fn ln_gamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < 8.0 {
        shift -= x.ln();
        x += 1.0;
    }
    let inv = 1.0 / x;
    let inv2 = inv * inv;
    let series = inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 / 1260.0));
    shift + (x - 0.5) * x.ln() - x + 0.5 * (std::f64::consts::TAU).ln() + series
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_sampling::{sobol as r, sphere, tangent};

    fn white(kappa: f32) -> HairBsdf {
        HairBsdf::new(
            tangent(),
            HairParams::new(Vec3::ONE, Vec3::ZERO, 0.0, kappa),
        )
    }

    fn shiny(kappa: f32) -> HairBsdf {
        HairBsdf::new(
            tangent(),
            HairParams::new(Vec3::splat(0.6), Vec3::splat(0.4), 40.0, kappa),
        )
    }

    /// ∫ f |sin θi| dω, by uniform sphere sampling (independent of the BSDF's sampler).
    fn albedo(b: &HairBsdf, wo: Vec3, n: u32) -> f64 {
        let mut sum = 0.0f64;
        for i in 0..n {
            let wi = sphere(r(i, 0, 1), r(i, 1, 1));
            sum += (b.eval(wo, wi).x * b.sin_theta(wi)) as f64;
        }
        sum * 4.0 * std::f64::consts::PI / n as f64
    }

    #[test]
    fn cos_power_integrals() {
        assert!((cos_power_integral(0.0) - PI).abs() < 1e-5);
        assert!((cos_power_integral(1.0) - 2.0).abs() < 1e-5);
        assert!((cos_power_integral(2.0) - FRAC_PI_2).abs() < 1e-5);
        // Against a midpoint sum for p = 40.
        let n = 20000;
        let h = PI / n as f32;
        let sum: f32 = (0..n)
            .map(|i| (-FRAC_PI_2 + (i as f32 + 0.5) * h).cos().powf(40.0) * h)
            .sum();
        assert!((cos_power_integral(40.0) - sum).abs() < 1e-4 * sum);
    }

    /// White furnace: a white diffuse hair gives back all it receives for any κ (within
    /// 2 %), and a shiny one at most 1, from any direction.
    #[test]
    fn white_furnace() {
        for k in 0..8 {
            let wo = sphere(r(k, 0, 9), r(k, 1, 9));
            for kappa in [0.0, 0.3, -0.7] {
                let a = albedo(&white(kappa), wo, 1 << 16);
                assert!((a - 1.0).abs() < 0.02, "κ {kappa}: albedo {a}");
                let a = albedo(&shiny(kappa), wo, 1 << 16);
                assert!(a < 1.0 + 0.02, "shiny κ {kappa}: albedo {a}");
            }
        }
        // Perpendicular to the hair the specular lobe is nearly all there: 0.6 + 0.4·41/42.
        let t = tangent();
        let wo = t.any_orthonormal_vector();
        let a = albedo(&shiny(0.0), wo, 1 << 18);
        assert!((a - (0.6 + 0.4 * 41.0 / 42.0)).abs() < 0.02, "{a}");
    }

    #[test]
    fn reciprocal() {
        for kappa in [0.0, 0.5, -1.0] {
            let b = shiny(kappa);
            for i in 0..500 {
                let wo = sphere(r(i, 0, 3), r(i, 1, 3));
                let wi = sphere(r(i, 2, 3), r(i, 3, 3));
                let (x, y) = (b.eval(wo, wi), b.eval(wi, wo));
                assert!((x - y).abs().max_element() <= 1e-5 * x.max_element().max(1.0));
            }
        }
    }

    /// Backscatter sends light back towards its source for κ > 0, forward for κ < 0.
    #[test]
    fn backscatter_picks_the_side() {
        let t = tangent();
        let n = t.any_orthonormal_vector();
        let (wo, back, forward) = (n, (n + 0.3 * t).normalize(), (-n + 0.3 * t).normalize());
        let b = white(0.6);
        assert!(b.eval(wo, back).x > 3.0 * b.eval(wo, forward).x);
        let b = white(-0.6);
        assert!(b.eval(wo, back).x < b.eval(wo, forward).x / 3.0);
    }

    #[test]
    fn pdf_integrates_to_one() {
        for b in [white(0.0), white(0.8), shiny(0.3), shiny(-0.5)] {
            for k in 0..4 {
                let wo = sphere(r(k, 0, 11), r(k, 1, 11));
                let n = 1 << 18;
                let mut sum = 0.0f64;
                for i in 0..n {
                    let wi = sphere(r(i, 0, 12 + k), r(i, 1, 12 + k));
                    sum += b.pdf(wo, wi) as f64;
                }
                let total = sum * 4.0 * std::f64::consts::PI / n as f64;
                assert!((total - 1.0).abs() < 0.02, "{total}");
            }
        }
    }

    /// Samples carry eval and pdf of their direction, and f |sin θ| / pdf averages to the
    /// albedo found by uniform sampling.
    #[test]
    fn samples_match_eval_and_pdf() {
        for b in [white(0.0), white(-0.4), shiny(0.3)] {
            let wo = sphere(0.3, 0.7);
            let n = 1 << 16;
            let mut sum = 0.0f64;
            for i in 0..n {
                let Some(s) = b.sample(wo, r(i, 0, 5), Vec2::new(r(i, 1, 5), r(i, 2, 5))) else {
                    continue;
                };
                assert!((s.wi.length() - 1.0).abs() < 1e-4);
                let (f, pdf) = (b.eval(wo, s.wi), b.pdf(wo, s.wi));
                assert!((s.f - f).abs().max_element() <= 1e-5 * f.max_element().max(1.0));
                assert!((s.pdf - pdf).abs() <= 1e-4 * pdf);
                sum += (s.f.x * b.sin_theta(s.wi) / s.pdf) as f64;
            }
            let est = sum / n as f64;
            let want = albedo(&b, wo, 1 << 18);
            assert!((est - want).abs() < 0.02 * want, "{est} vs {want}");
        }
        // The diffuse lobe is sampled exactly: f |sin θ| / pdf is the colour.
        let b = white(0.2);
        let s = b
            .sample(sphere(0.1, 0.2), 0.4, Vec2::new(0.3, 0.8))
            .unwrap();
        assert!((s.f.x * b.sin_theta(s.wi) / s.pdf - 1.0).abs() < 1e-4);
    }
}
