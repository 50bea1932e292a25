//! Scene exporters: formats other renderers and modelling tools read, written from the plain
//! [`sprig_scene::Scene`] (thesis Fig. 4.9: one L-system, several renderers) through one
//! [`Exporter`] interface, chosen by the output's extension ([`Format::of`]): OBJ + MTL,
//! glTF 2.0, OpenUSD (text, binary or packaged). (The Mitsuba 3 exporter is `sprig_render::mitsuba::Mitsuba`: it writes
//! the path tracer's prepared scene, whose shading it shares.)

pub mod gltf;
pub mod obj;
pub mod pbr;
mod png;
mod surfaces;
pub mod usd;

pub use gltf::{Gltf, HairStyle, Metadata, write_gltf};
pub use obj::{Obj, ObjOptions, write_obj};
pub use usd::{Usd, write_usda, write_usdc, write_usdz};

use sprig_material::Renderer;
use sprig_scene::Scene;
use std::path::{Path, PathBuf};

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

/// What every exporter is given besides the scene (and a [`Baker`]).
#[derive(Debug, Clone)]
pub struct ExportOptions {
    /// Sides of the tubes, discs and spheres that lines and round primitives become.
    pub round_sides: usize,
    /// How hairs are drawn where the format has no curves (glTF).
    pub hairs: HairStyle,
    /// Sides of a hair's tube.
    pub hair_sides: usize,
    /// Texels on a side of baked textures; 0: materials that vary are not baked.
    pub bake_size: u32,
    /// Where the scene came from.
    pub metadata: Metadata,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            round_sides: 8,
            hairs: HairStyle::Tubes,
            hair_sides: 4,
            bake_size: 512,
            metadata: Metadata::default(),
        }
    }
}

/// What an exporter wrote.
#[derive(Debug, Clone, Default)]
pub struct Written {
    pub files: Vec<PathBuf>,
    pub triangles: usize,
    pub materials: usize,
    pub hairs: usize,
    /// What the format could not say, by name, and what was written instead.
    pub warnings: Vec<String>,
}

/// One interface for every format (thesis Fig. 4.9: the dispatcher hands one scene to
/// several renderers): the scene in, files out. Which exporter serves which extension is
/// [`Format`]'s; a format's materials are bound for [`Format::renderer`] (or the user's
/// `--renderer`) before the scene reaches it.
pub trait Exporter {
    /// Writes `scene` to `path` (and the files it needs beside it); `baker` bakes the
    /// materials that vary over texture space (without one they become a colour).
    fn export(
        &self,
        scene: &Scene,
        path: &Path,
        opts: &ExportOptions,
        baker: Option<&dyn Baker>,
    ) -> Result<Written, String>;
}

/// The formats sprig exports, by file extension.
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
    /// `.usdc`: OpenUSD's binary crate format.
    Usdc,
    /// `.usdz`: the text and its textures packaged.
    Usdz,
    /// `.xml`: a Mitsuba 3 scene with PLY meshes beside it, written from the path
    /// tracer's prepared scene (`sprig_render::mitsuba::Mitsuba`).
    Mitsuba,
}

impl Format {
    pub const ALL: [Format; 7] = [
        Format::Obj,
        Format::Glb,
        Format::Gltf,
        Format::Usda,
        Format::Usdc,
        Format::Usdz,
        Format::Mitsuba,
    ];

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Glb => "glb",
            Format::Gltf => "gltf",
            Format::Usda => "usda",
            Format::Usdc => "usdc",
            Format::Usdz => "usdz",
            Format::Mitsuba => "xml",
        }
    }

    /// The format's name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "Wavefront OBJ",
            Format::Glb | Format::Gltf => "glTF 2.0",
            Format::Usda | Format::Usdc | Format::Usdz => "OpenUSD",
            Format::Mitsuba => "Mitsuba 3",
        }
    }

    /// The renderer whose shader descriptions apply (thesis §4.4).
    pub fn renderer(self) -> Renderer {
        match self {
            Format::Obj => Renderer::Sprig,
            Format::Glb | Format::Gltf => Renderer::Gltf,
            Format::Usda | Format::Usdc | Format::Usdz => Renderer::Usd,
            Format::Mitsuba => Renderer::Mitsuba,
        }
    }

    /// Whether its materials can hold baked textures.
    pub fn bakes(self) -> bool {
        !matches!(self, Format::Obj)
    }

    /// The format a path's extension names, if sprig writes it.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Format::ALL.into_iter().find(|f| f.extension() == ext)
    }

    /// `.obj (Wavefront OBJ), .glb, .gltf (glTF 2.0), …`, for messages.
    pub fn list() -> String {
        let mut out = String::new();
        for (i, f) in Format::ALL.iter().enumerate() {
            let last_of_name = Format::ALL.get(i + 1).is_none_or(|g| g.name() != f.name());
            if !out.is_empty() {
                out.push_str(if last_of_name && i + 1 == Format::ALL.len() {
                    " or "
                } else {
                    ", "
                });
            }
            out.push('.');
            out.push_str(f.extension());
            if last_of_name {
                out.push_str(&format!(" ({})", f.name()));
            }
        }
        out
    }
}

/// The folder `path` goes in, which must exist (and `path` must not be a folder itself):
/// exporters that write files beside their output create folders inside it only; `sprig
/// render` and `preview` check their outputs so before the work, not after it.
pub fn output_folder(path: &Path) -> Result<&Path, String> {
    if path.is_dir() {
        return Err(format!(
            "cannot write `{}`: it is a folder; name a file in it (such as `{}`)",
            path.display(),
            path.join("plant.png").display()
        ));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(format!(
            "cannot write `{}`: there is no folder `{}`",
            path.display(),
            dir.display()
        ))
    }
}

/// A buffered file for writing, or a `cannot write` message.
fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>, String> {
    std::fs::File::create(path)
        .map(|f| std::io::BufWriter::with_capacity(1 << 20, f))
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::of(Path::new("a/plant.GLB")), Some(Format::Glb));
        assert_eq!(Format::of(Path::new("scene.xml")), Some(Format::Mitsuba));
        assert_eq!(Format::of(Path::new("plant.fbx")), None);
        assert_eq!(Format::of(Path::new("plant")), None);
        assert_eq!(
            Format::list(),
            ".obj (Wavefront OBJ), .glb, .gltf (glTF 2.0), .usda, .usdc, .usdz (OpenUSD) or .xml (Mitsuba 3)"
        );
    }
}
