//! The homomorphism (cpfg-derivation notes §6.2–6.3, §8): applied only for interpretation,
//! never to the derived string. An interpretation pass walks the string, expands each
//! module through the homomorphism (recursively, up to `maximum depth`) and hands turtle
//! commands to the [`crate::interpret::Interpreter`]; query modules get the turtle's state
//! written back into the string. [`Derivation::homomorphism_string`] writes the expanded
//! string instead (`cpfg -homo -str`).

use super::Derivation;
use super::matching;
use super::scan::{Frames, Site};
use crate::diag::Error;
use crate::interpret::{Interpreter, NullInterpreter, consumed_after};
use crate::program::Section;
use crate::rng::Rand48;
use crate::string::{Module, ModuleString, module_at, module_len};

/// Where expanded modules go.
enum Sink<'s> {
    /// To an interpreter, grouped into turtle commands.
    Turtle(&'s mut dyn Interpreter),
    /// Into a string, module by module.
    Bytes(&'s mut Vec<u8>, &'s mut usize),
}

impl<'a> Derivation<'a> {
    /// Interprets the current string once: homomorphism side effects happen and query
    /// modules are filled, as in cpfg's interpretation passes.
    pub fn interpretation_pass(&mut self) -> Result<(), Error> {
        // The derivation's own interpreter steps out of `self` for the pass; a zero-sized
        // stand-in takes its place (no allocation).
        let mut own = std::mem::replace(&mut self.interp, Box::new(NullInterpreter));
        let r = self.interpret(&mut *own);
        self.interp = own;
        r
    }

    /// Interprets the current string once with `interp` (a scene builder, say) instead of
    /// the derivation's own interpreter: the homomorphism applies, its side effects happen
    /// and query modules are filled, as in any interpretation pass.
    pub fn interpret(&mut self, interp: &mut dyn Interpreter) -> Result<(), Error> {
        self.reset_homomorphism_seeds();
        interp.begin();
        let mut cur = std::mem::take(&mut self.cur);
        let r = self.walk_string(&mut cur, &mut Sink::Turtle(&mut *interp));
        self.cur = cur;
        interp.end();
        r
    }

    /// The current string with the homomorphism applied (what the turtle interprets).
    pub fn homomorphism_string(&mut self) -> Result<ModuleString, Error> {
        let mut out = Vec::with_capacity(self.cur.len());
        let mut n = 0usize;
        let mut cur = std::mem::take(&mut self.cur);
        let r = self.walk_string(&mut cur, &mut Sink::Bytes(&mut out, &mut n));
        self.cur = cur;
        r?;
        Ok(ModuleString::from_parts(out, n))
    }

    fn reset_homomorphism_seeds(&mut self) {
        for (i, s) in self.prog.systems.iter().enumerate() {
            self.homo_rng[i] = s
                .homomorphism
                .as_ref()
                .and_then(|h| h.seed)
                .map(Rand48::for_functions_seeded);
        }
    }

    /// Depth 0: the string itself.
    fn walk_string(&mut self, cur: &mut [u8], sink: &mut Sink) -> Result<(), Error> {
        let grouped = matches!(sink, Sink::Turtle(_));
        self.expanded = 0;
        self.stack.clear();
        self.stack.push(0);
        let mut i = 0;
        self.root_module = 0;
        while i < cur.len() {
            let sys = *self.stack.last().unwrap_or(&0);
            let len = module_len(cur, i);
            let m = module_at(cur, i);
            if grouped && !self.opts.interpret_past_cut && m.symbol == b'%' && m.param_count() == 0
            {
                let end = matching::cut_end(cur, i);
                self.root_module += count_modules(&cur[i..end]);
                i = end;
                continue;
            }
            let end = match self.expand_at_root(sys, cur, i, sink)? {
                Some(end) => end,
                None if let Sink::Turtle(interp) = sink => {
                    let end = self.command_at(&mut **interp, cur, i, cur.len());
                    self.answer_query(&mut **interp, cur, i, len);
                    end
                }
                None => {
                    if let Sink::Bytes(out, n) = sink {
                        out.extend_from_slice(&cur[i..i + len]);
                        **n += 1;
                    }
                    i + len
                }
            };
            if self.prog.systems.len() > 1 {
                self.follow_subsystems(&cur[i..end]);
            }
            self.root_module += count_modules(&cur[i..end]);
            i = end;
        }
        Ok(())
    }

    /// Applies the homomorphism production of the module at `i` of the string, if one
    /// matches; returns the end of its predecessor.
    fn expand_at_root(
        &mut self,
        sys: usize,
        cur: &[u8],
        i: usize,
        sink: &mut Sink,
    ) -> Result<Option<usize>, Error> {
        let Some(h) = &self.system(sys).homomorphism else {
            return Ok(None);
        };
        let first_end = i + module_len(cur, i);
        let Some((pi, end)) = self.homo_match(sys, h, cur, i, cur, (i, first_end))? else {
            return Ok(None);
        };
        if h.max_depth <= 0 {
            return Ok(None);
        }
        // The homomorphism's own random stream, if it has a seed, while this expands.
        let swapped = self.homo_rng[sys].take();
        if let Some(r) = swapped {
            self.homo_rng[sys] = Some(std::mem::replace(&mut self.m.rng, r));
        }
        let r = self.expand(sys, h, pi, 1, cur, (i, first_end), sink);
        if swapped.is_some()
            && let Some(main) = self.homo_rng[sys].take()
        {
            self.homo_rng[sys] = Some(std::mem::replace(&mut self.m.rng, main));
        }
        r?;
        Ok(Some(end))
    }

    /// Applies production `pi` (post-condition block, successor) and walks its successor at
    /// `depth`; each module is expanded again while the depth is below `maximum depth`. The
    /// recursion keeps its own stack (`maximum depth: 100` needs no call stack).
    #[allow(clippy::too_many_arguments)]
    fn expand(
        &mut self,
        sys: usize,
        h: &'a Section,
        pi: u32,
        depth: usize,
        cur: &[u8],
        at: (usize, usize),
        sink: &mut Sink,
    ) -> Result<(), Error> {
        let mut frames = Frames::default();
        let first = self.apply_homomorphism(sys, h, pi)?;
        frames.push(first, depth, usize::MAX);
        while let Some((top, i, depth)) = frames.next(&mut self.spare) {
            if let Some((pi, end)) = self.homo_match(sys, h, &frames.stack[top].0, i, cur, at)? {
                if (depth as i64) < h.max_depth as i64 {
                    let sub = self.apply_homomorphism(sys, h, pi)?;
                    frames.stack[top].1 = end;
                    if !frames.push(sub, depth + 1, self.opts.max_bytes) {
                        return Err(self.limit_error(format!(
                            "the homomorphism nested {} levels deep holds more than {} MiB \
                             (`maximum depth: {}`)",
                            depth + 1,
                            self.opts.max_bytes >> 20,
                            h.max_depth
                        )));
                    }
                    continue;
                }
                if h.warnings {
                    let at = h.rules.productions[pi as usize].at;
                    self.note(at, "the homomorphism reached its `maximum depth:` while this production still applies");
                }
            }
            self.expanded += 1;
            if self.expanded > self.opts.max_modules as u64 {
                return Err(self.limit_error(format!(
                    "the homomorphism expands the string to more than {} modules",
                    self.opts.max_modules
                )));
            }
            let b = &frames.stack[top].0;
            let len = module_len(b, i);
            let next = match sink {
                Sink::Turtle(interp) => self.command_at(&mut **interp, b, i, b.len()),
                Sink::Bytes(out, n) => {
                    out.extend_from_slice(&b[i..i + len]);
                    **n += 1;
                    i + len
                }
            };
            frames.stack[top].1 = next;
        }
        Ok(())
    }

    /// Runs the post-condition block of homomorphism production `pi` and writes its
    /// successor into a fresh buffer.
    fn apply_homomorphism(
        &mut self,
        sys: usize,
        h: &'a Section,
        pi: u32,
    ) -> Result<Vec<u8>, Error> {
        let p = &h.rules.productions[pi as usize];
        if let Some(post) = p.post {
            self.eval(sys, post)?;
        }
        let mut buf = self.spare_buffer();
        self.emit(sys, &p.successor, &mut buf)?;
        Ok(buf)
    }

    /// The first homomorphism production matching at `i` of `s` (contexts in the string,
    /// around the depth-0 module, with the main L-system's `ignore:`).
    fn homo_match(
        &mut self,
        sys: usize,
        h: &'a Section,
        s: &[u8],
        i: usize,
        cur: &[u8],
        at: (usize, usize),
    ) -> Result<Option<(u32, usize)>, Error> {
        let site = Site {
            s,
            pos: i,
            ctx: cur,
            left: at.0,
            right: Some(at.1),
        };
        let rules = self.context_rules(0);
        self.first_match(sys, &h.rules, &site, rules)
    }

    /// Hands the turtle command starting at `i` of `s` to the interpreter; returns its end.
    fn command_at(
        &mut self,
        interp: &mut dyn Interpreter,
        s: &[u8],
        i: usize,
        limit: usize,
    ) -> usize {
        let first = module_at(s, i);
        let mut end = i + module_len(s, i);
        let next = (end < limit).then(|| module_at(s, end));
        let k = consumed_after(first, next);
        let mut group: [Module; 3] = [first; 3];
        let mut n = 1;
        for slot in group.iter_mut().skip(1).take(k) {
            if end >= limit {
                break;
            }
            *slot = module_at(s, end);
            end += module_len(s, end);
            n += 1;
        }
        interp.command(&group[..n], self.root_module);
        end
    }

    /// After `?X(…)` at `i` of the string: the interpreter's answer is written into X's
    /// parameters (three for P, H, L, U; four for Q).
    fn answer_query(&self, interp: &mut dyn Interpreter, cur: &mut [u8], i: usize, len: usize) {
        if cur[i] != b'?' || i + len >= cur.len() {
            return;
        }
        let at = i + len;
        let m = module_at(cur, at);
        let count = match m.symbol {
            b'P' | b'H' | b'L' | b'U' => 3,
            b'Q' => 4,
            _ => return,
        };
        let n = m.param_count().min(count);
        if n == 0 {
            return;
        }
        if let Some(v) = interp.query(m.symbol) {
            for (k, value) in v.iter().take(n).enumerate() {
                let start = at + 2 + 4 * k;
                cur[start..start + 4].copy_from_slice(&(*value as f32).to_le_bytes());
            }
        }
    }

    /// The sub-L-system stack during interpretation (`?(id, s)` … `$`).
    fn follow_subsystems(&mut self, consumed: &[u8]) {
        let mut i = 0;
        while i < consumed.len() {
            let m = module_at(consumed, i);
            if m.symbol == b'?' && m.param_count() > 0 {
                let id = crate::vm::c_int(m.param(0) as f64) as i64;
                if let Some(s) = self.prog.system_by_id(id) {
                    self.stack.push(s);
                }
            } else if m.symbol == b'$' && self.stack.len() > 1 {
                self.stack.pop();
            }
            i += module_len(consumed, i);
        }
    }
}

fn count_modules(s: &[u8]) -> u32 {
    let mut i = 0;
    let mut n = 0;
    while i < s.len() {
        i += module_len(s, i);
        n += 1;
    }
    n
}
