//! Textures of a grown venation pattern, the thesis's Appendix A automated.
//!
//! Appendix A prepared a leaf's textures by hand from a venation pattern drawn in its
//! blade's plane: a colour map (two leaf colours mixed by Photoshop's Clouds, Add Noise
//! and a Gaussian blur for the blade's mottling, the veins painted over it), a bump map
//! (troughs along the veins, from a shape-burst gradient) and a grey map lowering the
//! specular reflection on the veins. This module makes the same maps from a `Venation`
//! and its `Blade`, in the texture space sprig's generalized cylinders use: u across,
//! v along, pixel (i, j) of a W_px × H_px image at u = (i + ½)/W_px, v = 1 − (j + ½)/H_px
//! (row 0 is the tip), which is the blade point x = (u − ½)·W(v), y = v·L. The maps are
//! therefore the blade's pattern stretched onto the unit square, as the cylinder's
//! texture coordinates stretch it back.
//!
//! Every map is gathered per pixel from the veins near the pixel's blade point (see
//! `veins`), rows in parallel; a pixel depends on nothing but its own position, so the
//! output is the same on any number of threads.

mod lattice;
mod mottle;
mod noise;
mod veins;

use crate::{Blade, Venation, VenationError};
use image::{ImageBuffer, Luma, Rgb, RgbImage};
use mottle::Mottle;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use veins::{Footprint, Veins};

/// Largest image side the parameters accept.
pub const MAX_SIDE: u32 = 16384;
/// Largest pixel count the parameters accept: 2^26 (8192², the budget of the image files
/// sprig reads). The maps take 24 bytes a pixel (mask, colour, bump, specular) and their
/// PNGs a few more, so this is about 1.8 GiB; 16384² would take 7 GiB, a mistake rather
/// than a leaf.
pub const MAX_PIXELS: u64 = 1 << 26;

/// The thinnest vein's share of the vein colour; the thickest has all of it. Between,
/// the share grows as √(w / w_max), so fine veinlets fade toward the blade colour, as
/// they do on a real leaf, while the midrib stands out.
const THIN_VEIN_TINT: f32 = 0.3;

/// How the textures look and how large they are.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureParams {
    /// Pixels across (u); default 1024.
    pub width: u32,
    /// Pixels along (v); default 1024.
    pub height: u32,
    /// The two blade colours the clouds mix, sRGB in [0, 1]; default a mid and a dark
    /// leaf green.
    pub blade_colors: [[f32; 3]; 2],
    /// The colour of the thickest veins, sRGB in [0, 1]; default a pale yellow green.
    pub vein_color: [f32; 3],
    /// Feature size of the clouds, in the leaf's units (default 0.1, a tenth of a blade
    /// of length 1; scale it with the leaf like `VenationParams`' distances). The noise
    /// is evaluated in the blade's plane, so the mottling is round on the leaf, not
    /// stretched by the texture mapping.
    pub noise_scale: f32,
    /// Trough radius (from the vein's centre line) as a multiple of the vein's width;
    /// default 3. 0 leaves the bump map flat.
    pub trough_radius: f32,
    /// The specular map's value on a vein's centre, in [0, 1] (default 0.4); the blade
    /// elsewhere is 1.
    pub vein_specular: f32,
    /// Seed of the noise (default 1).
    pub seed: u64,
}

impl Default for TextureParams {
    fn default() -> Self {
        Self {
            width: 1024,
            height: 1024,
            blade_colors: [[0.33, 0.52, 0.14], [0.22, 0.40, 0.09]],
            vein_color: [0.60, 0.72, 0.32],
            noise_scale: 0.1,
            trough_radius: 3.0,
            vein_specular: 0.4,
            seed: 1,
        }
    }
}

fn out_of_range(name: &'static str, value: f64, range: &'static str) -> VenationError {
    VenationError::OutOfRange { name, value, range }
}

fn check_color(name: &'static str, c: &[f32; 3]) -> Result<(), VenationError> {
    match c.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        Some(&x) => Err(out_of_range(name, x as f64, "sRGB components in [0, 1]")),
        None => Ok(()),
    }
}

impl TextureParams {
    /// Checks the sizes (each side in 1..=`MAX_SIDE`, at most `MAX_PIXELS` in all), the
    /// colours, and the noise and trough parameters.
    pub fn validate(&self) -> Result<(), VenationError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_SIDE {
                return Err(out_of_range(name, v as f64, "in 1..=16384"));
            }
        }
        let pixels = self.width as u64 * self.height as u64;
        if pixels > MAX_PIXELS {
            return Err(out_of_range(
                "width × height",
                pixels as f64,
                "at most 2^26 pixels (8192²; the maps take about 28 bytes a pixel)",
            ));
        }
        for c in &self.blade_colors {
            check_color("blade_colors", c)?;
        }
        check_color("vein_color", &self.vein_color)?;
        if !(self.noise_scale.is_finite() && self.noise_scale > 0.0) {
            return Err(out_of_range(
                "noise_scale",
                self.noise_scale as f64,
                "finite and > 0",
            ));
        }
        if !(self.trough_radius.is_finite() && (0.0..=100.0).contains(&self.trough_radius)) {
            return Err(out_of_range(
                "trough_radius",
                self.trough_radius as f64,
                "in [0, 100]",
            ));
        }
        if !(0.0..=1.0).contains(&self.vein_specular) {
            return Err(out_of_range(
                "vein_specular",
                self.vein_specular as f64,
                "in [0, 1]",
            ));
        }
        Ok(())
    }
}

/// The maps, row-major, row 0 at the top (v = 1, the tip).
#[derive(Debug, Clone, PartialEq)]
pub struct VeinTextures {
    pub width: u32,
    pub height: u32,
    /// Vein coverage in [0, 1], antialiased.
    pub mask: Vec<f32>,
    /// sRGB in [0, 1].
    pub color: Vec<[f32; 3]>,
    /// Height in [0, 1]: 1 on the blade, troughs at the veins.
    pub bump: Vec<f32>,
    /// Specular (or translucency) weight in [0, 1]: 1 on the blade, lower on veins.
    pub specular: Vec<f32>,
}

/// Failure to write a texture set, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum TextureWriteError {
    #[error("cannot create the texture directory {}: {source}", .path.display())]
    CreateDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", .path.display())]
    Encode {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("cannot rename {} to {}: {source}", .from.display(), .to.display())]
    Rename {
        from: PathBuf,
        to: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{} would be {width}×{height} but its map has {len} values", .path.display()
    )]
    Size {
        path: PathBuf,
        width: u32,
        height: u32,
        len: usize,
    },
}

/// Checks that every edge joins two nodes and every node is finite with a width ≥ 0:
/// a pattern from `grow` always is, one built by hand may not be.
fn validate_venation(venation: &Venation) -> Result<(), VenationError> {
    let n = venation.nodes.len();
    if let Some(&(a, b)) = venation
        .edges
        .iter()
        .find(|&&(a, b)| a as usize >= n || b as usize >= n)
    {
        return Err(out_of_range(
            "venation.edges",
            a.max(b) as f64,
            "node indices below the node count",
        ));
    }
    if let Some(node) = venation
        .nodes
        .iter()
        .find(|p| !(p.iter().all(|x| x.is_finite()) && p[2] >= 0.0))
    {
        let bad = node
            .iter()
            .copied()
            .find(|x| !x.is_finite())
            .unwrap_or(node[2]);
        return Err(out_of_range(
            "venation.nodes",
            bad as f64,
            "finite coordinates and widths ≥ 0",
        ));
    }
    Ok(())
}

fn lerp3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
}

/// One texel of every map.
struct Texel {
    mask: f32,
    color: [f32; 3],
    bump: f32,
    specular: f32,
}

/// Everything a row needs, shared by all rows.
struct Rasterizer<'a> {
    blade: &'a Blade,
    veins: Veins,
    mottle: Mottle,
    params: &'a TextureParams,
}

impl Rasterizer<'_> {
    /// The texel at blade point (x, y) with footprint `fp`. Colours are mixed in sRGB,
    /// as Appendix A's layers were.
    fn texel(&self, x: f32, y: f32, fp: Footprint, on_blade: bool) -> Texel {
        let base = self.mottle.at(x, y);
        if !on_blade {
            return Texel {
                mask: 0.0,
                color: base,
                bump: 1.0,
                specular: 1.0,
            };
        }
        let s = self.veins.sample([x, y], fp);
        let rel = if self.veins.max_width > 0.0 {
            (s.width / self.veins.max_width).sqrt()
        } else {
            0.0
        };
        let tint = THIN_VEIN_TINT + (1.0 - THIN_VEIN_TINT) * rel;
        let vein = lerp3(base, self.params.vein_color, tint);
        Texel {
            mask: s.coverage,
            color: lerp3(base, vein, s.coverage),
            bump: s.height,
            specular: 1.0 - (1.0 - self.params.vein_specular) * s.coverage,
        }
    }

    /// Row j of the maps, written into its slices.
    fn row(
        &self,
        j: usize,
        mask: &mut [f32],
        color: &mut [[f32; 3]],
        bump: &mut [f32],
        spec: &mut [f32],
    ) {
        let (wp, hp) = (self.params.width as f32, self.params.height as f32);
        let v = 1.0 - (j as f32 + 0.5) / hp;
        let len = self.blade.length();
        let (w, y) = (self.blade.width_at(v), v * len);
        // Where the blade has no width the row is a single point: no vein is drawn there
        // (and its footprint across would be 0).
        let fp = Footprint {
            sx: w / wp,
            sy: len / hp,
        };
        for i in 0..mask.len() {
            let u = (i as f32 + 0.5) / wp;
            let t = self.texel((u - 0.5) * w, y, fp, w > 0.0);
            mask[i] = t.mask;
            color[i] = t.color;
            bump[i] = t.bump;
            spec[i] = t.specular;
        }
    }
}

/// Rasterizes the mask, colour, bump and specular maps of `venation` on `blade`.
pub fn rasterize(
    venation: &Venation,
    blade: &Blade,
    params: &TextureParams,
) -> Result<VeinTextures, VenationError> {
    params.validate()?;
    validate_venation(venation)?;
    let (wp, hp) = (params.width as usize, params.height as usize);
    let (half, len) = (0.5 * blade.max_width(), blade.length());
    // The largest footprint any pixel has across any direction: sx + sy at the widest row.
    let max_fp = 2.0 * half / wp as f32 + len / hp as f32;
    let r = Rasterizer {
        blade,
        veins: Veins::new(
            venation,
            params.trough_radius,
            [-half, 0.0],
            [half, len],
            max_fp,
        ),
        mottle: Mottle::new(params, [-half, 0.0], [half, len], (wp * hp) as f32),
        params,
    };
    let n = wp * hp;
    let mut t = VeinTextures {
        width: params.width,
        height: params.height,
        mask: vec![0.0; n],
        color: vec![[0.0; 3]; n],
        bump: vec![0.0; n],
        specular: vec![0.0; n],
    };
    t.mask
        .par_chunks_mut(wp)
        .zip(t.color.par_chunks_mut(wp))
        .zip(t.bump.par_chunks_mut(wp))
        .zip(t.specular.par_chunks_mut(wp))
        .enumerate()
        .for_each(|(j, (((m, c), b), s))| r.row(j, m, c, b, s));
    Ok(t)
}

fn to_u8(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn to_u16(x: f32) -> u16 {
    (x.clamp(0.0, 1.0) * 65535.0).round() as u16
}

/// One map, encoded and saved under a temporary name.
fn save_tmp<P>(
    path: &Path,
    width: u32,
    height: u32,
    len: usize,
    raw: Vec<P::Subpixel>,
) -> Result<(), TextureWriteError>
where
    P: image::Pixel + image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let size_err = || TextureWriteError::Size {
        path: path.to_owned(),
        width,
        height,
        len,
    };
    if len != width as usize * height as usize {
        return Err(size_err());
    }
    let img: ImageBuffer<P, Vec<P::Subpixel>> =
        ImageBuffer::from_raw(width, height, raw).ok_or_else(size_err)?;
    img.save_with_format(path, image::ImageFormat::Png)
        .map_err(|source| TextureWriteError::Encode {
            path: path.to_owned(),
            source,
        })
}

impl VeinTextures {
    /// Writes DIR/mask.png (8-bit grey), color.png (8-bit sRGB), bump.png (16-bit grey)
    /// and specular.png (8-bit grey), creating DIR if need be. Each is written under a
    /// temporary name first and all four are renamed once all are written, so a failure
    /// leaves the previous set (or none), never half a new one.
    pub fn write_pngs(&self, dir: &Path) -> Result<(), TextureWriteError> {
        std::fs::create_dir_all(dir).map_err(|source| TextureWriteError::CreateDir {
            path: dir.to_owned(),
            source,
        })?;
        let names = ["mask", "color", "bump", "specular"];
        let tmp: Vec<PathBuf> = names
            .iter()
            .map(|n| dir.join(format!(".{n}.png.tmp")))
            .collect();
        let written = self.write_tmp(&tmp);
        if written.is_err() {
            for p in &tmp {
                // Best effort: the error being returned is the one that matters.
                let _ = std::fs::remove_file(p);
            }
            return written;
        }
        for (from, n) in tmp.iter().zip(names) {
            let to = dir.join(format!("{n}.png"));
            std::fs::rename(from, &to).map_err(|source| TextureWriteError::Rename {
                from: from.clone(),
                to,
                source,
            })?;
        }
        Ok(())
    }

    fn write_tmp(&self, tmp: &[PathBuf]) -> Result<(), TextureWriteError> {
        let (w, h) = (self.width, self.height);
        let grey = |m: &[f32]| m.iter().map(|&x| to_u8(x)).collect::<Vec<u8>>();
        save_tmp::<Luma<u8>>(&tmp[0], w, h, self.mask.len(), grey(&self.mask))?;
        let rgb = self.color.iter().flatten().map(|&x| to_u8(x)).collect();
        save_tmp::<Rgb<u8>>(&tmp[1], w, h, self.color.len(), rgb)?;
        let bump = self.bump.iter().map(|&x| to_u16(x)).collect();
        save_tmp::<Luma<u16>>(&tmp[2], w, h, self.bump.len(), bump)?;
        save_tmp::<Luma<u8>>(&tmp[3], w, h, self.specular.len(), grey(&self.specular))
    }
}

/// Colours of `blade_picture`, sRGB.
const PAPER: [f32; 3] = [1.0, 1.0, 1.0];
const PICTURE_BLADE: [f32; 3] = [0.89, 0.94, 0.82];
const PICTURE_OUTLINE: [f32; 3] = [0.30, 0.42, 0.22];
const PICTURE_VEIN: [f32; 3] = [0.10, 0.17, 0.07];

/// Distance from (x, y) to the blade's outline, positive outside: the distance across,
/// |x| − W/2, divided by the outline's slope factor √(1 + (½ dW/dy)²) so the outline keeps
/// its thickness where it runs aslant (toward the tip and the base).
fn outline_distance(blade: &Blade, x: f32, y: f32) -> f32 {
    let len = blade.length();
    let v = y / len;
    let dv = 1e-3;
    let slope = 0.5 * (blade.width_at(v + dv) - blade.width_at(v - dv)) / (2.0 * dv * len);
    (x.abs() - 0.5 * blade.width_at(v)) / (1.0 + slope * slope).sqrt()
}

/// A picture of the pattern in the blade's plane, `height` pixels along the blade
/// (clamped to 1..=16384) and as wide as the blade's aspect makes it: the outline from
/// W filled light, the veins drawn dark at their widths (antialiased as the mask is).
/// Unlike the textures, this is the pattern undistorted, to look at.
pub fn blade_picture(venation: &Venation, blade: &Blade, height: u32) -> RgbImage {
    let hp = height.clamp(1, MAX_SIDE);
    let (len, maxw) = (blade.length(), blade.max_width());
    let wp = ((hp as f32 * maxw / len).round() as u32).clamp(1, MAX_SIDE);
    let s = len / hp as f32;
    let half = 0.5 * wp as f32 * s;
    // A hand-built pattern with bad indices simply draws the valid edges (see `segments`).
    let veins = Veins::new(venation, 0.0, [-half, 0.0], [half, len], 2.0 * s);
    let fp = Footprint { sx: s, sy: s };
    let mut buf = vec![0u8; wp as usize * hp as usize * 3];
    buf.par_chunks_mut(wp as usize * 3)
        .enumerate()
        .for_each(|(j, row)| {
            let y = len - (j as f32 + 0.5) * s;
            for (i, px) in row.chunks_exact_mut(3).enumerate() {
                let x = (i as f32 + 0.5) * s - half;
                let e = outline_distance(blade, x, y);
                // The fill's edge, box-filtered across it like the veins.
                let fill = (0.5 - e / s).clamp(0.0, 1.0);
                let mut c = lerp3(PAPER, PICTURE_BLADE, fill);
                c = lerp3(c, PICTURE_OUTLINE, veins::coverage(e, s, 1.2 * s));
                c = lerp3(c, PICTURE_VEIN, veins.sample([x, y], fp).coverage);
                for (o, v) in px.iter_mut().zip(c) {
                    *o = to_u8(v);
                }
            }
        });
    // The buffer has exactly wp × hp × 3 bytes, so `from_raw` cannot fail.
    RgbImage::from_raw(wp, hp, buf).expect("buffer sized for the image")
}
