//! The cpfg L-system language (cpfg manual §2–5, thesis Ch. 2.1 and App. B): an in-process
//! C preprocessor, the parser, productions compiled to bytecode, and a fast derivation engine
//! that reproduces cpfg's strings, random numbers included.
//!
//! ```
//! use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};
//!
//! let text = "Lsystem: 1\nderivation length: 3\nAxiom: a\na --> ba\nb --> a\nendlsystem\n";
//! let lsystem = LSystem::from_source("fig2-1.l", text, &LoadOptions::default())?;
//! let mut derivation = lsystem.derive(DeriveOptions::default())?;
//! let mut strings = vec![derivation.string().to_text()];
//! while derivation.step()? {
//!     // The string after each step, e.g. for an animation.
//!     strings.push(derivation.string().to_text());
//! }
//! assert_eq!(strings, ["a\n", "ba\n", "aba\n", "baaba\n"]);
//! # Ok::<(), sprig_lsystem::Error>(())
//! ```

pub mod cfmt;
pub mod compile;
pub mod derive;
pub mod diag;
pub mod interpret;
pub mod library;
pub mod output;
pub mod preprocess;
pub mod program;
pub mod rng;
pub mod source;
pub mod string;
pub mod syntax;
pub mod vm;

pub use derive::{Derivation, DeriveOptions, Stats};
pub use diag::{Diagnostic, Error, Severity};
pub use interpret::{Interpreter, NullInterpreter};
pub use library::{Library, MaterialColors, NoLibrary};
pub use program::Program;
pub use string::{Module, ModuleString};

use preprocess::{FileLoader, Preprocessed};
use source::{Origin, SourceSet};
use std::path::{Path, PathBuf};

/// Settings for reading an L-system file.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Names defined for the preprocessor (`-D NAME=VALUE`); the model loader adds the
    /// function names of the view file's `function set:` here.
    pub defines: Vec<(String, String)>,
    pub include_dirs: Vec<PathBuf>,
}

/// An L-system file read, preprocessed and compiled, with its warnings.
#[derive(Debug, Clone)]
pub struct LSystem {
    pub program: Program,
    pub path: PathBuf,
    pub sources: SourceSet,
    pub warnings: Vec<Diagnostic>,
    preprocessed: Preprocessed,
}

impl LSystem {
    /// Reads and compiles the L-system file at `path`.
    pub fn from_file(path: &Path, options: &LoadOptions) -> Result<Self, Error> {
        Self::load(path, None, &preprocess::DiskLoader, options)
    }

    /// Compiles L-system text given in memory (`name` is used in messages and to resolve
    /// `#include`s, which are read from disk).
    pub fn from_source(name: &str, text: &str, options: &LoadOptions) -> Result<Self, Error> {
        Self::load(
            Path::new(name),
            Some(text.to_string()),
            &preprocess::DiskLoader,
            options,
        )
    }

    /// Reads with a custom loader (tests, editors with unsaved buffers).
    pub fn load(
        path: &Path,
        text: Option<String>,
        loader: &dyn FileLoader,
        options: &LoadOptions,
    ) -> Result<Self, Error> {
        let mut sources = SourceSet::new();
        let pp_options = preprocess::Options {
            defines: options.defines.clone(),
            include_dirs: options.include_dirs.clone(),
        };
        let pp = match text {
            Some(t) => preprocess::preprocess_text(path, t, loader, &pp_options, &mut sources),
            None => preprocess::preprocess(path, loader, &pp_options, &mut sources),
        };
        let (preprocessed, mut warnings) = pp.map_err(|d| Error::new(d, sources.clone()))?;
        let parsed = syntax::parse(&preprocessed.text);
        let (program, issues) = if parsed.issues.iter().any(|i| !i.warning) {
            (Program::default(), Vec::new())
        } else {
            compile::compile(&parsed)
        };
        let mut errors = Vec::new();
        for issue in parsed.issues.iter().chain(&issues) {
            let mut d = if issue.warning {
                Diagnostic::warning(Some(preprocessed.origin(issue.at)), issue.message.clone())
            } else {
                Diagnostic::error(Some(preprocessed.origin(issue.at)), issue.message.clone())
            }
            .with_len(issue.len);
            if let Some(h) = &issue.help {
                d = d.with_help(h.clone());
            }
            if issue.warning {
                warnings.push(d);
            } else {
                errors.push(d);
            }
        }
        if !errors.is_empty() {
            return Err(Error::new(errors, sources));
        }
        Ok(LSystem {
            program,
            path: path.to_path_buf(),
            sources,
            warnings,
            preprocessed,
        })
    }

    /// The original position of an offset in the preprocessed text.
    pub fn origin(&self, offset: usize) -> Origin {
        self.preprocessed.origin(offset)
    }

    /// Where string literal `i` stands in its file (material modules report errors at
    /// their shader name's literal).
    pub fn string_origin(&self, i: u32) -> Option<Origin> {
        let at = *self.program.code.string_sites.get(i as usize)?;
        Some(self.origin(at as usize))
    }

    /// The preprocessed text (what the parser read).
    pub fn preprocessed_text(&self) -> &str {
        &self.preprocessed.text
    }

    /// Starts a derivation without outside data.
    pub fn derive(&self, options: DeriveOptions) -> Result<Derivation<'_>, Error> {
        Derivation::new(self, options)
    }
}
