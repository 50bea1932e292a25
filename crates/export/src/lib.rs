//! Scene exporters: formats other renderers and modelling tools read, written from the plain
//! [`sprig_scene::Scene`]. OBJ + MTL (the scene's meshes) now; glTF, USD and pbrt come with
//! the exporter issue. (The Mitsuba 3 writer lives in `sprig_render::mitsuba`: it writes the
//! path tracer's prepared scene, not the plain one.)

pub mod obj;

pub use obj::{ObjOptions, write_obj};
