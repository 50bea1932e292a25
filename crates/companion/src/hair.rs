//! Hair axis files (thesis App. B, Fig. B.1): the template hairs of the view file's
//! `hair:` command. The file gives n, then n vertices `x y z radius_scale` from the base
//! to the tip; the radius scale multiplies `@Hr`'s radius along the hair.

use crate::{ParseError, Reader, read_text};
use std::path::Path;

/// At most this many vertices: a hair is a few turtle steps (the thesis's have 3–7); a
/// count beyond this is a mistake, not a hair, and would cost memory per instance.
pub const MAX_HAIR_VERTICES: usize = 4096;

/// A template hair: its axis from base to tip in its own frame, and the radius scale at
/// each vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct HairAxis {
    pub vertices: Vec<[f32; 3]>,
    pub radius_scales: Vec<f32>,
}

/// Reads a hair axis file; a wrong count, a row that is not four numbers, a non-finite
/// or negative value is an error at its line.
pub fn read_hair_axis(path: &Path) -> Result<HairAxis, ParseError> {
    parse_hair_axis(path, &read_text(path)?)
}

/// Parses a hair axis file's text (`path` names it in errors).
pub fn parse_hair_axis(path: &Path, text: &str) -> Result<HairAxis, ParseError> {
    let mut r = Reader::new(path, text);
    let head = r.line_or_eof("the number of vertices")?;
    let n: usize = head.trim().parse().map_err(|_| {
        r.error(format!(
            "expected the number of vertices, found `{}`",
            head.trim()
        ))
    })?;
    if !(2..=MAX_HAIR_VERTICES).contains(&n) {
        return Err(r.error(format!(
            "a hair axis has 2 to {MAX_HAIR_VERTICES} vertices, not {n}"
        )));
    }
    let mut axis = HairAxis {
        vertices: Vec::with_capacity(n),
        radius_scales: Vec::with_capacity(n),
    };
    for k in 0..n {
        let line = r.line_or_eof(&format!("vertex {} of {n}: `x y z radius_scale`", k + 1))?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 4 {
            return Err(r.error(format!(
                "expected a vertex `x y z radius_scale`, found `{}`",
                line.trim()
            )));
        }
        let mut v = [0.0f32; 4];
        for (x, f) in v.iter_mut().zip(&fields) {
            *x = r.number(f)?;
        }
        if v[3] < 0.0 {
            return Err(r.error(format!("the radius scale {} is negative", v[3])));
        }
        axis.vertices.push([v[0], v[1], v[2]]);
        axis.radius_scales.push(v[3]);
    }
    Ok(axis)
}

/// Writes a hair axis file (Fig. B.1), readable by [`read_hair_axis`].
pub fn write_hair_axis(axis: &HairAxis, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    writeln!(w, "{}", axis.vertices.len())?;
    for (v, r) in axis.vertices.iter().zip(&axis.radius_scales) {
        writeln!(w, "{} {} {} {}", v[0], v[1], v[2], r)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sprig-hair-axis-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn what_is_written_reads_back() {
        let a = HairAxis {
            vertices: vec![[0.0; 3], [0.1, 0.5, -0.25]],
            radius_scales: vec![1.0, 0.3],
        };
        let mut text = Vec::new();
        write_hair_axis(&a, &mut text).unwrap();
        let p = file("back.hair", std::str::from_utf8(&text).unwrap());
        assert_eq!(read_hair_axis(&p).unwrap(), a);
    }

    #[test]
    fn reads_figure_b1() {
        let p = file(
            "b1.hair",
            "4\n0 0 0 1\n0 0.2 0 0.9\n0 0.6 0.1 0.7\n0 0.9 0.2 0.4\n",
        );
        let a = read_hair_axis(&p).unwrap();
        assert_eq!(a.vertices.len(), 4);
        assert_eq!(a.vertices[2], [0.0, 0.6, 0.1]);
        assert_eq!(a.radius_scales, [1.0, 0.9, 0.7, 0.4]);
    }

    #[test]
    fn malformed_files_name_their_line() {
        let cases = [
            ("count.hair", "four\n", ":1:", "number of vertices"),
            ("one.hair", "1\n0 0 0 1\n", ":1:", "2 to"),
            (
                "short.hair",
                "3\n0 0 0 1\n0 1 0\n",
                ":3:",
                "x y z radius_scale",
            ),
            (
                "word.hair",
                "2\n0 0 0 1\n0 one 0 1\n",
                ":3:",
                "not a number",
            ),
            ("neg.hair", "2\n0 0 0 1\n0 1 0 -1\n", ":3:", "negative"),
            ("eof.hair", "3\n0 0 0 1\n", ":3:", "end of file"),
        ];
        for (name, text, line, what) in cases {
            let e = read_hair_axis(&file(name, text)).unwrap_err().to_string();
            assert!(
                e.contains(name) && e.contains(line) && e.contains(what),
                "{e}"
            );
        }
    }
}
