//! Messages as a user sees them (issue 16, item 4): any column, control characters from
//! the file escaped, unterminated comments and strings reported where they start.

use sprig_lsystem::{LSystem, LoadOptions};

/// The rendered error of an L-system that must not load.
fn error(text: &str) -> (String, String) {
    match LSystem::from_source("plant.l", text, &LoadOptions::default()) {
        Ok(_) => panic!("loaded: {text:?}"),
        Err(e) => (e.to_string(), e.render()),
    }
}

#[test]
fn an_unterminated_comment_is_reported_at_its_start() {
    // Was `plant.l:1:1: this L-system has no endlsystem`, the comment's warning dropped.
    let (head, full) = error("Lsystem: 1\nAxiom: A\n  /* never closed\nA --> B\nendlsystem\n");
    assert_eq!(
        head.lines().next().unwrap(),
        "plant.l:3:3: error: unterminated comment: this `/*` has no closing `*/`",
        "{full}"
    );
    assert!(full.contains("[plant.l:3:3]"), "{full}");
    // Also after an unclosed `(`: the comment comes first, not the `(`.
    let (head, _) = error("Lsystem: 1\nAxiom: A(1\nendlsystem\n/*");
    assert!(
        head.starts_with("plant.l:4:1: error: unterminated comment"),
        "{head}"
    );
}

#[test]
fn an_unterminated_string_is_reported_at_its_quote() {
    // Was `expected , or ) after a parameter, found endlsystem` on the next line.
    let (head, full) =
        error("Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> B {printf(\"abc);}\nendlsystem\n");
    assert_eq!(
        head.lines().next().unwrap(),
        "plant.l:4:17: error: unterminated string: this `\"` has no closing `\"` on its line",
        "{full}"
    );
    // Through a macro, at the quote in the definition's use.
    let (head, _) =
        error("#define MSG \"abc\nLsystem: 1\nAxiom: A\nA --> {printf(MSG);} B\nendlsystem\n");
    assert!(head.contains("unterminated string"), "{head}");
    // A terminated string is still fine.
    assert!(
        LSystem::from_source(
            "plant.l",
            "Lsystem: 1\nAxiom: A\nA --> {printf(\"a\\\"b\\n\");} B\nendlsystem\n",
            &LoadOptions::default()
        )
        .is_ok()
    );
}

#[test]
fn an_error_at_column_100000_is_located_and_rendered() {
    let text = format!(
        "Lsystem: 1\nAxiom: A\nA --> {}B(1,)\nendlsystem\n",
        "F".repeat(100_000)
    );
    let (head, full) = error(&text);
    // `)` of `B(1,)` is at column 6 + 100 000 + 4 + 1.
    assert!(head.starts_with("plant.l:3:100011: error:"), "{head}");
    assert!(full.contains("[plant.l:3:100011]"), "{full}");
    assert!(full.lines().all(|l| l.chars().count() < 300), "{full}");
}

#[test]
fn control_characters_from_the_file_are_escaped() {
    let (head, full) = error("Lsystem: 1\nAxiom: A\nA --> B(\x1b[2J\nendlsystem\n");
    assert!(!full.contains('\x1b') && !head.contains('\x1b'), "{full:?}");
    assert!(full.contains("\\u{1b}[2J"), "{full}");
}
