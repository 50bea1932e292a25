//! Name binding, textual as in cpfg (cpfg-grammar notes §5.1): a name first seen in the
//! header or the axiom belongs to the L-system; a name first seen in a production is that
//! production's own and keeps its value between applications; `Q` and `Z` are global.
//! A name read before anything gives it a value starts at 0, with a warning.

use crate::syntax::SyntaxIssue;
use crate::vm::ArrayInfo;
use std::collections::HashMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    Scalar(u32),
    Array(u16),
    Global(u8),
}

#[derive(Debug, Default)]
pub struct Scope {
    system: HashMap<String, Binding>,
    production: Option<HashMap<String, Binding>>,
    /// `Q` and `Z` exist (the main L-system has a `derivation length:`).
    pub globals: bool,
    /// Initial values of all slots.
    pub vars: Vec<f64>,
    pub arrays: Vec<ArrayInfo>,
}

impl Scope {
    pub fn new_slot(&mut self, value: f64) -> u32 {
        self.vars.push(value);
        (self.vars.len() - 1) as u32
    }

    /// Opens the table of a new production (closing the previous one).
    pub fn enter_production(&mut self) {
        self.production = Some(HashMap::new());
    }

    pub fn leave_production(&mut self) {
        self.production = None;
    }

    /// Declares a formal parameter of the current production. A repeated name gets its own
    /// slot, but lookups keep finding the first (as in cpfg).
    pub fn declare_formal(&mut self, name: &str) -> u32 {
        let slot = self.new_slot(0.0);
        if let Some(p) = &mut self.production {
            p.entry(name.to_string()).or_insert(Binding::Scalar(slot));
        }
        slot
    }

    /// Declares an array of the L-system; errors if the name is taken.
    pub fn declare_array(&mut self, name: &str, dims: Vec<u32>) -> Result<u16, String> {
        if self.system.contains_key(name) {
            return Err(format!(
                "`{name}` is already defined; an array needs a new name"
            ));
        }
        let total: u64 = dims.iter().map(|&d| d as u64).product();
        if total == 0 || total > 1 << 24 {
            return Err(format!(
                "array `{name}` must have between 1 and {} elements, not {total}",
                1 << 24
            ));
        }
        let base = self.vars.len() as u32;
        self.vars.extend(std::iter::repeat_n(0.0, total as usize));
        self.arrays.push(ArrayInfo {
            name: name.to_string(),
            base,
            dims,
        });
        let id = (self.arrays.len() - 1) as u16;
        self.system.insert(name.to_string(), Binding::Array(id));
        Ok(id)
    }

    /// Finds `name`, creating it (value 0) in the innermost table when it is new. Reading
    /// a name nothing defined warns.
    pub fn lookup(
        &mut self,
        name: &str,
        read: bool,
        at: usize,
        issues: &mut Vec<SyntaxIssue>,
    ) -> Binding {
        if let Some(b) = self.production.as_ref().and_then(|p| p.get(name)) {
            return *b;
        }
        if let Some(b) = self.system.get(name) {
            return *b;
        }
        if self.globals {
            match name {
                "Q" => return Binding::Global(0),
                "Z" => return Binding::Global(1),
                _ => {}
            }
        }
        if read {
            issues.push(SyntaxIssue {
                at,
                len: name.len(),
                message: format!("`{name}` is not defined before this use: it starts at 0 (a missing #define or a typo?)"),
                help: None,
                warning: true,
            });
        }
        let b = Binding::Scalar(self.new_slot(0.0));
        match &mut self.production {
            Some(p) => p.insert(name.to_string(), b),
            None => self.system.insert(name.to_string(), b),
        };
        b
    }
}
