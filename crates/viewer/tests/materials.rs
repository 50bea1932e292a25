//! Shade trees compiled to GPU shaders (`sprig_viewer::shade_tree`): every bundled
//! example's trees compile to WGSL that naga validates (no GPU needed); on a GPU (Mesa's
//! lavapipe in CI) the fragment shader's outlines and parallel veins equal the path
//! tracer's (`sprig-pattern`), a leaf lit from behind shows its translucency, veins show
//! as stripes and hairs are drawn. Without a GPU adapter the GPU tests say so and pass.

use sprig_material::Renderer;
use sprig_model::Model;
use sprig_scene::Scene;
use sprig_viewer::Look;
use sprig_viewer::gpu::{Gpu, shader_source};
use sprig_viewer::shade_tree::Programs;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn scene(path: &Path) -> Scene {
    let model = Model::open(path, None).unwrap_or_else(|e| panic!("{}", e.render()));
    model
        .scene_for(model.derive_options(), Renderer::OpenGl)
        .unwrap_or_else(|e| panic!("{}", e.render()))
        .scene
}

fn gpu() -> Option<Gpu> {
    match Gpu::new() {
        Ok(gpu) => Some(gpu),
        Err(sprig_viewer::Error::NoAdapter(e)) => {
            eprintln!("skipped: no GPU adapter (install mesa-vulkan-drivers): {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

fn validate(name: &str, shade_tree: &str) {
    let source = shader_source(shade_tree);
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
}

#[test]
fn the_shader_is_valid_wgsl() {
    validate(
        "the base shader",
        &sprig_viewer::shade_tree::fallback_wgsl(),
    );
}

#[test]
fn every_examples_shade_trees_compile_to_programs_that_check() {
    assert_eq!(Programs::compile(&Scene::default()).check(), Ok(()));
    let mut compiled = 0;
    for name in [
        "backlit-leaf",
        "daylily",
        "hyacinth",
        "leaf-textures",
        "lupine-leaves",
        "trillium",
        "hair-tuft",
        "oriental-poppy",
        "poplar",
    ] {
        let scene = scene(&examples().join(name));
        let programs = Programs::compile(&scene);
        let roots = scene.materials.materials().len();
        assert!(roots > 0, "{name} has materials");
        for root in scene.materials.materials() {
            assert!(
                programs.program(Some(root.0.0)).is_some_and(|p| p.1 > 0),
                "{name}: material {} has a program",
                root.0.0
            );
        }
        assert_eq!(programs.check(), Ok(()), "{name}");
        // Every program has a shape, each shape's shader validates.
        assert_eq!(programs.shape_of.len(), programs.programs.len(), "{name}");
        for (k, shape) in programs.shapes.iter().enumerate() {
            validate(&format!("{name}, shape {k}"), &shape.wgsl);
        }
        assert!(!programs.sliders.is_empty(), "{name}: sliders");
        eprintln!(
            "{name}: {roots} materials, {} shapes, {} instructions, {} parameters, {} packed values, {} layers, {} sliders; warnings: {:?}",
            programs.shapes.len(),
            programs.ops.len(),
            programs.params.len(),
            programs.packed.len(),
            programs.layers.len(),
            programs.sliders.len(),
            programs.warnings
        );
        compiled += 1;
    }
    assert_eq!(compiled, 9);
}

#[test]
fn the_daylilys_veins_and_outlines_are_packed_and_the_textures_layered() {
    use sprig_viewer::shade_tree::Op;
    let scene = scene(&examples().join("daylily"));
    let p = Programs::compile(&scene);
    let has = |f: &dyn Fn(&Op) -> bool| p.ops.iter().any(f);
    assert!(
        has(&|o| matches!(
            o,
            Op::Veins {
                width_function: Some(_),
                ..
            }
        )),
        "parallel veins with their width function"
    );
    assert!(
        has(&|o| matches!(
            o,
            Op::Outline {
                width_function: Some(_),
                ..
            }
        )),
        "outlines with their width function"
    );
    assert!(has(&|o| matches!(o, Op::Leaf)), "the leaf BDF");
    assert!(!p.packed.is_empty());
    let leaf = scene_with_texture();
    let t = Programs::compile(&leaf);
    assert!(!t.layers.is_empty(), "leaf-textures' images are layers");
    let side = t.layer_side as usize;
    assert!(t.layers.iter().all(|l| l.len() == side * side * 4));
}

fn scene_with_texture() -> Scene {
    scene(&examples().join("leaf-textures"))
}

/// Evaluates `outline_weight` and `pv_weight` of `materials.wgsl` (the pattern packed
/// first in V) on the GPU at points (u, v, blade width, footprint) and returns the
/// weights: the outline across u, the veins, and the outline measured perpendicular to
/// an edge that widens by 4 (v − ½).
fn gpu_weights(gpu: &Gpu, packed: &[f32], points: &[[f32; 4]]) -> Vec<[f32; 4]> {
    use wgpu::util::DeviceExt;
    let source = format!(
        "{}\n{}",
        shader_source(&sprig_viewer::shade_tree::fallback_wgsl()),
        "@group(1) @binding(0) var<storage, read> points: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read_write> out: array<vec4<f32>>;
@compute @workgroup_size(64)
fn check(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&points) { return; }
    let q = points[i];
    let lean = outline_lean((q.y - 0.5) * 4.0);
    out[i] = vec4<f32>(outline_weight(q.x, q.z, 0.05, 0.3, q.w), pv_weight(0u, q.x, q.y, q.z, q.w),
        outline_weight(q.x, q.z, 0.05 * lean, 0.3, q.w), 0.0);
}"
    );
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: None,
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: None,
        layout: None,
        module: &module,
        entry_point: Some("check"),
        compilation_options: Default::default(),
        cache: None,
    });
    let storage = |contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents,
            usage,
        })
    };
    let v = storage(bytemuck::cast_slice(packed), wgpu::BufferUsages::STORAGE);
    let input = storage(bytemuck::cast_slice(points), wgpu::BufferUsages::STORAGE);
    let size = (points.len() * 16) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = |i: u32, entries: &[wgpu::BindGroupEntry]| {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(i),
            entries,
        })
    };
    let g0 = group(
        0,
        &[wgpu::BindGroupEntry {
            binding: 4,
            resource: v.as_entire_binding(),
        }],
    );
    let g1 = group(
        1,
        &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    );
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.dispatch_workgroups((points.len() as u32).div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
    gpu.queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("mapped"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the GPU finished");
    let data = slice.get_mapped_range().expect("the readback mapped");
    bytemuck::cast_slice::<u8, [f32; 4]>(&data).to_vec()
}

#[test]
fn the_gpus_outlines_and_parallel_veins_are_the_path_tracers() {
    let Some(gpu) = gpu() else { return };
    use sprig_pattern::{Outline, ParallelVeins, VeinParams};
    let patterns = [
        // Fig. 6.10's daylily: wavy, narrowing veins.
        VeinParams {
            seed: 3,
            ..VeinParams::fig_6_10(24, 0.01)
        },
        // Branching and fading (the hyacinth's kind), straight.
        VeinParams {
            veins: 5,
            width: 0.02,
            width_decay: 1.3,
            control_points: 8,
            branchings: 3,
            fade: 0.5,
            jitter: 0.0,
            seed: 9,
        },
        // Branching and wavy.
        VeinParams {
            veins: 7,
            width: 0.015,
            width_decay: 1.0,
            control_points: 12,
            branchings: 2,
            fade: 0.0,
            jitter: 0.6,
            seed: 11,
        },
    ];
    let outline = Outline {
        width: 0.05,
        softness: 0.3,
    };
    for p in patterns {
        let pv = ParallelVeins::new(&p).expect("valid parameters");
        let packed = pv.packed(1 << 20).expect("a small pattern packs");
        let mut points = Vec::new();
        // Point samples, and footprints from a tenth of a vein to many veins.
        for fp in [0.0, 0.0005, 0.004, 0.03] {
            for j in 0..=60 {
                for i in 0..=400 {
                    let blade = 0.4 + 0.3 * (j % 3) as f32;
                    points.push([i as f32 / 400.0, j as f32 / 60.0, blade, fp]);
                }
            }
        }
        let got = gpu_weights(&gpu, &packed, &points);
        let (mut worst_o, mut worst_v, mut on_vein) = (0f32, 0f32, 0);
        for (q, g) in points.iter().zip(&got) {
            let o = outline.weight(q[0], q[2], None, q[3]);
            let v = pv.weight(q[0], q[1], q[2], q[3]);
            // Measured perpendicular to the edge, the blade widening by 4 (v − ½).
            let lean = outline.weight(q[0], q[2], Some((q[1] - 0.5) * 4.0), q[3]);
            worst_o = worst_o.max((o - g[0]).abs()).max((lean - g[2]).abs());
            worst_v = worst_v.max((v - g[1]).abs());
            on_vein += usize::from(v > 0.5);
        }
        eprintln!(
            "{p:?}: outline within {worst_o:e}, veins within {worst_v:e}, {on_vein} points on veins"
        );
        assert!(on_vein > 400, "the grid crosses veins");
        assert!(worst_o < 1e-3, "outline differs by {worst_o}");
        assert!(worst_v < 1e-3, "veins differ by {worst_v}");
    }
}

fn shot(gpu: &Gpu, scene: &Scene, look: Look) -> image::RgbImage {
    sprig_viewer::screenshot(
        gpu,
        scene,
        &sprig_viewer::Options {
            width: 200,
            height: 200,
            supersample: 2,
            ..Default::default()
        },
        look,
    )
    .expect("a screenshot")
}

/// Mean of the pixels that are not the background.
fn mean_covered(img: &image::RgbImage, background: [u8; 3]) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0);
    for p in img.pixels() {
        if p.0.iter().zip(background).any(|(&a, b)| a.abs_diff(b) > 2) {
            sum += p.0.iter().map(|&c| c as f64).sum::<f64>() / 3.0;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

fn background(scene: &Scene) -> [u8; 3] {
    scene
        .background
        .map(|c| (sprig_material::color::linear_to_srgb(c) * 255.0).round() as u8)
}

/// The backlit leaf with its light where `light` says (a `light:` line's `V:`).
fn backlit_leaf(light: &str) -> Scene {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("viewer-backlit-{}", light.replace(' ', "_")));
    std::fs::create_dir_all(&dir).unwrap();
    let src = examples().join("backlit-leaf");
    for f in ["leaf.l", "leaf.con", "specifications"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let view = std::fs::read_to_string(src.join("leaf.v")).unwrap();
    std::fs::write(
        dir.join("leaf.v"),
        view.replace("light: V: 1 0.35 0", &format!("light: V: {light}")),
    )
    .unwrap();
    scene(&dir)
}

#[test]
fn a_leaf_lit_from_behind_shows_its_translucency() {
    let Some(gpu) = gpu() else { return };
    // The camera looks along +x: the example's light is behind the blade, its mirror
    // image in front of it.
    let (behind, front) = (backlit_leaf("1 0.35 0"), backlit_leaf("-1 0.35 0"));
    let bg = background(&behind);
    let mean = |scene: &Scene, look| mean_covered(&shot(&gpu, scene, look), bg);
    let ((pb, nb), (pf, nf)) = (mean(&behind, Look::Preview), mean(&front, Look::Preview));
    let ((mb, _), (mf, _)) = (
        mean(&behind, Look::Materials),
        mean(&front, Look::Materials),
    );
    eprintln!(
        "backlit leaf, mean level lit from behind / in front: preview {pb:.1} / {pf:.1} \
         ({nb}, {nf} px), materials {mb:.1} / {mf:.1}"
    );
    assert!(nb > 1000 && nf > 1000, "the leaf is drawn");
    // OpenGL's lighting leaves a leaf lit from behind with its ambient light; the leaf
    // BDF transmits 0.8 of its diffuse colour, more than it reflects (value 0.6), so the
    // leaf is brighter lit from behind (thesis Fig. 5.2c).
    assert!(
        pb < pf,
        "the preview's leaf is darker lit from behind: {pb} vs {pf}"
    );
    assert!(
        mb > mf,
        "the leaf BDF's leaf is brighter lit from behind: {mb} vs {mf}"
    );
    assert!(mb > pb + 5.0, "translucency shows: {mb} vs {pb}");
}

/// A model folder with one leaf of `material` (the backlit leaf's blade and view).
fn leaf_with(material: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "viewer-leaf-{:x}",
        material
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(b as u64))
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let src = examples().join("backlit-leaf");
    std::fs::copy(src.join("leaf.con"), dir.join("leaf.con")).unwrap();
    // Lit from the viewer's side, so that the blade shows its colours.
    let view = std::fs::read_to_string(src.join("leaf.v"))
        .unwrap()
        .replace("light: V: 1 0.35 0", "light: V: -1 0.35 0.2");
    std::fs::copy(examples().join("daylily/space.png"), dir.join("space.png")).unwrap();
    std::fs::write(
        dir.join("leaf.v"),
        format!("{view}\ntexture: F: space.png I: T: 1\n"),
    )
    .unwrap();
    std::fs::write(dir.join("specifications"), "leaf.l\nleaf.v\nleaf.con\n").unwrap();
    std::fs::write(
        dir.join("leaf.l"),
        format!(
            "Lsystem: 1\nderivation length: 1\nAxiom: f(1.5) Blade\nhomomorphism\nmaximum depth: 2\n\
             Blade --> {material}\n\t@Tx(1) @#(1) !(0.05) @Gs f(0.2) @Gc(2) !(1.4) f(1.6) @Gc(3) !(1.7) f(1.6) @Gc(3)\n\t\
             !(1.0) f(1.4) @Gc(3) !(0.02) f(1.1) @Ge(3)\nendlsystem\n"
        ),
    )
    .unwrap();
    dir
}

/// Runs of red pixels (veins) along the image's middle row.
fn red_runs(img: &image::RgbImage) -> usize {
    let y = img.height() / 2;
    let mut runs = 0;
    let mut inside = false;
    for x in 0..img.width() {
        let [r, g, _] = img.get_pixel(x, y).0;
        let red = r > g;
        runs += usize::from(red && !inside);
        inside = red;
    }
    runs
}

#[test]
fn parallel_veins_show_as_stripes() {
    let Some(gpu) = gpu() else { return };
    let dir = leaf_with(
        "@Mt(\"blend\", \"%m\", 0.9, 0.05, 0.05, 0.05, 0.6, 0.05)\n\t\t@Ms(\"parallel_veins\", veins = 8, vein_width = 0.15, control_points = 4, jitter = 0)",
    );
    let scene = scene(&dir);
    let materials = shot(&gpu, &scene, Look::Materials);
    materials
        .save(Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-veins.png"))
        .unwrap();
    let runs = red_runs(&materials);
    eprintln!("veins across the blade: {runs}");
    assert!(
        (6..=10).contains(&runs),
        "{runs} veins across the blade (8 start at its base)"
    );
}

/// Red pixels of an image (a blend towards red where a weight is 1).
fn red_pixels(img: &image::RgbImage) -> usize {
    img.pixels()
        .filter(|p| p.0[0] > p.0[1].saturating_add(40))
        .count()
}

#[test]
fn an_outline_measured_perpendicular_to_the_edge_widens_where_the_blade_does() {
    let Some(gpu) = gpu() else { return };
    let red = |perpendicular: u32| {
        let dir = leaf_with(&format!(
            "@Mt(\"blend\", \"%m\", 0.9, 0.05, 0.05, 0.05, 0.6, 0.05)\n\t\t             @Ms(\"outline\", width = 0.25, width_function = \"steep.func\",              perpendicular = {perpendicular})"
        ));
        // The blade's width (as the outline reads it) grows by 8 along its length of
        // about 6: each edge leans by 0.67, the rim 1.2 times wider.
        std::fs::write(
            dir.join("steep.func"),
            "fver 1 1\nname: steep\nsamples: 20\nflip: off\npoints: 4\n0 0.5\n0.25 2.5\n0.75 6.5\n1 8.5\n",
        )
        .unwrap();
        let img = shot(&gpu, &scene(&dir), Look::Materials);
        img.save(dir.join(format!("outline-{perpendicular}.png")))
            .unwrap();
        red_pixels(&img)
    };
    let (across, perpendicular) = (red(0), red(1));
    eprintln!("rim pixels: {across} across u, {perpendicular} perpendicular to the edge");
    assert!(across > 200, "the rim shows: {across} pixels");
    assert!(
        perpendicular as f64 > 1.1 * across as f64,
        "{perpendicular} vs {across}"
    );
}

/// The mean difference of green between horizontal neighbours, both on the blade and
/// away from its edges: smooth shading changes little from pixel to pixel, aliasing a lot.
fn green_jitter(img: &image::RgbImage, background: [u8; 3]) -> (f64, usize) {
    let on = |x: u32, y: u32| {
        let p = img.get_pixel(x, y).0;
        p.iter().zip(background).any(|(&a, b)| a.abs_diff(b) > 2)
    };
    let (mut sum, mut n) = (0.0, 0);
    for y in 0..img.height() {
        for x in 2..img.width().saturating_sub(2) {
            if (x - 2..=x + 2).all(|x| on(x, y)) {
                let (a, b) = (img.get_pixel(x, y).0[1], img.get_pixel(x + 1, y).0[1]);
                sum += a.abs_diff(b) as f64;
                n += 1;
            }
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn a_fine_texture_far_away_is_its_mean_not_noise() {
    let Some(gpu) = gpu() else { return };
    let dir = leaf_with("@Mt(\"lambert\", \"%m\") @Ms(\"texture_rgb\", \"fine.png\")");
    // One-texel squares of green and black: 1024 of them across a blade some 80 samples
    // wide.
    image::RgbImage::from_fn(1024, 1024, |x, y| {
        image::Rgb(if (x + y) % 2 == 0 {
            [0, 255, 0]
        } else {
            [0, 0, 0]
        })
    })
    .save(dir.join("fine.png"))
    .unwrap();
    let scene = scene(&dir);
    let img = shot(&gpu, &scene, Look::Materials);
    img.save(dir.join("fine-view.png")).unwrap();
    let (jitter, n) = green_jitter(&img, background(&scene));
    eprintln!("the blade's green changes by {jitter:.2} levels a pixel over {n} pixels");
    assert!(n > 1000, "{n} pixels of the blade");
    assert!(
        jitter < 3.0,
        "the squares alias: {jitter:.2} levels a pixel"
    );
}

#[test]
fn hairs_are_drawn_with_kajiya_kay() {
    let Some(gpu) = gpu() else { return };
    let mut scene = scene(&examples().join("hairy-cylinder"));
    assert!(!scene.hairs.is_empty());
    // Wider than a pixel: drawn opaque, the preview's flat colour stays one colour (thin
    // hairs are blended with what is behind them in either look).
    for h in &mut scene.hairs {
        h.radius *= 8.0;
    }
    let bg = background(&scene);
    let preview = shot(&gpu, &scene, Look::Preview);
    let materials = shot(&gpu, &scene, Look::Materials);
    let (_, n_preview) = mean_covered(&preview, bg);
    let (_, n_materials) = mean_covered(&materials, bg);
    eprintln!("hairy cylinder: {n_preview} px in the preview's look, {n_materials} shaded");
    // Thin hairs' tips, shaded lighter, fade into the white background where the
    // preview's flat dark colour still shows them.
    assert!(n_materials * 2 >= n_preview, "the hairs are drawn");
    // Shaded by their tangents, the hairs are no longer one flat colour.
    let distinct: std::collections::HashSet<[u8; 3]> = materials.pixels().map(|p| p.0).collect();
    let flat: std::collections::HashSet<[u8; 3]> = preview.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() > flat.len(),
        "{} vs {} colours",
        distinct.len(),
        flat.len()
    );
}
