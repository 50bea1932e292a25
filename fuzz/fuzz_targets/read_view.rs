//! Fuzzes the view file reader: preprocessing (includes from an empty in-memory loader),
//! the command lines, the typed settings (`ViewSettings::from_view`, camera vectors) and
//! the rendering of every warning. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_lsystem::preprocess::MemoryLoader;
use sprig_view::{View, ViewSettings};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let view = match View::from_source(Path::new("fuzz.v"), &text, &MemoryLoader::default()) {
        Ok(v) => v,
        Err(e) => {
            let _ = e.render();
            return;
        }
    };
    for w in &view.warnings {
        let _ = w.render(&view.sources);
    }
    let (settings, warnings) = ViewSettings::from_view(&view);
    for w in &warnings {
        let _ = w.render(&view.sources);
    }
    let _ = settings.view_vectors();
    let _ = settings.eye();
});
