//! The bytecode that expressions and statements compile to: a stack machine over `f64`.
//!
//! The short-circuit operators follow cpfg's evaluator exactly (cpfg-builtins notes §1.5–1.6):
//! cpfg only short-circuits after a *compound* operand (an operator, call or array
//! reference), `||` tests the operand as a C `char`, a skipped operator leaves its left
//! operand as the result, and `?:` can leave a value too many on the stack. The check ops
//! below reproduce those control paths, so models derive what cpfg derives even where its
//! evaluator is odd.

/// Built-in functions of one argument (they transform the top of the stack).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Exp,
    Log,
    Sqrt,
    Fabs,
    Floor,
    Ceil,
    Trunc,
    Sign,
    Ran,
    Srand,
    Stop,
    Display,
    Play,
    CurveLength,
    GetDerivationLength,
    SetDerivationLength,
    ViewVolume(u8),
    /// ambR … coef of the material table (thesis App. B).
    Material(u8),
    Fclose,
    Fflush,
}

/// Built-in functions of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func2 {
    Nran,
    Bran,
    Biran,
    Func,
    Curve(u8),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Num(f64),
    /// A variable of the current L-system (or one of its productions).
    Load(u32),
    Store(u32),
    /// `Q` (0) and `Z` (1), shared by all L-systems.
    LoadGlobal(u8),
    StoreGlobal(u8),
    /// Pops one subscript per dimension of array `.0`.
    LoadArray(u16),
    /// Pops the value, then the subscripts.
    StoreArray(u16),
    /// `&x` outside `fscanf`: cpfg gives a small integer; sprig the variable slot.
    Addr(u32),
    Neg,
    Not,
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Or,
    And,
    /// Pops else, then, condition.
    Ternary,
    /// After a compound left operand of `||`: when `(char)top != 0`, jump (the `||` is
    /// skipped and the operand is the result).
    OrCheck(u32),
    /// After a compound left operand of `&&`: when `top == 0`, jump.
    AndCheck(u32),
    /// After a compound condition of `?:`: when `top == 0`, push 0 for the skipped
    /// then-branch and jump to the else-branch.
    TernaryCond(u32),
    /// After a compound then-branch: when `top == 0`, push 0 and jump to `apply` (the
    /// else-branch is not evaluated); else when the condition below is non-zero, jump to
    /// `skip` (the `?:` is not applied and both values stay).
    TernaryThen {
        apply: u32,
        skip: u32,
    },
    Call1(Func1),
    Call2(Func2),
    /// `printf(fmt, …)`: pops `argc` values, pushes 0.
    Printf {
        format: u32,
        argc: u8,
    },
    /// `fprintf(file, fmt, …)`: pops `argc` values and the file, pushes 0.
    Fprintf {
        format: u32,
        argc: u8,
    },
    /// `fscanf(file, fmt, &targets…)`: pops the subscripts of the targets and the file.
    Fscanf {
        format: u32,
        targets: u32,
    },
    /// `fopen(name, mode)` with two string literals.
    Fopen {
        name: u32,
        mode: u32,
    },
    Jump(u32),
    /// Pops the condition (statement level: the stack is emptied).
    JumpIfZero(u32),
    JumpIfNonZero(u32),
    /// Ends an expression statement: the stack is emptied.
    Discard,
}

/// Where an `fscanf` writes one value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScanTarget {
    Var(u32),
    Global(u8),
    /// An array element; its subscripts are on the stack.
    Array(u16),
}

/// A range of ops in a [`Code`] arena.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CodeRange {
    pub start: u32,
    pub end: u32,
}

impl CodeRange {
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }
}
