//! The parser of preprocessed L-system text (cpfg manual §2–4, cpfg-grammar notes §2–4).
//! It recovers at line ends so that one run reports every bad line.

use super::ast::*;
use super::lexer::{ExprTok, Keyword, Lexer, SymTok};

/// A problem found by the parser, at a byte range of the preprocessed text.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxIssue {
    pub at: usize,
    pub len: usize,
    pub message: String,
    pub help: Option<String>,
    pub warning: bool,
}

/// The parsed file: its L-systems, string literals and problems.
#[derive(Debug, Default)]
pub struct ParsedFile {
    pub lsystems: Vec<LSystemAst>,
    /// Every string literal in order of appearance; a literal's value is its index.
    pub strings: Vec<String>,
    /// Where each string literal starts (offset in the preprocessed text).
    pub string_sites: Vec<u32>,
    pub issues: Vec<SyntaxIssue>,
}

/// Functions of cpfg's expression language and sprig's additions (thesis App. B).
pub const FUNCTIONS: &[&str] = &[
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "exp",
    "log",
    "sqrt",
    "fabs",
    "floor",
    "ceil",
    "trunc",
    "sign",
    "ran",
    "nran",
    "bran",
    "biran",
    "srand",
    "func",
    "curveX",
    "curveY",
    "curveZ",
    "curveGAL",
    "stop",
    "inblob",
    "play",
    "SetDerivationLength",
    "GetDerivationLength",
    "vvXmin",
    "vvXmax",
    "vvYmin",
    "vvYmax",
    "vvZmin",
    "vvZmax",
    "vvScale",
    "Display",
    "printf",
    "fprintf",
    "fscanf",
    "fopen",
    "fclose",
    "fflush",
    "ambR",
    "ambG",
    "ambB",
    "difR",
    "difG",
    "difB",
    "spcR",
    "spcG",
    "spcB",
    "coef",
];

const MAX_ISSUES: usize = 50;

/// A syntax error: the parser skips to the end of the line and goes on.
struct Bail;

type PResult<T> = Result<T, Bail>;

pub fn parse(text: &str) -> ParsedFile {
    let mut p = Parser {
        lx: Lexer::new(text),
        out: ParsedFile::default(),
        depth: 0,
        item_start: 0,
    };
    p.file();
    let dropped = std::mem::take(&mut p.lx.dropped);
    for at in dropped.into_iter().take(MAX_ISSUES) {
        let c = p.lx.text(at, at + 1).chars().next().unwrap_or('?');
        p.out.issues.push(SyntaxIssue {
            at,
            len: 1,
            message: format!(
                "character `{c}` has no meaning in an expression and is ignored (as cpfg does)"
            ),
            help: None,
            warning: true,
        });
    }
    p.out
}

struct Parser<'a> {
    lx: Lexer<'a>,
    out: ParsedFile,
    /// Nesting of expressions and blocks, bounded so that no input exhausts the stack.
    depth: u32,
    /// Where the item (line) being parsed began.
    item_start: usize,
}

/// Deepest nesting of parentheses, operators and blocks accepted.
const MAX_DEPTH: u32 = 100;

impl Parser<'_> {
    fn issue(&mut self, at: usize, len: usize, message: String, help: Option<&str>, warning: bool) {
        if self.out.issues.iter().filter(|i| !i.warning).count() >= MAX_ISSUES && !warning {
            return;
        }
        self.out.issues.push(SyntaxIssue {
            at,
            len: len.max(1),
            message,
            help: help.map(str::to_string),
            warning,
        });
    }

    fn error<T>(&mut self, at: usize, len: usize, message: impl Into<String>) -> PResult<T> {
        self.issue(at, len, message.into(), None, false);
        Err(Bail)
    }

    fn error_help<T>(
        &mut self,
        at: usize,
        len: usize,
        message: impl Into<String>,
        help: &str,
    ) -> PResult<T> {
        self.issue(at, len, message.into(), Some(help), false);
        Err(Bail)
    }

    /// Skips to just after the end of the current line (outside braces). When the error was
    /// met at the end of the line, the line is already over — unless nothing was read since
    /// the item began, then the line is skipped anyway so that parsing always moves on.
    fn recover(&mut self) {
        if self.lx.last_was_eol() && self.lx.pos > self.item_start {
            return;
        }
        loop {
            match self.lx.expr() {
                ExprTok::Eol | ExprTok::Eof => return,
                _ => {}
            }
        }
    }

    fn skip_eols(&mut self) {
        while self.lx.peek_sym() == SymTok::Eol {
            self.lx.sym();
        }
    }

    fn expect_eol(&mut self, what: &str) -> PResult<()> {
        match self.lx.sym() {
            SymTok::Eol | SymTok::Eof => Ok(()),
            _ => {
                let (s, p) = (self.lx.start, self.lx.pos);
                let found = self.lx.text(s, p).to_string();
                self.error(
                    s,
                    p - s,
                    format!("unexpected `{found}` after {what}: expected the end of the line"),
                )
            }
        }
    }

    fn file(&mut self) {
        loop {
            self.skip_eols();
            match self.lx.peek_sym() {
                SymTok::Eof => break,
                SymTok::Keyword(Keyword::Lsystem) => {
                    self.lx.sym();
                    let ls = self.lsystem();
                    self.out.lsystems.push(ls);
                }
                _ => {
                    self.item_start = self.lx.pos;
                    self.lx.sym();
                    let (s, p) = (self.lx.start, self.lx.pos);
                    let _ = self.error::<()>(s, p - s, "expected `Lsystem:` to start an L-system");
                    self.recover();
                }
            }
        }
        if self.out.lsystems.is_empty() && !self.out.issues.iter().any(|i| !i.warning) {
            self.issue(
                0,
                1,
                "the file holds no L-system (`Lsystem: 1 ... endlsystem`)".into(),
                None,
                false,
            );
        }
    }

    fn lsystem(&mut self) -> LSystemAst {
        let mut ls = LSystemAst {
            at: self.lx.start,
            ..Default::default()
        };
        // The label: symbol characters up to the end of the line.
        let mut label = String::new();
        loop {
            match self.lx.peek_sym() {
                SymTok::Symbol(c) => {
                    self.lx.sym();
                    label.push(c as char);
                }
                SymTok::Eol | SymTok::Eof => break,
                _ => {
                    self.lx.sym();
                    let (s, p) = (self.lx.start, self.lx.pos);
                    let _ =
                        self.error::<()>(s, p - s, "unexpected character in the `Lsystem:` label");
                    self.recover();
                    break;
                }
            }
        }
        if label.is_empty() {
            self.issue(
                ls.at,
                8,
                "the `Lsystem:` label is missing".into(),
                Some("cpfg requires a label, e.g. `Lsystem: 1`; sub-L-systems are called by it"),
                false,
            );
        }
        ls.label = label;
        self.lx.sym();
        self.header(&mut ls);
        self.productions(&mut ls.productions);
        self.sections(&mut ls);
        ls
    }

    fn header(&mut self, ls: &mut LSystemAst) {
        loop {
            self.skip_eols();
            self.item_start = self.lx.pos;
            let tok = self.lx.sym();
            let (s, p) = (self.lx.start, self.lx.pos);
            let result = match tok {
                SymTok::Keyword(Keyword::Axiom) => {
                    ls.axiom_at = s;
                    match self.actual_modules(false) {
                        Ok(m) => {
                            if m.is_empty() {
                                let _ = self.error::<()>(s, p - s, "the axiom is empty");
                            }
                            ls.axiom = m;
                        }
                        Err(Bail) => self.recover(),
                    }
                    return;
                }
                SymTok::Keyword(Keyword::RingLsystem) => {
                    ls.ring = true;
                    self.expect_eol("`ring lsystem`")
                }
                SymTok::Keyword(Keyword::Seed) => self.header_expr("`seed:`").map(|e| {
                    ls.seed = Some(e);
                    ls.order.push(HeaderItem::Seed);
                }),
                SymTok::Keyword(Keyword::DerivationLength) => {
                    self.header_expr("`derivation length:`").map(|e| {
                        ls.derivation_length = Some(e);
                        ls.order.push(HeaderItem::DerivationLength);
                    })
                }
                SymTok::Keyword(k @ (Keyword::Ignore | Keyword::Consider)) => {
                    let mut syms = Vec::new();
                    while let SymTok::Symbol(_) | SymTok::Keyword(_) = self.lx.peek_sym() {
                        self.lx.sym();
                        let text = self.lx.text(self.lx.start, self.lx.pos);
                        syms.extend(text.bytes().filter(|b| *b != b' '));
                    }
                    ls.ignore = Some((k == Keyword::Consider, syms));
                    self.expect_eol(k.spelling())
                }
                SymTok::Keyword(Keyword::Define) => self.define(ls),
                SymTok::Keyword(
                    k @ (Keyword::Start | Keyword::StartEach | Keyword::EndEach | Keyword::End),
                ) => {
                    let kind = match k {
                        Keyword::Start => BlockKind::Start,
                        Keyword::StartEach => BlockKind::StartEach,
                        Keyword::EndEach => BlockKind::EndEach,
                        _ => BlockKind::End,
                    };
                    self.block().and_then(|b| {
                        ls.order.push(HeaderItem::Block(ls.blocks.len()));
                        ls.blocks.push((kind, b));
                        // The manual writes `Start: {...};` although cpfg rejects the `;`.
                        if self.lx.peek_expr() == ExprTok::Op(";") {
                            self.lx.expr();
                        }
                        self.expect_eol(k.spelling())
                    })
                }
                SymTok::Eof => {
                    let _ = self.error::<()>(
                        s,
                        1,
                        "the file ends before the `Axiom:` of this L-system",
                    );
                    return;
                }
                _ => {
                    let text = self.lx.text(s, p).to_string();
                    self.error_help(s, p - s, format!("invalid item `{text}` in the L-system header"),
                        "the header holds `seed:`, `derivation length:`, `ignore:`/`consider:`, `define:`, `Start:`/`StartEach:`/`EndEach:`/`End:` and `ring lsystem`, then `Axiom:`")
                }
            };
            if result.is_err() {
                self.recover();
            }
        }
    }

    fn header_expr(&mut self, what: &str) -> PResult<Expr> {
        let e = self.expr()?;
        self.expect_eol(what)?;
        Ok(e)
    }

    fn define(&mut self, ls: &mut LSystemAst) -> PResult<()> {
        self.expect_op("{", "after `define:`")?;
        loop {
            let tok = self.lx.expr();
            let s = self.lx.start;
            match tok {
                ExprTok::Op("}") => break,
                ExprTok::Ident(w) if w == "array" || w == "external" => loop {
                    let (name, at) = self.ident("an array name")?;
                    let mut dims = Vec::new();
                    while self.lx.peek_expr() == ExprTok::Op("[") {
                        self.lx.expr();
                        dims.push(self.expr()?);
                        self.expect_op("]", "after an array size")?;
                    }
                    let mut init = Vec::new();
                    if self.lx.peek_expr() == ExprTok::Op("=") {
                        self.lx.expr();
                        self.expect_op("{", "to start the initial values")?;
                        loop {
                            init.push(self.expr()?);
                            match self.lx.expr() {
                                ExprTok::Op(",") => {}
                                ExprTok::Op("}") => break,
                                _ => {
                                    let (s, p) = (self.lx.start, self.lx.pos);
                                    return self.error(
                                        s,
                                        p - s,
                                        "expected `,` or `}` in the initial values",
                                    );
                                }
                            }
                        }
                    }
                    if w == "array" {
                        if dims.is_empty() {
                            return self.error(
                                at,
                                name.len(),
                                format!("array `{name}` needs a size, e.g. `array {name}[10];`"),
                            );
                        }
                        ls.order.push(HeaderItem::Array(ls.arrays.len()));
                        ls.arrays.push(ArrayDecl {
                            name,
                            at,
                            dims,
                            init,
                        });
                    } else {
                        ls.order.push(HeaderItem::External(ls.externals.len()));
                        ls.externals.push((name, at));
                    }
                    match self.lx.expr() {
                        ExprTok::Op(",") => continue,
                        ExprTok::Op(";") => break,
                        _ => {
                            let (s, p) = (self.lx.start, self.lx.pos);
                            return self.error(
                                s,
                                p - s,
                                "expected `,` or `;` after an array declaration",
                            );
                        }
                    }
                },
                _ => {
                    let p = self.lx.pos;
                    return self.error_help(
                        s,
                        p - s,
                        "expected `array` in `define:`",
                        "write `define: { array a[3] = {1, 2, 3}; }`",
                    );
                }
            }
        }
        self.expect_eol("`define: { ... }`")
    }

    fn productions(&mut self, out: &mut Vec<ProductionAst>) {
        loop {
            self.skip_eols();
            match self.lx.peek_sym() {
                SymTok::Eof
                | SymTok::Keyword(
                    Keyword::Decomposition
                    | Keyword::Homomorphism
                    | Keyword::Endlsystem
                    | Keyword::Lsystem,
                ) => return,
                _ => {
                    self.item_start = self.lx.pos;
                    match self.production() {
                        Ok(p) => out.push(p),
                        Err(Bail) => self.recover(),
                    }
                }
            }
        }
    }

    fn sections(&mut self, ls: &mut LSystemAst) {
        loop {
            self.skip_eols();
            self.item_start = self.lx.pos;
            let tok = self.lx.sym();
            let (s, p) = (self.lx.start, self.lx.pos);
            match tok {
                SymTok::Keyword(Keyword::Decomposition) => {
                    if ls.homomorphism.is_some() {
                        self.issue(
                            s,
                            p - s,
                            "`decomposition` must come before `homomorphism`".into(),
                            None,
                            false,
                        );
                    }
                    let sec = self.section(s, false);
                    ls.decomposition = Some(sec);
                }
                SymTok::Keyword(Keyword::Homomorphism) => {
                    let sec = self.section(s, true);
                    ls.homomorphism = Some(sec);
                }
                SymTok::Keyword(Keyword::Endlsystem) => {
                    let _ = self.expect_eol("`endlsystem`").map_err(|_| self.recover());
                    return;
                }
                SymTok::Keyword(Keyword::Lsystem) | SymTok::Eof => {
                    self.issue(
                        ls.at,
                        8,
                        "this L-system has no `endlsystem`".into(),
                        None,
                        false,
                    );
                    self.lx.pos = s;
                    return;
                }
                _ => {
                    let _ = self.error::<()>(
                        s,
                        p - s,
                        "expected a production, `decomposition`, `homomorphism` or `endlsystem`",
                    );
                    self.recover();
                }
            }
        }
    }

    fn section(&mut self, at: usize, homomorphism: bool) -> Section {
        let mut sec = Section {
            at,
            warnings: true,
            ..Default::default()
        };
        match self.lx.peek_sym() {
            SymTok::Keyword(Keyword::Warnings) => {
                self.lx.sym();
            }
            SymTok::Keyword(Keyword::NoWarnings) => {
                self.lx.sym();
                sec.warnings = false;
            }
            _ => {}
        }
        if self.expect_eol("the section header").is_err() {
            self.recover();
        }
        loop {
            self.skip_eols();
            self.item_start = self.lx.pos;
            let tok = self.lx.peek_sym();
            let r = match tok {
                SymTok::Keyword(Keyword::MaximumDepth) => {
                    self.lx.sym();
                    self.header_expr("`maximum depth:`")
                        .map(|e| sec.maximum_depth = Some(e))
                }
                SymTok::Keyword(Keyword::Seed) if homomorphism => {
                    self.lx.sym();
                    self.header_expr("`seed:`").map(|e| sec.seed = Some(e))
                }
                _ => break,
            };
            if r.is_err() {
                self.recover();
            }
        }
        self.productions(&mut sec.productions);
        sec
    }

    fn production(&mut self) -> PResult<ProductionAst> {
        let at = {
            let mut l = self.lx.clone();
            l.sym();
            l.start
        };
        let first = self.formal_modules()?;
        let mut left = Vec::new();
        let mut right = Vec::new();
        let strict;
        match self.lx.peek_sym() {
            SymTok::Lt => {
                self.lx.sym();
                left = first.unwrap_or_default();
                strict = self.formal_modules()?;
                if self.lx.peek_sym() == SymTok::Gt {
                    self.lx.sym();
                    right = self.formal_modules()?.unwrap_or_default();
                }
            }
            SymTok::Gt => {
                self.lx.sym();
                strict = first;
                right = self.formal_modules()?.unwrap_or_default();
            }
            _ => strict = first,
        }
        let strict = match strict {
            Some(s) if !s.is_empty() => s,
            _ => {
                let p = self.lx.pos;
                return self.error_help(at, p.saturating_sub(at).max(1), "the strict predecessor of this production is empty",
                    "a production reads `left < predecessor > right : condition --> successor`; only the contexts may be `*`");
            }
        };
        let mut prod = ProductionAst {
            at,
            left,
            strict,
            right,
            pre: Vec::new(),
            condition: None,
            post: Vec::new(),
            successor: Vec::new(),
            probability: None,
            object: false,
        };
        if self.lx.peek_sym() == SymTok::Colon {
            self.lx.sym();
            self.condition_part(&mut prod)?;
        }
        match self.lx.sym() {
            SymTok::Arrow { object } => prod.object = object,
            _ => {
                let (s, p) = (self.lx.start, self.lx.pos);
                let found = self.lx.text(s, p).to_string();
                let found = if found.trim().is_empty() {
                    "the end of the line".to_string()
                } else {
                    format!("`{found}`")
                };
                let help =
                    "productions read `predecessor --> successor` (cpfg does not accept `->`)";
                return self.error_help(
                    s,
                    (p - s).max(1),
                    format!("expected `-->`, found {found}"),
                    help,
                );
            }
        }
        let star = self.lx.peek_sym() == SymTok::Star;
        prod.successor = self.actual_modules(true)?;
        if prod.successor.is_empty()
            && !star
            && matches!(self.lx.peek_sym(), SymTok::Eol | SymTok::Eof)
        {
            let s = self.lx.pos;
            return self.error_help(s.saturating_sub(1), 1, "the successor is missing after `-->` (write `*` for an empty successor)",
                "a production ends at the end of its line; to continue it on the next line, start that line with a TAB (spaces do not continue a line in cpfg)");
        }
        if self.lx.peek_sym() == SymTok::Colon {
            self.lx.sym();
            prod.probability = Some(self.expr()?);
        }
        self.expect_eol("the production")?;
        Ok(prod)
    }

    /// `{pre} cond {post}` after `:`; `cond` may be `*`.
    fn condition_part(&mut self, prod: &mut ProductionAst) -> PResult<()> {
        if self.lx.peek_expr() == ExprTok::Op("{") {
            prod.pre = self.block()?;
        }
        match self.lx.peek_expr() {
            ExprTok::Op("*") => {
                self.lx.expr();
            }
            ExprTok::Arrow { .. } if !prod.pre.is_empty() => {
                // cpfg requires a condition after a block (`: {x=1;} * -->`); accept without.
            }
            _ => prod.condition = Some(self.expr()?),
        }
        if self.lx.peek_expr() == ExprTok::Op("{") {
            prod.post = self.block()?;
        }
        Ok(())
    }

    /// Formal modules up to `<`, `>`, `:`, an arrow or the end of the line; `None` for `*`.
    fn formal_modules(&mut self) -> PResult<Option<Vec<FormalModule>>> {
        if self.lx.peek_sym() == SymTok::Star {
            self.lx.sym();
            return Ok(None);
        }
        let mut out = Vec::new();
        while let Some((symbol, at)) = self.module_symbol()? {
            let mut params = Vec::new();
            if self.lx.peek_sym() == SymTok::LParen {
                self.lx.sym();
                params =
                    self.paren_list("a formal parameter", |p| p.ident("a formal parameter name"))?;
            }
            out.push(FormalModule { symbol, at, params });
        }
        Ok(Some(out))
    }

    /// Modules with actual parameters up to `:` or the end of the line. With `allow_star`,
    /// a lone `*` is the empty successor.
    fn actual_modules(&mut self, allow_star: bool) -> PResult<Vec<ActualModule>> {
        let mut out = Vec::new();
        if allow_star && self.lx.peek_sym() == SymTok::Star {
            self.lx.sym();
            return Ok(out);
        }
        loop {
            match self.lx.peek_sym() {
                SymTok::Star => {
                    self.lx.sym();
                    let s = self.lx.start;
                    return self.error(
                        s,
                        1,
                        "`*` cannot be a module (it stands for an empty successor or context)",
                    );
                }
                SymTok::Lt | SymTok::Gt => {
                    self.lx.sym();
                    let s = self.lx.start;
                    return self.error(s, 1, "`<` and `>` cannot be modules here (they separate contexts in a predecessor)");
                }
                SymTok::Arrow { .. } => {
                    self.lx.sym();
                    let s = self.lx.start;
                    return self.error(s, 3, "a second `-->` in one production");
                }
                SymTok::LParen => {
                    self.lx.sym();
                    let s = self.lx.start;
                    return self.error(s, 1, "a parameter list must follow a module symbol");
                }
                _ => {}
            }
            let Some((symbol, at)) = self.module_symbol()? else {
                return Ok(out);
            };
            let mut params = Vec::new();
            if self.lx.peek_sym() == SymTok::LParen {
                self.lx.sym();
                params = self
                    .paren_list("a parameter", Self::module_arg)?
                    .into_iter()
                    .flatten()
                    .collect();
                if params.len() > crate::string::MAX_PARAMS {
                    return self.error(
                        at,
                        1,
                        format!(
                            "a module may have at most {} parameters",
                            crate::string::MAX_PARAMS
                        ),
                    );
                }
            }
            out.push(ActualModule { symbol, at, params });
        }
    }

    /// One argument of a module in a successor: an expression, or sprig's named argument
    /// `name = value` / `name = (v1, v2, v3)` (for material modules). A named argument is
    /// lowered to the string parameter `"name="` followed by its values, so the module
    /// string stays cpfg's.
    fn module_arg(&mut self) -> PResult<Vec<Expr>> {
        let mut ahead = self.lx.clone();
        let named = match (ahead.expr(), ahead.expr()) {
            (ExprTok::Ident(name), ExprTok::Op("=")) => Some(name),
            _ => None,
        };
        let Some(name) = named else {
            return Ok(vec![self.expr()?]);
        };
        self.lx.expr();
        let at = self.lx.start;
        self.lx.expr();
        let len = self.lx.pos - at;
        let idx = self.out.strings.len() as u32;
        self.out.strings.push(format!("{name}="));
        self.out.string_sites.push(at as u32);
        let mut out = vec![Expr {
            at,
            len,
            kind: ExprKind::Str(idx),
        }];
        if self.lx.peek_expr() == ExprTok::Op("(") {
            let back = self.lx.clone();
            self.lx.expr();
            let values = self.paren_list("a value", Self::expr)?;
            if values.len() > 1 {
                out.extend(values);
                return Ok(out);
            }
            // `(a + b) * c`: one expression after all.
            self.lx = back;
        }
        out.push(self.expr()?);
        Ok(out)
    }

    /// The next module symbol, if the next token is one.
    fn module_symbol(&mut self) -> PResult<Option<(u8, usize)>> {
        match self.lx.peek_sym() {
            SymTok::Symbol(c) => {
                self.lx.sym();
                let at = self.lx.start;
                if !c.is_ascii() || c < 0x20 || c == 0x7F {
                    return self.error(
                        at,
                        1,
                        format!(
                            "module symbols must be printable ASCII characters, not byte 0x{c:02x}"
                        ),
                    );
                }
                Ok(Some((c, at)))
            }
            SymTok::Keyword(k) => {
                self.lx.sym();
                let (s, p) = (self.lx.start, self.lx.pos);
                self.error_help(
                    s,
                    p - s,
                    format!("`{}` is a keyword here", self.lx.text(s, p)),
                    &format!("cpfg reads `{}` as a keyword wherever it appears; separate the modules with a space", k.spelling()),
                )
            }
            _ => Ok(None),
        }
    }

    /// Items separated by `,` up to `)` (the `(` is read); `what` names an item in errors.
    fn paren_list<T>(
        &mut self,
        what: &str,
        mut item: impl FnMut(&mut Self) -> PResult<T>,
    ) -> PResult<Vec<T>> {
        let open = self.lx.start;
        let mut out = Vec::new();
        loop {
            out.push(item(self)?);
            match self.lx.expr() {
                ExprTok::Op(",") => {}
                ExprTok::Op(")") => return Ok(out),
                ExprTok::Eol | ExprTok::Eof => {
                    return self.error_help(
                        open,
                        1,
                        "this `(` is not closed before the end of the line",
                        "continue a long line by starting the next line with a TAB",
                    );
                }
                t => {
                    let (s, p) = (self.lx.start, self.lx.pos);
                    let found = describe(&t, self.lx.text(s, p));
                    return self.error(
                        s,
                        (p - s).max(1),
                        format!("expected `,` or `)` after {what}, found {found}"),
                    );
                }
            }
        }
    }

    fn ident(&mut self, what: &str) -> PResult<(String, usize)> {
        match self.lx.expr() {
            ExprTok::Ident(s) => Ok((s, self.lx.start)),
            _ => {
                let (s, p) = (self.lx.start, self.lx.pos);
                let found = self.lx.text(s, p).to_string();
                self.error(
                    s,
                    p - s,
                    format!("expected {what}, found `{}`", found.trim()),
                )
            }
        }
    }

    fn expect_op(&mut self, op: &'static str, context: &str) -> PResult<()> {
        match self.lx.expr() {
            ExprTok::Op(o) if o == op => Ok(()),
            t => {
                let (s, p) = (self.lx.start, self.lx.pos);
                let found = describe(&t, self.lx.text(s, p));
                self.error(
                    s,
                    (p - s).max(1),
                    format!("expected `{op}` {context}, found {found}"),
                )
            }
        }
    }

    /// `{ statement; ... }`
    fn block(&mut self) -> PResult<Vec<Stmt>> {
        self.nest()?;
        let r = self.block_inner();
        self.depth -= 1;
        r
    }

    fn block_inner(&mut self) -> PResult<Vec<Stmt>> {
        self.expect_op("{", "to open a block")?;
        let mut out = Vec::new();
        loop {
            if self.lx.peek_expr() == ExprTok::Op("}") {
                self.lx.expr();
                return Ok(out);
            }
            out.push(self.statement()?);
        }
    }

    fn statement(&mut self) -> PResult<Stmt> {
        let tok = self.lx.peek_expr();
        if let ExprTok::Ident(w) = &tok {
            match w.as_str() {
                "if" => {
                    self.lx.expr();
                    let cond = self.paren_expr("`if`")?;
                    let then = self.block()?;
                    let otherwise = if self.lx.peek_expr() == ExprTok::Ident("else".into()) {
                        self.lx.expr();
                        if self.lx.peek_expr() == ExprTok::Ident("if".into()) {
                            // `else if` is not cpfg syntax, but its meaning is clear.
                            vec![self.statement()?]
                        } else {
                            self.block()?
                        }
                    } else {
                        Vec::new()
                    };
                    return Ok(Stmt::If {
                        cond,
                        then,
                        otherwise,
                    });
                }
                "while" => {
                    self.lx.expr();
                    let cond = self.paren_expr("`while`")?;
                    let body = self.block()?;
                    return Ok(Stmt::While { cond, body });
                }
                "do" => {
                    self.lx.expr();
                    let body = self.block()?;
                    match self.lx.expr() {
                        ExprTok::Ident(w) if w == "while" => {}
                        _ => {
                            let (s, p) = (self.lx.start, self.lx.pos);
                            return self.error(
                                s,
                                p - s,
                                "expected `while (...)` after a `do { ... }` block",
                            );
                        }
                    }
                    let cond = self.paren_expr("`while`")?;
                    self.expect_op(";", "after `do { ... } while (...)`")?;
                    return Ok(Stmt::DoWhile { body, cond });
                }
                _ => {}
            }
        }
        let e = self.expr()?;
        let stmt = if self.lx.peek_expr() == ExprTok::Op("=") {
            self.lx.expr();
            let target = match e.kind {
                ExprKind::Var(name) => LValue {
                    name,
                    at: e.at,
                    index: Vec::new(),
                },
                ExprKind::Index(name, index) => LValue {
                    name,
                    at: e.at,
                    index,
                },
                _ => {
                    return self.error(
                        e.at,
                        e.len,
                        "only a variable or an array element can be assigned",
                    );
                }
            };
            let value = self.expr()?;
            Stmt::Assign { target, value }
        } else {
            Stmt::Expr(e)
        };
        match self.lx.expr() {
            ExprTok::Op(";") => Ok(stmt),
            t => {
                let (s, p) = (self.lx.start, self.lx.pos);
                let found = describe(&t, self.lx.text(s, p));
                self.error_help(
                    s,
                    (p - s).max(1),
                    format!("expected `;` after a statement, found {found}"),
                    "in cpfg every statement ends with `;`, the last one in a block too",
                )
            }
        }
    }

    fn paren_expr(&mut self, what: &str) -> PResult<Expr> {
        self.expect_op("(", &format!("after {what}"))?;
        let e = self.expr()?;
        self.expect_op(")", &format!("to close the condition of {what}"))?;
        Ok(e)
    }

    pub fn expr(&mut self) -> PResult<Expr> {
        self.nest()?;
        let r = self.expr_inner();
        self.depth -= 1;
        r
    }

    /// One level deeper; an error past [`MAX_DEPTH`].
    fn nest(&mut self) -> PResult<()> {
        if self.depth >= MAX_DEPTH {
            let s = self.lx.pos;
            return self.error(
                s,
                1,
                format!("expression or block nested more than {MAX_DEPTH} deep"),
            );
        }
        self.depth += 1;
        Ok(())
    }

    fn expr_inner(&mut self) -> PResult<Expr> {
        let c = self.binary(0)?;
        if self.lx.peek_expr() == ExprTok::Op("?") {
            self.lx.expr();
            let t = self.expr()?;
            self.expect_op(":", "in `condition ? a : b`")?;
            let e = self.expr()?;
            let (at, len) = (c.at, end(&e) - c.at);
            return Ok(Expr {
                at,
                len,
                kind: ExprKind::Ternary(Box::new(c), Box::new(t), Box::new(e)),
            });
        }
        Ok(c)
    }

    fn binary(&mut self, level: usize) -> PResult<Expr> {
        if level == LEVELS.len() {
            return self.unary();
        }
        let mut lhs = self.binary(level + 1)?;
        loop {
            let ExprTok::Op(op) = self.lx.peek_expr() else {
                return Ok(lhs);
            };
            let Some(&(_, bop)) = LEVELS[level].iter().find(|(o, _)| *o == op) else {
                return Ok(lhs);
            };
            self.lx.expr();
            let rhs = self.binary(level + 1)?;
            let (at, len) = (lhs.at, end(&rhs).saturating_sub(lhs.at));
            lhs = Expr {
                at,
                len,
                kind: ExprKind::Binary(bop, Box::new(lhs), Box::new(rhs)),
            };
        }
    }

    fn unary(&mut self) -> PResult<Expr> {
        self.nest()?;
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self) -> PResult<Expr> {
        let tok = self.lx.expr();
        let (s, p) = (self.lx.start, self.lx.pos);
        match tok {
            ExprTok::Op("-") => {
                let e = self.unary()?;
                Ok(Expr {
                    at: s,
                    len: end(&e) - s,
                    kind: ExprKind::Unary(UnOp::Neg, Box::new(e)),
                })
            }
            ExprTok::Op("!") => {
                let e = self.unary()?;
                Ok(Expr {
                    at: s,
                    len: end(&e) - s,
                    kind: ExprKind::Unary(UnOp::Not, Box::new(e)),
                })
            }
            ExprTok::Op("&") => {
                let (name, _) = self.ident("a variable name after `&`")?;
                let index = self.subscripts()?;
                Ok(Expr {
                    at: s,
                    len: self.lx.pos - s,
                    kind: ExprKind::Addr(name, index),
                })
            }
            ExprTok::Op("(") => {
                let e = self.expr()?;
                self.expect_op(")", "to close `(`")?;
                Ok(Expr {
                    at: s,
                    len: self.lx.pos - s,
                    kind: e.kind,
                })
            }
            ExprTok::Op("+") => self.error_help(
                s,
                1,
                "cpfg has no unary `+`",
                "write the number without `+`",
            ),
            ExprTok::Number(v) => Ok(Expr {
                at: s,
                len: p - s,
                kind: ExprKind::Number(v),
            }),
            ExprTok::BadNumber => {
                let text = self.lx.text(s, p).to_string();
                self.error(s, p - s, format!("bad number `{text}`"))
            }
            ExprTok::UnterminatedStr => self.error(
                s,
                1,
                "unterminated string: this `\"` has no closing `\"` on its line",
            ),
            ExprTok::Str(text) => {
                let idx = self.out.strings.len() as u32;
                self.out.strings.push(text);
                self.out.string_sites.push(s as u32);
                Ok(Expr {
                    at: s,
                    len: p - s,
                    kind: ExprKind::Str(idx),
                })
            }
            ExprTok::Ident(name) => self.name_expr(name, s),
            t => {
                let found = describe(&t, self.lx.text(s, p));
                self.error(
                    s,
                    (p - s).max(1),
                    format!("expected an expression, found {found}"),
                )
            }
        }
    }

    fn subscripts(&mut self) -> PResult<Vec<Expr>> {
        let mut index = Vec::new();
        while self.lx.peek_expr() == ExprTok::Op("[") {
            self.lx.expr();
            index.push(self.expr()?);
            if self.lx.peek_expr() == ExprTok::Op(",") {
                let mut l = self.lx.clone();
                l.expr();
                return self.error_help(
                    l.start,
                    1,
                    "cpfg arrays are indexed `a[i][j]`, not `a[i, j]`",
                    "write one `[ ]` per dimension",
                );
            }
            self.expect_op("]", "to close an array index")?;
        }
        Ok(index)
    }

    fn name_expr(&mut self, name: String, s: usize) -> PResult<Expr> {
        if matches!(
            name.as_str(),
            "if" | "while" | "do" | "else" | "array" | "external"
        ) {
            return self.error(
                s,
                name.len(),
                format!("`{name}` is a reserved word and cannot start an expression"),
            );
        }
        if self.lx.peek_expr() == ExprTok::Op("(") {
            if name == "atan2" {
                return self.error_help(
                    s,
                    5,
                    "`atan2` is reserved in cpfg but cannot be called",
                    "use `atan(y / x)` (in degrees)",
                );
            }
            if !FUNCTIONS.contains(&name.as_str()) {
                let help = match name.as_str() {
                    "pow" => "cpfg writes powers as `x ^ y`",
                    "fscan" => "the function is called `fscanf`",
                    "abs" => "use `fabs(x)`",
                    "min" | "max" => "cpfg has no min/max; use `a < b ? a : b`",
                    _ => "see the cpfg manual §5 for the functions there are",
                };
                return self.error_help(s, name.len(), format!("unknown function `{name}`"), help);
            }
            self.lx.expr();
            let args = if self.lx.peek_expr() == ExprTok::Op(")") {
                self.lx.expr();
                Vec::new()
            } else {
                self.paren_list(&format!("an argument of `{name}`"), Self::expr)?
            };
            return Ok(Expr {
                at: s,
                len: self.lx.pos - s,
                kind: ExprKind::Call(name, args),
            });
        }
        let index = self.subscripts()?;
        let len = self.lx.pos - s;
        if index.is_empty() {
            Ok(Expr {
                at: s,
                len: name.len(),
                kind: ExprKind::Var(name),
            })
        } else {
            Ok(Expr {
                at: s,
                len,
                kind: ExprKind::Index(name, index),
            })
        }
    }
}

/// Binary operators by precedence, loosest first (cpfg-grammar notes §4.2).
const LEVELS: &[&[(&str, BinOp)]] = &[
    &[("||", BinOp::Or)],
    &[("&&", BinOp::And)],
    &[("==", BinOp::Eq), ("!=", BinOp::Ne), ("<>", BinOp::Ne)],
    &[
        ("<", BinOp::Lt),
        ("<=", BinOp::Le),
        (">", BinOp::Gt),
        (">=", BinOp::Ge),
    ],
    &[("+", BinOp::Add), ("-", BinOp::Sub)],
    &[("*", BinOp::Mul), ("/", BinOp::Div), ("%", BinOp::Rem)],
    &[("^", BinOp::Pow)],
];

fn end(e: &Expr) -> usize {
    e.at + e.len
}

fn describe(t: &ExprTok, text: &str) -> String {
    match t {
        ExprTok::Eol => "the end of the line".into(),
        ExprTok::Eof => "the end of the file".into(),
        _ => format!("`{}`", text.trim()),
    }
}

#[cfg(test)]
mod tests;
