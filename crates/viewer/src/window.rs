//! The live window (winit): the plant drawn as [`crate::screenshot`] draws it, 4× multisampled,
//! starting from cpfg's framing of the view file's camera. Left drag orbits about the
//! camera's target, right or middle drag (or shift + left) pans, the wheel zooms, `R` goes
//! back to the view file's camera, `Q` or Escape closes. cpfg's derivation controls: `N` or
//! → one step more, `P` or ← one fewer, `A` or Home the axiom, `E` or End the last step
//! (the file's derivation length); each derives from the axiom again. Space runs (cpfg's
//! Run): one step more after each is drawn, to the derivation length (from the axiom
//! where the last step is shown); Space again stops. `M` switches the look of shade
//! trees, `W` the wireframe; `[` and `]` select a shader parameter, `+` and `-` scale it.
//! The model's folders are watched
//! (`notify`): on a save the model is loaded, derived and built again on a thread; an
//! error is printed and named in the title while the last good plant stays on screen. The
//! window's size and the camera (once moved) are kept across reloads.
//!
//! `T` refines the current view with sprig's path tracer on a thread ([`crate::refine`]):
//! each finished pass replaces the rasterized plant in the window, the title counts the
//! passes and samples; moving the camera, resizing, a reload, a derivation key or `T`
//! again stop it and the rasterized plant returns. `S` saves the refined image so far as
//! `STEM-trace-K.png` (tone-mapped as `sprig render` writes it) and `STEM-trace-K.exr`
//! (linear, with sample counts) in the current folder.

use crate::Look;
use crate::geometry;
use crate::gpu::{Buffers, Gpu, Pipelines};
use crate::refine::{self, Blit, Shown, ViewCamera};
use crate::shade_tree::Programs;
use glam::{DQuat, DVec3};
use sprig_material::Renderer;
use sprig_preview::Shading;
use sprig_preview::camera::View;
use sprig_render::{Film, Progress};
use sprig_scene::{RenderMode, Scene};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

/// Loads, derives (the steps given, or the file's derivation length) and builds the
/// model's scene again, its materials for the renderer given (`OpenGl` for the window,
/// `Sprig` for the path tracer's refinement): the scene and the steps derived, or a
/// message.
pub type Loader = Arc<dyn Fn(Option<u32>, Renderer) -> Result<(Scene, u32), String> + Send + Sync>;

/// What the window shows and how.
pub struct Options {
    pub size: (u32, u32),
    pub shading: Option<Shading>,
    /// Draw triangles' edges (as `--wireframe`; the view file's `render mode: wireframe`
    /// does too). `W` switches.
    pub wireframe: bool,
    /// How shade trees are drawn at first (`M` switches).
    pub look: Look,
    /// Folders to watch for saved files.
    pub watch: Vec<PathBuf>,
    /// The steps the scene was derived with (`None`: the file's derivation length).
    pub steps: Option<u32>,
    /// Close after this many frames (tests).
    pub exit_after: Option<u64>,
    pub title: String,
    /// Samples per pixel a refinement (`T`) stops at.
    pub trace_spp: u32,
    /// A refinement's lights (checked: `RenderSettings::validate`).
    pub lights: sprig_render::LightSettings,
    /// A refinement's path depth, backend, clamp and texture filtering (checked too).
    pub transport: sprig_render::transport_args::TransportArgs,
    /// What a refinement's radiance is multiplied by before it is shown and saved as PNG.
    pub exposure: f32,
    /// Where `S` saves the refined image, and the start of its file names.
    pub save_folder: PathBuf,
    pub save_stem: String,
}

enum UserEvent {
    /// A watched file changed.
    Changed,
    /// A reload finished: the scene, the steps derived and its shade trees compiled
    /// (venation patterns grown), all on the reload's thread; or why it failed.
    Reloaded(Result<(Box<Scene>, u32, Box<Programs>), String>, Duration),
    /// A pass of refinement `generation` finished: its film and the film tone-mapped.
    Pass {
        generation: u64,
        progress: Progress,
        image: image::RgbImage,
        film: Box<Film>,
    },
    /// Refinement `generation` ended: the path tracer's warnings, or why it failed.
    Traced {
        generation: u64,
        result: Result<Vec<String>, String>,
    },
}

/// Opens the window on `scene` (derived `steps` steps) and runs until it is closed.
pub fn run(scene: Scene, steps: u32, load: Loader, options: Options) -> Result<(), String> {
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| {
            format!(
                "error: cannot open a window: {e} (without a display, draw a frame with \
                 --screenshot FILE.png)"
            )
        })?;
    let proxy = event_loop.create_proxy();
    let written = Arc::new(Mutex::new(Vec::new()));
    let _watcher = watch(&options.watch, proxy.clone(), written.clone())?;
    let mut app = App {
        title: options.title.clone(),
        refining: None,
        generations: 0,
        written,
        steps: options.steps,
        options,
        load,
        proxy,
        scene,
        shown: steps,
        camera: None,
        state: None,
        error: None,
        load_error: None,
        reloading: false,
        again: false,
        saved: None,
        awaiting_frame: false,
        programs: None,
        slider: 0,
        factors: HashMap::new(),
        running: false,
        length: None,
        wireframe: None,
    };
    if app.options.steps.is_none() {
        app.length = Some(app.shown);
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("error: the window's event loop: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Watches the folders; every change wakes the event loop, but for changes only to the
/// files the viewer wrote itself (`written`: saved refinements, by file name).
fn watch(
    folders: &[PathBuf],
    proxy: EventLoopProxy<UserEvent>,
    written: Arc<Mutex<Vec<PathBuf>>>,
) -> Result<Option<notify::RecommendedWatcher>, String> {
    use notify::Watcher;
    if folders.is_empty() {
        return Ok(None);
    }
    let mut watcher = notify::recommended_watcher(move |e: notify::Result<notify::Event>| {
        if let Ok(e) = e
            && (e.kind.is_modify() || e.kind.is_create() || e.kind.is_remove())
            && !ours(&e.paths, &written)
        {
            // Fails only once the event loop is gone, when nothing needs to know.
            let _ = proxy.send_event(UserEvent::Changed);
        }
    })
    .map_err(|e| format!("error: cannot watch the model's files: {e}"))?;
    for f in folders {
        watcher
            .watch(f, notify::RecursiveMode::NonRecursive)
            .map_err(|e| format!("error: cannot watch `{}`: {e}", f.display()))?;
    }
    Ok(Some(watcher))
}

/// Whether every one of `paths` is a file the viewer wrote (a poisoned list: none is).
fn ours(paths: &[PathBuf], written: &Mutex<Vec<PathBuf>>) -> bool {
    let Ok(written) = written.lock() else {
        return false;
    };
    !paths.is_empty()
        && paths.iter().all(|p| {
            written
                .iter()
                .any(|w| w.file_name().is_some() && w.file_name() == p.file_name())
        })
}

/// A refinement of the view by the path tracer, running or done.
struct Refining {
    /// Which refinement (the events of stopped ones are dropped).
    generation: u64,
    cancel: Arc<AtomicBool>,
    /// The last pass: on the GPU, and its film (what `S` saves).
    shown: Option<Shown>,
    film: Option<Box<Film>>,
    passes: u32,
    progress: Option<Progress>,
    target: u32,
    /// Whether the path tracer has finished (all samples, or failed).
    done: bool,
}

struct App {
    options: Options,
    load: Loader,
    proxy: EventLoopProxy<UserEvent>,
    scene: Scene,
    /// Steps to derive (the command line's, then the derivation keys'; `None`: the file's
    /// derivation length).
    steps: Option<u32>,
    /// Steps of the scene shown.
    shown: u32,
    /// `None` until the user moves the camera: the scene's camera, then.
    camera: Option<ViewCamera>,
    /// The title without the refinement's count.
    title: String,
    refining: Option<Refining>,
    /// Refinements started.
    generations: u64,
    /// Files the viewer wrote, which the watcher ignores.
    written: Arc<Mutex<Vec<PathBuf>>>,
    state: Option<State>,
    /// An error that closed the window.
    error: Option<String>,
    /// The model's error since the last reload failed, drawn over the last good plant.
    load_error: Option<String>,
    reloading: bool,
    /// A file changed while the model was being loaded.
    again: bool,
    /// When the last save was seen, and whether its plant has yet to be drawn.
    saved: Option<Instant>,
    awaiting_frame: bool,
    /// The scene's shade trees compiled (`None`: not yet, for a new scene).
    programs: Option<Programs>,
    /// The slider `[` and `]` select, and each slider's factor by name (kept across
    /// reloads).
    slider: usize,
    factors: HashMap<String, f32>,
    /// cpfg's Run: one step more after each derivation, to the derivation length.
    running: bool,
    /// The file's derivation length, once a derivation to it was made.
    length: Option<u32>,
    /// Wireframe as `W` set it (`None`: as the options and the view file say).
    wireframe: Option<bool>,
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    pipelines: Pipelines,
    blit: Blit,
    /// [`App::load_error`] as an image of the window's size, once drawn.
    overlay: Option<((u32, u32), Shown)>,
    /// The buffers and whether they were built for the current view.
    buffers: Option<Buffers>,
    /// A new scene waits to be built (the old one is drawn until it is).
    new_scene: bool,
    /// The scene waits to be built again, drawn otherwise (wireframe switched).
    redo: bool,
    current: bool,
    msaa: Option<wgpu::Texture>,
    drag: Option<(MouseButton, PhysicalPosition<f64>)>,
    cursor: PhysicalPosition<f64>,
    modifiers: ModifiersState,
    frames: u64,
    /// When the first frame was presented.
    first_done: Instant,
    last_report: Instant,
    frames_since: u64,
}

impl State {
    /// The window's next frame to draw into, or None (a redraw requested) where the
    /// surface has none now; a lost or outdated surface is configured again.
    fn frame(&self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => Some(f),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                self.window.request_redraw();
                None
            }
            _ => {
                self.window.request_redraw();
                None
            }
        }
    }
}

/// Samples a pixel when the camera is still; while it is dragged, one (software GPUs take
/// about as long for 4× multisampling as for four times the pixels).
const SAMPLES: u32 = 4;

/// How much `+` and `-` scale a shader parameter.
const SLIDER_STEP: f32 = 1.1;

impl App {
    /// Wireframe on where the plant is drawn filled, and off where it is drawn as edges.
    fn toggle_wireframe(&mut self) {
        let now = self
            .wireframe
            .unwrap_or(self.options.wireframe || self.scene.render_mode == RenderMode::Wireframe);
        self.wireframe = Some(!now);
        eprintln!("sprig-view: wireframe {}", if now { "off" } else { "on" });
        self.stop_trace();
        if let Some(s) = &mut self.state {
            s.redo = true;
            s.window.request_redraw();
        }
    }

    fn navigation(&self) -> ViewCamera {
        self.camera.unwrap_or(ViewCamera::of(&self.scene))
    }

    fn view(&self, size: PhysicalSize<u32>) -> View {
        self.navigation().view(&self.scene, size.width, size.height)
    }

    /// Starts refining the current view (the window's camera and size) on a thread: the
    /// model built again for the path tracer at the steps shown, rendered pass by pass.
    fn start_trace(&mut self) {
        self.stop_trace();
        let Some(state) = &self.state else {
            return;
        };
        let (w, h) = (state.config.width, state.config.height);
        self.generations += 1;
        let generation = self.generations;
        let cancel = Arc::new(AtomicBool::new(false));
        let spp = self.options.trace_spp;
        self.refining = Some(Refining {
            generation,
            cancel: cancel.clone(),
            shown: None,
            film: None,
            passes: 0,
            progress: None,
            target: spp,
            done: false,
        });
        state
            .window
            .set_title(&format!("{} — tracing {w}x{h}…", self.title));
        eprintln!("sprig-view: tracing the view at {w}x{h}, {spp} samples per pixel");
        let (load, proxy, steps, camera, lights) = (
            self.load.clone(),
            self.proxy.clone(),
            self.shown,
            self.navigation(),
            self.options.lights.clone(),
        );
        let exposure = self.options.exposure;
        let transport = self.options.transport.clone();
        std::thread::spawn(move || {
            let result = (|| {
                let (scene, _) = load(Some(steps), Renderer::Sprig)?;
                if cancel.load(Ordering::Relaxed) {
                    return Ok(Vec::new());
                }
                let settings = refine::settings(w, h, spp, &lights, &transport);
                let mut on_pass = |progress: &Progress, film: &Film| {
                    // Fails only once the event loop is gone, when nothing needs the pass.
                    let _ = proxy.send_event(UserEvent::Pass {
                        generation,
                        progress: *progress,
                        image: film.to_rgb8(exposure),
                        film: Box::new(film.clone()),
                    });
                };
                refine::trace(&scene, &camera, &settings, &cancel, &mut on_pass)
                    .map(|(_, warnings)| warnings)
            })();
            let _ = proxy.send_event(UserEvent::Traced { generation, result });
        });
    }

    /// Stops the refinement (if any) and goes back to the rasterized plant.
    fn stop_trace(&mut self) {
        if let Some(r) = self.refining.take() {
            r.cancel.store(true, Ordering::Relaxed);
            if r.done {
                eprintln!("sprig-view: back to the rasterized view");
            } else {
                eprintln!(
                    "sprig-view: back to the rasterized view (refinement stopped after {} \
                     passes)",
                    r.passes
                );
            }
            if let Some(s) = &self.state {
                s.window.set_title(&self.title);
                s.window.request_redraw();
            }
        }
    }

    /// A finished pass: shown in the window, counted in the title.
    fn show_pass(
        &mut self,
        generation: u64,
        progress: Progress,
        image: image::RgbImage,
        film: Box<Film>,
    ) {
        let (Some(r), Some(s)) = (&mut self.refining, &self.state) else {
            return;
        };
        if r.generation != generation || image.dimensions() != (s.config.width, s.config.height) {
            return;
        }
        r.shown = Some(s.blit.upload(&s.gpu, &image));
        r.film = Some(film);
        r.passes += 1;
        r.progress = Some(progress);
        s.window.set_title(&format!(
            "{} — traced: pass {}, {}/{} samples per pixel ({:.1} s)",
            self.title,
            r.passes,
            progress.samples,
            r.target,
            progress.elapsed.as_secs_f64()
        ));
        s.window.request_redraw();
    }

    /// The end of refinement `generation`: its warnings printed, or its error (and the
    /// rasterized plant back).
    fn traced(&mut self, generation: u64, result: Result<Vec<String>, String>) {
        let Some(r) = &mut self.refining else {
            return;
        };
        if r.generation != generation {
            return;
        }
        r.done = true;
        match result {
            Ok(warnings) => {
                for w in warnings {
                    eprintln!("warning: {w}");
                }
                if let Some(p) = r.progress {
                    eprintln!(
                        "sprig-view: traced {} samples per pixel in {} passes, {:.1} s",
                        p.samples,
                        r.passes,
                        p.elapsed.as_secs_f64()
                    );
                }
            }
            Err(e) => {
                eprintln!("error: the path tracer: {e}");
                self.stop_trace();
            }
        }
    }

    /// Saves the refined image so far (`S`), printing the paths or why it could not.
    fn save_trace(&mut self) {
        let Some(film) = self.refining.as_ref().and_then(|r| r.film.as_ref()) else {
            eprintln!("sprig-view: nothing to save: press T to trace the view first");
            return;
        };
        let (png, exr) = refine::save_paths(&self.options.save_folder, &self.options.save_stem);
        if let Ok(mut w) = self.written.lock() {
            w.extend([png.clone(), exr.clone()]);
        }
        match refine::save(film, self.options.exposure, &png, &exr) {
            Ok(()) => {
                let (lo, _) = film.sample_range();
                eprintln!(
                    "sprig-view: saved {} and {} ({lo} samples per pixel)",
                    png.display(),
                    exr.display()
                );
            }
            Err(e) => eprintln!("error: {e}"),
        }
    }

    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<State, String> {
        let attributes = Window::default_attributes()
            .with_title(self.options.title.clone())
            .with_inner_size(PhysicalSize::new(self.options.size.0, self.options.size.1));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| format!("error: cannot open a window: {e}"))?,
        );
        // The first instance with an adapter that can draw into the window.
        let mut found = None;
        let mut why = String::from("no GPU backend");
        for instance in Gpu::instances() {
            let surface = match instance.create_surface(window.clone()) {
                Ok(s) => s,
                Err(e) => {
                    why = format!("cannot draw into the window: {e}");
                    continue;
                }
            };
            match Gpu::with_instance(instance, Some(&surface)) {
                Ok(gpu) => {
                    found = Some((gpu, surface));
                    break;
                }
                Err(e) => why = e.to_string(),
            }
        }
        let (gpu, surface) = found.ok_or_else(|| format!("error: {why}"))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // An sRGB format, so that the linear colours are encoded as the preview encodes them.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.remove_srgb_suffix() != *f)
            .or_else(|| caps.formats.first().copied())
            .ok_or("error: the window's surface offers no format")?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        // GPU errors are printed (wgpu's default handler panics).
        gpu.device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            eprintln!("sprig-view: GPU error: {e}");
        }));
        let pipelines = Pipelines::new(
            &gpu,
            format,
            &[1, SAMPLES],
            &[Look::Preview, Look::Materials],
        );
        let blit = Blit::new(&gpu, format);
        eprintln!("sprig-view: drawing on {}", gpu.name());
        Ok(State {
            window,
            surface,
            config,
            gpu,
            pipelines,
            blit,
            overlay: None,
            buffers: None,
            new_scene: false,
            redo: false,
            current: false,
            msaa: None,
            drag: None,
            cursor: PhysicalPosition::new(0.0, 0.0),
            modifiers: ModifiersState::empty(),
            frames: 0,
            first_done: Instant::now(),
            last_report: Instant::now(),
            frames_since: 0,
        })
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        if self.draw_refined() {
            return;
        }
        let Some(state) = &self.state else {
            return;
        };
        let size = PhysicalSize::new(state.config.width, state.config.height);
        let view = self.view(size);
        let dragging = state.drag.is_some();
        // Built again for a new scene, and for a moved camera where the triangles depend
        // on the view, once the drag ends (meanwhile the last ones are drawn).
        let rebuild = self.state.as_ref().is_some_and(|s| {
            s.buffers.is_none()
                || s.new_scene
                || s.redo
                || (!s.current && !dragging && s.buffers.as_ref().is_some_and(|b| b.view_dependent))
        });
        let Some(state) = &mut self.state else {
            return;
        };
        if rebuild {
            if state.new_scene || self.programs.is_none() {
                // A reload's, compiled on its thread; the first scene's, here.
                let programs = self
                    .programs
                    .take()
                    .unwrap_or_else(|| Programs::compile(&self.scene));
                for w in &programs.warnings {
                    eprintln!("warning: {w}");
                }
                state.pipelines.set_shapes(
                    &state.gpu,
                    &programs.shapes,
                    !self.scene.hairs.is_empty(),
                );
                self.programs = Some(programs);
            }
            let programs = self.programs.get_or_insert_with(Programs::default);
            let drawing = geometry::Drawing {
                shading: self.options.shading,
                wireframe: self.wireframe.unwrap_or(
                    self.options.wireframe || self.scene.render_mode == RenderMode::Wireframe,
                ),
            };
            state.redo = false;
            let g = geometry::build(&self.scene, &view, 1, drawing, programs);
            match Buffers::new(&state.gpu, &state.pipelines, &g, &self.scene, programs) {
                Ok(b) => {
                    state.buffers = Some(b);
                    state.current = true;
                    state.new_scene = false;
                }
                // The last good plant stays where there is one.
                Err(e) if state.buffers.is_some() => {
                    eprintln!("error: {e}");
                    state.new_scene = false;
                }
                Err(e) => {
                    self.error = Some(format!("error: {e}"));
                    event_loop.exit();
                    return;
                }
            }
        }
        if state.buffers.as_ref().is_some_and(|b| !b.view_dependent) {
            state.current = true;
        }
        let Some(buffers) = &state.buffers else {
            return;
        };
        if rebuild && let Some(p) = &self.programs {
            buffers.set_params(&state.gpu, &p.with_factors(&self.factors));
        }
        // While the camera moves: one sample a pixel, hairs as wide as they are (one pass
        // over them); when it stops, multisampled with thin hairs smoothed.
        let smooth = !dragging;
        let samples = if dragging { 1 } else { SAMPLES };
        buffers.set_view(&state.gpu, &view, samples, smooth);
        let Some(frame) = state.frame() else {
            return;
        };
        let target = frame.texture.create_view(&Default::default());
        let mut encoder = state.gpu.device.create_command_encoder(&Default::default());
        let size = (state.config.width, state.config.height);
        let background = self.scene.background;
        let drawn = if samples == 1 {
            buffers.draw(
                &state.gpu,
                &state.pipelines,
                &mut encoder,
                &target,
                None,
                1,
                self.options.look,
                size,
                background,
                smooth,
            )
        } else {
            let msaa = state.msaa.get_or_insert_with(|| {
                let format = state.config.format;
                state
                    .gpu
                    .attachment("sprig-view multisampled frame", size, samples, format)
            });
            let msaa_view = msaa.create_view(&Default::default());
            buffers.draw(
                &state.gpu,
                &state.pipelines,
                &mut encoder,
                &msaa_view,
                Some(&target),
                samples,
                self.options.look,
                size,
                background,
                smooth,
            )
        };
        if let Err(e) = drawn {
            self.error = Some(format!("error: {e}"));
            event_loop.exit();
            return;
        }
        if let Some(message) = &self.load_error {
            if state.overlay.as_ref().is_none_or(|(at, _)| *at != size) {
                let image = crate::overlay::error_image(message, size.0, size.1);
                state.overlay = Some((size, state.blit.upload_overlay(&state.gpu, &image)));
            }
            if let Some((_, shown)) = &state.overlay {
                state.blit.draw_over(&mut encoder, &target, shown);
            }
        }
        state.gpu.queue.submit([encoder.finish()]);
        state.window.pre_present_notify();
        state.gpu.queue.present(frame);
        state.frames += 1;
        if std::mem::take(&mut self.awaiting_frame)
            && let Some(t) = self.saved.take()
        {
            eprintln!(
                "sprig-view: drawn {:.2} s after the save",
                t.elapsed().as_secs_f64()
            );
        }
        state.frames_since += 1;
        let elapsed = state.last_report.elapsed();
        if dragging && elapsed > Duration::from_secs(2) {
            eprintln!(
                "sprig-view: {:.1} ms a frame",
                elapsed.as_secs_f64() * 1e3 / state.frames_since as f64
            );
            state.last_report = Instant::now();
            state.frames_since = 0;
        }
        if state.frames == 1 {
            state.first_done = Instant::now();
        }
        if self.options.exit_after.is_some_and(|n| state.frames >= n) {
            if state.frames > 1 {
                eprintln!(
                    "sprig-view: {} frames, {:.1} ms a frame after the first",
                    state.frames,
                    state.first_done.elapsed().as_secs_f64() * 1e3 / (state.frames - 1) as f64
                );
            }
            event_loop.exit();
        } else if self.options.exit_after.is_some() || (!state.current && !dragging) {
            state.window.request_redraw();
        }
    }

    /// Draws the refinement's last pass where there is one of the window's size; whether
    /// it did.
    fn draw_refined(&mut self) -> bool {
        let (Some(state), Some(r)) = (&mut self.state, &self.refining) else {
            return false;
        };
        let Some(shown) = &r.shown else {
            return false;
        };
        if shown.size != (state.config.width, state.config.height) {
            return false;
        }
        let Some(frame) = state.frame() else {
            return true;
        };
        let target = frame.texture.create_view(&Default::default());
        let mut encoder = state.gpu.device.create_command_encoder(&Default::default());
        state.blit.draw(&mut encoder, &target, shown);
        state.gpu.queue.submit([encoder.finish()]);
        state.window.pre_present_notify();
        state.gpu.queue.present(frame);
        true
    }

    /// Moves the camera by a drag of `(dx, dy)` pixels with `button`.
    fn navigate(&mut self, button: MouseButton, pan: bool, dx: f64, dy: f64) {
        if dx == 0.0 && dy == 0.0 {
            return;
        }
        self.stop_trace();
        let mut n = self.navigation();
        if pan || button != MouseButton::Left {
            n.shift = [n.shift[0] + dx, n.shift[1] + dy];
        } else {
            let c = &mut n.camera;
            let (right, up, _) = c.basis();
            let (right, up) = (
                DVec3::from(right.map(f64::from)),
                DVec3::from(up.map(f64::from)),
            );
            let turn =
                DQuat::from_axis_angle(up, -dx * 0.01) * DQuat::from_axis_angle(right, -dy * 0.01);
            let target = DVec3::from(c.target.map(f64::from));
            let eye = target + turn * (DVec3::from(c.eye.map(f64::from)) - target);
            c.eye = eye.as_vec3().into();
            c.up = (turn * up).as_vec3().into();
        }
        self.camera = Some(n);
        if let Some(s) = &mut self.state {
            s.current = false;
            s.window.request_redraw();
        }
    }

    /// Derives `steps` steps (`None`: the file's derivation length) from the axiom again.
    /// Selects the next (`1`) or previous (`-1`) shader parameter for `-` and `+`.
    fn select_slider(&mut self, by: isize) {
        let Some(p) = &self.programs else { return };
        let n = p.sliders.len();
        if n == 0 {
            eprintln!("sprig-view: the scene's materials have no parameters to slide");
            return;
        }
        self.slider = (self.slider as isize + by).rem_euclid(n as isize) as usize;
        self.report_slider();
    }

    /// Scales the selected shader parameter by `factor`, live.
    fn slide(&mut self, factor: f32) {
        let Some(p) = &self.programs else { return };
        let Some(slider) = p.sliders.get(self.slider) else {
            return self.select_slider(0);
        };
        *self.factors.entry(slider.name.clone()).or_insert(1.0) *= factor;
        let params = p.with_factors(&self.factors);
        self.stop_trace();
        if let Some(s) = &self.state
            && let Some(b) = &s.buffers
        {
            b.set_params(&s.gpu, &params);
            s.window.request_redraw();
        }
        self.report_slider();
    }

    /// Names the selected parameter and its value (the first node's) as `--set` gives it.
    fn report_slider(&self) {
        let Some(p) = &self.programs else { return };
        let Some(slider) = p.sliders.get(self.slider) else {
            return;
        };
        let factor = self.factors.get(&slider.name).copied().unwrap_or(1.0);
        let line = format!(
            "{} ({} of {}, ×{factor:.3}): --set {}={}",
            slider.name,
            self.slider + 1,
            p.sliders.len(),
            slider.name,
            p.value(slider, factor)
        );
        eprintln!("sprig-view: {line}");
        if let Some(s) = &self.state {
            s.window.set_title(&format!("{} — {line}", self.title));
        }
    }

    /// While running: the next step, or the end of the run at the derivation length.
    fn run_on(&mut self) {
        if !self.running {
            return;
        }
        if self.length.is_some_and(|l| self.shown >= l) {
            self.running = false;
            eprintln!("sprig-view: run ended at step {}", self.shown);
        } else {
            self.steps = Some(self.shown.saturating_add(1));
            self.saved = None;
            self.again = self.reloading;
            if !self.reloading {
                self.reload();
            }
        }
    }

    /// Space: cpfg's Run from the step shown (from the axiom where the last step is
    /// shown), or stops a run.
    fn toggle_run(&mut self) {
        self.running = !self.running;
        if !self.running {
            eprintln!("sprig-view: run stopped at step {}", self.shown);
            return;
        }
        self.stop_trace();
        if self.length.is_some_and(|l| self.shown >= l) {
            self.steps = Some(0);
            self.saved = None;
            self.reload();
        } else {
            self.run_on();
        }
    }

    fn derive(&mut self, steps: Option<u32>) {
        self.running = false;
        self.stop_trace();
        self.steps = steps;
        self.saved = None;
        self.reload();
    }

    fn reload(&mut self) {
        if self.reloading {
            self.again = true;
            return;
        }
        self.reloading = true;
        let (load, proxy, steps) = (self.load.clone(), self.proxy.clone(), self.steps);
        std::thread::spawn(move || {
            // Editors write a file in several steps: wait for the last.
            std::thread::sleep(Duration::from_millis(100));
            let t0 = Instant::now();
            // The programs too: growing a venation pattern may take seconds, which the
            // window's thread would spend not drawing.
            let result = load(steps, Renderer::OpenGl).map(|(scene, steps)| {
                let programs = Box::new(Programs::compile(&scene));
                (Box::new(scene), steps, programs)
            });
            let _ = proxy.send_event(UserEvent::Reloaded(result, t0.elapsed()));
        });
    }
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(s) => {
                s.window.request_redraw();
                self.state = Some(s);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn user_event(&mut self, _: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::Changed => {
                if !self.reloading {
                    self.saved = Some(Instant::now());
                }
                self.reload();
            }
            UserEvent::Reloaded(result, took) => {
                self.reloading = false;
                self.title = match result {
                    Ok((scene, steps, programs)) => {
                        self.stop_trace();
                        eprintln!(
                            "sprig-view: reloaded (step {steps}, {} triangles, {:.2} s)",
                            scene.triangle_count(),
                            took.as_secs_f64()
                        );
                        self.scene = *scene;
                        self.programs = Some(*programs);
                        self.shown = steps;
                        if self.steps.is_none() {
                            self.length = Some(steps);
                        }
                        self.run_on();
                        self.load_error = None;
                        self.awaiting_frame = self.saved.is_some();
                        if let Some(s) = &mut self.state {
                            s.new_scene = true;
                        }
                        format!("{} — step {steps}", self.options.title)
                    }
                    Err(e) => {
                        eprintln!("{e}");
                        self.running = false;
                        self.load_error = Some(e);
                        format!(
                            "{} — the model has an error; the last good plant",
                            self.options.title
                        )
                    }
                };
                if let Some(s) = &mut self.state {
                    s.overlay = None;
                }
                if let Some(s) = &self.state
                    && self.refining.is_none()
                {
                    s.window.set_title(&self.title);
                    s.window.request_redraw();
                }
                if std::mem::take(&mut self.again) {
                    self.reload();
                }
            }
            UserEvent::Pass {
                generation,
                progress,
                image,
                film,
            } => self.show_pass(generation, progress, image, film),
            UserEvent::Traced { generation, result } => self.traced(generation, result),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                let same = self.state.as_ref().is_some_and(|s| {
                    (s.config.width, s.config.height) == (size.width.max(1), size.height.max(1))
                });
                if !same {
                    self.stop_trace();
                }
                if let Some(s) = &mut self.state {
                    s.config.width = size.width.max(1);
                    s.config.height = size.height.max(1);
                    s.surface.configure(&s.gpu.device, &s.config);
                    s.msaa = None;
                    s.current = false;
                    s.window.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            WindowEvent::ModifiersChanged(m) => {
                if let Some(s) = &mut self.state {
                    s.modifiers = m.state();
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                if let Some(s) = &mut self.state {
                    match state {
                        ElementState::Pressed => s.drag = Some((button, s.cursor)),
                        ElementState::Released => {
                            s.drag = None;
                            s.window.request_redraw();
                        }
                    }
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let Some(s) = &mut self.state else {
                    return;
                };
                s.cursor = position;
                if let Some((button, from)) = s.drag {
                    let (dx, dy) = (position.x - from.x, position.y - from.y);
                    s.drag = Some((button, position));
                    let pan = s.modifiers.shift_key();
                    self.navigate(button, pan, dx, dy);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.stop_trace();
                let mut n = self.navigation();
                let f = 1.1f64.powf(lines);
                n.zoom *= f;
                n.shift = [n.shift[0] * f, n.shift[1] * f];
                self.camera = Some(n);
                if let Some(s) = &mut self.state {
                    s.current = false;
                    s.window.request_redraw();
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) | Key::Character("q") => event_loop.exit(),
                    Key::Character("n") | Key::Named(NamedKey::ArrowRight) => {
                        self.derive(Some(self.shown.saturating_add(1)));
                    }
                    Key::Character("p") | Key::Named(NamedKey::ArrowLeft) => {
                        self.derive(Some(self.shown.saturating_sub(1)));
                    }
                    Key::Character("a") | Key::Named(NamedKey::Home) => {
                        self.derive(Some(0));
                    }
                    Key::Character("e") | Key::Named(NamedKey::End) => {
                        self.derive(None);
                    }
                    Key::Character("t") => {
                        if self.refining.is_some() {
                            self.stop_trace();
                        } else {
                            self.start_trace();
                        }
                    }
                    Key::Character("s") => self.save_trace(),
                    Key::Named(NamedKey::Space) => self.toggle_run(),
                    Key::Character("m") => {
                        self.options.look = match self.options.look {
                            Look::Preview => Look::Materials,
                            Look::Materials => Look::Preview,
                        };
                        eprintln!("sprig-view: look {:?}", self.options.look);
                        self.stop_trace();
                        if let Some(s) = &self.state {
                            s.window.request_redraw();
                        }
                    }
                    Key::Character("w") => self.toggle_wireframe(),
                    Key::Character("[") => self.select_slider(-1),
                    Key::Character("]") => self.select_slider(1),
                    Key::Character("-") => self.slide(1.0 / SLIDER_STEP),
                    Key::Character("=") | Key::Character("+") => self.slide(SLIDER_STEP),
                    Key::Character("r") => {
                        self.stop_trace();
                        self.camera = None;
                        if let Some(s) = &mut self.state {
                            s.current = false;
                            s.window.request_redraw();
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ours;
    use std::path::PathBuf;
    use std::sync::Mutex;

    /// The watcher ignores a change only where every file in it is one the viewer wrote.
    #[test]
    fn only_changes_to_the_viewers_own_files_are_ignored() {
        let written = Mutex::new(vec![PathBuf::from("./bush-trace-1.png")]);
        assert!(ours(&[PathBuf::from("/m/bush/bush-trace-1.png")], &written));
        assert!(!ours(&[PathBuf::from("/m/bush/bush.l")], &written));
        assert!(!ours(
            &[
                PathBuf::from("/m/bush/bush-trace-1.png"),
                PathBuf::from("/m/bush/bush.v")
            ],
            &written
        ));
        assert!(!ours(&[], &written));
    }
}
