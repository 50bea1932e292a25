//! Fuzzes the curve reader (the view file's `curve:`) and what derivation does next:
//! `curveX/Y/Z(id, t)` and `curveGAL`. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_curve;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = parse_curve(Path::new("fuzz.crv"), &text, 32) {
        let _ = c.length();
        for t in [-1.0, 0.0, 0.3, 0.999, 1.0, 2.0, f64::NAN] {
            let _ = c.at_length(t);
            let _ = c.at_parameter(t.clamp(0.0, 1.0));
        }
    }
});
