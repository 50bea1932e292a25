//! `sprig export`: the scene the path tracer renders, for another renderer.

use crate::common::ModelArgs;
use crate::render::{RenderArgs, prepared};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    render: RenderArgs,
    /// The file to write: a Mitsuba 3 scene (`.xml`, meshes as PLY files beside it).
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(mut args: Args) -> Result<(), String> {
    let settings = args.render.settings(None)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .map_err(|e| format!("error: cannot start the worker threads: {e}"))?;
    let p = prepared(&mut args.model, &args.render, &settings, &pool)?;
    match args.output.extension().and_then(|e| e.to_str()) {
        Some("xml") => {
            let warnings = sprig_render::mitsuba::write_mitsuba(&p, &settings, &args.output)
                .map_err(|e| format!("error: {e}"))?;
            if !args.model.quiet {
                for w in warnings {
                    eprintln!("warning: {w}");
                }
                eprintln!("{}: Mitsuba 3 scene", args.output.display());
            }
            Ok(())
        }
        _ => Err(format!(
            "error: `{}`: the format is chosen by the extension; `.xml` writes a Mitsuba 3 scene (use `sprig mesh` for OBJ)",
            args.output.display()
        )),
    }
}
