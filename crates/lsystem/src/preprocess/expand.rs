//! Macro definition and expansion (C11 §6.10.3): argument pre-expansion, `#` and `##`,
//! rescanning with hide sets so that recursive macros stop.

use super::token::{self, Kind, Token};
use super::{Preprocessor, skip_blank};
use crate::source::Origin;
use std::rc::Rc;

/// A `#define`.
#[derive(Debug)]
pub struct Macro {
    pub id: u32,
    pub name: Rc<str>,
    /// `None` for an object-like macro.
    pub params: Option<Vec<Rc<str>>>,
    pub variadic: bool,
    pub body: Vec<Token>,
    pub origin: Origin,
}

impl Macro {
    fn same_definition(&self, other: &Macro) -> bool {
        self.params == other.params
            && self.variadic == other.variadic
            && self.body.len() == other.body.len()
            && self
                .body
                .iter()
                .zip(&other.body)
                .all(|(a, b)| a.kind == b.kind && (a.kind == Kind::Space || a.text == b.text))
    }

    fn param_index(&self, name: &str) -> Option<usize> {
        let params = self.params.as_ref()?;
        if let Some(i) = params.iter().position(|p| &**p == name) {
            return Some(i);
        }
        (self.variadic && name == "__VA_ARGS__").then_some(params.len())
    }
}

/// Tokens to read: expansions pushed back (a stack, next token last), then the file.
pub struct Input<'t> {
    pending: Vec<Token>,
    file: &'t [Token],
    pub pos: usize,
}

impl<'t> Input<'t> {
    pub fn new(file: &'t [Token], pos: usize) -> Self {
        Input {
            pending: Vec::new(),
            file,
            pos,
        }
    }

    fn from_tokens(mut tokens: Vec<Token>) -> Input<'static> {
        tokens.reverse();
        Input {
            pending: tokens,
            file: &[],
            pos: 0,
        }
    }

    fn next(&mut self) -> Option<Token> {
        if let Some(t) = self.pending.pop() {
            return Some(t);
        }
        let t = self.file.get(self.pos)?.clone();
        self.pos += 1;
        Some(t)
    }

    fn push_front(&mut self, tokens: Vec<Token>) {
        self.pending.extend(tokens.into_iter().rev());
    }

    /// The next token that is not a space or newline, without consuming anything.
    fn peek_nonblank(&self) -> Option<&Token> {
        let blank = |t: &&Token| t.kind == Kind::Space || t.kind == Kind::Newline;
        self.pending.iter().rev().find(|t| !blank(t)).or_else(|| {
            self.file[self.pos.min(self.file.len())..]
                .iter()
                .find(|t| !blank(t))
        })
    }
}

impl Preprocessor<'_> {
    pub(super) fn define(&mut self, args: &[Token], at: &Token) {
        let i = skip_blank(args, 0);
        let Some(name) = args.get(i).filter(|t| t.kind == Kind::Ident) else {
            self.error(at.origin, at.text.len(), "`#define` needs a macro name");
            return;
        };
        let mut j = i + 1;
        let mut params = None;
        let mut variadic = false;
        if args.get(j).is_some_and(|t| t.is_punct('(')) {
            match parse_params(&args[j + 1..]) {
                Ok((p, v, used)) => {
                    params = Some(p);
                    variadic = v;
                    j += 1 + used;
                }
                Err(msg) => {
                    self.error(args[j].origin, 1, msg);
                    return;
                }
            }
        }
        let body = trim_blank(&args[j.min(args.len())..]);
        let m = Macro {
            id: self.alloc_macro_id(),
            name: name.text.clone(),
            params,
            variadic,
            body,
            origin: name.origin,
        };
        if let Some(old) = self.macros.get(&m.name)
            && !old.same_definition(&m)
        {
            self.warn(
                name.origin,
                name.text.len(),
                format!("`{}` redefined (the new definition applies)", m.name),
            );
        }
        self.macros.insert(m.name.clone(), Rc::new(m));
    }

    /// Expands a list of tokens completely (a macro argument, an `#if` line).
    pub(super) fn expand_tokens(&mut self, tokens: Vec<Token>) -> Vec<Token> {
        if self.depth >= 200 {
            if !self.too_large {
                let at = tokens.first().map(|t| t.origin).unwrap_or_default();
                self.error(
                    at,
                    1,
                    "macro calls nested more than 200 deep in macro arguments",
                );
                self.too_large = true;
            }
            return Vec::new();
        }
        self.depth += 1;
        let mut input = Input::from_tokens(tokens);
        let mut sink = Vec::new();
        self.expand_into(&mut input, &mut sink, false);
        self.depth -= 1;
        sink
    }

    /// Reads tokens from `input`, expanding macros, into `sink`. With `line`, stops after the
    /// newline that ends the current line (arguments of a call may run over newlines).
    pub(super) fn expand_into(&mut self, input: &mut Input, sink: &mut Vec<Token>, line: bool) {
        let mut budget: usize = 1 << 22;
        while let Some(tok) = input.next() {
            if line && tok.kind == Kind::Newline && input.pending.is_empty() {
                sink.push(tok);
                return;
            }
            budget -= 1;
            if budget == 0 || self.too_large {
                self.error(
                    tok.origin,
                    1,
                    "macro expansion does not end (or is far too large)",
                );
                self.too_large = true;
                return;
            }
            if tok.kind == Kind::Ident
                && let Some(m) = self.macros.get(&tok.text).cloned()
                && !tok.hide.contains(&m.id)
                && let Some(result) = self.invoke(&m, &tok, input)
            {
                input.push_front(result);
                continue;
            }
            if tok.kind == Kind::Ident && &*tok.text == "__LINE__" {
                let line = self
                    .sources
                    .get(tok.origin.file)
                    .map_or(0, |f| f.line_col(tok.origin.offset).0);
                sink.push(made_token(Kind::Number, &line.to_string(), &tok));
                continue;
            }
            sink.push(tok);
        }
    }

    /// The replacement of one macro use, or `None` when a function-like macro is not
    /// followed by `(` (then the name stays as it is).
    fn invoke(&mut self, m: &Macro, name: &Token, input: &mut Input) -> Option<Vec<Token>> {
        let hide: Rc<[u32]> = name.hide.iter().copied().chain([m.id]).collect();
        let Some(params) = &m.params else {
            return Some(self.substitute(m, name, &[], &hide));
        };
        if !input.peek_nonblank().is_some_and(|t| t.is_punct('(')) {
            return None;
        }
        let args = self.collect_args(m, name, input)?;
        let nparams = params.len() + usize::from(m.variadic);
        let args_ok = args.len() == nparams
            || (nparams == 0 && args.len() == 1 && args[0].iter().all(Token::is_blank))
            || (m.variadic && args.len() >= nparams - 1);
        if !args_ok {
            self.error(
                name.origin,
                name.text.len(),
                format!(
                    "macro `{}` takes {} argument{}, but {} given",
                    m.name,
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    args.len()
                ),
            );
            return Some(Vec::new());
        }
        Some(self.substitute(m, name, &args, &hide))
    }

    /// Reads `( a, b, ... )`; newlines inside count as spaces and are emitted later.
    fn collect_args(
        &mut self,
        m: &Macro,
        name: &Token,
        input: &mut Input,
    ) -> Option<Vec<Vec<Token>>> {
        // Skip to and over the `(`.
        loop {
            let t = input.next()?;
            if t.kind == Kind::Newline {
                self.deferred_newlines += 1;
            }
            self.deferred_newlines += t.newlines;
            if t.is_punct('(') {
                break;
            }
        }
        let nparams = m.params.as_ref().map_or(0, Vec::len);
        let mut args = vec![Vec::new()];
        let mut depth = 0;
        loop {
            let Some(mut t) = input.next() else {
                self.error(
                    name.origin,
                    name.text.len(),
                    format!("unterminated call of macro `{}`: missing `)`", m.name),
                );
                return None;
            };
            self.deferred_newlines += t.newlines;
            if t.kind == Kind::Newline {
                self.deferred_newlines += 1;
                t = made_token(Kind::Space, " ", &t);
            }
            if t.is_punct('(') {
                depth += 1;
            } else if t.is_punct(')') {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            } else if t.is_punct(',') && depth == 0 && !(m.variadic && args.len() > nparams) {
                args.push(Vec::new());
                continue;
            }
            if let Some(last) = args.last_mut() {
                last.push(t);
            }
        }
        Some(args.into_iter().map(|a| trim_blank(&a)).collect())
    }

    fn substitute(
        &mut self,
        m: &Macro,
        name: &Token,
        args: &[Vec<Token>],
        hide: &Rc<[u32]>,
    ) -> Vec<Token> {
        let body = &m.body;
        let mut out: Vec<Token> = Vec::new();
        let mut expanded: Vec<Option<Vec<Token>>> = vec![None; args.len()];
        let mut i = 0;
        while i < body.len() {
            let t = &body[i];
            if t.kind == Kind::Hash && m.params.is_some() {
                let j = skip_blank(body, i + 1);
                if let Some(p) = body.get(j).and_then(|b| m.param_index(&b.text)) {
                    let arg = args.get(p).map_or(&[][..], Vec::as_slice);
                    out.push(made_token(Kind::Str, &stringize(arg), name));
                    i = j + 1;
                    continue;
                }
            }
            if t.kind == Kind::HashHash {
                while out.last().is_some_and(Token::is_blank) {
                    out.pop();
                }
                let j = skip_blank(body, i + 1);
                let right: Vec<Token> = match body.get(j) {
                    Some(b) => match m.param_index(&b.text) {
                        Some(p) => args.get(p).cloned().unwrap_or_default(),
                        None => vec![b.clone()],
                    },
                    None => Vec::new(),
                };
                let mut right = right.into_iter();
                if let (Some(l), Some(r)) = (out.pop(), right.next()) {
                    out.extend(self.paste(&l, &r, name));
                } else if let Some(r) = right.next() {
                    out.push(r);
                }
                out.extend(right);
                i = j + 1;
                continue;
            }
            if let Some(p) = m.param_index(&t.text).filter(|_| t.kind == Kind::Ident) {
                let next_is_paste = body
                    .get(skip_blank(body, i + 1))
                    .is_some_and(|b| b.kind == Kind::HashHash);
                let arg = args.get(p).cloned().unwrap_or_default();
                if next_is_paste {
                    out.extend(arg);
                } else {
                    if expanded[p].is_none() {
                        expanded[p] = Some(self.expand_tokens(arg));
                    }
                    out.extend(expanded[p].clone().unwrap_or_default());
                }
                i += 1;
                continue;
            }
            let mut b = t.clone();
            b.origin = name.origin;
            b.literal = false;
            out.push(b);
            i += 1;
        }
        for t in &mut out {
            let merged: Rc<[u32]> = t.hide.iter().chain(hide.iter()).copied().collect();
            t.hide = merged;
        }
        out
    }

    fn paste(&mut self, l: &Token, r: &Token, at: &Token) -> Vec<Token> {
        let text = format!("{}{}", l.text, r.text);
        let mut issues = Vec::new();
        let toks = token::tokenize(&text, at.origin.file, &|_| at.origin.offset, &mut issues);
        if toks.len() != 1 {
            self.warn(
                at.origin,
                at.text.len(),
                format!(
                    "pasting `{}` and `{}` does not give a valid token",
                    l.text, r.text
                ),
            );
        }
        toks.into_iter()
            .map(|mut t| {
                t.literal = false;
                t.hide = l.hide.clone();
                t
            })
            .collect()
    }
}

fn made_token(kind: Kind, text: &str, at: &Token) -> Token {
    Token {
        kind,
        text: Rc::from(text),
        origin: at.origin,
        literal: false,
        hide: at.hide.clone(),
        newlines: 0,
    }
}

fn stringize(arg: &[Token]) -> String {
    let mut s = String::from("\"");
    let mut space = false;
    for t in arg {
        if t.is_blank() {
            space = true;
            continue;
        }
        if space && s.len() > 1 {
            s.push(' ');
        }
        space = false;
        if matches!(t.kind, Kind::Str | Kind::Char) {
            for c in t.text.chars() {
                if c == '"' || c == '\\' {
                    s.push('\\');
                }
                s.push(c);
            }
        } else {
            s.push_str(&t.text);
        }
    }
    s.push('"');
    s
}

/// Parses a parameter list after `(`; returns the names, variadic flag and tokens used
/// (including the closing `)`).
fn parse_params(toks: &[Token]) -> Result<(Vec<Rc<str>>, bool, usize), String> {
    let mut params = Vec::new();
    let mut i = 0;
    let mut expect_name = true;
    loop {
        i = skip_blank(toks, i);
        let Some(t) = toks.get(i) else {
            return Err("missing `)` in macro parameter list".into());
        };
        if t.is_punct(')') && (!expect_name || params.is_empty()) {
            return Ok((params, false, i + 1));
        }
        if expect_name {
            if t.kind == Kind::Ident {
                params.push(t.text.clone());
                expect_name = false;
            } else if t.is_punct('.') && toks.get(i + 2).is_some_and(|d| d.is_punct('.')) {
                let close = skip_blank(toks, i + 3);
                if toks.get(close).is_some_and(|c| c.is_punct(')')) {
                    return Ok((params, true, close + 1));
                }
                return Err("`...` must end the macro parameter list".into());
            } else {
                return Err(format!(
                    "expected a parameter name in macro definition, found `{}`",
                    t.text
                ));
            }
        } else if t.is_punct(',') {
            expect_name = true;
        } else {
            return Err(format!(
                "expected `,` or `)` in macro parameter list, found `{}`",
                t.text
            ));
        }
        i += 1;
    }
}

fn trim_blank(toks: &[Token]) -> Vec<Token> {
    let start = toks
        .iter()
        .position(|t| !t.is_blank())
        .unwrap_or(toks.len());
    let end = toks
        .iter()
        .rposition(|t| !t.is_blank())
        .map_or(start, |e| e + 1);
    let mut out: Vec<Token> = Vec::new();
    for t in &toks[start..end] {
        // Runs of whitespace collapse to one space, as in cpp.
        if t.is_blank() && out.last().is_some_and(Token::is_blank) {
            continue;
        }
        let mut t = t.clone();
        if t.is_blank() {
            t.text = Rc::from(" ");
            t.literal = false;
        }
        out.push(t);
    }
    out
}
