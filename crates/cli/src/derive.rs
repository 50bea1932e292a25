//! `sprig derive`.

use sprig_model::Model;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// An L-system file (`.l`) or a model folder (its `specifications` file names the files).
    path: PathBuf,
    /// The view file (its `function set:` and other settings matter to derivation).
    #[arg(long)]
    view: Option<PathBuf>,
    /// Number of derivation steps (instead of the file's `derivation length:`).
    #[arg(short = 'n', long = "steps")]
    steps: Option<u32>,
    /// Seed for stochastic productions (instead of the file's `seed:`) and for `ran()` and
    /// the other random functions (as if the L-system began with `srand(N)`).
    #[arg(long)]
    seed: Option<i64>,
    /// Print the string after the homomorphism (as `cpfg -g -homo -str`).
    #[arg(long)]
    homomorphism: bool,
    /// Print steps, module count, memory and time on stderr.
    #[arg(long)]
    stats: bool,
    /// Stop with an error when the string would hold more modules than this.
    #[arg(long, default_value_t = 500_000_000)]
    max_modules: usize,
    /// Stop with an error when the string would need more memory than this (e.g. 512M, 4G).
    #[arg(long, default_value = "4G", value_parser = parse_size)]
    max_memory: usize,
    /// Write the string to this file instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Do not print warnings.
    #[arg(short, long)]
    quiet: bool,
}

fn parse_size(s: &str) -> Result<usize, String> {
    let s = s.trim();
    let (num, mult) = match s.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&s[..s.len() - 1], 1usize << 10),
        Some('M') => (&s[..s.len() - 1], 1 << 20),
        Some('G') => (&s[..s.len() - 1], 1 << 30),
        _ => (s, 1),
    };
    let n: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size (use e.g. 512M or 4G)"))?;
    Ok((n * mult as f64) as usize)
}

pub fn run(args: Args) -> Result<(), String> {
    let t0 = Instant::now();
    let model = Model::open(&args.path, args.view.as_deref()).map_err(|e| e.render())?;
    if !args.quiet {
        for w in model.warnings() {
            eprint!("{w}");
        }
    }
    let mut opts = model.derive_options();
    opts.steps = args.steps;
    opts.seed = args.seed;
    opts.max_modules = args.max_modules;
    opts.max_bytes = args.max_memory / 2;
    let mut d = model.derivation(opts).map_err(|e| e.render())?;
    let derived = d.run();
    if !args.quiet {
        for w in d.warnings() {
            eprint!("{}", w.render(&model.lsystem.sources));
        }
    }
    derived.map_err(|e| e.render())?;
    let derive_time = t0.elapsed();
    let homomorphism = if args.homomorphism {
        Some(d.homomorphism_string().map_err(|e| e.render())?)
    } else {
        None
    };
    let (bytes, modules) = match &homomorphism {
        Some(h) => (h.bytes(), h.len()),
        None => (d.bytes(), d.module_count()),
    };
    let written = match &args.output {
        Some(path) => std::fs::File::create(path).and_then(|f| write_string(bytes, f)),
        None => write_string(bytes, std::io::stdout().lock()),
    };
    written.map_err(|e| match &args.output {
        Some(path) => format!("error: cannot write `{}`: {e}", path.display()),
        None => format!("error: cannot write the string: {e}"),
    })?;
    if args.stats {
        let s = d.stats();
        eprintln!(
            "{} steps, {} modules, {:.1} MB, derived in {:.3} s ({:.1} M modules/s produced), {:.3} s in all",
            s.steps,
            modules,
            s.bytes as f64 / 1e6,
            s.time.as_secs_f64(),
            s.modules_produced as f64 / s.time.as_secs_f64().max(1e-9) / 1e6,
            t0.elapsed().as_secs_f64().max(derive_time.as_secs_f64())
        );
    }
    Ok(())
}

fn write_string(bytes: &[u8], to: impl Write) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::with_capacity(1 << 16, to);
    sprig_lsystem::output::write_bytes(bytes, &mut out)?;
    out.flush()
}
