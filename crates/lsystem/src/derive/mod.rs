//! The derivation engine (cpfg-derivation notes §2–§8): steps of parallel rewriting with
//! deterministic or stochastic production choice, context matching, decomposition after
//! every step, the cut symbol, sub-L-systems, and interpretation passes that apply the
//! homomorphism and answer query modules.
//!
//! The string lives in one byte buffer (see [`crate::string`]); a step writes the next
//! buffer from the current one without allocating per module.

mod homo;
pub mod matching;
mod scan;

use crate::LSystem;
use crate::diag::{Diagnostic, Error};
use crate::interpret::{Interpreter, NullInterpreter};
use crate::library::{Library, NoLibrary};
use crate::program::{Program, SuccItem, Successor, System};
use crate::rng::Rand48;
use crate::string::ModuleString;
use crate::vm::{self, CodeRange, Ctx, Machine, RunError};
use std::path::PathBuf;
use std::time::Duration;

/// Settings of one derivation.
#[derive(Debug, Clone)]
pub struct DeriveOptions {
    /// Number of steps instead of the file's `derivation length:`.
    pub steps: Option<u32>,
    /// Seed instead of the file's `seed:` for stochastic productions; it also starts the
    /// stream of `ran`, `nran`, `bran`, `biran` as `srand(seed)` would. Without it, both
    /// streams start as in cpfg.
    pub seed: Option<i64>,
    /// The derivation stops with an error when the string would hold more modules.
    pub max_modules: usize,
    /// … or more bytes (about one byte per module without parameters, 3 + 4n with n).
    pub max_bytes: usize,
    /// Interpret the final string once more before it is output, as cpfg does when the view
    /// file has no `box:` (it can change query modules and random numbers). Skipped when it
    /// cannot change anything ([`Program::interpretation_has_effects`]).
    pub final_pass: bool,
    /// `interpretation past %:` of the view file: when false the turtle skips what follows
    /// a `%` in its branch.
    pub interpret_past_cut: bool,
    /// The folder `fopen` may read and write in.
    pub model_dir: Option<PathBuf>,
    /// Keep `printf` output in memory (see [`Derivation::printed`]) instead of stderr.
    pub capture_printf: bool,
    /// A `while` or `do` loop that runs more often than this stops with an error.
    pub max_loop_iterations: u64,
}

impl Default for DeriveOptions {
    fn default() -> Self {
        DeriveOptions {
            steps: None,
            seed: None,
            max_modules: 500_000_000,
            max_bytes: 4 << 30,
            final_pass: true,
            interpret_past_cut: true,
            model_dir: None,
            capture_printf: false,
            max_loop_iterations: vm::MAX_LOOP_ITERATIONS,
        }
    }
}

/// Statistics of a derivation so far.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub steps: u32,
    pub modules: usize,
    pub bytes: usize,
    /// Modules written by all steps together.
    pub modules_produced: u64,
    pub time: Duration,
}

/// A derivation in progress. [`Derivation::step`] performs one step; the string after each
/// step is [`Derivation::string`].
pub struct Derivation<'a> {
    ls: &'a LSystem,
    prog: &'a Program,
    lib: &'a dyn Library,
    interp: Box<dyn Interpreter + 'a>,
    opts: DeriveOptions,
    /// Variables of each L-system.
    vars: Vec<Vec<f64>>,
    /// Sub-L-systems whose `define:` and `Start:` have run.
    entered: Vec<bool>,
    m: Machine,
    /// cpfg's `drand48` stream for stochastic productions.
    rng: Rand48,
    /// The homomorphisms' own streams (`seed:` in a homomorphism), reset every pass.
    homo_rng: Vec<Option<Rand48>>,
    cur: Vec<u8>,
    cur_modules: usize,
    next: Vec<u8>,
    step: u32,
    steps: u32,
    stopped: bool,
    /// Sub-L-system stack while scanning.
    stack: Vec<usize>,
    /// Scratch buffers by recursion depth (decomposition, homomorphism).
    pool: Vec<Vec<u8>>,
    /// Free buffers for explicit recursion stacks.
    spare: Vec<Vec<u8>>,
    candidates: Vec<(u32, u32, f32)>,
    /// Ratio of the last step's output to its input, to size the next buffer.
    growth: f64,
    stats: Stats,
    /// Modules the homomorphism made in the current pass (bounded by `max_modules`).
    expanded: u64,
    /// Index in the string of the module being interpreted (what made each primitive).
    root_module: u32,
    /// Warnings of the engine itself, by position in the preprocessed text.
    notes: std::collections::BTreeMap<u32, (String, u64)>,
}

impl<'a> Derivation<'a> {
    /// Starts a derivation: runs `define:` and `Start:`, then evaluates the axiom.
    pub fn new(ls: &'a LSystem, opts: DeriveOptions) -> Result<Self, Error> {
        Self::with(ls, opts, &NoLibrary, Box::new(NullInterpreter))
    }

    /// Starts a derivation with outside data (`func`, materials) and a turtle for query
    /// modules and interpretation passes.
    pub fn with(
        ls: &'a LSystem,
        opts: DeriveOptions,
        lib: &'a dyn Library,
        interp: Box<dyn Interpreter + 'a>,
    ) -> Result<Self, Error> {
        let prog = &ls.program;
        let main = prog.main();
        let steps = opts.steps.unwrap_or(main.derivation_length.max(0) as u32);
        let seed = opts.seed.unwrap_or(main.seed);
        // cpfg seeds drand48 only for a non-zero seed; glibc's unseeded state is 0.
        let rng = if main.stochastic && seed != 0 {
            Rand48::for_productions(seed)
        } else {
            Rand48::from_words([0, 0, 0])
        };
        let mut m = Machine::default();
        if let Some(s) = opts.seed {
            // A seed given by the user also starts the stream of `ran()` … (as `srand(s)`).
            m.rng = Rand48::for_functions_seeded(s);
            m.nran_cached = false;
        }
        m.globals = [0.0, steps as f64];
        m.derivation_length = steps as f64;
        m.io.root = opts.model_dir.clone();
        m.loop_limit = opts.max_loop_iterations;
        if opts.capture_printf {
            m.io.captured = Some(String::new());
        }
        let mut d = Derivation {
            ls,
            prog,
            lib,
            interp,
            vars: prog
                .systems
                .iter()
                .map(|s| s.initial_vars.clone())
                .collect(),
            entered: vec![false; prog.systems.len()],
            m,
            rng,
            homo_rng: vec![None; prog.systems.len()],
            cur: Vec::new(),
            cur_modules: 0,
            next: Vec::new(),
            step: 0,
            steps,
            stopped: false,
            stack: Vec::new(),
            pool: Vec::new(),
            spare: Vec::new(),
            candidates: Vec::new(),
            growth: 1.0,
            stats: Stats::default(),
            notes: Default::default(),
            expanded: 0,
            root_module: 0,
            opts,
        };
        d.enter_first_time(0)?;
        let mut axiom = Vec::new();
        let n = d.emit(0, &main.axiom, &mut axiom)?;
        d.cur = axiom;
        d.cur_modules = n;
        d.stats.modules = n;
        d.stats.bytes = d.cur.len();
        Ok(d)
    }

    /// Runs `define:` and `Start:` of L-system `sys` if that has not happened yet.
    fn enter_first_time(&mut self, sys: usize) -> Result<(), Error> {
        if self.entered[sys] {
            return Ok(());
        }
        self.entered[sys] = true;
        let s = &self.prog.systems[sys];
        for (array, init) in &s.define {
            let base = s.arrays[*array as usize].base as usize;
            for (k, r) in init.iter().enumerate() {
                let v = self.eval(sys, *r)?;
                self.vars[sys][base + k] = v;
            }
        }
        if let Some(start) = s.start {
            self.eval(sys, start)?;
        }
        Ok(())
    }

    /// Number of steps this derivation performs.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Steps done so far.
    pub fn step_count(&self) -> u32 {
        self.step
    }

    /// True once all steps are done or `stop()` was called.
    pub fn finished(&self) -> bool {
        self.stopped || self.step >= self.steps
    }

    /// The current string.
    pub fn string(&self) -> ModuleString {
        ModuleString::from_parts(self.cur.clone(), self.cur_modules)
    }

    /// The current string's bytes (see [`crate::string`]) without copying.
    pub fn bytes(&self) -> &[u8] {
        &self.cur
    }

    pub fn module_count(&self) -> usize {
        self.cur_modules
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// What `printf` printed, when [`DeriveOptions::capture_printf`] is set.
    pub fn printed(&self) -> &str {
        self.m.io.captured.as_deref().unwrap_or("")
    }

    /// One derivation step. Returns false (and does nothing) when the derivation is done.
    pub fn step(&mut self) -> Result<bool, Error> {
        if self.finished() {
            return Ok(false);
        }
        let t0 = std::time::Instant::now();
        if self.prog.has_queries {
            self.interpretation_pass()?;
        }
        self.step += 1;
        self.m.globals[0] = self.step as f64;
        if let Some(r) = self.prog.main().start_each {
            self.eval(0, r)?;
        }
        self.scan()?;
        if let Some(r) = self.prog.main().end_each {
            self.eval(0, r)?;
        }
        if self.step == self.steps
            && let Some(r) = self.prog.main().end
        {
            self.eval(0, r)?;
        }
        if self.m.stop_requested {
            self.stopped = true;
        }
        self.stats.steps = self.step;
        self.stats.modules = self.cur_modules;
        self.stats.bytes = self.cur.len();
        self.stats.modules_produced += self.cur_modules as u64;
        self.stats.time += t0.elapsed();
        Ok(true)
    }

    /// Runs all remaining steps, then the final interpretation pass if asked for.
    pub fn run(&mut self) -> Result<(), Error> {
        while self.step()? {}
        if self.opts.final_pass && self.prog.interpretation_has_effects() {
            self.interpretation_pass()?;
        }
        Ok(())
    }

    /// Warnings met while deriving (division by zero, missing functions, ...), once per
    /// place with a count.
    pub fn warnings(&self) -> Vec<Diagnostic> {
        let by_op = self.m.warnings.iter().map(|(&op, w)| {
            (
                self.prog
                    .code
                    .positions
                    .get(op as usize)
                    .copied()
                    .unwrap_or(0),
                w,
            )
        });
        by_op
            .chain(self.notes.iter().map(|(&at, w)| (at, w)))
            .map(|(at, (msg, n))| {
                let msg = if *n > 1 {
                    format!("{msg} ({n} times)")
                } else {
                    msg.clone()
                };
                Diagnostic::warning(Some(self.ls.origin(at as usize)), msg)
            })
            .collect()
    }

    /// Records an engine warning at a position of the preprocessed text.
    fn note(&mut self, at: u32, msg: &str) {
        self.notes
            .entry(at)
            .and_modify(|e| e.1 += 1)
            .or_insert_with(|| (msg.to_string(), 1));
    }

    /// Evaluates code of L-system `sys`.
    fn eval(&mut self, sys: usize, r: CodeRange) -> Result<f64, Error> {
        eval_code(
            self.prog,
            self.lib,
            &mut self.vars[sys],
            &mut self.m,
            sys,
            r,
        )
        .map_err(|e| self.run_error(e))
    }

    fn run_error(&self, e: RunError) -> Error {
        let at = self
            .prog
            .code
            .positions
            .get(e.op as usize)
            .copied()
            .unwrap_or(0);
        let d = Diagnostic::error(
            Some(self.ls.origin(at as usize)),
            format!("at step {}: {}", self.step, e.message),
        );
        Error::new(vec![d], self.ls.sources.clone())
    }

    fn limit_error(&self, what: String) -> Error {
        let d = Diagnostic::error(None, format!("step {} stopped: {what}", self.step + 1))
            .with_help("the model grows too fast for these limits; derive fewer steps (-n) or raise the limit (--max-modules, --max-memory)");
        Error::new(vec![d], self.ls.sources.clone())
    }

    /// Writes a successor (or the axiom) of L-system `sys`; returns the module count.
    fn emit(&mut self, sys: usize, succ: &Successor, out: &mut Vec<u8>) -> Result<usize, Error> {
        for item in &succ.items {
            match item {
                SuccItem::Bytes { start, end } => {
                    out.extend_from_slice(&self.prog.bytes[*start as usize..*end as usize])
                }
                SuccItem::Module { symbol, params } => {
                    crate::string::begin_params(out, *symbol, params.len());
                    for p in params {
                        let v = match *p {
                            crate::program::Param::Var(s) => self.vars[sys][s as usize],
                            crate::program::Param::Code(r) => self.eval(sys, r)?,
                        };
                        out.extend_from_slice(&crate::string::to_param(v).to_le_bytes());
                    }
                    crate::string::end_params(out, params.len());
                }
            }
        }
        Ok(succ.modules as usize)
    }

    fn system(&self, i: usize) -> &'a System {
        &self.prog.systems[i]
    }
}

/// Runs `r` against the variables of L-system `sys`.
fn eval_code(
    prog: &Program,
    lib: &dyn Library,
    vars: &mut [f64],
    m: &mut Machine,
    sys: usize,
    r: CodeRange,
) -> Result<f64, RunError> {
    let mut ctx = Ctx {
        code: &prog.code,
        vars,
        arrays: &prog.systems[sys].arrays,
        library: lib,
    };
    vm::run(&mut ctx, m, r)
}

#[cfg(test)]
mod tests;
