use super::*;

fn run(files: &[(&str, &str)]) -> Result<String, Vec<Diagnostic>> {
    let mut loader = MemoryLoader::default();
    for (p, t) in files {
        loader.files.insert(PathBuf::from(p), t.to_string());
    }
    let mut sources = SourceSet::new();
    preprocess(
        Path::new(files[0].0),
        &loader,
        &Options::default(),
        &mut sources,
    )
    .map(|(p, _)| p.text)
}

fn pp(text: &str) -> String {
    run(&[("m/a.l", text)]).unwrap_or_else(|d| panic!("{d:?}"))
}

#[test]
fn object_and_function_like_macros() {
    let out = pp("#define N 13\n#define LEAF(a) ?(4,1)leaf(a,N)$\nA --> LEAF(x+1) B(N)\n");
    assert_eq!(out, "\n\nA --> ?(4,1)leaf(x+1,13)$ B(13)\n");
}

#[test]
fn identifiers_are_whole_tokens() {
    // `FA` is one identifier: a macro `A` does not touch it (cpp semantics).
    assert_eq!(pp("#define A X\nFA A A1\n"), "\nFA X A1\n");
}

#[test]
fn comments_become_spaces_and_keep_lines() {
    let out = pp("A /* one\ntwo */ B // end\nC\n");
    assert_eq!(out, "A   B  \n\nC\n");
}

#[test]
fn recursive_macros_stop() {
    assert_eq!(pp("#define a a b\na\n"), "\na b\n");
    assert_eq!(pp("#define f(x) f(x+1)\nf(2)\n"), "\nf(2+1)\n");
}

#[test]
fn arguments_are_expanded_first_except_for_hash() {
    let out =
        pp("#define N 5\n#define S(x) #x\n#define P(a,b) a##b\n#define I(x) x\nS(N) P(N,1) I(N)\n");
    assert_eq!(out, "\n\n\n\n\"N\" N1 5\n");
}

#[test]
fn conditionals() {
    let src = "#define SW 2\n#if SW == 1\none\n#elif SW == 2 && defined(SW)\ntwo\n#else\nthree\n#endif\n#ifndef SW\nno\n#endif\n";
    assert_eq!(pp(src).trim(), "two");
    assert_eq!(
        pp("#if 0\n#if 1\nx\n#endif\n#else\ny\n#endif\n").trim(),
        "y"
    );
}

#[test]
fn multi_line_arguments_keep_line_numbers() {
    let out = pp("#define F(a,b) a+b\nx F(1,\n2) y\nz\n");
    assert_eq!(out, "\nx 1+2 y\n\nz\n");
}

#[test]
fn includes_are_relative_to_the_including_file() {
    let out = run(&[
        ("m/a.l", "#include \"b.l\"\nA\n"),
        ("m/b.l", "#define A B\n"),
    ])
    .unwrap();
    assert_eq!(out.trim(), "B");
}

#[test]
fn errors_name_the_position() {
    let err = run(&[("m/a.l", "A\n#include \"nope.l\"\n")]).unwrap_err();
    assert!(err[0].message.contains("nope.l"), "{:?}", err[0]);
    let err = run(&[("m/a.l", "#if 1\nA\n")]).unwrap_err();
    assert!(err[0].message.contains("unterminated"));
    let err = run(&[("m/a.l", "#frobnicate\n")]).unwrap_err();
    assert!(err[0].message.contains("#frobnicate"));
    let err = run(&[("m/a.l", "#include \"m/a.l\"\n#include \"a.l\"\n")]).unwrap_err();
    assert!(err.iter().any(|d| d.message.contains("nested")));
}

#[test]
fn origins_map_back_through_splices_and_macros() {
    let mut loader = MemoryLoader::default();
    let src = "#define X foo\nA \\\nB X\n";
    loader.files.insert(PathBuf::from("a.l"), src.into());
    let mut sources = SourceSet::new();
    let (p, _) = preprocess(Path::new("a.l"), &loader, &Options::default(), &mut sources).unwrap();
    assert_eq!(p.text, "\nA B foo\n");
    let b = p.text.find('B').unwrap();
    assert_eq!(p.origin(b).offset as usize, src.find('B').unwrap());
    let foo = p.text.find("foo").unwrap();
    // Expanded text points at the macro use.
    assert_eq!(p.origin(foo).offset as usize, src.rfind('X').unwrap());
}

#[test]
fn predefined_names() {
    let loader = MemoryLoader::default();
    let mut sources = SourceSet::new();
    let options = Options {
        defines: vec![("BRANCH".into(), "2".into())],
        ..Options::default()
    };
    let (p, _) = preprocess_text(
        Path::new("a.l"),
        "func(BRANCH,x)\n".into(),
        &loader,
        &options,
        &mut sources,
    )
    .unwrap();
    assert_eq!(p.text, "func(2,x)\n");
}
