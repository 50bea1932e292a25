//! The unidirectional path tracer (thesis §3.3): next-event estimation towards one light
//! chosen by power, BSDF sampling for the next bounce, both combined by multiple
//! importance sampling (power heuristic), Russian roulette from the second bounce on (as
//! pbrt-v4: survival by the path throughput, at most 0.95), a depth
//! limit. Surfaces know front from back; shading normals are kept on the side of the
//! geometric normal the ray arrives from, and directions below the geometric surface are
//! rejected (the usual guard against light leaking through the terminator).
//!
//! Hairs (curve segments, thesis §7.4) scatter by [`HairBsdf`] (or, with the `hair` node's
//! `model` 1, [`ChiangBsdf`] at the offset h where the ray met them) about their tangent, into
//! the whole sphere: no shading frame, no terminator guard; rays leave them from outside
//! the hair on the side they go to, and they block shadow rays.
//!
//! `Direct` is classic ray tracing (direct light only); `Ambient` adds a constant ambient
//! term instead of indirect light (thesis Fig. 5.10a and b).

use crate::accel::Query;

use crate::bsdf::{Bsdf, Material};
use crate::hair_bsdf::{HairBsdf, HairModel, HairParams, HairSample};
use crate::hair_chiang::ChiangBsdf;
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
    /// The most luminance one contribution after the first bounce may bring
    /// (`--clamp-indirect`; infinite: off). Biased, but it removes fireflies.
    pub clamp: f32,
    /// The camera's pixel cone (width at the camera, spread per unit distance), from which
    /// each hit's footprint follows (procedural textures filter over it).
    pub cone: (f32, f32),
}

/// `n` queries of unbounded rays, unanswered, their rays to be set.
fn set_queries(queries: &mut Vec<Query>, n: usize) {
    queries.clear();
    queries.resize(n, Query::new(Vec3::ZERO, Vec3::ZERO, f32::INFINITY));
}

/// Bounces after which Russian roulette may end a path (pbrt-v4's choice).
pub const RR_DEPTH: u32 = 2;

/// The buffers a thread's [`Integrator::radiance_batch`] calls reuse. Allocated per call,
/// they were freed at the top of the thread's heap, which glibc trims and the next call
/// faults in again: a huge page zeroed per batch took a fifth of a render's time.
#[derive(Default)]
struct Scratch {
    queries: Vec<Query>,
    owners: Vec<usize>,
    shadows: Vec<(usize, Shadow)>,
    branches: Vec<Path>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The state of one path: its current ray, throughput, radiance so far, sampler.
#[derive(Debug, Clone, Copy)]
pub struct Path {
    o: Vec3,
    d: Vec3,
    beta: Vec3,
    /// Radiance gathered so far.
    pub l: Vec3,
    prev_pdf: f32,
    prev_p: Vec3,
    depth: u32,
    sampler: PixelSampler,
    pub alive: bool,
    /// The path has scattered at a surface: it no longer splits.
    scattered: bool,
    /// A branch of a path split at its first scattering (the leaf BDF's `samples`): its
    /// next hit is that surface, whose emission, transparency and straight passage the
    /// parent has already taken; it only scatters there.
    resume: bool,
    /// The path a branch adds its radiance to (`u32::MAX`: none).
    parent: u32,
    /// The ray cone's width at `o` and its spread per unit distance. After a bounce the
    /// cone goes on from its width at the hit with the camera's spread: a simplification
    /// (it would widen with the surface's roughness) that only blurs what is seen in
    /// reflections and through leaves less than it would.
    cone: f32,
    spread: f32,
}

/// A shadow ray of next-event estimation and what it brings if it gets through.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    origin: Vec3,
    dir: Vec3,
    distance: f32,
    contribution: Vec3,
}

/// Shadow rays stop just short of a light at a finite distance.
fn shadow_tmax(dist: f32) -> f32 {
    if dist.is_finite() {
        dist * (1.0 - 1e-4)
    } else {
        f32::INFINITY
    }
}

/// A shading point.
struct Hit<'a> {
    p: Vec3,
    /// Geometric normal on the side the ray came from.
    ng: Vec3,
    ns: Vec3,
    uv: Vec2,
    /// The ray arrived at the face's front side.
    front: bool,
    /// The triangle hit (for bump maps), if a triangle.
    tri: Option<u32>,
    material: &'a Material,
    /// The sphere light hit, if any.
    light: Option<usize>,
    /// The hair hit, if a curve segment.
    hair: Option<HairPoint>,
}

/// Where a ray met a hair: the segment's unit tangent and its axis point and radius at
/// the hit's axial parameter.
#[derive(Debug, Clone, Copy)]
struct HairPoint {
    tangent: Vec3,
    axis: Vec3,
    radius: f32,
}

impl HairPoint {
    /// The shading point of a hit at distance `t` along (o, d) with axial parameter `u`:
    /// the hit point, and the normal from the axis to it, without its tangential part
    /// (a cone's slope does not matter for a hair's shading), facing the ray.
    fn at(
        seg: &crate::accel::CurveSegment,
        o: Vec3,
        d: Vec3,
        t: f32,
        u: f32,
    ) -> (Self, Vec3, Vec3) {
        let axis_dir = seg.p1 - seg.p0;
        let tangent = axis_dir.normalize_or(Vec3::Y);
        let u = u.clamp(0.0, 1.0);
        let axis = seg.p0 + axis_dir * u;
        let radius = seg.r0 + (seg.r1 - seg.r0) * u;
        let p = o + d * t;
        let across = |v: Vec3| v - tangent * v.dot(tangent);
        let mut n = across(p - axis)
            .try_normalize()
            .or_else(|| across(-d).try_normalize())
            .unwrap_or_else(|| tangent.any_orthonormal_vector());
        if n.dot(d) > 0.0 {
            n = -n;
        }
        let point = HairPoint {
            tangent,
            axis,
            radius,
        };
        (point, p, n)
    }

    /// Where a ray towards `wi` leaves the hair: just outside its surface on the side
    /// `wi` goes to, so that it cannot hit the segment again (its distance from the axis
    /// only grows along the ray).
    fn origin(&self, wi: Vec3, n: Vec3) -> Vec3 {
        let out = (wi - self.tangent * wi.dot(self.tangent))
            .try_normalize()
            .unwrap_or(n);
        offset_origin(self.axis + out * (self.radius * 1.001), out)
    }
}

/// A hair's BSDF by its material's model (the `hair` node's `model`).
enum HairShading {
    KajiyaKay(HairBsdf),
    Chiang(ChiangBsdf),
}

impl HairShading {
    /// At a hit `p` on `hair` seen from `wo`: Chiang's model takes the offset h across
    /// the hair from where the ray met it ([`crate::hair_chiang::offset`]).
    fn new(hair: &HairPoint, p: Vec3, wo: Vec3, params: HairParams) -> HairShading {
        match params.model {
            HairModel::KajiyaKay => HairShading::KajiyaKay(HairBsdf::new(hair.tangent, params)),
            HairModel::Chiang(c) => {
                let h = crate::hair_chiang::offset(hair.tangent, hair.axis, hair.radius, p, wo);
                HairShading::Chiang(ChiangBsdf::new(hair.tangent, h, c))
            }
        }
    }

    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self {
            HairShading::KajiyaKay(b) => b.eval(wo, wi),
            HairShading::Chiang(b) => b.eval(wo, wi),
        }
    }

    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            HairShading::KajiyaKay(b) => b.pdf(wo, wi),
            HairShading::Chiang(b) => b.pdf(wo, wi),
        }
    }

    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<HairSample> {
        match self {
            HairShading::KajiyaKay(b) => b.sample(wo, u_lobe, u),
            HairShading::Chiang(b) => b.sample(wo, u_lobe, u),
        }
    }

    /// The projected-width factor |sin∠(w, T)| (the same for both models).
    fn sin_theta(&self, w: Vec3) -> f32 {
        match self {
            HairShading::KajiyaKay(b) => b.sin_theta(w),
            HairShading::Chiang(b) => b.sin_theta(w),
        }
    }

    /// The colour the ambient mode lights a hair with.
    fn color(&self) -> Vec3 {
        match self {
            HairShading::KajiyaKay(b) => b.params().diffuse,
            HairShading::Chiang(b) => b.params().color,
        }
    }
}

impl Integrator<'_> {
    /// The shading point of a ray's hit.
    fn surface(&self, o: Vec3, d: Vec3, h: &crate::accel::Hit) -> Option<Hit<'_>> {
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
            let m = &self.scene.materials[if front { t.front } else { t.back } as usize];
            return Some(Hit {
                p,
                ng,
                ns,
                uv,
                front,
                tri: Some(h.primitive),
                material: m,
                light: None,
                hair: None,
            });
        }
        if let Some((k, seg)) = self.scene.curve(h.primitive) {
            let (hair, p, n) = HairPoint::at(seg, o, d, h.t, h.u);
            let m = self.scene.curve_materials.get(k).copied().unwrap_or(0);
            return Some(Hit {
                p,
                ng: n,
                ns: n,
                uv: Vec2::ZERO,
                front: true,
                tri: None,
                material: self.scene.materials.get(m as usize)?,
                light: None,
                hair: Some(hair),
            });
        }
        let s = self.scene.spheres.get((h.primitive - ntri) as usize)?;
        let p = o + d * h.t;
        let mut n = (p - s.center).normalize_or(Vec3::Y);
        if d.dot(n) > 0.0 {
            n = -n;
        }
        Some(Hit {
            p,
            ng: n,
            ns: n,
            uv: Vec2::ZERO,
            front: true,
            tri: None,
            material: &self.scene.materials[s.material as usize],
            light: s.light,
            hair: None,
        })
    }

    /// The fraction of light that reaches along a shadow ray: 0 or 1, or, when the scene
    /// has surfaces that let shadow rays pass, the product of what each surface crossed
    /// lets through (thesis §5.3.1; colours tint the shadow).
    fn transmittance(&self, o: Vec3, d: Vec3, dist: f32, rays: &mut u64) -> Vec3 {
        *rays += 1;
        let tmax = shadow_tmax(dist);
        if !self.shadows_pass() {
            return if self.scene.accel.occluded(o, d, tmax) {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
        }
        let mut tr = Vec3::ONE;
        let ntri = self.scene.tris.len() as u32;
        let path = self.mode == Mode::Path;
        self.scene.accel.all_hits(o, d, tmax, &mut |h| {
            let m = if h.primitive < ntri {
                let t = &self.scene.tris[h.primitive as usize];
                if d.dot(t.ng) < 0.0 { t.front } else { t.back }
            } else {
                match self.scene.spheres.get((h.primitive - ntri) as usize) {
                    Some(s) if s.light.is_none() => s.material,
                    Some(_) => return true,
                    // Hairs are opaque to shadow rays.
                    None => {
                        tr = Vec3::ZERO;
                        return false;
                    }
                }
            };
            tr *= self.scene.materials[m as usize].shadow_pass(path);
            tr.max_element() > 0.0
        });
        tr
    }

    /// Whether shadow rays may pass surfaces in this mode (else they are plain occlusion
    /// tests, traced in batches).
    fn shadows_pass(&self) -> bool {
        self.scene.any_transparent || (self.mode != Mode::Path && self.scene.any_translucent)
    }

    /// The BSDF at a hit whose ray cone is `footprint` wide there (half-width).
    fn bsdf(&self, h: &Hit, footprint: f32) -> Bsdf {
        let m = &h.material;
        if let Some(t) = m.tree.and_then(|t| self.scene.trees.get(t as usize)) {
            let derivatives = match h.tri.and_then(|i| self.scene.tris.get(i as usize)) {
                Some(tri) if t.geometry => crate::prepare::uv_derivatives(&tri.p, &tri.uv),
                _ => (Vec3::ZERO, Vec3::ZERO),
            };
            let at = crate::shade::Surface {
                uv: h.uv,
                back: !h.front,
                dpdu: derivatives.0,
                dpdv: derivatives.1,
                footprint,
            };
            return t.eval_at(&at, &self.scene.textures);
        }
        let mut diffuse = m.diffuse;
        if let Some(t) = m.texture.and_then(|t| self.scene.textures.get(t as usize)) {
            diffuse *= t.lookup(h.uv);
        }
        Bsdf {
            diffuse,
            specular: m.specular,
            exponent: m.exponent,
            ..Bsdf::default()
        }
    }

    /// The shading normal, bumped where the material has a bump map (kept on the side
    /// of the geometric normal).
    fn bumped(&self, h: &Hit) -> Vec3 {
        let Some(t) = h
            .material
            .tree
            .and_then(|t| self.scene.trees.get(t as usize))
        else {
            return h.ns;
        };
        if t.bump.is_none() {
            return h.ns;
        }
        let Some(tri) = h.tri.and_then(|i| self.scene.tris.get(i as usize)) else {
            return h.ns;
        };
        let (dpdu, dpdv) = crate::prepare::uv_derivatives(&tri.p, &tri.uv);
        let n = t.bump_normal(h.uv, h.ns, dpdu, dpdv, &self.scene.textures);
        if n.dot(h.ng) > 0.0 { n } else { h.ns }
    }

    pub fn prepare_thread(&self) {
        self.scene.accel.prepare_thread();
    }

    /// A path starting with the camera ray (o, d).
    pub fn start(&self, o: Vec3, d: Vec3, sampler: PixelSampler) -> Path {
        Path {
            o,
            d,
            beta: Vec3::ONE,
            l: Vec3::ZERO,
            prev_pdf: 0.0,
            prev_p: o,
            depth: 0,
            sampler,
            alive: true,
            scattered: false,
            resume: false,
            parent: u32::MAX,
            cone: self.cone.0,
            spread: self.cone.1,
        }
    }

    /// Radiance arriving at the camera along the ray, one path at a time.
    pub fn radiance(&self, o: Vec3, d: Vec3, s: &mut PixelSampler, rays: &mut u64) -> Vec3 {
        let mut paths = vec![self.start(o, d, *s)];
        let mut l = Vec3::ZERO;
        // Branches are traced after the path they split from (the same sums as in
        // `radiance_batch`, in the same order).
        let mut k = 0;
        while k < paths.len() {
            let mut p = paths[k];
            while p.alive {
                *rays += 1;
                let hit = self.scene.accel.intersect(p.o, p.d, f32::INFINITY);
                if let Some(sh) = self.advance(&mut p, hit, &mut paths) {
                    let tr = self.transmittance(sh.origin, sh.dir, sh.distance, rays);
                    p.l += sh.contribution * tr;
                }
            }
            if k == 0 {
                *s = p.sampler;
            }
            l += p.l;
            k += 1;
        }
        l
    }

    /// Advances many paths together: their rays are traced in interleaved batches (see
    /// `accel::traverse`), then each path is shaded. Gives what [`Self::radiance`] gives
    /// for each path. Paths that split (the leaf BDF's `samples`) append their branches
    /// to `paths` while they run; the branches' radiance is added to their paths at the
    /// end and `paths` gets its length back.
    pub fn radiance_batch(&self, paths: &mut Vec<Path>, rays: &mut u64) {
        SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut s) => self.radiance_batch_in(paths, rays, &mut s),
            // Called again from within a batch on this thread (nothing does today): fresh
            // buffers rather than a panic.
            Err(_) => self.radiance_batch_in(paths, rays, &mut Scratch::default()),
        });
    }

    fn radiance_batch_in(&self, paths: &mut Vec<Path>, rays: &mut u64, scratch: &mut Scratch) {
        let n = paths.len();
        let Scratch {
            queries,
            owners,
            shadows,
            branches,
        } = scratch;
        loop {
            owners.clear();
            owners.extend((0..paths.len()).filter(|&i| paths[i].alive));
            if owners.is_empty() {
                break;
            }
            // Each query's fields assigned in place: a query pushed whole was copied
            // through the stack, and the copy stalled on store forwarding (2 % of a render).
            set_queries(queries, owners.len());
            for (q, &i) in queries.iter_mut().zip(owners.iter()) {
                q.origin = paths[i].o;
                q.dir = paths[i].d;
            }
            *rays += queries.len() as u64;
            self.scene.accel.intersect_batch(queries);
            // The hit triangles' shading data, read at random: fetched all at once.
            for q in queries.iter() {
                if let Some(t) = q
                    .hit
                    .and_then(|h| self.scene.tris.get(h.primitive as usize))
                {
                    crate::accel::prefetch(t);
                }
            }
            shadows.clear();
            for (q, &i) in queries.iter().zip(owners.iter()) {
                branches.clear();
                if let Some(sh) = self.advance(&mut paths[i], q.hit, branches) {
                    shadows.push((i, sh));
                }
                for mut b in branches.drain(..) {
                    b.parent = i as u32;
                    paths.push(b);
                }
            }
            if self.shadows_pass() {
                for (i, sh) in shadows.iter() {
                    let tr = self.transmittance(sh.origin, sh.dir, sh.distance, rays);
                    paths[*i].l += sh.contribution * tr;
                }
                continue;
            }
            set_queries(queries, shadows.len());
            for (q, (_, sh)) in queries.iter_mut().zip(shadows.iter()) {
                q.origin = sh.origin;
                q.dir = sh.dir;
                q.tmax = shadow_tmax(sh.distance);
            }
            *rays += queries.len() as u64;
            self.scene.accel.occluded_batch(queries);
            for (q, (i, sh)) in queries.iter().zip(shadows.iter()) {
                if q.hit.is_none() {
                    paths[*i].l += sh.contribution;
                }
            }
        }
        // Branches only come from paths that have not scattered, so every parent is
        // one of the first `n`.
        for k in n..paths.len() {
            let (parent, l) = (paths[k].parent as usize, paths[k].l);
            if let Some(p) = paths.get_mut(parent) {
                p.l += l;
            }
        }
        paths.truncate(n);
    }

    /// One step of a path, given what its ray hit: emission and the sky where it arrives,
    /// next-event estimation (returned as a shadow ray to test), the next direction. A
    /// path that scatters for the first time at a surface with `branches` > 1 splits:
    /// the branches are pushed on `spawn`.
    fn advance(
        &self,
        p: &mut Path,
        hit: Option<crate::accel::Hit>,
        spawn: &mut Vec<Path>,
    ) -> Option<Shadow> {
        let mis = self.mode == Mode::Path;
        let distance = hit.map_or(0.0, |h| h.t);
        let Some(h) = hit.and_then(|h| self.surface(p.o, p.d, &h)) else {
            p.l += self.clamped(
                p.beta * self.escaped(p.d, p.prev_pdf, p.depth, mis),
                p.depth,
            );
            p.alive = false;
            return None;
        };
        // Drawn once the ray is known to end on a surface: an escaped path ends here, so
        // no later number depends on whether it drew them.
        let [u_tr, u_pick, u_l1, u_l2, u_lobe, u_b1, u_b2, u_rr] = p.sampler.next8();
        p.cone += p.spread * distance;
        let resume = std::mem::take(&mut p.resume);
        // Hairs are opaque (their material's transparency is for surfaces).
        let t = if h.hair.is_some() {
            0.0
        } else {
            h.material.transparency
        };
        if !resume && t > 0.0 && u_tr < t {
            return self.pass_through(p, &h);
        }
        if !resume && h.material.emission != Vec3::ZERO {
            let w = match h.light {
                Some(k) if p.prev_pdf > 0.0 && mis => {
                    power_heuristic(p.prev_pdf, self.lights.sphere_pdf(k, p.prev_p))
                }
                Some(_) if p.depth > 0 && !mis => 0.0,
                _ => 1.0,
            };
            p.l += self.clamped(p.beta * h.material.emission * w, p.depth);
        }
        if h.light.is_some() || p.depth >= self.max_depth {
            p.alive = false;
            return None;
        }
        if let Some(hair) = h.hair {
            p.scattered = true;
            let u = [u_pick, u_l1, u_l2, u_lobe, u_b1, u_b2, u_rr];
            return self.scatter_hair(p, &h, &hair, u);
        }
        let bsdf = self.bsdf(&h, 0.5 * p.cone);
        if !resume && bsdf.straight > 0.0 && mis {
            // Light a leaf lets straight through (cone angle 0): stochastic, with the
            // remaining number of `u_tr`; the scattering lobes make up for the rest.
            let u = if t > 0.0 {
                (u_tr - t) / (1.0 - t)
            } else {
                u_tr
            };
            if u < bsdf.straight {
                return self.pass_through(p, &h);
            }
            p.beta /= 1.0 - bsdf.straight;
        }
        if !p.scattered {
            p.scattered = true;
            if bsdf.branches > 1 && mis {
                // Splits into `branches` paths that each scatter here once.
                let k = bsdf.branches;
                p.beta /= k as f32;
                for b in 1..k {
                    let mut c = *p;
                    c.l = Vec3::ZERO;
                    c.resume = true;
                    c.sampler = p.sampler.branch(b);
                    spawn.push(c);
                }
            }
        }
        let ns = self.bumped(&h);
        let mut frame = Frame::new(ns);
        let wo_world = -p.d;
        let mut wo = frame.to_local(wo_world);
        if wo.z <= 0.0 {
            frame = Frame::new(h.ng);
            wo = frame.to_local(wo_world);
        }
        // Rays leave from the side of the surface they go to (transmission goes through).
        let side = |wi: Vec3| if wi.dot(h.ng) > 0.0 { h.ng } else { -h.ng };
        let translucent = bsdf.transmission != Vec3::ZERO || bsdf.fuzzy != Vec3::ZERO;
        // Next-event estimation: the contribution if the shadow ray gets through.
        let mut shadow = None;
        if let Some(ls) = self.lights.sample(h.p, u_pick, Vec2::new(u_l1, u_l2))
            && (ls.wi.dot(h.ng) > 0.0 || translucent)
        {
            let wi = frame.to_local(ls.wi);
            // The shading frame must agree with the geometric side (terminator guard).
            let agree = (wi.z > 0.0) == (ls.wi.dot(h.ng) > 0.0);
            let f = if agree {
                bsdf.eval(wo, wi) * wi.z.abs()
            } else {
                Vec3::ZERO
            };
            if f.max_element() > 0.0 {
                let w = if mis {
                    power_heuristic(ls.pdf, bsdf.pdf(wo, wi))
                } else {
                    1.0
                };
                shadow = Some(Shadow {
                    origin: offset_origin(h.p, side(ls.wi)),
                    dir: ls.wi,
                    distance: ls.distance,
                    contribution: self
                        .clamped(p.beta * f * ls.radiance * (w / ls.pdf), p.depth + 1),
                });
            }
        }
        match self.mode {
            Mode::Direct => {
                p.alive = false;
                return shadow;
            }
            Mode::Ambient(a) => {
                p.l += p.beta * a * bsdf.diffuse;
                p.alive = false;
                return shadow;
            }
            Mode::Path => {}
        }
        let next = bsdf
            .sample(wo, u_lobe, Vec2::new(u_b1, u_b2))
            .map(|bs| (bs, frame.to_world(bs.wi)))
            .filter(|(bs, wi)| (bs.wi.z > 0.0) == (wi.dot(h.ng) > 0.0));
        let Some((bs, wi)) = next else {
            p.alive = false;
            return shadow;
        };
        let weight = bs.f * (bs.wi.z.abs() / bs.pdf);
        self.bounce(
            p,
            h.p,
            offset_origin(h.p, side(wi)),
            wi,
            weight,
            bs.pdf,
            u_rr,
        );
        shadow
    }

    /// The path goes on from `origin` (leaving the scattering point `from`) towards `wi`,
    /// its throughput times `weight` (f · cos / pdf); Russian roulette from [`RR_DEPTH`].
    #[allow(clippy::too_many_arguments)]
    fn bounce(
        &self,
        p: &mut Path,
        from: Vec3,
        origin: Vec3,
        wi: Vec3,
        weight: Vec3,
        pdf: f32,
        u_rr: f32,
    ) {
        p.beta *= weight;
        p.prev_pdf = pdf;
        p.prev_p = from;
        p.o = origin;
        p.d = wi;
        p.depth += 1;
        if p.depth >= RR_DEPTH {
            let q = p.beta.max_element().min(0.95);
            if u_rr >= q {
                p.alive = false;
                return;
            }
            p.beta /= q;
        }
    }

    /// Scattering at a hair (thesis §7.4): next-event estimation and the next direction
    /// by [`HairBsdf`], weighted by the projected width |sin θi| where surfaces use cos θ.
    /// `u`: the light pick and point, the BSDF's lobe and direction, Russian roulette.
    fn scatter_hair(
        &self,
        p: &mut Path,
        h: &Hit,
        hair: &HairPoint,
        [u_pick, u_l1, u_l2, u_lobe, u_b1, u_b2, u_rr]: [f32; 7],
    ) -> Option<Shadow> {
        let mis = self.mode == Mode::Path;
        let wo = -p.d;
        let bsdf = HairShading::new(hair, h.p, wo, h.material.hair_params());
        let mut shadow = None;
        if let Some(ls) = self.lights.sample(h.p, u_pick, Vec2::new(u_l1, u_l2)) {
            let f = bsdf.eval(wo, ls.wi) * bsdf.sin_theta(ls.wi);
            if f.max_element() > 0.0 {
                let w = if mis {
                    power_heuristic(ls.pdf, bsdf.pdf(wo, ls.wi))
                } else {
                    1.0
                };
                let origin = hair.origin(ls.wi, h.ng);
                shadow = Some(Shadow {
                    origin,
                    dir: ls.wi,
                    // The light's distance from the new origin (a hair's width nearer
                    // or farther).
                    distance: ls.distance - (origin - h.p).dot(ls.wi),
                    contribution: self
                        .clamped(p.beta * f * ls.radiance * (w / ls.pdf), p.depth + 1),
                });
            }
        }
        match self.mode {
            Mode::Direct => {
                p.alive = false;
                return shadow;
            }
            Mode::Ambient(a) => {
                p.l += p.beta * a * bsdf.color();
                p.alive = false;
                return shadow;
            }
            Mode::Path => {}
        }
        let Some(bs) = bsdf.sample(wo, u_lobe, Vec2::new(u_b1, u_b2)) else {
            p.alive = false;
            return shadow;
        };
        let weight = bs.f * (bsdf.sin_theta(bs.wi) / bs.pdf);
        let origin = hair.origin(bs.wi, h.ng);
        self.bounce(p, h.p, origin, bs.wi, weight, bs.pdf, u_rr);
        shadow
    }

    /// `c` with its luminance limited to the clamp where it comes after a bounce
    /// (`depth` ≥ 2: light reaching the camera over at least two segments).
    fn clamped(&self, c: Vec3, depth: u32) -> Vec3 {
        if depth < 2 || !self.clamp.is_finite() {
            return c;
        }
        let l = crate::math::luminance(c);
        if l > self.clamp {
            c * (self.clamp / l)
        } else {
            c
        }
    }

    /// The path goes on straight through the surface, as if it were not there (its
    /// last scattering vertex and pdf stay, for MIS).
    fn pass_through(&self, p: &mut Path, h: &Hit) -> Option<Shadow> {
        p.o = offset_origin(h.p, -h.ng);
        p.depth += 1;
        p.alive = p.depth <= self.max_depth + 8;
        None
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
