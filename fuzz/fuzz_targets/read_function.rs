//! Fuzzes the function reader (`.func`, `fver 1 1` and the old `range:` format) and what
//! derivation does next: `func(id, x)` at a few points and a sampled table. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_function;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // The view file's sample count for old-format files.
    if let Ok(f) = parse_function(Path::new("fuzz.func"), &text, Some(16)) {
        for x in [-1.0, 0.0, 0.25, 0.5, 0.999, 1.0, 2.0, f64::NAN] {
            let _ = f.value(x);
        }
        let _ = f.sampled(17);
    }
});
