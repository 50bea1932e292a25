//! The backlit halo of hairs (issue 13's check on the Nankin cherry, thesis Fig. 7.7):
//! the mean luminance of a band around the leaves' silhouettes, with hairs against
//! without. Leaves are the green pixels of the render without hairs; the band is every
//! pixel within `BAND` pixels of their outline, inside or out.
//!
//! `cargo run --release -p sprig-cli --example halo -- WITH.png WITHOUT.png`

const BAND: i64 = 3;

fn linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn luminance(p: &image::Rgb<u8>) -> f64 {
    0.2126 * linear(p.0[0]) + 0.7152 * linear(p.0[1]) + 0.0722 * linear(p.0[2])
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [with, without] = args.as_slice() else {
        return Err("usage: halo WITH.png WITHOUT.png".into());
    };
    let open = |p: &str| {
        image::open(p)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("{p}: {e}"))
    };
    let (a, b) = (open(with)?, open(without)?);
    if a.dimensions() != b.dimensions() {
        return Err("the two images differ in size".into());
    }
    let (w, h) = (b.width() as i64, b.height() as i64);
    let leaf = |x: i64, y: i64| {
        let p = b.get_pixel(x as u32, y as u32).0;
        let (r, g) = (p[0] as f64, p[1] as f64);
        g > 40.0 && g > 1.25 * r
    };
    let mut band = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let inside = leaf(x, y);
            let edge = (-BAND..=BAND).any(|dy| {
                (-BAND..=BAND).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    u >= 0
                        && v >= 0
                        && u < w
                        && v < h
                        && dx * dx + dy * dy <= BAND * BAND
                        && leaf(u, v) != inside
                })
            });
            if edge {
                band.push((x as u32, y as u32));
            }
        }
    }
    if band.is_empty() {
        return Err("no leaf outline found in the image without hairs".into());
    }
    let mean = |img: &image::RgbImage| {
        band.iter()
            .map(|&(x, y)| luminance(img.get_pixel(x, y)))
            .sum::<f64>()
            / band.len() as f64
    };
    let (lw, lo) = (mean(&a), mean(&b));
    println!(
        "{} band pixels: mean luminance {lw:.4} with hairs, {lo:.4} without: ratio {:.2}",
        band.len(),
        lw / lo
    );
    Ok(())
}
