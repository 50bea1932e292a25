//! Lighting of preview pixels as cpfg's OpenGL window lights them (cpfg-view notes §4):
//! material tables with OpenGL's fixed-function equation (global ambient 0.2, the lights'
//! ambient, diffuse and specular, two-sided), colormaps with cpfg's index arithmetic
//! (index + trunc(diffuse reflection · N·L)), and the unlit modes' flat colours.

use crate::Shading;
use crate::camera::View;
use crate::raster::Fragment;
use glam::Vec3;
use sprig_material::CreateMaterial;
use sprig_pattern::{Outline, ParallelVeins};
use sprig_scene::vector::Unit;
use sprig_scene::{Appearance, Color, Light, LightKind, MaterialColor, Scene, Side};
use sprig_venation::VeinTextures;
use std::collections::HashMap;
use std::sync::Arc;

pub struct Shader<'s> {
    scene: &'s Scene,
    lights: Vec<Light>,
    shading: Shading,
    /// The OpenGL form of every material of the scene, by root node.
    materials: Arc<HashMap<u32, Option<GlTree>>>,
}

/// OpenGL's default global ambient light, which cpfg never changes.
pub const GLOBAL_AMBIENT: f32 = 0.2;

impl<'s> Shader<'s> {
    pub fn new(scene: &'s Scene, shading: Shading) -> Self {
        let lights = if scene.lights.is_empty() {
            vec![Light {
                kind: LightKind::Directional {
                    towards: [1.0, 0.0, 0.0],
                },
                ambient: [1.0; 3],
                diffuse: [1.0; 3],
                specular: [1.0; 3],
                attenuation: [1.0, 0.0, 0.0],
            }]
        } else {
            scene.lights.clone()
        };
        let mut gl = GlMaterials::new(&scene.materials, &scene.asset_dir);
        let materials = scene
            .materials
            .materials()
            .iter()
            .map(|(root, _)| (root.0, gl.create_material(*root)))
            .collect();
        Shader {
            scene,
            lights,
            shading,
            materials: Arc::new(materials),
        }
    }

    /// The same scene's shader for other shading (the materials are shared, not made
    /// again: venation patterns are grown once).
    pub fn with_shading(&self, shading: Shading) -> Self {
        Shader {
            scene: self.scene,
            lights: self.lights.clone(),
            shading,
            materials: self.materials.clone(),
        }
    }

    /// The lights (one white light from +x where the scene has none).
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    pub fn shading(&self) -> Shading {
        self.shading
    }

    /// The OpenGL material an appearance is drawn with; `None`: the colour table's entry
    /// (a colour or material index).
    pub fn material(&self, look: &Appearance) -> Option<&GlTree> {
        look.material
            .and_then(|root| self.materials.get(&root))
            .and_then(Option::as_ref)
    }

    /// The colour index of the side the viewer sees.
    pub fn index(look: &Appearance, side: Side, front_facing: bool) -> u16 {
        match (side, front_facing) {
            (Side::Front, true) | (Side::Back, false) => look.color,
            _ => look.back_color,
        }
    }

    /// The normal turned towards the viewer (two-sided lighting).
    fn normal(&self, frag: &Fragment) -> Vec3 {
        let n = Vec3::from(match self.shading {
            Shading::Flat => frag.face_normal,
            _ => frag.normal,
        })
        .unit();
        let face = Vec3::from(frag.face_normal);
        let face = if frag.front_facing { face } else { -face };
        if n.dot(face) < 0.0 { -n } else { n }
    }

    /// The colour of a pixel; `surface` marks bicubic surfaces, which colormaps light with
    /// their own rule.
    pub fn shade(
        &self,
        frag: &Fragment,
        look: &Appearance,
        side: Side,
        surface: bool,
        view: &View,
    ) -> Color {
        if let Some(m) = self.material(look).map(|t| t.at(frag)) {
            if self.shading == Shading::Unlit {
                return m.diffuse;
            }
            let n = self.normal(frag);
            return self.material_lit(&m, frag, n, view);
        }
        let index = Self::index(look, side, frag.front_facing);
        let colors = &self.scene.colors;
        if self.shading == Shading::Unlit {
            return colors.get(index).diffuse;
        }
        let n = self.normal(frag);
        if colors.colormap && surface {
            return self.colormap_surface(index, n);
        }
        if colors.colormap {
            return self.colormap_lit(index, n);
        }
        self.material_lit(&colors.get(index), frag, n, view)
    }

    /// cpfg's colormap lighting: an offset within the colour's map.
    fn colormap_lit(&self, index: u16, n: Vec3) -> Color {
        let offset = (self.scene.diffuse_reflection * n.dot(self.light_direction())).trunc() as i32;
        let base = index as i32 / 256 * 256;
        let i = (index as i32 + offset).clamp(base, base + 255);
        self.scene.colors.get(i as u16).diffuse
    }

    /// cpfg's colormap lighting of bicubic surfaces: four ramps of 64 entries, the
    /// position in the ramp scaled by ambient + diffuse·|N·L|.
    fn colormap_surface(&self, index: u16, n: Vec3) -> Color {
        let c = (index as i32 - 256).rem_euclid(256);
        let (hue, t) = (c / 64, c % 64);
        let ndl = n.dot(self.light_direction()).abs();
        let s = self.scene.surface_ambient + self.scene.surface_diffuse * ndl;
        let k = ((t as f32 * s).trunc() as i32).clamp(0, 63);
        self.scene.colors.get((256 + 64 * hue + k) as u16).diffuse
    }

    /// The first light's direction, which colormap lighting uses.
    pub fn light_direction(&self) -> Vec3 {
        match self.lights[0].kind {
            LightKind::Directional { towards } => Vec3::from(towards).unit(),
            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                Vec3::from(position).unit()
            }
        }
    }

    fn material_lit(&self, m: &MaterialColor, frag: &Fragment, n: Vec3, view: &View) -> Color {
        let eye = view.to_eye(frag.position).as_vec3();
        let mut c = [0, 1, 2].map(|k| m.emission[k] + GLOBAL_AMBIENT * m.ambient[k]);
        for l in &self.lights {
            let (to_light, att) = match l.kind {
                LightKind::Directional { towards } => (Vec3::from(towards).unit(), 1.0),
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    let d = Vec3::from(position) - Vec3::from(frag.position);
                    let dist = d.length();
                    let a = l.attenuation;
                    (
                        d.unit(),
                        1.0 / (a[0] + a[1] * dist + a[2] * dist * dist).max(1e-6),
                    )
                }
            };
            let ndl = n.dot(to_light).max(0.0);
            for (k, ck) in c.iter_mut().enumerate() {
                *ck += att * (l.ambient[k] * m.ambient[k] + l.diffuse[k] * m.diffuse[k] * ndl);
            }
            if ndl > 0.0 && m.shininess > 0.0 {
                let s = n.dot((to_light + eye).unit()).max(0.0).powf(m.shininess);
                for (k, ck) in c.iter_mut().enumerate() {
                    *ck += att * l.specular[k] * m.specular[k] * s;
                }
            }
        }
        c.map(|x| x.clamp(0.0, 1.0))
    }
}

/// An OpenGL material that may vary over the surface: a `blend` of two by a weight that
/// is a constant or the outline's (thesis §6.2.1; the rim from the blade's geometry).
#[derive(Debug, Clone, PartialEq)]
pub enum GlTree {
    Flat(MaterialColor),
    /// `base` with its ambient and diffuse colour from a venation pattern's colour
    /// texture (thesis §6.2.4) at the pixel's uv.
    Veined {
        maps: Arc<VeinTextures>,
        base: MaterialColor,
    },
    Mix {
        weight: GlWeight,
        a: Box<GlTree>,
        b: Box<GlTree>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub enum GlWeight {
    Constant(f32),
    Outline(Outline),
    /// Parallel veins (thesis §6.2.3), on the blade's width from its geometry.
    Veins(Arc<ParallelVeins>),
    /// A venation pattern's vein mask (thesis §6.2.4).
    VeinMask(Arc<VeinTextures>),
}

impl GlTree {
    /// The material at a pixel.
    pub fn at(&self, frag: &Fragment) -> MaterialColor {
        match self {
            GlTree::Flat(m) => *m,
            GlTree::Veined { maps, base } => {
                let c = texel(maps, frag.uv, |i| {
                    maps.color[i].map(sprig_material::color::srgb_to_linear)
                });
                MaterialColor {
                    ambient: c,
                    diffuse: c,
                    ..*base
                }
            }
            GlTree::Mix { weight, a, b } => {
                let w = match weight {
                    GlWeight::Constant(w) => *w,
                    GlWeight::Outline(o) => {
                        let across = glam::Vec3::from(frag.dpdu).length();
                        o.weight(frag.uv[0], across, None, 0.0)
                    }
                    GlWeight::Veins(p) => {
                        let across = glam::Vec3::from(frag.dpdu).length();
                        p.weight(frag.uv[0], frag.uv[1], across, 0.0)
                    }
                    GlWeight::VeinMask(maps) => texel(maps, frag.uv, |i| [maps.mask[i]; 3])[0],
                }
                .clamp(0.0, 1.0);
                // w · a + (1 − w) · b, as the path tracer's blend (thesis Fig. 6.9).
                let (a, b) = (a.at(frag), b.at(frag));
                let mix = |x: [f32; 3], y: [f32; 3]| [0, 1, 2].map(|k| y[k] + (x[k] - y[k]) * w);
                MaterialColor {
                    ambient: mix(a.ambient, b.ambient),
                    diffuse: mix(a.diffuse, b.diffuse),
                    specular: mix(a.specular, b.specular),
                    emission: mix(a.emission, b.emission),
                    shininess: b.shininess + (a.shininess - b.shininess) * w,
                    ..b
                }
            }
        }
    }
}

/// A venation texture at `uv` (bilinear, clamped at the edges; row 0 is v = 1), each
/// texel by `at` of its index.
fn texel(maps: &VeinTextures, uv: [f32; 2], at: impl Fn(usize) -> [f32; 3]) -> [f32; 3] {
    let (w, h) = (maps.width as usize, maps.height as usize);
    if w == 0 || h == 0 {
        return [0.0; 3];
    }
    let x = (uv[0].clamp(0.0, 1.0) * w as f32 - 0.5).clamp(0.0, (w - 1) as f32);
    let y = ((1.0 - uv[1].clamp(0.0, 1.0)) * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (x as usize, y as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let lerp = |a: [f32; 3], b: [f32; 3], t: f32| [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t);
    let top = lerp(at(y0 * w + x0), at(y0 * w + x1), fx);
    let bottom = lerp(at(y1 * w + x0), at(y1 * w + x1), fx);
    lerp(top, bottom, fy)
}

/// The preview renderer's "create material" (thesis §4.7: OpenGL's `glMaterial`): the
/// `GL` shader's ambient, diffuse, specular and coefficient, or the same parameters of
/// `phong` / `lambert` / `leaf_bdf`, a `transmission`'s colour, found through `material`
/// (its surface) and `bumpmap` (its shader), and `blend`s of them (by a constant or an
/// outline); `None` (the colour table's colour instead) for trees without them.
struct GlMaterials<'a> {
    lib: &'a sprig_material::MaterialLibrary,
    /// The model's folder, where width functions are found.
    asset_dir: &'a std::path::Path,
    /// Venation patterns grown, by their jobs' keys (`None`: could not be grown).
    venations: HashMap<String, Option<Arc<VeinTextures>>>,
}

impl<'a> GlMaterials<'a> {
    fn new(lib: &'a sprig_material::MaterialLibrary, asset_dir: &'a std::path::Path) -> Self {
        GlMaterials {
            lib,
            asset_dir,
            venations: HashMap::new(),
        }
    }

    /// A `venation` node's textures, grown once per distinct parameters; `None` where
    /// it lacks a readable width function or its parameters are impossible (the path
    /// tracer reports why).
    fn venation(&mut self, v: &sprig_material::shade_node::Venation) -> Option<Arc<VeinTextures>> {
        let path = self.asset_dir.join(v.width_function.as_deref()?);
        let f = sprig_companion::read_function(&path, None).ok()?;
        let job = v.job(&f.sampled(257)).ok()?;
        self.venations
            .entry(job.key.clone())
            .or_insert_with(|| job.run_shared().ok())
            .clone()
    }
}

impl CreateMaterial for GlMaterials<'_> {
    type Material = Option<GlTree>;

    fn renderer(&self) -> sprig_material::Renderer {
        sprig_material::Renderer::OpenGl
    }

    fn create_material(&mut self, root: sprig_material::NodeId) -> Option<GlTree> {
        gl_material(self, root, 0)
    }
}

/// A blend's weight as the preview can draw it: a constant, an outline or veins (others
/// halfway).
fn gl_weight(gl: &mut GlMaterials, w: sprig_material::Input<f32>) -> GlWeight {
    use sprig_material::{Input, ShadeNode};
    let Input::Node(n) = w else {
        let Input::Value(w) = w else {
            return GlWeight::Constant(0.5);
        };
        return GlWeight::Constant(w);
    };
    match ShadeNode::from_node(gl.lib.node(n)) {
        Ok(ShadeNode::Outline(o)) => GlWeight::Outline(Outline {
            width: o.width,
            softness: o.softness.max(0.0),
        }),
        Ok(ShadeNode::ParallelVeins(p)) => p
            .pattern()
            .ok()
            .and_then(|p| ParallelVeins::new(&p).ok())
            .map_or(GlWeight::Constant(0.0), |p| GlWeight::Veins(Arc::new(p))),
        Ok(ShadeNode::Venation(v)) => gl
            .venation(&v)
            .map_or(GlWeight::Constant(0.0), GlWeight::VeinMask),
        _ => GlWeight::Constant(0.5),
    }
}

/// A material whose diffuse colour is `c`: a constant, or a `blend` of colours (veins over
/// a blade), each side made by `make`.
fn gl_diffuse(
    gl: &mut GlMaterials,
    c: sprig_material::Input<sprig_material::Rgb>,
    default: [f32; 3],
    make: &dyn Fn([f32; 3]) -> MaterialColor,
    depth: u32,
) -> GlTree {
    use sprig_material::{Input, ShadeNode};
    match c {
        Input::Value(c) => GlTree::Flat(make(c.to_linear())),
        Input::Node(n) if depth < 16 => match ShadeNode::from_node(gl.lib.node(n)) {
            Ok(ShadeNode::Blend(b)) => GlTree::Mix {
                weight: gl_weight(gl, b.weight),
                a: Box::new(gl_diffuse(gl, b.a, default, make, depth + 1)),
                b: Box::new(gl_diffuse(gl, b.b, default, make, depth + 1)),
            },
            Ok(ShadeNode::Venation(v)) => match gl.venation(&v) {
                Some(maps) => GlTree::Veined {
                    maps,
                    base: make(default),
                },
                None => GlTree::Flat(make(v.blade_color.to_linear())),
            },
            _ => GlTree::Flat(make(default)),
        },
        Input::Node(_) => GlTree::Flat(make(default)),
    }
}

fn gl_material(gl: &mut GlMaterials, root: sprig_material::NodeId, depth: u32) -> Option<GlTree> {
    use sprig_material::shade_node::{LeafBdf, Phong};
    use sprig_material::{Input, Rgb, ShadeNode};
    // A colour from a sub-material is drawn with the shader's default colour (OpenGL's
    // fixed-function material has no textures).
    let constant = |c: Input<Rgb>, d: Input<Rgb>| match (c, d) {
        (Input::Value(c), _) | (Input::Node(_), Input::Value(c)) => c.to_linear(),
        (Input::Node(_), Input::Node(_)) => [0.5; 3],
    };
    let flat = |ambient, diffuse, specular, shininess| {
        Some(GlTree::Flat(MaterialColor {
            ambient,
            diffuse,
            specular,
            shininess,
            ..MaterialColor::default()
        }))
    };
    if depth > 16 {
        return None;
    }
    let phong = Phong::default();
    match ShadeNode::from_node(gl.lib.node(root)).ok()? {
        ShadeNode::Material(m) => gl_material(gl, m.surface?, depth + 1),
        ShadeNode::Bumpmap(b) => gl_material(gl, b.shader?, depth + 1),
        ShadeNode::Gl(g) => flat(
            constant(g.ambient, phong.ambient),
            constant(g.diffuse, phong.diffuse),
            constant(g.specular, phong.specular),
            g.coefficient,
        ),
        ShadeNode::Phong(p) => flat(
            constant(p.ambient, phong.ambient),
            constant(p.diffuse, phong.diffuse),
            constant(p.specular, phong.specular).map(|x| x * p.specular_scale),
            p.coefficient,
        ),
        // OpenGL's default ambient reflectance (0.2) for a material without one.
        ShadeNode::Lambert(l) => flat([0.2; 3], constant(l.diffuse, phong.diffuse), [0.0; 3], 0.0),
        // The leaf BDF as OpenGL can draw it: its diffuse and specular colours (no
        // translucency), the diffuse colour also as ambient.
        ShadeNode::LeafBdf(l) => {
            let d = LeafBdf::default();
            let specular = constant(l.specular, d.specular);
            let make = |diffuse: [f32; 3]| MaterialColor {
                ambient: diffuse,
                diffuse,
                specular,
                shininess: l.specular_power,
                ..MaterialColor::default()
            };
            Some(gl_diffuse(
                gl,
                l.diffuse,
                constant(d.diffuse, d.diffuse),
                &make,
                depth,
            ))
        }
        // Transmitted light as the colour it gives (OpenGL draws no translucency).
        ShadeNode::Transmission(t) => {
            let c = constant(t.color, Input::Value(Rgb::linear([1.0; 3]))).map(|x| x * t.strength);
            flat(c, c, [0.0; 3], 0.0)
        }
        ShadeNode::Blend(b) => {
            let weight = gl_weight(gl, b.weight);
            let mut side = |c: Input<Rgb>| match c {
                Input::Node(n) => gl_material(gl, n, depth + 1),
                Input::Value(c) => {
                    let c = c.to_linear();
                    flat(c, c, [0.0; 3], 0.0)
                }
            };
            Some(GlTree::Mix {
                weight,
                a: Box::new(side(b.a)?),
                b: Box::new(side(b.b)?),
            })
        }
        ShadeNode::TextureRgb(_)
        | ShadeNode::TextureBumpmapNormal(_)
        | ShadeNode::ShadowScale(_)
        | ShadeNode::Outline(_)
        | ShadeNode::ParallelVeins(_)
        | ShadeNode::Venation(_)
        | ShadeNode::User(_) => None,
        // Hairs as their diffuse colour (the preview draws them as thin ribbons).
        ShadeNode::Hair(h) => {
            let c = constant(h.diffuse, Input::Value(Rgb::linear([0.8; 3])));
            flat(c, c, [0.0; 3], 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_material::{MaterialLibrary, Node, Value};

    fn node(lib: &mut MaterialLibrary, shader: &str, params: Vec<(&str, Value)>) -> u32 {
        lib.intern(Node::new(shader, params)).0
    }

    #[test]
    fn a_blend_by_an_outline_draws_the_rim() {
        let mut lib = MaterialLibrary::default();
        let outline = node(&mut lib, "outline", vec![("width", Value::Float(0.05))]);
        let red = node(
            &mut lib,
            "lambert",
            vec![("diffuse", Value::linear([1.0, 0.0, 0.0]))],
        );
        let green = node(
            &mut lib,
            "lambert",
            vec![("diffuse", Value::linear([0.0, 1.0, 0.0]))],
        );
        let n = sprig_material::NodeId;
        let root = node(
            &mut lib,
            "blend",
            vec![
                ("weight", Value::Node(n(outline))),
                ("a", Value::Node(n(green))),
                ("b", Value::Node(n(red))),
            ],
        );
        let none = std::path::PathBuf::new();
        let tree = GlMaterials::new(&lib, &none)
            .create_material(n(root))
            .unwrap();
        // A blade 0.5 wide: the rim covers 0.1 of u on each side.
        let frag = |u: f32| Fragment {
            position: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            face_normal: [0.0, 0.0, 1.0],
            front_facing: true,
            uv: [u, 0.5],
            dpdu: [0.5, 0.0, 0.0],
            dpdv: [0.0, 1.0, 0.0],
        };
        // Weight 1 (the rim) picks a, 0 picks b (thesis Fig. 6.9).
        assert_eq!(tree.at(&frag(0.02)).diffuse, [0.0, 1.0, 0.0]);
        assert_eq!(tree.at(&frag(0.5)).diffuse, [1.0, 0.0, 0.0]);
        assert_eq!(tree.at(&frag(0.98)).diffuse, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn a_venation_mask_weights_a_blend_and_its_colour_colours() {
        let dir = std::env::temp_dir().join(format!("sprig-preview-veins-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("w.func"),
            "fver 1 1\nname: w\nsamples: 20\nflip: off\npoints: 5\n0 0.2\n0.25 0.5\n0.5 0.6\n0.75 0.5\n1 0\n",
        )
        .unwrap();
        let mut lib = MaterialLibrary::default();
        let veins = node(
            &mut lib,
            "venation",
            vec![
                ("width_function", Value::String("w.func".into())),
                ("kill_distance", Value::Float(0.01)),
                ("birth_distance", Value::Float(0.04)),
                ("growth_step", Value::Float(0.005)),
                ("resolution", Value::Int(128)),
            ],
        );
        let n = sprig_material::NodeId;
        let side = |lib: &mut MaterialLibrary, c: [f32; 3]| {
            node(lib, "lambert", vec![("diffuse", Value::linear(c))])
        };
        let (red, blue) = (
            side(&mut lib, [1.0, 0.0, 0.0]),
            side(&mut lib, [0.0, 0.0, 1.0]),
        );
        let blend = node(
            &mut lib,
            "blend",
            vec![
                ("weight", Value::Node(n(veins))),
                ("a", Value::Node(n(red))),
                ("b", Value::Node(n(blue))),
            ],
        );
        let coloured = node(
            &mut lib,
            "leaf_bdf",
            vec![("diffuse", Value::Node(n(veins)))],
        );
        let mut gl = GlMaterials::new(&lib, &dir);
        let blend = gl.create_material(n(blend)).unwrap();
        let coloured = gl.create_material(n(coloured)).unwrap();
        // One pattern for both uses.
        assert_eq!(gl.venations.len(), 1);
        let frag = |uv: [f32; 2]| Fragment {
            position: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            face_normal: [0.0, 0.0, 1.0],
            front_facing: true,
            uv,
            dpdu: [0.5, 0.0, 0.0],
            dpdv: [0.0, 1.0, 0.0],
        };
        // The midvein runs up the axis from the base; the margin has no vein.
        let on = blend.at(&frag([0.5, 0.05])).diffuse;
        let off = blend.at(&frag([0.03, 0.5])).diffuse;
        assert!(on[0] > 0.5 && on[2] < 0.5, "{on:?}");
        assert!(off[2] > 0.5, "{off:?}");
        let g = coloured.at(&frag([0.03, 0.5])).diffuse;
        assert!(g[1] > g[0] && g[1] > g[2], "{g:?}");
    }
}
