//! Fuzzes the colormap reader (`.map`, 768 bytes). Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_colormap;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = parse_colormap(Path::new("fuzz.map"), data) {
        assert_eq!(m.len(), 256);
    }
});
