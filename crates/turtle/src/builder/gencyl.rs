//! Generalized cylinders (thesis §2.2, Fig. 2.3), built as cpfg builds them (cpfg-gencyl
//! notes §1): a Hermite (or B-spline) axis through control points with `@Gt` tangent
//! factors, radius and curve parameter interpolated with `@Gr`, a rotation-minimizing frame
//! unless `twist of cylinders: on`, contours blended from one control point to the next,
//! `@Gc(n)` strips, rings of `sides + 1` vertices (the seam repeats the first). Each strip
//! is a scene [`Segment`] with its axis, mid-arc and rim lengths; texture space follows
//! thesis §6.1 (Eq. 6.1–6.5) or cpfg.

use super::{SceneBuilder, TextureV};
use crate::Drawing;
use crate::State;
use glam::DVec3;
use sprig_companion::{Contour, CrossSection};
use sprig_scene::vector::Quat;
use sprig_scene::{Line, LineStyle, Mesh, MeshKind, Segment, Side};
use std::collections::HashMap;
use std::rc::Rc;

/// Contours resampled per number of sides, as cpfg caches them.
#[derive(Debug, Default)]
pub struct CrossSections {
    contours: Vec<(i32, Contour)>,
    cache: HashMap<(i32, u32), Rc<CrossSection>>,
    /// Ids asked for that no contour has (a circle was used), for a warning.
    pub unknown: std::collections::BTreeSet<i32>,
}

impl CrossSections {
    pub fn new(contours: &[(i32, Contour)]) -> Self {
        CrossSections {
            contours: contours.to_vec(),
            cache: HashMap::new(),
            unknown: Default::default(),
        }
    }

    /// Contour `id` with `sides` sides; an unknown id (or 0) is the circle.
    pub fn get(&mut self, id: i32, sides: u32) -> Rc<CrossSection> {
        let known = self.contours.iter().position(|(i, _)| *i == id && id != 0);
        if known.is_none() && id != 0 {
            self.unknown.insert(id);
        }
        let key = (if known.is_some() { id } else { 0 }, sides);
        if let Some(c) = self.cache.get(&key) {
            return c.clone();
        }
        let c = Rc::new(match known {
            Some(k) => self.contours[k].1.cross_section(sides as usize),
            None => CrossSection::circle(sides as usize),
        });
        self.cache.insert(key, c.clone());
        c
    }
}

/// A control point: a copy of the turtle when it was recorded.
#[derive(Debug, Clone, Copy)]
pub(super) struct ControlPoint {
    p: DVec3,
    h: DVec3,
    l: DVec3,
    u: DVec3,
    width: f64,
    pub(super) d: Drawing,
    /// The hair modules' state here (thesis §7.3: set per segment, interpolated across).
    pub(super) hair: crate::hair::HairState,
    module: u32,
}

impl ControlPoint {
    pub(super) fn new(s: &State, module: u32) -> Self {
        ControlPoint {
            p: s.position,
            h: s.heading,
            l: s.left,
            u: s.up,
            width: s.width as f64,
            d: s.drawing,
            hair: s.hair,
            module,
        }
    }
}

/// The last ring of a cylinder, which the next segment starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RingRef {
    pub(super) first_vertex: u32,
    pub(super) sides: u32,
    center: DVec3,
    mid: DVec3,
    rim: f64,
}

/// The state of the cylinder being built (saved by `[` with the turtle).
#[derive(Debug, Clone, Default)]
pub(super) struct Spline {
    last: Option<ControlPoint>,
    /// Strips of control points without a count (`@Gc`, F, `.`).
    strips: u32,
    twist: f64,
    closed: bool,
    bspline: bool,
    /// Closed splines: the first points, fed again at the end.
    first: Vec<ControlPoint>,
    /// B-splines: the last three points.
    window: Vec<ControlPoint>,
    count: u32,
    pub(super) mesh: Option<usize>,
    end_ring: Option<RingRef>,
    /// Running texture measure along the cylinder.
    v: f64,
    /// Where hair rows have got to along the cylinder.
    pub(super) hair_rows: super::hairs::HairRows,
}

impl Spline {
    pub(super) fn new(closed: bool, bspline: bool, strips: u32) -> Self {
        Spline {
            strips: strips.max(1),
            closed,
            bspline,
            ..Spline::default()
        }
    }

    /// Leaves the current mesh: a branch continues the cylinder in a mesh of its own.
    pub(super) fn detach(&mut self) {
        self.mesh = None;
        self.end_ring = None;
    }
}

/// The cubic curve of a segment, per coordinate: c0 + c1 t + c2 t² + c3 t³.
struct Cubic([[f64; 4]; 3]);

impl Cubic {
    fn at(&self, t: f64) -> DVec3 {
        self.0
            .map(|c| ((c[3] * t + c[2]) * t + c[1]) * t + c[0])
            .into()
    }

    fn derivative(&self, t: f64) -> DVec3 {
        self.0
            .map(|c| (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1])
            .into()
    }
}

fn poly(c: [f64; 4], r: f64) -> f64 {
    ((c[3] * r + c[2]) * r + c[1]) * r + c[0]
}

fn f32r(x: f64) -> f64 {
    x as f32 as f64
}

/// Carries `up` by the rotation that takes `from` to `to` — by asin of the cross product's
/// length, cpfg's rule, which is not the true minimal rotation past 90° — then turns it by
/// `beta` about `to`. Returns (up, left).
pub(super) fn transport(to: DVec3, from: DVec3, up: DVec3, beta: f64, eps: f64) -> (DVec3, DVec3) {
    let mut u = up;
    let r = to.cross(from);
    let s = r.length();
    if s > eps && s > 0.0 {
        let half = s.min(1.0).asin() * 0.5;
        u = Quat::new(half.cos(), r * (half.sin() / s)).rotate(u);
    }
    if beta != 0.0 {
        u = Quat::new((beta * 0.5).cos(), to * (beta * 0.5).sin()).rotate(u);
    }
    (u, to.cross(u))
}

/// The twist from control point `a` to `b` with `twist of cylinders: on`.
fn twist_angle(a: &ControlPoint, b: &ControlPoint) -> f64 {
    let (up, _) = transport(b.h, a.h, a.u, 0.0, 1e-6);
    let mut angle = b.u.cross(up).length().min(1.0).asin();
    if b.u.dot(up) < 0.0 {
        angle = std::f64::consts::PI - angle;
    }
    if b.l.dot(up) < 0.0 {
        angle = -angle;
    }
    angle
}

/// One ring being computed, before it joins the mesh (kept between rings to save the
/// allocations).
#[derive(Debug, Default)]
pub(super) struct RingScratch {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    tangents: Vec<[f32; 4]>,
}

/// Where and how a ring is laid: centre, frame, radius, contour blend, axial direction.
struct RingPlace {
    p: DVec3,
    h: DVec3,
    u: DVec3,
    l: DVec3,
    radius: f64,
    t: f64,
    /// Direction for the contour's z (3-D contours), already divided by the segment length.
    z_dir: DVec3,
}

impl SceneBuilder {
    /// A control point with `strips` strips (0: the spline's default) at the turtle.
    pub(super) fn control_point(&mut self, strips: u32, origin: u32) {
        let strips = if strips == 0 {
            self.spline.strips
        } else {
            strips
        };
        let cur = ControlPoint::new(&self.turtle.state, origin);
        if self.spline.bspline {
            self.bspline_point(cur, strips);
            return;
        }
        self.hermite_point(cur, strips);
    }

    fn hermite_point(&mut self, mut cur: ControlPoint, strips: u32) {
        let Some(last) = self.spline.last else {
            self.spline.last = Some(cur);
            self.spline.count = 1;
            if self.spline.closed {
                self.spline.first = vec![cur];
            }
            return;
        };
        if self.geometry.line_style != LineStyle::Pixel {
            if self.geometry.twist {
                self.spline.twist = twist_angle(&last, &cur);
            } else {
                self.spline.twist = 0.0;
                let (u, l) = transport(cur.h, last.h, last.u, 0.0, 0.0);
                cur.u = u;
                cur.l = l;
            }
        }
        self.hermite_segment(&last, &cur, strips);
        self.spline.last = Some(cur);
        self.spline.count += 1;
    }

    /// `@Ge`, `}(k)`: closed splines get their closing points, then the cylinder ends.
    pub(super) fn finish_spline(&mut self, origin: u32) {
        if self.spline.closed {
            let n = if self.spline.bspline { 3 } else { 1 };
            let first: Vec<ControlPoint> = self.spline.first.iter().take(n).copied().collect();
            self.spline.closed = false;
            for mut q in first {
                q.module = origin;
                if self.spline.bspline {
                    self.bspline_point(q, self.spline.strips);
                } else {
                    self.hermite_point(q, self.spline.strips);
                }
            }
        }
        self.spline_flag = 0;
    }

    fn hermite_segment(&mut self, a: &ControlPoint, b: &ControlPoint, strips: u32) {
        let len = a.p.distance(b.p);
        if len < 1e-5 {
            self.spline.end_ring = None;
            return;
        }
        let ta = (a.h * (len * a.d.tangents.1 as f64)).map(f32r);
        let tb = (b.h * (len * b.d.tangents.0 as f64)).map(f32r);
        let curve = Cubic(std::array::from_fn(|k| {
            let (pa, pb) = (a.p[k], b.p[k]);
            [
                f32r(pa),
                ta[k],
                f32r(-3.0 * (pa - pb) - 2.0 * ta[k] - tb[k]),
                f32r(2.0 * (pa - pb) + ta[k] + tb[k]),
            ]
        }));
        let dr = 0.5 * (b.width - a.width);
        let mut r0 = a.d.radius_tangents.1;
        let mut r1 = b.d.radius_tangents.0;
        if b.d.scale_radius_tangents {
            r0[1] *= len;
            r1[1] *= len;
        }
        if r0 == [0.0, 0.0] {
            r0 = [1.0, dr];
        }
        if r1 == [0.0, 0.0] {
            r1 = [1.0, dr];
        }
        let tc = [0.0, r0[0], 3.0 - 2.0 * r0[0] - r1[0], -2.0 + r0[0] + r1[0]];
        let rc = [
            0.5 * a.width,
            r0[1],
            3.0 * dr - 2.0 * r0[1] - r1[1],
            -2.0 * dr + r0[1] + r1[1],
        ];
        let ends = (ta * (1.0 / len), tb * (1.0 / len));
        self.sweep(a, b, strips, &curve, (tc, rc), ends);
    }

    /// A point of a uniform cubic B-spline (`{(3)`, `{(4)`): the first three fill the
    /// window, each further one draws a segment (cpfg-gencyl notes §1.7).
    fn bspline_point(&mut self, cur: ControlPoint, strips: u32) {
        let sp = &mut self.spline;
        if sp.window.len() < 3 {
            sp.window.push(cur);
            if sp.closed {
                sp.first.push(cur);
            }
            sp.count += 1;
            return;
        }
        let [c0, c1, c2] = [sp.window[0], sp.window[1], sp.window[2]];
        let avg = |a: DVec3, b: DVec3, c: DVec3| (a + 4.0 * b + c) / 6.0;
        let a = match sp.last {
            Some(last) if sp.count > 3 => last,
            _ => ControlPoint {
                p: avg(c0.p, c1.p, c2.p),
                ..c1
            },
        };
        let mut e = ControlPoint {
            p: avg(c1.p, c2.p, cur.p),
            module: cur.module,
            ..c2
        };
        let dir = cur.p - c1.p;
        if dir.length() > 0.0 {
            e.h = dir.normalize();
            let (u, l) = transport(e.h, c2.h, c2.u, 0.0, 0.0);
            e.u = u;
            e.l = l;
        }
        sp.window = vec![c1, c2, cur];
        sp.count += 1;
        sp.last = Some(e);
        let len = a.p.distance(e.p);
        if len < 1e-5 {
            self.spline.end_ring = None;
            return;
        }
        let curve = Cubic(std::array::from_fn(|k| {
            let (p0, p1, p2, q) = (c0.p[k], c1.p[k], c2.p[k], cur.p[k]);
            [
                f32r((p0 + 4.0 * p1 + p2) / 6.0),
                f32r((-3.0 * p0 + 3.0 * p2) / 6.0),
                f32r((3.0 * p0 - 6.0 * p1 + 3.0 * p2) / 6.0),
                f32r((-p0 + 3.0 * p1 - 3.0 * p2 + q) / 6.0),
            ]
        }));
        let dr = 0.5 * (e.width - a.width);
        let tc = [0.0, 1.0, 0.0, 0.0];
        let rc = [0.5 * a.width, dr, 0.0, 0.0];
        self.sweep(&a, &e, strips, &curve, (tc, rc), (a.h, e.h));
    }

    /// Sweeps the contour along the curve from `a` to `b` in `strips` strips: rings at
    /// r = k/strips, curve parameter t(r) and radius(r) from the cubics `tr` (cpfg-gencyl
    /// notes §1.4). Lines instead of a mesh unless the line style is cylinder.
    fn sweep(
        &mut self,
        a: &ControlPoint,
        b: &ControlPoint,
        strips: u32,
        curve: &Cubic,
        tr: ([f64; 4], [f64; 4]),
        ends: (DVec3, DVec3),
    ) {
        let (tc, rc) = tr;
        if strips > super::MAX_STRIPS {
            self.warn(format!(
                "a cylinder segment asks for {strips} strips; it gets {}",
                super::MAX_STRIPS
            ));
        }
        let strips = strips.clamp(1, super::MAX_STRIPS);
        let step = f32r(1.0 / strips as f64);
        if self.geometry.line_style != LineStyle::Cylinder {
            let mut prev = a.p;
            let mut r = 0.0f64;
            for _ in 1..strips {
                r = f32r(r + step);
                let p = curve.at(poly(tc, r));
                self.gc_line(prev, a.width, p, a.width, a);
                prev = p;
            }
            self.gc_line(prev, a.width, b.p, b.width, a);
            return;
        }
        if a.d.sides > super::MAX_SIDES {
            self.warn(format!(
                "a cylinder asks for {} sides; it gets {}",
                a.d.sides,
                super::MAX_SIDES
            ));
        }
        let sides = a.d.sides.clamp(3, super::MAX_SIDES);
        let ca = self.sections.get(a.d.contour, sides);
        let cb = self.sections.get(b.d.contour, sides);
        let start = RingPlace {
            p: a.p,
            h: a.h,
            u: a.u,
            l: a.l,
            radius: 0.5 * a.width,
            t: 0.0,
            z_dir: ends.0,
        };
        let mut near = match self.spline.end_ring {
            Some(r) if r.sides == sides && self.spline.mesh.is_some() => r,
            _ => self.add_ring(&start, &ca, &cb, a, None),
        };
        let mut r = 0.0f64;
        for k in 1..=strips {
            let place = if k == strips {
                RingPlace {
                    p: b.p,
                    h: b.h,
                    u: b.u,
                    l: b.l,
                    radius: 0.5 * b.width,
                    t: 1.0,
                    z_dir: ends.1,
                }
            } else {
                r = f32r(r + step);
                let t = poly(tc, r);
                let h = curve.derivative(t).normalize();
                let (u, l) = transport(h, a.h, a.u, self.spline.twist * t, 0.0);
                RingPlace {
                    p: curve.at(t),
                    h,
                    u,
                    l,
                    radius: poly(rc, r),
                    t,
                    z_dir: h,
                }
            };
            let far = self.add_ring(&place, &ca, &cb, a, Some(&near));
            self.strip(&near, &far, !ca.closed, a, b.module);
            let t = ((k - 1) as f64 / strips as f64, k as f64 / strips as f64);
            self.place_hairs((&near, &far), (a, b), t, !ca.closed);
            near = far;
        }
        self.spline.end_ring = Some(near);
    }

    fn gc_line(&mut self, p: DVec3, w0: f64, q: DVec3, w1: f64, a: &ControlPoint) {
        if q.distance_squared(p) <= 1e-5 || w1 <= 0.0 {
            return;
        }
        let appearance = self.appearance(&a.d);
        self.scene.lines.push(Line {
            start: p.as_vec3().into(),
            end: q.as_vec3().into(),
            width_start: w0 as f32,
            width_end: w1 as f32,
            appearance,
            module: a.module,
        });
    }

    /// The mesh of the current cylinder, created on its first ring.
    fn gc_mesh(&mut self, open: bool, d: &Drawing) -> usize {
        if let Some(m) = self.spline.mesh {
            return m;
        }
        self.scene
            .meshes
            .push(Mesh::new(MeshKind::GeneralizedCylinder { open }));
        let tv = (d.texture > 0)
            .then(|| self.geometry.textures.get(d.texture as usize - 1).copied())
            .flatten()
            .unwrap_or_default();
        self.texture_v.resize(self.scene.meshes.len() - 1, None);
        self.texture_v.push(Some(tv));
        if open {
            let mesh = self.scene.meshes.last_mut();
            if let Some(mesh) = mesh {
                mesh.edges = vec![Default::default(), Default::default()];
            }
        }
        let idx = self.scene.meshes.len() - 1;
        self.spline.mesh = Some(idx);
        if !matches!(tv, TextureV::Cpfg { .. }) {
            self.spline.v = 0.0;
        }
        idx
    }

    /// Computes a ring and adds its vertices; `prev` is the ring before it on the cylinder
    /// (None at the start), for texture v.
    fn add_ring(
        &mut self,
        at: &RingPlace,
        ca: &CrossSection,
        cb: &CrossSection,
        a: &ControlPoint,
        prev: Option<&RingRef>,
    ) -> RingRef {
        let sides = ca.points.len() - 1;
        let mut s = std::mem::take(&mut self.ring_scratch);
        s.positions.clear();
        s.normals.clear();
        s.tangents.clear();
        let t = at.t;
        for i in 0..=sides {
            let (pa, pb) = (
                ca.points[i],
                cb.points.get(i).copied().unwrap_or(ca.points[i]),
            );
            let (na, nb) = (
                ca.normals[i],
                cb.normals.get(i).copied().unwrap_or(ca.normals[i]),
            );
            let c = at.radius * ((1.0 - t) * DVec3::from(pa) + t * DVec3::from(pb));
            let n = [(1.0 - t) * na[0] + t * nb[0], (1.0 - t) * na[1] + t * nb[1]];
            let pos = at.p + at.u * c.x - at.l * c.y + at.z_dir * c.z;
            let normal = (at.u * n[0] + at.l * -n[1]).normalize_or(at.u);
            let tangent = (at.u * n[1] + at.l * n[0]).normalize_or(at.l);
            let w = if normal.cross(tangent).dot(at.h) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            s.positions.push(pos);
            s.normals.push(normal);
            s.tangents.push(tangent.as_vec3().extend(w).into());
        }
        let mid = if sides.is_multiple_of(2) {
            s.positions[sides / 2]
        } else {
            let (p, q) = (s.positions[sides / 2], s.positions[sides / 2 + 1]);
            0.5 * (p + q)
        };
        let rim: f64 = s.positions.windows(2).map(|w| w[0].distance(w[1])).sum();
        let mesh_index = self.gc_mesh(!ca.closed, &a.d);
        let tv = self.texture_v[mesh_index].unwrap_or_default();
        if let Some(prev) = prev {
            self.spline.v += match tv {
                TextureV::Cpfg {
                    aspect,
                    image_aspect,
                } => {
                    let d = prev.center.distance(at.p);
                    let diameter = 2.0 * at.radius;
                    if diameter > 0.0 && aspect != 0.0 {
                        d / (std::f64::consts::PI * diameter) * image_aspect / aspect
                    } else {
                        0.0
                    }
                }
                TextureV::OnePass { aspect, surface } => {
                    let m = if surface {
                        prev.mid.distance(mid)
                    } else {
                        prev.center.distance(at.p)
                    };
                    if aspect != 0.0 { m / aspect } else { 0.0 }
                }
                TextureV::TwoPass { surface, .. } => {
                    if surface {
                        prev.mid.distance(mid)
                    } else {
                        prev.center.distance(at.p)
                    }
                }
            };
        }
        let v = self.spline.v;
        for p in &s.positions {
            self.volume.add(*p);
        }
        let mesh = &mut self.scene.meshes[mesh_index];
        let first = mesh.positions.len() as u32;
        for i in 0..=sides {
            let u = (1.0 - i as f64 / sides as f64).max(0.0);
            mesh.vertex(
                s.positions[i].as_vec3().into(),
                s.normals[i].as_vec3().into(),
                [u as f32, v as f32],
                s.tangents[i],
            );
        }
        if let [left, right] = &mut mesh.edges[..] {
            left.points.push(s.positions[0].as_vec3().into());
            right.points.push(s.positions[sides].as_vec3().into());
        }
        self.ring_scratch = s;
        RingRef {
            first_vertex: first,
            sides: sides as u32,
            center: at.p,
            mid,
            rim,
        }
    }

    /// The triangles between two rings: `(F[i−1], F[i], N[i−1])`, `(N[i−1], F[i], N[i])`
    /// as cpfg writes them (front), and on open contours the same reversed (back).
    fn strip(
        &mut self,
        near: &RingRef,
        far: &RingRef,
        two_sided: bool,
        a: &ControlPoint,
        module: u32,
    ) {
        let appearance = self.appearance(&a.d);
        let Some(mi) = self.spline.mesh else {
            return;
        };
        let mesh = &mut self.scene.meshes[mi];
        let first_triangle = mesh.triangles.len() as u32;
        let (n0, f0) = (near.first_vertex, far.first_vertex);
        for i in 1..=near.sides {
            let (fa, fb, na, nb) = (f0 + i - 1, f0 + i, n0 + i - 1, n0 + i);
            mesh.triangle([fa, fb, na], Side::Front, appearance, module);
            mesh.triangle([na, fb, nb], Side::Front, appearance, module);
        }
        if two_sided {
            for i in 1..=near.sides {
                let (fa, fb, na, nb) = (f0 + i - 1, f0 + i, n0 + i - 1, n0 + i);
                mesh.triangle([fa, na, fb], Side::Back, appearance, module);
                mesh.triangle([na, nb, fb], Side::Back, appearance, module);
            }
        }
        mesh.segments.push(Segment {
            axis: near.center.distance(far.center) as f32,
            mid_arc: near.mid.distance(far.mid) as f32,
            top_rim: far.rim as f32,
            bottom_rim: near.rim as f32,
            first_triangle,
            triangles: mesh.triangles.len() as u32 - first_triangle,
            module,
        });
    }
}

/// The second pass of the thesis's two-pass scheme (Eq. 6.5): v = m/m_max·T.
pub(super) fn finish_texture_v(mesh: &mut Mesh, tv: TextureV) {
    let TextureV::TwoPass { tiles, .. } = tv else {
        return;
    };
    let max = mesh.uvs.iter().map(|uv| uv[1]).fold(0.0f32, f32::max);
    if max <= 0.0 {
        return;
    }
    for uv in &mut mesh.uvs {
        uv[1] = (uv[1] as f64 / max as f64 * tiles) as f32;
    }
}
