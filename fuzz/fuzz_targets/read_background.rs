//! Fuzzes the background scene reader (after the C preprocessor, with an empty in-memory
//! loader for `#include`): primitives, the matrix stack, materials. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_lsystem::preprocess::MemoryLoader;
use sprig_view::background::parse_background;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match parse_background(Path::new("fuzz.dat"), &text, &MemoryLoader::default()) {
        Ok((scene, _warnings)) => {
            let _ = scene.items.len() + scene.materials.len();
        }
        Err(e) => {
            let _ = e.render();
        }
    }
});
