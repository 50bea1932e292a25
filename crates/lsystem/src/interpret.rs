//! The turtle dispatcher (thesis §2.4): the interface through which an interpretation of
//! the string (a turtle building geometry, a renderer, an exporter) receives it. The
//! derivation engine walks the string, applies the homomorphism, groups the modules a
//! turtle reads together (`@Gc(3)` is `@`, `G`, `c(3)`) and hands each command over.
//! Query modules (`?P(x, y, z)` …) are answered by the interpreter and written back into
//! the string, as cpfg does before every derivation step.

use crate::string::Module;

pub trait Interpreter {
    /// An interpretation pass starts.
    fn begin(&mut self) {}

    /// One turtle command: a module and the modules the turtle reads with it. `origin` is
    /// the index (in modules) of the string module it comes from — itself, or the module
    /// whose homomorphism produced it.
    fn command(&mut self, modules: &[Module<'_>], origin: u32);

    /// The turtle's answer to `?P`, `?H`, `?L`, `?U` (position, heading, left, up; three
    /// values) or `?Q` (orientation quaternion, four): `None` leaves the module as it is.
    fn query(&mut self, _letter: u8) -> Option<[f64; 4]> {
        None
    }

    /// The pass ends.
    fn end(&mut self) {}
}

/// An interpreter that ignores everything (derivation only). Interpretation passes still
/// run with it, because the homomorphism they apply can have side effects (random numbers,
/// variables, `printf`), as in cpfg.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullInterpreter;

impl Interpreter for NullInterpreter {
    fn command(&mut self, _modules: &[Module<'_>], _origin: u32) {}
}

/// How many modules after `first` the turtle reads as part of the same command: one after
/// `@` (two when it is one of `P T G m M D b H` without parameters: `@Gc`, `@Di`, `@Ts`,
/// the thesis's material modules `@Mt`, `@Ms` and hair modules `@Hf`, `@Hd`, …, App. B),
/// one
/// after `~` and after a query `?` (cpfg-derivation notes §6.3).
pub fn consumed_after(first: Module<'_>, next: Option<Module<'_>>) -> usize {
    match first.symbol {
        b'@' => match next {
            Some(n) if n.param_count() == 0 && b"PTGmMDbH".contains(&n.symbol) => 2,
            Some(_) => 1,
            None => 0,
        },
        b'~' => usize::from(next.is_some()),
        b'?' if first.param_count() == 0 => usize::from(next.is_some()),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::string::ModuleString;

    #[test]
    fn two_letter_at_modules_take_the_module_after_them() {
        let s = ModuleString::parse_text("@Hf(1) @Gc(3) @Mt @O(1) F").unwrap();
        let m: Vec<Module> = s.iter().collect();
        let after = |i: usize| consumed_after(m[i], m.get(i + 1).copied());
        // The hair module `@Hf(1)` is one command: the `f(1)` does not move the turtle.
        assert_eq!((m[1].symbol, m[2].symbol, after(0)), (b'H', b'f', 2));
        assert_eq!(after(3), 2);
        assert_eq!(after(6), 2);
        assert_eq!(after(9), 1);
    }
}
