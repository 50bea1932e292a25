//! The model's error drawn over the plant (issue 17: "an error is shown in the window
//! while the last good plant stays on screen"): the message as the terminal shows it, in an
//! 8×8 bitmap font (`font8x8`) on a translucent band at the top of the window. A bitmap
//! font keeps the viewer free of a text-layout stack for the one thing it writes.

use font8x8::UnicodeFonts;
use image::{Rgba, RgbaImage};

/// Pixels between the band's edge and the text.
const MARGIN: u32 = 8;
/// The band's colour: dark, three quarters opaque (the plant shows through).
const BAND: Rgba<u8> = Rgba([24, 8, 8, 192]);
const TEXT: Rgba<u8> = Rgba([255, 236, 224, 255]);

/// An image of `width × height`, transparent but for a band at the top holding `message`
/// (terminal colour codes removed, long lines wrapped, as many lines as fit).
pub fn error_image(message: &str, width: u32, height: u32) -> RgbaImage {
    let mut img = RgbaImage::new(width, height);
    // Twice the font's size where the window is wide enough for 60 characters.
    let scale = if width >= 2 * MARGIN + 60 * 16 { 2 } else { 1 };
    let cell = 8 * scale;
    let columns = (width.saturating_sub(2 * MARGIN) / cell).max(1) as usize;
    let rows = (height.saturating_sub(2 * MARGIN) / (cell + scale)) as usize;
    let lines = wrap(&plain(message), columns);
    let shown = lines.len().min(rows);
    if shown == 0 {
        return img;
    }
    let band = (2 * MARGIN + shown as u32 * (cell + scale)).min(height);
    for y in 0..band {
        for x in 0..width {
            img.put_pixel(x, y, BAND);
        }
    }
    for (row, line) in lines.iter().take(shown).enumerate() {
        let y0 = MARGIN + row as u32 * (cell + scale);
        for (col, c) in line.chars().enumerate() {
            glyph(&mut img, c, MARGIN + col as u32 * cell, y0, scale);
        }
    }
    img
}

/// Draws `c` with its top left corner at (x0, y0); characters the font lacks as `?`.
fn glyph(img: &mut RgbaImage, c: char, x0: u32, y0: u32, scale: u32) {
    let bits = font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .or_else(|| font8x8::BOX_FONTS.get(c))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8]);
    for (dy, row) in bits.iter().enumerate() {
        for dx in 0..8 {
            // font8x8 keeps a row's leftmost pixel in its lowest bit.
            if (row >> dx) & 1 == 0 {
                continue;
            }
            for sy in 0..scale {
                for sx in 0..scale {
                    let (x, y) = (x0 + dx * scale + sx, y0 + dy as u32 * scale + sy);
                    if x < img.width() && y < img.height() {
                        img.put_pixel(x, y, TEXT);
                    }
                }
            }
        }
    }
}

/// The message without terminal escape sequences (`ESC [ … letter`) or other control
/// characters (tabs become spaces).
fn plain(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut chars = message.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\u{1b}' => {
                if chars.peek() == Some(&'[') {
                    chars.next();
                    // Parameters and intermediates, then the final letter.
                    for c in chars.by_ref() {
                        if c.is_ascii_alphabetic() || c == '~' {
                            break;
                        }
                    }
                }
            }
            '\t' => out.push_str("    "),
            '\n' => out.push('\n'),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

/// Lines of at most `columns` characters: each line of `text` cut where it is longer.
fn wrap(text: &str, columns: usize) -> Vec<String> {
    let mut lines = Vec::new();
    for line in text.trim_end().lines() {
        let chars: Vec<char> = line.trim_end().chars().collect();
        if chars.is_empty() {
            lines.push(String::new());
        }
        for piece in chars.chunks(columns.max(1)) {
            lines.push(piece.iter().collect());
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_is_drawn_on_a_band_and_the_rest_stays_clear() {
        let img = error_image("error: plant.l:3:7: expected `)`", 400, 300);
        // The band at the top, with text pixels in it; the plant below shows through.
        assert_eq!(*img.get_pixel(2, 2), BAND);
        assert_eq!(img.get_pixel(200, 250)[3], 0);
        let text = img.pixels().filter(|p| **p == TEXT).count();
        assert!(text > 100, "{text} text pixels");
        // Nothing is drawn beyond the band.
        let band = 2 * MARGIN + 9;
        assert!(
            (band..300).all(|y| (0..400).all(|x| img.get_pixel(x, y)[3] == 0)),
            "pixels below the band"
        );
    }

    #[test]
    fn colour_codes_go_and_long_lines_wrap() {
        assert_eq!(plain("\u{1b}[31merror\u{1b}[0m: x\ty"), "error: x    y");
        assert_eq!(wrap("abcdefg\n\nhi", 3), ["abc", "def", "g", "", "hi"]);
        // A window too small for one line draws nothing, and does not panic.
        let img = error_image("error", 4, 4);
        assert!(img.pixels().all(|p| p[3] == 0));
        let img = error_image(&"x".repeat(10_000), 200, 60);
        assert!(img.pixels().any(|p| *p == TEXT));
    }
}
