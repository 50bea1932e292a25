//! Lighting of preview pixels: OpenGL-style Phong with the view file's lights and the
//! material table's records, or the colormap's colours with diffuse light.

use crate::Shading;
use crate::camera::View;
use crate::raster::Fragment;
use sprig_scene::{Appearance, Light, LightKind, Scene, Side};

pub struct Shader<'s> {
    scene: &'s Scene,
    lights: Vec<Light>,
    shading: Shading,
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    if l == 0.0 { a } else { a.map(|x| x / l) }
}

impl<'s> Shader<'s> {
    pub fn new(scene: &'s Scene, shading: Shading) -> Self {
        let lights = if scene.lights.is_empty() {
            vec![Light {
                kind: LightKind::Directional {
                    towards: [1.0, 1.0, 1.0],
                },
                ambient: [0.2, 0.2, 0.2],
                diffuse: [1.0, 1.0, 1.0],
                specular: [1.0, 1.0, 1.0],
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

    pub fn shade(&self, frag: &Fragment, look: &Appearance, side: Side, view: &View) -> [f32; 3] {
        let mut n = normalize(match self.shading {
            Shading::Flat => frag.face_normal,
            Shading::Smooth => frag.normal,
        });
        let face = if frag.front_facing {
            frag.face_normal
        } else {
            frag.face_normal.map(|x| -x)
        };
        // Two-sided lighting: the normal is turned towards the viewer.
        if dot(n, face) < 0.0 {
            n = n.map(|x| -x);
        }
        let index = match (side, frag.front_facing) {
            (Side::Front, true) | (Side::Back, false) => look.color,
            _ => look.back_color,
        };
        let m = self.scene.colors.get(index);
        let e = view.to_eye(frag.position);
        let eye = [e[0] as f32, e[1] as f32, e[2] as f32];
        let mut c = m.emission;
        for l in &self.lights {
            let (to_light, att) = match l.kind {
                LightKind::Directional { towards } => (normalize(towards), 1.0),
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    let d = [
                        position[0] - frag.position[0],
                        position[1] - frag.position[1],
                        position[2] - frag.position[2],
                    ];
                    let dist = dot(d, d).sqrt();
                    let a = l.attenuation;
                    (
                        normalize(d),
                        1.0 / (a[0] + a[1] * dist + a[2] * dist * dist).max(1e-6),
                    )
                }
            };
            let ndl = dot(n, to_light).max(0.0);
            let ambient = if self.scene.colors.colormap {
                m.diffuse
            } else {
                m.ambient
            };
            for k in 0..3 {
                c[k] += l.ambient[k] * ambient[k] + att * l.diffuse[k] * m.diffuse[k] * ndl;
            }
            if ndl > 0.0 && m.shininess > 0.0 {
                let r = [0, 1, 2].map(|k| 2.0 * ndl * n[k] - to_light[k]);
                let s = dot(r, eye).max(0.0).powf(m.shininess);
                for k in 0..3 {
                    c[k] += att * l.specular[k] * m.specular[k] * s;
                }
            }
        }
        c
    }
}
