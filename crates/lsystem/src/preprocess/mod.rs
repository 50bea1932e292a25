//! The C preprocessor that cpfg runs over every L-system file before parsing it, implemented
//! in-process: `#define` (object- and function-like, `#`, `##`, variadic), `#undef`,
//! `#include "f"`, `#if/#ifdef/#ifndef/#elif/#else/#endif`, `#error`, `/* */` and `//`
//! comments, backslash-newline splicing. The output keeps the line structure of the input
//! (cpfg's grammar is line-based) and remembers, for every byte, where it came from.

mod cond;
mod expand;
mod token;

use crate::diag::Diagnostic;
use crate::source::{FileId, Origin, SourceFile, SourceSet};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use token::{Kind, Token};

pub use expand::Macro;

/// Reads the files that `#include` names (and the main file). Tests give an in-memory one.
pub trait FileLoader {
    fn load(&self, path: &Path) -> std::io::Result<String>;
}

/// Reads files from disk.
pub struct DiskLoader;

/// The largest file `DiskLoader` reads: far beyond any model's text, and a bound on what
/// an endless input (`/dev/zero`, a pipe) can take.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// Reads a whole file, refusing one of more than `limit` bytes (or endless) with an error
/// that says so.
pub fn read_limited(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!("larger than {} MiB (is it a model file?)", limit >> 20),
        ));
    }
    Ok(bytes)
}

impl FileLoader for DiskLoader {
    fn load(&self, path: &Path) -> std::io::Result<String> {
        let bytes = read_limited(path, MAX_FILE_BYTES)?;
        // Old models are Latin-1 in places (comments); keep going rather than refuse them.
        Ok(match String::from_utf8(bytes) {
            Ok(s) => s,
            Err(e) => e.into_bytes().iter().map(|&b| b as char).collect(),
        })
    }
}

/// In-memory files, keyed by path.
#[derive(Default)]
pub struct MemoryLoader {
    pub files: HashMap<PathBuf, String>,
}

impl FileLoader for MemoryLoader {
    fn load(&self, path: &Path) -> std::io::Result<String> {
        self.files
            .get(path)
            .cloned()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    }
}

/// Settings for one preprocessing run.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// `-D NAME=VALUE` definitions made before the file is read (cpfg defines the names of
    /// the functions of the view file's `function set:` this way).
    pub defines: Vec<(String, String)>,
    /// Extra directories searched by `#include`.
    pub include_dirs: Vec<PathBuf>,
}

/// Preprocessed text with a map back to the original files.
#[derive(Debug, Clone, Default)]
pub struct Preprocessed {
    pub text: String,
    marks: Vec<Mark>,
}

#[derive(Debug, Clone, Copy)]
struct Mark {
    out: u32,
    origin: Origin,
    literal: bool,
}

impl Preprocessed {
    /// Where the output byte at `offset` came from.
    pub fn origin(&self, offset: usize) -> Origin {
        let offset = offset as u32;
        let i = match self.marks.binary_search_by_key(&offset, |m| m.out) {
            Ok(i) => i,
            Err(0) => return self.marks.first().map(|m| m.origin).unwrap_or_default(),
            Err(i) => i - 1,
        };
        let m = self.marks[i];
        if m.literal {
            Origin {
                file: m.origin.file,
                offset: m.origin.offset + (offset - m.out),
            }
        } else {
            m.origin
        }
    }
}

/// Limit on the preprocessed size, so that exponential macros end with an error.
const MAX_OUTPUT: usize = 64 << 20;
const MAX_INCLUDE_DEPTH: usize = 64;

/// Preprocesses `path` (read with `loader`); files read are added to `sources`.
/// Warnings are returned beside the text; errors make it fail.
pub fn preprocess(
    path: &Path,
    loader: &dyn FileLoader,
    options: &Options,
    sources: &mut SourceSet,
) -> Result<(Preprocessed, Vec<Diagnostic>), Vec<Diagnostic>> {
    let text = loader.load(path).map_err(|e| {
        vec![Diagnostic::error(
            None,
            format!("cannot read `{}`: {e}", path.display()),
        )]
    })?;
    preprocess_text(path, text, loader, options, sources)
}

/// Preprocesses `text` as if it were the contents of `path`.
pub fn preprocess_text(
    path: &Path,
    text: String,
    loader: &dyn FileLoader,
    options: &Options,
    sources: &mut SourceSet,
) -> Result<(Preprocessed, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut pp = Preprocessor::new(loader, sources);
    for (name, value) in &options.defines {
        pp.define_builtin(name, value);
    }
    pp.include_dirs = options.include_dirs.clone();
    let id = pp.sources.add(SourceFile::new(path, text));
    pp.process_file(id, 0);
    let (out, diags) = (pp.out, pp.diags);
    if diags
        .iter()
        .any(|d| d.severity == crate::diag::Severity::Error)
    {
        Err(diags)
    } else {
        Ok((out, diags))
    }
}

struct Preprocessor<'a> {
    loader: &'a dyn FileLoader,
    sources: &'a mut SourceSet,
    macros: HashMap<Rc<str>, Rc<Macro>>,
    next_macro_id: u32,
    include_dirs: Vec<PathBuf>,
    out: Preprocessed,
    /// Newlines swallowed (by multi-line comments or macro arguments) that are emitted at
    /// the next line end, so that later lines keep their numbers.
    deferred_newlines: u32,
    diags: Vec<Diagnostic>,
    too_large: bool,
    /// Nesting of macro calls in macro arguments, bounded so that no input exhausts the stack.
    depth: u32,
}

/// One level of `#if` nesting.
struct CondFrame {
    origin: Origin,
    /// Lines of this group are copied.
    active: bool,
    /// Some branch of this `#if` chain was taken already.
    taken: bool,
    /// The enclosing group is active.
    parent_active: bool,
    seen_else: bool,
}

impl<'a> Preprocessor<'a> {
    fn new(loader: &'a dyn FileLoader, sources: &'a mut SourceSet) -> Self {
        Preprocessor {
            loader,
            sources,
            macros: HashMap::new(),
            next_macro_id: 0,
            include_dirs: Vec::new(),
            out: Preprocessed::default(),
            deferred_newlines: 0,
            diags: Vec::new(),
            too_large: false,
            depth: 0,
        }
    }

    fn error(&mut self, origin: Origin, len: usize, msg: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(Some(origin), msg).with_len(len));
    }

    fn warn(&mut self, origin: Origin, len: usize, msg: impl Into<String>) {
        self.diags
            .push(Diagnostic::warning(Some(origin), msg).with_len(len));
    }

    fn define_builtin(&mut self, name: &str, value: &str) {
        let mut issues = Vec::new();
        let body = token::tokenize(value, u32::MAX, &|_| 0, &mut issues);
        let m = Macro {
            id: self.alloc_macro_id(),
            name: Rc::from(name),
            params: None,
            variadic: false,
            body: body
                .into_iter()
                .filter(|t| t.kind != Kind::Newline)
                .collect(),
            origin: Origin::default(),
        };
        self.macros.insert(m.name.clone(), Rc::new(m));
    }

    fn alloc_macro_id(&mut self) -> u32 {
        self.next_macro_id += 1;
        self.next_macro_id
    }

    /// Splices backslash-newlines and tokenizes file `id`, then processes its lines.
    fn process_file(&mut self, id: FileId, depth: usize) {
        let Some(file) = self.sources.get(id) else {
            return;
        };
        let text = file.text.clone();
        let (spliced, splices) = splice_lines(&text);
        let map = |o: usize| -> u32 {
            // Each splice removed two bytes before it.
            let n = splices.partition_point(|&s| s <= o);
            (o + 2 * n) as u32
        };
        let mut issues = Vec::new();
        let tokens = token::tokenize(&spliced, id, &map, &mut issues);
        for issue in issues {
            let at = Origin {
                file: id,
                offset: issue.offset,
            };
            if issue.error {
                self.error(at, 2, issue.message);
            } else {
                self.warn(at, 2, issue.message);
            }
        }
        let mut conds: Vec<CondFrame> = Vec::new();
        let mut pos = 0;
        while pos < tokens.len() && !self.too_large {
            let line_start = pos;
            let first = skip_blank(&tokens, pos);
            let active = conds.last().is_none_or(|c| c.active);
            let after_hash = skip_blank(&tokens, first + 1);
            let passes_through = tokens
                .get(after_hash)
                .is_some_and(|t| !matches!(t.kind, Kind::Ident | Kind::Number | Kind::Newline));
            if first < tokens.len() && tokens[first].kind == Kind::Hash && passes_through && active
            {
                // cccp reports `#(...)` at the start of a line as an invalid directive but
                // copies the line, and cpfg goes on: models rely on it (`#(0.06)` modules).
                let hash = tokens[first].clone();
                self.warn(
                    hash.origin,
                    1,
                    "a line starting with `#` is read as a preprocessor directive; this one is kept as modules, as cpfg does (start the line with another module to avoid the ambiguity)",
                );
                for t in &tokens[line_start..first] {
                    self.emit(t);
                }
                self.emit(&hash);
                pos = self.text_line(&tokens, after_hash);
            } else if first < tokens.len() && tokens[first].kind == Kind::Hash {
                let end = line_end(&tokens, first);
                self.directive(&tokens[first + 1..end], &tokens[first], &mut conds, depth);
                // A directive line becomes an empty line.
                pos = self.finish_line(&tokens, end);
            } else if !active {
                let end = line_end(&tokens, line_start);
                pos = self.finish_line(&tokens, end);
            } else {
                pos = self.text_line(&tokens, line_start);
            }
        }
        for c in conds {
            self.error(c.origin, 1, "unterminated `#if`: no matching `#endif`");
        }
    }

    /// Emits the newline at `end` (if any) and returns the position after it.
    fn finish_line(&mut self, tokens: &[Token], end: usize) -> usize {
        for t in tokens.get(..end).unwrap_or_default().iter().rev() {
            if t.kind == Kind::Newline {
                break;
            }
            self.deferred_newlines += t.newlines;
        }
        if let Some(t) = tokens.get(end) {
            let t = t.clone();
            self.emit(&t);
            end + 1
        } else {
            end
        }
    }

    fn emit(&mut self, t: &Token) {
        if self.out.text.len() > MAX_OUTPUT {
            if !self.too_large {
                self.too_large = true;
                self.error(
                    t.origin,
                    1,
                    format!(
                        "preprocessed text exceeds {} MiB: runaway macro expansion?",
                        MAX_OUTPUT >> 20
                    ),
                );
            }
            return;
        }
        self.out.marks.push(Mark {
            out: self.out.text.len() as u32,
            origin: t.origin,
            literal: t.literal,
        });
        self.out.text.push_str(&t.text);
        self.deferred_newlines += t.newlines;
        if t.kind == Kind::Newline {
            for _ in 0..std::mem::take(&mut self.deferred_newlines) {
                self.out.text.push('\n');
            }
        }
    }

    fn directive(
        &mut self,
        rest: &[Token],
        hash: &Token,
        conds: &mut Vec<CondFrame>,
        depth: usize,
    ) {
        let i = skip_blank(rest, 0);
        let Some(name_tok) = rest.get(i) else {
            return; // the null directive `#`
        };
        let name = name_tok.text.clone();
        let args = &rest[(i + 1).min(rest.len())..];
        let active = conds.last().is_none_or(|c| c.active);
        match &*name {
            "if" | "ifdef" | "ifndef" => {
                let value = if active {
                    match &*name {
                        "if" => self.eval_if(args, name_tok),
                        "ifdef" => self.ifdef_arg(args, name_tok),
                        _ => !self.ifdef_arg(args, name_tok),
                    }
                } else {
                    false
                };
                conds.push(CondFrame {
                    origin: hash.origin,
                    active: active && value,
                    taken: value,
                    parent_active: active,
                    seen_else: false,
                });
            }
            "elif" | "else" | "endif" => self.cond_continue(&name, args, name_tok, conds),
            _ if !active => {}
            "define" => self.define(args, name_tok),
            "undef" => {
                if let Some(t) = args.iter().find(|t| !t.is_blank()) {
                    self.macros.remove(&t.text);
                }
            }
            "include" => self.include(args, name_tok, depth),
            "error" => {
                let msg = spelling(args);
                self.error(hash.origin, 1, format!("#error {}", msg.trim()));
            }
            "warning" => {
                let msg = spelling(args);
                self.warn(hash.origin, 1, format!("#warning {}", msg.trim()));
            }
            "pragma" | "ident" | "sccs" | "line" => {}
            _ if name_tok.kind == Kind::Number => {} // `# 12 "file"` line markers
            _ => self.error(
                name_tok.origin,
                name.len(),
                format!("unknown preprocessor directive `#{name}`"),
            ),
        }
    }

    fn cond_continue(
        &mut self,
        name: &str,
        args: &[Token],
        at: &Token,
        conds: &mut Vec<CondFrame>,
    ) {
        let Some(top) = conds.last_mut() else {
            self.error(at.origin, name.len(), format!("`#{name}` without `#if`"));
            return;
        };
        match name {
            "endif" => {
                conds.pop();
            }
            "else" => {
                if top.seen_else {
                    self.error(at.origin, 4, "`#else` after `#else`");
                    return;
                }
                top.seen_else = true;
                top.active = top.parent_active && !top.taken;
                top.taken = true;
            }
            _ => {
                if top.seen_else {
                    self.error(at.origin, 4, "`#elif` after `#else`");
                    return;
                }
                let (parent_active, taken) = (top.parent_active, top.taken);
                let value = parent_active && !taken && self.eval_if(args, at);
                let Some(top) = conds.last_mut() else {
                    return;
                };
                top.active = value;
                top.taken = taken || value;
            }
        }
    }

    fn ifdef_arg(&mut self, args: &[Token], at: &Token) -> bool {
        match args.iter().find(|t| !t.is_blank()) {
            Some(t) if t.kind == Kind::Ident => self.macros.contains_key(&t.text),
            _ => {
                self.error(at.origin, at.text.len(), "`#ifdef` needs a macro name");
                false
            }
        }
    }

    fn include(&mut self, args: &[Token], at: &Token, depth: usize) {
        let expanded;
        let args = if args.iter().any(|t| t.kind == Kind::Ident) {
            expanded = self.expand_tokens(args.to_vec());
            &expanded[..]
        } else {
            args
        };
        let text = spelling(args);
        let text = text.trim();
        let (name, quoted) = if text.len() >= 2 && text.starts_with('"') && text.ends_with('"') {
            (&text[1..text.len() - 1], true)
        } else if text.len() >= 2 && text.starts_with('<') && text.ends_with('>') {
            (&text[1..text.len() - 1], false)
        } else {
            self.error(at.origin, 7, "`#include` expects \"FILE\" or <FILE>");
            return;
        };
        if depth >= MAX_INCLUDE_DEPTH {
            self.error(
                at.origin,
                7,
                format!(
                    "`#include` nested more than {MAX_INCLUDE_DEPTH} deep (recursive include?)"
                ),
            );
            return;
        }
        let here = self
            .sources
            .path(at.origin.file)
            .and_then(Path::parent)
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut candidates = Vec::new();
        if quoted {
            candidates.push(here.join(name));
        }
        candidates.extend(self.include_dirs.iter().map(|d| d.join(name)));
        for path in &candidates {
            if let Ok(text) = self.loader.load(path) {
                let id = self.sources.add(SourceFile::new(path.clone(), text));
                self.process_file(id, depth + 1);
                return;
            }
        }
        self.error(
            at.origin,
            7,
            format!("cannot find include file `{name}` (looked in {})", {
                let list: Vec<String> =
                    candidates.iter().map(|p| p.display().to_string()).collect();
                list.join(", ")
            }),
        );
    }

    /// A line of text: expand macros and emit. Returns the position after its newline
    /// (later, when a macro call's arguments run over several lines).
    fn text_line(&mut self, tokens: &[Token], start: usize) -> usize {
        let mut input = expand::Input::new(tokens, start);
        let mut sink = Vec::new();
        self.expand_into(&mut input, &mut sink, true);
        for t in &sink {
            self.emit(t);
        }
        input.pos
    }
}

/// Removes backslash-newline pairs; returns the text and the positions (in the new text) at
/// which a pair was removed.
fn splice_lines(text: &str) -> (String, Vec<usize>) {
    if !text.contains("\\\n") {
        return (text.to_string(), Vec::new());
    }
    let mut out = String::with_capacity(text.len());
    let mut splices = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("\\\n") {
        out.push_str(&rest[..i]);
        splices.push(out.len());
        rest = &rest[i + 2..];
    }
    out.push_str(rest);
    (out, splices)
}

fn skip_blank(tokens: &[Token], mut i: usize) -> usize {
    while i < tokens.len() && tokens[i].is_blank() {
        i += 1;
    }
    i
}

/// Index of the newline token ending the line containing `i` (or `tokens.len()`).
fn line_end(tokens: &[Token], mut i: usize) -> usize {
    while i < tokens.len() && tokens[i].kind != Kind::Newline {
        i += 1;
    }
    i
}

fn spelling(tokens: &[Token]) -> String {
    tokens.iter().map(|t| &*t.text).collect()
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod read_tests {
    use super::*;

    #[test]
    fn endless_and_huge_files_are_refused() {
        #[cfg(unix)]
        {
            let e = read_limited(Path::new("/dev/zero"), 1 << 20).unwrap_err();
            assert!(e.to_string().contains("larger than 1 MiB"), "{e}");
        }
        let dir = std::env::temp_dir().join(format!("sprig-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.l");
        std::fs::write(&f, vec![b'x'; 3 << 20]).unwrap();
        assert!(read_limited(&f, 2 << 20).is_err());
        assert_eq!(read_limited(&f, 3 << 20).unwrap().len(), 3 << 20);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
