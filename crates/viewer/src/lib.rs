//! `sprig-viewer`: sprig's scenes drawn on the GPU with wgpu, as the software preview
//! (`sprig-preview`, cpfg's OpenGL window) draws them: the same triangles (meshes, lines as
//! tubes or ribbons, spheres, discs, hairs as ribbons), framing, render modes (unlit, flat,
//! smooth) and colours (colormap index lighting, OpenGL material lighting of colour tables
//! and shade trees), the lighting done in WGSL (`shader.wgsl`). [`screenshot`] draws one
//! frame offscreen, without a window; the `sprig-view` binary writes it as PNG.

pub mod geometry;
pub mod gpu;
pub mod overlay;
pub mod refine;
pub mod shade_tree;
pub mod window;

use gpu::{Buffers, Gpu, Pipelines};
use sprig_preview::camera::View;
use sprig_preview::raster::Frame;
use sprig_scene::Scene;

/// How shade trees are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Look {
    /// As `sprig preview` draws them: each tree's OpenGL material (evaluated at the
    /// triangles' corners), hairs unlit.
    Preview,
    /// Compiled to GPU shaders (`shade_tree`): the path tracer's formulas per pixel
    /// (textures, bumps, the leaf BDF's translucency, outlines, veins), hairs by
    /// Kajiya–Kay.
    #[default]
    Materials,
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("no GPU adapter: {0} (a software one: apt-get install mesa-vulkan-drivers)")]
    NoAdapter(String),
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    #[error("{0}")]
    Options(String),
    #[error("too large for the GPU: {0}")]
    TooLarge(String),
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    #[error("the GPU failed: {0}")]
    Gpu(String),
}

/// What [`screenshot`] draws: the preview's options (size, shading, supersampling,
/// wireframe), one record for both.
pub use sprig_preview::Options;

/// Draws `scene` offscreen and returns the image (sRGB, 8 bits), sampled and averaged as
/// `sprig_preview::render` does with the same options.
pub fn screenshot(
    gpu: &Gpu,
    scene: &Scene,
    opts: &Options,
    look: Look,
) -> Result<image::RgbImage, Error> {
    // The preview's limits: 1 to 4 samples along each axis, samples within its budget.
    opts.check().map_err(Error::Options)?;
    let ss = opts.supersample;
    let (w, h) = (opts.width.max(1) * ss, opts.height.max(1) * ss);
    let limits = gpu.device.limits();
    let max = limits.max_texture_dimension_2d;
    if w > max || h > max {
        return Err(Error::TooLarge(format!(
            "a {w}x{h} frame (supersampled {ss}x{ss}); this GPU draws at most {max} pixels \
             along each side"
        )));
    }
    let readback = readback_row(w) * h as u64;
    if readback > limits.max_buffer_size {
        return Err(Error::TooLarge(format!(
            "a {w}x{h} frame (supersampled {ss}x{ss}) needs a {readback}-byte buffer to read it \
             back; this GPU allows {}",
            limits.max_buffer_size
        )));
    }
    let view = View::new(&scene.camera, &scene.view_volume, w, h);
    // The preview's look needs no programs (and grows no venation patterns for them).
    let programs = match look {
        Look::Materials => shade_tree::Programs::compile(scene),
        Look::Preview => shade_tree::Programs::default(),
    };
    let drawing = geometry::Drawing {
        shading: opts.shading,
        wireframe: opts.wireframe || scene.render_mode == sprig_scene::RenderMode::Wireframe,
    };
    let geometry = geometry::build(scene, &view, ss, drawing, &programs);
    // The GPU's own errors (out of memory, limits) as errors, not the default panic.
    let oom = gpu.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    for w in &programs.warnings {
        eprintln!("warning: {w}");
    }
    let frame = (|| {
        let mut pipelines = Pipelines::new(gpu, gpu.color_format(), &[1], &[look]);
        pipelines.set_shapes(gpu, &programs.shapes, !scene.hairs.is_empty());
        let buffers = Buffers::new(gpu, &pipelines, &geometry, scene, &programs)?;
        buffers.set_view(gpu, &view, 1, true);
        draw_offscreen(gpu, &pipelines, &buffers, (w, h), look, scene.background)
    })();
    let errors = [
        pollster::block_on(validation.pop()),
        pollster::block_on(oom.pop()),
    ];
    if let Some(e) = errors.into_iter().flatten().next() {
        return Err(Error::Gpu(e.to_string()));
    }
    Ok(sprig_preview::downsample(
        &frame?,
        opts.width.max(1),
        opts.height.max(1),
        ss,
    ))
}

/// Bytes a row of `width` texels of at most 16 bytes takes in a readback buffer (copies
/// align rows).
fn readback_row(width: u32) -> u64 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
    (width as u64 * 16).div_ceil(align) * align
}

/// An IEEE half-precision float's value.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = (h >> 10) & 0x1f;
    let mantissa = (h & 0x3ff) as f32;
    sign * match exponent {
        0 => mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + mantissa / 1024.0) * 2f32.powi(e as i32 - 15),
    }
}

/// Draws into a texture and reads its linear colours back.
fn draw_offscreen(
    gpu: &Gpu,
    pipelines: &Pipelines,
    buffers: &Buffers,
    (w, h): (u32, u32),
    look: Look,
    background: [f32; 3],
) -> Result<Frame, Error> {
    let device = &gpu.device;
    let extent = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let target = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("sprig-view frame"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: gpu.color_format(),
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
        texture_binding_view_dimension: None,
    });
    let view = target.create_view(&Default::default());
    // Rows of 16-byte (or 8-byte, half-float) texels, padded to the copy alignment.
    let half = gpu.color_format() == wgpu::TextureFormat::Rgba16Float;
    let row = w as u64 * if half { 8 } else { 16 };
    let padded = readback_row(w);
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sprig-view readback"),
        size: padded * h as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    buffers.draw(
        gpu,
        pipelines,
        &mut encoder,
        &view,
        None,
        1,
        look,
        (w, h),
        background,
        true,
    )?;
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: &target,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                // At most 4 × 16 × 16384 bytes a row: fits u32.
                bytes_per_row: Some(padded as u32),
                rows_per_image: Some(h),
            },
        },
        extent,
    );
    gpu.queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        // The receiver waits below; a send can only fail if it is gone.
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| Error::Readback(e.to_string()))?
        .map_err(|e| Error::Readback(e.to_string()))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| Error::Readback(e.to_string()))?;
    let mut color = Vec::with_capacity((w * h) as usize);
    for y in 0..h as usize {
        let start = y * padded as usize;
        let bytes = &data[start..start + row as usize];
        if half {
            color.extend(
                bytes
                    .chunks_exact(8)
                    .map(|t| [0, 2, 4].map(|k| f16_to_f32(u16::from_le_bytes([t[k], t[k + 1]])))),
            );
        } else {
            color.extend(bytes.chunks_exact(16).map(|t| {
                [0, 4, 8].map(|k| f32::from_le_bytes([t[k], t[k + 1], t[k + 2], t[k + 3]]))
            }));
        }
    }
    drop(data);
    readback.unmap();
    Ok(Frame {
        width: w as usize,
        height: h as usize,
        color,
        depth: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::f16_to_f32;

    #[test]
    fn half_floats_read_as_their_values() {
        assert_eq!(f16_to_f32(0x0000), 0.0);
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0x3800), 0.5);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
        assert!(f16_to_f32(0x7e00).is_nan());
    }
}
