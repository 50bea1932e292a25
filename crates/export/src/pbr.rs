//! Shade trees as metallic-roughness (PBR) materials, what glTF's core model and USD's
//! `UsdPreviewSurface` both say: the `GLTF` and `USD` backends of the thesis's material
//! dispatcher (§4.4, [`CreateMaterial`]). Each built-in shader maps to what the formats
//! can say of it; what they cannot is a warning naming the node, the format and the
//! fallback used.
//!
//! | node | PBR (glTF extension) |
//! |---|---|
//! | `lambert`, `GL` | base colour, roughness 1 |
//! | `phong` | base colour, `KHR_materials_specular` colour, roughness (2/(n+2))^¼ (Blinn–Phong's exponent n as a Beckmann/GGX width α = √(2/(n+2)), glTF's roughness being √α) |
//! | `leaf_bdf` | as `phong` (adjusted colour, Algorithm 3 lines 4–5), `KHR_materials_diffuse_transmission` of the translucency, the back's diffuse colour on back faces |
//! | `transmission` | `KHR_materials_diffuse_transmission` of its colour and strength |
//! | `texture_rgb` | base colour texture |
//! | `material` | its surface shader |
//! | `blend` of constants | the mix (weight 1: a, 0: b) |
//! | `hair` | the hair's diffuse colour |
//!
//! Procedural nodes (outlines, veins, venation) and blends by them fall back to their
//! first colour, with a warning, unless the exporter bakes them (a [`crate::Baker`]).

use sprig_material::color::adjust_saturation_value;
use sprig_material::shade_node::{LeafBdf, Phong};
use sprig_material::{CreateMaterial, Input, MaterialLibrary, NodeId, Renderer, Rgb, ShadeNode};
use std::path::{Path, PathBuf};

/// A material as glTF's core model with the extensions sprig writes, and USD's preview
/// surface, can say it.
#[derive(Debug, Clone, PartialEq)]
pub struct Pbr {
    /// Linear RGB and alpha.
    pub base_color: [f32; 4],
    /// An image for the base colour (PNG or JPEG), multiplied by `base_color`.
    pub texture: Option<PathBuf>,
    /// Whether `texture` clamps at its edges (`texture_rgb`'s `wrap = 0`) rather than
    /// repeating.
    pub clamp: bool,
    /// A baked base-colour texture (PNG, sRGB), in place of `texture`.
    pub baked: Option<std::sync::Arc<Vec<u8>>>,
    /// Baked bumps: the size and tangent-space normals (y along +v, row 0 at v = 1).
    pub normals: Option<std::sync::Arc<(u32, Vec<[f32; 3]>)>>,
    pub roughness: f32,
    /// `KHR_materials_specular`'s colour, where the shader has a specular colour.
    pub specular: Option<[f32; 3]>,
    pub emissive: [f32; 3],
    /// The Lambert transmittance (linear RGB): the share of light from behind sent out on
    /// the side seen, as `base_color` is the share reflected. glTF's
    /// `KHR_materials_diffuse_transmission` splits the two by one factor
    /// ([`Pbr::diffuse_transmission`]).
    pub transmission: Option<[f32; 3]>,
    /// Drawn with alpha blending (`base_color[3]` < 1).
    pub blend: bool,
}

impl Default for Pbr {
    fn default() -> Pbr {
        Pbr {
            base_color: [0.7, 0.7, 0.7, 1.0],
            texture: None,
            clamp: false,
            baked: None,
            normals: None,
            roughness: 1.0,
            specular: None,
            emissive: [0.0; 3],
            transmission: None,
            blend: false,
        }
    }
}

impl Pbr {
    /// Lambert of a linear colour.
    pub fn diffuse(rgb: [f32; 3]) -> Pbr {
        Pbr {
            base_color: [rgb[0], rgb[1], rgb[2], 1.0],
            ..Pbr::default()
        }
    }

    /// A colour-table entry (linear): diffuse, specular and shininess, emission,
    /// transparency as alpha.
    pub fn from_color(c: &sprig_material::MaterialColor) -> Pbr {
        let alpha = 1.0 - c.transparency.clamp(0.0, 1.0);
        let has_specular = c.shininess > 0.0 && c.specular.iter().any(|&s| s > 0.0);
        Pbr {
            base_color: [c.diffuse[0], c.diffuse[1], c.diffuse[2], alpha],
            roughness: if has_specular {
                roughness_of_exponent(c.shininess)
            } else {
                1.0
            },
            specular: has_specular.then_some(c.specular),
            emissive: c.emission.map(|e| e.clamp(0.0, 1.0)),
            blend: alpha < 1.0,
            ..Pbr::default()
        }
    }
}

impl Pbr {
    /// The specular colour as an index of refraction and a colour: the formats take a
    /// dielectric's reflectance at normal incidence F0 = ((n − 1)/(n + 1))² × colour,
    /// and sprig's normalized Phong lobe of colour s reflects about s at normal
    /// incidence, so n is chosen for F0 = luminance(s) (`KHR_materials_ior`, MaterialX's
    /// `specular_IOR`) and the colour is s over it (`KHR_materials_specular`'s
    /// `specularColorFactor`). Left at glTF's n = 1.5 the Phong highlights would be 0.04
    /// of sprig's. None without a specular colour.
    pub fn specular_ior(&self) -> Option<(f32, [f32; 3])> {
        let s = self.specular?;
        let f0 = (0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2]).clamp(1e-4, 0.9);
        let r = f0.sqrt();
        let ior = (1.0 + r) / (1.0 - r);
        Some((ior, s.map(|c| c / f0)))
    }

    /// `KHR_materials_diffuse_transmission`'s split of this material's diffuse reflectance
    /// R (`base_color`) and transmittance T: the extension mixes a Lambert reflection of
    /// the base colour and a Lambert transmission of its colour by one factor f, so
    /// R = (1 − f)·base and T = f·colour. f is the transmitted share of the two (by
    /// luminance), moved where needed so that base and colour stay within 0..1. Returns
    /// (f, base, colour) and the gain 1/(1 − f) that a base-colour texture must carry
    /// (None without transmission).
    pub fn diffuse_transmission(&self) -> Option<(f32, [f32; 3], [f32; 3], f32)> {
        let t = self.transmission?;
        let r = [self.base_color[0], self.base_color[1], self.base_color[2]];
        let lum = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let max = |c: [f32; 3]| c[0].max(c[1]).max(c[2]);
        let (lr, lt) = (lum(r), lum(t));
        if lt <= 0.0 {
            return None;
        }
        let f = (lt / (lr + lt)).clamp(max(t).min(1.0), (1.0 - max(r)).max(max(t)).min(1.0));
        let f = f.clamp(1e-4, 1.0);
        let base = r.map(|c| {
            if f < 1.0 {
                (c / (1.0 - f)).min(1.0)
            } else {
                0.0
            }
        });
        let color = t.map(|c| (c / f).min(1.0));
        let gain = if f < 1.0 { 1.0 / (1.0 - f) } else { 1.0 };
        Some((f, base, color, gain))
    }
}

/// glTF's roughness for a Phong exponent n: α = √(2/(n+2)) (Walter et al. 2007's
/// Blinn–Phong ↔ Beckmann width), roughness = √α.
pub fn roughness_of_exponent(n: f32) -> f32 {
    (2.0 / (n.max(0.0) + 2.0)).sqrt().sqrt().clamp(0.0, 1.0)
}

/// A material's two sides (the back where a shader colours it differently).
#[derive(Debug, Clone, PartialEq)]
pub struct Sided {
    pub front: Pbr,
    pub back: Option<Pbr>,
}

/// The `GLTF` or `USD` backend: materials of one library, with the warnings met.
pub struct PbrMaterials<'a> {
    lib: &'a MaterialLibrary,
    asset_dir: &'a Path,
    renderer: Renderer,
    pub warnings: Vec<String>,
}

impl<'a> PbrMaterials<'a> {
    /// The backend for `renderer` (whose name the warnings give).
    pub fn new(lib: &'a MaterialLibrary, asset_dir: &'a Path, renderer: Renderer) -> Self {
        PbrMaterials {
            lib,
            asset_dir,
            renderer,
            warnings: Vec::new(),
        }
    }

    fn warn(&mut self, shader: &str, fallback: &str) {
        let format = match self.renderer {
            Renderer::Usd => "USD",
            _ => "glTF",
        };
        let w = format!("{format} cannot express the `{shader}` node: {fallback}");
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    fn node(&mut self, id: NodeId) -> Option<ShadeNode> {
        match ShadeNode::from_node(self.lib.node(id)) {
            Ok(n) => Some(n),
            Err(e) => {
                self.warnings
                    .push(format!("a shade node is not what its shader takes: {e}"));
                None
            }
        }
    }

    /// A colour input: the value, or the colour a child node gives (its base colour).
    fn color(&mut self, input: &Input<Rgb>, depth: u32) -> [f32; 3] {
        match input {
            Input::Value(c) => c.to_linear(),
            Input::Node(n) => {
                let p = self.surface(*n, depth + 1).front;
                [p.base_color[0], p.base_color[1], p.base_color[2]]
            }
        }
    }

    /// The material of a surface shader node.
    fn surface(&mut self, id: NodeId, depth: u32) -> Sided {
        let one = |front| Sided { front, back: None };
        if depth > 16 {
            return one(Pbr::default());
        }
        let Some(node) = self.node(id) else {
            return one(Pbr::default());
        };
        match node {
            ShadeNode::Material(m) => match m.surface {
                Some(s) => self.surface(s, depth + 1),
                None => one(Pbr::default()),
            },
            ShadeNode::Lambert(l) => one(Pbr::diffuse(self.color(&l.diffuse, depth))),
            ShadeNode::Gl(g) => {
                let d = self.color(&g.diffuse, depth);
                let s = self.color(&g.specular, depth);
                one(specular_pbr(d, s, g.coefficient))
            }
            ShadeNode::Phong(p) => one(self.phong(&p, depth)),
            ShadeNode::LeafBdf(l) => self.leaf(&l, depth),
            ShadeNode::Transmission(t) => {
                let c = self.color(&t.color, depth);
                let strength = t.strength.clamp(0.0, 1.0);
                one(Pbr {
                    base_color: [0.0, 0.0, 0.0, 1.0],
                    transmission: Some(c.map(|x| (x * strength).clamp(0.0, 1.0))),
                    ..Pbr::default()
                })
            }
            ShadeNode::TextureRgb(t) => match t.texture {
                Some(file) => one(Pbr {
                    base_color: [1.0; 4],
                    texture: Some(self.asset_dir.join(file)),
                    clamp: t.wrap == 0,
                    ..Pbr::default()
                }),
                None => one(Pbr::default()),
            },
            ShadeNode::Blend(b) => {
                let (a, c) = (self.color(&b.a, depth), self.color(&b.b, depth));
                let w = match b.weight {
                    Input::Value(w) => w.clamp(0.0, 1.0),
                    // Not baked: the first colour, a.
                    Input::Node(n) => {
                        let shader = self.lib.node(n).shader.clone();
                        self.warn(&shader, "a blend by it, not baked, takes its first colour");
                        1.0
                    }
                };
                // Weight 1 takes a, 0 takes b (as the path tracer's mix).
                one(Pbr::diffuse([0, 1, 2].map(|k| c[k] + w * (a[k] - c[k]))))
            }
            ShadeNode::Bumpmap(b) => {
                self.warn(
                    "bumpmap",
                    "not baked into a normal map; the shader without its bumps",
                );
                match b.shader {
                    Some(s) => self.surface(s, depth + 1),
                    None => one(Pbr::default()),
                }
            }
            ShadeNode::Hair(h) => one(Pbr::diffuse(self.color(&h.diffuse, depth))),
            ShadeNode::ShadowScale(_) => one(Pbr::default()),
            n @ (ShadeNode::TextureBumpmapNormal(_)
            | ShadeNode::Outline(_)
            | ShadeNode::ParallelVeins(_)
            | ShadeNode::Venation(_)) => {
                self.warn(n.shader(), "not baked, a grey surface instead");
                one(Pbr::default())
            }
            ShadeNode::User(name) => {
                self.warn(&name, "a shader of the model's own; a grey surface instead");
                one(Pbr::default())
            }
        }
    }

    fn phong(&mut self, p: &Phong, depth: u32) -> Pbr {
        let d = self.color(&p.diffuse, depth);
        let s = self
            .color(&p.specular, depth)
            .map(|x| x * p.specular_scale.max(0.0));
        specular_pbr(d, s, p.coefficient)
    }

    /// Algorithm 3's reflection (the adjusted diffuse colour, lines 4–5, × (1 −
    /// transparency), and the Phong lobe) and its diffuse transmission (line 8): the
    /// diffuse colour, not adjusted, × translucency × (1 − transparency), as the path
    /// tracer's leaf BDF has them.
    fn leaf(&mut self, l: &LeafBdf, depth: u32) -> Sided {
        let opaque = 1.0 - l.transparency.clamp(0.0, 1.0);
        let translucency = (l.translucency * opaque).clamp(0.0, 1.0);
        let s = self.color(&l.specular, depth);
        let side = |raw: [f32; 3]| {
            let reflect = adjust_saturation_value(raw, l.saturation, l.value).map(|c| c * opaque);
            Pbr {
                transmission: (translucency > 0.0)
                    .then(|| raw.map(|c| (c * translucency).clamp(0.0, 1.0))),
                ..specular_pbr(reflect, s, l.specular_power)
            }
        };
        let front = side(self.color(&l.diffuse, depth));
        let back = l.back_diffuse.as_ref().map(|b| side(self.color(b, depth)));
        if l.transparency > 0.0 {
            self.warn(
                "leaf_bdf",
                "its transparency (fuzzy translucency) is left out; the translucent rest is kept",
            );
        }
        Sided { front, back }
    }
}

/// A diffuse colour with a Phong lobe of colour `s` and exponent `n`.
fn specular_pbr(d: [f32; 3], s: [f32; 3], n: f32) -> Pbr {
    let has = s.iter().any(|&x| x > 0.0);
    Pbr {
        roughness: if has { roughness_of_exponent(n) } else { 1.0 },
        specular: has.then_some(s.map(|x| x.clamp(0.0, 1.0))),
        ..Pbr::diffuse(d)
    }
}

impl CreateMaterial for PbrMaterials<'_> {
    type Material = Sided;

    fn renderer(&self) -> Renderer {
        self.renderer
    }

    fn create_material(&mut self, root: NodeId) -> Sided {
        self.surface(root, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_material::{Node, Value};

    fn node(lib: &mut MaterialLibrary, shader: &str, params: Vec<(&str, Value)>) -> NodeId {
        lib.intern(Node::new(shader, params))
    }

    #[test]
    fn phong_and_leaves_map_to_pbr() {
        let mut lib = MaterialLibrary::default();
        let phong = node(
            &mut lib,
            "phong",
            vec![
                ("diffuse", Value::linear([0.2, 0.5, 0.1])),
                ("specular", Value::linear([0.3, 0.3, 0.3])),
                ("coefficient", Value::Float(30.0)),
            ],
        );
        let leaf = node(
            &mut lib,
            "leaf_bdf",
            vec![
                ("diffuse", Value::linear([0.1, 0.4, 0.05])),
                ("translucency", Value::Float(0.5)),
                ("back_diffuse", Value::linear([0.3, 0.5, 0.2])),
            ],
        );
        let dir = PathBuf::new();
        let mut m = PbrMaterials::new(&lib, &dir, Renderer::Gltf);
        let p = m.create_material(phong).front;
        assert_eq!(&p.base_color[..3], &[0.2, 0.5, 0.1]);
        assert!((p.roughness - (2.0f32 / 32.0).powf(0.25)).abs() < 1e-6);
        assert!(p.specular.is_some() && p.transmission.is_none());
        // F0 = ((n − 1)/(n + 1))² × colour gives back the Phong colour 0.3.
        let (n, c) = p.specular_ior().unwrap();
        let f0 = ((n - 1.0) / (n + 1.0)).powi(2);
        assert!(c.iter().all(|&x| (f0 * x - 0.3).abs() < 1e-4), "{n} {c:?}");
        let l = m.create_material(leaf);
        // The path tracer's leaf: transmittance = diffuse × translucency (not adjusted).
        let t = l.front.transmission.expect("a translucent leaf transmits");
        assert!((t[1] - 0.2).abs() < 1e-6, "{t:?}");
        // glTF's one factor keeps both: (1 − f)·base = R, f·colour = T.
        let (f, base, color, gain) = l.front.diffuse_transmission().unwrap();
        for k in 0..3 {
            assert!(((1.0 - f) * base[k] - l.front.base_color[k]).abs() < 1e-5);
            assert!((f * color[k] - t[k]).abs() < 1e-5);
        }
        assert!((gain * (1.0 - f) - 1.0).abs() < 1e-5);
        let back = l.back.expect("back_diffuse gives the back");
        assert!(back.base_color[0] > 2.0 * l.front.base_color[0], "{back:?}");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn image_textures_repeat_or_clamp_as_their_wrap_says() {
        let mut lib = MaterialLibrary::default();
        let tex = |lib: &mut MaterialLibrary, wrap| {
            node(
                lib,
                "texture_rgb",
                vec![
                    ("texture", Value::String("bark.png".into())),
                    ("wrap", Value::Int(wrap)),
                ],
            )
        };
        let (repeat, clamp) = (tex(&mut lib, 1), tex(&mut lib, 0));
        let dir = PathBuf::from("model");
        let mut m = PbrMaterials::new(&lib, &dir, Renderer::Gltf);
        let r = m.create_material(repeat).front;
        assert_eq!(r.texture, Some(PathBuf::from("model/bark.png")));
        assert!(!r.clamp);
        assert!(m.create_material(clamp).front.clamp);
    }

    #[test]
    fn procedural_nodes_warn_with_the_fallback() {
        let mut lib = MaterialLibrary::default();
        let outline = node(&mut lib, "outline", vec![("width", Value::Float(0.05))]);
        let blend = node(
            &mut lib,
            "blend",
            vec![
                ("weight", Value::Node(outline)),
                ("a", Value::linear([0.0, 1.0, 0.0])),
                ("b", Value::linear([1.0, 0.0, 0.0])),
            ],
        );
        let dir = PathBuf::new();
        let mut m = PbrMaterials::new(&lib, &dir, Renderer::Gltf);
        let p = m.create_material(blend).front;
        assert_eq!(&p.base_color[..3], &[0.0, 1.0, 0.0]);
        assert_eq!(m.warnings.len(), 1);
        assert!(m.warnings[0].contains("`outline`"), "{:?}", m.warnings);
    }
}
