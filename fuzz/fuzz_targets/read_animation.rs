//! Fuzzes the animation file reader (`.a`) and the frames it picks from a short
//! derivation. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_animation;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(a) = parse_animation(Path::new("fuzz.a"), &text) {
        for length in [0, 1, 40] {
            let _ = a.frames(length);
        }
    }
});
