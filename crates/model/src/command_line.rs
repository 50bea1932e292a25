//! The command-line arguments every program that loads a model shares (`sprig`'s commands
//! and the viewer `sprig-view`): the model path and view file, colormaps and material
//! tables, derivation options, limits, `--set`, warnings; and loading the model with them.
//! Behind the `clap` feature, so that the library itself needs no argument parser.

use crate::{Built, Colormap, Model, SetOverridesError, Warning};
use sprig_lsystem::DeriveOptions;
use sprig_material::Override;
use std::path::PathBuf;

#[derive(clap::Args, Clone, Debug)]
pub struct ModelArgs {
    /// An L-system file (`.l`) or a model folder (its `specifications` file names the files).
    pub path: PathBuf,
    /// The view file (instead of the one the model names).
    #[arg(long)]
    pub view: Option<PathBuf>,
    /// A colormap (cpfg's `-m`): colour indices select its 256 colours. Repeat as
    /// `-m 2=FILE` for further maps.
    #[arg(short = 'm', long = "colormap", value_name = "[N=]FILE")]
    pub colormaps: Vec<Colormap>,
    /// A material table (cpfg's `-M`): colour indices select materials.
    #[arg(short = 'M', long = "materials", value_name = "FILE")]
    pub materials: Option<PathBuf>,
    /// Number of derivation steps (instead of the file's `derivation length:`).
    #[arg(short = 'n', long = "steps", allow_hyphen_values = true)]
    pub steps: Option<u32>,
    /// The L-system's seed (each command names its own option for it).
    #[arg(skip)]
    pub seed: Option<i64>,
    /// Stop with an error when the string would hold more modules than this.
    #[arg(long, default_value_t = 500_000_000, allow_hyphen_values = true)]
    pub max_modules: usize,
    /// Stop with an error when the string would need more memory than this (e.g. 512M, 4G).
    #[arg(long, default_value = "4G", value_parser = parse_size, allow_hyphen_values = true)]
    pub max_memory: usize,
    /// Do not print warnings.
    #[arg(short, long)]
    pub quiet: bool,
    /// Also print notes (material modules skipped for the target renderer).
    #[arg(short, long)]
    pub verbose: bool,
    /// Whose shader descriptions material modules use (SPRIG, OPENGL, GLTF, USD,
    /// MITSUBA, PBRT; DALI, RIB, RAYSHADE for thesis files); default: the backend run.
    #[arg(long, value_name = "NAME", allow_hyphen_values = true)]
    pub renderer: Option<sprig_material::Renderer>,
    /// A value every material node of a shader takes, whatever its module gave, e.g.
    /// `--set leaf_bdf.cone_angle=0` (repeatable; colours as R,G,B).
    #[arg(long = "set", value_name = "SHADER.PARAM=VALUE")]
    pub set: Vec<Override>,
}

/// `--seed` of the commands that derive: the L-system's seed.
#[derive(clap::Args, Clone, Debug)]
pub struct SeedArg {
    /// Seed for stochastic productions (instead of the file's `seed:`) and for `ran()` and
    /// the other random functions (as if the L-system began with `srand(N)`).
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<i64>,
}

/// A built scene's warnings: the derivation's (rendered with their snippets), then the
/// scene's plain messages.
pub fn print_warnings(derivation: &[String], plain: &[String]) {
    eprint!("{}", crate::warnings_report(derivation, plain));
}

pub fn parse_size(s: &str) -> Result<usize, String> {
    let s = s.trim();
    let (num, mult) = match s.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&s[..s.len() - 1], 1usize << 10),
        Some('M') => (&s[..s.len() - 1], 1 << 20),
        Some('G') => (&s[..s.len() - 1], 1 << 30),
        _ => (s, 1),
    };
    let n: f64 = num
        .parse()
        .ok()
        .filter(|n: &f64| n.is_finite() && *n > 0.0)
        .ok_or_else(|| format!("`{s}` is not a size above 0 (use e.g. 512M or 4G)"))?;
    let bytes = n * mult as f64;
    if bytes >= usize::MAX as f64 {
        return Err(format!("`{s}` is more than this machine can address"));
    }
    Ok(bytes as usize)
}

impl ModelArgs {
    /// Loads the model (printing its warnings unless quiet) and the derivation options.
    pub fn load(&self) -> Result<(Model, DeriveOptions), String> {
        let mut files = crate::find(&self.path).map_err(|e| e.render())?;
        let cwd = std::env::current_dir().unwrap_or_default();
        files
            .args
            .replace_colors(&self.colormaps, self.materials.as_deref(), &cwd);
        let mut model = Model::load(files, self.view.as_deref()).map_err(|e| e.render())?;
        if !self.quiet {
            for w in model.warnings() {
                match w {
                    Warning::Diagnostic(d) => {
                        eprint!("{d}");
                        if !d.ends_with('\n') {
                            eprintln!();
                        }
                    }
                    Warning::Message(m) => eprintln!("warning: {m}"),
                }
            }
        }
        model.set_overrides(self.set.clone()).map_err(|e| match e {
            SetOverridesError::Shaders(e) => e.render(),
            SetOverridesError::Invalid(o, e) => format!("error: `--set {o}`: {e}"),
        })?;
        let mut opts = model.derive_options();
        opts.steps = self.steps;
        opts.seed = self.seed;
        opts.max_modules = self.max_modules;
        opts.max_bytes = self.max_memory / 2;
        Ok((model, opts))
    }

    /// Loads, derives and interprets the model into a scene, its material modules bound
    /// for `--renderer` or else `backend`.
    pub fn scene(&self, backend: sprig_material::Renderer) -> Result<(Model, Built), String> {
        let (model, opts) = self.load()?;
        let built = model
            .scene_for(opts, self.renderer.unwrap_or(backend))
            .map_err(|e| e.render())?;
        if !self.quiet {
            print_warnings(&built.derivation_warnings, &built.warnings);
            if !self.set.is_empty() && !model.settings.material_modules {
                eprintln!(
                    "warning: --set has no effect: the view file does not turn material modules on (`material modules: on`)"
                );
            }
        }
        if self.verbose {
            for n in &built.notes {
                eprintln!("note: {n}");
            }
        }
        Ok((model, built))
    }
}
