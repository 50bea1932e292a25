use super::*;

fn ok(text: &str) -> ParsedFile {
    let f = parse(text);
    let errors: Vec<_> = f.issues.iter().filter(|i| !i.warning).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    f
}

fn first_error(text: &str) -> SyntaxIssue {
    let f = parse(text);
    f.issues.into_iter().find(|i| !i.warning).expect("an error")
}

#[test]
fn thesis_production_with_contexts_blocks_and_probability() {
    let f = ok("Lsystem: 1\nseed: 3\nAxiom: A(1)B(2)C(3)\n\
                A(x) < B(y) > C(z) : {m = x + 1;} m > z {n = z - 1;} --> A(m)B(n) : 0.5\nendlsystem\n");
    let p = &f.lsystems[0].productions[0];
    assert_eq!(p.left.len(), 1);
    assert_eq!(p.strict[0].symbol, b'B');
    assert_eq!(p.right[0].params[0].0, "z");
    assert_eq!(p.pre.len(), 1);
    assert_eq!(p.post.len(), 1);
    assert!(p.condition.is_some() && p.probability.is_some());
    assert_eq!(p.successor.len(), 2);
}

#[test]
fn header_items_and_sections() {
    let f = ok(
        "Lsystem: 1\nring lsystem\nderivation length: 2*3\nignore: +-/\n\
                define: { array a[2][3] = {1,2,3,4,5,6}; array b[4]; }\n\
                Start: {i = 0;}\nEndEach: {i = i + 1;}\nAxiom: A\nA --> AB\n\n\
                decomposition\nmaximum depth: 4\nB --> C\nhomomorphism: no warnings\nC --> F\nendlsystem\n",
    );
    let l = &f.lsystems[0];
    assert!(l.ring);
    assert_eq!(l.ignore, Some((false, b"+-/".to_vec())));
    assert_eq!(l.arrays.len(), 2);
    assert_eq!(l.arrays[0].init.len(), 6);
    assert_eq!(l.blocks.len(), 2);
    assert!(l.decomposition.as_ref().unwrap().maximum_depth.is_some());
    assert!(!l.homomorphism.as_ref().unwrap().warnings);
}

#[test]
fn tab_continues_a_line_and_braces_span_lines() {
    let f = ok("Lsystem: 1\nAxiom: A\nA --> B\n\tC\nB : {x = 1;\n y = 2;} * --> D\nendlsystem\n");
    let l = &f.lsystems[0];
    assert_eq!(l.productions[0].successor.len(), 2);
    assert_eq!(l.productions[1].pre.len(), 2);
}

#[test]
fn multi_character_names_are_several_modules() {
    let f = ok("Lsystem: 1\nAxiom: @Gc(3)?P(0,0)\nleaf(a) --> *\nendlsystem\n");
    let l = &f.lsystems[0];
    let syms: Vec<u8> = l.axiom.iter().map(|m| m.symbol).collect();
    assert_eq!(syms, b"@Gc?P");
    assert_eq!(l.productions[0].strict.len(), 4);
}

#[test]
fn string_literals_are_numbered() {
    let f = ok(
        "Lsystem: 1\nAxiom: @L(\"a\") @Mt(\"phong\", 1)\nA : {printf(\"%g\", 1);} * --> C\nendlsystem\n",
    );
    assert_eq!(f.strings, ["a", "phong", "%g"]);
}

#[test]
fn precedence_follows_cpfg() {
    let f = ok("Lsystem: 1\nAxiom: A(-2^2, 1 + 2 * 3 ^ 2, !0 == 1)\nA --> A\nendlsystem\n");
    let ax = &f.lsystems[0].axiom[0];
    // -2^2 parses as (-2)^2
    match &ax.params[0].kind {
        ExprKind::Binary(BinOp::Pow, l, _) => {
            assert!(matches!(l.kind, ExprKind::Unary(UnOp::Neg, _)))
        }
        k => panic!("{k:?}"),
    }
    match &ax.params[1].kind {
        ExprKind::Binary(BinOp::Add, _, r) => {
            assert!(matches!(r.kind, ExprKind::Binary(BinOp::Mul, _, _)))
        }
        k => panic!("{k:?}"),
    }
    match &ax.params[2].kind {
        ExprKind::Binary(BinOp::Eq, l, _) => {
            assert!(matches!(l.kind, ExprKind::Unary(UnOp::Not, _)))
        }
        k => panic!("{k:?}"),
    }
}

#[test]
fn errors_say_what_was_expected() {
    let e = first_error("Lsystem: 1\nAxiom: A\nA -> B\nendlsystem\n");
    assert!(e.message.contains("expected `-->`"), "{e:?}");
    let e = first_error("Lsystem: 1\nAxiom: A(1\nA --> B\nendlsystem\n");
    assert!(e.message.contains("not closed"), "{e:?}");
    let e = first_error("Lsystem: 1\nAxiom: A\nA --> B(pow(2,3))\nendlsystem\n");
    assert!(e.message.contains("unknown function `pow`"), "{e:?}");
    let e = first_error("Lsystem: 1\nAxiom: A\nA : {x = 1} * --> B\nendlsystem\n");
    assert!(e.message.contains("expected `;`"), "{e:?}");
    let e = first_error("Lsystem: 1\nAxiom: A(1.2.3)\nA --> B\nendlsystem\n");
    assert!(e.message.contains("bad number"), "{e:?}");
    let e = first_error("Lsystem: 1\nAxiom: A\nA --> B\n");
    assert!(e.message.contains("endlsystem"), "{e:?}");
    let e = first_error("Lsystem: 1\nfoo\nAxiom: A\nA --> B\nendlsystem\n");
    assert!(e.message.contains("invalid item"), "{e:?}");
    let e = first_error("Lsystem:\nAxiom: A\nA --> B\nendlsystem\n");
    assert!(e.message.contains("label"), "{e:?}");
}

#[test]
fn control_characters_are_not_modules() {
    let e = first_error("Lsystem: 1\nAxiom: A\u{0}B\nendlsystem\n");
    assert!(e.message.contains("0x00"), "{e:?}");
}

#[test]
fn all_errors_of_a_file_are_reported() {
    let f = parse("Lsystem: 1\nAxiom: A\nA -> B\nB --> C(\nC --> D\nendlsystem\n");
    assert_eq!(f.issues.iter().filter(|i| !i.warning).count(), 2);
    assert_eq!(f.lsystems[0].productions.len(), 1);
}
