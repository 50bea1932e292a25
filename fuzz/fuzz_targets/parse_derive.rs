//! Fuzzes the whole language: preprocessing, parsing, compiling, and a short derivation
//! with small limits, the homomorphism string and the text output. Any panic is a bug.
//!
//! Run with `cargo fuzz run parse_derive` from the repository root.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(ls) = LSystem::from_source("fuzz.l", &text, &LoadOptions::default()) else {
        return;
    };
    let steps = ls.program.systems.first().map_or(0, |s| s.derivation_length.clamp(0, 6) as u32);
    let opts = DeriveOptions {
        steps: Some(steps),
        max_modules: 20_000,
        max_bytes: 1 << 20,
        max_loop_iterations: 10_000,
        capture_printf: true,
        ..DeriveOptions::default()
    };
    if let Ok(mut d) = ls.derive(opts) {
        let _ = d.run();
        let _ = d.homomorphism_string();
        let _ = d.string().to_text();
    }
});
