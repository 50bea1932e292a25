use crate::interpret::Interpreter;
use crate::string::Module;
use crate::{Derivation, DeriveOptions, LSystem, LoadOptions};

fn lsystem(text: &str) -> LSystem {
    LSystem::from_source("test.l", text, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

fn derive_with(text: &str, opts: DeriveOptions) -> String {
    let ls = lsystem(text);
    let mut d = ls.derive(opts).unwrap_or_else(|e| panic!("{}", e.render()));
    d.run().unwrap_or_else(|e| panic!("{}", e.render()));
    d.string().to_text().split_whitespace().collect()
}

fn derive(text: &str) -> String {
    derive_with(text, DeriveOptions::default())
}

fn each_step(text: &str) -> Vec<String> {
    let ls = lsystem(text);
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    let mut out = vec![d.string().to_text().trim().to_string()];
    while d.step().unwrap() {
        out.push(d.string().to_text().split_whitespace().collect());
    }
    out
}

#[test]
fn thesis_figure_2_1() {
    // a -> ba, b -> a (Fuhrer 2005, Fig. 2.1)
    let steps =
        each_step("Lsystem: 1\nderivation length: 5\nAxiom: a\na --> ba\nb --> a\nendlsystem\n");
    assert_eq!(
        steps,
        ["a", "ba", "aba", "baaba", "ababaaba", "baabaababaaba"]
    );
}

#[test]
fn bracketed_d0l_and_module_count() {
    let ls = lsystem("Lsystem: 1\nderivation length: 3\nAxiom: F\nF --> F[+F]F[-F]F\nendlsystem\n");
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    // 5 F per F and 6 other modules per F: F count 5^3, total 125 + 6 * (1 + 5 + 25).
    assert_eq!(d.module_count(), 125 + 6 * 31);
    assert_eq!(d.string().len(), d.module_count());
}

#[test]
fn parameters_conditions_and_blocks() {
    let s = derive(
        "Lsystem: 1\nderivation length: 4\nAxiom: A(1)\n\
         A(x) : {y = x * 2;} y < 10 {z = y + 1;} --> B(z) A(y)\n\
         A(x) --> C(x)\nendlsystem\n",
    );
    assert_eq!(s, "B(3)B(5)B(9)C(8)");
}

#[test]
fn parameter_count_must_match() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A A(1) A(1,2)\nA(x) --> B(x)\nA --> C\nendlsystem\n",
    );
    assert_eq!(s, "CB(1)A(1,2)");
}

#[test]
fn first_matching_production_wins() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(5)\nA(x) : x > 3 --> B\nA(x) : x > 1 --> C\nendlsystem\n",
    );
    assert_eq!(s, "B");
}

#[test]
fn parameters_are_single_precision() {
    // 0.1 as an f32 parameter is not the double 0.1 (cpfg-builtins notes §1.1).
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(0.1)\nA(x) : x == 0.1 --> B\nA(x) --> C\nendlsystem\n",
    );
    assert_eq!(s, "C");
}

#[test]
fn context_with_ignore_and_branches() {
    // Acropetal signal: S moves up the main axis one step at a time, across branches.
    let text = "Lsystem: 1\nderivation length: 3\nignore: +-\nAxiom: S a [+a] a [-a] a\nS < a --> S\nS --> a\nendlsystem\n";
    let steps = each_step(text);
    // The branch [+a] follows the first a, so the signal enters it one step later.
    assert_eq!(steps[1], "aS[+a]a[-a]a");
    assert_eq!(steps[2], "aa[+S]S[-a]a");
    assert_eq!(steps[3], "aa[+a]a[-S]S");
}

#[test]
fn right_context_skips_branches_and_equals_skips_to_the_end() {
    let s = derive("Lsystem: 1\nderivation length: 1\nAxiom: A[B]C\nA > C --> X\nendlsystem\n");
    assert_eq!(s, "X[B]C");
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A[B(2)D][E]C\nA > [B(x)=][E]C --> X(x)\nendlsystem\n",
    );
    assert_eq!(s, "X(2)[B(2)D][E]C");
}

#[test]
fn ring_lsystem_wraps_contexts() {
    let s = derive(
        "Lsystem: 1\nring lsystem\nderivation length: 1\nAxiom: ABC\nC < A --> X\nC > A --> Y\nendlsystem\n",
    );
    assert_eq!(s, "XBY");
}

#[test]
fn multi_module_predecessor() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: leaf(1,2,3)x\nleaf(a,b,c) --> L(a+b+c)\nendlsystem\n",
    );
    assert_eq!(s, "L(6)x");
}

#[test]
fn start_blocks_globals_and_q_z() {
    let s = derive(
        "Lsystem: 1\nStart: {n = 10;}\nStartEach: {n = n + 1;}\nEnd: {n = n * 100;}\nderivation length: 3\n\
         Axiom: A(0)\nA(x) --> A(n * 10 + Q) B(Z)\nendlsystem\n",
    );
    // Step k sees n = 10 + k and Q = k; Z is the derivation length.
    assert_eq!(s, "A(133)B(3)B(3)B(3)");
}

#[test]
fn production_variables_keep_their_values() {
    // A variable first assigned in a production is that production's own static.
    let s = derive(
        "Lsystem: 1\nderivation length: 3\nAxiom: A\nA : {c = c + 1;} * --> A B(c)\nendlsystem\n",
    );
    assert_eq!(s, "AB(3)B(2)B(1)");
}

#[test]
fn arrays() {
    let s = derive(
        "Lsystem: 1\ndefine: { array a[2][3] = {1,2,3,4,5,6}; }\nderivation length: 1\n\
         Axiom: A(1,2)\nA(i,j) : * {a[0][0] = 9;} --> B(a[i][j], a[0][0], a[5][5])\nendlsystem\n",
    );
    assert_eq!(s, "B(6,9,6)");
}

#[test]
fn statements() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(5)\n\
         A(x) : * {s = 0; i = 0; while (i < x) {s = s + i; i = i + 1;} \
         do {s = s + 100;} while (s < 0); if (s > 100) {t = 1;} else {t = 2;}} --> B(s, t)\nendlsystem\n",
    );
    assert_eq!(s, "B(110,1)");
}

#[test]
fn expression_quirks_of_cpfg() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(1)\n\
         A(x) --> B(2^3^2, -2^2, 7 % 3, -7 % 3, trunc(2.5), trunc(-2.5), x / 0, sign(-3), (2+0) || x, 2 || x)\nendlsystem\n",
    );
    assert_eq!(s, "B(64,4,1,-1,3,-2,1,-1,2,1)");
}

#[test]
fn ternary_quirks_of_cpfg() {
    // With a plain condition equal to 0 and a compound then-branch equal to 0, cpfg skips
    // the else-branch and gives 0 (cpfg-builtins notes §1.6).
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(0)\nA(x) --> B(x ? (x*1) : 5, x ? 1 : 5, (x+1) ? 7 : 8)\nendlsystem\n",
    );
    assert_eq!(s, "B(0,5,7)");
}

#[test]
fn trigonometry_is_in_degrees() {
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B(sin(30), cos(60), atan(1), floor(-1.5), ceil(1.2), sqrt(16), fabs(-2))\nendlsystem\n",
    );
    assert_eq!(s, "B(0.5,0.5,45,-2,2,4,2)");
}

#[test]
fn decomposition_applies_after_every_step_and_recursively() {
    let text = "Lsystem: 1\nderivation length: 2\nAxiom: A\nA --> AB\ndecomposition\nmaximum depth: 3\nB --> CC\nC --> D\nendlsystem\n";
    let steps = each_step(text);
    // The axiom is not decomposed; the results stay in the string.
    assert_eq!(steps, ["A", "ADD", "ADDDD"]);
    // Default depth 1: one level only.
    let s = derive(
        "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B\ndecomposition\nB --> C\nC --> D\nendlsystem\n",
    );
    assert_eq!(s, "C");
}

#[test]
fn homomorphism_is_for_interpretation_only() {
    let text = "Lsystem: 1\nderivation length: 2\nAxiom: A\nA --> IA\nhomomorphism\nmaximum depth: 2\nA --> [B]\nI --> F(1)\nB --> @O(2)\nendlsystem\n";
    let ls = lsystem(text);
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    assert_eq!(d.string().to_text().trim(), "IIA");
    assert_eq!(
        d.homomorphism_string().unwrap().to_text().trim(),
        "F(1)F(1)[@O(2)]"
    );
}

#[test]
fn cut_removes_the_rest_of_the_branch_in_the_next_step() {
    let steps =
        each_step("Lsystem: 1\nderivation length: 2\nAxiom: A[BC[D]E]F\nB --> %\nendlsystem\n");
    assert_eq!(steps[1], "A[%C[D]E]F");
    assert_eq!(steps[2], "A[]F");
}

#[test]
fn sub_lsystems() {
    let text = "Lsystem: 1\nderivation length: 2\nAxiom: A\nA --> X ?(2,1) B $ Y\nB --> main\nendlsystem\n\
                Lsystem: 2\nAxiom: B\nB --> C\nC --> D\nendlsystem\n";
    let steps = each_step(text);
    assert_eq!(steps[1], "X?(2,1)B$Y");
    // B is rewritten by L-system 2 inside ?(2, s) … $.
    assert_eq!(steps[2], "X?(2,1)C$Y");
}

#[test]
fn stochastic_choice_is_cpfg_drand48() {
    // One drand48 per position; the same seed gives the same string, another seed another.
    let text = "Lsystem: 1\nseed: 5\nderivation length: 6\nAxiom: A\nA --> AB : 1\nA --> AC : 1\nendlsystem\n";
    let a = derive(text);
    assert_eq!(a, derive(text));
    let b = derive_with(
        text,
        DeriveOptions {
            seed: Some(6),
            ..DeriveOptions::default()
        },
    );
    assert_ne!(a, b);
    assert_eq!(a.len(), 7);
}

/// Counts how often the thesis's §2.1 production applies when it competes with an
/// identity production of the same weight: about half of the time.
#[test]
fn thesis_section_2_1_production_applies_with_probability_one_half() {
    let trials = 4000;
    let axiom = "A(1)B(0)C(0)".repeat(trials);
    let text = format!(
        "Lsystem: 1\nseed: 11\nderivation length: 1\nAxiom: {axiom}\n\
         A(x) < B(y) > C(z) : {{m = x + 1;}} m > z {{n = z - 1;}} --> A(m)B(n) : 0.5\n\
         B(y) --> B(y) : 0.5\nendlsystem\n"
    );
    let s = derive(&text);
    let applied = s.matches("B(-1)").count();
    let kept = s.matches("B(0)").count();
    assert_eq!(applied + kept, trials);
    // Binomial(4000, 0.5): the standard deviation is about 32; allow 4 of them.
    let diff = (applied as f64 - trials as f64 / 2.0).abs();
    assert!(
        diff < 4.0 * (trials as f64 * 0.25).sqrt(),
        "applied {applied} of {trials}"
    );
    // And the successor used the post-condition block: A(2) precedes B(-1).
    assert!(s.contains("A(2)B(-1)"));
}

#[test]
fn a_lone_production_applies_whatever_its_weight() {
    // cpfg's probabilities are relative weights among the productions that apply.
    let s = derive(
        "Lsystem: 1\nseed: 3\nderivation length: 1\nAxiom: AAAAAAAA\nA --> B : 0.1\nendlsystem\n",
    );
    assert_eq!(s, "BBBBBBBB");
}

#[test]
fn random_functions_follow_cpfg() {
    // After srand(1), ran(1) gives glibc's erand48 sequence for that state.
    let s = derive(
        "Lsystem: 1\nStart: {srand(1);}\nderivation length: 1\nAxiom: A\nA --> B(ran(1)) B(ran(2))\nendlsystem\n",
    );
    assert_eq!(s, "B(0.0416303)B(0.908985)");
}

#[test]
fn printf_prints_with_c_formats() {
    let ls = lsystem(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(2.5)\nA(x) : * {printf(\"x=%g y=%5.2f %%\\n\", x, x * 2);} --> B\nendlsystem\n",
    );
    let mut d = ls
        .derive(DeriveOptions {
            capture_printf: true,
            ..DeriveOptions::default()
        })
        .unwrap();
    d.run().unwrap();
    assert_eq!(d.printed(), "x=2.5 y= 5.00 %\n");
}

#[test]
fn files_stay_in_the_model_folder() {
    let dir = std::env::temp_dir().join(format!("sprig-fopen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("in.txt"), "3.5 4.5\n").unwrap();
    let ls = lsystem(
        "Lsystem: 1\nStart: {f = fopen(\"in.txt\", \"r\"); fscanf(f, \"%lf %lf\", &a, &b); fclose(f); \
         g = fopen(\"../escape.txt\", \"w\"); o = fopen(\"out.txt\", \"w\"); fprintf(o, \"%g\\n\", a + b); fclose(o);}\n\
         derivation length: 1\nAxiom: A\nA --> B(a, b, f, g)\nendlsystem\n",
    );
    let mut d = ls
        .derive(DeriveOptions {
            model_dir: Some(dir.clone()),
            ..DeriveOptions::default()
        })
        .unwrap();
    d.run().unwrap();
    assert_eq!(d.string().to_text().trim(), "B(3.5,4.5,24,-1)");
    assert_eq!(std::fs::read_to_string(dir.join("out.txt")).unwrap(), "8\n");
    assert!(!dir.join("../escape.txt").exists());
    assert!(
        d.warnings()
            .iter()
            .any(|w| w.message.contains("outside the model's folder"))
    );
}

#[test]
fn exploding_models_stop_with_a_clear_error() {
    let ls = lsystem("Lsystem: 1\nderivation length: 100\nAxiom: F\nF --> FF\nendlsystem\n");
    let mut d = ls
        .derive(DeriveOptions {
            max_modules: 1000,
            ..DeriveOptions::default()
        })
        .unwrap();
    let e = d.run().unwrap_err();
    assert!(e.to_string().contains("1000 modules"), "{e}");
    // What was derived is kept.
    assert_eq!(d.module_count(), 512);
}

#[test]
fn runtime_errors_point_at_the_expression() {
    let ls =
        lsystem("Lsystem: 1\nderivation length: 1\nAxiom: A(0)\nA(x) --> B(5 % x)\nendlsystem\n");
    let e = ls
        .derive(DeriveOptions::default())
        .unwrap()
        .run()
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("test.l:4:") && text.contains("remainder"),
        "{text}"
    );
}

#[test]
fn endless_loops_are_stopped() {
    let ls = lsystem(
        "Lsystem: 1\nStart: {i = 0; while (1) {i = i + 1;}}\nderivation length: 1\nAxiom: A\nendlsystem\n",
    );
    let opts = DeriveOptions {
        max_loop_iterations: 10_000,
        ..DeriveOptions::default()
    };
    let e = ls.derive(opts).err().expect("an error");
    assert!(
        e.to_string().contains("loop ran more than 10000 times"),
        "{e}"
    );
}

#[test]
fn undefined_names_warn_and_are_zero() {
    let ls = lsystem("Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B(k + 1)\nendlsystem\n");
    assert!(
        ls.warnings
            .iter()
            .any(|w| w.message.contains("`k` is not defined"))
    );
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    assert_eq!(d.string().to_text().trim(), "B(1)");
}

/// A turtle that only counts forward steps along the x axis.
struct LineTurtle {
    x: f64,
    commands: Vec<String>,
}

impl Interpreter for LineTurtle {
    fn begin(&mut self) {
        self.x = 0.0;
        self.commands.clear();
    }

    fn command(&mut self, modules: &[Module<'_>], _origin: u32) {
        let name: String = modules.iter().map(|m| m.symbol as char).collect();
        if name == "F" {
            self.x += 1.0;
        }
        self.commands.push(name);
    }

    fn query(&mut self, letter: u8) -> Option<[f64; 4]> {
        (letter == b'P').then_some([self.x, 0.0, 0.0, 0.0])
    }
}

#[test]
fn query_modules_are_answered_before_every_step() {
    let ls = lsystem(
        "Lsystem: 1\nderivation length: 3\nAxiom: A?P(0,0)\nA > ?P(x,y) --> FA\nhomomorphism\nA --> @Gc(2)\nendlsystem\n",
    );
    let turtle = LineTurtle {
        x: 0.0,
        commands: Vec::new(),
    };
    let mut d = Derivation::with(
        &ls,
        DeriveOptions::default(),
        &crate::NoLibrary,
        Box::new(turtle),
    )
    .unwrap();
    d.run().unwrap();
    assert_eq!(d.string().to_text().trim(), "FFFA?P(3,0)");
}

#[test]
fn the_turtle_gets_grouped_commands() {
    use std::cell::RefCell;
    use std::rc::Rc;
    struct Recorder(Rc<RefCell<Vec<String>>>);
    impl Interpreter for Recorder {
        fn command(&mut self, modules: &[Module<'_>], _origin: u32) {
            self.0
                .borrow_mut()
                .push(modules.iter().map(|m| m.symbol as char).collect());
        }
    }
    let seen = Rc::new(RefCell::new(Vec::new()));
    let ls =
        lsystem("Lsystem: 1\nderivation length: 0\nAxiom: @Gc(2)@O(1)~l(1)?P(0,0)F\nendlsystem\n");
    let mut d = Derivation::with(
        &ls,
        DeriveOptions::default(),
        &crate::NoLibrary,
        Box::new(Recorder(seen.clone())),
    )
    .unwrap();
    d.run().unwrap();
    assert_eq!(*seen.borrow(), ["@Gc", "@O", "~l", "?P", "F"]);
}

#[test]
fn string_literals_are_kept_as_indices_into_the_string_table() {
    let ls = lsystem(
        "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> @Mt(\"phong\", 1, 0.5, 0) @L(\"label\")\nendlsystem\n",
    );
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    let s = d.string();
    let mt: Vec<_> = s.iter().collect();
    assert_eq!(mt[2].symbol, b't');
    let phong = mt[2].string_param(0).expect("a string parameter");
    assert_eq!(ls.program.string(phong as usize), Some("phong"));
    // Numbers stay numbers, even equal to a string's index.
    assert_eq!(mt[2].string_param(1), None);
    assert_eq!(mt[2].param(1), 1.0);
    let label = mt[4].string_param(0).expect("a string parameter");
    assert_eq!(ls.program.string(label as usize), Some("label"));
    // cpfg's text format prints a string parameter as its index.
    assert!(
        s.to_text().contains(&format!("@Mt({phong},1,0.5,0)")),
        "{}",
        s.to_text()
    );
}

#[test]
fn string_parameters_pass_through_variables_and_productions() {
    let ls = lsystem(
        "Lsystem: 1\nderivation length: 2\nAxiom: A(\"%d\", 2)\nA(s, x) --> B(s, x * 2)\nB(s, x) --> @Mt(\"lambert\", s, x)\nendlsystem\n",
    );
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    let s = d.string();
    let mt: Vec<_> = s.iter().collect();
    assert_eq!(mt[2].symbol, b't');
    let tok = mt[2].string_param(1).expect("the token stays a string");
    assert_eq!(ls.program.string(tok as usize), Some("%d"));
    assert_eq!(mt[2].param(2), 4.0);
}

#[test]
fn named_arguments_become_a_name_string_and_their_values() {
    let ls = lsystem(
        "Lsystem: 1\nderivation length: 1\nAxiom: A(0.5)\nA(g) --> @Mt(\"phong\", diffuse = (g, g * 2, 0), coefficient = 20, (g + 1) * 2)\nendlsystem\n",
    );
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    let s = d.string();
    let mt: Vec<_> = s.iter().collect();
    let m = mt[2];
    assert_eq!(m.symbol, b't');
    assert_eq!(m.param_count(), 8);
    let text = |i: usize| {
        m.string_param(i)
            .and_then(|k| ls.program.string(k as usize))
    };
    assert_eq!(text(0), Some("phong"));
    assert_eq!(text(1), Some("diffuse="));
    assert_eq!((m.param(2), m.param(3), m.param(4)), (0.5, 1.0, 0.0));
    assert_eq!(text(5), Some("coefficient="));
    assert_eq!(m.param(6), 20.0);
    assert_eq!(m.param(7), 3.0);
}

/// A decomposition or homomorphism nested a billion levels deep (`A --> A A`) keeps a frame
/// a level before it writes a module: it stops at the memory limit, with a message, in
/// bounded memory (it reached 9.5 GB and aborted before).
#[test]
fn deep_decompositions_and_homomorphisms_obey_the_memory_limit() {
    let opts = || DeriveOptions {
        max_bytes: 16 << 20,
        ..DeriveOptions::default()
    };
    let dec = "Lsystem: 1\nderivation length: 1\nAxiom: A\ndecomposition\nmaximum depth: 1000000000\nA --> AA\nendlsystem\n";
    let ls = lsystem(dec);
    let e = match ls.derive(opts()) {
        Err(e) => e,
        Ok(mut d) => d.run().unwrap_err(),
    }
    .render();
    assert!(
        e.contains("decomposition nested") && e.contains("16 MiB"),
        "{e}"
    );
    let homo = "Lsystem: 1\nderivation length: 0\nAxiom: A\nhomomorphism\nmaximum depth: 1000000000\nA --> AA\nendlsystem\n";
    let ls = lsystem(homo);
    let mut d = ls.derive(opts()).unwrap();
    let e = d.homomorphism_string().unwrap_err().render();
    assert!(
        e.contains("the homomorphism nested") && e.contains("16 MiB"),
        "{e}"
    );
}
