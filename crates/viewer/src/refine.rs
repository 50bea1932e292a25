//! Path-traced refinement: the viewer's current view rendered by sprig's path tracer
//! (`sprig-render`), pass by pass. The tracer's camera is made from the viewer's camera
//! ([`ViewCamera::ray_camera`]) so that the traced image shows what the window shows; the
//! tone mapping and the EXR are the path tracer's own ([`Film::to_rgb8`],
//! [`Film::write_exr`]), so a refined image is what `sprig render` writes for that camera.
//! [`Blit`] draws a pass's image into the window in place of the rasterized plant.

use crate::gpu::Gpu;
use sprig_preview::camera::View;
use sprig_render::camera::RayCamera;
use sprig_render::transport_args::TransportArgs;
use sprig_render::{Film, LightSettings, Progress, RenderSettings};
use sprig_scene::{Camera, Scene};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The viewer's camera: the view file's camera as orbited, then the image magnified and
/// moved (panned) by the user.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewCamera {
    pub camera: Camera,
    pub zoom: f64,
    /// Pixels the image is moved by (right, down).
    pub shift: [f64; 2],
}

impl ViewCamera {
    /// The view file's camera, not moved.
    pub fn of(scene: &Scene) -> ViewCamera {
        ViewCamera {
            camera: scene.camera,
            zoom: 1.0,
            shift: [0.0, 0.0],
        }
    }

    /// What the rasterizer draws into a `width`×`height` window.
    pub fn view(&self, scene: &Scene, width: u32, height: u32) -> View {
        View::new(
            &self.camera,
            &scene.view_volume,
            width.max(1),
            height.max(1),
        )
        .zoomed(self.zoom, self.shift)
    }

    /// The path tracer's camera for the same window: the same eye, direction, up, field of
    /// view (or parallel window framed on the same view volume), magnification and pan.
    pub fn ray_camera(&self, scene: &Scene, width: u32, height: u32) -> RayCamera {
        RayCamera::new(
            &self.camera,
            &scene.view_volume,
            &scene.bounds(),
            width.max(1),
            height.max(1),
        )
        .zoomed(self.zoom, self.shift)
    }
}

/// The render settings of a refinement: `sprig render`'s defaults at this size and sample
/// count with `lights` (`--sun`, `--sky`, `--ground`… as `sprig render` takes them) and
/// `transport` (`--max-depth`, `--accel`, `--clamp-indirect`, `--no-texture-filter`), so
/// that a refined image is the one `sprig render --size WxH --spp N` with the same
/// options makes.
pub fn settings(
    width: u32,
    height: u32,
    spp: u32,
    lights: &LightSettings,
    transport: &TransportArgs,
) -> RenderSettings {
    transport.apply(RenderSettings {
        width,
        height,
        spp,
        lights: lights.clone(),
        ..RenderSettings::default()
    })
}

/// Renders `scene` (built for the path tracer: `Renderer::Sprig`) through `camera` with
/// `settings`, calling `on_pass` with each finished pass's film, until the sample count
/// or `cancel`. Returns the last film and the path tracer's warnings.
pub fn trace(
    scene: &Scene,
    camera: &ViewCamera,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    on_pass: &mut dyn FnMut(&Progress, &Film),
) -> Result<(Film, Vec<String>), String> {
    let rays = camera.ray_camera(scene, settings.width, settings.height);
    let prepared = sprig_render::prepare_with_camera(scene, settings, rays)?;
    let film = sprig_render::render_observed(&prepared, settings, cancel, on_pass);
    Ok((film, prepared.warnings))
}

/// The first `STEM-trace-K.png` (K = 1, 2, …) in `folder` that is not there yet, with its
/// EXR beside it: saving again does not overwrite an earlier image.
pub fn save_paths(folder: &Path, stem: &str) -> (PathBuf, PathBuf) {
    let at = |k: u32, ext: &str| folder.join(format!("{stem}-trace-{k}.{ext}"));
    let k = (1..)
        .find(|&k| !at(k, "png").exists() && !at(k, "exr").exists())
        // The range is unbounded: `find` returns once a free name turns up.
        .unwrap_or(u32::MAX);
    (at(k, "png"), at(k, "exr"))
}

/// Writes the film as `sprig render` writes it: the PNG tone-mapped (`exposure`, clamp,
/// sRGB), the EXR linear with each pixel's sample count.
pub fn save(film: &Film, exposure: f32, png: &Path, exr: &Path) -> Result<(), String> {
    film.to_rgb8(exposure)
        .save(png)
        .map_err(|e| format!("cannot write `{}`: {e}", png.display()))?;
    film.write_exr(exr)
}

/// Draws an 8-bit sRGB image over the whole window: a pass of the refinement in place of
/// the rasterized plant. Each window pixel reads its own texel (no filtering), so the
/// window shows the traced pixels as they are.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    /// The same, blending the image over what is drawn by its alpha (the error overlay).
    over: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

/// An image on the GPU, ready for [`Blit::draw`].
pub struct Shown {
    bindings: wgpu::BindGroup,
    pub size: (u32, u32),
}

const BLIT_SHADER: &str = r#"
@group(0) @binding(0) var image: texture_2d<f32>;

@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the window.
    let x = f32(i32(i & 1u) * 4 - 1);
    let y = f32(i32(i >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let at = clamp(vec2<i32>(p.xy), vec2<i32>(0), size - vec2<i32>(1));
    return vec4<f32>(textureLoad(image, at, 0).rgb, 1.0);
}

@fragment
fn fs_over(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let at = clamp(vec2<i32>(p.xy), vec2<i32>(0), size - vec2<i32>(1));
    return textureLoad(image, at, 0);
}
"#;

impl Blit {
    /// The pipeline drawing into `format` (the window's).
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Blit {
        let device = &gpu.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sprig-view refined image shader"),
            source: wgpu::ShaderSource::Wgsl(BLIT_SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sprig-view refined image"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sprig-view refined image layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline_for = |entry: &str, blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("sprig-view refined image pipeline"),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = pipeline_for("fs", None);
        let over = pipeline_for("fs_over", Some(wgpu::BlendState::ALPHA_BLENDING));
        Blit {
            pipeline,
            over,
            layout,
        }
    }

    /// Uploads `image` (8-bit sRGB, as [`Film::to_rgb8`] makes it) into an sRGB texture, so
    /// that the shader reads linear colours and an sRGB window encodes them back as they
    /// were.
    pub fn upload(&self, gpu: &Gpu, image: &image::RgbImage) -> Shown {
        let (w, h) = image.dimensions();
        let mut rgba = Vec::with_capacity(w as usize * h as usize * 4);
        for p in image.pixels() {
            rgba.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        self.upload_rgba(gpu, &rgba, (w, h))
    }

    /// Uploads an 8-bit sRGB image with alpha (for [`Blit::draw_over`]).
    pub fn upload_overlay(&self, gpu: &Gpu, image: &image::RgbaImage) -> Shown {
        self.upload_rgba(gpu, image.as_raw(), image.dimensions())
    }

    fn upload_rgba(&self, gpu: &Gpu, pixels: &[u8], (w, h): (u32, u32)) -> Shown {
        let (w, h) = (w.max(1), h.max(1));
        let extent = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("sprig-view refined image"),
            size: extent,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
            texture_binding_view_dimension: None,
        });
        // An empty image (no pixels) leaves the texture black.
        let mut rgba = pixels.to_vec();
        rgba.resize(w as usize * h as usize * 4, 0);
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            extent,
        );
        let view = texture.create_view(&Default::default());
        let bindings = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sprig-view refined image"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            }],
        });
        Shown {
            bindings,
            size: (w, h),
        }
    }

    /// Records drawing `shown` over all of `target`.
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        shown: &Shown,
    ) {
        self.pass(encoder, target, shown, false);
    }

    /// Records blending `shown` (uploaded by [`Blit::upload_overlay`]) over what `target`
    /// holds.
    pub fn draw_over(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        shown: &Shown,
    ) {
        self.pass(encoder, target, shown, true);
    }

    fn pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        shown: &Shown,
        over: bool,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sprig-view refined image pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if over {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(if over { &self.over } else { &self.pipeline });
        pass.set_bind_group(0, &shown.bindings, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_scene::{Bounds, Projection};

    /// Scene points land on the same pixels in the rasterizer's view and in the path
    /// tracer's camera (the ray through the rasterizer's pixel passes within a pixel of the
    /// point), for both projections, the view file's camera and a moved one.
    #[test]
    fn the_tracer_camera_sees_points_where_the_viewer_draws_them() {
        let mut scene = Scene {
            view_volume: Bounds {
                min: [-2.0, -1.0, -2.0],
                max: [2.0, 4.0, 2.0],
            },
            ..Scene::default()
        };
        let points = [
            [0.0, 1.0, 0.0],
            [1.0, 2.5, -1.0],
            [-1.2, 0.5, 1.0],
            [0.8, -0.3, 1.0],
        ];
        let (w, h) = (320, 200);
        for projection in [Projection::Perspective, Projection::Parallel] {
            scene.camera = Camera {
                projection,
                eye: [3.0, 2.0, 10.0],
                target: [0.5, 1.0, 0.0],
                fov: 70.0,
                ..Camera::default()
            };
            let plain = ViewCamera::of(&scene);
            let moved = ViewCamera {
                zoom: 1.2,
                shift: [-23.0, 9.0],
                ..plain
            };
            for camera in [plain, moved] {
                let view = camera.view(&scene, w, h);
                let rays = camera.ray_camera(&scene, w, h);
                for p in points {
                    let s = view.project(p).expect("in front of the eye");
                    assert!(
                        (0.0..w as f64).contains(&s.x) && (0.0..h as f64).contains(&s.y),
                        "{projection:?} {p:?} off the image: {s:?}"
                    );
                    let (o, d) = rays.ray(s.x as f32, s.y as f32);
                    let p = sprig_render::math::Vec3::from(p);
                    // The point's distance from the ray, in pixels at its depth.
                    let along = (p - o).dot(d);
                    let miss = (p - o - d * along).length();
                    let pixels = miss / rays.pixel_size(along);
                    assert!(
                        pixels < 0.01,
                        "{projection:?} {camera:?} {p:?}: {pixels} px"
                    );
                }
                // A pixel's footprint is the same: the zoom magnifies both alike.
                let depth = 10.0;
                let raster = 1.0 / view.pixels_per_unit(glam::DVec3::new(0.0, 0.0, depth));
                let traced = rays.pixel_size(depth as f32) as f64;
                assert!((raster - traced).abs() < 1e-4 * raster, "{raster} {traced}");
            }
        }
    }

    #[test]
    fn saved_names_do_not_overwrite_earlier_images() {
        let dir = std::env::temp_dir().join(format!("sprig-view-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (png, exr) = save_paths(&dir, "bush");
        assert_eq!(png, dir.join("bush-trace-1.png"));
        assert_eq!(exr, dir.join("bush-trace-1.exr"));
        let mut film = Film::new(3, 2);
        film.sum[0] = [0.5, 0.25, 1.0];
        film.count[0] = 1;
        save(&film, 2.0, &png, &exr).unwrap();
        let read = image::open(&png).unwrap().to_rgb8();
        assert_eq!(read, film.to_rgb8(2.0));
        assert_ne!(read, film.to_rgb8(1.0));
        let merged = sprig_render::film::merge(std::slice::from_ref(&exr)).unwrap();
        assert_eq!(merged.count, film.count);
        assert_eq!(merged.pixel(0, 0), film.pixel(0, 0));
        assert_eq!(save_paths(&dir, "bush").0, dir.join("bush-trace-2.png"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
