//! Fuzzes the bicubic surface reader (`.s`) and what the turtle does next: the precision,
//! the end vector and a coarse tessellation. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_surface;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = parse_surface(Path::new("fuzz.s"), &text) {
        let (sp, tp) = s.precision_for((0, 0));
        let _ = s.end_vector(1.0);
        let _ = s.tessellate(1.0, sp.min(4), tp.min(4), true);
    }
});
