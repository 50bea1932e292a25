//! A vlab model folder (vlab framework: the `specifications` file names the cpfg command):
//! which L-system and view file it uses, and the companion data — functions, curves — the
//! L-system's expressions read. This is where the language, the view file and the companion
//! files meet; the CLI and the conformance suite load models through it.

mod args;
#[cfg(feature = "clap")]
pub mod command_line;
mod hair;
mod scene;

pub use args::{Colormap, ColormapError, CpfgArgs, MAX_COLORMAP, parse_cpfg_command};
pub use scene::{Built, warnings_report};
pub use sprig_turtle::{GeometrySettings, SurfaceDef};

use sprig_companion::{Curve, Function};
use sprig_lsystem::preprocess::MAX_FILE_BYTES;
use sprig_lsystem::{Derivation, DeriveOptions, Error, LSystem, Library, LoadOptions};
use sprig_material::{Override, OverrideError};
use sprig_scene::{Color, ColorTable};
use sprig_turtle::{Settings, Turtle};
use sprig_view::settings::ViewSettings;
use sprig_view::{FunctionEntry, View};
use std::path::{Path, PathBuf};

/// The files of a model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelFiles {
    pub dir: PathBuf,
    pub lsystem: PathBuf,
    pub view: Option<PathBuf>,
    pub args: CpfgArgs,
}

/// Finds the files of the model at `path`: an L-system file, or a model folder (its
/// `specifications` file names the cpfg command; without one, its single L-system).
pub fn find(path: &Path) -> Result<ModelFiles, Error> {
    if path.is_file() {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let view = sibling_view(path);
        return Ok(ModelFiles {
            dir,
            lsystem: path.to_path_buf(),
            view,
            args: sibling_colors(path),
        });
    }
    if !path.is_dir() {
        // Why not: missing, unreadable (a loop of symbolic links), or neither kind.
        return Err(Error::plain(match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                format!("`{}` does not exist", path.display())
            }
            Err(e) => format!("`{}` cannot be read: {e}", path.display()),
            Ok(_) => format!(
                "`{}` is neither an L-system file nor a model folder (a device or a pipe?)",
                path.display()
            ),
        }));
    }
    let spec = path.join("specifications");
    let spec_text = match sprig_lsystem::preprocess::read_limited(&spec, MAX_FILE_BYTES) {
        Ok(bytes) => Some(String::from_utf8_lossy(&bytes).into_owned()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => {
            return Err(Error::plain(format!(
                "`{}` cannot be read: {e}",
                spec.display()
            )));
        }
    };
    if let Some(text) = spec_text
        && let Some(args) = text.lines().find_map(parse_cpfg_command)
        && let Some(l) = &args.lsystem
    {
        let lsystem = path.join(l);
        if !lsystem.is_file() {
            return Err(Error::plain(format!(
                "{}: the cpfg command names `{l}`, which is not in the folder",
                spec.display()
            )));
        }
        return Ok(ModelFiles {
            dir: path.to_path_buf(),
            lsystem,
            view: args
                .view
                .as_ref()
                .map(|v| path.join(v))
                .filter(|v| v.is_file()),
            args,
        });
    }
    let mut ls: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| Error::plain(format!("cannot read folder `{}`: {e}", path.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "l") && p.file_name().is_some_and(|n| n != "panel.l")
        })
        .collect();
    ls.sort();
    match ls.len() {
        1 => {
            let lsystem = ls.remove(0);
            Ok(ModelFiles {
                dir: path.to_path_buf(),
                view: sibling_view(&lsystem),
                args: sibling_colors(&lsystem),
                lsystem,
            })
        }
        0 => Err(Error::plain(format!(
            "`{}` has no L-system file (`*.l`)",
            path.display()
        ))),
        _ => {
            let names: Vec<String> = ls
                .iter()
                .filter_map(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .collect();
            Err(Error::plain(format!(
                "`{}` has several L-systems ({}) and no `specifications` file saying which to use: name the file",
                path.display(),
                names.join(", ")
            )))
        }
    }
}

/// Without a cpfg command naming them, the colours of a model: `plant.mat` beside
/// `plant.l` (as `-M`), else `plant.map` (as `-m`), else the folder's only `.mat`, else its
/// only `.map`.
fn sibling_colors(lsystem: &Path) -> CpfgArgs {
    let mut args = CpfgArgs::default();
    let only = |ext: &str| -> Option<PathBuf> {
        let dir = lsystem.parent()?;
        let found: Vec<PathBuf> = std::fs::read_dir(if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        })
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
        (found.len() == 1).then(|| found[0].clone())
    };
    let name = |p: PathBuf| PathBuf::from(p.file_name().unwrap_or_default());
    let (mat, map) = (lsystem.with_extension("mat"), lsystem.with_extension("map"));
    if mat.is_file() {
        args.materials = Some(name(mat));
    } else if map.is_file() {
        args.colormaps.push((1, name(map)));
    } else if let Some(m) = only("mat") {
        args.materials = Some(name(m));
    } else if let Some(m) = only("map") {
        args.colormaps.push((1, name(m)));
    }
    args
}

/// `plant.v` beside `plant.l`, else the folder's only view file.
fn sibling_view(lsystem: &Path) -> Option<PathBuf> {
    let same = lsystem.with_extension("v");
    if same.is_file() {
        return Some(same);
    }
    let dir = lsystem.parent()?;
    let views: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "v"))
        .collect();
    (views.len() == 1).then(|| views[0].clone())
}

/// The functions and curves an L-system's expressions use.
#[derive(Debug, Clone, Default)]
pub struct Companions {
    pub functions: Vec<Function>,
    pub curves: Vec<Curve>,
    /// The material table's records as cpfg reads them (0–1 from the file's bytes), for
    /// `ambR(i)` … `coef(i)`.
    pub materials: Vec<sprig_lsystem::MaterialColors>,
}

impl Library for Companions {
    fn func(&self, id: i32, x: f64) -> Option<f64> {
        let i = usize::try_from(id).ok()?.checked_sub(1)?;
        self.functions.get(i).map(|f| f.value(x))
    }

    fn curve(&self, id: i32, t: f64) -> Option<[f64; 3]> {
        let i = usize::try_from(id).ok()?.checked_sub(1)?;
        self.curves.get(i).map(|c| c.at_length(t))
    }

    fn curve_length(&self, id: i32) -> Option<f64> {
        let i = usize::try_from(id).ok()?.checked_sub(1)?;
        self.curves.get(i).map(Curve::length)
    }

    fn material(&self, index: i32) -> Option<sprig_lsystem::MaterialColors> {
        self.materials.get(usize::try_from(index).ok()?).copied()
    }
}

/// A loaded model: its L-system compiled, its view file read, its companion data loaded.
#[derive(Debug, Clone)]
pub struct Model {
    pub files: ModelFiles,
    pub view: Option<View>,
    pub lsystem: LSystem,
    pub companions: Companions,
    /// The turtle's settings, taken from `settings` (angle, scale, colours, tropisms).
    pub turtle: Settings,
    /// The view file's settings (camera, lights, rendering, geometry commands).
    pub settings: ViewSettings,
    /// Contours, surfaces and texture rules for the scene builder.
    pub geometry: GeometrySettings,
    /// Colours by absolute index (`-m`/`-M`) and the background.
    pub colors: ColorTable,
    pub background: Color,
    /// The view file's background scenes.
    pub backgrounds: Vec<sprig_view::background::BackgroundScene>,
    /// Values every material node of a shader takes (see [`Model::set_overrides`]).
    overrides: Vec<Override>,
    /// Warnings of typing the view file's settings (at their lines).
    settings_warnings: Vec<sprig_lsystem::Diagnostic>,
    load_warnings: Vec<Warning>,
}

/// A problem of loading a model that does not stop it.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// A diagnostic of the view file, the L-system or a background scene, rendered with
    /// its place, severity, source line and caret.
    Diagnostic(String),
    /// A plain message (a companion file missing or unreadable), with no severity: front
    /// ends add theirs (`warning: `).
    Message(String),
}

impl Warning {
    /// The text: the rendered diagnostic, or the message.
    pub fn text(&self) -> &str {
        match self {
            Warning::Diagnostic(t) | Warning::Message(t) => t,
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.text())
    }
}

/// Overrides that [`Model::set_overrides`] refused.
#[derive(Debug, thiserror::Error)]
pub enum SetOverridesError {
    /// The shader descriptions could not be read.
    #[error(transparent)]
    Shaders(Error),
    /// An override does not suit the shader descriptions.
    #[error("`{0}`: {1}")]
    Invalid(Box<Override>, #[source] OverrideError),
}

impl Model {
    /// Every file the model reads as its view file and options name them: the
    /// L-system and view files, functions and function sets, curves, contours, surfaces,
    /// textures, background scenes, the shader file, hair templates, colormaps and the
    /// material table (what a viewer watches for saves). Paths as resolved for reading.
    pub fn files_read(&self) -> Vec<PathBuf> {
        let mut files = vec![self.files.lsystem.clone()];
        files.extend(self.files.view.clone());
        if let Some(v) = &self.view {
            for f in &v.functions {
                files.push(match f {
                    sprig_view::FunctionEntry::File { path, .. } => path.clone(),
                    sprig_view::FunctionEntry::Set(path) => path.clone(),
                });
            }
            files.extend(v.curves.iter().map(|(p, _)| p.clone()));
        }
        let s = &self.settings;
        files.extend(s.contours.iter().map(|c| c.path.clone()));
        files.extend(s.surfaces.iter().map(|c| c.path.clone()));
        files.extend(s.textures.iter().map(|c| c.path.clone()));
        files.extend(s.background_scenes.iter().cloned());
        files.extend(s.shader.clone());
        files.extend(s.hairs.iter().map(|(p, _)| p.clone()));
        let args = &self.files.args;
        files.extend(args.colormaps.iter().map(|(_, p)| self.files.dir.join(p)));
        files.extend(args.materials.iter().map(|p| self.files.dir.join(p)));
        files.dedup();
        files
    }

    /// Loads a model; `view` overrides the view file the model names.
    pub fn load(files: ModelFiles, view: Option<&Path>) -> Result<Model, Error> {
        let mut files = files;
        if let Some(v) = view {
            files.view = Some(v.to_path_buf());
        }
        let view = files.view.as_deref().map(View::from_file).transpose()?;
        let mut companions = Companions::default();
        let mut defines = Vec::new();
        if let Some(v) = &view {
            for entry in &v.functions {
                match entry {
                    FunctionEntry::File { path, samples } => {
                        companions.functions.push(
                            sprig_companion::read_function(path, *samples)
                                .map_err(|e| Error::plain(e.to_string()))?,
                        );
                    }
                    FunctionEntry::Set(path) => {
                        let set = sprig_companion::read_function_set(path)
                            .map_err(|e| Error::plain(e.to_string()))?;
                        companions.functions.extend(set);
                    }
                }
            }
            if v.function_names {
                for (i, f) in companions.functions.iter().enumerate() {
                    let name = f.name.rsplit_once('.').map_or(f.name.as_str(), |(n, _)| n);
                    if is_identifier(name) {
                        defines.push((name.to_string(), (i + 1).to_string()));
                    }
                }
            }
            for (path, samples) in &v.curves {
                companions.curves.push(
                    sprig_companion::read_curve(path, *samples)
                        .map_err(|e| Error::plain(e.to_string()))?,
                );
            }
        }
        let lsystem = LSystem::from_file(
            &files.lsystem,
            &LoadOptions {
                defines,
                ..LoadOptions::default()
            },
        )?;
        // The view file is typed once; the turtle takes its part of the typed settings, so
        // each bad line is warned about once.
        let (settings, settings_warnings) = view
            .as_ref()
            .map(ViewSettings::from_view)
            .unwrap_or_default();
        let mut turtle = Settings::from(&settings);
        let mut plain = Vec::new();
        if let (Some(v), None) = (&files.args.view, &files.view) {
            plain.push(format!(
                "{}: the cpfg command names the view file `{v}`, which is not in the folder; \
                 the view file's defaults are used",
                files.dir.join("specifications").display()
            ));
        }
        let geometry = scene::geometry(&settings, &mut plain)?;
        turtle.surface_ends = geometry
            .surfaces
            .iter()
            .map(|s| (s.id, s.surface.end_vector(s.size)))
            .collect();
        let (colors, mut background) = scene::colors(&files.dir, &files.args, &mut plain)?;
        if let Some(c) = settings.background_color {
            background = c.map(|x| x as f32);
        }
        companions.materials = scene::raw_materials(&files.dir, &files.args);
        let mut geometry = geometry;
        geometry.patch_colors = colors.colormap;
        geometry.functions = companions.functions.clone();
        let mut load_warnings: Vec<Warning> = plain.into_iter().map(Warning::Message).collect();
        let backgrounds = scene::backgrounds(&settings, &mut load_warnings)?;
        Ok(Model {
            files,
            view,
            lsystem,
            companions,
            turtle,
            settings,
            geometry,
            colors,
            background,
            backgrounds,
            overrides: Vec::new(),
            settings_warnings,
            load_warnings,
        })
    }

    /// Finds and loads the model at `path`.
    pub fn open(path: &Path, view: Option<&Path>) -> Result<Model, Error> {
        Self::load(find(path)?, view)
    }

    /// Derivation settings from the view file: the final interpretation pass runs when the
    /// view file has no `box:` (as in cpfg), `%` stops interpretation when asked, and
    /// `fopen` works in the model's folder.
    pub fn derive_options(&self) -> DeriveOptions {
        DeriveOptions {
            final_pass: !self.view.as_ref().is_some_and(|v| v.has_box),
            interpret_past_cut: self.view.as_ref().is_none_or(|v| v.interpret_past_cut),
            model_dir: Some(self.files.dir.clone()),
            ..DeriveOptions::default()
        }
    }

    /// Starts a derivation of the model: its functions and curves for expressions, and a
    /// turtle (with the view file's settings) for query modules.
    pub fn derivation(&self, options: DeriveOptions) -> Result<Derivation<'_>, Error> {
        Derivation::with(
            &self.lsystem,
            options,
            &self.companions,
            Box::new(Turtle::new(self.turtle.clone())),
        )
    }

    /// All warnings of loading: view file, companion files and L-system.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        if let Some(v) = &self.view {
            out.extend(
                v.warnings
                    .iter()
                    .map(|d| Warning::Diagnostic(d.render(&v.sources))),
            );
            out.extend(
                self.settings_warnings
                    .iter()
                    .map(|d| Warning::Diagnostic(d.render(&v.sources))),
            );
        }
        out.extend(self.load_warnings.iter().cloned());
        out.extend(
            self.lsystem
                .warnings
                .iter()
                .map(|d| Warning::Diagnostic(d.render(&self.lsystem.sources))),
        );
        out
    }

    /// Values every material node of a shader takes, whatever its module gave, for the
    /// scenes built after (e.g. `leaf_bdf.cone_angle=0` from text). They apply only where
    /// the view file turns material modules on; then they are checked against the
    /// model's shader descriptions here.
    pub fn set_overrides(&mut self, overrides: Vec<Override>) -> Result<(), SetOverridesError> {
        self.overrides = if self.settings.material_modules && !overrides.is_empty() {
            let shaders = self.shaders().map_err(SetOverridesError::Shaders)?;
            overrides
                .into_iter()
                .map(|o| {
                    o.check(&shaders)
                        .map_err(|e| SetOverridesError::Invalid(Box::new(o), e))
                })
                .collect::<Result<_, _>>()?
        } else {
            overrides
        };
        Ok(())
    }

    /// The overrides [`Model::set_overrides`] set.
    pub fn overrides(&self) -> &[Override] {
        &self.overrides
    }
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}
