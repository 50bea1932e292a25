//! How a render carries light as command-line options (`--max-depth`, `--accel`,
//! `--clamp-indirect`, `--no-texture-filter`): one definition for every command that
//! path-traces, as [`crate::light_args`] is for the lights: `sprig render`, `sprig
//! export`, `sprig animate --engine render` and the viewer's refinement. Behind the `cli`
//! feature (clap).

use crate::RenderSettings;
use crate::accel::Backend;

/// The longest path `--max-depth` allows.
pub const MAX_DEPTH: u32 = 64;

#[derive(clap::Args, Debug, Clone)]
pub struct TransportArgs {
    /// Ray-tracing backend: `bvh` (built in) or `embree` (where Embree was installed
    /// when sprig was built: `sudo apt install libembree-dev`); the default is the
    /// fastest one this build has.
    #[arg(long, value_name = "BACKEND", allow_hyphen_values = true)]
    pub accel: Option<Backend>,
    /// Longest path, in bounces (1 to 64).
    #[arg(long, default_value_t = RenderSettings::default().max_depth, allow_hyphen_values = true)]
    pub max_depth: u32,
    /// Limits the luminance any one sample brings after a bounce: removes fireflies
    /// (e.g. the sun seen through two fuzzy petals) at the price of some bias.
    #[arg(long, value_name = "L", allow_hyphen_values = true)]
    pub clamp_indirect: Option<f32>,
    /// Sample outlines and veins at the point instead of averaging them over each
    /// pixel's footprint (as the thesis did; for comparisons).
    #[arg(long)]
    pub no_texture_filter: bool,
}

impl Default for TransportArgs {
    /// No option given: [`RenderSettings::default`]'s.
    fn default() -> Self {
        TransportArgs {
            accel: None,
            max_depth: RenderSettings::default().max_depth,
            clamp_indirect: None,
            no_texture_filter: false,
        }
    }
}

impl TransportArgs {
    /// `settings` with these options (the depth clamped to 1–[`MAX_DEPTH`]; a clamp out
    /// of range is left for `RenderSettings::validate` to name).
    pub fn apply(&self, settings: RenderSettings) -> RenderSettings {
        RenderSettings {
            max_depth: self.max_depth.clamp(1, MAX_DEPTH),
            accel: self.accel.unwrap_or_default(),
            clamp_indirect: self.clamp_indirect,
            filter_textures: !self.no_texture_filter,
            ..settings
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        transport: TransportArgs,
    }

    #[test]
    fn no_option_gives_the_default_settings() {
        let cli = Cli::try_parse_from(["x"]).expect("parses");
        let s = cli.transport.apply(RenderSettings::default());
        let d = RenderSettings::default();
        assert_eq!(
            (s.max_depth, s.accel, s.clamp_indirect, s.filter_textures),
            (d.max_depth, d.accel, d.clamp_indirect, d.filter_textures)
        );
    }

    #[test]
    fn options_reach_the_settings() {
        let cli = Cli::try_parse_from([
            "x",
            "--max-depth",
            "200",
            "--accel",
            "bvh",
            "--clamp-indirect",
            "4",
            "--no-texture-filter",
        ])
        .expect("parses");
        let s = cli.transport.apply(RenderSettings::default());
        assert_eq!(s.max_depth, MAX_DEPTH);
        assert_eq!(s.accel, Backend::Bvh);
        assert_eq!(s.clamp_indirect, Some(4.0));
        assert!(!s.filter_textures);
        assert!(Cli::try_parse_from(["x", "--accel", "fast"]).is_err());
    }
}
