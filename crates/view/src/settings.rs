//! The view file's commands as typed settings (cpfg manual §8.1, thesis App. B), with cpfg's
//! defaults and its reading quirks where they change results (cpfg-view notes §2): e.g.
//! `initial line width:` without a style word selects flat ribbons, an unknown `render
//! mode:` word changes nothing, `contour sides:` defaults to 8.
//!
//! This is the only place view-file commands are matched: the turtle builds its settings
//! from these typed values, so each command is read, limited and warned about once.

use crate::{Command, View};
use glam::DVec3;
use sprig_lsystem::diag::Diagnostic;
use sprig_scene::vector::Unit;
use std::path::PathBuf;

/// The scene's own types for what the view file chooses: projection, render mode, line
/// style (the scene is what backends read; the view file only picks).
pub use sprig_scene::{LineStyle, Projection, RenderMode};

/// A `light:` command (material mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightCommand {
    /// `O:` point light position, or `V:` direction towards the light; neither: a point
    /// light at (0, 0, 1).
    pub position: [f64; 3],
    pub directional: bool,
    pub ambient: [f64; 3],
    pub diffuse: [f64; 3],
    pub specular: [f64; 3],
    /// `P:` direction, exponent, cutoff (180: not a spot light).
    pub spot: ([f64; 3], f64, f64),
    /// `T:` constant, linear, quadratic.
    pub attenuation: [f64; 3],
}

impl Default for LightCommand {
    fn default() -> Self {
        LightCommand {
            position: [0.0, 0.0, 1.0],
            directional: false,
            ambient: [1.0; 3],
            diffuse: [1.0; 3],
            specular: [1.0; 3],
            spot: ([0.0, 0.0, -1.0], 0.0, 180.0),
            attenuation: [1.0, 0.0, 0.0],
        }
    }
}

/// `contour: id file`.
#[derive(Debug, Clone, PartialEq)]
pub struct ContourCommand {
    pub id: i32,
    pub path: PathBuf,
}

/// `surface: id file scale [i j] [texture]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceCommand {
    pub id: u8,
    pub path: PathBuf,
    pub scale: f64,
    /// Subdivisions along rows and columns (0: the file's own precision).
    pub subdivisions: (u32, u32),
    /// A texture of the view file (1-based), fixed for every use of the surface.
    pub texture: Option<u32>,
}

/// How v runs on generalized cylinders (thesis App. B, `M:`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TextureMapping {
    #[default]
    Axis,
    Surface,
}

/// `texture: F: file E: mode S: R: ratio H: filter L: filter` and the thesis's `I:`, `T:`,
/// `M:`.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureCommand {
    pub path: PathBuf,
    /// `E: decal` (true) or modulate.
    pub decal: bool,
    /// `S:` map per surface, not per patch.
    pub per_surface: bool,
    /// `R:` aspect ratio (one pass) or `T:` tile factor (two passes); the last given wins.
    pub aspect_ratio: f64,
    pub tiles: Option<f64>,
    /// `M:` (a thesis addition): given, v follows the thesis (Eq. 6.1–6.5, no circumference
    /// compensation); absent, v follows cpfg (axis length over the circumference).
    pub mapping: Option<TextureMapping>,
    /// `I:`: not shown by the preview, only texture coordinates are made.
    pub invisible: bool,
    /// `H:` and `L:` linear filtering.
    pub linear_magnify: bool,
    pub linear_minify: bool,
}

/// A `tropism:` or `torque:` line (cpfg manual §8.1.8).
#[derive(Debug, Clone, PartialEq)]
pub struct Movement {
    pub torque: bool,
    /// The direction, of length 1 scaled by the intensity (clamped as cpfg does).
    pub direction: [f64; 3],
    /// cos and sin of the angle `A:` to the direction that segments try to reach.
    pub cos_angle: f64,
    pub sin_angle: f64,
    /// The initial elasticity `E:`.
    pub elasticity: f64,
    /// The step of `@Ti` and `@Td` without a value (`S:`).
    pub step: f64,
}

/// cpfg's old tropism (cpfg manual §8.1.10): `tropism direction:`, `initial elasticity:`,
/// `elasticity increment:`. Single precision, as cpfg keeps them.
#[derive(Debug, Clone, PartialEq)]
pub struct OldTropism {
    pub direction: [f64; 3],
    pub elasticity: f32,
    pub increment: f32,
}

impl Default for OldTropism {
    fn default() -> Self {
        OldTropism {
            direction: [0.0, 1.0, 0.0],
            elasticity: 0.0,
            increment: 0.0,
        }
    }
}

/// Most `tropism:` and `torque:` lines cpfg takes (they are numbered together from 1 for
/// `@Ts(id, e)`, cpfg manual §6.8).
pub const MAX_MOVEMENTS: usize = 10;

/// The largest `initial color:` and `color increment:` value. The manual (§8.1.1) says the
/// index "should be" 0–255, but with `-m2 …` colormaps (§1.2.2: `-mN` holds the indices
/// from 256·(N−1)) larger indices name colours of later sets, so they are not cut at 255.
/// The turtle keeps the absolute index 256 + i in a `u16`; this bound (256 + 2815 = 3071,
/// the last index of `-m11`) keeps that and its `;` `,` arithmetic from overflowing.
pub const MAX_COLOR_INDEX: f64 = 2815.0;

/// The settings of a view file.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSettings {
    /// `angle increment: x` or `angle factor: y` (360/y), degrees (§8.1.1): the angle of
    /// `+ - & ^ / \ |` without a parameter.
    pub angle: f64,
    /// `initial scale:` and `scale multiplier:` (§8.1.1); 0 stands for 1.
    pub initial_scale: f64,
    pub scale_multiplier: f64,
    /// `tropism direction:`, `initial elasticity:`, `elasticity increment:` (§8.1.10).
    pub old_tropism: OldTropism,
    /// `tropism:` and `torque:` lines in file order, at most [`MAX_MOVEMENTS`] (§8.1.8).
    pub movements: Vec<Movement>,
    /// `initial color: i1 [i2]` (§8.1.1), relative to colour set 1; with a second number
    /// surfaces are double-sided. Clamped to 0..=[`MAX_COLOR_INDEX`].
    pub initial_color: u16,
    pub initial_back_color: Option<u16>,
    /// `color increment: i [i2]` (§8.1.1, §6.3): the step of `;` `,` and, with `i2`, of
    /// `@;` `@,` (without it the back side steps by `i`). Clamped as `initial color:`.
    pub color_increment: u16,
    pub back_color_increment: u16,
    /// `initial line width:` and `line width increment:` (§8.1.1), for `#` and `!`.
    pub initial_width: f64,
    pub width_increment: f64,
    pub line_style: LineStyle,
    pub tapered_lines: bool,
    /// `contour sides: n` (§8.1.5; cpfg's default 8, at least 3) or the deprecated
    /// `polygonization level: l` (§8.1.10), which cpfg turns into 2^(l+1) sides.
    pub contour_sides: u32,
    pub twist_of_cylinders: bool,
    pub contours: Vec<ContourCommand>,
    pub surfaces: Vec<SurfaceCommand>,
    pub textures: Vec<TextureCommand>,

    pub viewpoint: [f64; 3],
    pub view_reference_point: [f64; 3],
    /// Tenths of a degree.
    pub twist: f64,
    pub projection: Projection,
    /// Vertical field of view, degrees.
    pub viewing_angle: f64,
    pub front_distance: f64,
    pub back_distance: f64,
    pub scale_factor: f64,
    /// `box:` (min, max).
    pub view_box: Option<([f64; 3], [f64; 3])>,

    pub light_direction: [f64; 3],
    pub diffuse_reflection: f64,
    pub surface_ambient: f64,
    pub surface_diffuse: f64,
    pub lights: Vec<LightCommand>,
    pub render_mode: RenderMode,
    pub z_buffer: bool,
    pub antialiasing: bool,
    pub concave_polygons: bool,
    pub background_scenes: Vec<PathBuf>,

    /// `material modules:` and `shader:` (thesis App. B).
    pub material_modules: bool,
    pub shader: Option<PathBuf>,
    /// `background color: r g b` (cpfg's older command; 0–1, or 0–255 when a value
    /// exceeds 1): overrides the colour table's background.
    pub background_color: Option<[f64; 3]>,
    /// `hair:` template files with placement probabilities.
    pub hairs: Vec<(PathBuf, Option<f64>)>,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            angle: 45.0,
            initial_scale: 1.0,
            scale_multiplier: 1.0,
            old_tropism: OldTropism::default(),
            movements: Vec::new(),
            initial_color: 128,
            initial_back_color: None,
            color_increment: 1,
            back_color_increment: 1,
            initial_width: 1.0,
            width_increment: 0.0,
            line_style: LineStyle::Pixel,
            tapered_lines: true,
            contour_sides: 8,
            twist_of_cylinders: false,
            contours: Vec::new(),
            surfaces: Vec::new(),
            textures: Vec::new(),
            viewpoint: [0.0, 0.0, 1.0],
            view_reference_point: [0.0; 3],
            twist: 0.0,
            projection: Projection::Parallel,
            viewing_angle: 45.0,
            front_distance: -100_000.0,
            back_distance: 100_000.0,
            scale_factor: 1.0,
            view_box: None,
            light_direction: [1.0, 0.0, 0.0],
            diffuse_reflection: 10.0,
            surface_ambient: 0.15,
            surface_diffuse: 0.75,
            lights: Vec::new(),
            render_mode: RenderMode::Filled,
            z_buffer: true,
            antialiasing: false,
            concave_polygons: false,
            background_scenes: Vec::new(),
            material_modules: false,
            shader: None,
            background_color: None,
            hairs: Vec::new(),
        }
    }
}

/// Numbers of a value: separated by spaces, tabs or commas.
fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map_while(|t| t.parse().ok())
        .collect()
}

/// The first word of a command's value that reads as a number but is NaN or infinite
/// (`nan`, `inf`, `1e999`): Rust's float parsing takes them, cpfg's `atof` too, and either
/// way they would reach the scene as NaN.
fn non_finite(args: &str) -> Option<&str> {
    args.split(|c: char| c.is_whitespace() || c == ',' || c == ':')
        .find(|t| t.parse::<f64>().is_ok_and(|x| !x.is_finite()))
}

/// Commands whose values hold file names, which may be any word (`inf` among them); their
/// numbers are checked where they are read.
const NAMES_FILES: [&str; 6] = [
    "shader",
    "hair",
    "background scene",
    "contour",
    "surface",
    "texture",
];

/// A direction of the view file, an error where it is zero (it would normalise to NaN).
fn direction(v: [f64; 3], what: &str) -> Result<[f64; 3], String> {
    if v == [0.0; 3] {
        Err(format!("has a zero {what}, which points nowhere"))
    } else {
        Ok(normalize(v))
    }
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    DVec3::from(v).unit().into()
}

/// A colour index or increment of the view file, limited to 0..=[`MAX_COLOR_INDEX`]
/// (`as` takes the integer part and NaN to 0).
fn color_index(x: f64) -> u16 {
    x.clamp(0.0, MAX_COLOR_INDEX) as u16
}

fn on(text: &str) -> bool {
    text.trim_start().starts_with("on")
}

impl ViewSettings {
    /// The settings of a view file; problems come back as warnings at their lines.
    pub fn from_view(view: &View) -> (ViewSettings, Vec<Diagnostic>) {
        let dir = view
            .path
            .parent()
            .map(|p| p.to_path_buf())
            .unwrap_or_default();
        let mut s = ViewSettings::default();
        let mut warnings = Vec::new();
        let warn = |c: &Command, msg: String| {
            Diagnostic::warning(Some(c.origin), format!("`{}:` {msg}", c.name))
                .with_len(c.name.len())
        };
        for c in &view.commands {
            if let Err(msg) = s.apply(c, &dir) {
                warnings.push(warn(c, format!("{msg}; ignored")));
            }
        }
        let last = |names: &[&str]| {
            view.commands
                .iter()
                .rev()
                .find(|c| names.contains(&c.name.as_str()))
        };
        let d = ViewSettings::default();
        if s.viewpoint == s.view_reference_point {
            if let Some(c) = last(&["viewpoint", "view reference point"]) {
                warnings.push(warn(
                    c,
                    format!(
                        "puts the viewpoint at the view reference point ({}), so there is no view direction; the viewpoint is moved to {} from it (the default view's offset)",
                        s.viewpoint.map(|x| x.to_string()).join(", "),
                        d.viewpoint.map(|x| x.to_string()).join(", ")
                    ),
                ));
            }
            s.viewpoint = [0, 1, 2].map(|k| s.view_reference_point[k] + d.viewpoint[k]);
        }
        if !(s.viewing_angle > 0.0 && s.viewing_angle < 180.0) {
            if let Some(c) = last(&["viewing angle"]) {
                warnings.push(warn(
                    c,
                    format!(
                        "is {}°; a perspective needs an angle between 0 and 180, so {}° is used",
                        s.viewing_angle, d.viewing_angle
                    ),
                ));
            }
            s.viewing_angle = d.viewing_angle;
        }
        (s, warnings)
    }

    fn apply(&mut self, c: &Command, dir: &std::path::Path) -> Result<(), String> {
        if !NAMES_FILES.contains(&c.name.as_str())
            && let Some(t) = non_finite(&c.args)
        {
            return Err(format!("has `{t}`, which is not a finite number"));
        }
        let v = numbers(&c.args);
        let need = |n: usize| -> Result<(), String> {
            if v.len() < n {
                Err(format!("needs {n} number{}", if n == 1 { "" } else { "s" }))
            } else {
                Ok(())
            }
        };
        let word = c.args.split_whitespace().next().unwrap_or("");
        let triple = || -> Result<[f64; 3], String> {
            need(3)?;
            Ok([v[0], v[1], v[2]])
        };
        match c.name.as_str() {
            "angle increment" => {
                need(1)?;
                self.angle = v[0];
            }
            "angle factor" => {
                need(1)?;
                self.angle = 360.0 / v[0];
            }
            "initial scale" => {
                need(1)?;
                self.initial_scale = if v[0] == 0.0 { 1.0 } else { v[0] };
            }
            "scale multiplier" => {
                need(1)?;
                self.scale_multiplier = if v[0] == 0.0 { 1.0 } else { v[0] };
            }
            "initial color" => {
                need(1)?;
                self.initial_color = color_index(v[0]);
                self.initial_back_color = v.get(1).map(|&b| color_index(b));
            }
            "color increment" => {
                need(1)?;
                self.color_increment = color_index(v[0]);
                self.back_color_increment =
                    v.get(1).map_or(self.color_increment, |&b| color_index(b));
            }
            "initial line width" => {
                need(1)?;
                self.initial_width = v[0];
                let style = c.args.split_whitespace().nth(1).unwrap_or("");
                self.line_style = match style.chars().next() {
                    Some('p') => LineStyle::Pixel,
                    Some('s') => LineStyle::Cylinder,
                    _ => LineStyle::Polygon,
                };
            }
            "line width increment" => {
                need(1)?;
                self.width_increment = v[0];
            }
            "line style" => match word {
                "pixel" | "1" => self.line_style = LineStyle::Pixel,
                "polygon" | "2" => self.line_style = LineStyle::Polygon,
                "cylinder" | "3" => self.line_style = LineStyle::Cylinder,
                other => {
                    return Err(format!(
                        "has an unknown style `{other}` (pixel, polygon or cylinder); the style stays as it was"
                    ));
                }
            },
            "tapered lines" => self.tapered_lines = word == "on",
            "contour sides" => {
                need(1)?;
                self.contour_sides = (v[0] as u32).max(3);
            }
            "polygonization level" => {
                need(1)?;
                self.contour_sides = (2f64.powf(v[0] + 1.0).round() as u32).max(3);
            }
            "twist of cylinders" => self.twist_of_cylinders = on(&c.args),
            "tropism direction" => {
                // Normalised in single precision, as cpfg does.
                let d = triple()?;
                direction(d, "direction")?;
                let d = d.map(|x| x as f32);
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                self.old_tropism.direction = d.map(|x| (x / n) as f64);
            }
            "initial elasticity" => {
                need(1)?;
                self.old_tropism.elasticity = v[0] as f32;
            }
            "elasticity increment" => {
                need(1)?;
                self.old_tropism.increment = v[0] as f32;
            }
            "tropism" | "torque" => {
                let m = parse_movement(&c.args, c.name == "torque")?;
                if self.movements.len() >= MAX_MOVEMENTS {
                    return Err(format!(
                        "is past cpfg's {MAX_MOVEMENTS} tropisms and torques"
                    ));
                }
                self.movements.push(m);
            }
            "contour" => {
                let mut w = c.args.split_whitespace();
                let id = w
                    .next()
                    .and_then(|x| x.parse().ok())
                    .ok_or("needs an id and a file")?;
                let file = w.next().ok_or("needs an id and a file")?;
                self.contours.push(ContourCommand {
                    id,
                    path: dir.join(file),
                });
            }
            "surface" => self.surfaces.push(parse_surface(&c.args, dir)?),
            "texture" => self.textures.push(parse_texture(&c.args, dir)?),
            "viewpoint" => self.viewpoint = triple()?,
            "view reference point" => self.view_reference_point = triple()?,
            "twist" => {
                need(1)?;
                self.twist = v[0];
            }
            "projection" => {
                self.projection = if word.starts_with("perspective") {
                    Projection::Perspective
                } else if word.starts_with("parallel") {
                    Projection::Parallel
                } else {
                    return Err(format!(
                        "has an unknown projection `{word}` (parallel or perspective)"
                    ));
                }
            }
            "viewing angle" => {
                need(1)?;
                self.viewing_angle = v[0];
            }
            "front distance" => {
                need(1)?;
                self.front_distance = v[0];
            }
            "back distance" => {
                need(1)?;
                self.back_distance = v[0];
            }
            "scale factor" => {
                need(1)?;
                self.scale_factor = if v[0] == 0.0 { 1.0 } else { v[0] };
            }
            "box" => self.view_box = Some(parse_box(&c.args)?),
            "light direction" => self.light_direction = direction(triple()?, "direction")?,
            "diffuse reflection" => {
                need(1)?;
                self.diffuse_reflection = v[0];
            }
            "surface ambient" => {
                need(1)?;
                self.surface_ambient = v[0];
            }
            "surface diffuse" => {
                need(1)?;
                self.surface_diffuse = v[0];
            }
            "light" => {
                if self.lights.len() >= 8 {
                    return Err("more than 8 lights".into());
                }
                let l = parse_light(&c.args)?;
                if l.directional && l.position == [0.0; 3] {
                    return Err("has a zero direction `V: 0 0 0`, which points nowhere".into());
                }
                if self.lights.is_empty() && l.position != [0.0; 3] {
                    // cpfg copies the first light's position into the light direction
                    // (a point light at the origin leaves it as it was: it has none).
                    self.light_direction = normalize(l.position);
                }
                self.lights.push(l);
            }
            "render mode" => {
                const MODES: [RenderMode; 7] = [
                    RenderMode::Wireframe,
                    RenderMode::Filled,
                    RenderMode::Flat,
                    RenderMode::Interpolated,
                    RenderMode::Shaded,
                    RenderMode::Fast,
                    RenderMode::Shadows,
                ];
                const NAMES: [&str; 7] = [
                    "wireframe",
                    "filled",
                    "flat",
                    "interpolated",
                    "shaded",
                    "fast",
                    "shadows",
                ];
                self.render_mode =
                    match (NAMES.iter().position(|n| *n == word), word.parse::<usize>()) {
                        (Some(i), _) => MODES[i],
                        (_, Ok(k)) if (1..=7).contains(&k) => MODES[k - 1],
                        _ => {
                            return Err(format!(
                                "has an unknown mode `{word}`; the mode stays as it was"
                            ));
                        }
                    };
            }
            "shade mode" => {
                need(1)?;
                self.render_mode = match v[0] as i64 {
                    2 => RenderMode::Interpolated,
                    3 | 6 => RenderMode::Shaded,
                    4 | 5 | 7 => RenderMode::Wireframe,
                    _ => RenderMode::Filled,
                };
            }
            "z buffer" => self.z_buffer = on(&c.args),
            "antialiasing" => self.antialiasing = on(&c.args),
            "concave polygons" => self.concave_polygons = on(&c.args),
            "background scene" => {
                // Files separated by `,`, `;` or spaces (soil3d's view file names two with a
                // space, and cpfg's geometry has both).
                self.background_scenes = c
                    .args
                    .split([',', ';', ' ', '\t'])
                    .filter(|f| !f.is_empty())
                    .map(|f| dir.join(f))
                    .collect();
            }
            "material modules" => self.material_modules = on(&c.args),
            "background color" => {
                let c = triple()?;
                let k = if c.iter().any(|&x| x > 1.0) {
                    255.0
                } else {
                    1.0
                };
                self.background_color = Some(c.map(|x| (x / k).clamp(0.0, 1.0)));
            }
            "shader" => self.shader = Some(dir.join(word)),
            "hair" => {
                self.hairs = c
                    .args
                    .split_whitespace()
                    .map(|h| match h.rsplit_once(':') {
                        Some((f, p)) if let Ok(x) = p.parse::<f64>() => {
                            if x.is_finite() {
                                Ok((dir.join(f), Some(x)))
                            } else {
                                Err(format!(
                                    "gives `{h}` a probability `{p}`, which is not a finite number"
                                ))
                            }
                        }
                        _ => Ok((dir.join(h), None)),
                    })
                    .collect::<Result<_, _>>()?;
            }
            _ => {}
        }
        Ok(())
    }

    /// The view direction vectors (cpfg-view notes §3.1): `n` from the target towards the
    /// viewer, and the up vector (world y projected, turned by `twist`).
    pub fn view_vectors(&self) -> ([f64; 3], [f64; 3]) {
        let n = (DVec3::from(self.viewpoint) - DVec3::from(self.view_reference_point)).unit();
        let side = n.cross(DVec3::Y);
        let mut side = if side.length() == 0.0 {
            -DVec3::X
        } else {
            side.unit()
        };
        if self.twist != 0.0 {
            let a = (self.twist / 10.0).to_radians();
            // Rodrigues' rotation of `side` about `n` (side ⟂ n).
            side = side * a.cos() + n.cross(side) * a.sin();
        }
        (n.into(), side.cross(n).into())
    }

    /// The eye: the view reference point plus (viewpoint − vrp) / scale factor.
    pub fn eye(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| {
            self.view_reference_point[k]
                + (self.viewpoint[k] - self.view_reference_point[k]) / self.scale_factor
        })
    }
}

/// `x: a,b y: c,d z: e,f`
fn parse_box(args: &str) -> Result<([f64; 3], [f64; 3]), String> {
    let mut min = [0.0; 3];
    let mut max = [1.0; 3];
    for (k, axis) in ["x:", "y:", "z:"].iter().enumerate() {
        let Some(i) = args.find(axis) else {
            return Err(format!("needs `{axis} min,max`"));
        };
        let v = numbers(&args[i + 2..]);
        if v.len() < 2 {
            return Err(format!("needs `{axis} min,max`"));
        }
        min[k] = v[0];
        max[k] = v[1];
    }
    Ok((min, max))
}

/// Tokens of `light:` and similar: a subcommand is a token's first letter; numbers follow.
fn subcommands(args: &str) -> Vec<(char, Vec<f64>)> {
    let text = args.replace([',', ':', '\t'], " ");
    let mut out: Vec<(char, Vec<f64>)> = Vec::new();
    for t in text.split_whitespace() {
        match t.parse::<f64>() {
            Ok(x) => {
                if let Some(last) = out.last_mut() {
                    last.1.push(x);
                }
            }
            Err(_) => out.push((t.chars().next().unwrap_or(' '), Vec::new())),
        }
    }
    out
}

/// `tropism:`/`torque:` (cpfg manual §8.1.8): `T: x y z  A: angle  I: intensity
/// E: elasticity  S: step`. The direction is normalised, then scaled by the intensity and
/// clamped to length 1 (cpfg's `k`); `I:` needs `T:` before it.
fn parse_movement(args: &str, torque: bool) -> Result<Movement, String> {
    let text = args.replace([':', ','], " ");
    let mut tokens = text.split_whitespace().peekable();
    let mut dir: Option<[f64; 3]> = None;
    let mut k = 1.0f64;
    let (mut angle, mut elasticity, mut step) = (0.0f64, 0.0f64, 0.0f64);
    while let Some(t) = tokens.next() {
        let mut num = || {
            tokens
                .next()
                .and_then(|n| n.parse::<f64>().ok())
                .ok_or_else(|| format!("`{t}` needs a number"))
        };
        match t.chars().next().map(|c| c.to_ascii_uppercase()) {
            Some('T') => {
                let d = [num()?, num()?, num()?];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if n == 0.0 {
                    return Err("has a zero direction `T:`".into());
                }
                k = 1.0 / n;
                dir = Some(d);
            }
            Some('I') => {
                if dir.is_none() {
                    return Err("gives `I:` before `T:`".into());
                }
                k = (k * num()?).clamp(-1.0, 1.0);
            }
            Some('A') => angle = num()?,
            Some('E') => elasticity = num()?,
            Some('S') => step = num()?,
            _ => return Err(format!("has an unknown part `{t}`")),
        }
    }
    let d = dir.ok_or("needs a direction `T: x y z`")?;
    let a = (angle * std::f64::consts::PI) / 180.0;
    Ok(Movement {
        torque,
        direction: [d[0] * k, d[1] * k, d[2] * k],
        cos_angle: a.cos(),
        sin_angle: a.sin(),
        elasticity,
        step,
    })
}

fn parse_light(args: &str) -> Result<LightCommand, String> {
    let mut l = LightCommand::default();
    for (c, v) in subcommands(args) {
        let three = || -> Result<[f64; 3], String> {
            if v.len() < 3 {
                Err(format!("`{c}:` needs 3 numbers"))
            } else {
                Ok([v[0], v[1], v[2]])
            }
        };
        match c {
            'O' => {
                l.position = three()?;
                l.directional = false;
            }
            'V' => {
                l.position = three()?;
                l.directional = true;
            }
            'A' => l.ambient = three()?,
            'D' => l.diffuse = three()?,
            'S' => l.specular = three()?,
            'P' => {
                if v.len() < 5 {
                    return Err("`P:` needs 5 numbers (direction, exponent, cutoff)".into());
                }
                l.spot = ([v[0], v[1], v[2]], v[3], v[4]);
            }
            'T' => l.attenuation = three()?,
            other => {
                return Err(format!(
                    "has an unknown part `{other}` (O: V: A: D: S: P: T:); the light is dropped, as in cpfg"
                ));
            }
        }
    }
    Ok(l)
}

fn parse_surface(args: &str, dir: &std::path::Path) -> Result<SurfaceCommand, String> {
    let w: Vec<&str> = args.split_whitespace().collect();
    if w.len() < 3 {
        return Err("needs an id, a file and a scale".into());
    }
    let id = w[0].bytes().next().ok_or("needs an id")?;
    let scale: f64 = w[2]
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite())
        .ok_or_else(|| format!("has a bad scale `{}`", w[2]))?;
    let ints: Vec<u32> = w[3..].iter().map_while(|x| x.parse().ok()).collect();
    // cpfg: one integer after the scale is the texture, two are the subdivisions.
    let (subdivisions, texture) = match ints.as_slice() {
        [] => ((0, 0), None),
        [t] => ((0, 0), Some(*t)),
        [i, j] => ((*i, *j), None),
        [i, j, t, ..] => ((*i, *j), Some(*t)),
    };
    Ok(SurfaceCommand {
        id,
        path: dir.join(w[1]),
        scale: if scale <= 0.0 { 1.0 } else { scale },
        subdivisions,
        texture,
    })
}

fn parse_texture(args: &str, dir: &std::path::Path) -> Result<TextureCommand, String> {
    let mut t = TextureCommand {
        path: PathBuf::new(),
        decal: false,
        per_surface: false,
        aspect_ratio: 1.0,
        tiles: None,
        mapping: None,
        invisible: false,
        linear_magnify: false,
        linear_minify: false,
    };
    let mut file = None;
    let words: Vec<&str> = args.split_whitespace().collect();
    let mut i = 0;
    while i < words.len() {
        let key = words[i].trim_end_matches(':');
        let value = words.get(i + 1).copied().unwrap_or("");
        let mut takes = true;
        match key.chars().next() {
            Some('F') => file = Some(value.to_string()),
            Some('E') => t.decal = value.starts_with('d'),
            Some('S') => {
                t.per_surface = true;
                takes = false;
            }
            Some('I') => {
                t.invisible = true;
                takes = false;
            }
            Some('R') => {
                t.aspect_ratio = value
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite())
                    .ok_or_else(|| format!("`R:` needs a number, not `{value}`"))?;
                t.tiles = None;
            }
            Some('T') => {
                t.tiles = Some(
                    value
                        .parse()
                        .ok()
                        .filter(|x: &f64| x.is_finite())
                        .ok_or_else(|| format!("`T:` needs a number, not `{value}`"))?,
                )
            }
            Some('M') => {
                t.mapping = Some(match value {
                    "s" => TextureMapping::Surface,
                    "a" => TextureMapping::Axis,
                    other => return Err(format!("`M:` is `a` or `s`, not `{other}`")),
                })
            }
            Some('H') => t.linear_magnify = value.starts_with('l'),
            Some('L') => t.linear_minify = value.starts_with('l') || value.starts_with('m'),
            _ => return Err(format!("has an unknown part `{}`", words[i])),
        }
        i += if takes { 2 } else { 1 };
    }
    t.path = dir.join(file.ok_or("needs `F: file`")?);
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(text: &str) -> (ViewSettings, Vec<Diagnostic>) {
        // A folder per call: tests run in parallel.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("sprig-viewset-{}-{call}", std::process::id(),));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("v.v");
        std::fs::write(&p, text).unwrap();
        let v = View::from_file(&p).unwrap();
        ViewSettings::from_view(&v)
    }

    #[test]
    fn non_finite_numbers_and_degenerate_views_are_warned_about() {
        // Each line is ignored with a warning at it; the default stays.
        for line in [
            "viewpoint: nan 0 1",
            "angle increment: 1e999",
            "initial line width: inf polygon",
            "tropism: T: 0 -1 0 A: nan",
            "light: V: 0 -inf 0",
            "light direction: 0 0 0",
            "light: V: 0 0 0",
            "tropism direction: 0 0 0",
            "box: x: nan,1 y: 0,1 z: 0,1",
        ] {
            let (s, w) = settings(&format!("{line}\n"));
            assert_eq!(w.len(), 1, "{line}: {w:?}");
            assert_eq!(s, ViewSettings::default(), "{line}");
        }
        // A camera with no direction or an impossible angle: warned, then the defaults'.
        let (s, w) =
            settings("viewpoint: 1 2 3\nview reference point: 1 2 3\nviewing angle: 180\n");
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(s.viewpoint, [1.0, 2.0, 4.0]);
        assert_eq!(s.viewing_angle, ViewSettings::default().viewing_angle);
        let ([nx, ny, nz], _) = s.view_vectors();
        assert!([nx, ny, nz].iter().all(|x| x.is_finite()));
        // A point light at the origin leaves the light direction as it was.
        let (s, w) = settings("light: O: 0 0 0\n");
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(s.light_direction, ViewSettings::default().light_direction);
    }

    #[test]
    fn cpfg_defaults_and_quirks() {
        let (s, _) = settings("initial line width: 0.1\n");
        assert_eq!(s.line_style, LineStyle::Polygon);
        assert_eq!(s.contour_sides, 8);
        let (s, w) = settings(
            "render mode: shaded\nrender mode: glow\nline style: cylinder\nviewpoint: 4,-5,30\nscale factor: 0.9\n",
        );
        assert_eq!(s.render_mode, RenderMode::Shaded);
        assert_eq!(w.len(), 1);
        assert_eq!(s.line_style, LineStyle::Cylinder);
        let eye = s.eye();
        assert!((eye[0] - 4.444445).abs() < 1e-5 && (eye[2] - 33.333336).abs() < 1e-5);
        let (_, up) = s.view_vectors();
        assert!(
            (up[0] - 0.021542).abs() < 1e-5
                && (up[1] - 0.986627).abs() < 1e-5
                && (up[2] - 0.161566).abs() < 1e-5,
            "{up:?}"
        );
    }

    #[test]
    fn turtle_commands() {
        let (s, w) = settings(
            "angle factor: 8\ninitial scale: 0\nscale multiplier: 1.5\ninitial color: 3000 -4\ncolor increment: 2\npolygonization level: 2\ntropism direction: 0,0,2\ninitial elasticity: 0.25\ntropism: T: 0,2,0 A: 90 E: 0.2 S: 0.1\ntorque: T: 1 0 0 I: 0.5\n",
        );
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(
            (s.angle, s.initial_scale, s.scale_multiplier),
            (45.0, 1.0, 1.5)
        );
        assert_eq!((s.initial_color, s.initial_back_color), (2815, Some(0)));
        assert_eq!((s.color_increment, s.back_color_increment), (2, 2));
        assert_eq!(s.contour_sides, 8);
        assert_eq!(s.old_tropism.direction, [0.0, 0.0, 1.0]);
        assert_eq!(s.old_tropism.elasticity, 0.25);
        assert_eq!(s.movements.len(), 2);
        assert!(!s.movements[0].torque && s.movements[1].torque);
        assert_eq!(s.movements[1].direction, [0.5, 0.0, 0.0]);
        let (s, w) = settings(&"tropism: T: 0 1 0\n".repeat(MAX_MOVEMENTS + 1));
        assert_eq!((s.movements.len(), w.len()), (MAX_MOVEMENTS, 1));
    }

    #[test]
    fn movements() {
        let m = parse_movement("T: 0,2,0 A: 90 E: 0.2 S: 0.1", false).unwrap();
        assert_eq!(m.direction, [0.0, 1.0, 0.0]);
        assert!(m.cos_angle.abs() < 1e-15 && (m.sin_angle - 1.0).abs() < 1e-15);
        assert_eq!((m.elasticity, m.step), (0.2, 0.1));
        let m = parse_movement("T: 0 1 0 I: 3", true).unwrap();
        assert_eq!(m.direction, [0.0, 1.0, 0.0]);
        assert!(parse_movement("E: 1", false).is_err());
        assert!(parse_movement("T: 0 0 0", false).is_err());
    }

    /// Every turtle command with a bad value is warned about once, at its line, and
    /// leaves the default.
    #[test]
    fn a_bad_turtle_line_is_warned_about_once() {
        for line in [
            "contour sides: many",
            "initial color:",
            "color increment: x",
            "initial line width: thin",
            "angle factor: ?",
            "tropism direction: 0 1",
            "tropism: E: 1",
        ] {
            let (s, w) = settings(&format!("{line}\n"));
            assert_eq!(w.len(), 1, "{line}: {w:?}");
            assert_eq!(s, ViewSettings::default(), "{line}");
        }
    }

    #[test]
    fn lights_textures_surfaces_boxes() {
        let (s, w) = settings(
            "light: V: 5,6,10 D 0.5 0.5 0.5\nlight: O:1 2 3\ntexture: F: a.png E: m R: 0.5 T: 1 M: s I:\nsurface: p petal.s 2.75 4 5\nsurface: c calyx.s 2 3\nbox: x: -1,1 y: 0,2 z:-3,3\n",
        );
        assert!(w.is_empty(), "{w:?}");
        assert!(s.lights[0].directional && !s.lights[1].directional);
        assert_eq!(s.lights[0].diffuse, [0.5; 3]);
        let t = &s.textures[0];
        assert_eq!(
            (t.tiles, t.mapping, t.invisible),
            (Some(1.0), Some(TextureMapping::Surface), true)
        );
        assert_eq!(s.surfaces[0].subdivisions, (4, 5));
        assert_eq!(s.surfaces[1].texture, Some(3));
        assert_eq!(s.view_box, Some(([-1.0, 0.0, -3.0], [1.0, 2.0, 3.0])));
    }
}
