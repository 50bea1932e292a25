//! Scene exporters: formats other renderers and modelling tools read, written from the plain
//! [`sprig_scene::Scene`] (thesis Fig. 4.9: one L-system, several renderers). OBJ + MTL, glTF 2.0
//! and OpenUSD text, chosen by the output's extension ([`Format::of`]). (The Mitsuba 3 writer
//! lives in `sprig_render::mitsuba`: it writes the path tracer's prepared scene, not the
//! plain one.)

pub mod gltf;
pub mod obj;
pub mod pbr;
mod png;
mod surfaces;
pub mod usd;

pub use gltf::{GltfOptions, HairStyle, Metadata, Written, write_gltf};
pub use obj::{ObjOptions, write_obj};
pub use usd::{UsdOptions, write_usda, write_usdz};

use std::path::Path;

/// Bakes materials that vary over texture space (outlines, veins, venation, image
/// textures, blends of them) into images: the path tracer's shading does
/// (`sprig_render::bake`), which this crate does not depend on.
pub trait Baker {
    /// Whether the material rooted at `root` varies over texture space.
    fn varies(&self, root: u32) -> bool;
    /// Whether its bake depends on the mesh it is on (the blade's size).
    fn per_mesh(&self, root: u32) -> bool;
    /// Its diffuse colour on `mesh`'s `side`: the image's size and `size`² linear RGB
    /// texels, row 0 at v = 1.
    fn bake(
        &self,
        root: u32,
        mesh: &sprig_scene::Mesh,
        side: sprig_scene::Side,
        size: u32,
    ) -> Option<(u32, Vec<[f32; 3]>)>;
    /// Its bumps as tangent-space normals on `mesh` (x along +u, y along +v, z out of the
    /// surface; row 0 at v = 1), where it is bumped.
    fn bake_normals(
        &self,
        _root: u32,
        _mesh: &sprig_scene::Mesh,
        _size: u32,
    ) -> Option<(u32, Vec<[f32; 3]>)> {
        None
    }
}

/// The formats of this crate, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.obj` with its `.mtl` beside it.
    Obj,
    /// `.glb`.
    Glb,
    /// `.gltf` with its `.bin` beside it.
    Gltf,
    /// `.usda`: OpenUSD as text.
    Usda,
    /// `.usdz`: the text and its textures packaged.
    Usdz,
}

impl Format {
    /// The extensions this crate writes, for messages.
    pub const EXTENSIONS: &'static [&'static str] = &["obj", "glb", "gltf", "usda", "usdz"];

    /// The format a path's extension names, if this crate writes it.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(Format::Obj),
            "glb" => Some(Format::Glb),
            "gltf" => Some(Format::Gltf),
            "usda" => Some(Format::Usda),
            "usdz" => Some(Format::Usdz),
            _ => None,
        }
    }
}
