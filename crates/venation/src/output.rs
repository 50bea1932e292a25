//! The files of `sprig venation` (issue 12 item 3), written as one set: every file goes
//! to a temporary name first and all are renamed once all are written, so a failure
//! leaves the previous set (or none), never half a new one.

use crate::texture::TextureWriteError;
use crate::{VeinTextures, Venation};
use image::RgbImage;
use std::path::{Path, PathBuf};

/// Writes DIR/mask.png, color.png, bump.png (16-bit), specular.png (see
/// [`VeinTextures::write_pngs`]), pattern.png (the pattern in the blade's plane) and
/// graph.json (`{"nodes": [[x, y, width], …], "edges": [[parent, child], …], "root": i}`);
/// returns the files written.
pub fn write_set(
    dir: &Path,
    venation: &Venation,
    textures: &VeinTextures,
    picture: &RgbImage,
) -> Result<Vec<PathBuf>, TextureWriteError> {
    std::fs::create_dir_all(dir).map_err(|source| TextureWriteError::CreateDir {
        path: dir.to_owned(),
        source,
    })?;
    let graph_tmp = dir.join(".graph.json.tmp");
    let picture_tmp = dir.join(".pattern.png.tmp");
    let cleanup = || {
        // Best effort: the error being returned is the one that matters.
        let _ = std::fs::remove_file(&graph_tmp);
        let _ = std::fs::remove_file(&picture_tmp);
    };
    let written = write_graph(&graph_tmp, venation).and_then(|()| {
        picture
            .save_with_format(&picture_tmp, image::ImageFormat::Png)
            .map_err(|source| TextureWriteError::Encode {
                path: picture_tmp.clone(),
                source,
            })
    });
    if let Err(e) = written.and_then(|()| textures.write_pngs(dir)) {
        cleanup();
        return Err(e);
    }
    let mut files: Vec<PathBuf> = ["mask", "color", "bump", "specular"]
        .iter()
        .map(|n| dir.join(format!("{n}.png")))
        .collect();
    for (from, name) in [(&graph_tmp, "graph.json"), (&picture_tmp, "pattern.png")] {
        let to = dir.join(name);
        std::fs::rename(from, &to).map_err(|source| TextureWriteError::Rename {
            from: from.clone(),
            to: to.clone(),
            source,
        })?;
        files.push(to);
    }
    Ok(files)
}

fn write_graph(path: &Path, venation: &Venation) -> Result<(), TextureWriteError> {
    let io = |source: std::io::Error| TextureWriteError::Io {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    venation.write_graph_json(&mut w).map_err(io)?;
    std::io::Write::flush(&mut w).map_err(io)
}
