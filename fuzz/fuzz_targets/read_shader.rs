//! Fuzzes the shader file reader, and what binding does next with a parsed file: looking
//! up each description for every renderer and its parameters, and extending the bundled
//! descriptions with it. Any panic is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sprig_material::renderer::Renderer;
use sprig_material::shader_file::ShaderFile;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(file) = ShaderFile::parse(Path::new("fuzz.shaders"), &text) else {
        return;
    };
    for d in &file.descriptions {
        for r in Renderer::ALL {
            let _ = file.find(&d.name, r);
        }
        for p in &d.params {
            let _ = d.param(&p.name);
        }
        let _ = d.site.to_string();
    }
    let mut all = ShaderFile::defaults();
    all.extend(file);
    let _ = all.knows("leaf_bdf");
});
