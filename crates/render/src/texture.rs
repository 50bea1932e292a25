//! Image textures (PNG, JPEG): linear RGB, bilinear lookup, wrapping in both directions.

use crate::math::{Vec2, Vec3};
use std::path::Path;

/// The most pixels an image file may have: 2²⁶ (8192 × 8192). Decoded to linear RGB a
/// pixel takes 12 bytes, so an image at the limit holds 768 MiB.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 26;

#[derive(Debug, Clone)]
pub struct Texture {
    pub width: usize,
    pub height: usize,
    /// Linear RGB, row 0 at the top of the image (v = 1).
    pub texels: Vec<Vec3>,
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// No texels: looks up as white, and bump maps leave the normal alone.
    pub fn empty() -> Texture {
        Texture {
            width: 0,
            height: 0,
            texels: Vec::new(),
        }
    }

    /// Reads an image file (PNG, JPEG) of at most [`MAX_IMAGE_PIXELS`]: its header is read
    /// first, so a small file that claims a larger image (a decompression bomb) is refused
    /// before anything is decoded.
    pub fn open(path: &Path) -> Result<Texture, String> {
        let cannot =
            |e: &dyn std::fmt::Display| format!("cannot read texture `{}`: {e}", path.display());
        let reader = || {
            image::ImageReader::open(path)
                .and_then(|r| r.with_guessed_format())
                .map_err(|e| cannot(&e))
        };
        let (w, h) = reader()?.into_dimensions().map_err(|e| cannot(&e))?;
        let pixels = w as u64 * h as u64;
        if pixels > MAX_IMAGE_PIXELS {
            return Err(cannot(&format!(
                "it is {w}x{h}, {:.0} M pixels, more than the {} M pixels an image may have",
                pixels as f64 / 1e6,
                MAX_IMAGE_PIXELS >> 20
            )));
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(w);
        limits.max_image_height = Some(h);
        // The decoder's own buffers: up to 16-bit RGBA.
        limits.max_alloc = Some(pixels.max(1) * 8 + (1 << 20));
        let mut reader = reader()?;
        reader.limits(limits);
        let img = reader.decode().map_err(|e| cannot(&e))?.to_rgb8();
        let (w, h) = img.dimensions();
        let texels = img
            .pixels()
            .map(|p| Vec3::from(p.0.map(|c| srgb_to_linear(c as f32 / 255.0))))
            .collect();
        Ok(Texture {
            width: w as usize,
            height: h as usize,
            texels,
        })
    }

    /// Bilinear lookup at (u, v), wrapping; v = 0 is the bottom of the image.
    pub fn lookup(&self, uv: Vec2) -> Vec3 {
        self.sample(uv, true)
    }

    /// Bilinear lookup; without `wrap`, coordinates outside [0, 1] take the edge texels.
    pub fn sample(&self, uv: Vec2, wrap: bool) -> Vec3 {
        if self.texels.is_empty() {
            return Vec3::ONE;
        }
        let (u, v) = if wrap {
            (uv.x.rem_euclid(1.0), uv.y.rem_euclid(1.0))
        } else {
            (uv.x.clamp(0.0, 1.0), uv.y.clamp(0.0, 1.0))
        };
        let x = u * self.width as f32 - 0.5;
        let y = (1.0 - v) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (w, h) = (self.width as i64, self.height as i64);
        let at = |i: f32, j: f32| {
            let (i, j) = if wrap {
                ((i as i64).rem_euclid(w), (j as i64).rem_euclid(h))
            } else {
                ((i as i64).clamp(0, w - 1), (j as i64).clamp(0, h - 1))
            };
            self.texels[j as usize * self.width + i as usize]
        };
        let top = at(x0, y0).lerp(at(x0 + 1.0, y0), fx);
        let bottom = at(x0, y0 + 1.0).lerp(at(x0 + 1.0, y0 + 1.0), fx);
        top.lerp(bottom, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_and_wrapping() {
        let t = Texture {
            width: 2,
            height: 1,
            texels: vec![Vec3::ZERO, Vec3::ONE],
        };
        // Texel centres at u = 0.25 and 0.75; halfway between them is grey.
        assert!((t.lookup(Vec2::new(0.5, 0.5)) - Vec3::splat(0.5)).length() < 1e-6);
        assert!((t.lookup(Vec2::new(0.25, 0.5)) - Vec3::ZERO).length() < 1e-6);
        assert_eq!(
            t.lookup(Vec2::new(1.25, 7.5)),
            t.lookup(Vec2::new(0.25, 0.5))
        );
        // u = 0 wraps between the last and the first texel.
        assert!((t.lookup(Vec2::new(0.0, 0.5)) - Vec3::splat(0.5)).length() < 1e-6);
        // Without wrapping, the edges hold their texels.
        assert_eq!(t.sample(Vec2::new(0.0, 0.5), false), Vec3::ZERO);
        assert_eq!(t.sample(Vec2::new(1.7, 0.5), false), Vec3::ONE);
    }
}
