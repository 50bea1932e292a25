//! Colormaps (`.map`: 256 RGB byte triples) and material tables (`.mat`: 15-byte records)
//! (vlab tools manual, cpfg-files notes §3). cpfg keeps up to 12 sets of 256 entries; a
//! colour index in the L-system or view file is relative to set 1 (absolute = 256 + index).

use crate::{ParseError, read_bytes};
use sprig_material::{ColorSpace, MaterialColor};
use std::path::Path;

/// Reads a colormap: exactly 768 bytes, entry i at bytes 3i..3i+3 (sRGB, 0..1).
pub fn read_colormap(path: &Path) -> Result<Vec<[f32; 3]>, ParseError> {
    parse_colormap(path, &read_bytes(path)?)
}

/// Parses a colormap's bytes (`path` names it in errors).
pub fn parse_colormap(path: &Path, bytes: &[u8]) -> Result<Vec<[f32; 3]>, ParseError> {
    if bytes.len() != 768 {
        return Err(ParseError {
            path: path.to_path_buf(),
            line: 0,
            message: format!(
                "a colormap has 768 bytes (256 RGB colours), this file has {}",
                bytes.len()
            ),
        });
    }
    Ok(bytes
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]].map(unit))
        .collect())
}

/// A byte as a colour channel, 0..1.
fn unit(b: u8) -> f32 {
    b as f32 / 255.0
}

/// Reads a material table: 256 entries (sRGB colours as the bytes give them), the
/// records' ids filling them (others cpfg's white of [`MaterialColor::undefined`]).
/// Returns the entries and warnings (a trailing partial record, repeated ids).
pub fn read_materials(path: &Path) -> Result<(Vec<MaterialColor>, Vec<String>), ParseError> {
    Ok(parse_materials(path, &read_bytes(path)?))
}

/// Parses a material table's bytes (`path` names it in warnings); any bytes make a table.
pub fn parse_materials(path: &Path, bytes: &[u8]) -> (Vec<MaterialColor>, Vec<String>) {
    let mut entries = vec![MaterialColor::undefined(); 256];
    let mut seen = [false; 256];
    let mut warnings = Vec::new();
    if !bytes.len().is_multiple_of(15) {
        warnings.push(format!("{}: {} bytes is not a whole number of 15-byte material records; the last {} bytes are ignored", path.display(), bytes.len(), bytes.len() % 15));
    }
    for r in bytes.chunks_exact(15) {
        let id = r[0] as usize;
        if seen[id] {
            warnings.push(format!(
                "{}: material {id} is defined twice; the later record wins",
                path.display()
            ));
        }
        seen[id] = true;
        let c = |i: usize| [r[i], r[i + 1], r[i + 2]].map(unit);
        entries[id] = MaterialColor {
            transparency: unit(r[1]),
            ambient: c(2),
            diffuse: c(5),
            emission: c(8),
            specular: c(11),
            shininess: r[14] as f32,
            space: ColorSpace::Srgb,
        };
    }
    (entries, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_maps_and_materials() {
        let dir = std::env::temp_dir().join(format!("sprig-colors-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let map = dir.join("a.map");
        let mut bytes = vec![0u8; 768];
        bytes[3] = 255;
        std::fs::write(&map, &bytes).unwrap();
        let m = read_colormap(&map).unwrap();
        assert_eq!(m[1], [1.0, 0.0, 0.0]);
        std::fs::write(&map, &bytes[..700]).unwrap();
        assert!(read_colormap(&map).unwrap_err().message.contains("768"));
        let mat = dir.join("a.mat");
        // TexturedSurfaces record 1: id 1, opaque, ambient 0c0f00, diffuse b53e00, shininess 65.
        let rec = [1u8, 0, 0x0c, 0x0f, 0, 0xb5, 0x3e, 0, 0, 0, 0, 0, 0, 0, 0x41];
        std::fs::write(&mat, rec).unwrap();
        let (ms, w) = read_materials(&mat).unwrap();
        assert!(w.is_empty());
        assert!((ms[1].diffuse[0] - 0.709_8).abs() < 1e-3 && ms[1].shininess == 65.0);
        assert_eq!(ms[2], MaterialColor::undefined());
        assert_eq!(ms[1].space, ColorSpace::Srgb);
    }
}
