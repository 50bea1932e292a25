//! What Mitsuba's BSDFs take of a front and back material: diffuse reflectance, diffuse
//! transmittance and the share of light passing unscattered (a `mask`'s 1 − opacity),
//! constant or baked over texture space where the material varies (textures, outlines,
//! veins, venation, blends of them), with the group's typical surface derivatives.
//!
//! Light passing unscattered is what the leaf BDF lets straight through and its fuzzy
//! translucency (the cone about the continuing ray, thesis §5.3.2), which Mitsuba has
//! no lobe for. A `mask` scales what it wraps by its opacity, so the lobes inside carry
//! 1/opacity and sprig's absolute lobes come out.

use super::Corner;
use crate::bsdf::Material;
use crate::math::{Vec2, Vec3};
use crate::prepare::RenderScene;
use std::path::Path;

/// Texels on a side of the textures baked for Mitsuba.
const BAKE_SIZE: usize = 512;

/// A BSDF parameter: one colour, or `BAKE_SIZE`² texels (row 0 at v = 0, as Mitsuba's
/// bitmaps read the PLY's uv).
pub enum Map {
    Constant(Vec3),
    Texels(Vec<Vec3>),
}

/// One side's lobes at each texel.
struct Baked {
    reflect: Vec<Vec3>,
    transmit: Vec<Vec3>,
    pass: Vec<f32>,
}

/// The lobes of a front and back material pair.
pub struct Looks<'a> {
    front_m: &'a Material,
    back_m: &'a Material,
    front: Option<Baked>,
    back: Option<Baked>,
}

/// The unscattered share of a material's constant part.
pub fn passes(m: &Material) -> f32 {
    let fuzzy = (m.translucent - m.transmission - Vec3::splat(m.straight)).max(Vec3::ZERO);
    pass_of(m.straight, fuzzy)
}

fn pass_of(straight: f32, fuzzy: Vec3) -> f32 {
    (straight + (fuzzy.x + fuzzy.y + fuzzy.z) / 3.0).clamp(0.0, 0.99)
}

impl<'a> Looks<'a> {
    pub fn new(rs: &'a RenderScene, front: u32, back: u32, corners: &[Corner]) -> Looks<'a> {
        Looks {
            front_m: &rs.materials[front as usize],
            back_m: &rs.materials[back as usize],
            front: bake(rs, front, corners, false),
            back: bake(rs, back, corners, true),
        }
    }

    /// The front's unscattered share at texel `i` (it decides the mask of both sides).
    fn pass(&self, i: usize) -> f32 {
        match &self.front {
            Some(b) => b.pass[i],
            None => passes(self.front_m),
        }
    }

    fn varies(&self) -> bool {
        self.front
            .as_ref()
            .is_some_and(|b| b.pass.iter().any(|&p| p > 0.0))
    }

    /// A side's colour over texture space divided by the opacity there.
    fn map(&self, baked: Option<&[Vec3]>, constant: Vec3) -> Map {
        let gain = |i: usize| 1.0 / (1.0 - self.pass(i));
        match baked {
            Some(t) => Map::Texels(
                t.iter()
                    .enumerate()
                    .map(|(i, &c)| (c * gain(i)).min(Vec3::ONE))
                    .collect(),
            ),
            None if self.varies() => Map::Texels(
                (0..BAKE_SIZE * BAKE_SIZE)
                    .map(|i| (constant * gain(i)).min(Vec3::ONE))
                    .collect(),
            ),
            None => Map::Constant((constant * gain(0)).min(Vec3::ONE)),
        }
    }

    pub fn reflectance(&self, back: bool) -> Map {
        let (baked, m) = if back {
            (&self.back, self.back_m)
        } else {
            (&self.front, self.front_m)
        };
        self.map(baked.as_ref().map(|b| b.reflect.as_slice()), m.diffuse)
    }

    /// Whether the front transmits somewhere (where its constant part may not).
    pub fn transmits(&self) -> bool {
        self.front
            .as_ref()
            .is_some_and(|b| b.transmit.iter().any(|&t| t != Vec3::ZERO))
    }

    pub fn transmittance(&self) -> Map {
        let baked = self.front.as_ref().map(|b| b.transmit.as_slice());
        self.map(baked, self.front_m.transmission)
    }

    /// The mask's opacity, where light passes unscattered.
    pub fn opacity(&self) -> Option<Map> {
        if self.varies() {
            let texels = (0..BAKE_SIZE * BAKE_SIZE)
                .map(|i| Vec3::splat(1.0 - self.pass(i)))
                .collect();
            return Some(Map::Texels(texels));
        }
        let p = passes(self.front_m);
        (p > 0.0).then(|| Map::Constant(Vec3::splat(1.0 - p)))
    }

    /// The mean of 1/opacity, for the specular colour (which stays constant).
    pub fn mean_gain(&self) -> f32 {
        if !self.varies() {
            return 1.0 / (1.0 - passes(self.front_m));
        }
        let n = BAKE_SIZE * BAKE_SIZE;
        (0..n).map(|i| 1.0 / (1.0 - self.pass(i))).sum::<f32>() / n as f32
    }
}

/// A material's lobes over texture space, where it varies (a view-file texture, or a
/// shade tree reading textures, outlines or veins); None where it does not.
fn bake(rs: &RenderScene, material: u32, corners: &[Corner], back: bool) -> Option<Baked> {
    let m = &rs.materials[material as usize];
    let tree = m
        .tree
        .and_then(|t| rs.trees.get(t as usize))
        .filter(|t| crate::bake::varies(t));
    let texture = m.texture.and_then(|t| rs.textures.get(t as usize));
    if tree.is_none() && texture.is_none() {
        return None;
    }
    let d = crate::bake::typical_derivatives(corners.chunks_exact(3).map(|c| {
        let p = [0, 1, 2].map(|k| Vec3::from(c[k].0));
        let uv = [0, 1, 2].map(|k| Vec2::from(c[k].2));
        crate::prepare::uv_derivatives(&p, &uv)
    }));
    let n = BAKE_SIZE;
    let mut out = Baked {
        reflect: Vec::with_capacity(n * n),
        transmit: Vec::with_capacity(n * n),
        pass: Vec::with_capacity(n * n),
    };
    let constant_pass = passes(m);
    for y in 0..n {
        for x in 0..n {
            let uv = Vec2::new((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let (mut reflect, transmit, pass) = match tree {
                Some(t) => {
                    let b = t.eval_on(uv, back, d, &rs.textures);
                    (b.diffuse, b.transmission, pass_of(b.straight, b.fuzzy))
                }
                None => (m.diffuse, m.transmission, constant_pass),
            };
            if let Some(t) = texture {
                reflect *= t.lookup(uv);
            }
            out.reflect.push(reflect);
            out.transmit.push(transmit);
            out.pass.push(pass);
        }
    }
    Some(out)
}

/// A `BAKE_SIZE`² map as an RGB EXR.
pub fn write_exr(path: &Path, texels: &[Vec3]) -> Result<(), String> {
    let n = BAKE_SIZE;
    exr::prelude::write_rgb_file(path, n, n, |x, y| {
        let c = texels[y * n + x];
        (c.x, c.y, c.z)
    })
    .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}
