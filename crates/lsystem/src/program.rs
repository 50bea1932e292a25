//! A compiled L-system file: what the derivation engine runs. Productions are indexed by the
//! first symbol of their strict predecessor; every expression is bytecode in one arena.

use crate::vm::{ArrayInfo, Code, CodeRange};

/// A compiled file: its L-systems (the first is the main one) and their code.
#[derive(Debug, Clone, Default)]
pub struct Program {
    pub systems: Vec<System>,
    pub code: Code,
    /// Bytes of constant successor modules, referenced by [`SuccItem::Bytes`].
    pub bytes: Vec<u8>,
    /// The file has a query module (`?` without parameters) or a `%` with parameters, so
    /// cpfg interprets the string before every step.
    pub has_queries: bool,
}

impl Program {
    pub fn main(&self) -> &System {
        &self.systems[0]
    }

    /// The L-system whose label reads as the integer `id` (sub-L-system calls `?(id, s)`).
    pub fn system_by_id(&self, id: i64) -> Option<usize> {
        self.systems.iter().position(|s| s.id == id)
    }

    /// Whether interpreting the string can change anything but a turtle: query modules get
    /// written, or a homomorphism runs code (conditions, blocks, computed parameters, which
    /// may draw random numbers, print or set variables). When not, an interpretation pass
    /// without geometry can be skipped.
    pub fn interpretation_has_effects(&self) -> bool {
        self.has_queries
            || self.systems.iter().any(|s| {
                s.homomorphism.as_ref().is_some_and(|h| {
                    h.rules.productions.iter().any(|p| {
                        p.pre.is_some()
                            || p.condition.is_some()
                            || p.post.is_some()
                            || !p.successor.constant()
                    })
                })
            })
    }

    /// The text of string literal `i` (string parameters are stored as their index).
    pub fn string(&self, i: usize) -> Option<&str> {
        self.code.strings.get(i).map(String::as_str)
    }
}

/// One `Lsystem: … endlsystem`.
#[derive(Debug, Clone, Default)]
pub struct System {
    pub label: String,
    /// The label as a number (C `atof`, truncated).
    pub id: i64,
    pub ring: bool,
    /// Has a `seed:` line: productions are chosen at random by their probabilities.
    pub stochastic: bool,
    pub seed: i64,
    pub derivation_length: i32,
    /// Symbols skipped in context matching (`ignore:` or the complement of `consider:`).
    pub ignored: SymbolSet,
    /// Initial values of the L-system's variables (its own and its productions').
    pub initial_vars: Vec<f64>,
    pub arrays: Vec<ArrayInfo>,
    /// Array initialisers, run at the start of a derivation (`define:`).
    pub define: Vec<(u16, Vec<CodeRange>)>,
    pub start: Option<CodeRange>,
    pub start_each: Option<CodeRange>,
    pub end_each: Option<CodeRange>,
    pub end: Option<CodeRange>,
    pub axiom: Successor,
    pub rules: Rules,
    pub decomposition: Option<Section>,
    pub homomorphism: Option<Section>,
}

/// A set of module symbols.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymbolSet(pub [bool; 128]);

impl Default for SymbolSet {
    fn default() -> Self {
        SymbolSet([false; 128])
    }
}

impl SymbolSet {
    #[inline]
    pub fn contains(&self, symbol: u8) -> bool {
        self.0[symbol as usize & 0x7F]
    }
}

/// A `decomposition` or `homomorphism` section.
#[derive(Debug, Clone, Default)]
pub struct Section {
    pub rules: Rules,
    /// `maximum depth:` (1 when absent: one level).
    pub max_depth: i32,
    pub warnings: bool,
    /// The homomorphism's own random seed.
    pub seed: Option<i64>,
}

/// Productions in file order, with lists by the first symbol of the strict predecessor.
#[derive(Debug, Clone)]
pub struct Rules {
    pub productions: Vec<Production>,
    pub by_symbol: Vec<Vec<u32>>,
}

impl Default for Rules {
    fn default() -> Self {
        Rules {
            productions: Vec::new(),
            by_symbol: vec![Vec::new(); 128],
        }
    }
}

impl Rules {
    pub fn push(&mut self, p: Production) {
        let first = p.strict[0].symbol as usize & 0x7F;
        self.by_symbol[first].push(self.productions.len() as u32);
        self.productions.push(p);
    }

    pub fn for_symbol(&self, symbol: u8) -> &[u32] {
        &self.by_symbol[symbol as usize & 0x7F]
    }
}

/// A module of a predecessor or context: a symbol and the variable slots its parameters
/// bind to (so also the parameter count it matches).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pattern {
    pub symbol: u8,
    pub slots: Vec<u32>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ContextItem {
    Module(Pattern),
    /// `=` in a right context: skip to the end of the current branch.
    SkipBranch,
}

#[derive(Debug, Clone)]
pub struct Production {
    /// Offset of the production in the preprocessed text.
    pub at: u32,
    pub strict: Vec<Pattern>,
    /// Nearest module first.
    pub left: Vec<ContextItem>,
    pub right: Vec<ContextItem>,
    pub pre: Option<CodeRange>,
    pub condition: Option<CodeRange>,
    pub post: Option<CodeRange>,
    pub probability: Option<CodeRange>,
    pub successor: Successor,
}

impl Production {
    /// No context, no parameters, no code, a constant successor: a pure rewriting rule that
    /// the engine applies by copying bytes.
    pub fn is_plain(&self) -> bool {
        self.left.is_empty()
            && self.right.is_empty()
            && self.strict.len() == 1
            && self.strict[0].slots.is_empty()
            && self.pre.is_none()
            && self.condition.is_none()
            && self.post.is_none()
            && self.successor.constant()
    }
}

/// A successor (or the axiom): constant byte runs and modules with computed parameters.
#[derive(Debug, Clone, Default)]
pub struct Successor {
    pub items: Vec<SuccItem>,
    /// Number of modules it produces.
    pub modules: u32,
}

impl Successor {
    pub fn constant(&self) -> bool {
        self.items
            .iter()
            .all(|i| matches!(i, SuccItem::Bytes { .. }))
    }
}

#[derive(Debug, Clone)]
pub enum SuccItem {
    /// `program.bytes[start..end]`, already encoded.
    Bytes {
        start: u32,
        end: u32,
    },
    Module {
        symbol: u8,
        params: Vec<Param>,
    },
}

/// How one parameter of a successor module is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Param {
    /// A variable, copied (the common `A(x) --> B(x)`).
    Var(u32),
    Code(CodeRange),
}
