//! `sprig hair-template`: a template hair from a small L-system (thesis §7.2.2).

use crate::common::{ModelArgs, SeedArg};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
    /// The hair axis file to write (`n`, then `x y z radius_scale` from base to tip),
    /// for the view file's `hair:` command.
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let (model, opts) = args.model.load()?;
    let hair = model.hair_template(opts).map_err(|e| e.render())?;
    if hair.branch_moves > 0 && !args.model.quiet {
        eprintln!(
            "warning: {} moves inside branches are left out: a hair is one axis",
            hair.branch_moves
        );
    }
    if hair.non_finite > 0 && !args.model.quiet {
        eprintln!(
            "warning: {} commands with a parameter that is not a finite number (NaN or infinite) are left out",
            hair.non_finite
        );
    }
    let mut text = Vec::new();
    sprig_companion::write_hair_axis(&hair.axis, &mut text)
        .and_then(|()| std::fs::File::create(&args.output)?.write_all(&text))
        .map_err(|e| format!("error: cannot write `{}`: {e}", args.output.display()))?;
    if !args.model.quiet {
        eprintln!(
            "{}: a hair of {} vertices",
            args.output.display(),
            hair.axis.vertices.len()
        );
    }
    Ok(())
}
