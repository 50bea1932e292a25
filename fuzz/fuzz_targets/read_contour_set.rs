//! Fuzzes the contour gallery reader (`.cset`) and resamples each contour it gives.
//! Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_contour_set;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(set) = parse_contour_set(Path::new("fuzz.cset"), &text) {
        for c in set.iter().take(8) {
            let _ = c.cross_section(8);
        }
    }
});
