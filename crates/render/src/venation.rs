//! Venation textures grown when the scene is built (issue 12 item 4; thesis §6.2.4 and
//! Appendix A, which had to do this outside the renderer): each distinct `venation` node
//! becomes one [`VenationJob`], grown and rasterized once however many leaves use it, and
//! its textures take their place among the scene's textures.

use crate::math::Vec3;
use crate::texture::Texture;
use rayon::prelude::*;
use sprig_material::shade_node::{VeinOutput, Venation};
use sprig_venation::{Blade, TextureParams, VeinTextures, VenationParams};
use std::path::PathBuf;

/// Where a texture of a shade tree comes from.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum TextureSource {
    /// An image file (`texture_rgb`, `texture_bumpmap_normal`).
    File(PathBuf),
    /// One texture of `Compiler::venations[job]`.
    Venation { job: u32, channel: Channel },
}

/// The textures one venation pattern gives (`VeinOutput` without `Context`, which the
/// compiler has resolved by then).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    Color,
    Mask,
    Height,
    Specular,
}

impl Channel {
    /// The channel an `output` asks for, `by_context` where it leaves it to the use.
    pub fn of(output: VeinOutput, by_context: Channel) -> Channel {
        match output {
            VeinOutput::Context => by_context,
            VeinOutput::Color => Channel::Color,
            VeinOutput::Mask => Channel::Mask,
            VeinOutput::Height => Channel::Height,
            VeinOutput::Specular => Channel::Specular,
        }
    }
}

/// One pattern to grow: a blade, the simulation's parameters and the textures' (`key`
/// identifies it among the scene's jobs).
#[derive(Debug, Clone)]
pub struct VenationJob {
    pub key: String,
    pub blade: Blade,
    pub params: VenationParams,
    pub textures: TextureParams,
}

impl VenationJob {
    /// The job of a `venation` node on a blade of widths `widths` (its width function,
    /// sampled uniformly over v).
    pub fn new(node: &Venation, widths: &[f32]) -> Result<VenationJob, String> {
        let scaled = widths.iter().map(|w| w * node.width_scale).collect();
        let blade = Blade::new(scaled, node.length).map_err(|e| {
            format!(
                "`venation`'s width function `{}`: {e}",
                node.width_function.as_deref().unwrap_or("")
            )
        })?;
        let params = node.params_for(&blade)?;
        params
            .validate(&blade)
            .map_err(|e| format!("`venation`: {e}"))?;
        let height = node.resolution as u32;
        // Texels square where the blade is widest.
        let width = (height as f32 * blade.max_width() / blade.length())
            .round()
            .clamp(16.0, 16384.0) as u32;
        let textures = TextureParams {
            width,
            height,
            blade_colors: [node.blade_color.to_srgb(), node.blade_color2.to_srgb()],
            vein_color: node.vein_color.to_srgb(),
            noise_scale: 0.1 * blade.length(),
            seed: params.seed,
            ..TextureParams::default()
        };
        textures
            .validate()
            .map_err(|e| format!("`venation`: {e}"))?;
        let key = format!("{blade:?} {params:?} {textures:?}");
        Ok(VenationJob {
            key,
            blade,
            params,
            textures,
        })
    }

    fn run(&self) -> Result<VeinTextures, String> {
        let v = sprig_venation::grow(&self.blade, &self.params).map_err(|e| e.to_string())?;
        sprig_venation::texture::rasterize(&v, &self.blade, &self.textures)
            .map_err(|e| e.to_string())
    }
}

/// Grows every job (in parallel: each is deterministic on its own) and returns the
/// textures the sources name, in order; a job that fails gives empty textures and a
/// warning.
pub fn textures(
    jobs: &[VenationJob],
    sources: &[TextureSource],
    warnings: &mut Vec<String>,
) -> Vec<Texture> {
    let grown: Vec<Result<VeinTextures, String>> = jobs.par_iter().map(VenationJob::run).collect();
    for e in grown.iter().filter_map(|g| g.as_ref().err()) {
        warnings.push(format!("{e}; the surfaces using it show no veins"));
    }
    sources
        .par_iter()
        .map(|s| match s {
            TextureSource::File(path) => Texture::open(path),
            TextureSource::Venation { job, channel } => match &grown[*job as usize] {
                Ok(t) => Ok(texture(t, *channel)),
                Err(_) => Ok(Texture::empty()),
            },
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|t| {
            t.unwrap_or_else(|e| {
                warnings.push(format!("{e}; the surfaces using it are untextured"));
                Texture::empty()
            })
        })
        .collect()
}

/// One channel as a render texture (linear RGB; the grey maps are weights, not colours,
/// and stay as they are).
fn texture(t: &VeinTextures, channel: Channel) -> Texture {
    let grey = |x: &[f32]| x.iter().map(|&g| Vec3::splat(g)).collect();
    let texels = match channel {
        Channel::Color => t
            .color
            .iter()
            .map(|c| Vec3::from(c.map(sprig_material::color::srgb_to_linear)))
            .collect(),
        Channel::Mask => grey(&t.mask),
        Channel::Height => grey(&t.bump),
        Channel::Specular => grey(&t.specular),
    };
    Texture {
        width: t.width as usize,
        height: t.height as usize,
        texels,
    }
}
