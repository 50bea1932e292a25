//! The Embree backend (the `embree` feature): triangles in Intel's Embree 3, through the
//! `embree3` crate and Debian's `libembree-dev`. Embree has no uncapped cone frustums,
//! so spheres and curve segments stay in sprig's own [`Bvh`] beside it; each query
//! asks both and keeps the nearer hit, so primitive ids and answers are those of the
//! built-in backend.

use super::{Accelerator, Bvh, Geometry, Hit, Query};
use crate::math::Vec3;
use embree3::{BufferUsage, Device, Format, GeometryKind, IntersectContext, Ray, RayHit, Scene};
use std::time::{Duration, Instant};

pub struct EmbreeAccel {
    scene: Scene<'static>,
    triangles: u32,
    /// Spheres and curve segments, with their ids counted after the triangles.
    rest: Option<Bvh>,
    build_time: Duration,
}

fn err(what: &str, e: impl std::fmt::Debug) -> String {
    format!("Embree could not {what}: {e:?}")
}

impl EmbreeAccel {
    pub fn build(g: &Geometry) -> Result<EmbreeAccel, String> {
        let t0 = Instant::now();
        let device = Device::new().map_err(|e| err("start", e))?;
        let mut scene = device
            .create_scene()
            .map_err(|e| err("create a scene", e))?;
        let n = g.triangles.len();
        if n > 0 {
            let mut mesh = device
                .create_geometry(GeometryKind::TRIANGLE)
                .map_err(|e| err("create a triangle mesh", e))?;
            let mut v = mesh
                .set_new_buffer::<[f32; 3]>(BufferUsage::VERTEX, 0, Format::FLOAT3, 12, 3 * n)
                .map_err(|e| err("allocate vertices", e))?;
            for (corners, t) in v.chunks_exact_mut(3).zip(&g.triangles) {
                for (c, p) in corners.iter_mut().zip(t) {
                    *c = p.to_array();
                }
            }
            let mut ix = mesh
                .set_new_buffer::<[u32; 3]>(BufferUsage::INDEX, 0, Format::UINT3, 12, n)
                .map_err(|e| err("allocate indices", e))?;
            for (i, t) in ix.iter_mut().enumerate() {
                let k = 3 * i as u32;
                *t = [k, k + 1, k + 2];
            }
            let mesh = mesh.commit();
            scene.attach_geometry(&mesh);
        }
        scene.commit();
        let rest = Geometry {
            triangles: Vec::new(),
            spheres: g.spheres.clone(),
            curves: g.curves.clone(),
        };
        let rest = (!rest.spheres.is_empty() || !rest.curves.is_empty()).then(|| Bvh::build(&rest));
        Ok(EmbreeAccel {
            scene,
            triangles: n as u32,
            rest,
            build_time: t0.elapsed(),
        })
    }

    fn triangle_hit(&self, origin: Vec3, dir: Vec3, tnear: f32, tmax: f32) -> Option<Hit> {
        let mut ctx = IntersectContext::incoherent();
        let mut rh = RayHit::from(Ray::segment(origin.to_array(), dir.to_array(), tnear, tmax));
        self.scene.intersect(&mut ctx, &mut rh);
        rh.hit.is_valid().then_some(Hit {
            primitive: rh.hit.primID,
            t: rh.ray.tfar,
            u: rh.hit.u,
            v: rh.hit.v,
        })
    }

    fn rest_hit(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        let r = self.rest.as_ref()?;
        r.intersect(origin, dir, tmax).map(|h| Hit {
            primitive: h.primitive + self.triangles,
            ..h
        })
    }
}

fn valid(origin: Vec3, dir: Vec3, tmax: f32) -> bool {
    origin.is_finite() && dir.is_finite() && dir != Vec3::ZERO && tmax > 0.0
}

/// The query as a ray of a stream; an invalid one gets tnear > tfar, which Embree skips.
fn stream_ray(q: &Query) -> Ray {
    let (tnear, tfar) = if valid(q.origin, q.dir, q.tmax) {
        (0.0, q.tmax)
    } else {
        (1.0, 0.0)
    };
    Ray::segment(q.origin.to_array(), q.dir.to_array(), tnear, tfar)
}

impl Accelerator for EmbreeAccel {
    /// One `rtcIntersect1M` stream for the whole batch.
    fn intersect_batch(&self, queries: &mut [Query]) {
        if self.rest.is_some() {
            // Spheres and curves are in the BVH beside: one query at a time.
            for q in queries {
                q.hit = self.intersect(q.origin, q.dir, q.tmax);
            }
            return;
        }
        let mut rays: Vec<RayHit> = queries
            .iter()
            .map(|q| RayHit::from(stream_ray(q)))
            .collect();
        let mut ctx = IntersectContext::incoherent();
        self.scene.intersect_stream_aos(&mut ctx, &mut rays);
        for (q, rh) in queries.iter_mut().zip(&rays) {
            q.hit = rh.hit.is_valid().then_some(Hit {
                primitive: rh.hit.primID,
                t: rh.ray.tfar,
                u: rh.hit.u,
                v: rh.hit.v,
            });
        }
    }

    /// One `rtcOccluded1M` stream for the whole batch.
    fn occluded_batch(&self, queries: &mut [Query]) {
        if self.rest.is_some() {
            for q in queries {
                q.hit = self.occluded(q.origin, q.dir, q.tmax).then(|| q.blocked());
            }
            return;
        }
        let mut rays: Vec<Ray> = queries.iter().map(stream_ray).collect();
        let mut ctx = IntersectContext::incoherent();
        self.scene.occluded_stream_aos(&mut ctx, &mut rays);
        for (q, r) in queries.iter_mut().zip(&rays) {
            // Embree marks a blocked ray with tfar = −∞.
            q.hit = (r.tfar == f32::NEG_INFINITY).then(|| q.blocked());
        }
    }

    fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        if !valid(origin, dir, tmax) {
            return None;
        }
        let tri = self.triangle_hit(origin, dir, 0.0, tmax);
        let t = tri.map_or(tmax, |h| h.t);
        self.rest_hit(origin, dir, t).or(tri)
    }

    fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        if !valid(origin, dir, tmax) {
            return false;
        }
        let mut ctx = IntersectContext::incoherent();
        let mut ray = Ray::segment(origin.to_array(), dir.to_array(), 0.0, tmax);
        self.scene.occluded(&mut ctx, &mut ray)
            || self
                .rest
                .as_ref()
                .is_some_and(|r| r.occluded(origin, dir, tmax))
    }

    /// Triangles: one closest-hit query after another, each starting just past the last
    /// hit (so two triangles at exactly the same distance count once).
    fn all_hits(&self, origin: Vec3, dir: Vec3, tmax: f32, visit: &mut dyn FnMut(&Hit) -> bool) {
        if !valid(origin, dir, tmax) {
            return;
        }
        let mut tnear = 0.0f32;
        let mut last: Option<(u32, f32)> = None;
        while let Some(h) = self.triangle_hit(origin, dir, tnear, tmax) {
            // Embree may find the hit just visited again for a tnear one ulp past it (it
            // rounds t its own way): then step on by a relative epsilon rather than
            // visiting it again, which looped forever.
            if last.is_some_and(|(p, t)| p == h.primitive && h.t <= t.next_up()) {
                tnear = h.t.max(tnear) + h.t.abs().max(1.0) * 1e-6;
                continue;
            }
            if !visit(&h) {
                return;
            }
            last = Some((h.primitive, h.t));
            tnear = h.t.next_up();
        }
        if let Some(r) = &self.rest {
            r.all_hits(origin, dir, tmax, &mut |h| {
                visit(&Hit {
                    primitive: h.primitive + self.triangles,
                    ..*h
                })
            });
        }
    }

    /// Embree's performance advice: denormals flushed to zero (per thread).
    fn prepare_thread(&self) {
        embree3::enable_ftz_and_daz();
    }

    fn build_time(&self) -> Duration {
        self.build_time
    }

    fn name(&self) -> &'static str {
        "Embree"
    }
}
