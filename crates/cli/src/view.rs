//! `sprig view`: runs the GPU viewer, the `sprig-view` binary of `sprig-viewer`, found
//! beside `sprig`, with the arguments given. The viewer is its own binary so that building
//! `sprig` does not compile wgpu (the README's first command stays quick).

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(disable_help_flag = true)]
pub struct Args {
    /// The viewer's arguments: MODEL and its options (`sprig view --help` lists them).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    args: Vec<OsString>,
}

/// `sprig-view` beside the running executable.
fn viewer() -> Result<PathBuf, String> {
    let exe = std::env::current_exe()
        .map_err(|e| format!("error: cannot tell where sprig is, to find sprig-view: {e}"))?;
    let path = exe.with_file_name(format!("sprig-view{}", std::env::consts::EXE_SUFFIX));
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!(
            "error: `sprig view` runs the GPU viewer `{}`, which is not built; build it with \
             `cargo build --release -p sprig-viewer` (without --release beside a debug sprig)",
            path.display()
        ))
    }
}

pub fn run(args: Args) -> ExitCode {
    let status = viewer().and_then(|path| {
        std::process::Command::new(&path)
            .args(&args.args)
            .status()
            .map_err(|e| format!("error: cannot run `{}`: {e}", path.display()))
    });
    match status {
        // The viewer's own exit status (it printed its own errors); 1 where a signal ended it.
        Ok(s) => ExitCode::from(s.code().and_then(|c| u8::try_from(c).ok()).unwrap_or(1)),
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
