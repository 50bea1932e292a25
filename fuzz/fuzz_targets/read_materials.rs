//! Fuzzes the material table reader (`.mat`, 15-byte records). Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_materials;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let (entries, _warnings) = parse_materials(Path::new("fuzz.mat"), data);
    assert_eq!(entries.len(), 256);
});
