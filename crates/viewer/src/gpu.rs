//! The GPU: device, the pipelines (faces drawn from both sides, in one pass: a two-sided
//! surface's back faces are their front twins seen from behind, `Mesh::twins`), buffers
//! of a [`Geometry`], and drawing into a colour target.

use crate::geometry::{Geometry, GpuLight, GpuMaterial, Group, Vertex};
use crate::shade_tree::Programs;
use crate::{Error, Look};
use bytemuck::{Pod, Zeroable};
use sprig_preview::Shading;
use sprig_preview::camera::View;
use wgpu::util::DeviceExt;

/// The formats offscreen colour is drawn in: linear, as the preview's samples are; 32-bit
/// floats, or 16-bit where the GPU cannot draw those (GL).
const COLOR_FORMATS: [wgpu::TextureFormat; 2] = [
    wgpu::TextureFormat::Rgba32Float,
    wgpu::TextureFormat::Rgba16Float,
];
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A GPU device and queue.
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// The first adapter wgpu offers: Vulkan (a software one such as Mesa's lavapipe where
    /// there is no GPU), else GL. [`Error::NoAdapter`] where there is none.
    pub fn new() -> Result<Gpu, Error> {
        let mut last = None;
        for instance in Gpu::instances() {
            match Gpu::with_instance(instance, None) {
                Err(Error::NoAdapter(e)) => last = Some(e),
                other => return other,
            }
        }
        Err(Error::NoAdapter(last.unwrap_or_default()))
    }

    /// Instances to try in turn: Vulkan (or Metal, DX12), then GL, so that GL's display
    /// probing is skipped where Vulkan serves; only the backends `WGPU_BACKEND` names
    /// where it is set.
    pub fn instances() -> Vec<wgpu::Instance> {
        let make = |backends| {
            let mut d = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            d.backends = backends;
            wgpu::Instance::new(d)
        };
        match wgpu::Backends::from_env() {
            Some(chosen) => vec![make(chosen)],
            None => vec![make(wgpu::Backends::PRIMARY), make(wgpu::Backends::GL)],
        }
    }

    /// A device of `instance` that can draw into `surface` where one is given.
    pub fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, Error> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| Error::NoAdapter(e.to_string()))?;
        // As much as the adapter allows: large scenes need large buffers.
        let limits = adapter.limits();
        // Blending into 32-bit float targets (thin hairs), where the adapter can.
        let features = adapter.features() & wgpu::Features::FLOAT32_BLENDABLE;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sprig-view"),
            required_limits: limits,
            required_features: features,
            ..Default::default()
        }))
        .map_err(|e| Error::Device(e.to_string()))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// The linear format offscreen frames are drawn in.
    pub fn color_format(&self) -> wgpu::TextureFormat {
        // Drawn into, read back, and blended into (thin hairs).
        let renderable = |f: &wgpu::TextureFormat| {
            let features = self.adapter.get_texture_format_features(*f);
            let blendable = match f {
                wgpu::TextureFormat::Rgba32Float => self
                    .device
                    .features()
                    .contains(wgpu::Features::FLOAT32_BLENDABLE),
                _ => features
                    .flags
                    .contains(wgpu::TextureFormatFeatureFlags::BLENDABLE),
            };
            blendable
                && features.allowed_usages.contains(
                    wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                )
        };
        COLOR_FORMATS
            .into_iter()
            .find(renderable)
            .unwrap_or(COLOR_FORMATS[0])
    }

    /// The adapter's name and backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    /// A texture of `size` drawn into only (a depth buffer, a multisampled frame).
    pub fn attachment(
        &self,
        label: &str,
        size: (u32, u32),
        samples: u32,
        format: wgpu::TextureFormat,
    ) -> wgpu::Texture {
        self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
            texture_binding_view_dimension: None,
        })
    }

    pub fn name(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }
}

/// `Uniforms` in `shader.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Uniforms {
    clip: [[f32; 4]; 4],
    eye: [f32; 4],
    forward: [f32; 4],
    light_dir: [f32; 4],
    params: [f32; 4],
    counts: [u32; 4],
    background: [f32; 4],
    pixels: [f32; 4],
}

/// The least half width, in sample spacings of the target (pixels at one sample a pixel,
/// half pixels at four), that hairs are drawn with: thinner ones are widened to it and
/// blended by the share they cover (`ribbon_corner` in `shader.wgsl`). (At one sample a
/// pixel 0.5 and 1.0 were each further from 16 samples a pixel than 0.7 on most hairy
/// examples; 4× multisampled, 0.7 pixels was worse than no widening on three of four,
/// 0.35 better or equal on all.)
pub const HAIR_HALF_WIDTH: f32 = 0.7;

/// The thin hairs' blending: colour by the share covered, the target's alpha kept (an
/// opaque window stays opaque where a compositor reads it).
const COVER_BLENDING: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::SrcAlpha,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// Which hair segments a pipeline draws (`HAIR_PASS` in `shader.wgsl`, where the vertex
/// shader makes the segments of the other pass triangles of no area: the fragment
/// shaders do not discard, so depth is tested before they run).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pass {
    /// Surfaces, or wireframe edges.
    Surfaces = 0,
    /// Segments whose thinner end is at least [`HAIR_HALF_WIDTH`] on each side, drawn as
    /// wide as they are: opaque, with the surfaces.
    HairsOpaque = 1,
    /// The thinner segments, widened to [`HAIR_HALF_WIDTH`]: blended by their cover over
    /// all that is opaque, depth tested but not written (a thin hair in front does not
    /// hide the thin hairs behind it).
    HairsThin = 2,
}

impl Pass {
    /// The passes that draw `group`, in the order of [`Buffers::draw`]'s two rounds
    /// (where hairs are not `smooth`, all of them in the first: none is thin).
    fn of(group: Group, smooth: bool) -> &'static [Pass] {
        if group.is_hair() && smooth {
            &[Pass::HairsOpaque, Pass::HairsThin]
        } else if group.is_hair() {
            &[Pass::HairsOpaque]
        } else {
            &[Pass::Surfaces]
        }
    }
}

/// The pipelines: one for each sample count and fragment shader. The base shader's (`fs`, `fs_hairs`, and `fs_materials`
/// drawing grey) do not depend on the scene; each program shape of the scene's materials
/// has its own shader ([`Pipelines::set_shapes`]).
pub struct Pipelines {
    sets: Vec<PipelineSet>,
    /// Each shape's WGSL and pipelines (`fs_materials` of its shader).
    shapes: Vec<(String, Vec<PipelineSet>)>,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    samples: Vec<u32>,
    looks: Vec<Look>,
    /// Whether `sets` holds the base shader's hair pipelines (compiled for the first
    /// scene with hairs: a software GPU takes a while over each).
    base_hairs: bool,
}

struct PipelineSet {
    /// Samples a pixel (multisampling).
    samples: u32,
    /// The fragment shader's entry point.
    fragment: &'static str,
    pass: Pass,
    pipeline: wgpu::RenderPipeline,
}

/// The fragment shader a group of triangles is drawn with in a look.
fn fragment(look: Look, group: Group) -> &'static str {
    match (look, group) {
        (_, Group::Wire) => FS_WIRE,
        (Look::Preview, _) | (Look::Materials, Group::Plain) => "fs",
        (Look::Materials, Group::Hair) => "fs_hairs",
        (Look::Materials, Group::Shape(_) | Group::HairShape(_)) => "fs_materials",
    }
}

/// The fragment shader of wireframe edges, whose pipelines draw lines over everything.
const FS_WIRE: &str = "fs_wire";

const ATTRIBUTES: [wgpu::VertexAttribute; 8] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Uint32x3, 3 => Uint32x3, 4 => Uint32,
    5 => Float32x2, 6 => Uint32x2, 7 => Float32
];

impl Pipelines {
    /// Pipelines drawing into `format` with each of `samples` samples a pixel (1 or 4),
    /// in each of `looks`, before any shape is known.
    pub fn new(
        gpu: &Gpu,
        format: wgpu::TextureFormat,
        samples: &[u32],
        looks: &[Look],
    ) -> Pipelines {
        let device = &gpu.device;
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sprig-view bindings"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1),
                storage(2),
                storage(3),
                storage(4),
                storage(7),
                wgpu::BindGroupLayoutEntry {
                    binding: 5,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 6,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sprig-view layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let mut p = Pipelines {
            sets: Vec::new(),
            shapes: Vec::new(),
            layout,
            pipeline_layout,
            format,
            samples: samples.to_vec(),
            looks: looks.to_vec(),
            base_hairs: false,
        };
        let fragments = p.base_fragments(false);
        p.sets = p.compile(gpu, &crate::shade_tree::fallback_wgsl(), &fragments);
        p
    }

    /// The base shader's fragment shaders and passes for every look: those of surfaces
    /// and edges, or (`hairs`) those of hairs.
    fn base_fragments(&self, hairs: bool) -> Vec<(&'static str, Pass)> {
        let mut fragments: Vec<(&'static str, Pass)> = Vec::new();
        for &look in &self.looks {
            for group in [
                Group::Plain,
                Group::Hair,
                Group::Shape(0),
                Group::HairShape(0),
                Group::Wire,
            ] {
                if group.is_hair() != hairs {
                    continue;
                }
                for &pass in Pass::of(group, true) {
                    let f = (fragment(look, group), pass);
                    if !fragments.contains(&f) {
                        fragments.push(f);
                    }
                }
            }
        }
        fragments
    }

    /// Pipelines of each fragment shader and pass in `fragments`, for every sample
    /// count, from the shader with `shade_tree` as given.
    fn compile(
        &self,
        gpu: &Gpu,
        shade_tree: &str,
        fragments: &[(&'static str, Pass)],
    ) -> Vec<PipelineSet> {
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("sprig-view shader"),
                source: wgpu::ShaderSource::Wgsl(shader_source(shade_tree).into()),
            });
        let mut sets = Vec::new();
        for &samples in &self.samples {
            for &(fragment, pass) in fragments {
                let pipeline = self.pipeline(gpu, &module, samples, fragment, pass);
                sets.push(PipelineSet {
                    samples,
                    fragment,
                    pass,
                    pipeline,
                });
            }
        }
        sets
    }

    fn pipeline(
        &self,
        gpu: &Gpu,
        module: &wgpu::ShaderModule,
        samples: u32,
        fragment: &str,
        pass: Pass,
    ) -> wgpu::RenderPipeline {
        let wire = fragment == FS_WIRE;
        let thin = pass == Pass::HairsThin;
        let constants = [("HAIR_PASS", pass as u32 as f64)];
        gpu.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("sprig-view pipeline"),
                layout: Some(&self.pipeline_layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs"),
                    // The vertex shader chooses the hair segments a pass draws.
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: if wire { &[] } else { &constants },
                        ..Default::default()
                    },
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: if wire {
                        wgpu::PrimitiveTopology::LineList
                    } else {
                        wgpu::PrimitiveTopology::TriangleList
                    },
                    front_face: wgpu::FrontFace::Ccw,
                    // Faces are seen from both sides (two-sided lighting, and the back
                    // colours of two-sided surfaces by `front_facing`): nothing culled.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!wire && !thin),
                    // Reversed depth: 1 nearest. Edges are drawn over everything, later
                    // over earlier, as the preview draws them.
                    depth_compare: Some(if wire {
                        wgpu::CompareFunction::Always
                    } else {
                        wgpu::CompareFunction::Greater
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fragment),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: if wire { &[] } else { &constants },
                        ..Default::default()
                    },
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        blend: thin.then_some(COVER_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    /// Pipelines for each of `shapes` (in order), with those that draw hairs (and the
    /// base shader's hair pipelines) where `hairs`: those of shapes already compiled are kept (a reload whose materials keep
    /// their shapes compiles nothing).
    pub fn set_shapes(&mut self, gpu: &Gpu, shapes: &[crate::shade_tree::Shape], hairs: bool) {
        if hairs && !self.base_hairs {
            let fragments = self.base_fragments(true);
            let more = self.compile(gpu, &crate::shade_tree::fallback_wgsl(), &fragments);
            self.sets.extend(more);
            self.base_hairs = true;
        }
        let mut old = std::mem::take(&mut self.shapes);
        let all = [
            ("fs_materials", Pass::Surfaces),
            ("fs_materials", Pass::HairsOpaque),
            ("fs_materials", Pass::HairsThin),
        ];
        let wanted = if hairs { &all[..] } else { &all[..1] };
        for shape in shapes {
            let found = old.iter().position(|(w, sets)| {
                *w == shape.wgsl && wanted.iter().all(|f| sets.iter().any(|s| s.pass == f.1))
            });
            let sets = match found {
                Some(i) => old.swap_remove(i).1,
                None => self.compile(gpu, &shape.wgsl, wanted),
            };
            self.shapes.push((shape.wgsl.clone(), sets));
        }
    }
}

/// The whole shader: the preview's shading and the materials', with `shade_tree` (a
/// program shape's, `shade_tree::shape_wgsl`, or `shade_tree::fallback_wgsl`).
pub fn shader_source(shade_tree: &str) -> String {
    [
        include_str!("shader.wgsl"),
        include_str!("materials.wgsl"),
        shade_tree,
    ]
    .join("\n")
}

/// One draw: a vertex buffer of a group and its index buffer, if drawn indexed, with
/// how many vertices (or indices) it draws.
struct Draw {
    vertices: wgpu::Buffer,
    count: u32,
    group: Group,
    indices: Option<wgpu::Buffer>,
}

/// Unindexed draws of `vertices` in pieces of at most `per_buffer` (whole triangles and
/// whole edges).
fn push_chunks(
    out: &mut Vec<Draw>,
    vertices: &[Vertex],
    group: Group,
    per_buffer: usize,
    buffer: &dyn Fn(wgpu::BufferUsages, &[u8]) -> wgpu::Buffer,
) {
    for chunk in vertices.chunks(per_buffer) {
        out.push(Draw {
            vertices: buffer(wgpu::BufferUsages::VERTEX, bytemuck::cast_slice(chunk)),
            // A chunk holds at most u32::MAX vertices (`per_buffer` is clamped so).
            count: chunk.len() as u32,
            group,
            indices: None,
        });
    }
}

/// A geometry's buffers on the GPU.
pub struct Buffers {
    /// Vertex buffers, each within the device's buffer size limit.
    vertices: Vec<Draw>,
    uniforms: wgpu::Buffer,
    /// The shade trees' parameters (`P`), which the sliders write.
    params: wgpu::Buffer,
    bindings: wgpu::BindGroup,
    bounds: crate::geometry::Sphere,
    info: Info,
    /// The geometry's `view_dependent`: built again when the camera moves.
    pub view_dependent: bool,
}

/// What the uniforms are made from, besides the view.
#[derive(Debug, Clone, Copy)]
struct Info {
    table_len: u32,
    lights: u32,
    light_direction: [f32; 3],
    params: [f32; 3],
    shading: Shading,
    background: [f32; 3],
}

impl Buffers {
    pub fn new(
        gpu: &Gpu,
        pipelines: &Pipelines,
        geometry: &Geometry,
        scene: &sprig_scene::Scene,
        programs: &Programs,
    ) -> Result<Buffers, Error> {
        let device = &gpu.device;
        let limit = device.limits().max_buffer_size;
        let per_triangle = 3 * std::mem::size_of::<Vertex>() as u64;
        // At least one triangle a buffer: any device allows buffers of 256 MiB.
        let triangles_per_buffer = (limit / per_triangle).clamp(2, u32::MAX as u64 / 3) as usize;
        // Whole triangles and whole edges (vertex pairs) in each buffer.
        let per_buffer = triangles_per_buffer / 2 * 6;
        let buffer = |usage, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("sprig-view vertices"),
                contents,
                usage,
            })
        };
        let mut vertices = Vec::new();
        let mut from = 0;
        for &(group, n) in &geometry.groups {
            let of_group = &geometry.vertices[from..from + n];
            from += n;
            let indices = &geometry.plain_indices;
            if group == Group::Plain && !indices.is_empty() {
                let fits = |bytes: usize| bytes as u64 <= limit && bytes < u32::MAX as usize;
                if fits(std::mem::size_of_val(of_group))
                    && fits(std::mem::size_of_val(indices.as_slice()))
                {
                    let v = buffer(wgpu::BufferUsages::VERTEX, bytemuck::cast_slice(of_group));
                    let i = buffer(wgpu::BufferUsages::INDEX, bytemuck::cast_slice(indices));
                    // Fewer indices than bytes, which `fits` held under u32::MAX.
                    vertices.push(Draw {
                        vertices: v,
                        count: indices.len() as u32,
                        group,
                        indices: Some(i),
                    });
                    continue;
                }
                // Too large for one buffer: unindexed, in pieces, as the other groups.
                let all: Vec<Vertex> = indices.iter().map(|&i| of_group[i as usize]).collect();
                push_chunks(&mut vertices, &all, group, per_buffer, &buffer);
                continue;
            }
            push_chunks(&mut vertices, of_group, group, per_buffer, &buffer);
        }
        let storage_limit = device.limits().max_storage_buffer_binding_size;
        let material_bytes = std::mem::size_of_val(geometry.materials.as_slice()) as u64;
        if material_bytes > storage_limit {
            return Err(Error::TooLarge(format!(
                "{} materials need {material_bytes} bytes, more than the GPU's {storage_limit}",
                geometry.materials.len()
            )));
        }
        let materials: &[GpuMaterial] = &geometry.materials;
        let lights: &[GpuLight] = &geometry.lights;
        let storage = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let materials = storage("sprig-view materials", bytemuck::cast_slice(materials));
        // Bindings may not be empty: one zero where there are no lights, parameters or
        // packed patterns.
        let zero = [0u8; 64];
        let or_zero = |b: &'_ [u8]| -> Vec<u8> {
            if b.is_empty() {
                zero.to_vec()
            } else {
                b.to_vec()
            }
        };
        let lights_buffer = storage("sprig-view lights", &or_zero(bytemuck::cast_slice(lights)));
        let bytes = std::mem::size_of_val(programs.packed.as_slice()) as u64;
        if bytes > storage_limit {
            return Err(Error::TooLarge(format!(
                "vein patterns of {bytes} bytes, more than the GPU's {storage_limit}"
            )));
        }
        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sprig-view shade tree parameters"),
            contents: &or_zero(bytemuck::cast_slice(&programs.params)),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let packed = storage(
            "sprig-view vein patterns",
            &or_zero(bytemuck::cast_slice(&programs.packed)),
        );
        let ops = storage(
            "sprig-view shade tree programs",
            &or_zero(bytemuck::cast_slice(&programs.encoded())),
        );
        let layers = upload_layers(gpu, programs)?;
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sprig-view bilinear"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sprig-view uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bindings = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sprig-view bindings"),
            layout: &pipelines.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: materials.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: lights_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: packed.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&layers),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: ops.as_entire_binding(),
                },
            ],
        });
        Ok(Buffers {
            vertices,
            uniforms,
            params,
            bindings,
            bounds: geometry.bounds,
            view_dependent: geometry.view_dependent,
            info: Info {
                table_len: geometry.table_len,
                lights: geometry.lights.len() as u32,
                light_direction: geometry.light_direction,
                params: [
                    scene.diffuse_reflection,
                    scene.surface_ambient,
                    scene.surface_diffuse,
                ],
                shading: geometry.shading,
                background: scene.background,
            },
        })
    }

    /// Sets the shade trees' parameters (the sliders'; as many as compiled).
    pub fn set_params(&self, gpu: &Gpu, params: &[[f32; 4]]) {
        if !params.is_empty() {
            gpu.queue
                .write_buffer(&self.params, 0, bytemuck::cast_slice(params));
        }
    }

    /// Sets the view the next draw uses, and whether it draws `smooth_hairs` (those
    /// thinner than [`HAIR_HALF_WIDTH`] sample spacings widened and blended:
    /// antialiased, at the cost of a second pass over the hairs and more pixels drawn)
    /// into a target of `samples` samples a pixel.
    pub fn set_view(&self, gpu: &Gpu, view: &View, samples: u32, smooth_hairs: bool) {
        let depths = Geometry::depths(&self.bounds, view);
        let m = view.clip_matrix(depths).as_mat4();
        let (eye, forward) = (view.eye().as_vec3(), view.forward().as_vec3());
        let i = &self.info;
        let u = Uniforms {
            clip: m.to_cols_array_2d(),
            eye: [eye.x, eye.y, eye.z, view.is_perspective() as u32 as f32],
            forward: [forward.x, forward.y, forward.z, 0.0],
            light_dir: [
                i.light_direction[0],
                i.light_direction[1],
                i.light_direction[2],
                0.0,
            ],
            params: [i.params[0], i.params[1], i.params[2], 0.0],
            counts: [
                i.table_len,
                i.lights,
                match i.shading {
                    Shading::Unlit => 0,
                    Shading::Flat => 1,
                    Shading::Smooth => 2,
                },
                0,
            ],
            background: [i.background[0], i.background[1], i.background[2], 0.0],
            pixels: {
                let (w, h) = view.size();
                // In sample spacings: a 4× multisampled target's samples lie half a pixel
                // apart (and resolve most of a thin hair's coverage themselves).
                let half = if smooth_hairs {
                    HAIR_HALF_WIDTH / (samples.max(1) as f32).sqrt()
                } else {
                    0.0
                };
                [w as f32, h as f32, half, 0.0]
            },
        };
        gpu.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
    }

    /// Records drawing into `target` (cleared to `background`, linear RGB) with `samples`
    /// samples a pixel (one of the pipelines' counts) in `look`, resolved into `resolve`
    /// where that is more than one; `smooth_hairs` as the last [`Buffers::set_view`] said.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &self,
        gpu: &Gpu,
        pipelines: &Pipelines,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        samples: u32,
        look: Look,
        size: (u32, u32),
        background: [f32; 3],
        smooth_hairs: bool,
    ) -> Result<(), Error> {
        // A group's pipeline in a pass: a shape's own (the base shader's grey where none
        // was compiled for it), else the base shader's.
        let set = |group: Group, pass: Pass| -> Result<&PipelineSet, Error> {
            let f = fragment(look, group);
            let shape = match group {
                Group::Shape(k) | Group::HairShape(k) if look == Look::Materials => {
                    pipelines.shapes.get(k as usize)
                }
                _ => None,
            };
            shape
                .map(|(_, sets)| sets)
                .into_iter()
                .chain([&pipelines.sets])
                .flatten()
                .find(|s| s.samples == samples && s.fragment == f && s.pass == pass)
                .ok_or_else(|| {
                    Error::Device(format!(
                        "no pipelines for {samples} samples a pixel in {look:?}"
                    ))
                })
        };
        // Every draw, before the pass begins: all that is opaque (surfaces and the hairs'
        // full-width parts), then the hairs' thin parts blended over it, then edges
        // (`Group::Wire` sorts last) over everything.
        let mut draws: Vec<(&Draw, &PipelineSet)> = Vec::new();
        for round in 0..2 {
            for d in &self.vertices {
                if let Some(&pass) = Pass::of(d.group, smooth_hairs).get(round) {
                    draws.push((d, set(d.group, pass)?));
                }
            }
        }
        draws.sort_by_key(|(d, _)| d.group == Group::Wire);
        let depth = gpu.attachment("sprig-view depth", size, samples, DEPTH_FORMAT);
        let depth_view = depth.create_view(&Default::default());
        let [r, g, b] = background.map(|c| c as f64);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sprig-view pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bindings, &[]);
        for (d, set) in draws {
            pass.set_pipeline(&set.pipeline);
            pass.set_vertex_buffer(0, d.vertices.slice(..));
            match &d.indices {
                Some(i) => {
                    pass.set_index_buffer(i.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..d.count, 0, 0..1);
                }
                None => pass.draw(0..d.count, 0..1),
            }
        }
        Ok(())
    }
}

/// The texture layers as one array texture (a white texel where there are none).
fn upload_layers(gpu: &Gpu, programs: &Programs) -> Result<wgpu::TextureView, Error> {
    let white = vec![vec![255u8; 4]];
    let (side, layers) = if programs.layers.is_empty() {
        (1, &white)
    } else {
        (programs.layer_side, &programs.layers)
    };
    let limits = gpu.device.limits();
    if layers.len() as u32 > limits.max_texture_array_layers
        || side > limits.max_texture_dimension_2d
    {
        return Err(Error::TooLarge(format!(
            "{} texture layers of {side}² texels; this GPU holds {} of at most {}²",
            layers.len(),
            limits.max_texture_array_layers,
            limits.max_texture_dimension_2d
        )));
    }
    // Each layer's whole mip chain, layer after layer (wgpu's layer-major order).
    let levels = mip_levels(side);
    let mut texels: Vec<u8> = Vec::new();
    for layer in layers.iter() {
        let mut level = layer.clone();
        for k in 0..levels {
            texels.extend_from_slice(&level);
            if k + 1 < levels {
                level = half(&level, (side >> k).max(1));
            }
        }
    }
    let texture = gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("sprig-view texture layers"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: layers.len() as u32,
            },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
            texture_binding_view_dimension: Some(wgpu::TextureViewDimension::D2Array),
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &texels,
    );
    Ok(texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    }))
}

/// Mip levels of a `side`² texture: down to one texel.
fn mip_levels(side: u32) -> u32 {
    32 - side.max(1).leading_zeros()
}

/// The next mip level of a `side`² RGBA level (sRGB colour, linear alpha): each texel
/// the mean of (up to) four, averaged as light is (in linear colour), so that a fine
/// pattern far away looks as bright as its mean, as the path tracer's samples of it do.
fn half(level: &[u8], side: u32) -> Vec<u8> {
    let to_linear: Vec<f32> = (0..=255u8)
        .map(|b| sprig_material::color::srgb_to_linear(b as f32 / 255.0))
        .collect();
    let to_byte = |x: f32| (sprig_material::color::linear_to_srgb(x) * 255.0).round() as u8;
    let (side, next) = (side as usize, (side as usize / 2).max(1));
    let mut out = Vec::with_capacity(next * next * 4);
    for y in 0..next {
        for x in 0..next {
            let mut sum = [0f32; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                // A side of 1 repeats its texel.
                let (sx, sy) = ((2 * x + dx).min(side - 1), (2 * y + dy).min(side - 1));
                let t = &level[(sy * side + sx) * 4..][..4];
                for c in 0..3 {
                    sum[c] += to_linear[t[c] as usize];
                }
                sum[3] += t[3] as f32 / 255.0;
            }
            out.extend([0, 1, 2].map(|c| to_byte(sum[c] / 4.0)));
            out.push((sum[3] / 4.0 * 255.0).round() as u8);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_levels_average_light_down_to_one_texel() {
        assert_eq!(mip_levels(1), 1);
        assert_eq!(mip_levels(256), 9);
        assert_eq!(mip_levels(300), 9);
        // A black and white checkerboard: its mean is half the light, sRGB 188.
        let side = 4u32;
        let mut level: Vec<u8> = Vec::new();
        for y in 0..side {
            for x in 0..side {
                let v = if (x + y) % 2 == 0 { 255 } else { 0 };
                level.extend([v, v, v, 128]);
            }
        }
        let next = half(&level, side);
        assert_eq!(next.len(), 2 * 2 * 4);
        assert!(
            next.chunks(4).all(|t| t == [188, 188, 188, 128]),
            "{next:?}"
        );
        let last = half(&half(&next, 2), 1);
        assert_eq!(last, vec![188, 188, 188, 128]);
    }
}
