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
        self.sample_range_rows((0, self.height))
    }

    /// Fewest and most samples any pixel of the rows `[r0, r1)` holds.
    pub fn sample_range_rows(&self, (r0, r1): (u32, u32)) -> (u32, u32) {
        let w = self.width as usize;
        let rows = &self.count[r0.min(r1) as usize * w..r1.min(self.height) as usize * w];
        let lo = rows.iter().copied().min().unwrap_or(0);
        let hi = rows.iter().copied().max().unwrap_or(0);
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

    /// Linear RGB in OpenEXR (32-bit float channels), with each pixel's sample count
    /// (`samples`), so that renders with other seeds can be merged ([`merge`]).
    pub fn write_exr(&self, path: &Path) -> Result<(), String> {
        write_exr_part(self, (0, self.height), path)
    }
}

/// A film's rows as an OpenEXR part of the whole image: the mean radiance (R, G, B,
/// 32-bit float) and the samples behind it (`samples`, 32-bit unsigned) of the rows
/// `[r0, r1)`, the data window placed there in a display window of the whole image.
/// What `sprig render --tile` writes and [`merge`] reads.
pub fn write_exr_part(film: &Film, (r0, r1): (u32, u32), path: &Path) -> Result<(), String> {
    use exr::prelude::*;
    let (r0, r1) = (r0.min(film.height), r1.min(film.height));
    let w = film.width as usize;
    let rows = (r1.saturating_sub(r0)) as usize;
    let pixels = (r0 as usize * w..r1 as usize * w).map(|i| (i % w, i / w));
    let channel = |k: usize| -> Vec<f32> {
        pixels
            .clone()
            .map(|(x, y)| film.pixel(x as u32, y as u32).to_array()[k])
            .collect()
    };
    let (r, g, b) = (channel(0), channel(1), channel(2));
    let samples: Vec<u32> = film.count[r0 as usize * w..r1 as usize * w].to_vec();
    let channels = AnyChannels::sort(SmallVec::from_vec(vec![
        AnyChannel::new("R", FlatSamples::F32(r)),
        AnyChannel::new("G", FlatSamples::F32(g)),
        AnyChannel::new("B", FlatSamples::F32(b)),
        AnyChannel::new("samples", FlatSamples::U32(samples)),
    ]));
    let mut layer = Layer::new(
        (w, rows.max(1)),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    layer.attributes.layer_position = Vec2(0, r0 as i32);
    let mut image = Image::from_layer(layer);
    image.attributes.display_window = IntegerBounds::new((0, 0), (w, film.height as usize));
    // One thread: blocks compressed in parallel land in the file in the order they finish,
    // and the same render must give the same file.
    image
        .write()
        .non_parallel()
        .to_file(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// Joins EXR parts of one image (tiles, or whole images rendered with other seeds) into a
/// film: each pixel's mean weighted by its samples. A pixel that only one part holds
/// keeps that part's value bit for bit (mean × n / n is exact in doubles for n < 2^29),
/// so tiles merge into the one-piece render.
pub fn merge(paths: &[std::path::PathBuf]) -> Result<Film, String> {
    use exr::prelude::*;
    let mut film: Option<Film> = None;
    for path in paths {
        let cannot = |e: &dyn std::fmt::Display| format!("cannot read `{}`: {e}", path.display());
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_file(path)
            .map_err(|e| cannot(&e))?;
        let display = image.attributes.display_window;
        // The display window comes from the file: checked before the film is allocated.
        crate::settings::check_image_size(
            display.size.width() as u64,
            display.size.height() as u64,
        )
        .map_err(|e| cannot(&format!("its display window: {e}")))?;
        let (w, h) = (display.size.width() as u32, display.size.height() as u32);
        let f = film.get_or_insert_with(|| Film::new(w, h));
        if (f.width, f.height) != (w, h) {
            return Err(format!(
                "`{}` is {w}x{h}, the first part {}x{}: parts of one image must be one size",
                path.display(),
                f.width,
                f.height
            ));
        }
        let layer = &image.layer_data;
        let find = |name: &str| {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == name)
                .ok_or_else(|| format!("`{}` has no `{name}` channel (not written by sprig render --tile or --exr)", path.display()))
        };
        let value = |c: &AnyChannel<FlatSamples>, i: usize| c.sample_data.value_by_flat_index(i);
        let (r, g, b, n) = (find("R")?, find("G")?, find("B")?, find("samples")?);
        let pos = layer.attributes.layer_position;
        let size = layer.size;
        for ly in 0..size.height() {
            for lx in 0..size.width() {
                let (x, y) = (
                    lx as i64 + pos.x() as i64 - display.position.x() as i64,
                    ly as i64 + pos.y() as i64 - display.position.y() as i64,
                );
                if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                    continue;
                }
                let li = ly * size.width() + lx;
                let count = value(n, li).to_u32();
                if count == 0 {
                    continue;
                }
                let c = [
                    value(r, li).to_f32(),
                    value(g, li).to_f32(),
                    value(b, li).to_f32(),
                ];
                let i = (y as u32 * w + x as u32) as usize;
                for (sum, c) in f.sum[i].iter_mut().zip(c) {
                    *sum += c as f64 * count as f64;
                }
                f.count[i] += count;
            }
        }
    }
    film.ok_or_else(|| "no parts to merge".to_string())
}

pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}
