//! The syntax tree of an L-system file, as written (names not yet resolved).
//! Positions are byte offsets in the preprocessed text.

/// One `Lsystem: … endlsystem` section.
#[derive(Debug, Clone, Default)]
pub struct LSystemAst {
    pub label: String,
    pub at: usize,
    pub ring: bool,
    pub seed: Option<Expr>,
    pub derivation_length: Option<Expr>,
    /// Symbols of `ignore:` (`consider == false`) or `consider:`; the last line wins.
    pub ignore: Option<(bool, Vec<u8>)>,
    pub arrays: Vec<ArrayDecl>,
    pub externals: Vec<(String, usize)>,
    /// `Start:`, `StartEach:`, `EndEach:`, `End:`, in the order written.
    pub blocks: Vec<(BlockKind, Vec<Stmt>)>,
    pub axiom: Vec<ActualModule>,
    pub axiom_at: usize,
    pub productions: Vec<ProductionAst>,
    pub decomposition: Option<Section>,
    pub homomorphism: Option<Section>,
    /// Header items in textual order, so that names are bound in the order cpfg binds them.
    pub order: Vec<HeaderItem>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeaderItem {
    Seed,
    DerivationLength,
    Array(usize),
    External(usize),
    Block(usize),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockKind {
    Start,
    StartEach,
    EndEach,
    End,
}

/// A `decomposition` or `homomorphism` section.
#[derive(Debug, Clone, Default)]
pub struct Section {
    pub at: usize,
    pub warnings: bool,
    pub maximum_depth: Option<Expr>,
    pub seed: Option<Expr>,
    pub productions: Vec<ProductionAst>,
}

#[derive(Debug, Clone)]
pub struct ArrayDecl {
    pub name: String,
    pub at: usize,
    pub dims: Vec<Expr>,
    pub init: Vec<Expr>,
}

/// A module with formal parameters (predecessor, contexts).
#[derive(Debug, Clone)]
pub struct FormalModule {
    pub symbol: u8,
    pub at: usize,
    pub params: Vec<(String, usize)>,
}

/// A module with actual parameters (axiom, successor).
#[derive(Debug, Clone)]
pub struct ActualModule {
    pub symbol: u8,
    pub at: usize,
    pub params: Vec<Expr>,
}

#[derive(Debug, Clone)]
pub struct ProductionAst {
    pub at: usize,
    pub left: Vec<FormalModule>,
    pub strict: Vec<FormalModule>,
    pub right: Vec<FormalModule>,
    pub pre: Vec<Stmt>,
    /// `None` for no condition or `*`.
    pub condition: Option<Expr>,
    pub post: Vec<Stmt>,
    pub successor: Vec<ActualModule>,
    pub probability: Option<Expr>,
    /// Written with `-o>` (a deprecated Rayshade object production).
    pub object: bool,
}

#[derive(Debug, Clone)]
pub enum Stmt {
    Assign {
        target: LValue,
        value: Expr,
    },
    Expr(Expr),
    If {
        cond: Expr,
        then: Vec<Stmt>,
        otherwise: Vec<Stmt>,
    },
    While {
        cond: Expr,
        body: Vec<Stmt>,
    },
    DoWhile {
        body: Vec<Stmt>,
        cond: Expr,
    },
}

#[derive(Debug, Clone)]
pub struct LValue {
    pub name: String,
    pub at: usize,
    pub index: Vec<Expr>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Debug, Clone)]
pub struct Expr {
    pub at: usize,
    pub len: usize,
    pub kind: ExprKind,
}

#[derive(Debug, Clone)]
pub enum ExprKind {
    Number(f64),
    /// A string literal: its index in the file's string table.
    Str(u32),
    Var(String),
    Index(String, Vec<Expr>),
    /// `&name` or `&name[i]` (fscanf targets).
    Addr(String, Vec<Expr>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Ternary(Box<Expr>, Box<Expr>, Box<Expr>),
    Call(String, Vec<Expr>),
}

impl Expr {
    /// Operators, calls and array references; cpfg short-circuits only after such a
    /// (non-leaf) operand.
    pub fn is_compound(&self) -> bool {
        !matches!(
            self.kind,
            ExprKind::Number(_) | ExprKind::Str(_) | ExprKind::Var(_)
        )
    }
}
