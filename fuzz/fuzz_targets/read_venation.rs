//! Fuzzes the inputs of `sprig venation`: the width function (and, after a line `%%`, a
//! growth profile), read as `.func` files, sampled into a blade, checked, grown with few
//! steps and rasterised small. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_companion::parse_function;
use sprig_venation::{Blade, Growth, Pattern, TextureParams, VenationParams};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (width, growth) = match text.split_once("\n%%\n") {
        Some((w, g)) => (w, Some(g)),
        None => (&*text, None),
    };
    let Ok(width) = parse_function(Path::new("width.func"), width, None) else {
        return;
    };
    let growth = match growth {
        Some(g) => match parse_function(Path::new("growth.func"), g, None) {
            Ok(f) => Growth::Profile(f.sampled(257)),
            Err(_) => return,
        },
        None => Growth::Uniform,
    };
    let Ok(blade) = Blade::new(width.sampled(257), 1.0) else {
        return;
    };
    let pattern = if data.len() % 2 == 0 {
        Pattern::Open
    } else {
        Pattern::Closed
    };
    let params = VenationParams {
        growth,
        steps: 20,
        darts_per_step: 10,
        ..VenationParams::for_blade(&blade, pattern, 0.05, 0.2, 0.025)
    };
    if params.validate(&blade).is_err() {
        return;
    }
    let Ok(v) = sprig_venation::grow(&blade, &params) else {
        return;
    };
    let textures = TextureParams {
        width: 16,
        height: 16,
        ..TextureParams::default()
    };
    let _ = sprig_venation::rasterize(&v, &blade, &textures);
    let _ = sprig_venation::blade_picture(&v, &blade, 16);
});
