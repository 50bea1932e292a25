//! Preprocessing tokens, as the C preprocessor sees them (C11 §6.4, with GCC's `$` in
//! identifiers). Comments become a single space; newlines are kept because directives and
//! cpfg's own grammar are line-based.

use crate::source::Origin;
use std::rc::Rc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Ident,
    /// A pp-number: `1`, `.5`, `1e-3`, `0x1F`, `3F` (one token even if not a valid number).
    Number,
    Str,
    Char,
    /// Spaces, tabs and comments (a comment is one space).
    Space,
    Newline,
    /// `#` or `##`.
    Hash,
    HashHash,
    /// Any other single character.
    Punct,
}

#[derive(Debug, Clone)]
pub struct Token {
    pub kind: Kind,
    pub text: Rc<str>,
    pub origin: Origin,
    /// True when `text` is an exact copy of the source at `origin` (offsets inside the token
    /// map one to one); false for text made by macro expansion.
    pub literal: bool,
    /// Macros that must not expand this token again (the "hide set" of C's rescanning rule).
    pub hide: Rc<[u32]>,
    /// Newlines of the source swallowed inside this token (multi-line comments).
    pub newlines: u32,
}

impl Token {
    pub fn is(&self, kind: Kind, text: &str) -> bool {
        self.kind == kind && &*self.text == text
    }

    pub fn is_punct(&self, c: char) -> bool {
        self.kind == Kind::Punct && self.text.len() == c.len_utf8() && self.text.starts_with(c)
    }

    pub fn is_blank(&self) -> bool {
        self.kind == Kind::Space
    }
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == '$'
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '$'
}

/// A problem found while tokenizing: a warning (cpp goes on) unless `error`.
#[derive(Debug, Clone)]
pub struct LexIssue {
    pub offset: u32,
    pub message: String,
    /// The file cannot be read on: a comment that never ends swallows the rest of it.
    pub error: bool,
}

/// Tokenizes `text` (already spliced: no backslash-newlines) of file `file`.
/// `map` turns an offset in `text` into an offset in the original file.
pub fn tokenize(
    text: &str,
    file: u32,
    map: &dyn Fn(usize) -> u32,
    issues: &mut Vec<LexIssue>,
) -> Vec<Token> {
    let empty: Rc<[u32]> = Rc::from(Vec::new());
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let start = i;
        let c = text[i..].chars().next().unwrap_or('\0');
        let mut newlines = 0;
        let kind = match c {
            '\n' => {
                i += 1;
                Kind::Newline
            }
            ' ' | '\t' | '\r' | '\x0b' | '\x0c' => {
                while i < text.len() && matches!(bytes[i], b' ' | b'\t' | b'\r' | 0x0b | 0x0c) {
                    i += 1;
                }
                Kind::Space
            }
            '/' if text[i..].starts_with("//") => {
                while i < text.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                Kind::Space
            }
            '/' if text[i..].starts_with("/*") => {
                match text[i + 2..].find("*/") {
                    Some(e) => {
                        newlines = text[i..i + 2 + e].matches('\n').count() as u32;
                        i += e + 4;
                    }
                    None => {
                        issues.push(LexIssue {
                            offset: map(i),
                            message: "unterminated comment: this `/*` has no closing `*/`".into(),
                            error: true,
                        });
                        newlines = text[i..].matches('\n').count() as u32;
                        i = text.len();
                    }
                }
                Kind::Space
            }
            c if is_ident_start(c) => {
                i += 1;
                while i < text.len() && is_ident_char(bytes[i] as char) {
                    i += 1;
                }
                Kind::Ident
            }
            c if c.is_ascii_digit()
                || (c == '.' && bytes.get(i + 1).is_some_and(|b| b.is_ascii_digit())) =>
            {
                i = scan_pp_number(bytes, i);
                Kind::Number
            }
            '"' | '\'' => match scan_quoted(bytes, i) {
                Some(end) => {
                    i = end;
                    if c == '"' { Kind::Str } else { Kind::Char }
                }
                None => {
                    // cpp warns about a lone quote and keeps it as one character.
                    i += 1;
                    Kind::Punct
                }
            },
            '#' => {
                if text[i..].starts_with("##") {
                    i += 2;
                    Kind::HashHash
                } else {
                    i += 1;
                    Kind::Hash
                }
            }
            c => {
                i += c.len_utf8();
                Kind::Punct
            }
        };
        let text_of = if kind == Kind::Space && (text[start..i].starts_with('/')) {
            " "
        } else {
            &text[start..i]
        };
        out.push(Token {
            kind,
            text: Rc::from(text_of),
            origin: Origin {
                file,
                offset: map(start),
            },
            literal: text_of.len() == i - start,
            hide: empty.clone(),
            newlines,
        });
    }
    out
}

fn scan_pp_number(bytes: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < bytes.len() {
        let b = bytes[i];
        let exponent_sign =
            matches!(b, b'+' | b'-') && matches!(bytes[i - 1], b'e' | b'E' | b'p' | b'P');
        if exponent_sign || b.is_ascii_alphanumeric() || b == b'.' || b == b'_' {
            i += 1;
        } else {
            break;
        }
    }
    i
}

/// End (exclusive) of a string or character literal starting at `i`, if it ends on this line.
fn scan_quoted(bytes: &[u8], i: usize) -> Option<usize> {
    let quote = bytes[i];
    let mut j = i + 1;
    while j < bytes.len() {
        match bytes[j] {
            b'\\' => j += 2,
            b'\n' => return None,
            b if b == quote => return Some(j + 1),
            _ => j += 1,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(s: &str) -> Vec<(Kind, String)> {
        let mut issues = Vec::new();
        tokenize(s, 0, &|o| o as u32, &mut issues)
            .into_iter()
            .map(|t| (t.kind, t.text.to_string()))
            .collect()
    }

    #[test]
    fn identifiers_numbers_and_comments() {
        let t = kinds("FA(1.5e-3)/*c*/x$ // end\n");
        let texts: Vec<&str> = t.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(texts, ["FA", "(", "1.5e-3", ")", " ", "x$", " ", " ", "\n"]);
        assert_eq!(t[0].0, Kind::Ident);
        assert_eq!(t[2].0, Kind::Number);
    }

    #[test]
    fn lone_quote_is_punctuation() {
        let t = kinds("A'B\n");
        assert_eq!(t[1], (Kind::Punct, "'".to_string()));
        let t = kinds("@L(\"a b\")");
        assert_eq!(t[3], (Kind::Str, "\"a b\"".to_string()));
    }
}
