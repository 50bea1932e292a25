//! Fuzzes the hair axis file reader and writes the axis back (the round trip must read
//! again). Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::{parse_hair_axis, write_hair_axis};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(axis) = parse_hair_axis(Path::new("fuzz.hair"), &text) {
        let mut out = Vec::new();
        write_hair_axis(&axis, &mut out).expect("writing to a Vec cannot fail");
        let again = parse_hair_axis(Path::new("again.hair"), &String::from_utf8_lossy(&out))
            .expect("a written hair axis reads again");
        assert_eq!(again.vertices.len(), axis.vertices.len());
    }
});
