//! Fuzzes the function gallery reader (`.fset`) and evaluates each function it gives.
//! Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_function_set;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(set) = parse_function_set(Path::new("fuzz.fset"), &text) {
        for f in set.iter().take(8) {
            for x in [0.0, 0.3, 1.0] {
                let _ = f.value(x);
            }
        }
    }
});
