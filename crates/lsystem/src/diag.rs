//! Diagnostics: errors and warnings with a position in an original source file.
//!
//! Every message is rendered as `file:line:col: message` followed by the source line and a
//! caret (drawn by miette), so users can jump to it from an editor.

use crate::source::{Origin, SourceFile, SourceSet};
use std::borrow::Cow;
use std::fmt::{self, Write as _};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One error or warning.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Where it happened; `None` for problems with no position (a missing file).
    pub origin: Option<Origin>,
    /// Length in bytes of the offending text (at least 1 for the caret).
    pub len: u32,
    pub message: String,
    /// A short label drawn under the caret.
    pub label: Option<String>,
    pub help: Option<String>,
}

impl Diagnostic {
    pub fn error(origin: Option<Origin>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            origin,
            len: 1,
            message: message.into(),
            label: None,
            help: None,
        }
    }

    pub fn warning(origin: Option<Origin>, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Self::error(origin, message)
        }
    }

    pub fn with_len(mut self, len: usize) -> Self {
        self.len = len.max(1) as u32;
        self
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// `file:line:col: message` (or just the message without a position).
    pub fn headline(&self, sources: &SourceSet) -> String {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let text = match self.origin {
            Some(o) => format!("{}: {kind}: {}", sources.describe(o), self.message),
            None => format!("{kind}: {}", self.message),
        };
        escape_controls(&text).into_owned()
    }

    /// The full text: headline, source line with caret, help.
    pub fn render(&self, sources: &SourceSet) -> String {
        let report = Report::new(self, sources);
        let mut out = String::new();
        let handler =
            miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                .with_context_lines(1);
        if handler.render_report(&mut out, &report).is_err() {
            return self.headline(sources);
        }
        out
    }
}

/// Errors from reading or deriving an L-system: one or more diagnostics, plus the sources
/// they point into so they can be rendered.
#[derive(Debug, Clone)]
pub struct Error {
    pub diagnostics: Vec<Diagnostic>,
    pub sources: SourceSet,
}

impl Error {
    pub fn new(diagnostics: Vec<Diagnostic>, sources: SourceSet) -> Self {
        Error {
            diagnostics,
            sources,
        }
    }

    /// An error without a source position (e.g. a file that cannot be read).
    pub fn plain(message: impl Into<String>) -> Self {
        Error::new(vec![Diagnostic::error(None, message)], SourceSet::new())
    }

    /// All diagnostics rendered with source lines and carets.
    pub fn render(&self) -> String {
        self.diagnostics
            .iter()
            .map(|d| d.render(&self.sources))
            .collect::<Vec<_>>()
            .join("")
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lines: Vec<String> = self
            .diagnostics
            .iter()
            .map(|d| d.headline(&self.sources))
            .collect();
        write!(f, "{}", lines.join("\n"))
    }
}

impl std::error::Error for Error {}

/// `text` with its control characters (escape bytes, carriage returns, NUL, …; not tabs
/// or newlines) written as `\u{1b}`, so that bytes from a file cannot drive the terminal a
/// message is printed to.
pub fn escape_controls(text: &str) -> Cow<'_, str> {
    if !text.chars().any(is_escaped) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        push_escaped(&mut out, c);
    }
    Cow::Owned(out)
}

fn is_escaped(c: char) -> bool {
    c.is_control() && c != '\t' && c != '\n'
}

fn push_escaped(out: &mut String, c: char) {
    if is_escaped(c) {
        let _ = write!(out, "\\u{{{:x}}}", c as u32);
    } else {
        out.push(c);
    }
}

/// Lines longer than this many characters are shown as this many around the column (the
/// diagnostics library cannot pad past column 65 535, and nobody reads such a line whole).
const SNIPPET_WIDTH: usize = 120;

/// The lines miette draws for one diagnostic: the problem's line and one either side, cut
/// to a window around the column on long lines, control characters escaped. It tells
/// miette the true line and column, whatever was cut.
struct Snippet {
    name: String,
    /// The lines shown, joined by `\n`.
    text: String,
    /// 0-based line number of the first line shown.
    first_line: usize,
    /// Byte offset of the problem in `text`, and its length there.
    label: (usize, usize),
    /// 0-based column (characters) of the problem in its file.
    label_col: usize,
}

impl Snippet {
    fn new(file: &SourceFile, offset: usize, len: usize) -> Snippet {
        let text = &*file.text;
        let mut start = offset.min(text.len());
        while !text.is_char_boundary(start) {
            start -= 1;
        }
        let (line, col) = file.line_col(start as u32);
        let (line, col) = (line as usize - 1, col as usize - 1);
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let mut end = (start + len).min(line_end);
        while !text.is_char_boundary(end) {
            end += 1;
        }
        let span_chars = text[start..end].chars().count();
        let this = &text[line_start..line_end];
        let width = this.chars().count();
        let (w0, w1) = if width <= SNIPPET_WIDTH {
            (0, width)
        } else {
            let w0 = col.saturating_sub(SNIPPET_WIDTH / 2);
            let w1 = (w0 + SNIPPET_WIDTH).min(width);
            (w1.saturating_sub(SNIPPET_WIDTH), w1)
        };
        let before = text[..line_start.saturating_sub(1)]
            .rfind('\n')
            .map(|i| &text[i + 1..line_start - 1])
            .or_else(|| (line_start > 0).then(|| &text[..line_start - 1]));
        let after = (line_end < text.len()).then(|| {
            let rest = &text[line_end + 1..];
            &rest[..rest.find('\n').unwrap_or(rest.len())]
        });
        let mut out = String::new();
        let mut first_line = line;
        if let Some(b) = before {
            show(&mut out, b, w0, w1, None);
            out.push('\n');
            first_line -= 1;
        }
        let base = out.len();
        let (a, b) = show(&mut out, this, w0, w1, Some((col, col + span_chars)));
        let label = (base + a, b - a);
        if let Some(n) = after {
            out.push('\n');
            show(&mut out, n, w0, w1, None);
        }
        Snippet {
            name: file.path.display().to_string(),
            text: out,
            first_line,
            label,
            label_col: col,
        }
    }
}

/// Appends characters `w0..w1` of `line` (an ellipsis marking what is cut), control
/// characters escaped; returns where the characters `span` start and end in what it
/// appended.
fn show(
    out: &mut String,
    line: &str,
    w0: usize,
    w1: usize,
    span: Option<(usize, usize)>,
) -> (usize, usize) {
    let line = line.strip_suffix('\r').unwrap_or(line);
    let base = out.len();
    let (mut a, mut b) = (None, None);
    if w0 > 0 {
        out.push('…');
    }
    let mut count = 0;
    for (i, c) in line.chars().enumerate().skip(w0).take(w1 - w0) {
        if let Some((s, e)) = span {
            if i == s {
                a = Some(out.len() - base);
            }
            if i == e {
                b = Some(out.len() - base);
            }
        }
        push_escaped(out, c);
        count = i + 1;
    }
    let shown = out.len() - base;
    if count < line.chars().count() && w1 < line.chars().count() {
        out.push('…');
    }
    let a = a.unwrap_or(shown);
    (a, b.unwrap_or(shown).max(a))
}

impl miette::SourceCode for Snippet {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let inner = self
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        let column = if span.offset() == self.label.0 {
            self.label_col
        } else {
            inner.column()
        };
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line() + self.first_line,
            column,
            inner.line_count(),
        )))
    }
}

/// Adapter that lets miette draw one [`Diagnostic`].
struct Report {
    headline: String,
    help: Option<String>,
    severity: Severity,
    source: Option<Snippet>,
    labels: Vec<miette::LabeledSpan>,
}

impl Report {
    fn new(d: &Diagnostic, sources: &SourceSet) -> Self {
        let mut source = None;
        let mut labels = Vec::new();
        if let Some(o) = d.origin
            && let Some(file) = sources.get(o.file)
        {
            let snippet = Snippet::new(file, o.offset as usize, d.len as usize);
            let label = d.label.as_deref().map(|l| escape_controls(l).into_owned());
            labels.push(miette::LabeledSpan::new(
                label,
                snippet.label.0,
                snippet.label.1,
            ));
            source = Some(snippet);
        }
        Report {
            headline: d.headline(sources),
            help: d.help.as_deref().map(|h| escape_controls(h).into_owned()),
            severity: d.severity,
            source,
            labels,
        }
    }
}

impl fmt::Debug for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl std::error::Error for Report {}

impl miette::Diagnostic for Report {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display + 'a>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.source.as_ref().map(|s| s as &dyn miette::SourceCode)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        if self.labels.is_empty() {
            None
        } else {
            Some(Box::new(self.labels.clone().into_iter()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_position_line_and_caret() {
        let mut s = SourceSet::new();
        let id = s.add(SourceFile::new("plant.l", "Axiom: A\nA --> B(foo)\n"));
        let d = Diagnostic::error(
            Some(Origin {
                file: id,
                offset: 17,
            }),
            "unknown identifier `foo`",
        )
        .with_len(3)
        .with_label("not defined");
        let text = d.render(&s);
        assert!(
            text.contains("plant.l:2:9: error: unknown identifier `foo`"),
            "{text}"
        );
        assert!(text.contains("A --> B(foo)"), "{text}");
        assert!(text.contains("not defined"), "{text}");
    }

    fn at(text: &str, offset: u32, len: usize) -> String {
        let mut s = SourceSet::new();
        let id = s.add(SourceFile::new("plant.l", text));
        Diagnostic::error(Some(Origin { file: id, offset }), "unknown module")
            .with_len(len)
            .with_label("here")
            .render(&s)
    }

    #[test]
    fn a_column_past_65535_is_shown_around_the_column() {
        // The diagnostics library pads to the column and panics past u16::MAX.
        let text = format!(
            "Axiom: A\n{}QR{}\nA --> B\n",
            "A".repeat(99_989),
            "B".repeat(50)
        );
        let offset = (9 + 99_989) as u32;
        let out = at(&text, offset, 2);
        assert!(
            out.contains("plant.l:2:99990: error: unknown module"),
            "{out}"
        );
        assert!(out.contains("[plant.l:2:99990]"), "{out}");
        // Line numbers are the file's; the shown part of line 2 is a window with the caret
        // under `QR`.
        let lines: Vec<&str> = out.lines().collect();
        let row = lines
            .iter()
            .position(|l| l.contains("QR"))
            .expect("the line");
        assert!(lines[row].trim_start().starts_with("2 │ …"), "{out}");
        assert!(lines[row].chars().count() < 200, "{out}");
        assert!(lines[row - 1].trim_start().starts_with("1 │"), "{out}");
        let col_q = lines[row].chars().position(|c| c == 'Q').unwrap();
        let caret = lines[row + 1]
            .chars()
            .position(|c| c != ' ' && c != '·')
            .unwrap();
        assert_eq!(caret, col_q, "{out}");
        // Near the end of the line the window ends there, without an ellipsis.
        let out = at(&text, (9 + 99_989 + 2 + 49) as u32, 1);
        assert!(out.contains("plant.l:2:100041"), "{out}");
        assert!(out.lines().any(|l| l.ends_with("BBB")), "{out}");
        // Near its start, from the start.
        let long = format!("Axiom: A {}\n", "F".repeat(200_000));
        let out = at(&long, 7, 1);
        assert!(out.contains("plant.l:1:8"), "{out}");
        assert!(
            out.lines()
                .any(|l| l.contains("1 │ Axiom: A FFF") && l.ends_with('…')),
            "{out}"
        );
    }

    #[test]
    fn control_characters_are_escaped_in_messages_and_lines() {
        let mut s = SourceSet::new();
        let id = s.add(SourceFile::new("plant.l", "Axiom: A\x1b[2J\rB\n"));
        let d = Diagnostic::error(
            Some(Origin {
                file: id,
                offset: 8,
            }),
            "unknown `\x1b[2J`",
        )
        .with_label("bad \x07")
        .with_help("remove \x1b");
        let out = d.render(&s);
        assert!(
            !out.contains('\x1b') && !out.contains('\x07') && !out.contains('\r'),
            "{out:?}"
        );
        assert!(
            out.contains("plant.l:1:9: error: unknown `\\u{1b}[2J`"),
            "{out}"
        );
        assert!(out.contains("Axiom: A\\u{1b}[2J\\u{d}B"), "{out}");
        assert!(
            out.contains("bad \\u{7}") && out.contains("remove \\u{1b}"),
            "{out}"
        );
        // The caret is under the escaped byte.
        let lines: Vec<&str> = out.lines().collect();
        let row = lines.iter().position(|l| l.contains("Axiom")).unwrap();
        let col = lines[row].find('\\').unwrap();
        let caret = lines[row + 1].find('─').unwrap();
        assert_eq!(
            lines[row][..col].chars().count(),
            lines[row + 1][..caret].chars().count(),
            "{out}"
        );
        assert_eq!(escape_controls("tab\tok\n"), "tab\tok\n");
        assert_eq!(d.headline(&s), "plant.l:1:9: error: unknown `\\u{1b}[2J`");
    }
}
