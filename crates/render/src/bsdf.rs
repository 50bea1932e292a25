//! Reflection models (thesis §3.2): Lambert and a normalized, energy-conserving Phong with
//! the parameters of the thesis's Fig. 4.8 (diffuse, specular, coefficient,
//! specular_scale; ambient for the `--ambient` comparison mode). Directions are in the
//! local shading frame (z = normal, on the side the light arrives from); both directions
//! point away from the surface.

use crate::math::{
    Vec2, Vec3, cosine_hemisphere, cosine_hemisphere_pdf, luminance, uniform_cone, uniform_cone_pdf,
};
use std::f32::consts::{FRAC_1_PI, TAU};

/// A material as the renderer uses it, resolved from a colour table entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Phong exponent ("coefficient").
    pub exponent: f32,
    pub ambient: Vec3,
    pub emission: Vec3,
    /// Probability that light passes straight through (1 − opacity).
    pub transparency: f32,
    /// A texture modulating the diffuse colour.
    pub texture: Option<u32>,
    /// Shadow rays pass the surface scaled by this (thesis §5.3.1, `shadow_scale`); `None`:
    /// it blocks them.
    pub shadow: Option<Vec3>,
    /// A shade tree (`RenderScene::trees`) that gives the BSDF at each shading point.
    pub tree: Option<u32>,
    /// The share of light a leaf lets straight through (transparency × translucency at
    /// cone angle 0): shadow rays pass it in path tracing.
    pub straight: f32,
    /// Diffuse (Lambertian) transmission, for exporters (the `transmission` node, a
    /// leaf's translucency × (1 − transparency)).
    pub transmission: Vec3,
    /// A leaf's whole transmittance (diffuse, fuzzy, straight): shadow rays pass it
    /// where no path tracing carries light through leaves (`--direct`, `--ambient`).
    pub translucent: Vec3,
    /// Hair shading parameters (a `hair` shade node, thesis §7.4); hairs whose material
    /// has none shade with its diffuse and specular colours (`RenderScene::hair_params`).
    pub hair: Option<crate::hair_bsdf::HairParams>,
}

impl Material {
    /// What the surface lets through to a shadow ray: its shadow shader's scale; else its
    /// transparency and, for a leaf, the light it lets straight through (with `path`
    /// tracing, which carries the diffusely transmitted light itself) or its whole
    /// transmittance (without).
    pub fn shadow_pass(&self, path: bool) -> Vec3 {
        if let Some(s) = self.shadow {
            return s;
        }
        let leaf = if path {
            Vec3::splat(self.straight)
        } else {
            self.translucent
        };
        Vec3::splat(self.transparency) + leaf * (1.0 - self.transparency)
    }

    /// How a hair with this material shades: its `hair` node's parameters, else its
    /// diffuse colour (and specular colour and exponent, where it has them) with no
    /// backscattering (κ = 0: Kajiya and Kay's model as published).
    pub fn hair_params(&self) -> crate::hair_bsdf::HairParams {
        self.hair.unwrap_or_else(|| {
            crate::hair_bsdf::HairParams::new(self.diffuse, self.specular, self.exponent, 0.0)
        })
    }

    pub fn lambert(diffuse: Vec3) -> Material {
        Material {
            diffuse,
            specular: Vec3::ZERO,
            exponent: 1.0,
            ambient: Vec3::ZERO,
            emission: Vec3::ZERO,
            transparency: 0.0,
            texture: None,
            shadow: None,
            tree: None,
            straight: 0.0,
            transmission: Vec3::ZERO,
            translucent: Vec3::ZERO,
            hair: None,
        }
    }

    /// Phong with `specular_scale` folded into the specular colour. Diffuse plus specular
    /// is scaled down per channel where it would exceed 1 (no energy from nowhere).
    pub fn phong(diffuse: Vec3, specular: Vec3, exponent: f32, specular_scale: f32) -> Material {
        let specular = specular * specular_scale;
        let total = diffuse + specular;
        let k = Vec3::new(
            1.0 / total.x.max(1.0),
            1.0 / total.y.max(1.0),
            1.0 / total.z.max(1.0),
        );
        Material {
            diffuse: diffuse * k,
            specular: specular * k,
            exponent: exponent.max(0.0),
            ..Material::lambert(Vec3::ZERO)
        }
    }
}

/// The BSDF at a shading point: the material with its texture applied. Lobes: Lambert
/// reflection (`diffuse`), normalized Phong (`specular`), Lambert transmission
/// (`transmission`), a fuzzy-translucency cone about the continuing ray direction
/// (`fuzzy`, thesis §5.3.2), and light passing straight through (`straight`, a delta lobe
/// the integrator takes as stochastic transparency). The leaf BDF (thesis Algorithm 3)
/// is [`Bsdf::leaf`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bsdf {
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub exponent: f32,
    /// Lambertian transmission into the other hemisphere (`transmission`, the leaf
    /// BDF's translucency).
    pub transmission: Vec3,
    /// The share of light gathered from the cone of half-angle acos(`cone_cos`) about
    /// the ray's continuing direction, behind the surface (fuzzy translucency).
    pub fuzzy: Vec3,
    pub cone_cos: f32,
    /// The probability that light passes straight through, unscattered (a leaf's
    /// transparency with cone angle 0).
    pub straight: f32,
    /// Paths that split here when this is the first surface they scatter at (the leaf
    /// BDF's `samples`).
    pub branches: u32,
}

impl Default for Bsdf {
    fn default() -> Bsdf {
        Bsdf {
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            exponent: 1.0,
            transmission: Vec3::ZERO,
            fuzzy: Vec3::ZERO,
            cone_cos: 1.0,
            straight: 0.0,
            branches: 1,
        }
    }
}

/// The appearance parameters of the leaf and petal shader (thesis Fig. 5.11), with the
/// diffuse colour of the side seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leaf {
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub specular_power: f32,
    pub value: f32,
    pub saturation: f32,
    pub translucency: f32,
    pub transparency: f32,
    /// Degrees.
    pub cone_angle: f32,
    pub samples: u32,
}

/// `adjust(saturation, value)` of Algorithm 3: the colour's HSV saturation and value
/// scaled by these factors (hue kept), clamped to [0, 1].
pub fn adjust(c: Vec3, saturation: f32, value: f32) -> Vec3 {
    Vec3::from(sprig_material::color::adjust_saturation_value(
        c.to_array(),
        saturation,
        value,
    ))
}

/// A leaf's reflection, specular, transmission and see-through shares.
struct Lobes {
    reflect: Vec3,
    specular: Vec3,
    transmit: Vec3,
    through: f32,
}

impl Leaf {
    /// Reflectance plus transmittance, per channel, before any rescaling (the most a
    /// surface can give back is 1).
    pub fn total(&self) -> Vec3 {
        let l = self.lobes();
        l.reflect + l.specular + l.transmit + Vec3::splat(l.through)
    }

    /// The lobes' shares before any rescaling.
    fn lobes(&self) -> Lobes {
        let (tl, tp) = self.shares();
        let diffuse = self.diffuse.clamp(Vec3::ZERO, Vec3::ONE);
        Lobes {
            reflect: adjust(diffuse, self.saturation, self.value) * (1.0 - tp),
            specular: self.specular.max(Vec3::ZERO),
            transmit: diffuse * (tl * (1.0 - tp)),
            through: tl * tp,
        }
    }

    fn shares(&self) -> (f32, f32) {
        (
            self.translucency.clamp(0.0, 1.0),
            self.transparency.clamp(0.0, 1.0),
        )
    }
}

/// A sampled direction with its BSDF value and pdf.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub wi: Vec3,
    pub f: Vec3,
    pub pdf: f32,
}

fn reflect(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

impl Bsdf {
    /// The leaf and petal BDF (thesis §5.5, Algorithm 3) as lobes. Light from the side
    /// seen (lines 4–6, 13): Lambert reflection of the diffuse colour adjusted in
    /// saturation and value, × (1 − transparency), plus normalized Phong of the specular
    /// colour (not scaled by transparency). Light from behind (lines 8, 14): Lambert
    /// transmission of the diffuse colour × translucency × (1 − transparency), no
    /// specular. Line 15: transparency × translucency gathered from the cone of
    /// `cone_angle` about the continuing ray, behind the surface (straight through when
    /// the angle is 0). Where the lobes would give back more than 1 they are scaled
    /// down together.
    pub fn leaf(l: &Leaf) -> Bsdf {
        let s = l.lobes();
        let total = s.reflect + s.specular + s.transmit + Vec3::splat(s.through);
        let k = 1.0 / total.max_element().max(1.0);
        let through = s.through * k;
        let cone = l.cone_angle.clamp(0.0, 90.0).to_radians();
        let fuzzy = cone > 1e-4;
        Bsdf {
            diffuse: s.reflect * k,
            specular: s.specular * k,
            exponent: l.specular_power.max(0.0),
            transmission: s.transmit * k,
            fuzzy: if fuzzy {
                Vec3::splat(through)
            } else {
                Vec3::ZERO
            },
            cone_cos: if fuzzy { cone.cos() } else { 1.0 },
            straight: if fuzzy { 0.0 } else { through },
            branches: l.samples.clamp(1, 64),
        }
    }

    /// `self` and `other` mixed by `w` (0: self).
    pub fn lerp(&self, other: &Bsdf, w: f32) -> Bsdf {
        let mix = |a: f32, b: f32| a + (b - a) * w;
        Bsdf {
            diffuse: self.diffuse.lerp(other.diffuse, w),
            specular: self.specular.lerp(other.specular, w),
            exponent: mix(self.exponent, other.exponent),
            transmission: self.transmission.lerp(other.transmission, w),
            fuzzy: self.fuzzy.lerp(other.fuzzy, w),
            cone_cos: if self.fuzzy == Vec3::ZERO {
                other.cone_cos
            } else if other.fuzzy == Vec3::ZERO {
                self.cone_cos
            } else {
                mix(self.cone_cos, other.cone_cos)
            },
            straight: mix(self.straight, other.straight),
            branches: self.branches.max(other.branches),
        }
    }

    /// The lobes' sampling weights (diffuse, specular, transmission, fuzzy) by luminance.
    #[inline]
    fn weights(&self) -> [f32; 4] {
        let lum = |c: Vec3| if c == Vec3::ZERO { 0.0 } else { luminance(c) };
        let w = [
            luminance(self.diffuse),
            lum(self.specular),
            lum(self.transmission),
            lum(self.fuzzy),
        ];
        let total: f32 = w.iter().sum();
        if total <= 0.0 {
            return [1.0, 0.0, 0.0, 0.0];
        }
        w.map(|x| x / total)
    }

    /// The fuzzy cone about the continuing direction −wo, below the surface: its
    /// density 1/Ω where `wi` lies in it.
    #[inline]
    fn cone_pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.fuzzy == Vec3::ZERO || wi.z >= 0.0 || (-wo).dot(wi) < self.cone_cos {
            return 0.0;
        }
        uniform_cone_pdf(self.cone_cos)
    }

    /// f(wo, wi): reflection above the surface (wi.z > 0), transmission below.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z == 0.0 {
            return Vec3::ZERO;
        }
        if wi.z < 0.0 {
            // The cone's radiance is averaged over its solid angle: f·|cos θ| = w / Ω.
            let cone = self.cone_pdf(wo, wi) / -wi.z;
            return self.transmission * FRAC_1_PI + self.fuzzy * cone;
        }
        let mut f = self.diffuse * FRAC_1_PI;
        if self.specular != Vec3::ZERO {
            let c = reflect(wo).dot(wi).max(0.0);
            f += self.specular * ((self.exponent + 2.0) / TAU * c.powf(self.exponent));
        }
        f
    }

    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if wo.z <= 0.0 || wi.z == 0.0 {
            return 0.0;
        }
        let [pd, ps, pt, pf] = self.weights();
        if wi.z < 0.0 {
            return pt * cosine_hemisphere_pdf(-wi.z) + pf * self.cone_pdf(wo, wi);
        }
        let mut p = pd * cosine_hemisphere_pdf(wi.z);
        if ps > 0.0 {
            let c = reflect(wo).dot(wi).max(0.0);
            p += ps * (self.exponent + 1.0) / TAU * c.powf(self.exponent);
        }
        p
    }

    /// A direction by the lobes' weights: cosine for the diffuse part, cosine-power about
    /// the mirror direction for the specular part, cosine below the surface for
    /// transmission, uniform in the fuzzy cone (directions of the cone above the surface
    /// are lost: the cone is restricted to the back side). `lobe` and `u` are uniform.
    pub fn sample(&self, wo: Vec3, lobe: f32, u: Vec2) -> Option<Sample> {
        if wo.z <= 0.0 {
            return None;
        }
        let [pd, ps, pt, _] = self.weights();
        let wi = if lobe < pd {
            cosine_hemisphere(u)
        } else if lobe < pd + ps {
            let cos_a = u.x.powf(1.0 / (self.exponent + 1.0));
            let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
            let phi = TAU * u.y;
            let local = Vec3::new(sin_a * phi.cos(), sin_a * phi.sin(), cos_a);
            let wi = crate::math::Frame::new(reflect(wo)).to_world(local);
            if wi.z <= 0.0 {
                return None;
            }
            wi
        } else if lobe < pd + ps + pt {
            let w = cosine_hemisphere(u);
            Vec3::new(w.x, w.y, -w.z)
        } else {
            let wi = crate::math::Frame::new(-wo).to_world(uniform_cone(u, self.cone_cos));
            if wi.z >= 0.0 {
                return None;
            }
            wi
        };
        let pdf = self.pdf(wo, wi);
        (pdf > 0.0).then(|| Sample {
            wi,
            f: self.eval(wo, wi),
            pdf,
        })
    }

    /// The directional albedo ∫ f cos dω for `wo`, estimated with `n` stratified samples
    /// (for tests and for energy checks).
    pub fn albedo(&self, wo: Vec3, n: u32) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for i in 0..n {
            let [a, b, c, _] = sobol_burley::sample_4d(i, 0, 11);
            if let Some(s) = self.sample(wo, a, Vec2::new(b, c)) {
                sum += s.f * s.wi.z.abs() / s.pdf;
            }
        }
        sum / n as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dirs() -> Vec<Vec3> {
        [(0.0f32, 1.0f32), (0.5, 0.8), (0.9, 0.2), (0.99, 0.05)]
            .iter()
            .map(|&(x, z)| Vec3::new(x, 0.1, z).normalize())
            .collect()
    }

    fn bsdfs() -> Vec<Bsdf> {
        let m = [
            Material::lambert(Vec3::splat(1.0)),
            Material::phong(
                Vec3::new(0.6, 0.7, 0.1),
                Vec3::new(0.18, 0.27, 0.15),
                18.992,
                0.2448,
            ),
            Material::phong(Vec3::splat(0.5), Vec3::splat(1.0), 200.0, 1.0),
            Material::phong(Vec3::ZERO, Vec3::splat(1.0), 5.0, 1.0),
        ];
        m.iter()
            .map(|m| Bsdf {
                diffuse: m.diffuse,
                specular: m.specular,
                exponent: m.exponent,
                ..Bsdf::default()
            })
            .collect()
    }

    #[test]
    fn albedo_never_exceeds_one() {
        for b in bsdfs() {
            for wo in dirs() {
                let a = b.albedo(wo, 1 << 14);
                assert!(a.max_element() <= 1.0 + 0.01, "{b:?} {wo:?}: albedo {a:?}");
            }
        }
        // A white Lambert reflects everything.
        let a = bsdfs()[0].albedo(Vec3::Z, 1 << 12);
        assert!((a - Vec3::ONE).abs().max_element() < 1e-3, "{a:?}");
    }

    #[test]
    fn transmission_passes_its_share_to_the_other_side() {
        let b = Bsdf {
            diffuse: Vec3::splat(0.3),
            transmission: Vec3::splat(0.5),
            ..Bsdf::default()
        };
        for wo in dirs() {
            let a = b.albedo(wo, 1 << 14);
            assert!((a - Vec3::splat(0.8)).abs().max_element() < 0.01, "{a:?}");
            let (mut through, n) = (Vec3::ZERO, 1 << 14);
            for i in 0..n {
                let [l, u, v, _] = sobol_burley::sample_4d(i, 0, 5);
                if let Some(s) = b.sample(wo, l, Vec2::new(u, v))
                    && s.wi.z < 0.0
                {
                    through += s.f * s.wi.z.abs() / s.pdf;
                }
            }
            let through = through / n as f32;
            assert!(
                (through - Vec3::splat(0.5)).abs().max_element() < 0.01,
                "{through:?}"
            );
        }
    }

    #[test]
    fn reciprocity() {
        for b in bsdfs() {
            for wo in dirs() {
                for wi in dirs() {
                    let (x, y) = (b.eval(wo, wi), b.eval(wi, wo));
                    assert!((x - y).abs().max_element() <= 1e-5 * x.max_element().max(1.0));
                }
            }
        }
    }

    #[test]
    fn sampling_matches_the_pdf() {
        // ∫ pdf dω = 1, estimated by uniform hemisphere sampling.
        for b in bsdfs().iter().skip(1) {
            for wo in dirs() {
                let n = 1 << 16;
                let mut sum = 0.0f64;
                for i in 0..n {
                    let [u, v, _, _] = sobol_burley::sample_4d(i, 1, 3);
                    let z = u;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let phi = TAU * v;
                    let wi = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                    sum += (b.pdf(wo, wi) * TAU) as f64 / n as f64;
                }
                // The specular lobe loses the part below the horizon.
                assert!(sum <= 1.0 + 0.01 && sum > 0.5, "{b:?} {wo:?}: {sum}");
            }
        }
    }

    fn leaf(tl: f32, tp: f32, cone: f32) -> Bsdf {
        Bsdf::leaf(&Leaf {
            diffuse: Vec3::new(0.15, 0.45, 0.08),
            specular: Vec3::splat(0.05),
            specular_power: 20.0,
            value: 0.8,
            saturation: 0.9,
            translucency: tl,
            transparency: tp,
            cone_angle: cone,
            samples: 1,
        })
    }

    #[test]
    fn adjust_scales_saturation_and_value_and_keeps_the_hue() {
        let c = Vec3::new(0.2, 0.6, 0.1);
        assert!((adjust(c, 1.0, 1.0) - c).abs().max_element() < 1e-6);
        let v = adjust(c, 1.0, 0.5);
        assert!((v - c * 0.5).abs().max_element() < 1e-6, "{v:?}");
        let grey = adjust(c, 0.0, 1.0);
        assert!(
            (grey - Vec3::splat(0.6)).abs().max_element() < 1e-6,
            "{grey:?}"
        );
        // Half the saturation: each channel halfway to the maximum.
        let half = adjust(c, 0.5, 1.0);
        assert!(
            (half - Vec3::new(0.4, 0.6, 0.35)).abs().max_element() < 1e-6,
            "{half:?}"
        );
    }

    #[test]
    fn the_leaf_bdf_gives_back_what_its_parameters_say_and_never_more() {
        for (tl, tp, cone) in [
            (0.8, 0.0, 0.0),
            (0.8, 0.25, 15.0),
            (1.0, 1.0, 40.0),
            (0.0, 0.5, 5.0),
        ] {
            let b = leaf(tl, tp, cone);
            for wo in dirs() {
                let a = b.albedo(wo, 1 << 15);
                assert!(a.max_element() <= 1.0 + 0.01, "{tl} {tp} {cone}: {a:?}");
            }
            // Seen head-on, the whole cone lies behind the surface: the lobes add up to
            // the diffuse and fuzzy shares plus the specular lobe's albedo.
            // (Normalized Phong reflects exactly its colour at normal incidence.)
            let a = b.albedo(Vec3::Z, 1 << 15);
            let want = b.diffuse + b.transmission + b.fuzzy + b.specular;
            assert!((a - want).abs().max_element() < 0.01, "{a:?} {want:?}");
        }
        // Parameters asking for more than 1 are scaled down to 1.
        let bright = Bsdf::leaf(&Leaf {
            diffuse: Vec3::splat(0.9),
            translucency: 1.0,
            transparency: 0.0,
            ..leaf_params()
        });
        let a = bright.albedo(Vec3::Z, 1 << 14);
        assert!(a.max_element() <= 1.0 + 0.01, "{a:?}");
    }

    fn leaf_params() -> Leaf {
        Leaf {
            diffuse: Vec3::new(0.15, 0.45, 0.08),
            specular: Vec3::ZERO,
            specular_power: 10.0,
            value: 1.0,
            saturation: 1.0,
            translucency: 0.5,
            transparency: 0.0,
            cone_angle: 0.0,
            samples: 1,
        }
    }

    /// With transparency 0 (and no specular, no value or saturation change) the leaf BDF
    /// is Lambert reflection plus Lambert transmission of diffuse × translucency.
    #[test]
    fn an_opaque_leaf_is_lambert_reflection_plus_transmission() {
        let p = leaf_params();
        let b = Bsdf::leaf(&p);
        for wo in dirs() {
            for wi in dirs() {
                let up = b.eval(wo, wi);
                assert!((up - p.diffuse * FRAC_1_PI).abs().max_element() < 1e-6);
                let down = b.eval(wo, Vec3::new(wi.x, wi.y, -wi.z));
                let want = p.diffuse * p.translucency * FRAC_1_PI;
                assert!((down - want).abs().max_element() < 1e-6);
            }
        }
    }

    /// Pearson's χ² over 20 × 24 equal-solid-angle cells (z, φ) of the whole sphere:
    /// the directions `sample` draws fall as ∫ pdf over each cell says (cells with fewer
    /// than 5 expected samples pooled).
    #[test]
    fn leaf_sampling_follows_its_pdf() {
        let (nz, nphi, n) = (20usize, 24usize, 200_000u32);
        for (tl, tp, cone) in [(0.8, 0.0, 0.0), (0.8, 0.5, 30.0), (1.0, 1.0, 20.0)] {
            let b = leaf(tl, tp, cone);
            for wo in [Vec3::Z, Vec3::new(0.5, 0.1, 0.8).normalize()] {
                let cell = |w: Vec3| {
                    let z = (((w.z + 1.0) / 2.0 * nz as f32) as usize).min(nz - 1);
                    let phi = w.y.atan2(w.x).rem_euclid(TAU);
                    z * nphi + ((phi / TAU * nphi as f32) as usize).min(nphi - 1)
                };
                let mut seen = vec![0.0f64; nz * nphi];
                let mut rng = 0x2545_f491_4f6c_dd1du64;
                let mut uniform = || {
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    (rng >> 40) as f32 / (1u64 << 24) as f32
                };
                for _ in 0..n {
                    let (l, u, v) = (uniform(), uniform(), uniform());
                    if let Some(s) = b.sample(wo, l, Vec2::new(u, v)) {
                        seen[cell(s.wi)] += 1.0;
                    }
                }
                // ∫ pdf over each cell by a kz × kφ midpoint rule (dω = dz dφ); fine in
                // z, where the cone's rim cuts the cells.
                let (kz, kp) = (160, 12);
                let mut want = vec![0.0f64; nz * nphi];
                for (c, w) in want.iter_mut().enumerate() {
                    let (iz, ip) = (c / nphi, c % nphi);
                    let (dz, dp) = (2.0 / nz as f32, TAU / nphi as f32);
                    for a in 0..kz {
                        for q in 0..kp {
                            let z = -1.0 + dz * (iz as f32 + (a as f32 + 0.5) / kz as f32);
                            let phi = dp * (ip as f32 + (q as f32 + 0.5) / kp as f32);
                            let r = (1.0 - z * z).max(0.0).sqrt();
                            let wi = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                            *w += (b.pdf(wo, wi) * dz * dp) as f64 / (kz * kp) as f64;
                        }
                    }
                    *w *= n as f64;
                }
                let (mut chi2, mut dof, mut pool_seen, mut pool_want) = (0.0, 0, 0.0, 0.0);
                for (s, w) in seen.iter().zip(&want) {
                    if *w < 5.0 {
                        pool_seen += s;
                        pool_want += w;
                        continue;
                    }
                    chi2 += (s - w).powi(2) / w;
                    dof += 1;
                }
                if pool_want >= 5.0 {
                    chi2 += (pool_seen - pool_want).powi(2) / pool_want;
                    dof += 1;
                }
                // Far above the 99.9 % quantile of χ²(dof) means a wrong pdf.
                let limit = dof as f64 + 5.0 * (2.0 * dof as f64).sqrt();
                assert!(
                    chi2 < limit,
                    "{tl} {tp} {cone} {wo:?}: χ² {chi2:.1}, {dof} cells"
                );
            }
        }
    }
}
