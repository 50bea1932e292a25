//! Baked textures as PNG files.

use sprig_material::color::linear_to_srgb;

/// `size`² linear RGB texels as an sRGB PNG (the colour space glTF and USD read base
/// colour images in).
pub fn encode_srgb(size: u32, rgb: &[[f32; 3]]) -> Result<Vec<u8>, String> {
    let bytes: Vec<u8> = rgb
        .iter()
        .flat_map(|c| c.map(|x| (linear_to_srgb(x) * 255.0).round() as u8))
        .collect();
    let mut out = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut out);
    image::ImageEncoder::write_image(encoder, &bytes, size, size, image::ExtendedColorType::Rgb8)
        .map_err(|e| format!("cannot encode a baked texture: {e}"))?;
    Ok(out)
}
