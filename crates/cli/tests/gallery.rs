//! The gallery (`scripts/gallery`, README.md's "Gallery" section) shows every bundled
//! example: each folder under `examples/` with a `specifications` file has its picture in
//! `docs/gallery/` and its row in the README. An example added later fails here until
//! `scripts/gallery` has rendered it and the README names it.

mod common;

use common::root;
use std::path::Path;

/// The bundled examples: folders under `examples/` with a `specifications` file.
fn examples(root: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root.join("examples"))
        .expect("examples/ is readable")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("specifications").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// README.md from its `## Gallery` heading to the next `## ` heading.
fn gallery_section(readme: &str) -> &str {
    let start = readme
        .find("\n## Gallery")
        .expect("README.md has a `## Gallery` section");
    let rest = &readme[start + 1..];
    let end = rest[3..].find("\n## ").map_or(rest.len(), |i| i + 3);
    &rest[..end]
}

#[test]
fn every_example_is_in_the_gallery() {
    let root = root();
    let names = examples(&root);
    assert!(names.len() >= 10, "examples found: {names:?}");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let section = gallery_section(&readme);
    assert!(
        section.contains("docs/gallery/contact-sheet.png") && section.contains("scripts/gallery"),
        "the gallery section shows the contact sheet and names scripts/gallery"
    );
    assert!(
        root.join("docs/gallery/contact-sheet.png").is_file(),
        "docs/gallery/contact-sheet.png is missing: run scripts/gallery"
    );
    let mut missing = Vec::new();
    for name in &names {
        for mention in [
            format!("docs/gallery/{name}.png"),
            format!("sprig render examples/{name} "),
        ] {
            if !section.contains(&mention) {
                missing.push(format!("`{mention}` in README.md's gallery section"));
            }
        }
        let png = root.join(format!("docs/gallery/{name}.png"));
        if !png.is_file() {
            missing.push(format!("docs/gallery/{name}.png (run scripts/gallery)"));
            continue;
        }
        // Not an empty picture: some pixels differ clearly from the corner's colour.
        let img = image::open(&png)
            .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
            .to_rgb8();
        let bg = *img.get_pixel(0, 0);
        let differ = img
            .pixels()
            .filter(|p| (0..3).any(|k| (p[k] as i32 - bg[k] as i32).abs() > 24))
            .count();
        assert!(
            differ * 200 > img.len() / 3,
            "{} shows almost nothing but its background ({differ} pixels differ)",
            png.display()
        );
    }
    assert!(missing.is_empty(), "missing from the gallery: {missing:#?}");
}

#[test]
fn the_gallery_stays_small() {
    let dir = root().join("docs/gallery");
    let total: u64 = std::fs::read_dir(&dir)
        .expect("docs/gallery/ is readable")
        .filter_map(|e| e.ok()?.metadata().ok())
        .map(|m| m.len())
        .sum();
    assert!(
        total < 2_000_000,
        "docs/gallery holds {total} bytes: keep it under 2 MB"
    );
}
