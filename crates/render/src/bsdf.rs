//! Reflection models (thesis §3.2): Lambert and a normalized, energy-conserving Phong with
//! the parameters of the thesis's Fig. 4.8 (diffuse, specular, coefficient,
//! specular_scale; ambient for the `--ambient` comparison mode). Directions are in the
//! local shading frame (z = normal, on the side the light arrives from); both directions
//! point away from the surface.

use crate::math::{Vec2, Vec3, cosine_hemisphere, cosine_hemisphere_pdf, luminance};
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
}

impl Material {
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

/// The BSDF at a shading point: the material with its texture applied.
#[derive(Debug, Clone, Copy)]
pub struct Bsdf {
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub exponent: f32,
    /// Lambertian transmission into the other hemisphere (the `transmission` node; the
    /// leaf BDF's translucency builds on it).
    pub transmission: Vec3,
}

/// A sampled direction: its BSDF value, pdf and whether it came from a delta lobe (none
/// yet, but the integrator is written for it).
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
    /// The lobes' sampling weights (diffuse, specular, transmission) by luminance.
    #[inline]
    fn weights(&self) -> (f32, f32, f32) {
        let lum = |c: Vec3| if c == Vec3::ZERO { 0.0 } else { luminance(c) };
        let (d, s, t) = (
            luminance(self.diffuse),
            lum(self.specular),
            lum(self.transmission),
        );
        let total = d + s + t;
        if total <= 0.0 {
            return (1.0, 0.0, 0.0);
        }
        (d / total, s / total, t / total)
    }

    /// f(wo, wi): reflection above the surface (wi.z > 0), transmission below.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wo.z <= 0.0 || wi.z == 0.0 {
            return Vec3::ZERO;
        }
        if wi.z < 0.0 {
            return self.transmission * FRAC_1_PI;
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
        let (pd, ps, pt) = self.weights();
        if wi.z < 0.0 {
            return pt * cosine_hemisphere_pdf(-wi.z);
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
    /// transmission. `lobe` and `u` are uniform numbers.
    pub fn sample(&self, wo: Vec3, lobe: f32, u: Vec2) -> Option<Sample> {
        if wo.z <= 0.0 {
            return None;
        }
        let (pd, ps, _) = self.weights();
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
        } else {
            let w = cosine_hemisphere(u);
            Vec3::new(w.x, w.y, -w.z)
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
                transmission: Vec3::ZERO,
                diffuse: m.diffuse,
                specular: m.specular,
                exponent: m.exponent,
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
            specular: Vec3::ZERO,
            exponent: 1.0,
            transmission: Vec3::splat(0.5),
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
}
