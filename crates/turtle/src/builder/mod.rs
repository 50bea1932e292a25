//! The scene builder: the turtle dispatcher (thesis §2.4) that turns a module string into a
//! [`Scene`] while the [`Turtle`] keeps the frame. It draws what cpfg draws (cpfg-gencyl
//! notes): lines for `F`/`G`, generalized cylinders (`@Gs @Gc @Ge`, `{(k)` splines),
//! polygons `{ . }`, discs and spheres (`@o @c @O`), bicubic surfaces (`~x`), and records
//! cpfg's view volume for framing.

mod gencyl;
mod hairs;
pub mod material;
mod polygon;
mod surface;
mod volume;

pub use gencyl::CrossSections;

use crate::{Drawing, Turtle};
use gencyl::Spline;
use glam::DVec3;
use polygon::Polygon;
use sprig_companion::{Contour, Surface};
use sprig_lsystem::{Interpreter, Module};
use sprig_scene::{Appearance, AppearanceId, Disc, Line, LineStyle, Scene, Sphere};
use volume::ViewVolume;

/// How v runs along generalized cylinders for one texture of the view file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TextureV {
    /// cpfg: axis length over the circumference, `v += d/(π·D)·(W/H)/R` (no `M:` given).
    Cpfg { aspect: f64, image_aspect: f64 },
    /// The thesis's one-pass scheme, v = m/R (Eq. 6.1, 6.3), m along the axis or mid-arc.
    OnePass { aspect: f64, surface: bool },
    /// The thesis's two-pass scheme, v = m/m_max·T (Eq. 6.5).
    TwoPass { tiles: f64, surface: bool },
}

impl Default for TextureV {
    fn default() -> Self {
        TextureV::Cpfg {
            aspect: 1.0,
            image_aspect: 1.0,
        }
    }
}

/// A bicubic surface of the view file, ready to place.
#[derive(Debug, Clone)]
pub struct SurfaceDef {
    pub id: u8,
    pub surface: Surface,
    /// The `surface:` line's size σ.
    pub size: f64,
    /// Subdivisions (s, t) after cpfg's precision rules.
    pub precision: (u32, u32),
    /// A texture fixed for the surface (1-based), else the turtle's.
    pub texture: Option<u16>,
    /// Texture coordinates over the whole surface (`S:`), not per patch.
    pub per_surface_uv: bool,
}

/// What the view file and its companion files tell the builder about geometry.
#[derive(Debug, Clone, Default)]
pub struct GeometrySettings {
    pub line_style: LineStyle,
    /// `twist of cylinders: on`.
    pub twist: bool,
    /// `contour: id file`.
    pub contours: Vec<(i32, Contour)>,
    pub surfaces: Vec<SurfaceDef>,
    /// Per texture of the view file (index 0 is texture 1).
    pub textures: Vec<TextureV>,
    /// Colormap mode: a surface patch's own colours (non-zero `TOP COLOR:`, `BOTTOM
    /// COLOR:`) replace the turtle's, as cpfg colours them.
    pub patch_colors: bool,
    /// The view file's `function:`s: hair properties' `fun` modulates around the girth.
    pub functions: Vec<sprig_companion::Function>,
    /// The view file's `hair:` templates and their placement probabilities (thesis App.
    /// B); empty: hairs are straight.
    pub hair_templates: Vec<sprig_scene::HairTemplate>,
    pub hair_probabilities: Vec<f64>,
}

/// The start of a line (`F`, `G`), ended by the next move, branch, polygon, surface or `@`
/// module (cpfg-gencyl notes §2).
#[derive(Debug, Clone, Copy)]
struct LineStart {
    position: DVec3,
    width: f32,
    drawing: Drawing,
    module: u32,
}

/// What `[` saves besides the turtle: the spline state when inside a cylinder.
#[derive(Debug, Clone)]
struct Frame {
    spline_flag: u8,
    spline: Option<Spline>,
}

/// Builds a scene from the commands of an interpretation pass.
#[derive(Debug)]
pub struct SceneBuilder {
    turtle: Turtle,
    geometry: GeometrySettings,
    sections: CrossSections,
    scene: Scene,
    line: Option<LineStart>,
    polygons: Vec<Polygon>,
    /// 0: no cylinder, 1: F and f add control points, 2: started by `@Gs`.
    spline_flag: u8,
    spline: Spline,
    frames: Vec<Frame>,
    volume: ViewVolume,
    /// Per mesh: how its v coordinates are finished (generalized cylinders only).
    texture_v: Vec<Option<TextureV>>,
    /// Prototype index of each surface (by position in `geometry.surfaces`), once built.
    prototypes: Vec<Option<usize>>,
    ring_scratch: gencyl::RingScratch,
    /// Problems met while building, each once.
    notes: std::collections::BTreeSet<String>,
    /// Material modules, when the view file turns them on.
    materials: Option<material::MaterialModules>,
    /// The point-diffusion texture hairs are placed by (made on first use).
    hair_texture: Option<std::rc::Rc<sprig_hair::PointDiffusion>>,
    /// What the pass met that the string should not hold, counted for one warning each
    /// at its end.
    odd: Oddities,
}

/// Counts of modules the builder could not take as written, for the warnings at the end
/// of a pass.
#[derive(Debug, Default)]
struct Oddities {
    /// Modules skipped for a NaN or infinite parameter, and the first of them as text.
    non_finite: usize,
    first_non_finite: String,
    /// `]` with no `[` to close.
    unopened: usize,
    /// Moves left out because they would take the turtle beyond [`MAX_COORDINATE`].
    far: usize,
}

/// How far from the origin the turtle may draw: scenes are 32-bit floats (at most
/// 3.4·10³⁸), and a vertex beyond would be infinite in every output.
pub const MAX_COORDINATE: f64 = 1e30;

/// Most sides and strips a cylinder segment gets (beyond, the model asks for more
/// triangles than any picture needs; the values are clamped with a warning).
pub const MAX_SIDES: u32 = 1024;
pub const MAX_STRIPS: u32 = 1024;

impl SceneBuilder {
    pub fn new(mut turtle: Turtle, geometry: GeometrySettings) -> SceneBuilder {
        // The turtle jumps to each surface's end point (cpfg-turtle notes §3.4).
        turtle.settings.surface_ends = geometry
            .surfaces
            .iter()
            .map(|s| (s.id, s.surface.end_vector(s.size)))
            .collect();
        let sections = CrossSections::new(&geometry.contours);
        let prototypes = vec![None; geometry.surfaces.len()];
        SceneBuilder {
            turtle,
            sections,
            scene: Scene {
                line_style: geometry.line_style,
                ..Scene::default()
            },
            geometry,
            line: None,
            polygons: Vec::new(),
            spline_flag: 0,
            spline: Spline::default(),
            frames: Vec::new(),
            volume: ViewVolume::default(),
            texture_v: Vec::new(),
            prototypes,
            ring_scratch: Default::default(),
            notes: Default::default(),
            materials: None,
            hair_texture: None,
            odd: Oddities::default(),
        }
    }

    /// The colour table (material-module tokens `%a %d %s %h` read it while building).
    pub fn set_colors(&mut self, colors: sprig_scene::ColorTable) {
        self.scene.colors = colors;
    }

    /// Warnings of the last pass (each once).
    pub fn warnings(&self) -> Vec<String> {
        self.notes.iter().cloned().collect()
    }

    pub(super) fn warn(&mut self, message: String) {
        if self.notes.len() < 100 {
            self.notes.insert(message);
        }
    }

    /// The scene built by the last pass.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn into_scene(self) -> Scene {
        self.scene
    }

    fn appearance(&mut self, d: &Drawing) -> AppearanceId {
        self.scene.appearance(Appearance {
            color: d.color,
            back_color: d.back_color,
            texture: (d.texture > 0).then_some(d.texture),
            material: d.material,
        })
    }

    /// Ends the pending line at the turtle's position with its current width.
    fn end_line(&mut self) {
        let Some(start) = self.line.take() else {
            return;
        };
        let s = &self.turtle.state;
        let (p, q) = (start.position, s.position);
        let d2: f64 = (0..3).map(|k| (q[k] - p[k]).powi(2)).sum();
        if d2 <= 1e-5 || s.width <= 0.0 {
            return;
        }
        let width_end = s.width;
        let appearance = self.appearance(&start.drawing);
        self.scene.lines.push(Line {
            start: p.as_vec3().into(),
            end: q.as_vec3().into(),
            width_start: start.width,
            width_end,
            appearance,
            module: start.module,
        });
    }

    /// `F f G g`: the move, with the line it draws, polygon vertices and control points.
    fn forward(&mut self, modules: &[Module], origin: u32) {
        self.end_line();
        self.volume.add(self.turtle.state.position);
        let before = self.turtle.state;
        self.turtle.command(modules, origin);
        let sym = modules[0].symbol;
        if matches!(sym, b'F' | b'G') {
            self.line = Some(LineStart {
                position: before.position,
                width: before.width,
                drawing: before.drawing,
                module: origin,
            });
        }
        if matches!(sym, b'F' | b'f') {
            if let Some(p) = self.polygons.last_mut() {
                p.add(&self.turtle.state, origin);
            }
            if self.spline_flag == 1 {
                self.control_point(0, origin);
            }
        }
    }

    /// `[`: inside a cylinder the branch continues it from the last control point, in a
    /// mesh of its own; `]` gives the parent back its cylinder.
    fn push(&mut self) {
        let saved = (self.spline_flag != 0).then(|| {
            let s = self.spline.clone();
            self.spline.detach();
            s
        });
        self.frames.push(Frame {
            spline_flag: self.spline_flag,
            spline: saved,
        });
    }

    fn pop(&mut self) {
        if let Some(f) = self.frames.pop() {
            self.spline_flag = f.spline_flag;
            if let Some(s) = f.spline {
                self.spline = s;
            }
        }
    }

    /// `@o`, `@c` (discs, normal U) and `@O` (spheres): diameter = parameter × scale, or
    /// the line width.
    fn round(&mut self, f: &Module, origin: u32) {
        let s = self.turtle.state;
        let d = if f.param_count() > 0 {
            (f.param(0) * s.scale) as f64
        } else {
            s.width as f64
        };
        let r = d / 2.0;
        let appearance = self.appearance(&s.drawing);
        let center = s.position.as_vec3().into();
        let p = s.position;
        if f.symbol == b'O' {
            for c in 0..8 {
                let sign = |bit: usize| if c >> bit & 1 == 1 { r } else { -r };
                self.volume.add(p + DVec3::new(sign(0), sign(1), sign(2)));
            }
            self.scene.spheres.push(Sphere {
                center,
                radius: r as f32,
                appearance,
                module: origin,
            });
        } else {
            for (dx, dy) in [(-r, -r), (r, -r), (r, r), (-r, r)] {
                self.volume.add(DVec3::new(p.x + dx, p.y + dy, p.z));
            }
            self.scene.discs.push(Disc {
                center,
                normal: s.up.as_vec3().into(),
                radius: r as f32,
                facing_viewer: f.symbol == b'o',
                appearance,
                module: origin,
            });
        }
    }

    /// `@…` modules that draw or build; the turtle handles the rest.
    fn at_command(&mut self, modules: &[Module], origin: u32) {
        self.end_line();
        self.volume.add(self.turtle.state.position);
        let Some(f) = modules.get(1) else {
            return;
        };
        let sub = modules.get(2);
        match (f.symbol, sub.map(|m| m.symbol)) {
            (b'G', Some(b's')) => {
                self.spline = Spline::new(false, false, 4);
                self.spline_flag = 2;
                self.control_point(0, origin);
            }
            (b'G', Some(c @ (b'c' | b'e'))) => {
                let strips = sub
                    .filter(|s| s.param_count() > 0)
                    .map_or(0, |s| (s.param(0) as i64).max(1) as u32);
                if self.spline_flag == 0 {
                    self.spline = Spline::new(false, false, 4);
                    self.spline_flag = 1;
                }
                self.control_point(strips, origin);
                if c == b'e' {
                    self.finish_spline(origin);
                }
            }
            (b'o' | b'c' | b'O', _) => self.round(f, origin),
            (b'H', Some(letter)) if let Some(m) = sub => {
                // `@H` and its letter module, which carries the parameters.
                let params: Vec<f32> = (0..m.param_count()).map(|i| m.param(i)).collect();
                let st = &mut self.turtle.state;
                let (n, material) = (self.turtle.settings.hair_templates, st.drawing.material);
                if let Err(e) = st.hair.apply(letter, &params, n, material) {
                    self.warn(e);
                }
            }
            _ => self.turtle.command(modules, origin),
        }
    }

    /// `{`: a polygon (no parameter or 0) or a spline of kind k (cpfg-gencyl notes §1.1).
    fn open_brace(&mut self, m: &Module, origin: u32) {
        self.end_line();
        self.volume.add(self.turtle.state.position);
        let k = if m.param_count() > 0 {
            m.param(0) as i64
        } else {
            0
        };
        if k == 0 {
            self.polygons.push(Polygon::new(origin));
        } else if (1..=4).contains(&k) {
            let kind = k - 1;
            let strips = if m.param_count() > 1 && m.param(1) > 0.0 {
                m.param(1) as u32
            } else {
                4
            };
            self.spline = Spline::new(kind % 2 == 1, kind / 2 == 1, strips);
            self.spline_flag = 1;
        }
    }

    fn close_brace(&mut self, m: &Module, origin: u32) {
        self.end_line();
        self.volume.add(self.turtle.state.position);
        let k = if m.param_count() > 0 { m.param(0) } else { 0.0 };
        if k == 0.0 {
            if let Some(p) = self.polygons.pop() {
                p.build(self);
            }
        } else if self.spline_flag != 0 {
            self.finish_spline(origin);
        }
    }

    /// `.`: a polygon vertex inside `{ }`, else a control point.
    fn dot(&mut self, m: &Module, origin: u32) {
        if let Some(p) = self.polygons.last_mut() {
            p.add(&self.turtle.state, origin);
        } else if self.spline_flag != 0 {
            let strips = if m.param_count() > 0 {
                (m.param(0) as i64).max(0) as u32
            } else {
                0
            };
            self.control_point(strips, origin);
        }
    }

    /// Finishes every mesh (two-pass texture coordinates) and the view volume.
    fn finish(&mut self) {
        for (mesh, tv) in self.scene.meshes.iter_mut().zip(&self.texture_v) {
            if let Some(tv) = tv {
                gencyl::finish_texture_v(mesh, *tv);
            }
        }
        self.scene.view_volume = self.volume.bounds();
    }
}

impl Interpreter for SceneBuilder {
    fn begin(&mut self) {
        self.turtle.reset();
        let keep = (
            self.scene.camera,
            std::mem::take(&mut self.scene.lights),
            std::mem::take(&mut self.scene.colors),
            self.scene.background,
        );
        self.scene = Scene {
            line_style: self.geometry.line_style,
            camera: keep.0,
            lights: keep.1,
            colors: keep.2,
            background: keep.3,
            hair_templates: if self.geometry.hair_templates.is_empty() {
                vec![sprig_scene::HairTemplate::straight()]
            } else {
                self.geometry.hair_templates.clone()
            },
            ..Scene::default()
        };
        self.line = None;
        self.polygons.clear();
        self.spline_flag = 0;
        self.spline = Spline::default();
        self.frames.clear();
        self.volume = ViewVolume::default();
        self.texture_v.clear();
        self.prototypes.iter_mut().for_each(|p| *p = None);
        self.notes.clear();
        self.odd = Oddities::default();
        self.sections.unknown.clear();
        if let Some(m) = &mut self.materials {
            m.begin();
        }
    }

    fn command(&mut self, modules: &[Module<'_>], origin: u32) {
        let Some(m) = modules.first() else {
            return;
        };
        // Material modules check their own values (an error at the module's place).
        if self.material_command(modules, origin) {
            return;
        }
        if crate::has_non_finite(modules) {
            // A NaN or infinite parameter (`F(sqrt(-1))`) would put NaN in every position
            // after it; the command is left out and counted.
            if self.odd.non_finite == 0 {
                self.odd.first_non_finite = modules.iter().map(module_text).collect();
            }
            self.odd.non_finite += 1;
            return;
        }
        match m.symbol {
            b'F' | b'f' | b'G' | b'g' if self.too_far(m) => self.odd.far += 1,
            b'F' | b'f' | b'G' | b'g' => self.forward(modules, origin),
            b'[' => {
                self.end_line();
                self.volume.add(self.turtle.state.position);
                self.push();
                self.turtle.command(modules, origin);
            }
            b']' => {
                self.end_line();
                self.volume.add(self.turtle.state.position);
                if self.frames.is_empty() {
                    self.odd.unopened += 1;
                }
                self.pop();
                self.turtle.command(modules, origin);
            }
            b'@' => self.at_command(modules, origin),
            b'{' => self.open_brace(m, origin),
            b'}' => self.close_brace(m, origin),
            b'.' => self.dot(m, origin),
            b'~' => {
                self.end_line();
                self.volume.add(self.turtle.state.position);
                if let Some(id) = modules.get(1) {
                    self.place_surface(id, origin);
                }
                self.turtle.command(modules, origin);
            }
            _ => self.turtle.command(modules, origin),
        }
    }

    fn query(&mut self, letter: u8) -> Option<[f64; 4]> {
        self.turtle.query(letter)
    }

    fn end(&mut self) {
        self.end_line();
        self.volume.add(self.turtle.state.position);
        self.material_interrupt();
        self.finish();
        self.warn_oddities();
    }
}

impl SceneBuilder {
    /// The pass's counted problems as one warning each.
    fn warn_oddities(&mut self) {
        let times = |n: usize| {
            if n == 1 {
                String::new()
            } else {
                format!(" ({n} times)")
            }
        };
        if self.odd.non_finite > 0 {
            self.warn(format!(
                "a module parameter is not a finite number (NaN or infinite), so the module is left out: `{}`{}",
                self.odd.first_non_finite,
                times(self.odd.non_finite)
            ));
        }
        if self.odd.far > 0 {
            self.warn(format!(
                "moves beyond {MAX_COORDINATE:e} from the origin are left out (the scene's coordinates are 32-bit floats){}",
                times(self.odd.far)
            ));
        }
        if self.odd.unopened > 0 {
            self.warn(format!(
                "`]` without a `[` to close: the turtle stays where it is{}",
                times(self.odd.unopened)
            ));
        }
        if !self.frames.is_empty() {
            self.warn(format!(
                "{} `[` not closed by `]` at the end of the string",
                self.frames.len()
            ));
        }
        let unknown = std::mem::take(&mut self.sections.unknown);
        for id in unknown {
            self.warn(format!(
                "contour {id} is not defined (no `contour: {id} FILE` in the view file); a circle is used"
            ));
        }
    }
}

impl SceneBuilder {
    /// Whether a move `F(l)` would end beyond [`MAX_COORDINATE`].
    fn too_far(&self, m: &Module) -> bool {
        let s = &self.turtle.state;
        let step = if m.param_count() > 0 { m.param(0) } else { 1.0 };
        let end = s.position + s.heading * (step * s.scale) as f64;
        // NaN (a far turtle met an opposite move) counts as too far.
        !end.is_finite() || end.abs().max_element() > MAX_COORDINATE
    }
}

/// A module as cpfg writes it, `F(NaN)`.
fn module_text(m: &Module) -> String {
    let params: Vec<String> = m.params().map(|p| p.to_string()).collect();
    if params.is_empty() {
        (m.symbol as char).to_string()
    } else {
        format!("{}({})", m.symbol as char, params.join(","))
    }
}

#[cfg(test)]
mod tests;
