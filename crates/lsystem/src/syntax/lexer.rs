//! cpfg's lexer, in its two modes (cpfg-grammar notes §1): *symbol mode* for module strings,
//! where every character is one module symbol, and *expression mode* for conditions, blocks
//! and parameters. Lines matter: a production ends at the end of a line, a newline followed
//! by a TAB continues the line, and newlines inside `{ }` blocks are blanks.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keyword {
    Lsystem,
    Seed,
    DerivationLength,
    MaximumDepth,
    Consider,
    Ignore,
    Axiom,
    Define,
    RingLsystem,
    Start,
    End,
    StartEach,
    EndEach,
    Homomorphism,
    Decomposition,
    Warnings,
    NoWarnings,
    Endlsystem,
}

impl Keyword {
    pub fn spelling(self) -> &'static str {
        match self {
            Keyword::Lsystem => "Lsystem:",
            Keyword::Seed => "seed:",
            Keyword::DerivationLength => "derivation length:",
            Keyword::MaximumDepth => "maximum depth:",
            Keyword::Consider => "consider:",
            Keyword::Ignore => "ignore:",
            Keyword::Axiom => "Axiom:",
            Keyword::Define => "define:",
            Keyword::RingLsystem => "ring lsystem",
            Keyword::Start => "Start:",
            Keyword::End => "End:",
            Keyword::StartEach => "StartEach:",
            Keyword::EndEach => "EndEach:",
            Keyword::Homomorphism => "homomorphism",
            Keyword::Decomposition => "decomposition",
            Keyword::Warnings => "warnings",
            Keyword::NoWarnings => "no warnings",
            Keyword::Endlsystem => "endlsystem",
        }
    }
}

/// A token of symbol mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymTok {
    Eol,
    Eof,
    /// `*` (also a stray `)`, which cpfg reads as `*`).
    Star,
    Colon,
    Arrow {
        object: bool,
    },
    Lt,
    Gt,
    LParen,
    Keyword(Keyword),
    Symbol(u8),
}

/// A token of expression mode.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprTok {
    Eol,
    Eof,
    Number(f64),
    /// A malformed number such as `1.2.3` or `2x`.
    BadNumber,
    Ident(String),
    Str(String),
    /// A `"` with no closing `"` on its line.
    UnterminatedStr,
    Op(&'static str),
    Arrow {
        object: bool,
    },
    Keyword(Keyword),
}

const OPS: [&str; 28] = [
    "==", "!=", "<>", "<=", ">=", "&&", "||", "<", ">", "!", "&", "+", "-", "*", "/", "%", "^",
    "?", ":", ";", ",", "(", ")", "[", "]", "{", "}", "=",
];

#[derive(Debug, Clone)]
pub struct Lexer<'a> {
    src: &'a [u8],
    pub pos: usize,
    /// Start of the token returned last.
    pub start: usize,
    brace_depth: u32,
    /// Characters dropped in expression mode (cpfg ignores them), by position.
    pub dropped: Vec<usize>,
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a str) -> Self {
        Lexer {
            src: src.as_bytes(),
            pos: 0,
            start: 0,
            brace_depth: 0,
            dropped: Vec::new(),
        }
    }

    pub fn text(&self, start: usize, end: usize) -> &'a str {
        std::str::from_utf8(&self.src[start.min(end)..end.min(self.src.len())]).unwrap_or("")
    }

    fn byte(&self, i: usize) -> u8 {
        self.src.get(i).copied().unwrap_or(0)
    }

    /// Skips blanks; a newline is a blank when a TAB follows it or inside `{ }`.
    pub fn skip_blanks(&mut self) {
        loop {
            match self.byte(self.pos) {
                b' ' | b'\t' | b'\r' | 0x0b | 0x0c => self.pos += 1,
                b'\n' if self.byte(self.pos + 1) == b'\t' || self.brace_depth > 0 => self.pos += 1,
                _ => return,
            }
        }
    }

    /// The token returned last was an end of line (or the end of the file).
    pub fn last_was_eol(&self) -> bool {
        self.start >= self.src.len()
            || (self.src[self.start] == b'\n' && self.pos == self.start + 1)
    }

    pub fn at_eof(&self) -> bool {
        self.pos >= self.src.len()
    }

    /// The keyword starting at `i`, with its length.
    fn keyword_at(&self, i: usize) -> Option<(Keyword, usize)> {
        let rest = &self.src[i.min(self.src.len())..];
        let first = *rest.first()?;
        if !first.is_ascii_alphabetic() {
            return None;
        }
        let mut best: Option<(Keyword, usize)> = None;
        for &(kw, pattern) in KEYWORD_PATTERNS {
            if let Some(n) = match_pattern(rest, pattern)
                && best.is_none_or(|(_, m)| n > m)
            {
                best = Some((kw, n));
            }
        }
        best
    }

    /// Next token in symbol mode.
    pub fn sym(&mut self) -> SymTok {
        self.skip_blanks();
        self.start = self.pos;
        let Some(&c) = self.src.get(self.pos) else {
            return SymTok::Eof;
        };
        if let Some((kw, n)) = self.keyword_at(self.pos) {
            self.pos += n;
            return SymTok::Keyword(kw);
        }
        self.pos += 1;
        match c {
            b'\n' => SymTok::Eol,
            b'*' | b')' => SymTok::Star,
            b':' => SymTok::Colon,
            b'<' => SymTok::Lt,
            b'>' => SymTok::Gt,
            b'(' => SymTok::LParen,
            b'-' if self.byte(self.pos) == b'-' && self.byte(self.pos + 1) == b'>' => {
                self.pos += 2;
                SymTok::Arrow { object: false }
            }
            b'-' if self.byte(self.pos) == b'o' && self.byte(self.pos + 1) == b'>' => {
                self.pos += 2;
                SymTok::Arrow { object: true }
            }
            c => SymTok::Symbol(c),
        }
    }

    pub fn peek_sym(&self) -> SymTok {
        self.clone().sym()
    }

    /// Next token in expression mode. `{` and `}` open and close blocks.
    pub fn expr(&mut self) -> ExprTok {
        loop {
            self.skip_blanks();
            self.start = self.pos;
            let Some(&c) = self.src.get(self.pos) else {
                return ExprTok::Eof;
            };
            if c == b'\n' {
                self.pos += 1;
                return ExprTok::Eol;
            }
            if let Some((kw, n)) = self.keyword_at(self.pos) {
                self.pos += n;
                return ExprTok::Keyword(kw);
            }
            if c.is_ascii_digit() || (c == b'.' && self.byte(self.pos + 1).is_ascii_digit()) {
                return self.number();
            }
            if c.is_ascii_alphabetic() {
                let s = self.pos;
                while self.byte(self.pos).is_ascii_alphanumeric() || self.byte(self.pos) == b'_' {
                    self.pos += 1;
                }
                return ExprTok::Ident(self.text(s, self.pos).to_string());
            }
            if c == b'"' {
                return self.string();
            }
            if self.src[self.pos..].starts_with(b"-->") {
                self.pos += 3;
                return ExprTok::Arrow { object: false };
            }
            if self.src[self.pos..].starts_with(b"-o>") {
                self.pos += 3;
                return ExprTok::Arrow { object: true };
            }
            if let Some(op) = OPS
                .iter()
                .find(|op| self.src[self.pos..].starts_with(op.as_bytes()))
            {
                self.pos += op.len();
                match *op {
                    "{" => self.brace_depth += 1,
                    "}" => self.brace_depth = self.brace_depth.saturating_sub(1),
                    _ => {}
                }
                return ExprTok::Op(op);
            }
            // cpfg drops characters it has no rule for (`\`, a lone `|`, `$`, `_`, ...).
            self.dropped.push(self.pos);
            self.pos += std::str::from_utf8(&self.src[self.pos..])
                .ok()
                .and_then(|s| s.chars().next())
                .map_or(1, char::len_utf8);
        }
    }

    pub fn peek_expr(&self) -> ExprTok {
        self.clone().expr()
    }

    fn number(&mut self) -> ExprTok {
        let s = self.pos;
        while self.byte(self.pos).is_ascii_digit() {
            self.pos += 1;
        }
        if self.byte(self.pos) == b'.' {
            self.pos += 1;
            while self.byte(self.pos).is_ascii_digit() {
                self.pos += 1;
            }
        }
        // An exponent (cpfg wants a `.` before it; sprig also takes `1e5`).
        if matches!(self.byte(self.pos), b'e' | b'E') {
            let mut j = self.pos + 1;
            if matches!(self.byte(j), b'+' | b'-') {
                j += 1;
            }
            if self.byte(j).is_ascii_digit() {
                while self.byte(j).is_ascii_digit() {
                    j += 1;
                }
                self.pos = j;
            }
        }
        let text = self.text(s, self.pos);
        let bad = self.byte(self.pos).is_ascii_alphanumeric()
            || self.byte(self.pos) == b'_'
            || (self.byte(self.pos) == b'.' && self.byte(self.pos + 1).is_ascii_digit());
        if bad {
            while self.byte(self.pos).is_ascii_alphanumeric()
                || matches!(self.byte(self.pos), b'_' | b'.')
            {
                self.pos += 1;
            }
            return ExprTok::BadNumber;
        }
        match text.parse::<f64>() {
            Ok(v) => ExprTok::Number(v),
            Err(_) => ExprTok::BadNumber,
        }
    }

    /// `"..."` on one line; `\n`, `\t`, `\r` are control characters and `\X` is `X`. cpfg
    /// ends a string without its closing `"` at the end of the line, taking what follows
    /// (`printf("x);`) into it; sprig calls that an error at the opening quote.
    fn string(&mut self) -> ExprTok {
        self.pos += 1;
        let mut out = String::new();
        let mut chars = self.text(self.pos, self.src.len()).char_indices();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    self.pos += i + 1;
                    return ExprTok::Str(out);
                }
                '\n' => {
                    // The newline stays: the line ends here.
                    self.pos += i;
                    return ExprTok::UnterminatedStr;
                }
                '\\' => match chars.next() {
                    Some((_, 'n')) => out.push('\n'),
                    Some((_, 't')) => out.push('\t'),
                    Some((_, 'r')) => out.push('\r'),
                    Some((_, '\n')) | None => {
                        self.pos = self.src.len().min(self.pos + i + 1);
                        return ExprTok::UnterminatedStr;
                    }
                    Some((_, c)) => out.push(c),
                },
                c => out.push(c),
            }
        }
        self.pos = self.src.len();
        ExprTok::UnterminatedStr
    }
}

/// Keyword spellings: `A|a` alternatives, `?` an optional space, other bytes literal.
const KEYWORD_PATTERNS: &[(Keyword, &str)] = &[
    (Keyword::Lsystem, "L|lsystem:"),
    (Keyword::Seed, "S|seed:"),
    (Keyword::DerivationLength, "D|derivation?L|length:"),
    (Keyword::MaximumDepth, "M|maximum D|depth:"),
    (Keyword::Consider, "C|consider:"),
    (Keyword::Ignore, "I|ignore:"),
    (Keyword::Axiom, "A|axiom:"),
    (Keyword::Define, "D|define:"),
    (Keyword::RingLsystem, "R|ring L|lsystem"),
    (Keyword::Start, "S|start:"),
    (Keyword::End, "E|end:"),
    (Keyword::StartEach, "S|start?E|each:"),
    (Keyword::EndEach, "E|end?E|each:"),
    (Keyword::Homomorphism, "H|homomorphism"),
    (Keyword::Decomposition, "D|decomposition"),
    (Keyword::Warnings, "warnings"),
    (Keyword::NoWarnings, "no warnings"),
    (Keyword::Endlsystem, "E|endL|lsystem"),
];

/// Length of the match of `pattern` at the start of `text`.
fn match_pattern(text: &[u8], pattern: &str) -> Option<usize> {
    let p = pattern.as_bytes();
    let (mut i, mut j) = (0, 0);
    while j < p.len() {
        if j + 2 < p.len() && p[j + 1] == b'|' {
            let c = *text.get(i)?;
            if c != p[j] && c != p[j + 2] {
                return None;
            }
            i += 1;
            j += 3;
        } else if p[j] == b'?' {
            if text.get(i) == Some(&b' ') {
                i += 1;
            }
            j += 1;
        } else {
            if text.get(i) != Some(&p[j]) {
                return None;
            }
            i += 1;
            j += 1;
        }
    }
    // `homomorphism` and `decomposition` take an optional colon.
    if matches!(pattern, "H|homomorphism" | "D|decomposition") && text.get(i) == Some(&b':') {
        i += 1;
    }
    Some(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn syms(s: &str) -> Vec<SymTok> {
        let mut lx = Lexer::new(s);
        let mut v = Vec::new();
        loop {
            let t = lx.sym();
            if t == SymTok::Eof {
                return v;
            }
            v.push(t);
        }
    }

    #[test]
    fn symbol_mode() {
        use SymTok::*;
        assert_eq!(
            syms("@Gc --> *\n\tA"),
            [
                Symbol(b'@'),
                Symbol(b'G'),
                Symbol(b'c'),
                Arrow { object: false },
                Star,
                Symbol(b'A')
            ]
        );
        assert_eq!(
            syms("a-o>b\n"),
            [Symbol(b'a'), Arrow { object: true }, Symbol(b'b'), Eol]
        );
        assert_eq!(
            syms("AXIOM End: x"),
            [
                Symbol(b'A'),
                Symbol(b'X'),
                Symbol(b'I'),
                Symbol(b'O'),
                Symbol(b'M'),
                Keyword(self::Keyword::End),
                Symbol(b'x')
            ]
        );
    }

    #[test]
    fn keywords() {
        for (text, kw) in [
            ("Derivation Length:", Keyword::DerivationLength),
            ("derivationlength:", Keyword::DerivationLength),
            ("Start Each:", Keyword::StartEach),
            ("Endlsystem", Keyword::Endlsystem),
            ("homomorphism:", Keyword::Homomorphism),
            ("ring lsystem", Keyword::RingLsystem),
        ] {
            let mut lx = Lexer::new(text);
            assert_eq!(lx.sym(), SymTok::Keyword(kw), "{text}");
            assert!(lx.at_eof(), "{text}");
        }
    }

    #[test]
    fn expression_mode() {
        let mut lx = Lexer::new("x1 <> 2.5e-1 \\ 1.e5 -->\"a\\tb\" 1.2.3");
        assert_eq!(lx.expr(), ExprTok::Ident("x1".into()));
        assert_eq!(lx.expr(), ExprTok::Op("<>"));
        assert_eq!(lx.expr(), ExprTok::Number(0.25));
        assert_eq!(lx.expr(), ExprTok::Number(1e5));
        assert_eq!(lx.dropped.len(), 1);
        assert_eq!(lx.expr(), ExprTok::Arrow { object: false });
        assert_eq!(lx.expr(), ExprTok::Str("a\tb".into()));
        assert_eq!(lx.expr(), ExprTok::BadNumber);
    }

    #[test]
    fn newlines_in_braces_are_blanks() {
        let mut lx = Lexer::new("{ a\n b }\n");
        assert_eq!(lx.expr(), ExprTok::Op("{"));
        assert_eq!(lx.expr(), ExprTok::Ident("a".into()));
        assert_eq!(lx.expr(), ExprTok::Ident("b".into()));
        assert_eq!(lx.expr(), ExprTok::Op("}"));
        assert_eq!(lx.expr(), ExprTok::Eol);
    }
}
