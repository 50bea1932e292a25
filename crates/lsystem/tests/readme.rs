//! The L-system shown in README.md compiles and derives.

use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};

#[test]
fn readme_example_derives() {
    let readme = include_str!("../../../README.md");
    let start = readme
        .find("#define STEPS 10")
        .expect("the example in README.md");
    let end = start + readme[start..].find("```").expect("the end of the example");
    let text = &readme[start..end];
    let ls = LSystem::from_source("README.md", text, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut d = ls.derive(DeriveOptions::default()).unwrap();
    d.run().unwrap();
    assert!(d.module_count() > 1);
}
