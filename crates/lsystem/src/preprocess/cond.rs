//! `#if` expressions (C11 §6.10.1): `defined`, macro expansion, then integer arithmetic in
//! 64 bits with identifiers that remain taken as 0.

use super::Preprocessor;
use super::token::{Kind, Token};
use std::rc::Rc;

impl Preprocessor<'_> {
    pub(super) fn eval_if(&mut self, args: &[Token], at: &Token) -> bool {
        let replaced = self.replace_defined(args);
        let expanded = self.expand_tokens(replaced);
        let toks: Vec<Token> = expanded.into_iter().filter(|t| !t.is_blank()).collect();
        if toks.is_empty() {
            self.error(at.origin, at.text.len(), "`#if` with no expression");
            return false;
        }
        let mut p = Parser {
            toks: &toks,
            i: 0,
            depth: 0,
        };
        match p.ternary().and_then(|v| {
            if p.i < toks.len() {
                Err((
                    p.i,
                    format!("unexpected `{}` in `#if` expression", toks[p.i].text),
                ))
            } else {
                Ok(v)
            }
        }) {
            Ok(v) => v != 0,
            Err((i, msg)) => {
                let t = toks.get(i).unwrap_or(at);
                self.error(t.origin, t.text.len(), msg);
                false
            }
        }
    }

    /// Replaces `defined X` and `defined(X)` by `1` or `0` before expansion.
    fn replace_defined(&mut self, args: &[Token]) -> Vec<Token> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < args.len() {
            let t = &args[i];
            if t.is(Kind::Ident, "defined") {
                let mut j = super::skip_blank(args, i + 1);
                let paren = args.get(j).is_some_and(|t| t.is_punct('('));
                if paren {
                    j = super::skip_blank(args, j + 1);
                }
                if let Some(name) = args.get(j).filter(|t| t.kind == Kind::Ident) {
                    let value = self.macros.contains_key(&name.text);
                    let mut end = j + 1;
                    if paren {
                        end = super::skip_blank(args, end);
                        if !args.get(end).is_some_and(|t| t.is_punct(')')) {
                            self.error(t.origin, 7, "missing `)` after `defined(NAME`");
                        }
                        end += 1;
                    }
                    let mut v = t.clone();
                    v.kind = Kind::Number;
                    v.text = Rc::from(if value { "1" } else { "0" });
                    v.literal = false;
                    out.push(v);
                    i = end;
                    continue;
                }
                self.error(t.origin, 7, "`defined` needs a macro name");
            }
            out.push(t.clone());
            i += 1;
        }
        out
    }
}

type PResult = Result<i64, (usize, String)>;

/// How deep `#if` expressions may nest (parentheses, unary operators, `?:`): the
/// evaluator recurses, so a line of 100 000 `(` would overflow the stack.
const MAX_IF_DEPTH: usize = 200;

struct Parser<'t> {
    toks: &'t [Token],
    i: usize,
    /// Nesting of the recursion, for [`MAX_IF_DEPTH`].
    depth: usize,
}

/// Binary operators by precedence level, loosest first.
const LEVELS: &[&[&str]] = &[
    &["||"],
    &["&&"],
    &["|"],
    &["^"],
    &["&"],
    &["==", "!="],
    &["<", ">", "<=", ">="],
    &["<<", ">>"],
    &["+", "-"],
    &["*", "/", "%"],
];

impl Parser<'_> {
    /// The operator at the cursor, joining two one-character tokens (`&&`, `<=`, ...).
    fn op(&self) -> Option<(String, usize)> {
        let t = self.toks.get(self.i)?;
        if t.kind != Kind::Punct {
            return None;
        }
        if let Some(n) = self.toks.get(self.i + 1).filter(|n| n.kind == Kind::Punct) {
            let two = format!("{}{}", t.text, n.text);
            if ["||", "&&", "==", "!=", "<=", ">=", "<<", ">>"].contains(&two.as_str()) {
                return Some((two, 2));
            }
        }
        Some((t.text.to_string(), 1))
    }

    fn ternary(&mut self) -> PResult {
        self.nested(Self::ternary_inner)
    }

    fn ternary_inner(&mut self) -> PResult {
        let c = self.binary(0)?;
        if self.op().is_some_and(|(o, _)| o == "?") {
            self.i += 1;
            let a = self.ternary()?;
            if self.op().is_none_or(|(o, _)| o != ":") {
                return Err((self.i, "expected `:` in `#if` expression".into()));
            }
            self.i += 1;
            let b = self.ternary()?;
            return Ok(if c != 0 { a } else { b });
        }
        Ok(c)
    }

    fn binary(&mut self, level: usize) -> PResult {
        if level == LEVELS.len() {
            return self.unary();
        }
        let mut lhs = self.binary(level + 1)?;
        while let Some((op, n)) = self
            .op()
            .filter(|(o, _)| LEVELS[level].contains(&o.as_str()))
        {
            let at = self.i;
            self.i += n;
            let rhs = self.binary(level + 1)?;
            lhs = apply(&op, lhs, rhs).ok_or((at, "division by zero in `#if`".to_string()))?;
        }
        Ok(lhs)
    }

    fn unary(&mut self) -> PResult {
        self.nested(Self::unary_inner)
    }

    /// `f` one level deeper, an error past [`MAX_IF_DEPTH`].
    fn nested(&mut self, f: fn(&mut Self) -> PResult) -> PResult {
        if self.depth >= MAX_IF_DEPTH {
            return Err((
                self.i,
                format!("`#if` expression nested more than {MAX_IF_DEPTH} deep"),
            ));
        }
        self.depth += 1;
        let v = f(self);
        self.depth -= 1;
        v
    }

    fn unary_inner(&mut self) -> PResult {
        let Some(t) = self.toks.get(self.i) else {
            return Err((self.i, "`#if` expression ends early".into()));
        };
        self.i += 1;
        match t.kind {
            Kind::Number => parse_int(&t.text).ok_or((
                self.i - 1,
                format!("`{}` is not an integer constant", t.text),
            )),
            Kind::Char => Ok(t.text.chars().nth(1).map_or(0, |c| c as i64)),
            Kind::Ident => Ok(0),
            Kind::Punct => match &*t.text {
                "(" => {
                    let v = self.ternary()?;
                    if !self.toks.get(self.i).is_some_and(|t| t.is_punct(')')) {
                        return Err((self.i, "missing `)` in `#if` expression".into()));
                    }
                    self.i += 1;
                    Ok(v)
                }
                "-" => Ok(self.unary()?.wrapping_neg()),
                "+" => self.unary(),
                "!" => Ok(i64::from(self.unary()? == 0)),
                "~" => Ok(!self.unary()?),
                _ => Err((
                    self.i - 1,
                    format!("unexpected `{}` in `#if` expression", t.text),
                )),
            },
            _ => Err((
                self.i - 1,
                format!("unexpected `{}` in `#if` expression", t.text),
            )),
        }
    }
}

fn apply(op: &str, a: i64, b: i64) -> Option<i64> {
    Some(match op {
        "||" => i64::from(a != 0 || b != 0),
        "&&" => i64::from(a != 0 && b != 0),
        "|" => a | b,
        "^" => a ^ b,
        "&" => a & b,
        "==" => i64::from(a == b),
        "!=" => i64::from(a != b),
        "<" => i64::from(a < b),
        ">" => i64::from(a > b),
        "<=" => i64::from(a <= b),
        ">=" => i64::from(a >= b),
        "<<" => a.wrapping_shl(b as u32),
        ">>" => a.wrapping_shr(b as u32),
        "+" => a.wrapping_add(b),
        "-" => a.wrapping_sub(b),
        "*" => a.wrapping_mul(b),
        "/" => a.checked_div(b)?,
        "%" => a.checked_rem(b)?,
        _ => return None,
    })
}

/// An integer constant with C's prefixes (`0x`, `0`) and suffixes (`u`, `l`).
fn parse_int(s: &str) -> Option<i64> {
    let s = s.trim_end_matches(['u', 'U', 'l', 'L']);
    if let Some(hex) = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        return i64::from_str_radix(hex, 16).ok();
    }
    if s.len() > 1 && s.starts_with('0') {
        return i64::from_str_radix(&s[1..], 8).ok();
    }
    s.parse().ok()
}
