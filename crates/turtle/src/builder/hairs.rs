//! Hairs on generalized cylinders (thesis §7.2–7.3): Mitchell's point-diffusion texture
//! tiled over every strip of a cylinder, unfolded, in scanline order along the cylinder
//! (Fig. 7.2), scaled so that density 1 is one hair per unit of surface area; each
//! attachment point takes a template by the placement probabilities and a frame from the
//! surface (§7.2.2) turned by the wrap, incline and twist angles (§7.3.3).
//!
//! Elements are laid out in the strip's parameters (u around the contour, s along the
//! axis) with a spacing from the strip's mean circumference and length, so the inner arc
//! of a bend, whose surface is shorter, gets more hairs per area, as the thesis observes
//! on poppy stems (§7.3.1).

use super::SceneBuilder;
use super::gencyl::{ControlPoint, RingRef};
use crate::hair::{HairProperties, HairProperty, HairSite as Site, HairState};
use glam::{DVec3, Mat3, Quat, Vec3};
use sprig_hair::{PointDiffusion, SplitMix64};
use sprig_scene::{Hair, HairSite, HairTemplate};

/// The share of the diffusion texture's elements that are attachment points.
const FILL: f32 = 0.1;
/// More hairs than this on one strip is a mistake in units, not fuzz (a density meant
/// per square millimetre on a model in metres); the strip gets none and a warning.
const MAX_HAIRS_PER_STRIP: f64 = 1e6;
/// Hairs in a whole scene at most: 5·10⁷ take 2.2 GB before any renderer's copy.
const MAX_HAIRS: usize = 50_000_000;

/// The placement state of a cylinder (saved by `[` with it): how far along it rows run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct HairRows {
    /// Length along the cylinder before the current strip, in the model's units.
    pub along: f64,
}

/// One strip's corners: ring vertex positions and normals, near ring then far ring.
struct Strip {
    near: Vec<(DVec3, DVec3)>,
    far: Vec<(DVec3, DVec3)>,
}

impl Strip {
    /// Position, normal and height vector (along the cylinder) at (u, s).
    fn at(&self, u: f64, s: f64) -> (DVec3, DVec3, DVec3) {
        let sides = self.near.len() - 1;
        let k = (u * sides as f64).clamp(0.0, sides as f64);
        let q = (k as usize).min(sides - 1);
        let f = k - q as f64;
        let lerp = |r: &[(DVec3, DVec3)]| (r[q].0.lerp(r[q + 1].0, f), r[q].1.lerp(r[q + 1].1, f));
        let ((pn, nn), (pf, nf)) = (lerp(&self.near), lerp(&self.far));
        let p = pn.lerp(pf, s);
        let n = nn.lerp(nf, s).normalize_or(DVec3::Y);
        let h = (pf - pn).normalize_or(DVec3::Y);
        (p, n, h)
    }

    fn circumference(r: &[(DVec3, DVec3)]) -> f64 {
        r.windows(2).map(|w| w[0].0.distance(w[1].0)).sum()
    }

    fn length(&self) -> f64 {
        let n = self.near.len() as f64;
        self.near
            .iter()
            .zip(&self.far)
            .map(|(a, b)| a.0.distance(b.0))
            .sum::<f64>()
            / n
    }
}

/// A property between the strip's two control points at t, randomized by ξ ∈ [0, 1).
fn property(a: HairProperty, b: HairProperty, t: f64, xi: f32, girth: Option<f32>) -> f32 {
    let t = t as f32;
    let value = a.value + (b.value - a.value) * t;
    let rng = a.rng + (b.rng - a.rng) * t;
    (value + (2.0 * xi - 1.0) * rng) * girth.unwrap_or(1.0)
}

impl SceneBuilder {
    /// Places the hairs of the strip between rings `near` and `far`, which lie at
    /// `t0`, `t1` of the segment from control point `a` to `b`.
    pub(super) fn place_hairs(
        &mut self,
        (near, far): (&RingRef, &RingRef),
        (a, b): (&ControlPoint, &ControlPoint),
        (t0, t1): (f64, f64),
        open: bool,
    ) {
        // The modules before a segment's closing control point set it (Algorithm 5:
        // `@Hl(len) … f(ds) @Gc`): it is hairy by `b`'s switches.
        let on = b.hair.on;
        let Some(mesh) = self.spline.mesh else {
            return;
        };
        let strip = {
            let m = &self.scene.meshes[mesh];
            let ring = |r: &RingRef| -> Vec<(DVec3, DVec3)> {
                (0..=r.sides)
                    .map(|i| {
                        let v = (r.first_vertex + i) as usize;
                        (
                            DVec3::from(Vec3::from(m.positions[v])),
                            DVec3::from(Vec3::from(m.normals[v])),
                        )
                    })
                    .collect()
            };
            Strip {
                near: ring(near),
                far: ring(far),
            }
        };
        let length = strip.length();
        let along = self.spline.hair_rows.along;
        self.spline.hair_rows.along += length;
        if !on.iter().any(|&x| x) || strip.near.len() < 2 || length <= 0.0 {
            return;
        }
        for site in Site::ALL {
            let edge = site == Site::Edge;
            if !on[site as usize] || (edge && !open) {
                continue;
            }
            self.place_site(&strip, site, (a, b), (t0, t1), along, mesh);
        }
    }

    fn place_site(
        &mut self,
        strip: &Strip,
        site: Site,
        (a, b): (&ControlPoint, &ControlPoint),
        (t0, t1): (f64, f64),
        along: f64,
        mesh: usize,
    ) {
        // Properties run from `a`'s to `b`'s across the segment (§7.3), from `b`'s alone
        // where hairs were off at `a` (its values were never meant for these hairs).
        let pb = b.hair.properties[site as usize];
        let pa = if a.hair.on[site as usize] {
            a.hair.properties[site as usize]
        } else {
            pb
        };
        let mid = 0.5 * (t0 + t1);
        let density = property(pa.density, pb.density, mid, 0.5, None) as f64;
        if density <= 0.0 {
            return;
        }
        let length = strip.length();
        let circumference =
            0.5 * (Strip::circumference(&strip.near) + Strip::circumference(&strip.far));
        if self.scene.hairs.len() >= MAX_HAIRS {
            self.warn(format!(
                "the scene holds {MAX_HAIRS} hairs, the most sprig places; the rest are left out"
            ));
            return;
        }
        let spacing = (FILL as f64 / density).sqrt();
        // Edge hairs: a row of elements along each edge, spaced as the surface's.
        let expected = if site == Site::Edge {
            2.0 * length / spacing * FILL as f64
        } else {
            circumference * length * density
        };
        if expected > MAX_HAIRS_PER_STRIP {
            self.warn(format!(
                "a cylinder strip would carry {expected:.0} hairs (density {density} on {:.3} units of area); it gets none",
                circumference * length
            ));
            return;
        }
        if self.geometry.hair_templates.is_empty() {
            self.warn(
                "hairs are on but the view file names no templates (`hair: file1 … fileN`): they are drawn as straight hairs of length 1".into(),
            );
        }
        let known = self.geometry.functions.len();
        let all = [pa, pb].map(|p| [p.density, p.length, p.radius, p.incline, p.twist, p.wrap]);
        if let Some(f) = all
            .iter()
            .flatten()
            .map(|x| x.function)
            .find(|&f| f as usize > known)
        {
            self.warn(format!(
                "a hair property names function {f}, but the view file has {known} `function:`s: the property is not modulated"
            ));
        }
        let texture = self.hair_texture();
        let rows_from = (along / spacing - 0.5).ceil().max(0.0) as u64;
        let rows_to = ((along + length) / spacing - 0.5).ceil().max(0.0) as u64;
        let columns = if site == Site::Edge {
            2
        } else {
            (circumference / spacing).ceil().max(1.0) as u64
        };
        for j in rows_from..rows_to {
            let s = (((j as f64 + 0.5) * spacing - along) / length).clamp(0.0, 1.0);
            for i in 0..columns {
                // Edge rows read the texture's first and middle columns.
                let ti = if site == Site::Edge {
                    i * texture.width() as u64 / 2
                } else {
                    i
                };
                if !texture.is_on(ti as u32, (j % u32::MAX as u64) as u32) {
                    continue;
                }
                let u = if site == Site::Edge {
                    i as f64
                } else {
                    (i as f64 + 0.5) / columns as f64
                };
                let t = t0 + (t1 - t0) * s;
                let seed = hash(&[mesh as u64, j, i, site as u64]);
                if let Some(hair) = self.hair_at(strip, site, (&pa, &pb), (u, s, t), seed, b) {
                    self.scene.hairs.push(hair);
                }
            }
        }
    }

    /// The hair at (u, s) of the strip (§7.2.2, §7.3.3); `b` gives the templates' probabilities and
    /// the material.
    fn hair_at(
        &mut self,
        strip: &Strip,
        site: Site,
        (pa, pb): (&HairProperties, &HairProperties),
        (u, s, t): (f64, f64, f64),
        seed: u64,
        a: &ControlPoint,
    ) -> Option<Hair> {
        let mut rng = SplitMix64::new(seed);
        let (p, n, h) = strip.at(u, s);
        let girth = |f: u16| {
            (f > 0).then(|| {
                self.geometry
                    .functions
                    .get(f as usize - 1)
                    .map_or(1.0, |func| func.value(u) as f32)
            })
        };
        let prop = |rng: &mut SplitMix64, x: fn(&HairProperties) -> HairProperty| {
            let (xa, xb) = (x(pa), x(pb));
            property(xa, xb, t, rng.next_f32(), girth(xa.function))
        };
        let length = prop(&mut rng, |p| p.length);
        let radius = prop(&mut rng, |p| p.radius);
        let incline = prop(&mut rng, |p| p.incline);
        let twist = prop(&mut rng, |p| p.twist);
        let wrap = prop(&mut rng, |p| p.wrap);
        if !(length > 0.0 && radius >= 0.0) {
            return None;
        }
        let (n, h) = (n.as_vec3(), h.as_vec3());
        // The hair vertex vector: the shading normal (the back's is negated), or on an
        // edge the edge vector h × n, pointing away from the surface.
        let d0 = match site {
            Site::Front => n,
            Site::Back => -n,
            Site::Edge => {
                let e = h.cross(n).normalize_or(n);
                if u < 0.5 { e } else { -e }
            }
        };
        let normal = if site == Site::Back { -n } else { n };
        let incline_axis = normal.cross(h).normalize_or(Vec3::X);
        let wrap_axis = normal.cross(incline_axis).normalize_or(Vec3::Z);
        let d = Quat::from_axis_angle(incline_axis, incline.to_radians())
            * (Quat::from_axis_angle(wrap_axis, wrap.to_radians()) * d0);
        let template = self.choose_template(&a.hair, site, rng.next_f32());
        let t = &self.scene.hair_templates[template];
        let rotation = Quat::from_axis_angle(d, twist.to_radians()) * frame(t, d, incline_axis);
        let material = a.hair.material.or(a.d.material);
        let appearance = self.appearance(&crate::Drawing { material, ..a.d });
        Some(Hair {
            base: p.as_vec3().into(),
            rotation: rotation.normalize().to_array(),
            length,
            radius,
            template: template as u16,
            site: match site {
                Site::Front => HairSite::Front,
                Site::Back => HairSite::Back,
                Site::Edge => HairSite::Edge,
            },
            appearance,
        })
    }

    /// A template index by the placement probabilities (`@Hp` at the site, else the view
    /// file's), renormalized to sum to 1.
    fn choose_template(&self, hair: &HairState, site: Site, xi: f32) -> usize {
        let n = self.scene.hair_templates.len();
        let weights: Vec<f64> = match hair.probabilities[site as usize] {
            Some(p) => (0..n)
                .map(|k| p.as_slice().get(k).copied().unwrap_or(0.0) as f64)
                .collect(),
            None => self.geometry.hair_probabilities.clone(),
        };
        let total: f64 = weights.iter().take(n).sum();
        if total.is_nan() || total <= 0.0 {
            return 0;
        }
        let mut x = xi as f64 * total;
        for (k, w) in weights.iter().take(n).enumerate() {
            if x < *w {
                return k;
            }
            x -= w;
        }
        n - 1
    }

    /// Hairs on a placed bicubic surface (beyond the thesis, which placed them on
    /// generalized cylinders only): each patch's grid of `(s + 1) × (t + 1)` vertices, in
    /// world space, is tiled row by row as a cylinder's strips are, front and back.
    pub(super) fn place_surface_hairs(
        &mut self,
        instance: usize,
        (sp, tp, patches): (u32, u32, usize),
        origin: u32,
    ) {
        let st = self.turtle.state;
        if !(st.hair.on[Site::Front as usize] || st.hair.on[Site::Back as usize]) {
            return;
        }
        let cp = ControlPoint::new(&st, origin);
        let inst = &self.scene.instances[instance];
        let linear = Mat3::from_cols(
            Vec3::from(inst.linear[0]),
            Vec3::from(inst.linear[1]),
            Vec3::from(inst.linear[2]),
        );
        let normal_matrix = linear.inverse().transpose();
        let translation = Vec3::from(inst.translation);
        let mesh = &self.scene.prototypes[inst.prototype];
        let (sp, tp) = (sp.max(1) as usize, tp.max(1) as usize);
        let per_patch = (sp + 1) * (tp + 1);
        if mesh.positions.len() < per_patch * patches {
            return;
        }
        let world = |v: usize| {
            let p = linear * Vec3::from(mesh.positions[v]) + translation;
            let n = (normal_matrix * Vec3::from(mesh.normals[v])).normalize_or(Vec3::Y);
            (p.as_dvec3(), n.as_dvec3())
        };
        let mut strips = Vec::new();
        for patch in 0..patches {
            for a in 0..sp {
                let row = |a: usize| -> Vec<(DVec3, DVec3)> {
                    (0..=tp)
                        .map(|b| world(patch * per_patch + a * (tp + 1) + b))
                        .collect()
                };
                strips.push((
                    patch,
                    Strip {
                        near: row(a),
                        far: row(a + 1),
                    },
                ));
            }
        }
        // One seed space per instance, apart from the cylinders' meshes.
        let id = (1usize << 40) + instance;
        let mut along = vec![0.0; patches];
        for (patch, strip) in strips {
            let length = strip.length();
            if length > 0.0 {
                for site in [Site::Front, Site::Back] {
                    if st.hair.on[site as usize] {
                        self.place_site(
                            &strip,
                            site,
                            (&cp, &cp),
                            (0.0, 1.0),
                            along[patch],
                            id + (patch << 20),
                        );
                    }
                }
            }
            along[patch] += length;
        }
    }

    /// The point-diffusion texture every cylinder tiles (made once).
    fn hair_texture(&mut self) -> std::rc::Rc<PointDiffusion> {
        self.hair_texture
            .get_or_insert_with(|| {
                // The size and fill are constants in range: `new` cannot fail.
                std::rc::Rc::new(
                    PointDiffusion::with_default_size(FILL, 1).expect("constant parameters"),
                )
            })
            .clone()
    }
}

/// The rotation taking the template's frame (its first segment, and the template's x
/// made perpendicular to it) onto the hair's (direction `d`, and the incline axis made
/// perpendicular to it).
fn frame(t: &HairTemplate, d: Vec3, incline_axis: Vec3) -> Quat {
    let ta = t.axis();
    let tx =
        perpendicular(Vec3::X, ta).unwrap_or_else(|| perpendicular(Vec3::Z, ta).unwrap_or(Vec3::Z));
    let wx = perpendicular(incline_axis, d).unwrap_or_else(|| {
        perpendicular(Vec3::X, d).unwrap_or_else(|| perpendicular(Vec3::Z, d).unwrap_or(Vec3::Z))
    });
    let from = Mat3::from_cols(ta, tx, ta.cross(tx));
    let to = Mat3::from_cols(d, wx, d.cross(wx));
    Quat::from_mat3(&(to * from.transpose()))
}

/// `v` made perpendicular to the unit vector `to`, normalized; `None` if parallel.
fn perpendicular(v: Vec3, to: Vec3) -> Option<Vec3> {
    let p = v - to * v.dot(to);
    (p.length_squared() > 1e-8).then(|| p.normalize())
}

/// A seed from the hair's place (mesh, row, column, site): the same hairs on any run.
fn hash(parts: &[u64]) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    for &p in parts {
        h = (h ^ p).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 31;
    }
    h
}
