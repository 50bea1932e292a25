//! Lights (thesis §5.4): a spherical sun (distant: a cone of directions of the sun's angular
//! size) or a sphere light at a position, and a hemispherical sky above the horizon —
//! constant, a zenith-to-horizon gradient, a photograph (an equirectangular panorama), or
//! Preetham et al.'s analytic daylight model with turbidity. World up is +y, as in cpfg.

use crate::math::{
    Frame, Vec2, Vec3, cosine_hemisphere, luminance, uniform_cone, uniform_cone_pdf,
};
use crate::texture::Texture;
use std::f32::consts::{FRAC_1_PI, PI, TAU};

/// A distant sphere (the sun): every direction within `cos_max` of `direction` carries
/// `radiance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sun {
    pub direction: Vec3,
    pub cos_max: f32,
    pub radiance: Vec3,
}

impl Sun {
    /// A sun of `size` degrees (angular diameter) giving `irradiance` (per channel) on a
    /// surface facing it.
    pub fn with_irradiance(direction: Vec3, size: f32, irradiance: Vec3) -> Sun {
        let cos_max = (size.clamp(1e-3, 179.0).to_radians() / 2.0).cos();
        let solid_angle = TAU * (1.0 - cos_max);
        Sun {
            direction: direction.normalize_or(Vec3::Y),
            cos_max,
            radiance: irradiance / solid_angle,
        }
    }

    pub fn solid_angle(&self) -> f32 {
        TAU * (1.0 - self.cos_max)
    }

    pub fn contains(&self, w: Vec3) -> bool {
        w.dot(self.direction) >= self.cos_max
    }
}

/// A sphere that emits `radiance` from its surface (the view file's point lights).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereLight {
    pub center: Vec3,
    pub radius: f32,
    pub radiance: Vec3,
}

/// The sky: radiance arriving from each direction above the horizon (none below).
#[derive(Debug, Clone)]
pub enum Sky {
    None,
    Constant(Vec3),
    /// The same radiance from every direction, below the horizon too (a white furnace, a
    /// studio).
    Uniform(Vec3),
    /// Zenith colour blending to the horizon colour as the elevation drops.
    Gradient {
        zenith: Vec3,
        horizon: Vec3,
    },
    /// An equirectangular panorama: u = 0.5 + atan2(x, −z)/2π, v = 1 − acos(y)/π; its upper
    /// half is the sky, times `scale`.
    Photo {
        image: Texture,
        scale: f32,
    },
    /// Preetham, Shirley and Smits (1999) daylight for the sun at `sun` (towards the sun)
    /// with `turbidity`, scaled so that the zenith has luminance `zenith`.
    Preetham(Preetham),
}

impl Sky {
    pub fn radiance(&self, w: Vec3) -> Vec3 {
        if let Sky::Uniform(c) = self {
            return *c;
        }
        if w.y <= 0.0 {
            return Vec3::ZERO;
        }
        match self {
            Sky::Uniform(c) => *c,
            Sky::None => Vec3::ZERO,
            Sky::Constant(c) => *c,
            Sky::Gradient { zenith, horizon } => horizon.lerp(*zenith, w.y.clamp(0.0, 1.0).sqrt()),
            Sky::Photo { image, scale } => {
                let u = 0.5 + w.x.atan2(-w.z) / TAU;
                let v = 1.0 - w.y.clamp(-1.0, 1.0).acos() * FRAC_1_PI;
                image.lookup(Vec2::new(u, v)) * *scale
            }
            Sky::Preetham(p) => p.radiance(w),
        }
    }

    pub fn is_none(&self) -> bool {
        matches!(self, Sky::None)
    }

    /// A direction by cosine about the zenith (the irradiance a horizontal surface gets);
    /// uniformly over the sphere for a uniform sky.
    pub fn sample(&self, u: Vec2) -> (Vec3, f32) {
        if let Sky::Uniform(_) = self {
            let z = 1.0 - 2.0 * u.x;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = TAU * u.y;
            let w = Vec3::new(r * phi.cos(), z, r * phi.sin());
            return (w, self.pdf(w));
        }
        let local = cosine_hemisphere(u);
        let w = Vec3::new(local.x, local.z, local.y);
        (w, self.pdf(w))
    }

    pub fn pdf(&self, w: Vec3) -> f32 {
        match self {
            Sky::None => 0.0,
            Sky::Uniform(_) => 0.25 * FRAC_1_PI,
            _ => w.y.max(0.0) * FRAC_1_PI,
        }
    }

    /// The irradiance on a horizontal surface, estimated (for choosing lights by power).
    pub fn power(&self) -> f32 {
        let mut sum = 0.0;
        let n = 64;
        for i in 0..n {
            let [a, b, _, _] = sobol_burley::sample_4d(i, 0, 5);
            let (w, pdf) = self.sample(Vec2::new(a, b));
            if pdf > 0.0 {
                sum += luminance(self.radiance(w)) * w.y / pdf;
            }
        }
        sum / n as f32
    }
}

/// Preetham et al.'s sky model: the Perez distribution of luminance and chromaticity.
#[derive(Debug, Clone, Copy)]
pub struct Preetham {
    sun: Vec3,
    coefficients: [[f32; 5]; 3],
    /// Y, x, y at the zenith, each divided by its Perez value at the zenith.
    zenith: [f32; 3],
    scale: f32,
}

impl Preetham {
    pub fn new(sun: Vec3, turbidity: f32, zenith_luminance: f32) -> Preetham {
        let t = turbidity.clamp(1.7, 10.0);
        let sun = sun.normalize_or(Vec3::Y);
        let theta_s = sun.y.clamp(0.0, 1.0).acos();
        let coefficients = [
            [
                0.1787 * t - 1.4630,
                -0.3554 * t + 0.4275,
                -0.0227 * t + 5.3251,
                0.1206 * t - 2.5771,
                -0.0670 * t + 0.3703,
            ],
            [
                -0.0193 * t - 0.2592,
                -0.0665 * t + 0.0008,
                -0.0004 * t + 0.2125,
                -0.0641 * t - 0.8989,
                -0.0033 * t + 0.0452,
            ],
            [
                -0.0167 * t - 0.2608,
                -0.0950 * t + 0.0092,
                -0.0079 * t + 0.2102,
                -0.0441 * t - 1.6537,
                -0.0109 * t + 0.0529,
            ],
        ];
        let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta_s);
        let big_y = (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192;
        let (s1, s2, s3) = (theta_s, theta_s * theta_s, theta_s * theta_s * theta_s);
        let x = t * t * (0.00166 * s3 - 0.00375 * s2 + 0.00209 * s1)
            + t * (-0.02903 * s3 + 0.06377 * s2 - 0.03202 * s1 + 0.00394)
            + (0.11693 * s3 - 0.21196 * s2 + 0.06052 * s1 + 0.25886);
        let y = t * t * (0.00275 * s3 - 0.00610 * s2 + 0.00317 * s1)
            + t * (-0.04214 * s3 + 0.08970 * s2 - 0.04153 * s1 + 0.00516)
            + (0.15346 * s3 - 0.26756 * s2 + 0.06670 * s1 + 0.26688);
        let mut p = Preetham {
            sun,
            coefficients,
            zenith: [big_y.max(1e-6), x, y],
            scale: 1.0,
        };
        for k in 0..3 {
            p.zenith[k] /= p.perez(k, 0.0, theta_s);
        }
        p.scale = zenith_luminance / big_y.max(1e-6);
        p
    }

    fn perez(&self, k: usize, theta: f32, gamma: f32) -> f32 {
        let [a, b, c, d, e] = self.coefficients[k];
        (1.0 + a * (b / theta.cos().max(0.01)).exp())
            * (1.0 + c * (d * gamma).exp() + e * gamma.cos() * gamma.cos())
    }

    pub fn radiance(&self, w: Vec3) -> Vec3 {
        let theta = w.y.clamp(0.0, 1.0).acos();
        let gamma = w.dot(self.sun).clamp(-1.0, 1.0).acos();
        let big_y = self.zenith[0] * self.perez(0, theta, gamma) * self.scale;
        let x = self.zenith[1] * self.perez(1, theta, gamma);
        let y = self.zenith[2] * self.perez(2, theta, gamma);
        if y <= 0.0 {
            return Vec3::ZERO;
        }
        // xyY → XYZ → linear Rec. 709.
        let (cx, cz) = (x / y * big_y, (1.0 - x - y) / y * big_y);
        let rgb = Vec3::new(
            3.2406 * cx - 1.5372 * big_y - 0.4986 * cz,
            -0.9689 * cx + 1.8758 * big_y + 0.0415 * cz,
            0.0557 * cx - 0.2040 * big_y + 1.0570 * cz,
        );
        rgb.max(Vec3::ZERO)
    }
}

/// All the lights of a render, with the probabilities of choosing each for next-event
/// estimation (by power).
#[derive(Debug, Clone)]
pub struct Lights {
    pub suns: Vec<Sun>,
    pub spheres: Vec<SphereLight>,
    pub sky: Sky,
    /// Choice probabilities: suns, then spheres, then the sky.
    select: Vec<f32>,
}

/// A light sample: direction, radiance, solid-angle pdf (times the choice probability),
/// and the distance to the light (∞ for the sun and sky).
#[derive(Debug, Clone, Copy)]
pub struct LightSample {
    pub wi: Vec3,
    pub radiance: Vec3,
    pub pdf: f32,
    pub distance: f32,
}

impl Lights {
    pub fn new(suns: Vec<Sun>, spheres: Vec<SphereLight>, sky: Sky, scene_center: Vec3) -> Lights {
        let mut power: Vec<f32> = suns
            .iter()
            .map(|s| luminance(s.radiance) * s.solid_angle())
            .collect();
        power.extend(spheres.iter().map(|s| {
            let d2 = (s.center - scene_center)
                .length_squared()
                .max(s.radius * s.radius * 4.0);
            luminance(s.radiance) * PI * s.radius * s.radius / d2
        }));
        power.push(sky.power());
        let total: f32 = power.iter().sum();
        let select = if total > 0.0 {
            power.iter().map(|p| p / total).collect()
        } else {
            vec![0.0; power.len()]
        };
        Lights {
            suns,
            spheres,
            sky,
            select,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.select.iter().all(|&p| p == 0.0)
    }

    fn sky_index(&self) -> usize {
        self.suns.len() + self.spheres.len()
    }

    /// Chooses a light with `pick` and samples a direction towards it from `p`.
    pub fn sample(&self, p: Vec3, pick: f32, u: Vec2) -> Option<LightSample> {
        let mut acc = 0.0;
        let mut chosen = None;
        for (i, &s) in self.select.iter().enumerate() {
            acc += s;
            if pick < acc && s > 0.0 {
                chosen = Some(i);
                break;
            }
        }
        let i = chosen.or_else(|| self.select.iter().rposition(|&s| s > 0.0))?;
        let sel = self.select[i];
        if i < self.suns.len() {
            let s = &self.suns[i];
            let wi = Frame::new(s.direction).to_world(uniform_cone(u, s.cos_max));
            return Some(LightSample {
                wi,
                radiance: s.radiance,
                pdf: sel * uniform_cone_pdf(s.cos_max),
                distance: f32::INFINITY,
            });
        }
        if i < self.sky_index() {
            let l = &self.spheres[i - self.suns.len()];
            let to = l.center - p;
            let d2 = to.length_squared();
            if d2 <= l.radius * l.radius {
                return None;
            }
            let cos_max = (1.0 - l.radius * l.radius / d2).max(0.0).sqrt();
            let wi = Frame::new(to / d2.sqrt()).to_world(uniform_cone(u, cos_max));
            // Distance to the sphere's near side along wi.
            let b = to.dot(wi);
            let dist = b - (b * b - d2 + l.radius * l.radius).max(0.0).sqrt();
            return Some(LightSample {
                wi,
                radiance: l.radiance,
                pdf: sel * uniform_cone_pdf(cos_max),
                distance: dist,
            });
        }
        let (wi, pdf) = self.sky.sample(u);
        (pdf > 0.0).then(|| LightSample {
            wi,
            radiance: self.sky.radiance(wi),
            pdf: sel * pdf,
            distance: f32::INFINITY,
        })
    }

    /// What a ray escaping in direction `w` receives from the suns and the sky, with the
    /// pdf next-event estimation would have given that direction for each part:
    /// (radiance, pdf) pairs.
    pub fn escaped(&self, w: Vec3) -> [(Vec3, f32); 2] {
        let mut sun = (Vec3::ZERO, 0.0);
        for (i, s) in self.suns.iter().enumerate() {
            if s.contains(w) {
                sun.0 += s.radiance;
                sun.1 += self.select[i] * uniform_cone_pdf(s.cos_max);
            }
        }
        let sky = (
            self.sky.radiance(w),
            self.select[self.sky_index()] * self.sky.pdf(w),
        );
        [sun, sky]
    }

    /// The pdf with which next-event estimation picks direction `w` towards sphere light
    /// `k` from `p`.
    pub fn sphere_pdf(&self, k: usize, p: Vec3) -> f32 {
        let l = &self.spheres[k];
        let d2 = (l.center - p).length_squared();
        if d2 <= l.radius * l.radius {
            return 0.0;
        }
        let cos_max = (1.0 - l.radius * l.radius / d2).max(0.0).sqrt();
        self.select[self.suns.len() + k] * uniform_cone_pdf(cos_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sun_irradiance_and_sampling() {
        let sun = Sun::with_irradiance(Vec3::new(0.0, 1.0, 0.0), 0.53, Vec3::ONE);
        assert!((sun.radiance.x * sun.solid_angle() - 1.0).abs() < 1e-4);
        let lights = Lights::new(vec![sun], vec![], Sky::None, Vec3::ZERO);
        // Irradiance on a horizontal surface by Monte Carlo: E = ∫ L cos dω = 1.
        let n = 1024;
        let mut e = 0.0;
        for i in 0..n {
            let [a, b, c, _] = sobol_burley::sample_4d(i, 0, 1);
            let s = lights.sample(Vec3::ZERO, a, Vec2::new(b, c)).unwrap();
            assert!(sun.contains(s.wi));
            e += s.radiance.x * s.wi.y / s.pdf / n as f32;
        }
        assert!((e - 1.0).abs() < 1e-3, "{e}");
    }

    #[test]
    fn skies_are_dark_below_the_horizon() {
        let p = Preetham::new(Vec3::new(0.3, 0.6, 0.2), 3.0, 1.0);
        let skies = [
            Sky::Constant(Vec3::ONE),
            Sky::Gradient {
                zenith: Vec3::new(0.1, 0.2, 0.5),
                horizon: Vec3::ONE,
            },
            Sky::Preetham(p),
        ];
        for s in &skies {
            assert_eq!(
                s.radiance(Vec3::new(0.0, -0.1, 1.0).normalize()),
                Vec3::ZERO
            );
            assert!(s.radiance(Vec3::Y).max_element() > 0.0);
        }
        // Preetham: the zenith has the asked luminance, the sky is brighter near the sun
        // than opposite it, and blue at the zenith.
        let z = p.radiance(Vec3::Y);
        assert!((luminance(z) - 1.0).abs() < 0.05, "{z:?}");
        assert!(z.z > z.x);
        let near = p.radiance(Vec3::new(0.3, 0.7, 0.2).normalize());
        let far = p.radiance(Vec3::new(-0.3, 0.7, -0.2).normalize());
        assert!(luminance(near) > luminance(far));
        // A constant sky of radiance 1 gives irradiance π on a horizontal surface.
        assert!((Sky::Constant(Vec3::ONE).power() - PI).abs() < 0.02);
    }
}
