//! `sprig derive`.

use crate::common::{ModelArgs, SeedArg};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
    /// Print the string after the homomorphism (as `cpfg -g -homo -str`).
    #[arg(long)]
    homomorphism: bool,
    /// Print steps, module count, memory and time on stderr.
    #[arg(long)]
    stats: bool,
    /// Write the string to this file instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let t0 = Instant::now();
    let (model, opts) = args.model.load()?;
    let mut d = model.derivation(opts).map_err(|e| e.render())?;
    let derived = d.run();
    if !args.model.quiet {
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
