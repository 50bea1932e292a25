//! From the syntax tree to a [`Program`]: names bound in textual order, expressions and
//! blocks compiled once to bytecode, constant successor modules encoded ahead of time.

mod expr;
mod scope;

use crate::library::NoLibrary;
use crate::program::*;
use crate::string;
use crate::syntax::ast::*;
use crate::syntax::{ParsedFile, SyntaxIssue};
use crate::vm::{self, CodeRange, Ctx, Machine};
use scope::Scope;

pub struct Compiler {
    prog: Program,
    scope: Scope,
    issues: Vec<SyntaxIssue>,
}

/// Compiles a parsed file. Problems come back as issues (errors and warnings).
pub fn compile(file: &ParsedFile) -> (Program, Vec<SyntaxIssue>) {
    let mut c = Compiler {
        prog: Program::default(),
        scope: Scope::default(),
        issues: Vec::new(),
    };
    c.prog.code.strings = file.strings.clone();
    c.prog.code.string_sites = file.string_sites.clone();
    let mut globals = false;
    for (i, ls) in file.lsystems.iter().enumerate() {
        let sys = c.system(ls, i == 0, &mut globals);
        c.prog.systems.push(sys);
    }
    c.prog.has_queries = file.lsystems.iter().any(has_query);
    let mut seen = std::collections::HashSet::new();
    for (i, s) in c.prog.systems.iter().enumerate() {
        if !seen.insert(s.id) && i > 0 {
            let at = file.lsystems[i].at;
            c.issues.push(SyntaxIssue {
                at,
                len: 8,
                message: format!(
                    "two L-systems have the label {}; `?({}, s)` calls the first",
                    s.id, s.id
                ),
                help: None,
                warning: true,
            });
        }
    }
    (c.prog, c.issues)
}

impl Compiler {
    fn error(&mut self, at: usize, len: usize, message: impl Into<String>) {
        self.issues.push(SyntaxIssue {
            at,
            len,
            message: message.into(),
            help: None,
            warning: false,
        });
    }

    fn warn(&mut self, at: usize, len: usize, message: impl Into<String>) {
        self.issues.push(SyntaxIssue {
            at,
            len,
            message: message.into(),
            help: None,
            warning: true,
        });
    }

    fn system(&mut self, ls: &LSystemAst, main: bool, globals: &mut bool) -> System {
        self.scope = Scope::default();
        self.scope.globals = *globals;
        let mut sys = System {
            label: ls.label.clone(),
            id: label_id(&ls.label),
            ring: ls.ring,
            stochastic: ls.seed.is_some(),
            ..System::default()
        };
        for item in &ls.order {
            match *item {
                HeaderItem::Seed => {
                    if let Some(e) = &ls.seed {
                        sys.seed = self.const_int(e);
                    }
                }
                HeaderItem::DerivationLength => {
                    if let Some(e) = &ls.derivation_length {
                        let n = self.const_int(e);
                        if n < 0 {
                            // Negative, or beyond C's `int` (cpfg's conversion gives INT_MIN).
                            self.warn(e.at, e.len, "a derivation length below 0 or beyond 2147483647 (C's `int`): no step is derived");
                        }
                        sys.derivation_length = n.clamp(0, i32::MAX as i64) as i32;
                    }
                    if main {
                        *globals = true;
                        self.scope.globals = true;
                    }
                }
                HeaderItem::Array(i) => self.array(&ls.arrays[i], &mut sys),
                HeaderItem::External(i) => {
                    let (name, at) = &ls.externals[i];
                    self.warn(*at, name.len(), format!("`external {name}` is not linked to a calling L-system in sprig: it is a variable of this L-system"));
                    self.scope.lookup(name, false, *at, &mut self.issues);
                }
                HeaderItem::Block(i) => {
                    let (kind, stmts) = &ls.blocks[i];
                    let code = Some(self.block(stmts));
                    match kind {
                        BlockKind::Start => sys.start = code,
                        BlockKind::StartEach => sys.start_each = code,
                        BlockKind::EndEach => sys.end_each = code,
                        BlockKind::End => sys.end = code,
                    }
                }
            }
        }
        if main && ls.derivation_length.is_none() {
            self.warn(ls.at, 8, "this L-system has no `derivation length:`, so no step is derived (give one, or use `-n STEPS`)");
        }
        if let Some((consider, syms)) = &ls.ignore {
            for c in 1..128usize {
                sys.ignored.0[c] = *consider;
            }
            for &s in syms {
                sys.ignored.0[s as usize & 0x7F] = !*consider;
            }
        }
        sys.axiom = self.successor(&ls.axiom);
        for p in &ls.productions {
            let prod = self.production(p, sys.stochastic, false);
            sys.rules.push(prod);
        }
        sys.decomposition = ls.decomposition.as_ref().map(|s| self.section(s));
        sys.homomorphism = ls.homomorphism.as_ref().map(|s| self.section(s));
        sys.initial_vars = std::mem::take(&mut self.scope.vars);
        sys.arrays = std::mem::take(&mut self.scope.arrays);
        sys
    }

    fn array(&mut self, a: &ArrayDecl, sys: &mut System) {
        let mut dims = Vec::new();
        for d in &a.dims {
            let v = self.const_int(d);
            if v < 1 {
                self.error(
                    d.at,
                    d.len,
                    format!("array size must be at least 1, not {v}"),
                );
                return;
            }
            dims.push(v.min(u32::MAX as i64) as u32);
        }
        match self.scope.declare_array(&a.name, dims) {
            Ok(id) => {
                let total = self.scope.arrays[id as usize].dims.iter().product::<u32>() as usize;
                if a.init.len() > total {
                    self.warn(a.at, a.name.len(), format!("array `{}` has {total} elements but {} initial values: the extra ones are ignored", a.name, a.init.len()));
                }
                let init: Vec<CodeRange> = a
                    .init
                    .iter()
                    .take(total)
                    .map(|e| self.expression(e))
                    .collect();
                // Initial values also at compile time, so later sizes can use them.
                let base = self.scope.arrays[id as usize].base as usize;
                for (k, r) in init.iter().enumerate() {
                    let v = self.const_eval(*r);
                    self.scope.vars[base + k] = v;
                }
                sys.define.push((id, init));
            }
            Err(msg) => self.error(a.at, a.name.len(), msg),
        }
    }

    fn section(&mut self, s: &crate::syntax::ast::Section) -> crate::program::Section {
        let max_depth = match &s.maximum_depth {
            Some(e) => self.const_int(e).clamp(i32::MIN as i64, i32::MAX as i64) as i32,
            None => 1,
        };
        let seed = s
            .seed
            .as_ref()
            .map(|e| self.const_int(e))
            .filter(|&v| v >= 0);
        let mut rules = Rules::default();
        for p in &s.productions {
            let prod = self.production(p, false, true);
            rules.push(prod);
        }
        crate::program::Section {
            rules,
            max_depth,
            warnings: s.warnings,
            seed,
        }
    }

    fn production(&mut self, p: &ProductionAst, stochastic: bool, in_section: bool) -> Production {
        self.scope.enter_production();
        // Formals are declared in textual order (left context first), as cpfg does; the
        // left context is then stored nearest module first.
        let mut left: Vec<ContextItem> = p
            .left
            .iter()
            .map(|m| {
                if matches!(m.symbol, b'[' | b']') {
                    self.warn(m.at, 1, "a bracket in a left context never matches: cpfg skips branches when it looks left");
                }
                ContextItem::Module(self.pattern(m))
            })
            .collect();
        left.reverse();
        let strict: Vec<Pattern> = p.strict.iter().map(|m| self.pattern(m)).collect();
        let right: Vec<ContextItem> = p
            .right
            .iter()
            .map(|m| {
                if m.symbol == b'=' && m.params.is_empty() {
                    ContextItem::SkipBranch
                } else {
                    ContextItem::Module(self.pattern(m))
                }
            })
            .collect();
        if right.last() == Some(&ContextItem::SkipBranch) {
            self.warn(
                p.right.last().map_or(p.at, |m| m.at),
                1,
                "`=` at the end of a right context has nothing to match after it",
            );
        }
        let pre = (!p.pre.is_empty()).then(|| self.block(&p.pre));
        let condition = p.condition.as_ref().map(|e| self.expression(e));
        let post = (!p.post.is_empty()).then(|| self.block(&p.post));
        let successor = self.successor(&p.successor);
        let probability = p.probability.as_ref().map(|e| {
            if !stochastic && !in_section {
                self.warn(e.at, e.len, "a probability in an L-system without `seed:` is ignored (cpfg picks the first matching production)");
            }
            self.expression(e)
        });
        self.scope.leave_production();
        if p.object {
            self.warn(
                p.at,
                3,
                "`-o>` (a Rayshade object production) derives like `-->`",
            );
        }
        Production {
            at: p.at as u32,
            strict,
            left,
            right,
            pre,
            condition,
            post,
            probability,
            successor,
        }
    }

    fn pattern(&mut self, m: &FormalModule) -> Pattern {
        let slots = m
            .params
            .iter()
            .map(|(name, _)| self.scope.declare_formal(name))
            .collect();
        Pattern {
            symbol: m.symbol,
            slots,
        }
    }

    /// Compiles modules with actual parameters; constant modules become bytes.
    fn successor(&mut self, modules: &[ActualModule]) -> Successor {
        let mut items = Vec::new();
        let mut run_start = self.prog.bytes.len();
        for m in modules {
            let mut params = Vec::with_capacity(m.params.len());
            let mut constant = true;
            for e in &m.params {
                let p = if let ExprKind::Var(name) = &e.kind {
                    match self.scope.lookup(name, true, e.at, &mut self.issues) {
                        scope::Binding::Scalar(s) => Param::Var(s),
                        _ => Param::Code(self.expression(e)),
                    }
                } else {
                    Param::Code(self.expression(e))
                };
                constant &= is_constant(e);
                params.push(p);
            }
            if constant {
                let values: Vec<f32> = params
                    .iter()
                    .map(|p| match p {
                        Param::Code(r) => string::to_param(self.const_eval(*r)),
                        Param::Var(_) => 0.0,
                    })
                    .collect();
                string::push_module(&mut self.prog.bytes, m.symbol, &values);
            } else {
                let end = self.prog.bytes.len();
                if end > run_start {
                    items.push(SuccItem::Bytes {
                        start: run_start as u32,
                        end: end as u32,
                    });
                }
                items.push(SuccItem::Module {
                    symbol: m.symbol,
                    params,
                });
                run_start = self.prog.bytes.len();
            }
        }
        let end = self.prog.bytes.len();
        if end > run_start {
            items.push(SuccItem::Bytes {
                start: run_start as u32,
                end: end as u32,
            });
        }
        Successor {
            items,
            modules: modules.len() as u32,
        }
    }

    /// Evaluates compiled code now, with the variables' initial values.
    fn const_eval(&mut self, r: CodeRange) -> f64 {
        let mut m = Machine::default();
        let mut vars = self.scope.vars.clone();
        let arrays = self.scope.arrays.clone();
        let mut ctx = Ctx {
            code: &self.prog.code,
            vars: &mut vars,
            arrays: &arrays,
            library: &NoLibrary,
        };
        vm::run(&mut ctx, &mut m, r).unwrap_or(0.0)
    }

    /// A header value (`seed:`, `derivation length:`, sizes), truncated like C's `(int)`.
    fn const_int(&mut self, e: &Expr) -> i64 {
        let r = self.expression(e);
        let v = self.const_eval(r);
        if !v.is_finite() {
            self.error(e.at, e.len, format!("this value is {v}, not a number"));
            return 0;
        }
        vm::c_int(v) as i64
    }
}

/// Literals and operators on literals: evaluated once when compiling.
fn is_constant(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Number(_) | ExprKind::Str(_) => true,
        ExprKind::Unary(_, a) => is_constant(a),
        ExprKind::Binary(_, a, b) => is_constant(a) && is_constant(b),
        ExprKind::Ternary(a, b, c) => is_constant(a) && is_constant(b) && is_constant(c),
        _ => false,
    }
}

/// cpfg's id of a label: C `atof` of the text, truncated.
fn label_id(label: &str) -> i64 {
    let t = label.trim_start();
    let end = t
        .char_indices()
        .take_while(|&(i, c)| c.is_ascii_digit() || c == '.' || ((c == '-' || c == '+') && i == 0))
        .map(|(i, c)| i + c.len_utf8())
        .last()
        .unwrap_or(0);
    t[..end].parse::<f64>().map_or(0, |v| v as i64)
}

/// A query module `?` without parameters, or a `%` with parameters, anywhere.
fn has_query(ls: &LSystemAst) -> bool {
    let actual = |ms: &[ActualModule]| {
        ms.iter().any(|m| {
            (m.symbol == b'?' && m.params.is_empty()) || (m.symbol == b'%' && !m.params.is_empty())
        })
    };
    let formal = |ms: &[FormalModule]| {
        ms.iter().any(|m| {
            (m.symbol == b'?' && m.params.is_empty()) || (m.symbol == b'%' && !m.params.is_empty())
        })
    };
    let prods = |ps: &[ProductionAst]| {
        ps.iter().any(|p| {
            actual(&p.successor) || formal(&p.strict) || formal(&p.left) || formal(&p.right)
        })
    };
    actual(&ls.axiom)
        || prods(&ls.productions)
        || ls
            .decomposition
            .as_ref()
            .is_some_and(|s| prods(&s.productions))
        || ls
            .homomorphism
            .as_ref()
            .is_some_and(|s| prods(&s.productions))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_ids() {
        assert_eq!(label_id("1"), 1);
        assert_eq!(label_id("12abc"), 12);
        assert_eq!(label_id("plant"), 0);
        assert_eq!(label_id("2.9"), 2);
    }

    #[test]
    fn op_size_stays_small() {
        use crate::vm::Op;
        assert!(std::mem::size_of::<Op>() <= 16);
    }
}
