//! sprig-export writes the plain `Scene`: of sprig's crates it depends on `sprig-scene` and
//! `sprig-material` (whose shade trees its material backends read) only (an exporter that
//! needs the path tracer's prepared scene lives in `sprig-render`, as
//! `sprig_render::mitsuba` does). Read from the manifest, so that adding such a dependency
//! fails here rather than silently coupling the exporters to the path tracer.

#[test]
fn depends_on_no_sprig_crate_but_the_scene_and_materials() {
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"))
        .expect("the crate's Cargo.toml");
    let mut section = String::new();
    let mut sprig = Vec::new();
    for line in manifest.lines().map(str::trim) {
        if let Some(header) = line.strip_prefix('[') {
            section = header.trim_end_matches(']').trim().to_string();
            // `[dependencies.sprig-x]` and `[target.'…'.dependencies.sprig-x]`
            if let Some((table, name)) = section.rsplit_once('.')
                && table.ends_with("dependencies")
                && !table.ends_with("dev-dependencies")
                && name.starts_with("sprig-")
            {
                sprig.push(name.to_string());
            }
            continue;
        }
        let normal = section == "dependencies"
            || section.ends_with(".dependencies") && !section.ends_with("dev-dependencies");
        if normal && let Some((key, _)) = line.split_once('=') {
            // `sprig-x = …`, `sprig-x.workspace = true`
            let key = key
                .split('.')
                .next()
                .unwrap_or(key)
                .trim()
                .trim_matches('"');
            if key.starts_with("sprig-") {
                sprig.push(key.to_string());
            }
        }
    }
    assert_eq!(
        sprig,
        ["sprig-scene", "sprig-material"],
        "sprig-export's dependencies on sprig crates"
    );
}
