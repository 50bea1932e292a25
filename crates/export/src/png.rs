//! Baked textures as PNG files.

use sprig_material::color::linear_to_srgb;

/// `size`² linear RGB texels as an sRGB PNG (the colour space glTF and USD read base
/// colour images in).
pub fn encode_srgb(size: u32, rgb: &[[f32; 3]]) -> Result<Vec<u8>, String> {
    encode(size, rgb, linear_to_srgb)
}

/// Tangent-space normals (components in [−1, 1]) as a normal map: each component c as
/// (c + 1)/2, no transfer function; `flip_y` turns the bitangent over (glTF's images run
/// down where sprig's and USD's run up).
pub fn encode_normals(size: u32, normals: &[[f32; 3]], flip_y: bool) -> Result<Vec<u8>, String> {
    let y = if flip_y { -1.0 } else { 1.0 };
    let mapped: Vec<[f32; 3]> = normals.iter().map(|n| [n[0], y * n[1], n[2]]).collect();
    encode(size, &mapped, |c| (c.clamp(-1.0, 1.0) + 1.0) / 2.0)
}

fn encode(size: u32, rgb: &[[f32; 3]], f: impl Fn(f32) -> f32) -> Result<Vec<u8>, String> {
    let bytes: Vec<u8> = rgb
        .iter()
        .flat_map(|c| c.map(|x| (f(x) * 255.0).round() as u8))
        .collect();
    let mut out = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut out);
    image::ImageEncoder::write_image(encoder, &bytes, size, size, image::ExtendedColorType::Rgb8)
        .map_err(|e| format!("cannot encode a baked texture: {e}"))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A normal leaning towards +v: green above the middle for USD (v up), below it for
    /// glTF (its bitangent runs down the image).
    #[test]
    fn normal_maps_follow_each_format_convention() {
        let n = [[0.0, 0.6, 0.8]];
        let decode = |png: Vec<u8>| {
            image::load_from_memory(&png)
                .unwrap()
                .to_rgb8()
                .get_pixel(0, 0)
                .0
        };
        let usd = decode(encode_normals(1, &n, false).unwrap());
        let gltf = decode(encode_normals(1, &n, true).unwrap());
        assert_eq!(usd[0], 128);
        assert!(usd[1] > 200 && gltf[1] < 60, "{usd:?} {gltf:?}");
        assert!(usd[2] > 220 && gltf[2] == usd[2]);
    }
}
