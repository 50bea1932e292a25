//! The cpfg view file (cpfg manual §8.1, thesis App. B): drawing, viewing and rendering
//! settings and the names of companion files. The file goes through the C preprocessor
//! first, as in cpfg; then each line is a command `name: arguments`.
//!
//! This crate reads every command and keeps it, interprets those that derivation needs
//! (functions, curves, `box:`, `interpretation past %:`) and warns, with file and line,
//! about commands it does not know; [`ViewSettings`] types the rest (turtle, geometry,
//! camera, lights), and it is the only reader of command names: the turtle and the model
//! take the typed values.

pub mod background;
pub mod settings;

pub use settings::{
    LightCommand, LineStyle, MAX_MOVEMENTS, Movement, OldTropism, Projection, RenderMode,
    TextureCommand, TextureMapping, ViewSettings,
};

use sprig_lsystem::diag::{Diagnostic, Error};
use sprig_lsystem::preprocess::{self, DiskLoader, FileLoader, Preprocessed};
use sprig_lsystem::source::{Origin, SourceSet};
use std::path::{Path, PathBuf};

/// One command line of the view file.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// The name before the first `:`, lower case, single spaces.
    pub name: String,
    /// The text after the `:`.
    pub args: String,
    pub origin: Origin,
}

/// Where functions come from, in `func(id, x)` order (ids from 1).
#[derive(Debug, Clone, PartialEq)]
pub enum FunctionEntry {
    /// `function: FILE [N]`: one function.
    File {
        path: PathBuf,
        samples: Option<usize>,
    },
    /// `function set: FILE`: all functions of a gallery.
    Set(PathBuf),
}

/// A parsed view file.
#[derive(Debug, Clone, Default)]
pub struct View {
    pub path: PathBuf,
    pub commands: Vec<Command>,
    /// `function:` and `function set:` entries; a `function set:` clears those before it.
    pub functions: Vec<FunctionEntry>,
    /// The last function command was `function set:`: cpfg then defines the gallery's
    /// function names for the L-system's preprocessor.
    pub function_names: bool,
    /// `curve: FILE [N]` entries (for `curveX` …).
    pub curves: Vec<(PathBuf, usize)>,
    /// The view file has a `box:` command (then cpfg does not interpret the final string
    /// before writing it).
    pub has_box: bool,
    /// `interpretation past %:` (default on).
    pub interpret_past_cut: bool,
    pub sources: SourceSet,
    pub warnings: Vec<Diagnostic>,
}

/// Commands of cpfg's view file, the thesis's additions, and old ones still met in models.
const KNOWN: &[&str] = &[
    "angle increment",
    "angle factor",
    "initial color",
    "color increment",
    "initial line width",
    "line width increment",
    "initial scale",
    "scale multiplier",
    "interpretation past %",
    "viewpoint",
    "view reference point",
    "twist",
    "projection",
    "viewing angle",
    "front distance",
    "back distance",
    "scale factor",
    "box",
    "min zoom",
    "max zoom",
    "generate on view change",
    "light direction",
    "diffuse reflection",
    "surface ambient",
    "surface diffuse",
    "light",
    "render mode",
    "shadow map",
    "z buffer",
    "antialiasing",
    "concave polygons",
    "background scene",
    "line style",
    "tapered lines",
    "line",
    "contour",
    "contour sides",
    "twist of cylinders",
    "surface",
    "tsurface",
    "function",
    "function set",
    "curve",
    "texture",
    "tropism",
    "torque",
    "font",
    "shade mode",
    "polygonization level",
    "tropism direction",
    "initial elasticity",
    "elasticity increment",
    "ambient light",
    "background color",
    "cue range",
    "interpretation step",
    "environment display",
    "blob",
    "material modules",
    "shader",
    "hair",
    "stationary lights",
    "rayshade scale",
    "rayshade objects",
    "corrected rotation",
];

impl View {
    /// Reads and preprocesses a view file.
    pub fn from_file(path: &Path) -> Result<View, Error> {
        let mut sources = SourceSet::new();
        let pp = preprocess::preprocess(
            path,
            &DiskLoader,
            &preprocess::Options::default(),
            &mut sources,
        );
        View::from_preprocessed(path, pp, sources)
    }

    /// Preprocesses and reads `text` as the view file `path`, its `#include`s read with
    /// `loader` (tests and fuzzing give an in-memory one).
    pub fn from_source(path: &Path, text: &str, loader: &dyn FileLoader) -> Result<View, Error> {
        let (pp, sources) = preprocess_source(path, text, loader);
        View::from_preprocessed(path, pp, sources)
    }

    fn from_preprocessed(
        path: &Path,
        pp: Result<(Preprocessed, Vec<Diagnostic>), Vec<Diagnostic>>,
        sources: SourceSet,
    ) -> Result<View, Error> {
        let (pp, mut warnings) = pp.map_err(|d| Error::new(d, sources.clone()))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut view = View {
            path: path.to_path_buf(),
            interpret_past_cut: true,
            ..View::default()
        };
        let mut offset = 0;
        for line in pp.text.split_inclusive('\n') {
            let start = offset;
            offset += line.len();
            let text = line.trim();
            if text.is_empty() {
                continue;
            }
            let lead = line.len() - line.trim_start().len();
            let origin = pp.origin(start + lead);
            let Some((name, args)) = text.split_once(':') else {
                warnings.push(
                    Diagnostic::warning(
                        Some(origin),
                        format!("view file line `{text}` is not a `command: value` line; ignored"),
                    )
                    .with_len(text.len()),
                );
                continue;
            };
            let name = name
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
                .to_lowercase();
            let args = args.trim().to_string();
            if !KNOWN.contains(&name.as_str()) {
                warnings.push(
                    Diagnostic::warning(
                        Some(origin),
                        format!("unknown view file command `{name}:`; ignored"),
                    )
                    .with_len(name.len()),
                );
            }
            view.interpret(&name, &args, &dir, origin, &mut warnings);
            view.commands.push(Command { name, args, origin });
        }
        view.sources = sources;
        view.warnings = warnings;
        Ok(view)
    }

    fn interpret(
        &mut self,
        name: &str,
        args: &str,
        dir: &Path,
        origin: Origin,
        warnings: &mut Vec<Diagnostic>,
    ) {
        let words: Vec<&str> = args.split_whitespace().collect();
        match name {
            "function" => match words.first() {
                Some(file) => {
                    let samples = words.get(1).and_then(|n| n.parse().ok());
                    self.functions.push(FunctionEntry::File {
                        path: dir.join(file),
                        samples,
                    });
                    self.function_names = false;
                }
                None => warnings.push(Diagnostic::warning(
                    Some(origin),
                    "`function:` needs a file name",
                )),
            },
            "function set" => match words.first() {
                Some(file) => {
                    self.functions.clear();
                    self.functions.push(FunctionEntry::Set(dir.join(file)));
                    self.function_names = true;
                }
                None => warnings.push(Diagnostic::warning(
                    Some(origin),
                    "`function set:` needs a file name",
                )),
            },
            "curve" => match words.first() {
                Some(file) => {
                    let samples = words.get(1).and_then(|n| n.parse().ok()).unwrap_or(100);
                    self.curves.push((dir.join(file), samples));
                }
                None => warnings.push(Diagnostic::warning(
                    Some(origin),
                    "`curve:` needs a file name",
                )),
            },
            "box" => self.has_box = true,
            "interpretation past %" => {
                self.interpret_past_cut =
                    !words.first().is_some_and(|w| w.eq_ignore_ascii_case("off"))
            }
            _ => {}
        }
    }

    /// The last command called `name`, if any.
    pub fn get(&self, name: &str) -> Option<&Command> {
        self.commands.iter().rev().find(|c| c.name == name)
    }
}

/// The preprocessor's text and warnings, or its errors.
pub(crate) type PreprocessResult = Result<(Preprocessed, Vec<Diagnostic>), Vec<Diagnostic>>;

/// What the preprocessor makes of `text` as the file `path` (view files and background
/// scenes given as text), with the sources its diagnostics refer to.
pub(crate) fn preprocess_source(
    path: &Path,
    text: &str,
    loader: &dyn FileLoader,
) -> (PreprocessResult, SourceSet) {
    let mut sources = SourceSet::new();
    let pp = preprocess::preprocess_text(
        path,
        text.to_string(),
        loader,
        &preprocess::Options::default(),
        &mut sources,
    );
    (pp, sources)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_commands_functions_and_warns() {
        let dir = std::env::temp_dir().join(format!("sprig-view-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.v");
        std::fs::write(&path, "/* comment */\nangle factor: 12\nfunction: a.func 100\nfunction set: f.fset\nbox: x: 0,1 y: 0,1\ninterpretation past %: off\nfrobnicate: 3\n").unwrap();
        let v = View::from_file(&path).unwrap();
        assert_eq!(v.get("angle factor").unwrap().args, "12");
        assert_eq!(v.functions, [FunctionEntry::Set(dir.join("f.fset"))]);
        assert!(v.function_names);
        assert!(v.has_box && !v.interpret_past_cut);
        assert_eq!(v.warnings.len(), 1);
        let text = v.warnings[0].headline(&v.sources);
        assert!(
            text.contains("a.v:7:1") && text.contains("frobnicate"),
            "{text}"
        );
    }
}

#[cfg(test)]
mod message_tests {
    use super::*;
    use sprig_lsystem::preprocess::MemoryLoader;

    #[test]
    fn an_unterminated_comment_is_an_error_at_its_start() {
        let e = View::from_source(
            Path::new("a.v"),
            "angle factor: 12\n  /* the rest\nviewpoint: 0,0,1\n",
            &MemoryLoader::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.v:2:3: error: unterminated comment: this `/*` has no closing `*/`"
        );
        let e = background::parse_background(
            Path::new("b.dat"),
            "sphere 1\n/* a comment that never ends\n",
            &MemoryLoader::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "b.dat:2:1: error: unterminated comment: this `/*` has no closing `*/`"
        );
    }

    #[test]
    fn control_characters_in_warnings_are_escaped() {
        let v = View::from_source(
            Path::new("a.v"),
            "frob\x1b[2Jnicate: 3\n",
            &MemoryLoader::default(),
        )
        .unwrap();
        let text = v.warnings[0].render(&v.sources);
        assert!(text.contains("frob\\u{1b}[2jnicate"), "{text}");
        assert!(!text.contains('\x1b'), "{text:?}");
    }
}
