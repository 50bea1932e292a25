//! Scene exporters: formats other renderers and modelling tools read. OBJ + MTL now;
//! glTF, USD, Mitsuba and pbrt come with the exporter issue.

pub mod obj;

pub use obj::{ObjOptions, write_obj};
