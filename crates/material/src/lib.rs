//! Materials created by the L-system (thesis Ch. 4, App. B): shader files with shader
//! descriptions for named renderers (`shader_file`), material and sub-material modules
//! bound into shade trees (`bind`), and the material library that stores each node once
//! (`library`). Every renderer backend reads the same trees and says which node types it
//! cannot draw.

pub mod bind;
pub mod library;
pub mod renderer;
pub mod shader_file;
pub mod value;

pub use bind::{Arg, Binder, Outcome, TableMaterial};
pub use library::{MaterialLibrary, Node, NodeId};
pub use renderer::Renderer;
pub use shader_file::{DEFAULT_SHADERS, ParamDecl, ShaderDescription, ShaderFile};
pub use value::{ParamType, Value};
