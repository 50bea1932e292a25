//! The film: per-pixel sums of radiance and sample counts (so an interrupted render keeps
//! every sample it computed), written as PNG (exposure, clamp, sRGB) or EXR (linear).

use crate::math::Vec3;
use std::path::Path;

#[derive(Debug, Clone)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub sum: Vec<[f64; 3]>,
    pub count: Vec<u32>,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Film {
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            sum: vec![[0.0; 3]; n],
            count: vec![0; n],
        }
    }

    /// The mean radiance of a pixel (black before its first sample).
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        let i = (y * self.width + x) as usize;
        let n = self.count[i].max(1) as f64;
        let s = self.sum[i];
        Vec3::new((s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32)
    }

    /// Fewest and most samples any pixel holds.
    pub fn sample_range(&self) -> (u32, u32) {
        let lo = self.count.iter().copied().min().unwrap_or(0);
        let hi = self.count.iter().copied().max().unwrap_or(0);
        (lo, hi)
    }

    /// 8-bit sRGB: radiance × exposure, clamped to [0, 1].
    pub fn to_rgb8(&self, exposure: f32) -> image::RgbImage {
        image::RgbImage::from_fn(self.width, self.height, |x, y| {
            let c = self.pixel(x, y) * exposure;
            image::Rgb(
                c.to_array()
                    .map(|v| (linear_to_srgb(v) * 255.0 + 0.5) as u8),
            )
        })
    }

    /// Linear RGB in OpenEXR (32-bit float channels).
    pub fn write_exr(&self, path: &Path) -> Result<(), String> {
        exr::prelude::write_rgb_file(path, self.width as usize, self.height as usize, |x, y| {
            let c = self.pixel(x as u32, y as u32);
            (c.x, c.y, c.z)
        })
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
    }
}

pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}
