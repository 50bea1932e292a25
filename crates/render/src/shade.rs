//! Shade trees made by material modules (thesis §4.6) for the path tracer. A tree is
//! compiled once into an arena of [`Op`]s and evaluated at every shading point by
//! recursion over the arena (no allocation): colour nodes (`texture_rgb`, `blend` of
//! colours, constants) feed BSDF nodes (`lambert`, `phong`, `blend` of two BSDFs by a
//! weight that may itself vary, `material`'s surface, `bumpmap`'s shader with its
//! `texture_bumpmap_normal` height texture perturbing the shading normal, `leaf_bdf` with
//! its diffuse colours from nodes for either side). The
//! `transmission` node transmits diffusely (a BSDF lobe: path tracing carries the light
//! through; shadow rays pass only with a shadow shader, which would count that light
//! twice). The `material` conglomerate's `shadow_scale` becomes the material's shadow transmittance
//! (§5.3.1). Node types the path tracer lacks are reported once and shade neutral grey.

use crate::bsdf::{Bsdf, Leaf, Material};
use crate::hair_bsdf::{HairModel, HairParams};
use crate::hair_chiang::ChiangParams;
use crate::math::{Vec2, Vec3};
use crate::texture::Texture;
use crate::venation::{Channel, TextureSource, VenationJob};
use sprig_material::shade_node::{
    LeafBdf, Outline as OutlineNode, TextureRgb, Venation as VenationNode,
};
use sprig_material::{CreateMaterial, Input, MaterialLibrary, NodeId, Rgb, ShadeNode};
use sprig_pattern::{Outline, ParallelVeins, VeinParams};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// One node of a compiled tree; children are indices into the tree's arena.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Color(Vec3),
    /// A texture of the render scene, looked up at the shading point's uv (wrapping or
    /// clamped to the edges).
    Texture(u32, bool),
    /// `w · a + (1 − w) · b` (thesis Fig. 6.9; w: a colour node, its mean is the weight).
    Mix {
        w: u32,
        a: u32,
        b: u32,
    },
    Lambert {
        diffuse: u32,
    },
    Phong {
        diffuse: u32,
        specular: u32,
        exponent: f32,
        scale: f32,
    },
    /// Diffuse transmission of `color` × `strength` (nothing reflected).
    Transmission {
        color: u32,
        strength: f32,
    },
    /// The translucent outline's weight (thesis §6.2.1): the blade's width from
    /// `ShadeTree::widths[width]` (a width function of v) or, without one, from the
    /// surface's geometry (|∂p/∂u|, u spanning the blade); `perpendicular` measures the
    /// rim perpendicular to the edge (with a width function).
    Outline {
        outline: Outline,
        width: Option<u32>,
        perpendicular: bool,
    },
    /// Parallel veins' weight (thesis §6.2.3, Algorithm 4): `ShadeTree::veins[pattern]`,
    /// the blade's width as for `Outline`.
    Veins {
        pattern: u32,
        width: Option<u32>,
    },
    /// The leaf and petal BDF (thesis Algorithm 3); `back`: the back side's diffuse
    /// colour node, if it differs.
    Leaf {
        diffuse: u32,
        back: Option<u32>,
        specular: u32,
        /// The constant parameters (the diffuse and specular colours come from nodes).
        params: Leaf,
    },
    /// Hair shading (thesis §7.4, `crate::hair_bsdf`): its colours from nodes. On hairs
    /// the integrator takes the material's [`HairParams`] (evaluated once, as hairs have
    /// no texture coordinates); on a surface it shades as Phong of its colours.
    Hair {
        diffuse: u32,
        specular: u32,
        power: f32,
        backscatter: f32,
        /// 0 Kajiya–Kay with backscatter, 1 Chiang et al. 2016 (others are 0).
        model: i32,
        /// Chiang's β_m = β_n.
        roughness: f32,
        eta: f32,
        /// The cuticle scales' tilt α, degrees.
        tilt: f32,
    },
}

/// A compiled shade tree: its arena and the root (a BSDF node).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadeTree {
    pub ops: Vec<Op>,
    pub root: u32,
    /// `bumpmap` with `texture_bumpmap_normal`: the height texture and its bump scale.
    pub bump: Option<(u32, f32)>,
    /// Width functions of outlines and veins, sampled.
    pub widths: Vec<Arc<WidthTable>>,
    /// Vein patterns (shared by trees with the same parameters).
    pub veins: Vec<Arc<ParallelVeins>>,
    /// Whether evaluation needs the surface's derivatives (`eval_on`).
    pub geometry: bool,
}

/// A width function (`.func`, thesis §6.2.1) sampled at 257 points over [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct WidthTable {
    samples: Vec<f32>,
}

impl WidthTable {
    const STEPS: usize = 256;

    pub fn new(f: &sprig_companion::Function) -> WidthTable {
        let samples = f.sampled(Self::STEPS + 1);
        WidthTable { samples }
    }

    /// The width at `x` (clamped to [0, 1]), interpolated linearly.
    pub fn at(&self, x: f32) -> f32 {
        let t = x.clamp(0.0, 1.0) * Self::STEPS as f32;
        let i = (t as usize).min(Self::STEPS - 1);
        let f = t - i as f32;
        self.samples[i] * (1.0 - f) + self.samples[i + 1] * f
    }

    /// The samples, uniform over [0, 1].
    pub fn samples(&self) -> &[f32] {
        &self.samples
    }

    /// dW/dx at `x`.
    pub fn slope(&self, x: f32) -> f32 {
        let i = ((x.clamp(0.0, 1.0) * Self::STEPS as f32) as usize).min(Self::STEPS - 1);
        (self.samples[i + 1] - self.samples[i]) * Self::STEPS as f32
    }
}

impl ShadeTree {
    /// The shading normal `n` perturbed by the bump map: the surface is displaced along
    /// `n` by `bump_scale` × height × 1 % of its texture-space extent (so the scale does
    /// not depend on the model's units), and the normal of the displaced surface is
    /// taken (Blinn 1978).
    pub fn bump_normal(
        &self,
        uv: Vec2,
        n: Vec3,
        dpdu: Vec3,
        dpdv: Vec3,
        textures: &[Texture],
    ) -> Vec3 {
        let Some((t, scale)) = self.bump else {
            return n;
        };
        let Some(tex) = textures
            .get(t as usize)
            .filter(|t| t.width > 0 && t.height > 0)
        else {
            return n;
        };
        if dpdu == Vec3::ZERO || dpdv == Vec3::ZERO {
            return n;
        }
        let h = |u: f32, v: f32| tex.lookup(Vec2::new(u, v)).element_sum() / 3.0;
        let (du, dv) = (1.0 / tex.width as f32, 1.0 / tex.height as f32);
        let extent = 0.01 * (dpdu.length() + dpdv.length()) / 2.0;
        let k = scale * extent;
        let dhdu = (h(uv.x + du, uv.y) - h(uv.x - du, uv.y)) / (2.0 * du) * k;
        let dhdv = (h(uv.x, uv.y + dv) - h(uv.x, uv.y - dv)) / (2.0 * dv) * k;
        let (pu, pv) = (dpdu + n * dhdu, dpdv + n * dhdv);
        let b = pu.cross(pv).normalize_or_zero();
        if b == Vec3::ZERO {
            return n;
        }
        if b.dot(n) < 0.0 { -b } else { b }
    }

    /// The BSDF at texture coordinates `uv`, seen from the surface's front or back, where
    /// the surface's derivatives are not known (outlines without a width function see no
    /// rim).
    pub fn eval(&self, uv: Vec2, back: bool, textures: &[Texture]) -> Bsdf {
        self.eval_on(uv, back, (Vec3::ZERO, Vec3::ZERO), textures)
    }

    /// The BSDF at `uv` of a surface with derivatives `(∂p/∂u, ∂p/∂v)` there, point
    /// sampled.
    pub fn eval_on(
        &self,
        uv: Vec2,
        back: bool,
        (dpdu, dpdv): (Vec3, Vec3),
        textures: &[Texture],
    ) -> Bsdf {
        let s = Surface {
            uv,
            back,
            dpdu,
            dpdv,
            footprint: 0.0,
        };
        self.eval_at(&s, textures)
    }

    /// The BSDF at a shading point.
    pub fn eval_at(&self, s: &Surface, textures: &[Texture]) -> Bsdf {
        let at = At { s: *s, textures };
        self.bsdf(self.root, &at, 0)
    }

    /// The hair parameters of a tree whose root is a `hair` node, its colours evaluated
    /// at the middle of texture space (hairs have no texture coordinates of their own).
    pub fn hair(&self) -> Option<HairParams> {
        let Some(&Op::Hair {
            diffuse,
            specular,
            power,
            backscatter,
            model,
            roughness,
            eta,
            tilt,
        }) = self.ops.get(self.root as usize)
        else {
            return None;
        };
        let at = At {
            s: Surface {
                uv: Vec2::splat(0.5),
                back: false,
                dpdu: Vec3::ZERO,
                dpdv: Vec3::ZERO,
                footprint: 0.0,
            },
            textures: &[],
        };
        let color = self.color(diffuse, &at, 1);
        let params = HairParams::new(color, self.color(specular, &at, 1), power, backscatter);
        Some(match model {
            // Chiang's hair takes its colour from `diffuse`, unscaled by `specular`.
            1 => params.with_model(HairModel::Chiang(ChiangParams::from_color(
                color, roughness, eta, tilt,
            ))),
            _ => params,
        })
    }

    /// The blade's width at the point: from the width function, else the geometry's.
    fn blade_width(&self, width: Option<u32>, s: &Surface) -> f32 {
        match width.and_then(|i| self.widths.get(i as usize)) {
            Some(f) => f.at(s.uv.y),
            None => s.dpdu.length(),
        }
    }

    fn veins(&self, pattern: u32, width: Option<u32>, at: &At) -> f32 {
        let s = &at.s;
        let Some(p) = self.veins.get(pattern as usize) else {
            return 0.0;
        };
        let w = self.blade_width(width, s);
        p.weight(s.uv.x, s.uv.y, w, s.footprint_u(s.dpdu.length()))
    }

    fn outline(&self, o: &Outline, width: Option<u32>, perpendicular: bool, at: &At) -> f32 {
        let s = &at.s;
        let v = s.uv.y;
        let across = s.dpdu.length();
        let (w, slope) = match width.and_then(|i| self.widths.get(i as usize)) {
            Some(f) => {
                let len = s.dpdv.length();
                let slope = (perpendicular && len > 0.0).then(|| f.slope(v) / len);
                (f.at(v), slope)
            }
            None => (across, None),
        };
        o.weight(s.uv.x, w, slope, s.footprint_u(across))
    }

    fn color(&self, i: u32, at: &At, depth: u32) -> Vec3 {
        if depth > 64 {
            return Vec3::splat(0.5);
        }
        match self.ops.get(i as usize) {
            Some(Op::Color(c)) => *c,
            Some(Op::Texture(t, wrap)) => at
                .textures
                .get(*t as usize)
                .map_or(Vec3::ONE, |t| t.sample(at.s.uv, *wrap)),
            Some(Op::Mix { w, a, b }) => {
                let w = self.color(*w, at, depth + 1).element_sum() / 3.0;
                let a = self.color(*a, at, depth + 1);
                self.color(*b, at, depth + 1).lerp(a, w)
            }
            Some(Op::Outline {
                outline,
                width,
                perpendicular,
            }) => Vec3::splat(self.outline(outline, *width, *perpendicular, at)),
            Some(Op::Veins { pattern, width }) => Vec3::splat(self.veins(*pattern, *width, at)),
            Some(
                Op::Lambert { .. } | Op::Phong { .. } | Op::Transmission { .. } | Op::Hair { .. },
            ) => self.bsdf(i, at, depth + 1).diffuse,
            Some(Op::Leaf { diffuse, back, .. }) => {
                let d = if at.s.back {
                    back.unwrap_or(*diffuse)
                } else {
                    *diffuse
                };
                self.color(d, at, depth + 1)
            }
            None => Vec3::splat(0.5),
        }
    }

    fn bsdf(&self, i: u32, at: &At, depth: u32) -> Bsdf {
        let grey = Bsdf {
            diffuse: Vec3::splat(0.5),
            ..Bsdf::default()
        };
        if depth > 64 {
            return grey;
        }
        let unit = |c: Vec3| c.clamp(Vec3::ZERO, Vec3::ONE);
        match self.ops.get(i as usize) {
            Some(Op::Lambert { diffuse }) => Bsdf {
                diffuse: unit(self.color(*diffuse, at, depth + 1)),
                ..Bsdf::default()
            },
            Some(Op::Transmission { color, strength }) => Bsdf {
                transmission: unit(self.color(*color, at, depth + 1) * *strength),
                ..Bsdf::default()
            },
            Some(Op::Phong {
                diffuse,
                specular,
                exponent,
                scale,
            }) => {
                let m = Material::phong(
                    self.color(*diffuse, at, depth + 1).max(Vec3::ZERO),
                    self.color(*specular, at, depth + 1).max(Vec3::ZERO),
                    *exponent,
                    *scale,
                );
                Bsdf {
                    diffuse: m.diffuse,
                    specular: m.specular,
                    exponent: m.exponent,
                    ..Bsdf::default()
                }
            }
            Some(Op::Hair {
                diffuse,
                specular,
                power,
                ..
            }) => {
                let m = Material::phong(
                    self.color(*diffuse, at, depth + 1).max(Vec3::ZERO),
                    self.color(*specular, at, depth + 1).max(Vec3::ZERO),
                    *power,
                    1.0,
                );
                Bsdf {
                    diffuse: m.diffuse,
                    specular: m.specular,
                    exponent: m.exponent,
                    ..Bsdf::default()
                }
            }
            Some(Op::Leaf {
                diffuse,
                back,
                specular,
                params,
            }) => {
                let d = if at.s.back {
                    back.unwrap_or(*diffuse)
                } else {
                    *diffuse
                };
                Bsdf::leaf(&Leaf {
                    diffuse: self.color(d, at, depth + 1),
                    specular: self.color(*specular, at, depth + 1),
                    ..*params
                })
            }
            Some(Op::Mix { w, a, b }) => {
                let w = self.color(*w, at, depth + 1).element_sum() / 3.0;
                let (a, b) = (self.bsdf(*a, at, depth + 1), self.bsdf(*b, at, depth + 1));
                b.lerp(&a, w.clamp(0.0, 1.0))
            }
            Some(Op::Color(_) | Op::Texture(..) | Op::Outline { .. } | Op::Veins { .. }) => Bsdf {
                diffuse: unit(self.color(i, at, depth + 1)),
                ..Bsdf::default()
            },
            None => grey,
        }
    }
}

/// A shading point: texture coordinates, the side seen, the surface's derivatives (zero
/// where unknown) and the ray cone's half-width there (0: point sampling).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub uv: Vec2,
    pub back: bool,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub footprint: f32,
}

impl Surface {
    /// The footprint in u, for a surface `across` = |∂p/∂u| (object space per unit of u).
    /// The cone is taken as seen head-on: at grazing angles it covers more of the surface
    /// than this, so textures stay a little sharper there than filtered exactly.
    fn footprint_u(&self, across: f32) -> f32 {
        if across > 0.0 {
            self.footprint / across
        } else {
            0.0
        }
    }
}

/// Where a tree is evaluated: the shading point and the scene's textures.
struct At<'t> {
    s: Surface,
    textures: &'t [Texture],
}

/// Compiles trees, collecting the textures they name and what the path tracer lacks.
pub struct Compiler<'a> {
    pub lib: &'a MaterialLibrary,
    /// Where texture files named by `texture_rgb` are found (the model folder).
    pub asset_dir: PathBuf,
    /// The index the first texture named by a tree gets.
    pub texture_base: u32,
    /// Textures named by trees, in index order after `texture_base`.
    pub textures: Vec<TextureSource>,
    texture_index: HashMap<TextureSource, u32>,
    /// Venation patterns to grow for the scene, one per distinct node (issue 12).
    pub venations: Vec<VenationJob>,
    venation_index: HashMap<String, u32>,
    /// Width functions read (`None`: unreadable, warned about once).
    functions: HashMap<PathBuf, Option<Arc<WidthTable>>>,
    /// Vein patterns built, by their parameters' text (floats have no Hash).
    patterns: HashMap<String, Arc<ParallelVeins>>,
    pub warnings: Vec<String>,
}

impl<'a> Compiler<'a> {
    pub fn new(lib: &'a MaterialLibrary, asset_dir: PathBuf, texture_base: u32) -> Self {
        Compiler {
            lib,
            asset_dir,
            texture_base,
            textures: Vec::new(),
            texture_index: HashMap::new(),
            venations: Vec::new(),
            venation_index: HashMap::new(),
            functions: HashMap::new(),
            patterns: HashMap::new(),
            warnings: Vec::new(),
        }
    }

    fn warn(&mut self, w: String) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }
}

impl CreateMaterial for Compiler<'_> {
    type Material = (Material, ShadeTree);

    fn renderer(&self) -> sprig_material::Renderer {
        sprig_material::Renderer::Sprig
    }

    /// The render material of the tree rooted at `root` (its constant parts evaluated at
    /// the middle of texture space, for exporters) and its compiled tree.
    fn create_material(&mut self, root: NodeId) -> (Material, ShadeTree) {
        let mut tree = ShadeTree::default();
        let mut shadow = None;
        match self.typed(root) {
            // The conglomerate: its surface is the tree; its shadow part is static.
            Some(ShadeNode::Material(m)) => {
                shadow = m.shadow.and_then(|s| self.shadow(s));
                if m.displacement.is_some() {
                    self.warn("displacement shaders are not available for SPRIG yet".into());
                }
                tree.root = match m.surface {
                    Some(s) => self.bsdf(s, &mut tree, 0),
                    None => {
                        let c = push(&mut tree, Op::Color(Vec3::splat(0.8)));
                        push(&mut tree, Op::Lambert { diffuse: c })
                    }
                };
            }
            _ => tree.root = self.bsdf(root, &mut tree, 0),
        }
        let b = tree.eval(Vec2::splat(0.5), false, &[]);
        let mut m = Material::lambert(b.diffuse);
        m.specular = b.specular;
        m.exponent = b.exponent;
        m.shadow = shadow;
        m.straight = b.straight;
        m.transmission = b.transmission;
        m.translucent = b.transmission + b.fuzzy + Vec3::splat(b.straight);
        m.hair = tree.hair();
        (m, tree)
    }
}

impl Compiler<'_> {
    /// The node's typed form; one that does not fit its shader is reported.
    fn typed(&mut self, id: NodeId) -> Option<ShadeNode> {
        match ShadeNode::from_node(self.lib.node(id)) {
            Ok(n) => Some(n),
            Err(e) => {
                self.warn(format!("{e} (neutral grey instead)"));
                None
            }
        }
    }

    /// A shadow shader's transmittance (§5.3.1).
    fn shadow(&mut self, id: NodeId) -> Option<Vec3> {
        match self.typed(id)? {
            ShadeNode::ShadowScale(s) => match s.scale {
                Input::Value(c) => Some(linear(c).clamp(Vec3::ZERO, Vec3::ONE)),
                Input::Node(_) => {
                    self.warn("a shadow scale from a sub-material is not available for SPRIG yet (no light passes)".into());
                    Some(Vec3::ZERO)
                }
            },
            other => {
                self.warn(format!(
                    "shadow shader `{}` is not available for SPRIG yet",
                    other.shader()
                ));
                None
            }
        }
    }

    fn grey(tree: &mut ShadeTree) -> u32 {
        push(tree, Op::Color(Vec3::splat(0.5)))
    }

    fn bsdf(&mut self, id: NodeId, tree: &mut ShadeTree, depth: u32) -> u32 {
        if depth > 32 {
            return Self::grey(tree);
        }
        let Some(node) = self.typed(id) else {
            return Self::grey(tree);
        };
        match node {
            ShadeNode::Lambert(l) => {
                let diffuse = self.input(l.diffuse, tree, depth);
                push(tree, Op::Lambert { diffuse })
            }
            ShadeNode::Phong(p) => self.phong(
                p.diffuse,
                p.specular,
                p.coefficient,
                p.specular_scale,
                tree,
                depth,
            ),
            ShadeNode::Gl(g) => self.phong(g.diffuse, g.specular, g.coefficient, 1.0, tree, depth),
            ShadeNode::Blend(b) => {
                let w = self.weight(b.weight, tree, depth);
                let mut side = |c: Input<Rgb>, tree: &mut ShadeTree| match c {
                    Input::Node(n) => self.bsdf(n, tree, depth + 1),
                    Input::Value(c) => {
                        let col = push(tree, Op::Color(linear(c)));
                        push(tree, Op::Lambert { diffuse: col })
                    }
                };
                let a = side(b.a, tree);
                let b = side(b.b, tree);
                push(tree, Op::Mix { w, a, b })
            }
            ShadeNode::Bumpmap(b) => {
                if let Some(bump) = b.bump {
                    self.bump(bump, tree);
                }
                match b.shader {
                    Some(n) => self.bsdf(n, tree, depth + 1),
                    None => push(tree, Op::Color(Vec3::splat(0.8))),
                }
            }
            ShadeNode::LeafBdf(l) => self.leaf(&l, tree, depth),
            ShadeNode::Hair(h) => {
                let diffuse = self.input(h.diffuse, tree, depth);
                let specular = self.input(h.specular, tree, depth);
                push(
                    tree,
                    Op::Hair {
                        diffuse,
                        specular,
                        power: h.specular_power,
                        backscatter: h.backscatter,
                        model: h.model,
                        roughness: h.roughness,
                        eta: h.eta,
                        tilt: h.tilt,
                    },
                )
            }
            ShadeNode::Transmission(t) => {
                let color = self.input(t.color, tree, depth);
                push(
                    tree,
                    Op::Transmission {
                        color,
                        strength: t.strength,
                    },
                )
            }
            ShadeNode::TextureRgb(_)
            | ShadeNode::Outline(_)
            | ShadeNode::ParallelVeins(_)
            | ShadeNode::Venation(_) => self.colour_node(id, tree, depth),
            ShadeNode::Material(_)
            | ShadeNode::TextureBumpmapNormal(_)
            | ShadeNode::ShadowScale(_)
            | ShadeNode::User(_) => {
                self.warn(format!(
                    "shader `{}` is not available for SPRIG yet (neutral grey instead)",
                    node.shader()
                ));
                Self::grey(tree)
            }
        }
    }

    fn phong(
        &mut self,
        diffuse: Input<Rgb>,
        specular: Input<Rgb>,
        exponent: f32,
        scale: f32,
        tree: &mut ShadeTree,
        depth: u32,
    ) -> u32 {
        let diffuse = self.input(diffuse, tree, depth);
        let specular = self.input(specular, tree, depth);
        push(
            tree,
            Op::Phong {
                diffuse,
                specular,
                exponent,
                scale,
            },
        )
    }

    /// `bumpmap`'s height texture (`texture_bumpmap_normal`).
    fn bump(&mut self, id: NodeId, tree: &mut ShadeTree) {
        match self.typed(id) {
            Some(ShadeNode::TextureBumpmapNormal(b)) => {
                if let Some(file) = &b.texture {
                    let t = self.texture(file);
                    if b.project != 3 {
                        self.warn("bump projections other than 3 (the surface's texture coordinates) are not available for SPRIG yet".into());
                    }
                    tree.bump.get_or_insert((t, b.bump_scale));
                }
            }
            Some(ShadeNode::Venation(v)) => {
                if let Some(t) = self.venation(&v, Channel::Height) {
                    tree.bump.get_or_insert((t, v.bump_scale));
                }
            }
            Some(other) => self.warn(format!(
                "bump shader `{}` is not available for SPRIG yet",
                other.shader()
            )),
            None => {}
        }
    }

    /// `leaf_bdf` (thesis Fig. 5.11, Algorithm 3), warning where its reflectance plus
    /// transmittance exceeds 1 (then the path tracer scales its lobes down).
    fn leaf(&mut self, l: &LeafBdf, tree: &mut ShadeTree, depth: u32) -> u32 {
        let diffuse = self.input(l.diffuse, tree, depth);
        let back = l.back_diffuse.map(|b| self.input(b, tree, depth));
        let specular = self.input(l.specular, tree, depth);
        let params = Leaf {
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            specular_power: l.specular_power,
            value: l.value,
            saturation: l.saturation,
            translucency: l.translucency,
            transparency: l.transparency,
            cone_angle: l.cone_angle,
            samples: l.samples.max(1) as u32,
        };
        for (name, side) in [("diffuse", Some(diffuse)), ("back_diffuse", back)] {
            let constant = |i: Option<u32>| match i.and_then(|i| tree.ops.get(i as usize)) {
                Some(Op::Color(c)) => Some(*c),
                _ => None,
            };
            if let (Some(c), Some(spec)) = (constant(side), constant(Some(specular))) {
                let total = Leaf {
                    diffuse: c,
                    specular: spec,
                    ..params
                }
                .total();
                if total.max_element() > 1.0 + 1e-4 {
                    self.warn(format!(
                        "`{}` with {name} {:.3} {:.3} {:.3}: reflectance plus transmittance is {:.3} (more than 1: the surface would give back more light than it receives); sprig scales it down to 1",
                        LeafBdf::SHADER,
                        c.x,
                        c.y,
                        c.z,
                        total.max_element()
                    ));
                }
            }
        }
        push(
            tree,
            Op::Leaf {
                diffuse,
                back,
                specular,
                params,
            },
        )
    }

    /// A colour parameter: a constant (converted to linear RGB), or a sub-shader's colour.
    fn input(&mut self, c: Input<Rgb>, tree: &mut ShadeTree, depth: u32) -> u32 {
        match c {
            Input::Node(n) => self.colour_node(n, tree, depth + 1),
            Input::Value(c) => push(tree, Op::Color(linear(c))),
        }
    }

    /// A weight: a constant, or a sub-shader's colour (its mean is the weight).
    fn weight(&mut self, w: Input<f32>, tree: &mut ShadeTree, depth: u32) -> u32 {
        if let Input::Node(n) = w
            && let Ok(ShadeNode::Venation(v)) = ShadeNode::from_node(self.lib.node(n))
        {
            return match self.venation(&v, Channel::Mask) {
                Some(t) => push(tree, Op::Texture(t, false)),
                None => push(tree, Op::Color(Vec3::ZERO)),
            };
        }
        match w {
            Input::Node(n) => self.colour_node(n, tree, depth + 1),
            Input::Value(x) => push(tree, Op::Color(Vec3::splat(x))),
        }
    }

    /// The index of a texture file named by a tree (each file loaded once).
    fn texture(&mut self, file: &str) -> u32 {
        let path = self.asset_dir.join(file);
        self.texture_of(TextureSource::File(path))
    }

    fn texture_of(&mut self, source: TextureSource) -> u32 {
        let next = self.texture_base + self.textures.len() as u32;
        let t = *self.texture_index.entry(source.clone()).or_insert(next);
        if t == next {
            self.textures.push(source);
        }
        t
    }

    /// A `venation` node's texture (`by_context` where its `output` leaves the choice to
    /// the use); `None` after a warning where the pattern cannot be grown.
    fn venation(&mut self, v: &VenationNode, by_context: Channel) -> Option<u32> {
        let job = match self.venation_job(v) {
            Ok(job) => job,
            Err(e) => {
                self.warn(format!("{e} (no veins)"));
                return None;
            }
        };
        let channel = Channel::of(v.output().ok()?, by_context);
        Some(self.texture_of(TextureSource::Venation { job, channel }))
    }

    /// The job growing `v`'s pattern, shared by every node with the same parameters.
    fn venation_job(&mut self, v: &VenationNode) -> Result<u32, String> {
        let file = v.width_function.as_deref().ok_or_else(|| {
            format!(
                "`{}` needs a `width_function` (the blade's width along its length)",
                VenationNode::SHADER
            )
        })?;
        let widths = self
            .width_function(file)
            .ok_or_else(|| format!("`{}` without its width function", VenationNode::SHADER))?;
        let job = v.job(widths.samples())?;
        let next = self.venations.len() as u32;
        let i = *self.venation_index.entry(job.key.clone()).or_insert(next);
        if i == next {
            self.venations.push(job);
        }
        Ok(i)
    }

    fn colour_node(&mut self, id: NodeId, tree: &mut ShadeTree, depth: u32) -> u32 {
        match self.typed(id) {
            Some(ShadeNode::TextureRgb(t)) => {
                let Some(file) = &t.texture else {
                    self.warn(format!("`{}` without a texture file", TextureRgb::SHADER));
                    return push(tree, Op::Color(Vec3::ONE));
                };
                let i = self.texture(file);
                push(tree, Op::Texture(i, t.wrap != 0))
            }
            Some(ShadeNode::Blend(b)) => {
                let w = self.weight(b.weight, tree, depth);
                let a = self.input(b.a, tree, depth);
                let b = self.input(b.b, tree, depth);
                push(tree, Op::Mix { w, a, b })
            }
            Some(ShadeNode::Outline(o)) => self.outline(&o, tree),
            Some(ShadeNode::ParallelVeins(p)) => self.parallel_veins(&p, tree),
            Some(ShadeNode::Venation(v)) => match self.venation(&v, Channel::Color) {
                Some(t) => push(tree, Op::Texture(t, false)),
                None => push(tree, Op::Color(linear(v.blade_color))),
            },
            // A BSDF where a colour is wanted: its diffuse colour.
            Some(_) => self.bsdf(id, tree, depth + 1),
            None => Self::grey(tree),
        }
    }
}

impl Compiler<'_> {
    /// `outline` (thesis §6.2.1).
    fn outline(&mut self, o: &sprig_material::shade_node::Outline, tree: &mut ShadeTree) -> u32 {
        let width = o.width_function.as_deref().and_then(|file| {
            let table = self.width_function(file)?;
            tree.widths.push(table);
            Some(tree.widths.len() as u32 - 1)
        });
        let perpendicular = o.perpendicular != 0;
        if perpendicular && width.is_none() {
            self.warn(format!(
                "`{}` measures its rim perpendicular to the edge only with a width function; across u instead",
                OutlineNode::SHADER
            ));
        }
        tree.geometry = true;
        push(
            tree,
            Op::Outline {
                outline: Outline {
                    width: o.width,
                    softness: o.softness.max(0.0),
                },
                width,
                perpendicular,
            },
        )
    }

    /// `parallel_veins` (thesis §6.2.3); the pattern built once per parameters.
    fn parallel_veins(
        &mut self,
        p: &sprig_material::shade_node::ParallelVeins,
        tree: &mut ShadeTree,
    ) -> u32 {
        let params = p.pattern();
        let pattern = match &params {
            Ok(params) => self.pattern(params),
            Err(e) => Err(e.clone()),
        };
        let pattern = match pattern {
            Ok(pattern) => pattern,
            Err(e) => {
                self.warn(format!("{e} (no veins)"));
                return push(tree, Op::Color(Vec3::ZERO));
            }
        };
        let width = p.width_function.as_deref().and_then(|file| {
            let table = self.width_function(file)?;
            tree.widths.push(table);
            Some(tree.widths.len() as u32 - 1)
        });
        tree.veins.push(pattern);
        tree.geometry = true;
        push(
            tree,
            Op::Veins {
                pattern: tree.veins.len() as u32 - 1,
                width,
            },
        )
    }

    fn pattern(&mut self, p: &VeinParams) -> Result<Arc<ParallelVeins>, String> {
        let key = format!("{p:?}");
        if let Some(v) = self.patterns.get(&key) {
            return Ok(v.clone());
        }
        let v = Arc::new(ParallelVeins::new(p).map_err(|e| e.to_string())?);
        self.patterns.insert(key, v.clone());
        Ok(v)
    }

    /// A width function file (from the model folder), read once.
    fn width_function(&mut self, file: &str) -> Option<Arc<WidthTable>> {
        let path = self.asset_dir.join(file);
        if let Some(t) = self.functions.get(&path) {
            return t.clone();
        }
        let table = match sprig_companion::read_function(&path, None) {
            Ok(f) => Some(Arc::new(WidthTable::new(&f))),
            Err(e) => {
                // Shared by outlines, parallel veins and venation: say what each does.
                self.warn(format!(
                    "{e}; `{}` and `{}` take the blade's width from its geometry instead, `{}` draws no veins",
                    OutlineNode::SHADER,
                    sprig_material::shade_node::ParallelVeins::SHADER,
                    VenationNode::SHADER
                ));
                None
            }
        };
        self.functions.insert(path, table.clone());
        table
    }
}

fn linear(c: Rgb) -> Vec3 {
    Vec3::from(c.to_linear())
}

fn push(tree: &mut ShadeTree, op: Op) -> u32 {
    tree.ops.push(op);
    tree.ops.len() as u32 - 1
}

#[cfg(test)]
mod tests {
    use super::*;

    use sprig_material::{Node, Value};

    fn node(shader: &str, params: Vec<(&str, Value)>) -> Node {
        Node::new(shader, params)
    }

    #[test]
    fn a_blend_weighted_by_a_texture_varies_over_the_surface() {
        let mut lib = MaterialLibrary::default();
        let weight = lib.intern(node(
            "texture_rgb",
            vec![("texture", Value::String("w.png".into()))],
        ));
        let red = lib.intern(node(
            "lambert",
            vec![("diffuse", Value::linear([1.0, 0.0, 0.0]))],
        ));
        let green = lib.intern(node(
            "phong",
            vec![
                ("diffuse", Value::linear([0.0, 1.0, 0.0])),
                ("specular", Value::linear([0.2; 3])),
                ("coefficient", Value::Float(30.0)),
            ],
        ));
        let blend = lib.intern(node(
            "blend",
            vec![
                ("weight", Value::Node(weight)),
                ("a", Value::Node(red)),
                ("b", Value::Node(green)),
            ],
        ));
        let shadow = lib.intern(node(
            "shadow_scale",
            vec![("scale", Value::linear([0.2, 0.25, 0.2]))],
        ));
        let root = lib.intern(node(
            "material",
            vec![
                ("surface", Value::Node(blend)),
                ("shadow", Value::Node(shadow)),
            ],
        ));
        let mut c = Compiler::new(&lib, PathBuf::from("/m"), 3);
        let (m, tree) = c.create_material(root);
        assert_eq!(
            c.textures,
            vec![crate::venation::TextureSource::File(PathBuf::from(
                "/m/w.png"
            ))]
        );
        assert_eq!(m.shadow, Some(Vec3::new(0.2, 0.25, 0.2)));
        // A 2×1 weight texture (bilinear, wrapping): black at u = ¼, white at u = ¾.
        let mut textures = vec![
            Texture {
                width: 0,
                height: 0,
                texels: Vec::new()
            };
            3
        ];
        textures.push(Texture {
            width: 2,
            height: 1,
            texels: vec![Vec3::ZERO, Vec3::ONE],
        });
        // Weight 1 picks a (red), 0 picks b (green): w · a + (1 − w) · b (Fig. 6.9).
        let dark = tree.eval(Vec2::new(0.25, 0.5), false, &textures);
        let bright = tree.eval(Vec2::new(0.75, 0.5), false, &textures);
        assert!(
            bright.diffuse.x > 0.5 && bright.diffuse.y < 0.3 && bright.specular == Vec3::ZERO,
            "{bright:?}"
        );
        assert!(
            dark.diffuse.y > 0.5 && dark.diffuse.x < 0.3 && dark.specular.x > 0.1,
            "{dark:?}"
        );
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }

    #[test]
    fn a_bump_map_tilts_the_normal_down_its_slope() {
        let mut lib = MaterialLibrary::default();
        let bump = lib.intern(node(
            "texture_bumpmap_normal",
            vec![
                ("texture", Value::String("h.png".into())),
                ("project", Value::Int(3)),
                ("bump_scale", Value::Float(2.0)),
            ],
        ));
        let phong = lib.intern(node("phong", vec![("diffuse", Value::linear([0.5; 3]))]));
        let root = lib.intern(node(
            "bumpmap",
            vec![("bump", Value::Node(bump)), ("shader", Value::Node(phong))],
        ));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (_, tree) = c.create_material(root);
        assert_eq!(tree.bump, Some((0, 2.0)));
        // Height rising with u: 0, ¼, ½, ¾ (wrapping at the ends, so look in the middle).
        let tex = vec![Texture {
            width: 4,
            height: 1,
            texels: (0..4).map(|i| Vec3::splat(i as f32 / 4.0)).collect(),
        }];
        let n = Vec3::Z;
        let (dpdu, dpdv) = (Vec3::X * 10.0, Vec3::Y * 10.0);
        let b = tree.bump_normal(Vec2::new(0.5, 0.5), n, dpdu, dpdv, &tex);
        // Slope 1 per unit of u, displaced by 2 × 1 % of the extent 10: tan tilt = 0.2 / 10.
        assert!((b.x + 0.02).abs() < 1e-3 && b.y.abs() < 1e-4, "{b:?}");
        // Without texture coordinates the normal stays.
        assert_eq!(
            tree.bump_normal(Vec2::new(0.5, 0.5), n, Vec3::ZERO, Vec3::ZERO, &tex),
            n
        );
    }

    #[test]
    fn transmission_is_a_lobe_not_a_shadow() {
        let mut lib = MaterialLibrary::default();
        let t = lib.intern(node(
            "transmission",
            vec![
                ("color", Value::linear([0.6, 0.94, 0.1])),
                ("strength", Value::Float(0.5)),
            ],
        ));
        let root = lib.intern(node("material", vec![("surface", Value::Node(t))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (m, tree) = c.create_material(root);
        let b = tree.eval(Vec2::splat(0.5), false, &[]);
        assert_eq!(b.transmission, Vec3::new(0.3, 0.47, 0.05));
        assert_eq!(b.diffuse, Vec3::ZERO);
        assert_eq!(m.shadow, None);
    }

    #[test]
    fn table_colours_are_linearized_when_the_tree_is_compiled() {
        let mut lib = MaterialLibrary::default();
        let srgb = Value::Color(Rgb::srgb([0.5, 1.0, 0.0]));
        let root = lib.intern(node("lambert", vec![("diffuse", srgb)]));
        let (m, _) = Compiler::new(&lib, PathBuf::new(), 0).create_material(root);
        assert!((m.diffuse.x - 0.214_041).abs() < 1e-6, "{:?}", m.diffuse);
        assert_eq!((m.diffuse.y, m.diffuse.z), (1.0, 0.0));
    }

    /// A trapezoid blade 1 long in y whose width grows linearly from `w0` to `w1`, in
    /// `n` segments of two triangles, u across (0..1) and v along (0..1): each triangle's
    /// derivatives and a point inside it (u, v).
    fn blade(w0: f32, w1: f32, n: usize) -> Vec<((Vec3, Vec3), f32)> {
        let w = |v: f32| w0 + (w1 - w0) * v;
        let p = |u: f32, v: f32| Vec3::new((u - 0.5) * w(v), v, 0.0);
        let mut out = Vec::new();
        for k in 0..n {
            let (v0, v1) = (k as f32 / n as f32, (k + 1) as f32 / n as f32);
            for (a, b, c) in [
                ((0.0, v0), (1.0, v0), (0.0, v1)),
                ((1.0, v0), (1.0, v1), (0.0, v1)),
            ] {
                let q = [a, b, c].map(|(u, v)| p(u, v));
                let uv = [a, b, c].map(|(u, v)| Vec2::new(u, v));
                let d = crate::prepare::uv_derivatives(&q, &uv);
                out.push((d, (a.1 + b.1 + c.1) / 3.0));
            }
        }
        out
    }

    /// The rim's width in object space at v: where the weight crosses ½, times the width.
    fn rim(tree: &ShadeTree, d: (Vec3, Vec3), v: f32, width: f32) -> f32 {
        let weight = |u: f32| tree.eval_on(Vec2::new(u, v), false, d, &[]).diffuse.x;
        let (mut lo, mut hi) = (0.0f32, 0.5f32);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if weight(mid) > 0.5 {
                lo = mid
            } else {
                hi = mid
            }
        }
        lo * width
    }

    #[test]
    fn the_outline_is_as_wide_as_asked_in_object_space() {
        let dir = std::env::temp_dir().join(format!("sprig-outline-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // The blade's width 0.4 at the base to 1.2 at the tip, as a function of v.
        std::fs::write(
            dir.join("w.func"),
            "fver 1 1\nname: w\nsamples: 50\nflip: off\npoints: 4\n0 0.4\n0.333333 0.666667\n0.666667 0.933333\n1 1.2\n",
        )
        .unwrap();
        let outline = |lib: &mut MaterialLibrary, f: Option<&str>| {
            let mut params = vec![("width", Value::Float(0.05))];
            if let Some(f) = f {
                params.push(("width_function", Value::String(f.into())));
            }
            lib.intern(node("outline", params))
        };
        for function in [None, Some("w.func")] {
            let mut lib = MaterialLibrary::default();
            let root = outline(&mut lib, function);
            let mut c = Compiler::new(&lib, dir.clone(), 0);
            let (_, tree) = c.create_material(root);
            assert!(c.warnings.is_empty(), "{:?}", c.warnings);
            assert!(tree.geometry);
            // The true width at the sample point; triangles of 1/30 of the length.
            for (d, v) in blade(0.4, 1.2, 30) {
                let width = 0.4 + 0.8 * v;
                let r = rim(&tree, d, v, width);
                assert!(
                    (r - 0.05).abs() < 0.05 * 0.05,
                    "{function:?} v {v}: rim {r}"
                );
            }
        }
    }

    #[test]
    fn a_missing_width_function_is_reported_and_the_geometry_serves() {
        let mut lib = MaterialLibrary::default();
        let root = lib.intern(node(
            "outline",
            vec![
                ("width", Value::Float(0.05)),
                ("width_function", Value::String("gone.func".into())),
                ("perpendicular", Value::Int(1)),
            ],
        ));
        let mut c = Compiler::new(&lib, PathBuf::from("/nowhere"), 0);
        let (_, tree) = c.create_material(root);
        assert!(c.warnings[0].contains("gone.func"), "{:?}", c.warnings);
        assert!(c.warnings.iter().any(|w| w.contains("perpendicular")));
        let d = (Vec3::X * 0.5, Vec3::Y);
        let at = |u| tree.eval_on(Vec2::new(u, 0.5), false, d, &[]).diffuse.x;
        assert_eq!((at(0.02), at(0.3)), (1.0, 0.0));
        // Without derivatives (an exporter's constant colour) there is no rim.
        assert_eq!(tree.eval(Vec2::new(0.02, 0.5), false, &[]).diffuse.x, 0.0);
    }

    #[test]
    fn parallel_veins_weight_a_blend_and_trees_share_their_pattern() {
        let mut lib = MaterialLibrary::default();
        let veins = |lib: &mut MaterialLibrary, seed: i32| {
            lib.intern(node(
                "parallel_veins",
                vec![
                    ("veins", Value::Int(4)),
                    ("vein_width", Value::Float(0.02)),
                    ("jitter", Value::Float(0.0)),
                    ("seed", Value::Int(seed)),
                ],
            ))
        };
        let v = veins(&mut lib, 3);
        let root = lib.intern(node("lambert", vec![("diffuse", Value::Node(v))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (_, tree) = c.create_material(root);
        let (_, again) = c.create_material(root);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        assert!(Arc::ptr_eq(&tree.veins[0], &again.veins[0]));
        // Four straight veins on a blade 1 wide: centres at u = 1/8, 3/8, 5/8, 7/8.
        let d = (Vec3::X, Vec3::Y);
        let at = |u: f32| tree.eval_on(Vec2::new(u, 0.1), false, d, &[]).diffuse.x;
        assert!(
            at(0.125) > 0.99 && at(0.375) > 0.99,
            "{} {}",
            at(0.125),
            at(0.375)
        );
        assert_eq!(at(0.25), 0.0);
        // Bad values warn here (binding refuses them first, at the module).
        let bad = lib.intern(node("parallel_veins", vec![("veins", Value::Int(0))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        c.create_material(bad);
        assert!(
            c.warnings[0].contains("`veins` of `parallel_veins` is 0"),
            "{:?}",
            c.warnings
        );
    }

    #[test]
    fn nodes_the_path_tracer_lacks_are_reported() {
        let mut lib = MaterialLibrary::default();
        let user = lib.intern(node("texture_bumpmap_normal", vec![]));
        let root = lib.intern(node("material", vec![("surface", Value::Node(user))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (m, _) = c.create_material(root);
        assert_eq!(m.diffuse, Vec3::splat(0.5));
        assert!(
            c.warnings[0].contains("`texture_bumpmap_normal` is not available for SPRIG yet"),
            "{:?}",
            c.warnings
        );
    }

    /// A `hair` node (thesis §7.4) gives the material its hair parameters, with the
    /// shader's defaults, and no warning.
    #[test]
    fn a_hair_node_compiles_to_hair_parameters() {
        let mut lib = MaterialLibrary::default();
        let hair = lib.intern(node(
            "hair",
            vec![
                ("backscatter", Value::Float(0.5)),
                ("specular_power", Value::Float(10.0)),
            ],
        ));
        let root = lib.intern(node("material", vec![("surface", Value::Node(hair))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (m, tree) = c.create_material(root);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        let h = m.hair.expect("hair parameters");
        assert_eq!((h.power, h.backscatter), (10.0, 0.5));
        assert!(h.diffuse.x > 0.5 && h.specular.x > 0.0, "{h:?}");
        assert_eq!(tree.hair(), m.hair);
        // On a surface it is Phong of its colours.
        assert!(m.diffuse.x > 0.5 && m.specular.x > 0.0);
        assert_eq!(h.model, HairModel::KajiyaKay);
        // `model` 1 is Chiang et al.'s hair, its colour the diffuse one.
        let hair = lib.intern(node(
            "hair",
            vec![
                ("model", Value::Int(1)),
                ("roughness", Value::Float(0.5)),
                ("tilt", Value::Float(3.0)),
            ],
        ));
        let root = lib.intern(node("material", vec![("surface", Value::Node(hair))]));
        let mut c = Compiler::new(&lib, PathBuf::new(), 0);
        let (m, _) = c.create_material(root);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        let Some(HairModel::Chiang(p)) = m.hair.map(|h| h.model) else {
            panic!("Chiang's hair expected: {:?}", m.hair);
        };
        assert_eq!((p.beta_m, p.beta_n, p.eta), (0.5, 0.5, 1.55));
        assert!((p.alpha - 3f32.to_radians()).abs() < 1e-6);
        assert!(p.color.x > 0.5 && p.sigma_a.z > p.sigma_a.x, "{p:?}");
    }
}
