//! One derivation step: the scan of the current string that writes the next one.

use super::Derivation;
use super::matching::{self, ContextRules};
use crate::diag::Error;
use crate::program::{Production, Rules, Successor};
use crate::string::{module_at, module_len};

/// Where a production is matched: its strict predecessor at `pos` of `s`, its contexts in
/// `ctx` — the left one looking left from `left`, the right one from `right` (or from the
/// end of the predecessor). Decomposition and homomorphism match in a successor but take
/// their contexts from the string around the module being rewritten.
pub(super) struct Site<'s> {
    pub s: &'s [u8],
    pub pos: usize,
    pub ctx: &'s [u8],
    pub left: usize,
    pub right: Option<usize>,
}

impl<'s> Site<'s> {
    /// A site in the string itself.
    pub fn at(s: &'s [u8], pos: usize) -> Self {
        Site {
            s,
            pos,
            ctx: s,
            left: pos,
            right: None,
        }
    }
}

/// The explicit recursion stack of decomposition and homomorphism: successors being walked,
/// each with the position reached and its depth.
#[derive(Default)]
pub(super) struct Frames {
    pub stack: Vec<(Vec<u8>, usize, usize)>,
    /// Bytes the pending frames hold, with each frame's own size.
    bytes: usize,
}

/// What a pending frame costs beside its buffer's bytes.
const FRAME_BYTES: usize = std::mem::size_of::<(Vec<u8>, usize, usize)>();

impl Frames {
    /// Pushes a successor to walk at `depth`; false when the pending frames would hold more
    /// than `limit` bytes (a decomposition or homomorphism nested a billion levels deep
    /// keeps one frame a level before it writes anything).
    pub fn push(&mut self, buf: Vec<u8>, depth: usize, limit: usize) -> bool {
        self.bytes += buf.capacity() + FRAME_BYTES;
        self.stack.push((buf, 0, depth));
        self.bytes <= limit
    }

    /// The next module to look at: the top frame, its position and depth. Finished frames
    /// are popped and their buffers returned to `spare`.
    pub fn next(&mut self, spare: &mut Vec<Vec<u8>>) -> Option<(usize, usize, usize)> {
        while let Some((b, i, depth)) = self.stack.last() {
            if *i < b.len() {
                return Some((self.stack.len() - 1, *i, *depth));
            }
            if let Some((b, _, _)) = self.stack.pop() {
                self.bytes -= b.capacity() + FRAME_BYTES;
                spare.push(b);
            }
        }
        None
    }
}

/// What to do with a module, decided once per L-system and first byte.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Action {
    /// No production can apply: copy the module.
    Copy,
    /// A production without context or code always applies first: copy its bytes.
    Plain { start: u32, end: u32, modules: u32 },
    /// Everything else: match productions one by one.
    General,
}

/// The action table of an L-system, indexed by the first byte of a module (the symbol, with
/// bit 7 set when the module has parameters).
pub(super) fn actions(d: &Derivation, sys: usize) -> Vec<Action> {
    let s = d.system(sys);
    let decomposes = |sym: u8| {
        s.decomposition
            .as_ref()
            .is_some_and(|dec| !dec.rules.for_symbol(sym).is_empty())
    };
    (0..=255u8)
        .map(|b| {
            let sym = b & 0x7F;
            let with_params = b >= 0x80;
            if sym == 0
                || (sym == b'%' && !with_params)
                || (sym == b'?' && with_params)
                || sym == b'$'
                || decomposes(sym)
            {
                return Action::General;
            }
            let first = s
                .rules
                .for_symbol(sym)
                .iter()
                .map(|&i| &s.rules.productions[i as usize])
                .find(|p| p.strict[0].slots.is_empty() != with_params);
            match first {
                None if s.stochastic => Action::General,
                None => Action::Copy,
                Some(p)
                    if !s.stochastic
                        && p.is_plain()
                        && !successor_decomposes(&p.successor, d, sys) =>
                {
                    match p.successor.items.first() {
                        Some(crate::program::SuccItem::Bytes { start, end }) => Action::Plain {
                            start: *start,
                            end: *end,
                            modules: p.successor.modules,
                        },
                        _ => Action::Plain {
                            start: 0,
                            end: 0,
                            modules: 0,
                        },
                    }
                }
                Some(_) => Action::General,
            }
        })
        .collect()
}

fn successor_decomposes(succ: &Successor, d: &Derivation, sys: usize) -> bool {
    let Some(dec) = &d.system(sys).decomposition else {
        return false;
    };
    let bytes = &d.prog.bytes;
    succ.items.iter().any(|item| match item {
        crate::program::SuccItem::Bytes { start, end } => {
            let run = &bytes[*start as usize..*end as usize];
            let mut i = 0;
            while i < run.len() {
                if !dec.rules.for_symbol(run[i] & 0x7F).is_empty() {
                    return true;
                }
                i += module_len(run, i);
            }
            false
        }
        crate::program::SuccItem::Module { symbol, .. } => {
            !dec.rules.for_symbol(*symbol).is_empty()
        }
    })
}

impl<'a> Derivation<'a> {
    /// Rewrites `cur` into a new string.
    pub(super) fn scan(&mut self) -> Result<(), Error> {
        let cur = std::mem::take(&mut self.cur);
        let mut next = std::mem::take(&mut self.next);
        next.clear();
        let want = ((cur.len() as f64) * self.growth * 1.05) as usize + 64;
        if next.capacity() < want {
            next = Vec::with_capacity(want.min(self.opts.max_bytes + 64));
        }
        let tables: Vec<Vec<Action>> = (0..self.prog.systems.len())
            .map(|s| actions(self, s))
            .collect();
        let r = self.scan_into(&cur, &mut next, &tables);
        self.growth = if cur.is_empty() {
            1.0
        } else {
            next.len() as f64 / cur.len() as f64
        };
        match r {
            Ok(count) => {
                self.cur = next;
                self.cur_modules = count;
                self.next = cur;
                Ok(())
            }
            Err(e) => {
                self.cur = cur;
                self.next = next;
                Err(e)
            }
        }
    }

    fn scan_into(
        &mut self,
        cur: &[u8],
        next: &mut Vec<u8>,
        tables: &[Vec<Action>],
    ) -> Result<usize, Error> {
        let mut count = 0usize;
        self.stack.clear();
        self.stack.push(0);
        let mut sys = 0usize;
        let mut stochastic = self.system(0).stochastic;
        let mut pos = 0;
        let (max_bytes, max_modules) = (self.opts.max_bytes, self.opts.max_modules);
        let bytes = &self.prog.bytes;
        while pos < cur.len() {
            let table = &tables[sys];
            match table[cur[pos] as usize] {
                Action::Copy => {
                    if stochastic {
                        self.rng.next_f64();
                        let l = module_len(cur, pos);
                        next.extend_from_slice(&cur[pos..pos + l]);
                        pos += l;
                        count += 1;
                    } else {
                        // Copy a whole run of modules no production touches.
                        let start = pos;
                        while pos < cur.len() && table[cur[pos] as usize] == Action::Copy {
                            pos += module_len(cur, pos);
                            count += 1;
                        }
                        next.extend_from_slice(&cur[start..pos]);
                    }
                }
                Action::Plain {
                    start,
                    end,
                    modules,
                } => {
                    next.extend_from_slice(&bytes[start as usize..end as usize]);
                    count += modules as usize;
                    pos += 1;
                }
                Action::General => {
                    let (end, n) = self.general(sys, cur, pos, next)?;
                    count += n;
                    if self.prog.systems.len() > 1
                        || cur[pos] & 0x7F == b'$'
                        || cur[pos] == (b'?' | 0x80)
                    {
                        self.track_subsystems(&cur[pos..end])?;
                        sys = *self.stack.last().unwrap_or(&0);
                        stochastic = self.system(sys).stochastic;
                    }
                    pos = end;
                }
            }
            if next.len() > max_bytes || count > max_modules {
                return Err(self.limit_error(if count > max_modules {
                    format!("the string would exceed {max_modules} modules")
                } else {
                    format!("the string would exceed {} MiB", max_bytes >> 20)
                }));
            }
        }
        Ok(count)
    }

    /// Matches productions at `pos` and applies the chosen one (or copies or cuts).
    /// Returns the position after what was consumed and the modules written.
    fn general(
        &mut self,
        sys: usize,
        cur: &[u8],
        pos: usize,
        next: &mut Vec<u8>,
    ) -> Result<(usize, usize), Error> {
        let s = self.system(sys);
        let sym = cur[pos] & 0x7F;
        let chosen = if s.stochastic {
            self.stochastic_choice(sys, cur, pos)?
        } else {
            let rules = self.context_rules(sys);
            self.first_match(sys, &s.rules, &Site::at(cur, pos), rules)?
        };
        if let Some((pi, end)) = chosen {
            let p = &s.rules.productions[pi as usize];
            if let Some(post) = p.post {
                self.eval(sys, post)?;
            }
            let n = self.emit_decomposed(sys, &p.successor, next, (pos, end), cur)?;
            return Ok((end, n));
        }
        let len = module_len(cur, pos);
        if sym == b'%' && len == 1 {
            let decomposes = s
                .decomposition
                .as_ref()
                .is_some_and(|d| !d.rules.for_symbol(b'%').is_empty());
            if !decomposes {
                return Ok((matching::cut_end(cur, pos), 0));
            }
        }
        self.copy_decomposed(sys, cur, pos, next)
    }

    /// A module no production rewrote: decomposition productions are matched in the string
    /// itself (a multi-module predecessor like `AXIOM` takes the modules that follow).
    fn copy_decomposed(
        &mut self,
        sys: usize,
        cur: &[u8],
        pos: usize,
        next: &mut Vec<u8>,
    ) -> Result<(usize, usize), Error> {
        let len = module_len(cur, pos);
        let Some(dec) = &self.system(sys).decomposition else {
            next.extend_from_slice(&cur[pos..pos + len]);
            return Ok((pos + len, 1));
        };
        let rules = self.context_rules(sys);
        let found = self.first_match(sys, &dec.rules, &Site::at(cur, pos), rules)?;
        match found {
            Some((pi, end)) if dec.max_depth > 0 => {
                let p = &dec.rules.productions[pi as usize];
                if let Some(post) = p.post {
                    self.eval(sys, post)?;
                }
                let mut sub = self.take_buffer(0);
                self.emit(sys, &p.successor, &mut sub)?;
                let n = self.decompose(
                    sys,
                    &dec.rules,
                    dec.max_depth,
                    &sub,
                    1,
                    next,
                    (pos, end),
                    cur,
                )?;
                self.give_buffer(0, sub);
                Ok((end, n))
            }
            _ => {
                next.extend_from_slice(&cur[pos..pos + len]);
                Ok((pos + len, 1))
            }
        }
    }

    /// cpfg's stochastic choice: every applicable production's probability is summed (in
    /// f32), one `drand48` is drawn at every position, and the probabilities are subtracted
    /// in file order until the value is not positive.
    fn stochastic_choice(
        &mut self,
        sys: usize,
        cur: &[u8],
        pos: usize,
    ) -> Result<Option<(u32, usize)>, Error> {
        let s = self.system(sys);
        let mut cands = std::mem::take(&mut self.candidates);
        cands.clear();
        let mut total = 0f32;
        for &pi in s.rules.for_symbol(cur[pos] & 0x7F) {
            let p = &s.rules.productions[pi as usize];
            let rules = self.context_rules(sys);
            if let Some(end) = self.try_match(sys, p, &Site::at(cur, pos), rules)? {
                let prob = match p.probability {
                    Some(r) => self.eval(sys, r)? as f32,
                    None => 1.0,
                };
                if !(prob >= 0.0 && prob.is_finite()) {
                    // cpfg sums and subtracts the weight as it is, which skews the other
                    // productions' chances (or, for NaN, picks none): said, then kept.
                    self.note(
                        p.at,
                        &format!("a stochastic weight of {prob} (below 0 or not finite): the other productions' chances are skewed, as in cpfg"),
                    );
                }
                total += prob;
                cands.push((pi, end as u32, prob));
            }
        }
        let mut r = (total as f64 * self.rng.next_f64()) as f32;
        let mut chosen = None;
        for &(pi, end, prob) in &cands {
            r -= prob;
            if r <= 0.0 {
                chosen = Some((pi, end as usize));
                break;
            }
        }
        self.candidates = cands;
        Ok(chosen)
    }

    pub(super) fn context_rules(&self, sys: usize) -> ContextRules<'a> {
        let s = self.system(sys);
        ContextRules {
            ignored: &s.ignored,
            ring: s.ring,
        }
    }

    /// Matches `p` at a site (strict predecessor, right context, left context), then runs
    /// its pre-condition block and tests its condition. Returns the predecessor's end.
    pub(super) fn try_match(
        &mut self,
        sys: usize,
        p: &Production,
        site: &Site,
        rules: ContextRules,
    ) -> Result<Option<usize>, Error> {
        let vars = &mut self.vars[sys];
        let Some(end) = matching::strict(&p.strict, site.s, site.pos, vars) else {
            return Ok(None);
        };
        if !p.right.is_empty()
            && !matching::right(&p.right, site.ctx, site.right.unwrap_or(end), rules, vars)
        {
            return Ok(None);
        }
        if !p.left.is_empty() && !matching::left(&p.left, site.ctx, site.left, rules, vars) {
            return Ok(None);
        }
        if let Some(pre) = p.pre {
            self.eval(sys, pre)?;
        }
        if let Some(c) = p.condition
            && self.eval(sys, c)? == 0.0
        {
            return Ok(None);
        }
        Ok(Some(end))
    }

    /// The first production of `rules` (file order) that matches at `site`: its index and
    /// the end of its predecessor.
    pub(super) fn first_match(
        &mut self,
        sys: usize,
        rules: &Rules,
        site: &Site,
        ctx_rules: ContextRules,
    ) -> Result<Option<(u32, usize)>, Error> {
        for &pi in rules.for_symbol(site.s[site.pos] & 0x7F) {
            if let Some(end) =
                self.try_match(sys, &rules.productions[pi as usize], site, ctx_rules)?
            {
                return Ok(Some((pi, end)));
            }
        }
        Ok(None)
    }

    /// Writes a successor and decomposes what it wrote (if the L-system decomposes).
    fn emit_decomposed(
        &mut self,
        sys: usize,
        succ: &Successor,
        next: &mut Vec<u8>,
        at: (usize, usize),
        cur: &[u8],
    ) -> Result<usize, Error> {
        let Some(dec) = &self.system(sys).decomposition else {
            return self.emit(sys, succ, next);
        };
        let mut buf = self.take_buffer(0);
        self.emit(sys, succ, &mut buf)?;
        let r = self.decompose(sys, &dec.rules, dec.max_depth, &buf, 0, next, at, cur);
        self.give_buffer(0, buf);
        r
    }

    /// Decomposition (cpfg-derivation notes §6.1): the first matching decomposition
    /// production of each module is applied and its successor decomposed again, down to
    /// `maximum depth`. Contexts are those of the module being rewritten in `cur`. The
    /// recursion keeps its own stack of successors, so deep decompositions (`maximum depth:
    /// 500`) need no call stack.
    #[allow(clippy::too_many_arguments)]
    fn decompose(
        &mut self,
        sys: usize,
        rules: &Rules,
        max_depth: i32,
        buf: &[u8],
        depth: usize,
        out: &mut Vec<u8>,
        at: (usize, usize),
        cur: &[u8],
    ) -> Result<usize, Error> {
        let mut frames = Frames::default();
        let mut first = self.spare_buffer();
        first.extend_from_slice(buf);
        frames.push(first, depth, usize::MAX);
        let mut n = 0;
        while let Some((top, i, depth)) = frames.next(&mut self.spare) {
            let b = &frames.stack[top].0;
            let len = module_len(b, i);
            let site = Site {
                s: &frames.stack[top].0,
                pos: i,
                ctx: cur,
                left: at.0,
                right: Some(at.1),
            };
            let ctx_rules = self.context_rules(sys);
            let found = self.first_match(sys, rules, &site, ctx_rules)?;
            match found {
                Some((pi, end)) if (depth as i64) < max_depth as i64 => {
                    let p = &rules.productions[pi as usize];
                    if let Some(post) = p.post {
                        self.eval(sys, post)?;
                    }
                    let mut sub = self.spare_buffer();
                    self.emit(sys, &p.successor, &mut sub)?;
                    frames.stack[top].1 = end;
                    if !frames.push(sub, depth + 1, self.opts.max_bytes) {
                        return Err(self.limit_error(format!(
                            "decomposition nested {} levels deep holds more than {} MiB \
                             (`maximum depth: {max_depth}`)",
                            depth + 1,
                            self.opts.max_bytes >> 20
                        )));
                    }
                }
                _ => {
                    out.extend_from_slice(&frames.stack[top].0[i..i + len]);
                    n += 1;
                    frames.stack[top].1 = i + len;
                    if n > self.opts.max_modules || out.len() > self.opts.max_bytes {
                        return Err(self.limit_error(format!(
                            "decomposition would make more than {} modules",
                            self.opts.max_modules
                        )));
                    }
                }
            }
        }
        Ok(n)
    }

    pub(super) fn spare_buffer(&mut self) -> Vec<u8> {
        let mut b = self.spare.pop().unwrap_or_default();
        b.clear();
        b
    }

    pub(super) fn take_buffer(&mut self, depth: usize) -> Vec<u8> {
        if self.pool.len() <= depth {
            self.pool.resize_with(depth + 1, Vec::new);
        }
        let mut b = std::mem::take(&mut self.pool[depth]);
        b.clear();
        b
    }

    pub(super) fn give_buffer(&mut self, depth: usize, b: Vec<u8>) {
        self.pool[depth] = b;
    }

    /// Updates the sub-L-system stack for the modules just consumed: `?(id, …)` enters
    /// L-system `id`, `$` leaves the current one.
    fn track_subsystems(&mut self, consumed: &[u8]) -> Result<(), Error> {
        let mut i = 0;
        while i < consumed.len() {
            let m = module_at(consumed, i);
            if m.symbol == b'?' && m.param_count() > 0 {
                let id = crate::vm::c_int(m.param(0) as f64) as i64;
                let Some(sys) = self.prog.system_by_id(id) else {
                    return Err(self.plain_error(format!(
                        "`?({id}, …)` calls L-system {id}, which is not in the file"
                    )));
                };
                if self.stack.contains(&sys) {
                    return Err(self.plain_error(format!(
                        "`?({id}, …)`: L-system {id} calls itself (recursive sub-L-system)"
                    )));
                }
                self.stack.push(sys);
                self.enter_first_time(sys)?;
                if let Some(r) = self.system(sys).start_each {
                    self.eval(sys, r)?;
                }
            } else if m.symbol == b'$' && self.stack.len() > 1 {
                let sys = self.stack.pop().unwrap_or(0);
                if let Some(r) = self.system(sys).end_each {
                    self.eval(sys, r)?;
                }
                if self.step == self.steps
                    && let Some(r) = self.system(sys).end
                {
                    self.eval(sys, r)?;
                }
            }
            i += module_len(consumed, i);
        }
        Ok(())
    }

    pub(super) fn plain_error(&self, msg: String) -> Error {
        let d = crate::diag::Diagnostic::error(None, format!("at step {}: {msg}", self.step));
        Error::new(vec![d], self.ls.sources.clone())
    }
}
