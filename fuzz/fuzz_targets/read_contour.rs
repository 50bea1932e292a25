//! Fuzzes the contour reader (`.con`, old and `cver` formats) and what the turtle does
//! next: resampling the contour into cross-sections of a few side counts. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_contour;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = parse_contour(Path::new("fuzz.con"), &text) {
        for sides in [3, 8, 33] {
            let _ = c.cross_section(sides);
        }
    }
});
