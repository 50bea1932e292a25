//! `Model::files_read` names every file a model reads (what the viewer watches).

use std::path::Path;

#[test]
fn the_daylily_reads_its_lsystem_view_contour_function_and_texture() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/daylily");
    let model = sprig_model::Model::open(&dir, None).unwrap_or_else(|e| panic!("{}", e.render()));
    let names: Vec<String> = model
        .files_read()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for f in [
        "daylily.l",
        "daylily.v",
        "leafWidth.func",
        "leaf.con",
        "space.png",
    ] {
        assert!(names.iter().any(|n| n == f), "{f} in {names:?}");
    }
    assert!(model.files_read().iter().all(|p| p.is_file()));
}

#[test]
fn hair_templates_are_read_files_too() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/hairy-cylinder");
    let model = sprig_model::Model::open(&dir, None).unwrap_or_else(|e| panic!("{}", e.render()));
    let read = model.files_read();
    for f in ["straight.hair", "curly.hair", "density.func"] {
        assert!(read.iter().any(|p| p.ends_with(f)), "{f} in {read:?}");
    }
}
