//! Matching a production at a position of the string (cpfg-derivation notes §3.2, §4): the
//! strict predecessor module by module (symbol and parameter count), then the right and
//! the left context, skipping ignored symbols and whole branches as cpfg does. Matched
//! parameters are written into the production's variable slots.

use crate::program::{ContextItem, Pattern, SymbolSet};
use crate::string::{module_at, module_len, prev_module_start};

/// How contexts are searched in the string being rewritten.
#[derive(Clone, Copy)]
pub struct ContextRules<'a> {
    pub ignored: &'a SymbolSet,
    pub ring: bool,
}

#[inline]
fn bind(p: &Pattern, raw: &[u8], vars: &mut [f64]) {
    for (k, &slot) in p.slots.iter().enumerate() {
        let b = &raw[4 * k..4 * k + 4];
        vars[slot as usize] =
            crate::string::from_param(f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    }
}

/// Does module `at` match pattern `p` (symbol and parameter count)? Binds on success.
#[inline]
fn matches(p: &Pattern, s: &[u8], at: usize, vars: &mut [f64]) -> bool {
    let m = module_at(s, at);
    if m.symbol != p.symbol || m.param_count() != p.slots.len() {
        return false;
    }
    bind(p, m.raw_params(), vars);
    true
}

/// The strict predecessor at `pos`: the end of the matched modules.
#[inline]
pub fn strict(pred: &[Pattern], s: &[u8], pos: usize, vars: &mut [f64]) -> Option<usize> {
    let mut at = pos;
    for p in pred {
        if at >= s.len() || !matches(p, s, at, vars) {
            return None;
        }
        at += module_len(s, at);
    }
    Some(at)
}

/// A `%` with parameters starts a cut-substring segment: contexts stop there.
#[inline]
fn segment_marker(s: &[u8], at: usize) -> bool {
    let m = module_at(s, at);
    m.symbol == b'%' && m.param_count() > 0
}

/// The right context, starting at `pos` (just after the predecessor).
pub fn right(
    items: &[ContextItem],
    s: &[u8],
    pos: usize,
    rules: ContextRules,
    vars: &mut [f64],
) -> bool {
    let mut at = pos;
    let mut wrapped = 0;
    for item in items {
        let p = match item {
            ContextItem::SkipBranch => {
                at = end_of_branch(s, at);
                continue;
            }
            ContextItem::Module(p) => p,
        };
        loop {
            if at >= s.len() || segment_marker(s, at) {
                // A ring wraps to the start; guard against a pattern that never completes.
                if rules.ring && wrapped < 2 && !s.is_empty() {
                    wrapped += 1;
                    at = 0;
                    continue;
                }
                return false;
            }
            let sym = module_at(s, at).symbol;
            if rules.ignored.contains(sym) {
                at += module_len(s, at);
                continue;
            }
            if p.symbol != b'[' && sym == b'[' {
                at = skip_branch_forward(s, at);
                continue;
            }
            if !matches(p, s, at, vars) {
                return false;
            }
            at += module_len(s, at);
            break;
        }
    }
    true
}

/// The left context, looking left from `pos` (the start of the predecessor); the pattern is
/// nearest module first. Brackets are structural here whatever is ignored.
pub fn left(
    items: &[ContextItem],
    s: &[u8],
    pos: usize,
    rules: ContextRules,
    vars: &mut [f64],
) -> bool {
    let mut at = pos;
    let mut wrapped = 0;
    for item in items {
        let ContextItem::Module(p) = item else {
            continue;
        };
        loop {
            if at == 0 {
                if rules.ring && wrapped < 2 && !s.is_empty() {
                    wrapped += 1;
                    at = s.len();
                    continue;
                }
                return false;
            }
            let j = prev_module_start(s, at);
            if segment_marker(s, j) {
                return false;
            }
            let sym = module_at(s, j).symbol;
            if sym == b']' {
                at = skip_branch_backward(s, j);
                continue;
            }
            if sym == b'[' || rules.ignored.contains(sym) {
                at = j;
                continue;
            }
            if !matches(p, s, j, vars) {
                return false;
            }
            at = j;
            break;
        }
    }
    true
}

/// From a `[` at `at`: the position just after its matching `]` (or the end).
pub fn skip_branch_forward(s: &[u8], mut at: usize) -> usize {
    let mut depth = 0usize;
    while at < s.len() {
        match s[at] & 0x7F {
            b'[' => depth += 1,
            b']' => {
                depth -= 1;
                if depth == 0 {
                    return at + 1;
                }
            }
            _ => {}
        }
        at += module_len(s, at);
    }
    at
}

/// From a `]` at `at`: the position of its matching `[` (or 0).
fn skip_branch_backward(s: &[u8], at: usize) -> usize {
    let mut depth = 1usize;
    let mut i = at;
    while i > 0 {
        i = prev_module_start(s, i);
        match s[i] & 0x7F {
            b']' => depth += 1,
            b'[' => {
                depth -= 1;
                if depth == 0 {
                    return i;
                }
            }
            _ => {}
        }
    }
    0
}

/// The position of the `]` that closes the branch containing `at` (or the end).
pub fn end_of_branch(s: &[u8], mut at: usize) -> usize {
    let mut depth = 0usize;
    while at < s.len() {
        match s[at] & 0x7F {
            b'[' => depth += 1,
            b']' => {
                if depth == 0 {
                    return at;
                }
                depth -= 1;
            }
            _ => {}
        }
        at += module_len(s, at);
    }
    at
}

/// Where a cut `%` at `at` stops: at the `]` closing its branch, the `$` closing its
/// sub-L-system, a `%(…)` segment marker, or the end.
pub fn cut_end(s: &[u8], at: usize) -> usize {
    let mut i = at + module_len(s, at);
    let (mut depth, mut sub) = (0usize, 0usize);
    while i < s.len() {
        let m = module_at(s, i);
        match m.symbol {
            b'[' => depth += 1,
            b']' if depth == 0 => return i,
            b']' => depth -= 1,
            b'?' if m.param_count() > 0 => sub += 1,
            b'$' if sub == 0 => return i,
            b'$' => sub -= 1,
            b'%' if m.param_count() > 0 => return i,
            _ => {}
        }
        i += module_len(s, i);
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::string::ModuleString;

    fn pat(c: u8, n: usize) -> Pattern {
        Pattern {
            symbol: c,
            slots: (0..n as u32).collect(),
        }
    }

    fn offset_of(s: &ModuleString, k: usize) -> usize {
        s.iter_offsets().nth(k).unwrap().0
    }

    #[test]
    fn right_context_skips_branches_and_ignored() {
        let s = ModuleString::parse_text("A[B]+C(7)").unwrap();
        let mut ignored = SymbolSet::default();
        ignored.0[b'+' as usize] = true;
        let rules = ContextRules {
            ignored: &ignored,
            ring: false,
        };
        let mut vars = vec![0.0; 4];
        let items = vec![ContextItem::Module(pat(b'C', 1))];
        assert!(right(&items, s.bytes(), offset_of(&s, 1), rules, &mut vars));
        assert_eq!(vars[0], 7.0);
        // A branch in the pattern must match a branch in the string.
        let items = vec![
            ContextItem::Module(pat(b'[', 0)),
            ContextItem::Module(pat(b'B', 0)),
        ];
        assert!(right(&items, s.bytes(), offset_of(&s, 1), rules, &mut vars));
        // `]` ends the search: the right context stays in its branch.
        let items = vec![ContextItem::Module(pat(b'C', 1))];
        assert!(!right(
            &items,
            s.bytes(),
            offset_of(&s, 3),
            rules,
            &mut vars
        ));
    }

    #[test]
    fn equals_skips_to_the_end_of_the_branch() {
        let s = ModuleString::parse_text("I[I(1)F[x]G]I(2)").unwrap();
        let none = SymbolSet::default();
        let rules = ContextRules {
            ignored: &none,
            ring: false,
        };
        let mut vars = vec![0.0; 4];
        let items = vec![
            ContextItem::Module(pat(b'[', 0)),
            ContextItem::Module(pat(b'I', 1)),
            ContextItem::SkipBranch,
            ContextItem::Module(pat(b']', 0)),
            ContextItem::Module(pat(b'I', 1)),
        ];
        assert!(right(&items, s.bytes(), offset_of(&s, 1), rules, &mut vars));
        assert_eq!(vars[0], 2.0);
    }

    #[test]
    fn left_context_leaves_branches_and_skips_side_branches() {
        let s = ModuleString::parse_text("A(3)[B][C]D").unwrap();
        let none = SymbolSet::default();
        let rules = ContextRules {
            ignored: &none,
            ring: false,
        };
        let mut vars = vec![0.0; 4];
        let items = vec![ContextItem::Module(pat(b'A', 1))];
        // D sees A past the two branches; B sees A by leaving its branch.
        assert!(left(&items, s.bytes(), offset_of(&s, 7), rules, &mut vars));
        assert!(left(&items, s.bytes(), offset_of(&s, 2), rules, &mut vars));
        assert_eq!(vars[0], 3.0);
        assert!(!left(&items, s.bytes(), offset_of(&s, 0), rules, &mut vars));
        let ring = ContextRules {
            ignored: &none,
            ring: true,
        };
        let items = vec![ContextItem::Module(pat(b'D', 0))];
        assert!(left(&items, s.bytes(), offset_of(&s, 0), ring, &mut vars));
    }

    #[test]
    fn cut_stops_at_the_closing_bracket() {
        let s = ModuleString::parse_text("A[B%C[D]E]F").unwrap();
        let at = offset_of(&s, 3);
        let end = cut_end(s.bytes(), at);
        assert_eq!(end, offset_of(&s, 9));
    }
}
