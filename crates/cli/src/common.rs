//! What every command that loads a model shares: the model arguments (in `sprig-model`,
//! shared with the viewer) and the exporters' bounds.

pub use sprig_model::command_line::{ModelArgs, SeedArg, print_warnings};

/// Sides of the tubes, discs and spheres of `mesh` and `export` (the exporters' own
/// bounds: fewer is no tube, more no visible difference).
pub const ROUND_SIDES: std::ops::RangeInclusive<i64> = 3..=256;
