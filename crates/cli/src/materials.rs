//! `sprig materials`: every material the model's material modules create, as shade trees
//! in the layout of the thesis's Fig. 4.8, with how many modules produced each.

use crate::common::{ModelArgs, SeedArg};
use sprig_material::Renderer;
use std::fmt::Write;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    seed: SeedArg,
}

pub fn run(mut args: Args) -> Result<(), String> {
    args.model.seed = args.seed.seed;
    let renderer = args.model.renderer.unwrap_or(Renderer::Sprig);
    let (model, built) = args.model.scene(Renderer::Sprig)?;
    let lib = &built.scene.materials;
    let mut out = String::new();
    if !model.settings.material_modules {
        eprintln!("note: the view file does not turn material modules on (`material modules: on`)");
    }
    let modules: u32 = lib.materials().iter().map(|(_, n)| n).sum();
    let _ = writeln!(
        out,
        "# {} material{} for {renderer} from {modules} material module{} ({} nodes stored)",
        lib.materials().len(),
        if lib.materials().len() == 1 { "" } else { "s" },
        if modules == 1 { "" } else { "s" },
        lib.nodes().len()
    );
    for (root, count) in lib.materials() {
        let _ = writeln!(
            out,
            "\n# {count} material module{}",
            if *count == 1 { "" } else { "s" }
        );
        out.push_str(&lib.print(*root, &format!("material_{}", root.0)));
    }
    // A closed pipe (`| head`) ends the output quietly.
    match std::io::Write::write_all(&mut std::io::stdout().lock(), out.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            return Err(format!("error: cannot write the materials: {e}"));
        }
        _ => {}
    }
    if !args.model.verbose && !built.notes.is_empty() {
        eprintln!(
            "note: {} material module{} skipped for {renderer} (see -v)",
            built.notes.len(),
            if built.notes.len() == 1 {
                " was"
            } else {
                "s were"
            }
        );
    }
    Ok(())
}
