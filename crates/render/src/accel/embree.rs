//! The Embree backend (`cfg(sprig_embree)`, set by `build.rs` where it finds Embree 3,
//! e.g. Debian's `libembree-dev`): Intel's Embree 3 through sprig's own bindings
//! (`embree/ffi.rs`, and the safe wrapper `embree/rtc.rs`). Every primitive is Embree's
//! own: triangles, spheres (`SPHERE_POINT`) and hair segments as cone linear curves
//! (`CONE_LINEAR_CURVE`). Primitive ids, distances and (u, v) are those of the
//! built-in [`super::Bvh`], so the two backends give the same hits:
//!
//! - Hair segments are sprig's uncapped cone frusta: every segment is flagged as having
//!   a left and a right neighbour, so Embree draws no end discs (its round curves would
//!   add spheres at the joints; sprig's frusta meet at joints without them).
//! - A curve counts only where a ray enters it (a filter drops hits whose geometric
//!   normal faces along the ray), as in `super::curve`: a ray leaving a bent hair at a
//!   joint must not meet the neighbouring segment's inner wall.
//! - Embree's u of a cone curve is the axial parameter, as sprig's; spheres report
//!   u = v = 0.

mod ffi;
mod rtc;

use super::{Accelerator, CurveSegment, Geometry, Hit, Query};
use crate::math::Vec3;
use ffi::{RTC_CURVE_FLAG_NEIGHBOR_LEFT, RTC_CURVE_FLAG_NEIGHBOR_RIGHT, RTCHit, RTCRay, RTCRayHit};
use rtc::{Buffer, Candidates, CommittedGeometry, CommittedScene, Device, Kind};
use std::time::{Duration, Instant};

pub struct EmbreeAccel {
    scene: CommittedScene,
    /// The device the scene was made on (dropped after it).
    _device: Device,
    /// The first primitive id of each attached geometry, by Embree geometry id
    /// (triangles, then spheres, then curves, as [`Geometry`] counts them).
    first_id: Vec<u32>,
    /// The range of sphere ids.
    spheres: (u32, u32),
    build_time: Duration,
}

fn err(what: &str, e: impl std::fmt::Debug) -> String {
    format!("Embree could not {what}: {e:?}")
}

/// Both neighbour flags: no end discs.
const NO_CAPS: u32 = RTC_CURVE_FLAG_NEIGHBOR_LEFT | RTC_CURVE_FLAG_NEIGHBOR_RIGHT;

impl EmbreeAccel {
    pub fn build(g: &Geometry) -> Result<EmbreeAccel, String> {
        let t0 = Instant::now();
        let device = Device::new().map_err(|e| err("start", e))?;
        let mut scene = device.scene().map_err(|e| err("create a scene", e))?;
        let mut first_id = Vec::new();
        let mut attach = |geometry: CommittedGeometry, first: usize| {
            let id = scene.attach(&geometry) as usize;
            first_id.resize(first_id.len().max(id + 1), 0);
            first_id[id] = first as u32;
        };
        if !g.triangles.is_empty() {
            attach(triangles(&device, g)?, 0);
        }
        if !g.spheres.is_empty() {
            attach(spheres(&device, g)?, g.triangles.len());
        }
        if !g.curves.is_empty() {
            attach(
                curves(&device, &g.curves)?,
                g.triangles.len() + g.spheres.len(),
            );
        }
        let scene = scene.commit();
        Ok(EmbreeAccel {
            scene,
            _device: device,
            first_id,
            spheres: (
                g.triangles.len() as u32,
                (g.triangles.len() + g.spheres.len()) as u32,
            ),
            build_time: t0.elapsed(),
        })
    }

    /// sprig's hit of an Embree hit: the primitive id counted over all geometries.
    fn hit(&self, h: &RTCHit, t: f32) -> Option<Hit> {
        rtc::hit_geometry(h).map(|geometry| Hit {
            primitive: self.first_id[geometry as usize] + h.primID,
            t,
            u: h.u,
            v: h.v,
        })
    }

    fn is_sphere(&self, primitive: u32) -> bool {
        (self.spheres.0..self.spheres.1).contains(&primitive)
    }

    fn closest(&self, origin: Vec3, dir: Vec3, tnear: f32, tmax: f32) -> Option<Hit> {
        let (ray, len) = unit_ray(origin, dir, tnear, tmax);
        let mut rh = rtc::ray_hit(ray);
        self.scene.intersect(&mut rh);
        self.hit(&rh.hit, rh.ray.tfar / len)
    }
}

fn triangles(device: &Device, g: &Geometry) -> Result<CommittedGeometry, String> {
    let n = g.triangles.len();
    let mut mesh = device
        .geometry(Kind::Triangle)
        .map_err(|e| err("create a triangle mesh", e))?;
    let v = mesh
        .buffer::<[f32; 3]>(Buffer::Vertex3, 3 * n)
        .map_err(|e| err("allocate vertices", e))?;
    for (corners, t) in v.chunks_exact_mut(3).zip(&g.triangles) {
        for (c, p) in corners.iter_mut().zip(t) {
            *c = p.to_array();
        }
    }
    let ix = mesh
        .buffer::<[u32; 3]>(Buffer::Index3, n)
        .map_err(|e| err("allocate indices", e))?;
    for (i, t) in ix.iter_mut().enumerate() {
        let k = 3 * i as u32;
        *t = [k, k + 1, k + 2];
    }
    Ok(mesh.commit())
}

fn spheres(device: &Device, g: &Geometry) -> Result<CommittedGeometry, String> {
    let mut geometry = device
        .geometry(Kind::SpherePoint)
        .map_err(|e| err("create spheres", e))?;
    let v = geometry
        .buffer::<[f32; 4]>(Buffer::Vertex4, g.spheres.len())
        .map_err(|e| err("allocate spheres", e))?;
    for (v, &(c, r)) in v.iter_mut().zip(&g.spheres) {
        *v = [c.x, c.y, c.z, r];
    }
    Ok(geometry.commit())
}

/// Hair segments as cone linear curves. Consecutive segments of a hair (one's end is
/// the next one's start) share their vertex; a padding vertex at each end of the buffer
/// keeps the neighbours the flags announce inside it.
fn curves(device: &Device, segs: &[CurveSegment]) -> Result<CommittedGeometry, String> {
    let mut vertices: Vec<[f32; 4]> = Vec::with_capacity(segs.len() + 2);
    let mut starts: Vec<u32> = Vec::with_capacity(segs.len());
    let vertex = |p: Vec3, r: f32| [p.x, p.y, p.z, r];
    vertices.push(vertex(segs[0].p0, segs[0].r0));
    let mut last: Option<&CurveSegment> = None;
    for s in segs {
        if !last.is_some_and(|l| l.p1 == s.p0 && l.r1 == s.r0) {
            vertices.push(vertex(s.p0, s.r0));
        }
        starts.push(vertices.len() as u32 - 1);
        vertices.push(vertex(s.p1, s.r1));
        last = Some(s);
    }
    vertices.push(*vertices.last().unwrap_or(&[0.0; 4]));
    let mut geometry = device
        .geometry(Kind::ConeLinearCurve)
        .map_err(|e| err("create curves", e))?;
    geometry
        .buffer::<[f32; 4]>(Buffer::Vertex4, vertices.len())
        .map_err(|e| err("allocate curve vertices", e))?
        .copy_from_slice(&vertices);
    geometry
        .buffer::<u32>(Buffer::Index1, starts.len())
        .map_err(|e| err("allocate curve indices", e))?
        .copy_from_slice(&starts);
    // One flag byte per segment, at a stride of 4 (Embree's least): the low byte of a u32.
    geometry
        .buffer::<u32>(Buffer::Flags, starts.len())
        .map_err(|e| err("allocate curve flags", e))?
        .fill(NO_CAPS.to_le());
    geometry.set_filter(entering);
    Ok(geometry.commit())
}

/// Keeps only the hits where a ray enters a curve: its geometric normal faces the ray.
fn entering(c: &mut Candidates) {
    for i in 0..c.len() {
        if c.is_valid(i) && Vec3::from(c.normal(i)).dot(Vec3::from(c.dir(i))) >= 0.0 {
            c.reject(i);
        }
    }
}

fn valid(origin: Vec3, dir: Vec3, tmax: f32) -> bool {
    origin.is_finite() && dir.is_finite() && dir != Vec3::ZERO && tmax > 0.0
}

/// The query as a ray of a stream; an invalid one gets tnear > tfar, which Embree skips.
fn stream_ray(q: &Query) -> (RTCRay, f32) {
    if valid(q.origin, q.dir, q.tmax) {
        unit_ray(q.origin, q.dir, 0.0, q.tmax)
    } else {
        (
            rtc::ray(q.origin.to_array(), q.dir.to_array(), 1.0, 0.0),
            1.0,
        )
    }
}

/// Embree's ray along the unit direction, with the distances scaled to it, and the
/// direction's length (to divide Embree's t by). Embree 3.13.5 meets cone curves where
/// it should only for unit directions (its quadratic leaves out |d|²; test
/// `embree_takes_directions_of_any_length`).
fn unit_ray(origin: Vec3, dir: Vec3, tnear: f32, tmax: f32) -> (RTCRay, f32) {
    let len = dir.length();
    let ray = rtc::ray(
        origin.to_array(),
        (dir / len).to_array(),
        tnear * len,
        tmax * len,
    );
    (ray, len)
}

/// The ray streams of a thread's batches, reused (allocated per batch, glibc trims them
/// off the heap and the next batch faults a zeroed page in again; see
/// `integrator::Scratch`).
#[derive(Default)]
struct Streams {
    hits: Vec<RTCRayHit>,
    lengths: Vec<f32>,
    rays: Vec<RTCRay>,
}

thread_local! {
    static STREAMS: std::cell::RefCell<Streams> = std::cell::RefCell::new(Streams::default());
}

/// Runs `f` with this thread's streams (fresh ones should a batch ever run inside another).
fn with_streams(f: impl FnOnce(&mut Streams)) {
    STREAMS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut Streams::default()),
    });
}

impl Accelerator for EmbreeAccel {
    /// One `rtcIntersect1M` stream for the whole batch.
    fn intersect_batch(&self, queries: &mut [Query]) {
        with_streams(|s| {
            s.hits.clear();
            s.lengths.clear();
            for q in queries.iter() {
                let (ray, len) = stream_ray(q);
                s.hits.push(rtc::ray_hit(ray));
                s.lengths.push(len);
            }
            self.scene.intersect_stream(&mut s.hits);
            for ((q, rh), len) in queries.iter_mut().zip(&s.hits).zip(&s.lengths) {
                q.hit = self.hit(&rh.hit, rh.ray.tfar / len);
            }
        });
    }

    /// One `rtcOccluded1M` stream for the whole batch.
    fn occluded_batch(&self, queries: &mut [Query]) {
        with_streams(|s| {
            s.rays.clear();
            s.rays.extend(queries.iter().map(|q| stream_ray(q).0));
            self.scene.occluded_stream(&mut s.rays);
            for (q, r) in queries.iter_mut().zip(&s.rays) {
                // Embree marks a blocked ray with tfar = −∞.
                q.hit = (r.tfar == f32::NEG_INFINITY).then(|| q.blocked());
            }
        });
    }

    fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        if !valid(origin, dir, tmax) {
            return None;
        }
        self.closest(origin, dir, 0.0, tmax)
    }

    fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        if !valid(origin, dir, tmax) {
            return false;
        }
        let mut ray = unit_ray(origin, dir, 0.0, tmax).0;
        self.scene.occluded(&mut ray)
    }

    /// One closest-hit query after another, each starting just past the last hit (so
    /// two primitives at exactly the same distance count once). A sphere counts once,
    /// as in the built-in backend, though the ray meets it going in and coming out.
    fn all_hits(&self, origin: Vec3, dir: Vec3, tmax: f32, visit: &mut dyn FnMut(&Hit) -> bool) {
        if !valid(origin, dir, tmax) {
            return;
        }
        let mut tnear = 0.0f32;
        let mut last: Option<(u32, f32)> = None;
        let mut spheres_met: Vec<u32> = Vec::new();
        while let Some(h) = self.closest(origin, dir, tnear, tmax) {
            // Embree may find the hit just visited again for a tnear one ulp past it (it
            // rounds t its own way): then step on by a relative epsilon rather than
            // visiting it again, which looped forever.
            if last.is_some_and(|(p, t)| p == h.primitive && h.t <= t.next_up()) {
                tnear = h.t.max(tnear) + h.t.abs().max(1.0) * 1e-6;
                continue;
            }
            last = Some((h.primitive, h.t));
            tnear = h.t.next_up();
            if self.is_sphere(h.primitive) {
                if spheres_met.contains(&h.primitive) {
                    continue;
                }
                spheres_met.push(h.primitive);
            }
            if !visit(&h) {
                return;
            }
        }
    }

    /// Embree's performance advice: denormals flushed to zero (per thread).
    fn prepare_thread(&self) {
        rtc::flush_denormals();
    }

    fn build_time(&self) -> Duration {
        self.build_time
    }

    fn name(&self) -> &'static str {
        "Embree"
    }
}
