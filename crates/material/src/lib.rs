//! Materials created by the L-system (thesis Ch. 4, App. B): shader files with shader
//! descriptions for named renderers (`shader_file`), material and sub-material modules
//! bound into shade trees (`bind`), and the material library that stores each node once
//! (`library`). Every renderer backend reads the same trees and says which node types it
//! cannot draw.

pub mod bind;
pub mod color;
pub mod library;
pub mod overrides;
pub mod renderer;
pub mod shade_node;
pub mod shader_file;
pub mod value;

pub use bind::{Arg, Binder, Outcome};
pub use color::{ColorSpace, MaterialColor, Rgb};
pub use library::{MaterialLibrary, Node, NodeId};
pub use overrides::{Override, OverrideError};
pub use renderer::Renderer;
pub use shade_node::{Input, NodeError, ShadeNode};
pub use shader_file::{DEFAULT_SHADERS, ParamDecl, ShaderDescription, ShaderFile};
pub use value::{ParamType, Value};

/// The "create material" function of the thesis's turtle dispatcher (§4.7, Fig. 4.9):
/// what every renderer backend implements to turn a material of the library into its
/// own form (the path tracer's compiled shade tree, the preview's OpenGL material, and
/// later glTF, USD, Mitsuba and pbrt materials). A backend that lacks a node type says so
/// (a warning) rather than dropping it silently.
pub trait CreateMaterial {
    /// The backend's form of a material.
    type Material;
    /// Whose shader descriptions its materials were bound with.
    fn renderer(&self) -> Renderer;
    /// The material rooted at `root` of the library the backend was made with.
    fn create_material(&mut self, root: NodeId) -> Self::Material;
}
