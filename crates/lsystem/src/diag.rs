//! Diagnostics: errors and warnings with a position in an original source file.
//!
//! Every message is rendered as `file:line:col: message` followed by the source line and a
//! caret (drawn by miette), so users can jump to it from an editor.

use crate::source::{Origin, SourceSet};
use std::fmt;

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
        match self.origin {
            Some(o) => format!("{}: {kind}: {}", sources.describe(o), self.message),
            None => format!("{kind}: {}", self.message),
        }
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

/// Adapter that lets miette draw one [`Diagnostic`].
struct Report {
    headline: String,
    help: Option<String>,
    severity: Severity,
    source: Option<miette::NamedSource<String>>,
    labels: Vec<miette::LabeledSpan>,
}

impl Report {
    fn new(d: &Diagnostic, sources: &SourceSet) -> Self {
        let mut source = None;
        let mut labels = Vec::new();
        if let Some(o) = d.origin
            && let Some(file) = sources.get(o.file)
        {
            let text = file.text.to_string();
            let start = (o.offset as usize).min(text.len());
            let len = (d.len as usize).min(text.len() - start);
            // Keep the caret on the line where the problem starts.
            let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
            let len = len.min(line_end - start);
            labels.push(miette::LabeledSpan::new(d.label.clone(), start, len));
            source = Some(miette::NamedSource::new(
                file.path.display().to_string(),
                text,
            ));
        }
        Report {
            headline: d.headline(sources),
            help: d.help.clone(),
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
    use crate::source::SourceFile;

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
}
