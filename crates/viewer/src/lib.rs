//! `sprig-viewer`: sprig's scenes drawn on the GPU with wgpu, as the software preview
//! (`sprig-preview`, cpfg's OpenGL window) draws them: the same triangles (meshes, lines as
//! tubes or ribbons, spheres, discs, hairs as ribbons), framing, render modes (unlit, flat,
//! smooth) and colours (colormap index lighting, OpenGL material lighting of colour tables
//! and shade trees), the lighting done in WGSL (`shader.wgsl`). [`screenshot`] draws one
//! frame offscreen, without a window; the `sprig-view` binary writes it as PNG.

pub mod geometry;
pub mod gpu;
pub mod window;

use gpu::{Buffers, COLOR_FORMAT, Gpu, Pipelines};
use sprig_preview::Shading;
use sprig_preview::camera::View;
use sprig_preview::raster::Frame;
use sprig_scene::Scene;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("no GPU adapter: {0} (a software one: apt-get install mesa-vulkan-drivers)")]
    NoAdapter(String),
    #[error("cannot open the GPU device: {0}")]
    Device(String),
    #[error("too large for the GPU: {0}")]
    TooLarge(String),
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
}

/// What [`screenshot`] draws.
#[derive(Debug, Clone)]
pub struct Options {
    pub width: u32,
    pub height: u32,
    /// `None`: as the scene's render mode says.
    pub shading: Option<Shading>,
    /// Samples per pixel along each axis (1 to 4), as the preview's supersampling.
    pub supersample: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            width: 800,
            height: 800,
            shading: None,
            supersample: 2,
        }
    }
}

/// Draws `scene` offscreen and returns the image (sRGB, 8 bits), sampled and averaged as
/// `sprig_preview::render` does with the same options.
pub fn screenshot(gpu: &Gpu, scene: &Scene, opts: &Options) -> Result<image::RgbImage, Error> {
    if !(1..=4).contains(&opts.supersample) {
        return Err(Error::TooLarge(format!(
            "the supersampling is 1 to 4 samples along each axis, not {}",
            opts.supersample
        )));
    }
    let ss = opts.supersample;
    let (w, h) = (opts.width.max(1) * ss, opts.height.max(1) * ss);
    let max = gpu.device.limits().max_texture_dimension_2d;
    if w > max || h > max {
        return Err(Error::TooLarge(format!(
            "a {w}x{h} frame (supersampled {ss}x{ss}); this GPU draws at most {max} pixels \
             along each side"
        )));
    }
    let view = View::new(&scene.camera, &scene.view_volume, w, h);
    let geometry = geometry::build(scene, &view, ss, opts.shading);
    let pipelines = Pipelines::new(gpu, COLOR_FORMAT, &[1]);
    let buffers = Buffers::new(gpu, &pipelines, &geometry, scene)?;
    buffers.set_view(gpu, &view);
    let frame = draw_offscreen(gpu, &pipelines, &buffers, (w, h), scene.background)?;
    Ok(sprig_preview::downsample(
        &frame,
        opts.width.max(1),
        opts.height.max(1),
        ss,
    ))
}

/// Draws into a texture and reads its linear colours back.
fn draw_offscreen(
    gpu: &Gpu,
    pipelines: &Pipelines,
    buffers: &Buffers,
    (w, h): (u32, u32),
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
        format: COLOR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
        texture_binding_view_dimension: None,
    });
    let view = target.create_view(&Default::default());
    // Rows of 16-byte texels, padded to the copy alignment.
    let row = w as u64 * 16;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
    let padded = row.div_ceil(align) * align;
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
        (w, h),
        background,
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
        let texels: &[[f32; 4]] = bytemuck::cast_slice(&data[start..start + row as usize]);
        color.extend(texels.iter().map(|t| [t[0], t[1], t[2]]));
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
