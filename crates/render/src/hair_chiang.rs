//! The physically based hair BSDF of Chiang, Bitterli, Tappan & Burley 2016, "A
//! Practical and Controllable Hair and Fur Model for Production Path Tracing" (the
//! `hair` node's `model = 1`; [`crate::hair_bsdf`] is the thesis's Kajiya–Kay model).
//!
//! A hair is a dielectric cylinder (index η) whose interior absorbs with coefficient
//! σ_a. Light leaving after p internal segments (p = 0 reflection R, 1 TT, 2 TRT, and
//! p ≥ 3 summed as one residual lobe, p_max = 3) is
//!
//! `f(ωo, ωi) = Σ_p M_p(θo, θi) A_p(θo, h) N_p(φ, h) / cos θi`
//!
//! # Frame and measure
//!
//! θ is the longitudinal angle from the normal plane, sin θ = ω·T with T the unit tangent
//! (from the segment's first point to its second, root to tip). Azimuths are measured in
//! the normal plane from n_o (ωo's normal component) towards b = T × n_o, so φ_o = 0 and
//! φ = φ_i. The integrator weighs incident light by |sin∠(ω, T)| = cos θi
//! ([`ChiangBsdf::sin_theta`], the same factor as for the Kajiya–Kay hair), and
//! dω = cos θ dθ dφ; dividing by cos θi makes the directional albedo
//! `∫ f cos θi dω = Σ_p A_p` since M_p and N_p are normalized (below).
//!
//! # Choices
//!
//! * **Near field in azimuth, far field in θ** (as the paper): N_p depends on the
//!   offset h ∈ [−1, 1] across the hair where the ray entered, and M_p is d'Eon et al.'s
//!   2011 far-field longitudinal lobe. h comes from the hit: [`offset`] is where the
//!   ray met the cylinder along b, in radii (h = sin γ_o, γ_o the angle of incidence in
//!   the normal plane), so a hair's highlights move across its width as in reality;
//!   nothing is averaged over h.
//! * **M_p** (d'Eon et al. 2011, which the paper adopts): a von Mises–Fisher lobe on
//!   the sphere marginalized over azimuth, `M = csch(1/v)/(2v) · exp(−sin θi sin θo'/v)
//!   · I₀(cos θi cos θo'/v)`, normalized so ∫ M cos θi dθi = 1, evaluated in log space.
//!   θo' is θo tilted by the cuticle scales (α): −2α for R, +α for TT, +4α for TRT,
//!   untilted for the residual. Variances (the paper's longitudinal roughness
//!   mapping): `v = (0.726 β_m + 0.812 β_m² + 3.7 β_m²⁰)²` for R, v/4 for TT and 4v for
//!   TRT and the residual (Marschner's widths β, β/2, 2β).
//! * **N_p** (the paper's azimuthal lobe and roughness mapping): the logistic of scale
//!   `s = √(π/8) (0.265 β_n + 1.194 β_n² + 5.372 β_n²²)` trimmed to (−π, π) about the
//!   exit azimuth `Φ(p, h) = 2γ_o − 2pγ_t + pπ` (in this frame's orientation; R leaves
//!   at 2γ_o), sin γ_t = h/η' with Bravais' index η' = √(η² − sin² θo)/cos θo. The
//!   residual is uniform, 1/(2π).
//! * **A_p** (Marschner et al. 2003's attenuation, as the paper uses it): Fresnel f at
//!   cos θo cos γo (the true angle of incidence, real η), one internal chord's
//!   transmittance `T = exp(−σ_a · 2 cos γ_t / cos θ_t)` (in radii, sin θ_t =
//!   sin θo / η), A₀ = f, A₁ = (1 − f)² T, A₂ = A₁ f T, and the residual
//!   A₃ = A₂ f T / (1 − f T). With σ_a = 0, Σ A_p = 1 exactly (a white hair loses no
//!   energy), for every h.
//! * **σ_a from a colour** (§4.2): `σ_a = (ln C / (5.969 − 0.215 β_n + 2.532 β_n²
//!   − 10.73 β_n³ + 5.574 β_n⁴ + 0.245 β_n⁵))²`, so a user gives the hair's colour as for
//!   the other shaders.
//!
//! # Sampling (the paper's importance sampling)
//!
//! p is picked in proportion to the channel mean of A_p, θi from the vMF whose marginal
//! is M_p (d'Eon's closed form, exact), φ from the trimmed logistic (exact, by its
//! inverse CDF) or uniformly for the residual. The pdf is `Σ_p w_p M_p N_p` over solid
//! angle, and for a white hair f cos θi / pdf = 1 exactly.
//!
//! # Reciprocity
//!
//! The model is not reciprocal: A_p and Φ depend on ωo and h only, and the scale tilt
//! moves θo but not θi. Only its α = 0 longitudinal lobes are symmetric, which the tests
//! check.

use crate::hair_bsdf::HairSample;
use crate::math::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// The lobes computed explicitly (R, TT, TRT); the residual is the fourth.
const P_MAX: usize = 3;

/// The model's parameters: absorption, roughness, index and scale tilt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChiangParams {
    /// The colour σ_a was made from (for the integrator's ambient mode).
    pub color: Vec3,
    /// Absorption per unit hair radius.
    pub sigma_a: Vec3,
    /// Longitudinal roughness β_m in (0, 1].
    pub beta_m: f32,
    /// Azimuthal roughness β_n in (0, 1].
    pub beta_n: f32,
    /// Index of refraction of the hair's interior (> 1).
    pub eta: f32,
    /// The cuticle scales' tilt α, radians.
    pub alpha: f32,
}

impl ChiangParams {
    /// The `hair` node's model 1: the colour (clamped to [0, 1]) mapped to σ_a by
    /// [`sigma_a_from_color`], `roughness` as both β_m and β_n (clamped to [0.01, 1]),
    /// `eta` (at least 1.0001) and `tilt_degrees` (α, clamped to ±30°).
    pub fn from_color(color: Vec3, roughness: f32, eta: f32, tilt_degrees: f32) -> Self {
        let color = color.clamp(Vec3::ZERO, Vec3::ONE);
        let beta = finite_or(roughness, 0.3).clamp(0.01, 1.0);
        ChiangParams {
            color,
            sigma_a: sigma_a_from_color(color, beta),
            beta_m: beta,
            beta_n: beta,
            eta: finite_or(eta, 1.55).max(1.0001),
            alpha: finite_or(tilt_degrees, 2.0).clamp(-30.0, 30.0).to_radians(),
        }
    }
}

fn finite_or(x: f32, default: f32) -> f32 {
    if x.is_finite() { x } else { default }
}

/// Chiang et al.'s §4.2 mapping of a hair colour to the absorption that gives
/// it, for azimuthal roughness β_n. Colours are clamped to [10⁻⁴, 1] (black would need
/// infinite absorption).
pub fn sigma_a_from_color(color: Vec3, beta_n: f32) -> Vec3 {
    let b = beta_n;
    let d = 5.969 - 0.215 * b + 2.532 * b.powi(2) - 10.73 * b.powi(3)
        + 5.574 * b.powi(4)
        + 0.245 * b.powi(5);
    let c = color.clamp(Vec3::splat(1e-4), Vec3::ONE);
    let l = Vec3::new(c.x.ln(), c.y.ln(), c.z.ln()) / d;
    l * l
}

/// Chiang's h for a hit at `p` on a hair of axis point `axis`, unit tangent `tangent`
/// and `radius`, seen from `wo`: the hit's offset along b = T × n_o in radii, the frame
/// [`ChiangBsdf`] measures azimuths in.
pub fn offset(tangent: Vec3, axis: Vec3, radius: f32, p: Vec3, wo: Vec3) -> f32 {
    let (_, b) = normal_frame(tangent, wo);
    if radius > 0.0 {
        ((p - axis).dot(b) / radius).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// ωo's unit component normal to the hair (any normal where ωo runs along it) and
/// b = T × n_o.
fn normal_frame(t: Vec3, wo: Vec3) -> (Vec3, Vec3) {
    let n = (wo - t * t.dot(wo))
        .try_normalize()
        .unwrap_or_else(|| t.any_orthonormal_vector());
    (n, t.cross(n))
}

/// What depends on ωo: the frame, θo, the attenuations and the lobe weights.
struct Outgoing {
    n: Vec3,
    b: Vec3,
    sin_o: f32,
    cos_o: f32,
    /// Φ(p, h) for p < p_max.
    phi: [f32; P_MAX],
    a: [Vec3; P_MAX + 1],
    /// The probabilities of sampling each lobe (channel means of A_p, normalized).
    w: [f32; P_MAX + 1],
}

/// The BSDF at one shading point: a tangent, an offset h and the parameters.
#[derive(Debug, Clone, Copy)]
pub struct ChiangBsdf {
    t: Vec3,
    h: f32,
    p: ChiangParams,
    /// Longitudinal variances per lobe.
    v: [f32; P_MAX + 1],
    /// The logistic's scale.
    s: f32,
}

impl ChiangBsdf {
    /// `tangent` need not be normalized (a zero one becomes +y); `h` is clamped to
    /// [−1, 1].
    pub fn new(tangent: Vec3, h: f32, params: ChiangParams) -> ChiangBsdf {
        let bm = params.beta_m;
        let v = (0.726 * bm + 0.812 * bm * bm + 3.7 * bm.powi(20)).powi(2);
        let bn = params.beta_n;
        let s = (PI / 8.0).sqrt() * (0.265 * bn + 1.194 * bn * bn + 5.372 * bn.powi(22));
        ChiangBsdf {
            t: tangent.normalize_or(Vec3::Y),
            h: finite_or(h, 0.0).clamp(-1.0, 1.0),
            p: params,
            v: [v, 0.25 * v, 4.0 * v, 4.0 * v],
            s,
        }
    }

    pub fn params(&self) -> &ChiangParams {
        &self.p
    }

    /// cos θ of a direction (|sin| of its angle to the tangent): the projected width the
    /// integrator weighs incident light by.
    pub fn sin_theta(&self, w: Vec3) -> f32 {
        (1.0 - self.t.dot(w).powi(2)).max(0.0).sqrt()
    }

    /// The frame, A_p, Φ and the lobe weights for `wo`.
    fn outgoing(&self, wo: Vec3) -> Outgoing {
        let (n, b) = normal_frame(self.t, wo);
        let sin_o = self.t.dot(wo).clamp(-1.0, 1.0);
        let cos_o = (1.0 - sin_o * sin_o).max(0.0).sqrt();
        let eta = self.p.eta;
        // Bravais' index for the projection onto the normal plane.
        let eta_p = (eta * eta - sin_o * sin_o).sqrt() / cos_o.max(1e-4);
        let h = self.h;
        let gamma_o = h.asin();
        let sin_gt = h / eta_p;
        let gamma_t = sin_gt.asin();
        let cos_gt = (1.0 - sin_gt * sin_gt).max(0.0).sqrt();
        let sin_t = sin_o / eta;
        let cos_t = (1.0 - sin_t * sin_t).max(1e-8).sqrt();
        let tr = exp3(-self.p.sigma_a * (2.0 * cos_gt / cos_t));
        let f = fresnel(cos_o * (1.0 - h * h).max(0.0).sqrt(), eta);
        let a0 = Vec3::splat(f);
        let a1 = (1.0 - f) * (1.0 - f) * tr;
        let a2 = a1 * f * tr;
        let ft = f * tr;
        let a3 = a2 * ft / (Vec3::ONE - ft).max(Vec3::splat(1e-6));
        let a = [a0, a1, a2, a3];
        let means = a.map(|x| x.element_sum() / 3.0);
        let total: f32 = means.iter().sum();
        let w = if total > 0.0 {
            means.map(|m| m / total)
        } else {
            [0.0; P_MAX + 1]
        };
        let phi = [0, 1, 2].map(|p| {
            let p = p as f32;
            2.0 * gamma_o - 2.0 * p * gamma_t + p * PI
        });
        Outgoing {
            n,
            b,
            sin_o,
            cos_o,
            phi,
            a,
            w,
        }
    }

    /// θo tilted for lobe p by the cuticle scales: (sin θo', |cos θo'|).
    fn tilted(&self, o: &Outgoing, p: usize) -> (f32, f32) {
        let d = self.p.alpha * [-2.0, 1.0, 4.0, 0.0][p];
        let (sd, cd) = d.sin_cos();
        (
            o.sin_o * cd + o.cos_o * sd,
            (o.cos_o * cd - o.sin_o * sd).abs(),
        )
    }

    /// M_p (θi) · A_p · N_p (φ) summed (the caller divides by cos θi), and the pdf
    /// Σ w_p M_p N_p, at the direction (sin θi, cos θi, φ).
    fn lobes(&self, o: &Outgoing, sin_i: f32, cos_i: f32, phi: f32) -> (Vec3, f32) {
        let mut f = Vec3::ZERO;
        let mut pdf = 0.0;
        for p in 0..=P_MAX {
            let (so, co) = self.tilted(o, p);
            let m = longitudinal(sin_i, cos_i, so, co, self.v[p]);
            let n = if p < P_MAX {
                trimmed_logistic(wrap(phi - o.phi[p]), self.s)
            } else {
                1.0 / TAU
            };
            f += o.a[p] * (m * n);
            pdf += o.w[p] * m * n;
        }
        (f, pdf)
    }

    /// (sin θi, cos θi, φi) of `wi` in `o`'s frame.
    fn angles(&self, o: &Outgoing, wi: Vec3) -> (f32, f32, f32) {
        let sin_i = self.t.dot(wi).clamp(-1.0, 1.0);
        let cos_i = (1.0 - sin_i * sin_i).max(0.0).sqrt();
        (sin_i, cos_i, wi.dot(o.b).atan2(wi.dot(o.n)))
    }

    /// The scattering function f(ωo, ωi) = Σ M_p A_p N_p / cos θi (0 along the hair,
    /// where the integrator's cos θi factor vanishes).
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let o = self.outgoing(wo);
        let (sin_i, cos_i, phi) = self.angles(&o, wi);
        if cos_i < 1e-6 {
            return Vec3::ZERO;
        }
        self.lobes(&o, sin_i, cos_i, phi).0 / cos_i
    }

    /// The density of [`Self::sample`] over solid angle.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let o = self.outgoing(wo);
        let (sin_i, cos_i, phi) = self.angles(&o, wi);
        self.lobes(&o, sin_i, cos_i, phi).1
    }

    /// A direction, sampled as the paper does: `u_lobe` picks p and, rescaled, gives
    /// φ; `u` gives θi by the vMF whose marginal is M_p. f and pdf are those of
    /// [`Self::eval`] and [`Self::pdf`].
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<HairSample> {
        let o = self.outgoing(wo);
        let (p, uc) = pick(&o.w, u_lobe)?;
        let (so, co) = self.tilted(&o, p);
        let sin_i = sample_longitudinal(so, co, self.v[p], u);
        let cos_i = (1.0 - sin_i * sin_i).max(0.0).sqrt();
        let phi = if p < P_MAX {
            o.phi[p] + sample_trimmed_logistic(uc, self.s)
        } else {
            TAU * uc
        };
        let wi = (self.t * sin_i + (o.n * phi.cos() + o.b * phi.sin()) * cos_i).normalize_or_zero();
        if wi == Vec3::ZERO || cos_i < 1e-6 {
            return None;
        }
        let (sin_i, cos_i, phi) = self.angles(&o, wi);
        let (f, pdf) = self.lobes(&o, sin_i, cos_i, phi);
        (pdf > 0.0 && cos_i >= 1e-6).then(|| HairSample {
            wi,
            f: f / cos_i,
            pdf,
        })
    }
}

/// The lobe index for `u` by the weights `w`, and `u` rescaled within it.
fn pick(w: &[f32; P_MAX + 1], u: f32) -> Option<(usize, f32)> {
    let mut start = 0.0;
    let last = w.iter().rposition(|&x| x > 0.0)?;
    for (p, &wp) in w.iter().enumerate() {
        if wp > 0.0 && (u < start + wp || p == last) {
            return Some((p, ((u - start) / wp).clamp(0.0, 1.0 - f32::EPSILON)));
        }
        start += wp;
    }
    None
}

fn exp3(v: Vec3) -> Vec3 {
    Vec3::new(v.x.exp(), v.y.exp(), v.z.exp())
}

/// The unpolarized Fresnel reflectance of a dielectric of relative index `eta` for light
/// arriving from outside at `cos_i` to the normal.
fn fresnel(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (par * par + perp * perp)
}

/// d'Eon et al.'s longitudinal lobe M_p for variance `v`, in log
/// space: ln M = ln I₀(a) − b + ln(csch(1/v)/(2v)) with a = cos θi cos θo / v and
/// b = sin θi sin θo / v, ln csch(x) = ln 2 − x − ln(1 − e^{−2x}).
fn longitudinal(sin_i: f32, cos_i: f32, sin_o: f32, cos_o: f32, v: f32) -> f32 {
    let v = v as f64;
    let a = (cos_i as f64) * (cos_o as f64) / v;
    let b = (sin_i as f64) * (sin_o as f64) / v;
    let x = 1.0 / v;
    let ln_csch = std::f64::consts::LN_2 - x - (-(-2.0 * x).exp()).ln_1p();
    (ln_i0(a) - b + ln_csch - (2.0 * v).ln()).exp() as f32
}

/// ln I₀(x), x ≥ 0: the power series Σ (x²/4)^k / (k!)² below 12, the asymptotic
/// expansion e^x / √(2πx) · (1 + 1/(8x) + 9/(128x²) + 75/(1024x³)) above.
fn ln_i0(x: f64) -> f64 {
    if x > 12.0 {
        let r = 1.0 / x;
        return x - 0.5 * (std::f64::consts::TAU * x).ln()
            + (1.0 + r * (0.125 + r * (9.0 / 128.0 + r * 75.0 / 1024.0))).ln();
    }
    let q = 0.25 * x * x;
    let (mut term, mut sum) = (1.0f64, 1.0f64);
    for k in 1..60 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum.ln()
}

/// sin θi drawn from M_p: a direction from the vMF of concentration 1/v about the
/// mirror direction (longitude −θo), its cosine to the mean by the inverse CDF
/// `1 + v ln(u + (1 − u) e^{−2/v})` and the angle about it uniform; its longitude has
/// density M_p cos θi.
fn sample_longitudinal(sin_o: f32, cos_o: f32, v: f32, u: Vec2) -> f32 {
    let v = v as f64;
    let u0 = (u.x as f64).max(1e-7);
    let cos_psi = (1.0 + v * (u0 + (1.0 - u0) * (-2.0 / v).exp()).ln()).clamp(-1.0, 1.0);
    let sin_psi = (1.0 - cos_psi * cos_psi).max(0.0).sqrt();
    let cos_az = (std::f64::consts::TAU * u.y as f64).cos();
    (-cos_psi * sin_o as f64 + sin_psi * cos_az * cos_o as f64).clamp(-1.0, 1.0) as f32
}

/// φ wrapped into [−π, π].
fn wrap(phi: f32) -> f32 {
    let x = (phi + PI).rem_euclid(TAU) - PI;
    x.clamp(-PI, PI)
}

/// The logistic density of scale s, e^{−|x|/s} / (s (1 + e^{−|x|/s})²), trimmed to
/// (−π, π), the paper's azimuthal lobe.
fn trimmed_logistic(x: f32, s: f32) -> f32 {
    let e = (-x.abs() / s).exp();
    e / (s * (1.0 + e) * (1.0 + e)) / logistic_mass(s)
}

/// L(π) − L(−π) with L the logistic's CDF 1 / (1 + e^{−x/s}).
fn logistic_mass(s: f32) -> f32 {
    logistic_cdf(PI, s) - logistic_cdf(-PI, s)
}

fn logistic_cdf(x: f32, s: f32) -> f32 {
    1.0 / (1.0 + (-x / s).exp())
}

/// The inverse of the trimmed logistic's CDF: L(x) = L(−π) + u (L(π) − L(−π)).
fn sample_trimmed_logistic(u: f32, s: f32) -> f32 {
    let l = logistic_cdf(-PI, s) + u * logistic_mass(s);
    let l = l.clamp(1e-7, 1.0 - 1e-7);
    (-s * (1.0 / l - 1.0).ln()).clamp(-PI, PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_sampling::{sobol as r, sphere, tangent};

    fn bsdf(color: Vec3, roughness: f32, h: f32) -> ChiangBsdf {
        ChiangBsdf::new(
            tangent(),
            h,
            ChiangParams::from_color(color, roughness, 1.55, 2.0),
        )
    }

    /// ∫ f cos θi dω (cos θi = the integrator's |sin∠(ωi, T)|) by uniform sphere
    /// sampling, per channel.
    fn albedo(b: &ChiangBsdf, wo: Vec3, n: u32, seed: u32) -> Vec3 {
        let mut sum = [0.0f64; 3];
        for i in 0..n {
            let wi = sphere(r(i, 0, seed), r(i, 1, seed));
            let f = b.eval(wo, wi) * b.sin_theta(wi);
            for c in 0..3 {
                sum[c] += f[c] as f64;
            }
        }
        let k = 4.0 * std::f64::consts::PI / n as f64;
        Vec3::new(
            (sum[0] * k) as f32,
            (sum[1] * k) as f32,
            (sum[2] * k) as f32,
        )
    }

    fn directions() -> Vec<Vec3> {
        let t = tangent();
        let n = t.any_orthonormal_vector();
        let mut v: Vec<Vec3> = (0..5).map(|k| sphere(r(k, 0, 9), r(k, 1, 9))).collect();
        v.push(n);
        v.push((n + 2.0 * t).normalize());
        v
    }

    #[test]
    fn ln_i0_matches_the_series_and_the_asymptote() {
        // I₀(1) = 1.2660658777520082, I₀(10) = 2815.716628466254, I₀(30) = 7.816722978239774e11.
        assert!((ln_i0(1.0) - 1.2660658777520082f64.ln()).abs() < 1e-12);
        assert!((ln_i0(10.0) - 2815.716628466254f64.ln()).abs() < 1e-10);
        assert!((ln_i0(30.0) - 7.816722978239774e11f64.ln()).abs() < 1e-6);
        assert!((ln_i0(12.0) - ln_i0(12.000001)).abs() < 1e-5);
    }

    /// M_p is normalized: ∫ M cos θi dθi = 1, for narrow and wide lobes and grazing θo.
    #[test]
    fn longitudinal_lobe_is_normalized() {
        for v in [0.005, 0.02, 0.085, 1.3, 5.0] {
            for theta_o in [-1.2f32, 0.0, 0.4, 1.5] {
                let n = 20000;
                let dt = PI / n as f32;
                let sum: f32 = (0..n)
                    .map(|i| {
                        let t = -PI / 2.0 + (i as f32 + 0.5) * dt;
                        let (so, co) = theta_o.sin_cos();
                        longitudinal(t.sin(), t.cos(), so, co, v) * t.cos() * dt
                    })
                    .sum();
                assert!((sum - 1.0).abs() < 2e-3, "v {v} θo {theta_o}: {sum}");
            }
        }
    }

    #[test]
    fn trimmed_logistic_is_normalized_and_sampled_by_its_inverse() {
        for s in [0.05, 0.12, 0.6, 2.0] {
            let n = 20000;
            let dx = TAU / n as f32;
            let sum: f32 = (0..n)
                .map(|i| trimmed_logistic(-PI + (i as f32 + 0.5) * dx, s) * dx)
                .sum();
            assert!((sum - 1.0).abs() < 1e-3, "s {s}: {sum}");
            // The CDF at the sampled point is u.
            for u in [0.1f32, 0.5, 0.93] {
                let x = sample_trimmed_logistic(u, s);
                let cdf = (logistic_cdf(x, s) - logistic_cdf(-PI, s)) / logistic_mass(s);
                assert!((cdf - u).abs() < 1e-4, "s {s} u {u}: {cdf}");
            }
        }
    }

    /// With α = 0 the longitudinal lobe is symmetric in (θi, θo); the whole model is
    /// not reciprocal (A_p and Φ depend on ωo and h only, the tilt on θo only), so only
    /// this part is checked.
    #[test]
    fn untilted_longitudinal_lobe_is_symmetric() {
        for (ti, to) in [(0.3f32, -0.2f32), (1.1, 0.5), (-0.7, -0.1)] {
            let (si, ci) = ti.sin_cos();
            let (so, co) = to.sin_cos();
            let (x, y) = (
                longitudinal(si, ci, so, co, 0.08),
                longitudinal(so, co, si, ci, 0.08),
            );
            assert!((x - y).abs() <= 1e-5 * x.max(1e-6), "{x} {y}");
        }
    }

    /// With σ_a = 0, Σ A_p = 1 exactly, for every h and θo.
    #[test]
    fn white_attenuations_sum_to_one() {
        for h in [-0.99, -0.5, 0.0, 0.3, 0.9] {
            let b = bsdf(Vec3::ONE, 0.3, h);
            for wo in directions() {
                let sum: Vec3 = b.outgoing(wo).a.iter().sum();
                assert!((sum - Vec3::ONE).abs().max_element() < 1e-5, "{sum}");
            }
        }
    }

    /// White furnace: a white hair (σ_a = 0) reflects its directional albedo
    /// ∫ f cos θi dω within 3 % of 1, from several ωo and offsets, roughness 0.3 and 0.8;
    /// a coloured one less, most in the channel its colour lacks. (A single scattering
    /// returns more than the colour: §4.2's mapping is fitted to the colour of many
    /// scatterings in fur.)
    #[test]
    fn white_furnace() {
        for roughness in [0.3, 0.8] {
            let mut worst = 0.0f32;
            for h in [-0.7, 0.0, 0.45] {
                let b = bsdf(Vec3::ONE, roughness, h);
                for (k, wo) in directions().into_iter().enumerate() {
                    let a = albedo(&b, wo, 1 << 18, 20 + k as u32);
                    worst = worst.max((a.x - 1.0).abs());
                    assert!(
                        (a.x - 1.0).abs() < 0.03,
                        "β {roughness} h {h} ωo {wo}: albedo {a}"
                    );
                }
            }
            let b = bsdf(Vec3::new(0.6, 0.35, 0.15), roughness, 0.2);
            let a = albedo(&b, sphere(0.3, 0.7), 1 << 18, 7);
            eprintln!("β {roughness}: white albedo off 1 by {worst} at worst; coloured {a}");
            assert!(a.x < 0.995 && a.z < a.y && a.y < a.x, "{a}");
        }
    }

    /// The pdf integrates to 1 over the sphere within 3 %.
    #[test]
    fn pdf_integrates_to_one() {
        for (color, roughness, h) in [
            (Vec3::ONE, 0.3, 0.0),
            (Vec3::ONE, 0.8, -0.6),
            (Vec3::new(0.5, 0.3, 0.1), 0.3, 0.8),
        ] {
            let b = bsdf(color, roughness, h);
            for (k, wo) in directions().into_iter().enumerate().take(4) {
                let n = 1 << 18;
                let mut sum = 0.0f64;
                for i in 0..n {
                    let wi = sphere(r(i, 0, 40 + k as u32), r(i, 1, 40 + k as u32));
                    sum += b.pdf(wo, wi) as f64;
                }
                let total = sum * 4.0 * std::f64::consts::PI / n as f64;
                eprintln!("β {roughness} h {h}: ∫ pdf = {total}");
                assert!((total - 1.0).abs() < 0.03, "{total}");
            }
        }
    }

    /// Samples carry eval and pdf of their direction; f cos θi / pdf averages to the
    /// uniform-sphere albedo within 3 % (and is exactly 1 for a white hair).
    #[test]
    fn samples_match_eval_pdf_and_albedo() {
        for (color, roughness, h) in [
            (Vec3::ONE, 0.3, 0.1),
            (Vec3::new(0.7, 0.45, 0.2), 0.3, -0.4),
            (Vec3::new(0.7, 0.45, 0.2), 0.8, 0.6),
        ] {
            let b = bsdf(color, roughness, h);
            for wo in [sphere(0.3, 0.7), sphere(0.85, 0.1)] {
                let n = 1 << 16;
                let mut sum = 0.0f64;
                for i in 0..n {
                    let Some(s) = b.sample(wo, r(i, 0, 5), Vec2::new(r(i, 1, 5), r(i, 2, 5)))
                    else {
                        continue;
                    };
                    assert!((s.wi.length() - 1.0).abs() < 1e-4);
                    let (f, pdf) = (b.eval(wo, s.wi), b.pdf(wo, s.wi));
                    assert!((s.f - f).abs().max_element() <= 1e-4 * f.max_element().max(1.0));
                    assert!((s.pdf - pdf).abs() <= 1e-4 * pdf.max(1.0));
                    // Blue, the channel the colours absorb most.
                    let w = s.f.z * b.sin_theta(s.wi) / s.pdf;
                    if color == Vec3::ONE {
                        assert!((w - 1.0).abs() < 1e-3, "white weight {w}");
                    }
                    sum += w as f64;
                }
                let est = (sum / n as f64) as f32;
                let want = albedo(&b, wo, 1 << 18, 3).z;
                eprintln!("β {roughness} h {h}: sampled {est}, uniform {want}");
                assert!((est - want).abs() < 0.03 * want, "{est} vs {want}");
            }
        }
    }

    /// The colour mapping: white is no absorption, darker is more, and the result is
    /// finite for black.
    #[test]
    fn color_maps_to_absorption() {
        let s = sigma_a_from_color(Vec3::new(1.0, 0.5, 0.0), 0.3);
        assert_eq!(s.x, 0.0);
        assert!(s.y > 0.0 && s.z > s.y && s.z.is_finite(), "{s}");
    }

    /// h is the hit's offset along T × n_o in radii, and R leaves at 2γ_o towards it.
    #[test]
    fn offset_and_reflection_direction_agree() {
        let t = Vec3::Z;
        let wo = Vec3::X;
        // b = Z × X = Y; a hit at +Y half a radius across has h = 0.5.
        let h = offset(t, Vec3::ZERO, 2.0, Vec3::new(1.7, 1.0, 0.3), wo);
        assert!((h - 0.5).abs() < 1e-6);
        let b = ChiangBsdf::new(t, h, ChiangParams::from_color(Vec3::ONE, 0.3, 1.55, 0.0));
        let o = b.outgoing(wo);
        // The surface normal at the hit is (cos γ, sin γ); mirror of X about it: 2γ.
        assert!((o.phi[0] - 2.0 * 0.5f32.asin()).abs() < 1e-6);
        // Straight through the middle: TT leaves opposite ωo, TRT back towards it.
        let o = ChiangBsdf::new(t, 0.0, *b.params()).outgoing(wo);
        assert!((o.phi[1] - PI).abs() < 1e-6 && (o.phi[2] - TAU).abs() < 1e-6);
    }
}
