//! The bytecode interpreter: runs compiled expressions and statement blocks.

pub mod builtins;
pub mod io;
pub mod ops;

pub use ops::{CodeRange, Func1, Func2, Op, ScanTarget};

use crate::library::Library;
use crate::rng::Rand48;
use std::collections::BTreeMap;

/// All compiled code of a file: ops, the source position of each, string literals.
#[derive(Debug, Clone, Default)]
pub struct Code {
    pub ops: Vec<Op>,
    /// Byte offset (in the preprocessed text) of the expression each op came from.
    pub positions: Vec<u32>,
    pub strings: Vec<String>,
    /// Where each string literal starts (offset in the preprocessed text).
    pub string_sites: Vec<u32>,
    pub scan_targets: Vec<Vec<ScanTarget>>,
}

/// An array of one L-system: its slots and dimensions.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArrayInfo {
    pub name: String,
    pub base: u32,
    pub dims: Vec<u32>,
}

/// A runtime error: where (op index) and what.
#[derive(Debug, Clone, PartialEq)]
pub struct RunError {
    pub op: u32,
    pub message: String,
}

/// Most backward jumps one block may take before it is stopped (an endless `while`).
pub const MAX_LOOP_ITERATIONS: u64 = 100_000_000;

/// Mutable state shared by every evaluation: global variables, the random number streams
/// of expressions, open files, the stop flag and warnings.
pub struct Machine {
    /// `Q` (current step) and `Z` (derivation length).
    pub globals: [f64; 2],
    /// The stream of `ran`, `nran`, `bran`, `biran`.
    pub rng: Rand48,
    /// `nran`'s cached second value: cpfg starts with the flag set and the value 0.
    pub nran_cached: bool,
    pub nran_value: f64,
    pub io: io::Io,
    /// Set by `stop(n)`.
    pub stop_requested: bool,
    /// Most backward jumps one block may take before it is stopped (an endless `while`).
    pub loop_limit: u64,
    /// Derivation length as `GetDerivationLength` sees it.
    pub derivation_length: f64,
    /// Runtime warnings by op index: message and count.
    pub warnings: BTreeMap<u32, (String, u64)>,
    stack: Vec<f64>,
}

impl Default for Machine {
    fn default() -> Self {
        Machine {
            globals: [0.0; 2],
            rng: Rand48::for_functions(),
            nran_cached: true,
            nran_value: 0.0,
            io: io::Io::default(),
            stop_requested: false,
            loop_limit: MAX_LOOP_ITERATIONS,
            derivation_length: 0.0,
            warnings: BTreeMap::new(),
            stack: Vec::with_capacity(256),
        }
    }
}

impl Machine {
    pub fn warn(&mut self, op: u32, message: impl FnOnce() -> String) {
        self.warnings
            .entry(op)
            .and_modify(|e| e.1 += 1)
            .or_insert_with(|| (message(), 1));
    }
}

/// What one evaluation needs besides the machine.
pub struct Ctx<'a> {
    pub code: &'a Code,
    /// Variables of the current L-system (its own and its productions').
    pub vars: &'a mut [f64],
    pub arrays: &'a [ArrayInfo],
    pub library: &'a dyn Library,
}

/// Runs `range`; the value is the top of the stack at the end (0 when empty).
pub fn run(ctx: &mut Ctx, m: &mut Machine, range: CodeRange) -> Result<f64, RunError> {
    let mut stack = std::mem::take(&mut m.stack);
    stack.clear();
    let r = exec(ctx, m, range, &mut stack);
    let top = stack.last().copied().unwrap_or(0.0);
    m.stack = stack;
    r.map(|()| top)
}

fn pop(stack: &mut Vec<f64>) -> f64 {
    stack.pop().unwrap_or(0.0)
}

fn top(stack: &[f64]) -> f64 {
    stack.last().copied().unwrap_or(0.0)
}

/// C's `(char)` of a double on x86-64: convert to a 32-bit int (out of range and NaN give
/// INT_MIN) and keep the low byte.
fn c_char(x: f64) -> u8 {
    c_int(x) as u8
}

/// C's `(int)` of a double on x86-64.
pub fn c_int(x: f64) -> i32 {
    let in_range = x > -2_147_483_649.0 && x < 2_147_483_648.0;
    if !in_range { i32::MIN } else { x as i32 }
}

/// C's `(long)` of a double on x86-64.
pub fn c_long(x: f64) -> i64 {
    if !(i64::MIN as f64..-(i64::MIN as f64)).contains(&x) {
        i64::MIN
    } else {
        x as i64
    }
}

fn binary(stack: &mut Vec<f64>, f: impl FnOnce(f64, f64) -> f64) {
    let b = pop(stack);
    let a = pop(stack);
    stack.push(f(a, b));
}

fn exec(
    ctx: &mut Ctx,
    m: &mut Machine,
    range: CodeRange,
    stack: &mut Vec<f64>,
) -> Result<(), RunError> {
    let ops = &ctx.code.ops;
    let mut pc = range.start as usize;
    let end = range.end as usize;
    let mut back_jumps: u64 = 0;
    while pc < end {
        let op = ops[pc];
        let here = pc as u32;
        pc += 1;
        match op {
            Op::Num(v) => stack.push(v),
            Op::Load(s) => stack.push(ctx.vars.get(s as usize).copied().unwrap_or(0.0)),
            Op::Store(s) => {
                let v = pop(stack);
                if let Some(slot) = ctx.vars.get_mut(s as usize) {
                    *slot = v;
                }
                stack.clear();
            }
            Op::LoadGlobal(g) => stack.push(m.globals[g as usize & 1]),
            Op::StoreGlobal(g) => {
                m.globals[g as usize & 1] = pop(stack);
                stack.clear();
            }
            Op::LoadArray(a) => {
                let slot = array_slot(ctx, m, a, stack, here);
                stack.push(ctx.vars.get(slot).copied().unwrap_or(0.0));
            }
            Op::StoreArray(a) => {
                let v = pop(stack);
                let slot = array_slot(ctx, m, a, stack, here);
                if let Some(s) = ctx.vars.get_mut(slot) {
                    *s = v;
                }
                stack.clear();
            }
            Op::Addr(s) => stack.push(s as f64),
            Op::Neg => {
                let a = pop(stack);
                // cpfg multiplies by -1: a NaN keeps its sign, unlike `-a`.
                #[allow(clippy::neg_multiply)]
                stack.push(a * -1.0);
            }
            Op::Not => {
                let a = pop(stack);
                stack.push(if a == 0.0 { 1.0 } else { 0.0 });
            }
            Op::Add => binary(stack, |a, b| a + b),
            Op::Sub => binary(stack, |a, b| a - b),
            Op::Mul => binary(stack, |a, b| a * b),
            Op::Div => {
                let b = pop(stack);
                let a = pop(stack);
                if b == 0.0 {
                    m.warn(here, || {
                        "division by zero: cpfg divides by 1 instead".into()
                    });
                    stack.push(a);
                } else {
                    stack.push(a / b);
                }
            }
            Op::Rem => {
                let b = c_int(pop(stack));
                let a = c_int(pop(stack));
                match a.checked_rem(b) {
                    Some(r) => stack.push(r as f64),
                    None => {
                        return Err(RunError {
                            op: here,
                            message: format!(
                                "`%` by {b}: the remainder of integer division by zero is undefined (cpfg crashes)"
                            ),
                        });
                    }
                }
            }
            Op::Pow => binary(stack, f64::powf),
            Op::Eq => binary(stack, |a, b| f64::from(u8::from(a == b))),
            Op::Ne => binary(stack, |a, b| f64::from(u8::from(a != b))),
            Op::Lt => binary(stack, |a, b| f64::from(u8::from(a < b))),
            Op::Le => binary(stack, |a, b| f64::from(u8::from(a <= b))),
            Op::Gt => binary(stack, |a, b| f64::from(u8::from(a > b))),
            Op::Ge => binary(stack, |a, b| f64::from(u8::from(a >= b))),
            Op::Or => binary(stack, |a, b| f64::from(u8::from(a != 0.0 || b != 0.0))),
            Op::And => binary(stack, |a, b| f64::from(u8::from(a != 0.0 && b != 0.0))),
            Op::Ternary => {
                let e = pop(stack);
                let t = pop(stack);
                let c = pop(stack);
                stack.push(if c != 0.0 { t } else { e });
            }
            Op::OrCheck(target) => {
                if c_char(top(stack)) != 0 {
                    pc = target as usize;
                }
            }
            Op::AndCheck(target) => {
                if top(stack) == 0.0 {
                    pc = target as usize;
                }
            }
            Op::TernaryCond(target) => {
                if top(stack) == 0.0 {
                    stack.push(0.0);
                    pc = target as usize;
                }
            }
            Op::TernaryThen { apply, skip } => {
                if top(stack) == 0.0 {
                    stack.push(0.0);
                    pc = apply as usize;
                } else if stack.len() >= 2 && stack[stack.len() - 2] != 0.0 {
                    pc = skip as usize;
                }
            }
            Op::Call1(f) => {
                let x = pop(stack);
                let v = builtins::call1(f, x, ctx, m, here)?;
                stack.push(v);
            }
            Op::Call2(f) => {
                let b = pop(stack);
                let a = pop(stack);
                let v = builtins::call2(f, a, b, ctx, m, here);
                stack.push(v);
            }
            Op::Printf { format, argc } => {
                let args = take_args(stack, argc as usize);
                let text = io::printf(&ctx.code.strings[format as usize], &args, m, here);
                m.io.print(&text);
                stack.push(0.0);
            }
            Op::Fprintf { format, argc } => {
                let args = take_args(stack, argc as usize);
                let file = pop(stack);
                let text = io::printf(&ctx.code.strings[format as usize], &args, m, here);
                m.io.fprint(file, &text, here, &mut m.warnings);
                stack.push(0.0);
            }
            Op::Fscanf { format, targets } => {
                io::fscanf(ctx, m, stack, format, targets, here);
            }
            Op::Fopen { name, mode } => {
                let (n, md) = (
                    &ctx.code.strings[name as usize],
                    &ctx.code.strings[mode as usize],
                );
                let v = m.io.open(n, md, here, &mut m.warnings);
                stack.push(v);
            }
            Op::Jump(t) => {
                if (t as usize) < pc {
                    back_jumps += 1;
                    if back_jumps > m.loop_limit {
                        return Err(loop_error(here, m.loop_limit));
                    }
                }
                pc = t as usize;
            }
            Op::JumpIfZero(t) => {
                let c = pop(stack);
                stack.clear();
                if c == 0.0 {
                    pc = t as usize;
                }
            }
            Op::JumpIfNonZero(t) => {
                let c = pop(stack);
                stack.clear();
                if c != 0.0 {
                    back_jumps += 1;
                    if back_jumps > m.loop_limit {
                        return Err(loop_error(here, m.loop_limit));
                    }
                    pc = t as usize;
                }
            }
            Op::Discard => stack.clear(),
        }
        if stack.len() > 4096 {
            return Err(RunError {
                op: here,
                message: "expression too deeply nested".into(),
            });
        }
    }
    Ok(())
}

fn loop_error(op: u32, limit: u64) -> RunError {
    RunError {
        op,
        message: format!("a loop ran more than {limit} times: stopped (an endless loop?)"),
    }
}

fn take_args(stack: &mut Vec<f64>, n: usize) -> Vec<f64> {
    let k = n.min(stack.len());
    stack.split_off(stack.len() - k)
}

/// The variable slot of an array element whose subscripts are on the stack: each subscript
/// is clamped into range, and the row-major offset is computed in floating point and
/// truncated only at the end, as cpfg does.
fn array_slot(ctx: &Ctx, m: &mut Machine, a: u16, stack: &mut Vec<f64>, here: u32) -> usize {
    let Some(info) = ctx.arrays.get(a as usize) else {
        return usize::MAX;
    };
    let n = info.dims.len();
    let subs = take_args(stack, n);
    let mut off = 0.0f64;
    for (k, (&s, &size)) in subs.iter().zip(&info.dims).enumerate() {
        let max = (size as f64 - 1.0).max(0.0);
        let s = if s > max || s.is_nan() {
            m.warn(here, || {
                format!(
                    "index {s} of `{}` is past its size {size}: the last element is used",
                    info.name
                )
            });
            max
        } else if s < 0.0 {
            m.warn(here, || {
                format!(
                    "index {s} of `{}` is negative: the first element is used",
                    info.name
                )
            });
            0.0
        } else {
            s
        };
        off = if k == 0 { s } else { off * size as f64 + s };
    }
    let total: u32 = info.dims.iter().product();
    let off = (c_int(off).max(0) as u32).min(total.saturating_sub(1));
    (info.base + off) as usize
}
