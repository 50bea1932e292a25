//! Expressions and statements to bytecode. The layout of the short-circuit checks mirrors
//! cpfg's evaluator (see `vm::ops`): after a compound operand that has a sibling, the check
//! of its parent runs; when an operator is skipped, the check of *its* parent runs too.

use super::Compiler;
use super::scope::Binding;
use crate::syntax::ast::{BinOp, Expr, ExprKind, LValue, Stmt, UnOp};
use crate::vm::{CodeRange, Func1, Func2, Op, ScanTarget};

#[derive(Clone, Copy, PartialEq, Eq)]
enum Parent {
    Or,
    And,
    Ternary,
    Other,
}

impl Compiler {
    pub(super) fn emit(&mut self, op: Op, at: usize) -> usize {
        self.prog.code.ops.push(op);
        self.prog.code.positions.push(at as u32);
        self.prog.code.ops.len() - 1
    }

    fn here(&self) -> u32 {
        self.prog.code.ops.len() as u32
    }

    fn patch(&mut self, op: usize, target: u32) {
        match &mut self.prog.code.ops[op] {
            Op::OrCheck(t)
            | Op::AndCheck(t)
            | Op::TernaryCond(t)
            | Op::Jump(t)
            | Op::JumpIfZero(t)
            | Op::JumpIfNonZero(t) => *t = target,
            Op::TernaryThen { skip, .. } => *skip = target,
            _ => {}
        }
    }

    /// Compiles an expression whose value is left on top of the stack.
    pub(super) fn expression(&mut self, e: &Expr) -> CodeRange {
        let start = self.here();
        let skips = self.expr(e);
        let end = self.here();
        for s in skips {
            self.patch(s, end);
        }
        CodeRange { start, end }
    }

    /// Compiles a statement block.
    pub(super) fn block(&mut self, stmts: &[Stmt]) -> CodeRange {
        let start = self.here();
        for s in stmts {
            self.statement(s);
        }
        CodeRange {
            start,
            end: self.here(),
        }
    }

    fn statement(&mut self, s: &Stmt) {
        match s {
            Stmt::Assign { target, value } => self.assign(target, value),
            Stmt::Expr(e) => {
                self.expression(e);
                self.emit(Op::Discard, e.at);
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                self.expression(cond);
                let jz = self.emit(Op::JumpIfZero(0), cond.at);
                self.block(then);
                if otherwise.is_empty() {
                    let end = self.here();
                    self.patch(jz, end);
                } else {
                    let jmp = self.emit(Op::Jump(0), cond.at);
                    let else_start = self.here();
                    self.patch(jz, else_start);
                    self.block(otherwise);
                    let end = self.here();
                    self.patch(jmp, end);
                }
            }
            Stmt::While { cond, body } => {
                let top = self.here();
                self.expression(cond);
                let jz = self.emit(Op::JumpIfZero(0), cond.at);
                self.block(body);
                self.emit(Op::Jump(top), cond.at);
                let end = self.here();
                self.patch(jz, end);
            }
            Stmt::DoWhile { body, cond } => {
                let top = self.here();
                self.block(body);
                self.expression(cond);
                self.emit(Op::JumpIfNonZero(top), cond.at);
            }
        }
    }

    fn assign(&mut self, target: &LValue, value: &Expr) {
        let binding = self
            .scope
            .lookup(&target.name, false, target.at, &mut self.issues);
        match binding {
            Binding::Scalar(slot) if target.index.is_empty() => {
                self.expression(value);
                self.emit(Op::Store(slot), target.at);
            }
            Binding::Global(g) if target.index.is_empty() => {
                self.expression(value);
                self.emit(Op::StoreGlobal(g), target.at);
            }
            Binding::Array(a) if !target.index.is_empty() => {
                if self.check_dims(a, target.index.len(), &target.name, target.at) {
                    for i in &target.index {
                        self.expression(i);
                    }
                    self.expression(value);
                    self.emit(Op::StoreArray(a), target.at);
                }
            }
            Binding::Array(_) => self.error(
                target.at,
                target.name.len(),
                format!(
                    "`{}` is an array: assign to an element, e.g. `{}[0] = ...`",
                    target.name, target.name
                ),
            ),
            _ => self.error(
                target.at,
                target.name.len(),
                format!("`{}` is not an array and cannot be indexed", target.name),
            ),
        }
    }

    fn check_dims(&mut self, a: u16, n: usize, name: &str, at: usize) -> bool {
        let dims = self.scope.arrays[a as usize].dims.len();
        if dims != n {
            self.error(
                at,
                name.len(),
                format!(
                    "array `{name}` has {dims} dimension{}, but {n} index{} given",
                    if dims == 1 { "" } else { "s" },
                    if n == 1 { " is" } else { "es are" }
                ),
            );
            return false;
        }
        true
    }

    /// Emits `e`; returns the ops that jump when `e`'s operator is skipped (to be patched
    /// by the caller to `e`'s skip exit).
    fn expr(&mut self, e: &Expr) -> Vec<usize> {
        match &e.kind {
            ExprKind::Number(v) => {
                self.emit(Op::Num(*v), e.at);
                Vec::new()
            }
            ExprKind::Str(i) => {
                self.emit(Op::Num(crate::string::string_value(*i)), e.at);
                Vec::new()
            }
            ExprKind::Var(name) => {
                match self.scope.lookup(name, true, e.at, &mut self.issues) {
                    Binding::Scalar(s) => self.emit(Op::Load(s), e.at),
                    Binding::Global(g) => self.emit(Op::LoadGlobal(g), e.at),
                    Binding::Array(_) => {
                        self.error(
                            e.at,
                            e.len,
                            format!("`{name}` is an array: use an element, e.g. `{name}[0]`"),
                        );
                        self.emit(Op::Num(0.0), e.at)
                    }
                };
                Vec::new()
            }
            ExprKind::Index(name, index) => {
                match self.scope.lookup(name, true, e.at, &mut self.issues) {
                    Binding::Array(a) if self.check_dims(a, index.len(), name, e.at) => {
                        let kids: Vec<&Expr> = index.iter().collect();
                        self.children(Parent::Other, &kids, Op::LoadArray(a), e.at)
                    }
                    Binding::Array(_) => {
                        self.emit(Op::Num(0.0), e.at);
                        Vec::new()
                    }
                    _ => {
                        self.error(
                            e.at,
                            name.len(),
                            format!("`{name}` is not an array and cannot be indexed"),
                        );
                        self.emit(Op::Num(0.0), e.at);
                        Vec::new()
                    }
                }
            }
            ExprKind::Addr(name, _) => {
                let op = match self.scope.lookup(name, false, e.at, &mut self.issues) {
                    Binding::Scalar(s) => Op::Addr(s),
                    _ => Op::Num(0.0),
                };
                self.emit(op, e.at);
                Vec::new()
            }
            ExprKind::Unary(op, a) => {
                let op = match op {
                    UnOp::Neg => Op::Neg,
                    UnOp::Not => Op::Not,
                };
                self.children(Parent::Other, &[a], op, e.at)
            }
            ExprKind::Binary(op, a, b) => {
                let (parent, op) = match op {
                    BinOp::Or => (Parent::Or, Op::Or),
                    BinOp::And => (Parent::And, Op::And),
                    BinOp::Eq => (Parent::Other, Op::Eq),
                    BinOp::Ne => (Parent::Other, Op::Ne),
                    BinOp::Lt => (Parent::Other, Op::Lt),
                    BinOp::Le => (Parent::Other, Op::Le),
                    BinOp::Gt => (Parent::Other, Op::Gt),
                    BinOp::Ge => (Parent::Other, Op::Ge),
                    BinOp::Add => (Parent::Other, Op::Add),
                    BinOp::Sub => (Parent::Other, Op::Sub),
                    BinOp::Mul => (Parent::Other, Op::Mul),
                    BinOp::Div => (Parent::Other, Op::Div),
                    BinOp::Rem => (Parent::Other, Op::Rem),
                    BinOp::Pow => (Parent::Other, Op::Pow),
                };
                self.children(parent, &[a, b], op, e.at)
            }
            ExprKind::Ternary(c, t, f) => {
                self.children(Parent::Ternary, &[c, t, f], Op::Ternary, e.at)
            }
            ExprKind::Call(name, args) => self.call(name, args, e),
        }
    }

    /// Emits the operands of an operator and the operator itself, with cpfg's checks.
    fn children(&mut self, parent: Parent, kids: &[&Expr], apply: Op, at: usize) -> Vec<usize> {
        let mut parent_skips = Vec::new();
        let mut ternary_cond: Option<usize> = None;
        let mut ternary_then: Option<usize> = None;
        for (i, kid) in kids.iter().enumerate() {
            if i == 2
                && let Some(tc) = ternary_cond.take()
            {
                let start = self.here();
                self.patch(tc, start);
            }
            let kid_skips = self.expr(kid);
            let last = i + 1 == kids.len();
            if !last {
                let here = self.here();
                for s in kid_skips {
                    self.patch(s, here);
                }
                if kid.is_compound() {
                    match (parent, i) {
                        (Parent::Or, 0) => parent_skips.push(self.emit(Op::OrCheck(0), kid.at)),
                        (Parent::And, 0) => parent_skips.push(self.emit(Op::AndCheck(0), kid.at)),
                        (Parent::Ternary, 0) => {
                            ternary_cond = Some(self.emit(Op::TernaryCond(0), kid.at))
                        }
                        (Parent::Ternary, 1) => {
                            let op = self.emit(Op::TernaryThen { apply: 0, skip: 0 }, kid.at);
                            parent_skips.push(op);
                            ternary_then = Some(op);
                        }
                        _ => {}
                    }
                }
            } else if !kid_skips.is_empty() {
                if matches!(parent, Parent::Or | Parent::And) {
                    // Normal path: to the apply. Skip path: the parent's own check first.
                    let jump = self.emit(Op::Jump(0), kid.at);
                    let skip_exit = self.here();
                    for s in kid_skips {
                        self.patch(s, skip_exit);
                    }
                    let check = if parent == Parent::Or {
                        Op::OrCheck(0)
                    } else {
                        Op::AndCheck(0)
                    };
                    parent_skips.push(self.emit(check, kid.at));
                    let apply_at = self.here();
                    self.patch(jump, apply_at);
                } else {
                    let apply_at = self.here();
                    for s in kid_skips {
                        self.patch(s, apply_at);
                    }
                }
            }
        }
        let apply_at = self.emit(apply, at) as u32;
        if let Some(tt) = ternary_then
            && let Op::TernaryThen { apply, .. } = &mut self.prog.code.ops[tt]
        {
            *apply = apply_at;
        }
        parent_skips
    }

    fn call(&mut self, name: &str, args: &[Expr], e: &Expr) -> Vec<usize> {
        let at = e.at;
        if let Some(note) = interactive_note(name) {
            self.warn(at, name.len(), format!("`{name}` {note}"));
        }
        if let Some(f) = func1(name) {
            self.arity(name, args, 1, e);
            if args.is_empty() {
                self.emit(Op::Num(0.0), at);
                self.emit(Op::Call1(f), at);
                return Vec::new();
            }
            let kids: Vec<&Expr> = args.iter().collect();
            return self.children(Parent::Other, &kids, Op::Call1(f), at);
        }
        if let Some(f) = func2(name) {
            self.arity(name, args, 2, e);
            for _ in args.len()..2 {
                self.emit(Op::Num(0.0), at);
            }
            let kids: Vec<&Expr> = args.iter().collect();
            return self.children(Parent::Other, &kids, Op::Call2(f), at);
        }
        match name {
            "printf" => {
                let Some(format) = self.string_arg(name, args.first(), e) else {
                    return Vec::new();
                };
                let rest: Vec<&Expr> = args[1..].iter().collect();
                self.value_args(
                    &rest,
                    Op::Printf {
                        format,
                        argc: rest.len().min(255) as u8,
                    },
                    at,
                )
            }
            "fprintf" => {
                if args.len() < 2 {
                    self.error(
                        at,
                        e.len,
                        "`fprintf` needs a file and a format: `fprintf(f, \"%g\\n\", x)`",
                    );
                    self.emit(Op::Num(0.0), at);
                    return Vec::new();
                }
                let Some(format) = self.string_arg(name, args.get(1), e) else {
                    return Vec::new();
                };
                self.expression(&args[0]);
                let rest: Vec<&Expr> = args[2..].iter().collect();
                self.value_args(
                    &rest,
                    Op::Fprintf {
                        format,
                        argc: rest.len().min(255) as u8,
                    },
                    at,
                )
            }
            "fscanf" => self.fscanf(args, e),
            "fopen" => {
                let name_idx = self.string_arg(name, args.first(), e);
                let mode_idx = self.string_arg(name, args.get(1), e);
                if let (Some(n), Some(m)) = (name_idx, mode_idx) {
                    self.emit(Op::Fopen { name: n, mode: m }, at);
                }
                Vec::new()
            }
            "inblob" => {
                self.error(
                    at,
                    e.len,
                    "`inblob` (blob fields of the view file's `blob:` lines) is not supported",
                );
                self.emit(Op::Num(0.0), at);
                Vec::new()
            }
            _ => {
                self.error(at, e.len, format!("unknown function `{name}`"));
                self.emit(Op::Num(0.0), at);
                Vec::new()
            }
        }
    }

    fn value_args(&mut self, args: &[&Expr], op: Op, at: usize) -> Vec<usize> {
        if args.is_empty() {
            self.emit(op, at);
            return Vec::new();
        }
        self.children(Parent::Other, args, op, at)
    }

    fn arity(&mut self, name: &str, args: &[Expr], n: usize, e: &Expr) {
        if args.len() != n && !(n == 1 && args.is_empty() && is_dummy_arg(name)) {
            let note = if args.len() > n {
                "; cpfg applies it to the last one and leaves the others in the expression"
            } else {
                "; the missing ones are 0"
            };
            self.warn(
                e.at,
                e.len,
                format!(
                    "`{name}` takes {n} argument{}, {} given{note}",
                    if n == 1 { "" } else { "s" },
                    args.len()
                ),
            );
        }
    }

    fn string_arg(&mut self, func: &str, arg: Option<&Expr>, e: &Expr) -> Option<u32> {
        match arg.map(|a| &a.kind) {
            Some(ExprKind::Str(i)) => Some(*i),
            _ => {
                let at = arg.map_or(e.at, |a| a.at);
                self.error(
                    at,
                    arg.map_or(e.len, |a| a.len),
                    format!("`{func}` needs a string literal here, e.g. \"%g\\n\""),
                );
                self.emit(Op::Num(0.0), e.at);
                None
            }
        }
    }

    fn fscanf(&mut self, args: &[Expr], e: &Expr) -> Vec<usize> {
        if args.len() < 2 {
            self.error(
                e.at,
                e.len,
                "`fscanf` needs a file and a format: `fscanf(f, \"%lf\", &x)`",
            );
            self.emit(Op::Num(0.0), e.at);
            return Vec::new();
        }
        let Some(format) = self.string_arg("fscanf", args.get(1), e) else {
            return Vec::new();
        };
        self.expression(&args[0]);
        let mut targets = Vec::new();
        for a in &args[2..] {
            let ExprKind::Addr(name, index) = &a.kind else {
                self.error(
                    a.at,
                    a.len,
                    "`fscanf` stores into `&variable` or `&array[i]`",
                );
                continue;
            };
            match self.scope.lookup(name, false, a.at, &mut self.issues) {
                Binding::Scalar(s) if index.is_empty() => targets.push(ScanTarget::Var(s)),
                Binding::Global(g) if index.is_empty() => targets.push(ScanTarget::Global(g)),
                Binding::Array(arr) if self.check_dims(arr, index.len(), name, a.at) => {
                    for i in index {
                        self.expression(i);
                    }
                    targets.push(ScanTarget::Array(arr));
                }
                _ => self.error(
                    a.at,
                    a.len,
                    format!("`&{name}` does not name a variable or an array element"),
                ),
            }
        }
        let t = self.prog.code.scan_targets.len() as u32;
        self.prog.code.scan_targets.push(targets);
        self.emit(Op::Fscanf { format, targets: t }, e.at);
        Vec::new()
    }
}

/// What interactive functions do in a derivation without cpfg's window.
fn interactive_note(name: &str) -> Option<&'static str> {
    Some(match name {
        "play" => "plays a sound in cpfg on Windows; sprig ignores it",
        "Display" => "chooses which frames cpfg's window shows; sprig has no window and ignores it",
        "vvXmin" | "vvXmax" | "vvYmin" | "vvYmax" => {
            "reports cpfg's window; without one it is 0, as in cpfg's batch mode"
        }
        _ => return None,
    })
}

/// Functions whose argument cpfg ignores (cpfg requires one anyway).
fn is_dummy_arg(name: &str) -> bool {
    name.starts_with("vv") || name == "GetDerivationLength"
}

fn func1(name: &str) -> Option<Func1> {
    Some(match name {
        "sin" => Func1::Sin,
        "cos" => Func1::Cos,
        "tan" => Func1::Tan,
        "asin" => Func1::Asin,
        "acos" => Func1::Acos,
        "atan" => Func1::Atan,
        "exp" => Func1::Exp,
        "log" => Func1::Log,
        "sqrt" => Func1::Sqrt,
        "fabs" => Func1::Fabs,
        "floor" => Func1::Floor,
        "ceil" => Func1::Ceil,
        "trunc" => Func1::Trunc,
        "sign" => Func1::Sign,
        "ran" => Func1::Ran,
        "srand" => Func1::Srand,
        "stop" => Func1::Stop,
        "Display" => Func1::Display,
        "play" => Func1::Play,
        "curveGAL" => Func1::CurveLength,
        "GetDerivationLength" => Func1::GetDerivationLength,
        "SetDerivationLength" => Func1::SetDerivationLength,
        "vvXmin" => Func1::ViewVolume(0),
        "vvXmax" => Func1::ViewVolume(1),
        "vvYmin" => Func1::ViewVolume(2),
        "vvYmax" => Func1::ViewVolume(3),
        "vvZmin" => Func1::ViewVolume(4),
        "vvZmax" => Func1::ViewVolume(5),
        "vvScale" => Func1::ViewVolume(6),
        "ambR" => Func1::Material(0),
        "ambG" => Func1::Material(1),
        "ambB" => Func1::Material(2),
        "difR" => Func1::Material(3),
        "difG" => Func1::Material(4),
        "difB" => Func1::Material(5),
        "spcR" => Func1::Material(6),
        "spcG" => Func1::Material(7),
        "spcB" => Func1::Material(8),
        "coef" => Func1::Material(9),
        "fclose" => Func1::Fclose,
        "fflush" => Func1::Fflush,
        _ => return None,
    })
}

fn func2(name: &str) -> Option<Func2> {
    Some(match name {
        "nran" => Func2::Nran,
        "bran" => Func2::Bran,
        "biran" => Func2::Biran,
        "func" => Func2::Func,
        "curveX" => Func2::Curve(0),
        "curveY" => Func2::Curve(1),
        "curveZ" => Func2::Curve(2),
        _ => return None,
    })
}
