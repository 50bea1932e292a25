//! Scene exporters: formats other renderers and modelling tools read. OBJ + MTL (the
//! scene's meshes) and Mitsuba 3 (what the path tracer renders, for comparisons); glTF, USD
//! and pbrt come with the exporter issue.

pub mod mitsuba;
pub mod obj;

pub use obj::{ObjOptions, write_obj};
