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

/// `text` with its control characters (escape bytes, carriage returns, NUL, …; not tabs
/// or newlines) written as `\u{1b}`, so that bytes from a file cannot drive the terminal
/// a message is printed to.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(is_escaped) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if is_escaped(c) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

fn is_escaped(c: char) -> bool {
    c.is_control() && c != '\t' && c != '\n'
}

#[cfg(test)]
mod escape_tests {
    use super::escape_controls;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(
            escape_controls("a\x1b[31mb\r\0"),
            "a\\u{1b}[31mb\\u{d}\\u{0}"
        );
        assert_eq!(
            escape_controls("tab\tnew\nline é \u{9b}"),
            "tab\tnew\nline é \\u{9b}"
        );
        assert!(matches!(
            escape_controls("plain"),
            std::borrow::Cow::Borrowed(_)
        ));
    }
}
