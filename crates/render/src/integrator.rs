//! The unidirectional path tracer (thesis §3.3): next-event estimation towards one light
//! chosen by power, BSDF sampling for the next bounce, both combined by multiple
//! importance sampling (power heuristic), Russian roulette after three bounces, a depth
//! limit. Surfaces know front from back; shading normals are kept on the side of the
//! geometric normal the ray arrives from, and directions below the geometric surface are
//! rejected (the usual guard against light leaking through the terminator).
//!
//! `Direct` is classic ray tracing (direct light only); `Ambient` adds a constant ambient
//! term instead of indirect light (thesis Fig. 5.10a and b).

use crate::accel::Accelerator;
use crate::bsdf::{Bsdf, Material};
use crate::light::Lights;
use crate::math::{Frame, Vec2, Vec3, offset_origin, power_heuristic};
use crate::prepare::RenderScene;
use crate::sampler::PixelSampler;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Global illumination.
    Path,
    /// Direct light only.
    Direct,
    /// Direct light plus this ambient light times the diffuse colour.
    Ambient(Vec3),
}

/// What camera rays that hit nothing show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Background {
    Color(Vec3),
    /// The sky and sun themselves.
    Sky,
}

pub struct Integrator<'a> {
    pub scene: &'a RenderScene,
    pub lights: &'a Lights,
    pub max_depth: u32,
    pub mode: Mode,
    pub background: Background,
}

/// A shading point.
struct Hit {
    p: Vec3,
    /// Geometric normal on the side the ray came from.
    ng: Vec3,
    ns: Vec3,
    uv: Vec2,
    material: Material,
    /// The sphere light hit, if any.
    light: Option<usize>,
}

impl Integrator<'_> {
    fn hit(&self, o: Vec3, d: Vec3, rays: &mut u64) -> Option<(Hit, f32)> {
        *rays += 1;
        let h = self.scene.bvh.intersect(o, d, f32::INFINITY)?;
        let ntri = self.scene.tris.len() as u32;
        if h.primitive < ntri {
            let t = &self.scene.tris[h.primitive as usize];
            let (u, v) = (h.u, h.v);
            let w = 1.0 - u - v;
            let p = t.p[0] * w + t.p[1] * u + t.p[2] * v;
            let front = d.dot(t.ng) < 0.0;
            let sign = if front { 1.0 } else { -1.0 };
            let ng = t.ng * sign;
            let mut ns = ((t.n[0] * w + t.n[1] * u + t.n[2] * v) * sign).normalize_or_zero();
            if ns.dot(ng) <= 0.0 {
                ns = ng;
            }
            let uv = t.uv[0] * w + t.uv[1] * u + t.uv[2] * v;
            let m = self.scene.materials[if front { t.front } else { t.back } as usize];
            return Some((
                Hit {
                    p,
                    ng,
                    ns,
                    uv,
                    material: m,
                    light: None,
                },
                h.t,
            ));
        }
        let s = self.scene.spheres.get((h.primitive - ntri) as usize)?;
        let p = o + d * h.t;
        let mut n = (p - s.center).normalize_or(Vec3::Y);
        if d.dot(n) > 0.0 {
            n = -n;
        }
        Some((
            Hit {
                p,
                ng: n,
                ns: n,
                uv: Vec2::ZERO,
                material: self.scene.materials[s.material as usize],
                light: s.light,
            },
            h.t,
        ))
    }

    /// The fraction of light that reaches along a shadow ray: 0 or 1, or the product of
    /// the transparencies of what it crosses when the scene has transparent materials.
    fn transmittance(&self, o: Vec3, d: Vec3, dist: f32, rays: &mut u64) -> f32 {
        *rays += 1;
        let tmax = if dist.is_finite() {
            dist * (1.0 - 1e-4)
        } else {
            f32::INFINITY
        };
        if !self.scene.any_transparent {
            return if self.scene.bvh.occluded(o, d, tmax) {
                0.0
            } else {
                1.0
            };
        }
        let mut tr = 1.0f32;
        let ntri = self.scene.tris.len() as u32;
        self.scene.bvh.all_hits(o, d, tmax, &mut |h| {
            let m = if h.primitive < ntri {
                self.scene.tris[h.primitive as usize].front
            } else {
                match self.scene.spheres.get((h.primitive - ntri) as usize) {
                    Some(s) if s.light.is_none() => s.material,
                    _ => return true,
                }
            };
            tr *= self.scene.materials[m as usize].transparency;
            tr > 0.0
        });
        tr
    }

    fn bsdf(&self, h: &Hit) -> Bsdf {
        let m = &h.material;
        let mut diffuse = m.diffuse;
        if let Some(t) = m.texture.and_then(|t| self.scene.textures.get(t as usize)) {
            diffuse *= t.lookup(h.uv);
        }
        Bsdf {
            diffuse,
            specular: m.specular,
            exponent: m.exponent,
        }
    }

    /// Radiance arriving at the camera along the ray.
    pub fn radiance(&self, mut o: Vec3, mut d: Vec3, s: &mut PixelSampler, rays: &mut u64) -> Vec3 {
        let mut l = Vec3::ZERO;
        let mut beta = Vec3::ONE;
        // The pdf of the BSDF sample that made the current ray (0: the camera's).
        let mut prev_pdf = 0.0f32;
        let mut prev_p = o;
        let mis = self.mode == Mode::Path;
        let mut depth = 0;
        loop {
            let [u_tr, u_pick, u_l1, u_l2] = s.next4();
            let [u_lobe, u_b1, u_b2, u_rr] = s.next4();
            let Some((h, _)) = self.hit(o, d, rays) else {
                l += beta * self.escaped(d, prev_pdf, depth, mis);
                break;
            };
            if h.material.transparency > 0.0 && u_tr < h.material.transparency {
                // Passes straight through (stochastic transparency).
                o = offset_origin(h.p, -h.ng);
                depth += 1;
                if depth > self.max_depth + 8 {
                    break;
                }
                continue;
            }
            if h.material.emission != Vec3::ZERO {
                let w = match h.light {
                    Some(k) if prev_pdf > 0.0 && mis => {
                        power_heuristic(prev_pdf, self.lights.sphere_pdf(k, prev_p))
                    }
                    Some(_) if depth > 0 && !mis => 0.0,
                    _ => 1.0,
                };
                l += beta * h.material.emission * w;
            }
            if h.light.is_some() || depth >= self.max_depth {
                break;
            }
            let bsdf = self.bsdf(&h);
            let mut frame = Frame::new(h.ns);
            let wo_world = -d;
            let mut wo = frame.to_local(wo_world);
            if wo.z <= 0.0 {
                frame = Frame::new(h.ng);
                wo = frame.to_local(wo_world);
            }
            let origin = offset_origin(h.p, h.ng);
            // Next-event estimation.
            if let Some(ls) = self.lights.sample(h.p, u_pick, Vec2::new(u_l1, u_l2))
                && ls.wi.dot(h.ng) > 0.0
            {
                let wi = frame.to_local(ls.wi);
                let f = bsdf.eval(wo, wi) * wi.z.abs();
                if f.max_element() > 0.0 {
                    let tr = self.transmittance(origin, ls.wi, ls.distance, rays);
                    if tr > 0.0 {
                        let w = if mis {
                            power_heuristic(ls.pdf, bsdf.pdf(wo, wi))
                        } else {
                            1.0
                        };
                        l += beta * f * ls.radiance * (tr * w / ls.pdf);
                    }
                }
            }
            match self.mode {
                Mode::Direct => break,
                Mode::Ambient(a) => {
                    l += beta * a * bsdf.diffuse;
                    break;
                }
                Mode::Path => {}
            }
            let Some(bs) = bsdf.sample(wo, u_lobe, Vec2::new(u_b1, u_b2)) else {
                break;
            };
            let wi = frame.to_world(bs.wi);
            if wi.dot(h.ng) <= 0.0 {
                break;
            }
            beta *= bs.f * (bs.wi.z / bs.pdf);
            prev_pdf = bs.pdf;
            prev_p = h.p;
            o = origin;
            d = wi;
            depth += 1;
            if depth >= 3 {
                let q = beta.max_element().min(0.95);
                if u_rr >= q {
                    break;
                }
                beta /= q;
            }
        }
        l
    }

    /// A ray that leaves the scene: the background for camera rays, else the sky and sun
    /// weighted against next-event estimation.
    fn escaped(&self, d: Vec3, prev_pdf: f32, depth: u32, mis: bool) -> Vec3 {
        if depth == 0 {
            return match self.background {
                Background::Color(c) => c,
                Background::Sky => {
                    let [(sun, _), (sky, _)] = self.lights.escaped(d);
                    sun + sky
                }
            };
        }
        if !mis {
            return Vec3::ZERO;
        }
        self.lights
            .escaped(d)
            .iter()
            .map(|&(rad, pdf)| rad * power_heuristic(prev_pdf, pdf))
            .sum()
    }
}
