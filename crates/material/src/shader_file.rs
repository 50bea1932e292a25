//! Shader files (thesis §4.4, Fig. 4.3): shader descriptions, each with an optional list
//! of renderers, a name, and typed appearance parameters with optional defaults.
//!
//! ```text
//! RAYSHADE DALI phong {       // renderers, then the shader's name
//!     color ambient = 0.2 0 0;
//!     float coefficient = 20;
//!     shader bump;             // no default: left out unless given
//! };
//! 'material' { ... }          // a name that clashes with a keyword is quoted
//! ```
//! Comments: `/* … */`, `// …`, `# …`.

use crate::escape_controls;
use crate::renderer::Renderer;
use crate::value::{ParamType, Value};
use std::path::{Path, PathBuf};

/// Where something is in a shader file.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Site {
    pub file: PathBuf,
    pub line: u32,
    pub col: u32,
}

impl std::fmt::Display for Site {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.col)
    }
}

/// One appearance parameter of a shader description.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDecl {
    pub name: String,
    pub ty: ParamType,
    pub default: Option<Value>,
}

/// A shader description: what a material module binds its values to.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderDescription {
    /// Empty: every renderer.
    pub renderers: Vec<Renderer>,
    pub name: String,
    pub params: Vec<ParamDecl>,
    pub site: Site,
}

impl ShaderDescription {
    pub fn applies_to(&self, r: Renderer) -> bool {
        self.renderers.is_empty() || self.renderers.contains(&r)
    }

    pub fn param(&self, name: &str) -> Option<(usize, &ParamDecl)> {
        self.params.iter().enumerate().find(|(_, p)| p.name == name)
    }
}

/// The descriptions of one or more shader files; a later description of the same shader
/// for the same renderer overrides an earlier one (a model's file over the defaults).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShaderFile {
    pub descriptions: Vec<ShaderDescription>,
}

/// The shader file bundled with sprig: the descriptions of sprig's shader nodes, used
/// whenever the view file names no other (a model's own file adds to it).
pub const DEFAULT_SHADERS: &str = include_str!("default.shaders");

impl ShaderFile {
    /// The bundled descriptions.
    pub fn defaults() -> ShaderFile {
        // The bundled file is tested to parse (`the_default_shader_file_parses`).
        ShaderFile::parse(Path::new("<sprig default shaders>"), DEFAULT_SHADERS).unwrap_or_default()
    }

    /// Reads a shader file; every bad line is reported (`file:line:col: message`).
    pub fn read(path: &Path) -> Result<ShaderFile, Vec<String>> {
        use sprig_lsystem::preprocess::{MAX_FILE_BYTES, read_limited};
        let bytes = read_limited(path, MAX_FILE_BYTES).map_err(|e| {
            vec![format!(
                "{}: cannot read the shader file: {e}",
                path.display()
            )]
        })?;
        let text = String::from_utf8(bytes).map_err(|_| {
            vec![format!(
                "{}: cannot read the shader file: it is not UTF-8 text",
                path.display()
            )]
        })?;
        ShaderFile::parse(path, &text)
    }

    pub fn parse(path: &Path, text: &str) -> Result<ShaderFile, Vec<String>> {
        let mut p = Parser {
            lx: Lexer::new(text),
            path: path.to_path_buf(),
            errors: Vec::new(),
        };
        let descriptions = p.file();
        // What does not end comes first: the errors after it follow from it.
        let unterminated: Vec<String> =
            p.lx.unterminated
                .iter()
                .map(|&(line, col, what)| {
                    format!("{}:{line}:{col}: unterminated {what}", path.display())
                })
                .collect();
        p.errors.splice(0..0, unterminated);
        if p.errors.is_empty() {
            Ok(ShaderFile { descriptions })
        } else {
            Err(p.errors)
        }
    }

    /// Adds `other`'s descriptions after these (so they take precedence).
    pub fn extend(&mut self, other: ShaderFile) {
        self.descriptions.extend(other.descriptions);
    }

    /// The description of `name` for renderer `r`: the last one that applies.
    pub fn find(&self, name: &str, r: Renderer) -> Option<&ShaderDescription> {
        self.descriptions
            .iter()
            .rev()
            .find(|d| d.name == name && d.applies_to(r))
    }

    /// Whether any renderer has a description of `name`.
    pub fn knows(&self, name: &str) -> bool {
        self.descriptions.iter().any(|d| d.name == name)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Quoted(String),
    Number(f32),
    Punct(char),
    Eof,
}

struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    line: u32,
    line_start: usize,
    /// The column of `col_at` (a position on the current line), so that columns on long
    /// lines are counted once, not from the line's start for every token.
    col_at: (usize, u32),
    /// Comments and quotes (names, string defaults) that do not end: (line, column, what), at their start.
    unterminated: Vec<(u32, u32, &'static str)>,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Self {
        Lexer {
            text,
            pos: 0,
            line: 1,
            line_start: 0,
            col_at: (0, 1),
            unterminated: Vec::new(),
        }
    }

    fn bytes(&self) -> &'a [u8] {
        self.text.as_bytes()
    }

    /// The 1-based column (in characters) of `self.pos`.
    fn col(&mut self) -> u32 {
        let (at, col) = self.col_at;
        let (from, base) = if at >= self.line_start && at <= self.pos {
            (at, col)
        } else {
            (self.line_start, 1)
        };
        // Positions are always on character boundaries (every token ends on one).
        let col = base + self.text[from..self.pos].chars().count() as u32;
        self.col_at = (self.pos, col);
        col
    }

    fn unterminated(&mut self, line: u32, col: u32, what: &'static str) {
        if !self.unterminated.iter().any(|u| (u.0, u.1) == (line, col)) {
            self.unterminated.push((line, col, what));
        }
    }

    fn skip_space(&mut self) {
        let b = self.bytes();
        while self.pos < b.len() {
            match b[self.pos] {
                b'\n' => {
                    self.pos += 1;
                    self.line += 1;
                    self.line_start = self.pos;
                }
                c if c.is_ascii_whitespace() => self.pos += 1,
                b'#' => self.skip_line(),
                b'/' if b.get(self.pos + 1) == Some(&b'/') => self.skip_line(),
                b'/' if b.get(self.pos + 1) == Some(&b'*') => {
                    let (line, col) = (self.line, self.col());
                    match self.text[self.pos + 2..].find("*/") {
                        Some(end) => {
                            let end = self.pos + 2 + end + 2;
                            for (i, c) in b[self.pos..end].iter().enumerate() {
                                if *c == b'\n' {
                                    self.line += 1;
                                    self.line_start = self.pos + i + 1;
                                }
                            }
                            self.pos = end;
                        }
                        None => {
                            // The file ends inside the comment: an error at the `/*`, not
                            // an empty file.
                            self.unterminated(line, col, "comment: this `/*` has no closing `*/`");
                            self.pos = b.len();
                        }
                    }
                }
                _ => return,
            }
        }
    }

    fn skip_line(&mut self) {
        while self.pos < self.bytes().len() && self.bytes()[self.pos] != b'\n' {
            self.pos += 1;
        }
    }

    /// The next token and its (line, column).
    fn next(&mut self) -> (Tok, u32, u32) {
        self.skip_space();
        let at = (self.line, self.col());
        let b = self.bytes();
        let Some(&c) = b.get(self.pos) else {
            return (Tok::Eof, at.0, at.1);
        };
        let start = self.pos;
        let tok = if c == b'\'' || c == b'"' {
            self.pos += 1;
            while self.pos < b.len() && b[self.pos] != c && b[self.pos] != b'\n' {
                self.pos += 1;
            }
            let s = self.text[start + 1..self.pos].to_string();
            if self.pos < b.len() && b[self.pos] == c {
                self.pos += 1;
            } else {
                self.unterminated(
                    at.0,
                    at.1,
                    if c == b'"' {
                        "quote: this `\"` has no closing `\"` on its line"
                    } else {
                        "quote: this `'` has no closing `'` on its line"
                    },
                );
            }
            Tok::Quoted(s)
        } else if c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.' {
            while self.pos < b.len()
                && (b[self.pos].is_ascii_alphanumeric() || b"+-.".contains(&b[self.pos]))
            {
                self.pos += 1;
            }
            match self.text[start..self.pos].parse::<f32>() {
                Ok(v) => Tok::Number(v),
                Err(_) => Tok::Word(self.text[start..self.pos].to_string()),
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while self.pos < b.len() && (b[self.pos].is_ascii_alphanumeric() || b[self.pos] == b'_')
            {
                self.pos += 1;
            }
            Tok::Word(self.text[start..self.pos].to_string())
        } else {
            // A whole character, however many bytes it has.
            let ch = self.text[start..].chars().next().unwrap_or('\0');
            self.pos += ch.len_utf8().max(1);
            Tok::Punct(ch)
        };
        (tok, at.0, at.1)
    }

    /// The (line, column) where the next token starts.
    fn here(&mut self) -> (u32, u32) {
        self.skip_space();
        (self.line, self.col())
    }

    fn peek(&mut self) -> Tok {
        let save = (self.pos, self.line, self.line_start);
        let (t, _, _) = self.next();
        (self.pos, self.line, self.line_start) = save;
        t
    }
}

struct Parser<'a> {
    lx: Lexer<'a>,
    path: PathBuf,
    errors: Vec<String>,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Word(w) => format!("`{w}`"),
        Tok::Quoted(q) => format!("'{q}'"),
        Tok::Number(v) => format!("the number {v}"),
        Tok::Punct(c) => format!("`{c}`"),
        Tok::Eof => "the end of the file".into(),
    }
}

impl Parser<'_> {
    fn error(&mut self, line: u32, col: u32, msg: impl std::fmt::Display) {
        let text = format!("{}:{line}:{col}: {msg}", self.path.display());
        self.errors.push(escape_controls(&text).into_owned());
    }

    fn site(&self, line: u32, col: u32) -> Site {
        Site {
            file: self.path.clone(),
            line,
            col,
        }
    }

    /// Skips to just after the next `}` (and its `;`), after an error.
    fn recover(&mut self) {
        loop {
            match self.lx.next().0 {
                Tok::Punct('}') | Tok::Eof => break,
                _ => {}
            }
        }
        if self.lx.peek() == Tok::Punct(';') {
            self.lx.next();
        }
    }

    fn file(&mut self) -> Vec<ShaderDescription> {
        let mut out = Vec::new();
        while self.lx.peek() != Tok::Eof {
            match self.description() {
                Some(d) => out.push(d),
                None => self.recover(),
            }
        }
        out
    }

    /// `RENDERER… name { params };`
    fn description(&mut self) -> Option<ShaderDescription> {
        let mut words: Vec<(Tok, u32, u32)> = Vec::new();
        let brace = loop {
            let (t, line, col) = self.lx.next();
            match t {
                Tok::Punct('{') => break (line, col),
                Tok::Word(_) | Tok::Quoted(_) => words.push((t, line, col)),
                other => {
                    self.error(
                        line,
                        col,
                        format!(
                            "expected a renderer or shader name, found {}",
                            describe(&other)
                        ),
                    );
                    return None;
                }
            }
        };
        let Some((name_tok, line, col)) = words.pop() else {
            self.error(
                brace.0,
                brace.1,
                "a shader description needs a name before `{`",
            );
            return None;
        };
        let name = match name_tok {
            Tok::Word(w)
                if Renderer::from_name(&w).is_some() || ParamType::from_name(&w).is_some() =>
            {
                self.error(
                    line,
                    col,
                    format!("`{w}` is a keyword: quote a shader of that name ('{w}'), or name the shader after the renderers"),
                );
                return None;
            }
            Tok::Word(w) | Tok::Quoted(w) => w,
            _ => return None,
        };
        let mut renderers = Vec::new();
        for (t, l, c) in words {
            let w = match t {
                Tok::Word(w) | Tok::Quoted(w) => w,
                _ => continue,
            };
            match Renderer::from_name(&w) {
                Some(r) => renderers.push(r),
                None => {
                    let names: Vec<_> = Renderer::ALL.iter().map(|r| r.name()).collect();
                    self.error(
                        l,
                        c,
                        format!(
                            "unknown renderer `{w}` before shader `{name}` (renderers: {})",
                            names.join(" ")
                        ),
                    );
                    return None;
                }
            }
        }
        let mut params: Vec<ParamDecl> = Vec::new();
        loop {
            let (t, l, c) = self.lx.next();
            match t {
                Tok::Punct('}') => break,
                Tok::Word(w) => {
                    let Some(ty) = ParamType::from_name(&w) else {
                        self.error(
                            l,
                            c,
                            format!("expected a type (int float string color vector shader) or `}}`, found `{w}`"),
                        );
                        return None;
                    };
                    let p = self.param(ty)?;
                    if params.iter().any(|q| q.name == p.name) {
                        self.error(l, c, format!("`{}` is declared twice in `{name}`", p.name));
                        return None;
                    }
                    params.push(p);
                }
                other => {
                    self.error(
                        l,
                        c,
                        format!(
                            "expected a parameter type or `}}`, found {}",
                            describe(&other)
                        ),
                    );
                    return None;
                }
            }
        }
        if self.lx.peek() == Tok::Punct(';') {
            self.lx.next();
        }
        Some(ShaderDescription {
            renderers,
            name,
            params,
            site: self.site(line, col),
        })
    }

    /// After the type: `name [= default];`
    fn param(&mut self, ty: ParamType) -> Option<ParamDecl> {
        let (t, l, c) = self.lx.next();
        let name = match t {
            Tok::Word(w) if ParamType::from_name(&w).is_none() => w,
            Tok::Quoted(q) => q,
            other => {
                self.error(
                    l,
                    c,
                    format!(
                        "expected a parameter name, found {} (quote names that are keywords)",
                        describe(&other)
                    ),
                );
                return None;
            }
        };
        let (t, l, c) = self.lx.next();
        let default = match t {
            Tok::Punct(';') => {
                return Some(ParamDecl {
                    name,
                    ty,
                    default: None,
                });
            }
            Tok::Punct('=') => self.default(ty, &name)?,
            other => {
                self.error(
                    l,
                    c,
                    format!(
                        "expected `=` or `;` after `{name}`, found {}",
                        describe(&other)
                    ),
                );
                return None;
            }
        };
        let (t, l, c) = self.lx.next();
        if t != Tok::Punct(';') {
            self.error(
                l,
                c,
                format!(
                    "expected `;` after the default of `{name}`, found {}",
                    describe(&t)
                ),
            );
            return None;
        }
        Some(ParamDecl {
            name,
            ty,
            default: Some(default),
        })
    }

    /// A default that reads as a number but is NaN or infinite: an error at it.
    fn non_finite(&mut self, ty: ParamType, name: &str, text: &str) -> Option<Value> {
        let (line, col) = self.lx.here();
        self.lx.next();
        self.error(
            line,
            col,
            format!(
                "the default of {} `{name}` has `{text}`, which is not a finite number",
                ty.name()
            ),
        );
        None
    }

    fn default(&mut self, ty: ParamType, name: &str) -> Option<Value> {
        let mut numbers = Vec::new();
        let (line, col) = self.lx.here();
        loop {
            match self.lx.peek() {
                Tok::Number(v) if v.is_finite() => {
                    self.lx.next();
                    numbers.push(v);
                }
                Tok::Quoted(s) | Tok::Word(s) if numbers.is_empty() && ty == ParamType::String => {
                    self.lx.next();
                    return Some(Value::String(s));
                }
                // `nan`, `inf` (words) and `1e39` (a number beyond f32).
                Tok::Number(v) => return self.non_finite(ty, name, &v.to_string()),
                Tok::Word(w) if ty != ParamType::String && w.parse::<f64>().is_ok() => {
                    return self.non_finite(ty, name, &w);
                }
                _ => break,
            }
        }
        let v = match (ty, numbers.as_slice()) {
            (ParamType::Int, [x]) => Some(Value::Int(*x as i32)),
            (ParamType::Float, [x]) => Some(Value::Float(*x)),
            (ParamType::Color, [r, g, b]) => Some(Value::linear([*r, *g, *b])),
            (ParamType::Vector, [x, y, z]) => Some(Value::Vector([*x, *y, *z])),
            (ParamType::Color, [x]) => Some(Value::linear([*x; 3])),
            _ => None,
        };
        if v.is_none() {
            let want = match ty {
                ParamType::Int | ParamType::Float => "one number",
                ParamType::Color | ParamType::Vector => "three numbers",
                ParamType::String => "a quoted string",
                ParamType::Shader => "nothing (a shader parameter has no default)",
            };
            self.error(
                line,
                col,
                format!("the default of {} `{name}` is {want}", ty.name()),
            );
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_figure_4_3_parses() {
        let text = "DALI lambert {\n    color diffuse;\n};\n\nRIB matte {\n    float Ka = 0.2;\n    float Kd = 0.8;\n    color 'color' = 0.6 0.4 0;\n};\n\nRAYSHADE DALI phong {\n    color ambient = 0.2 0 0;\n    color diffuse = 1 0 0;\n    color specular = 0.5 0.5 0.5;\n};\n\nOPENGL GL {\n    color ambient;\n    color diffuse;\n    color specular;\n    int coefficient;\n};\n";
        let f = ShaderFile::parse(Path::new("fig4.3"), text).unwrap();
        assert_eq!(f.descriptions.len(), 4);
        let matte = f.find("matte", Renderer::Rib).unwrap();
        assert_eq!(matte.params[2].name, "color");
        assert_eq!(
            matte.params[2].default,
            Some(Value::linear([0.6, 0.4, 0.0]))
        );
        assert!(f.find("matte", Renderer::Dali).is_none());
        let phong = f.find("phong", Renderer::Rayshade).unwrap();
        assert_eq!(phong.renderers, vec![Renderer::Rayshade, Renderer::Dali]);
        assert_eq!(
            f.find("GL", Renderer::OpenGl).unwrap().params[3].ty,
            ParamType::Int
        );
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let e = ShaderFile::parse(
            Path::new("bad.shaders"),
            "phong {\n  colour diffuse;\n};\nSPRIG lambert {\n  color diffuse = 1 2;\n};\nFOO bar { };\n",
        )
        .unwrap_err();
        assert_eq!(e.len(), 3, "{e:?}");
        assert!(
            e[0].starts_with("bad.shaders:2:3: expected a type"),
            "{}",
            e[0]
        );
        assert!(
            e[1].starts_with("bad.shaders:5:19: the default of color `diffuse` is three numbers"),
            "{}",
            e[1]
        );
        assert!(
            e[2].starts_with("bad.shaders:7:1: unknown renderer `FOO`"),
            "{}",
            e[2]
        );
    }

    #[test]
    fn keywords_must_be_quoted_and_later_descriptions_win() {
        let e = ShaderFile::parse(Path::new("k"), "color { };").unwrap_err();
        assert!(e[0].contains("keyword"), "{e:?}");
        let mut f = ShaderFile::parse(Path::new("a"), "'shader' { float x = 1; };").unwrap();
        f.extend(ShaderFile::parse(Path::new("b"), "SPRIG 'shader' { float x = 2; };").unwrap());
        assert_eq!(
            f.find("shader", Renderer::Sprig).unwrap().params[0].default,
            Some(Value::Float(2.0))
        );
        assert_eq!(
            f.find("shader", Renderer::OpenGl).unwrap().params[0].default,
            Some(Value::Float(1.0))
        );
    }

    fn errors(text: &[u8]) -> Vec<String> {
        ShaderFile::parse(Path::new("bad.shaders"), &String::from_utf8_lossy(text)).unwrap_err()
    }

    #[test]
    fn a_character_of_several_bytes_is_an_error_not_a_panic() {
        // Fuzz finding (read_shader): a stray `§` or replacement character was taken for a
        // one-byte `Punct`, and the next column was counted from inside it.
        let e = errors("phong {\n  color x = 1 § 2;\n};\n".as_bytes());
        assert!(
            e[0].starts_with("bad.shaders:2:15: expected `;` after the default of `x`, found `§`"),
            "{e:?}"
        );
        let e = errors(b"\xff\xfe lambert { color c; };");
        assert!(
            e[0].starts_with("bad.shaders:1:1: expected a renderer"),
            "{e:?}"
        );
        // Columns on a long line are characters, counted once.
        let line = format!("'{}' {{ float x = 1; }}; ~", "é".repeat(70_000));
        let e = errors(line.as_bytes());
        assert!(
            e[0].starts_with("bad.shaders:1:70022: expected a renderer"),
            "{e:?}"
        );
    }

    #[test]
    fn unterminated_comments_and_names_are_errors_where_they_start() {
        // Once an empty file without a word of complaint.
        let e = errors(b"phong { float x = 1; };\n  /* the rest\nlambert { color c; };\n");
        assert_eq!(
            e,
            ["bad.shaders:2:3: unterminated comment: this `/*` has no closing `*/`"]
        );
        let e = errors(b"/*\n*/ phong { float x /* = 1; };\n");
        assert!(
            e[0].starts_with("bad.shaders:2:20: unterminated comment"),
            "{e:?}"
        );
        assert_eq!(e.len(), 2, "{e:?}");
        let e = errors(b"phong {\n  string s = \"abc;\n};\n");
        assert!(
            e[0].starts_with(
                "bad.shaders:2:14: unterminated quote: this `\"` has no closing `\"` on its line"
            ),
            "{e:?}"
        );
        let e = errors(b"'phong { float x = 1; };\n");
        assert!(
            e[0].starts_with("bad.shaders:1:1: unterminated quote: this `'`"),
            "{e:?}"
        );
    }

    #[test]
    fn control_characters_in_messages_are_escaped() {
        let e = errors(b"phong {\n  \"\x1b[2J\" x;\n};\n");
        assert!(e[0].contains("'\\u{1b}[2J'"), "{e:?}");
        assert!(!e.iter().any(|m| m.contains('\x1b')), "{e:?}");
    }

    #[test]
    fn the_default_shader_file_parses() {
        let f = ShaderFile::parse(Path::new("default"), DEFAULT_SHADERS).unwrap();
        for name in [
            "material",
            "blend",
            "lambert",
            "phong",
            "texture_rgb",
            "bumpmap",
            "texture_bumpmap_normal",
            "shadow_scale",
            "transmission",
        ] {
            assert!(f.find(name, Renderer::Sprig).is_some(), "{name}");
        }
        assert!(f.find("GL", Renderer::OpenGl).is_some());
    }
}
