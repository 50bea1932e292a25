//! Lighting of preview pixels as cpfg's OpenGL window lights them (cpfg-view notes §4):
//! material tables with OpenGL's fixed-function equation (global ambient 0.2, the lights'
//! ambient, diffuse and specular, two-sided), colormaps with cpfg's index arithmetic
//! (index + trunc(diffuse reflection · N·L)), and the unlit modes' flat colours.

use crate::Shading;
use crate::camera::View;
use crate::raster::Fragment;
use glam::Vec3;
use sprig_material::CreateMaterial;
use sprig_scene::vector::Unit;
use sprig_scene::{Appearance, Color, Light, LightKind, MaterialColor, Scene, Side};

pub struct Shader<'s> {
    scene: &'s Scene,
    lights: Vec<Light>,
    shading: Shading,
}

/// OpenGL's default global ambient light, which cpfg never changes.
const GLOBAL_AMBIENT: f32 = 0.2;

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
        Shader {
            scene,
            lights,
            shading,
        }
    }

    /// The colour index of the side the viewer sees.
    fn index(look: &Appearance, side: Side, front_facing: bool) -> u16 {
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
        if let Some(m) = look.material.and_then(|root| {
            GlMaterials(&self.scene.materials).create_material(sprig_material::NodeId(root))
        }) {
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
    fn light_direction(&self) -> Vec3 {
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

/// The preview renderer's "create material" (thesis §4.7: OpenGL's `glMaterial`): the
/// `GL` shader's ambient, diffuse, specular and coefficient, or the same parameters of
/// `phong` / `lambert` / `leaf_bdf`, found through `material` (its surface) and `bumpmap`
/// (its shader);
/// `None` (the colour table's colour instead) for trees without them.
struct GlMaterials<'a>(&'a sprig_material::MaterialLibrary);

impl CreateMaterial for GlMaterials<'_> {
    type Material = Option<MaterialColor>;

    fn renderer(&self) -> sprig_material::Renderer {
        sprig_material::Renderer::OpenGl
    }

    fn create_material(&mut self, root: sprig_material::NodeId) -> Option<MaterialColor> {
        gl_material(self.0, root)
    }
}

fn gl_material(
    lib: &sprig_material::MaterialLibrary,
    root: sprig_material::NodeId,
) -> Option<MaterialColor> {
    use sprig_material::shade_node::{LeafBdf, Phong};
    use sprig_material::{Input, NodeId, Rgb, ShadeNode};
    // A colour from a sub-material is drawn with the shader's default colour (OpenGL's
    // fixed-function material has no textures).
    let constant = |c: Input<Rgb>, d: Input<Rgb>| match (c, d) {
        (Input::Value(c), _) | (Input::Node(_), Input::Value(c)) => c.to_linear(),
        (Input::Node(_), Input::Node(_)) => [0.5; 3],
    };
    let phong = Phong::default();
    let mut id: NodeId = root;
    for _ in 0..16 {
        let next = match ShadeNode::from_node(lib.node(id)).ok()? {
            ShadeNode::Material(m) => m.surface,
            ShadeNode::Bumpmap(b) => b.shader,
            ShadeNode::Gl(g) => {
                return Some(MaterialColor {
                    ambient: constant(g.ambient, phong.ambient),
                    diffuse: constant(g.diffuse, phong.diffuse),
                    specular: constant(g.specular, phong.specular),
                    shininess: g.coefficient,
                    ..MaterialColor::default()
                });
            }
            ShadeNode::Phong(p) => {
                let specular = constant(p.specular, phong.specular);
                return Some(MaterialColor {
                    ambient: constant(p.ambient, phong.ambient),
                    diffuse: constant(p.diffuse, phong.diffuse),
                    specular: specular.map(|x| x * p.specular_scale),
                    shininess: p.coefficient,
                    ..MaterialColor::default()
                });
            }
            // OpenGL's default ambient reflectance (0.2) for a material without one.
            ShadeNode::Lambert(l) => {
                return Some(MaterialColor {
                    ambient: [0.2; 3],
                    diffuse: constant(l.diffuse, phong.diffuse),
                    ..MaterialColor::default()
                });
            }
            // The leaf BDF as OpenGL can draw it: its diffuse and specular colours (no
            // translucency), the diffuse colour also as ambient.
            ShadeNode::LeafBdf(l) => {
                let d = LeafBdf::default();
                let diffuse = constant(l.diffuse, d.diffuse);
                return Some(MaterialColor {
                    ambient: diffuse,
                    diffuse,
                    specular: constant(l.specular, d.specular),
                    shininess: l.specular_power,
                    ..MaterialColor::default()
                });
            }
            ShadeNode::Blend(_)
            | ShadeNode::TextureRgb(_)
            | ShadeNode::TextureBumpmapNormal(_)
            | ShadeNode::ShadowScale(_)
            | ShadeNode::Transmission(_)
            | ShadeNode::Outline(_)
            | ShadeNode::ParallelVeins(_)
            | ShadeNode::Venation(_)
            | ShadeNode::Hair(_)
            | ShadeNode::User(_) => None,
        };
        id = next?;
    }
    None
}
