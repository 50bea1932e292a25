//! `sprig`: grows plants from cpfg L-system models. A thin layer over the library crates.

mod animate;
mod common;
mod derive;
mod export;
mod hair_template;
mod materials;
mod merge;
mod mesh;
mod preview;
mod render;
mod venation;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "sprig", version, about = "Grow plants from cpfg L-systems", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Derive an L-system and print the string in cpfg's text format (as `cpfg -g -str`).
    Derive(derive::Args),
    /// Build the model's scene and write it as OBJ + MTL (uv, normals, colours).
    Mesh(mesh::Args),
    /// Build the model's scene and draw it with the software rasterizer into a PNG.
    Preview(preview::Args),
    /// Build the model's scene and render it with the path tracer (sun, sky, global
    /// illumination) into a PNG and optionally an EXR.
    Render(Box<render::Args>),
    /// Draw a growth animation: the frames an animation file (cpfg's `-a`) picks, one
    /// image each, with the preview or the path tracer.
    Animate(Box<animate::Args>),
    /// Write the scene for another renderer or tool (glTF, OpenUSD, OBJ, Mitsuba 3).
    Export(Box<export::Args>),
    /// Join the OpenEXR parts of one render (`render --tile K/N`, or renders with other
    /// seeds) into one image, weighted by samples.
    Merge(merge::Args),
    /// Print the materials the model's material modules create, as shade trees.
    Materials(materials::Args),
    /// Write the turtle path of a small hair L-system as a hair axis file (thesis §7.2.2)
    /// for the view file's `hair:` command.
    HairTemplate(Box<hair_template::Args>),
    /// Grow a leaf venation pattern (Runions et al. 2005) on a blade and write its
    /// textures (vein mask, colour, bump, specular), a picture and its graph.
    Venation(Box<venation::Args>),
    /// Draw the model on the GPU (`sprig-view`, built apart: `cargo build --release -p
    /// sprig-viewer`); `--screenshot FILE.png` draws one frame offscreen.
    View(view::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Derive(args) => derive::run(args),
        Command::Mesh(args) => mesh::run(args),
        Command::Preview(args) => preview::run(args),
        Command::Render(args) => render::run(*args),
        Command::Export(args) => export::run(*args),
        Command::Animate(args) => animate::run(*args),
        Command::Materials(args) => materials::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Venation(args) => venation::run(*args),
        Command::HairTemplate(args) => hair_template::run(*args),
        Command::View(args) => return view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprint!("{message}");
            if !message.ends_with('\n') {
                eprintln!();
            }
            ExitCode::FAILURE
        }
    }
}
