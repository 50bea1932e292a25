//! cpfg companion files (vlab tools manual, cpfg manual §5.5, §6.7, §8): function files
//! (`.func`, `.fset`), curves (`curve:`), contours (`.con`, `.cset`), bicubic surfaces (`.s`),
//! colormaps (`.map`), material tables (`.mat`), hair axis files (thesis App. B) and
//! animation files (`.a`, manual §8.2).
//!
//! Every reader reports a wrong file as an error naming the file and line.

pub mod animation;
pub mod colors;
pub mod contour;
pub mod curve;
pub mod function;
pub mod hair;
pub mod surface;

pub use animation::{Animation, Frame, parse_animation, read_animation};
pub use colors::{parse_colormap, parse_materials, read_colormap, read_materials};
pub use contour::{
    Contour, CrossSection, parse_contour, parse_contour_set, read_contour, read_contour_set,
};
pub use curve::{Curve, parse_curve, read_curve};
pub use function::{
    Function, parse_function, parse_function_set, read_function, read_function_set,
};
pub use hair::{HairAxis, parse_hair_axis, read_hair_axis, write_hair_axis};
pub use surface::{Surface, SurfaceMesh, parse_surface, read_surface};

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// A companion file that cannot be read or does not have the expected format.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    pub path: PathBuf,
    /// 1-based line; 0 when the file could not be read at all.
    pub line: usize,
    pub message: String,
}

impl fmt::Display for ParseError {
    /// `FILE:LINE: message`, control characters from the file escaped (`\u{1b}`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = if self.line == 0 {
            format!("{}: {}", self.path.display(), self.message)
        } else {
            format!("{}:{}: {}", self.path.display(), self.line, self.message)
        };
        f.write_str(&sprig_material::escape_controls(&text))
    }
}

impl std::error::Error for ParseError {}

/// Reads a companion file's bytes, up to the L-system reader's limit
/// ([`sprig_lsystem::preprocess::MAX_FILE_BYTES`], 256 MiB): an endless input
/// (`/dev/zero`, a pipe) is an error, not a hang.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, ParseError> {
    use sprig_lsystem::preprocess::{MAX_FILE_BYTES, read_limited};
    read_limited(path, MAX_FILE_BYTES).map_err(|e| ParseError {
        path: path.to_path_buf(),
        line: 0,
        message: format!("cannot read: {e}"),
    })
}

pub(crate) fn read_text(path: &Path) -> Result<String, ParseError> {
    Ok(String::from_utf8_lossy(&read_bytes(path)?).into_owned())
}

/// A number a reader takes from a file: floats must be finite (`nan`, `inf` and `1e39`
/// for an `f32` parse, but no file means them).
pub(crate) trait Number: FromStr {
    fn is_finite_number(&self) -> bool {
        true
    }
}

impl Number for f32 {
    fn is_finite_number(&self) -> bool {
        self.is_finite()
    }
}

impl Number for f64 {
    fn is_finite_number(&self) -> bool {
        self.is_finite()
    }
}

impl Number for usize {}
impl Number for u32 {}

/// Line-by-line reading with the position kept for errors.
pub(crate) struct Reader<'a> {
    path: &'a Path,
    lines: Vec<&'a str>,
    next: usize,
}

impl<'a> Reader<'a> {
    pub fn new(path: &'a Path, text: &'a str) -> Self {
        Reader {
            path,
            lines: text.lines().collect(),
            next: 0,
        }
    }

    /// The file name without extension (the name of an old-format function).
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    pub fn error(&self, message: impl Into<String>) -> ParseError {
        ParseError {
            path: self.path.to_path_buf(),
            line: self.next.max(1),
            message: message.into(),
        }
    }

    pub fn peek(&self) -> Option<&'a str> {
        self.lines.get(self.next).copied()
    }

    pub fn next_line(&mut self) -> Option<&'a str> {
        let l = self.peek()?;
        self.next += 1;
        Some(l)
    }

    /// The next non-empty line, or an error saying what was expected.
    pub fn line_or_eof(&mut self, expected: &str) -> Result<&'a str, ParseError> {
        while let Some(l) = self.next_line() {
            if !l.trim().is_empty() {
                return Ok(l);
            }
        }
        self.next += 1;
        Err(self.error(format!("unexpected end of file: expected {expected}")))
    }

    /// Skips `n` lines (`markers: n`), an error where the file ends first: the count is
    /// not trusted for time either.
    pub fn skip_lines(&mut self, n: usize, what: &str) -> Result<(), ParseError> {
        for k in 0..n {
            if self.next_line().is_none() {
                self.next += 1;
                return Err(self.error(format!(
                    "unexpected end of file: expected {n} {what} lines, found {k}"
                )));
            }
        }
        Ok(())
    }

    /// Reads a line `keyword: value` and parses the value.
    pub fn keyword_value<T: FromStr>(&mut self, keyword: &str) -> Result<T, ParseError> {
        let line = self.line_or_eof(&format!("`{keyword}:`"))?;
        let Some(rest) = line
            .trim()
            .strip_prefix(keyword)
            .and_then(|r| r.trim_start().strip_prefix(':'))
        else {
            return Err(self.error(format!("expected `{keyword}:`, found `{}`", line.trim())));
        };
        let rest = rest.trim();
        rest.parse()
            .map_err(|_| self.error(format!("`{keyword}:` has a bad value `{rest}`")))
    }

    pub fn number<T: Number>(&self, text: &str) -> Result<T, ParseError> {
        let x: T = text
            .parse()
            .map_err(|_| self.error(format!("`{text}` is not a number")))?;
        if x.is_finite_number() {
            Ok(x)
        } else {
            Err(self.error(format!("`{text}` is not a finite number")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_from_a_file_are_escaped_when_printed() {
        let e = parse_contour(Path::new("a.con"), "cver 1 3\nname: x\npoints: 2 \x1b[2J\n")
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.con:3: expected `points: N TOTAL`, found `points: 2 \\u{1b}[2J`"
        );
        let e = parse_hair_axis(Path::new("h.hair"), "2\n0 0 0 1\n0 0 \x07 1\n").unwrap_err();
        assert!(e.to_string().contains("`\\u{7}`"), "{e}");
        assert!(!e.to_string().contains('\x07'), "{e}");
    }
}
