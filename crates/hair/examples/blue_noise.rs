//! How blue is point diffusion? Compares the thesis's 100×100 point-diffusion texture at
//! fill 0.1 (§7.2.1, about 1000 hair attachment points) with Bridson's Poisson-disk
//! sampling at a radius giving about as many points, and uniform random points, on the
//! measures of `sprig_hair::quality`: normalized minimum distance and the radial power
//! spectrum (mean of the lowest rings, |f| ≤ 16, and the peak with its frequency).
//!
//! `cargo run --release -p sprig-hair --example blue_noise [seed]`

use sprig_hair::quality::{MAX_FREQUENCY, normalized_min_distance, radial_power_spectrum};
use sprig_hair::{PointDiffusion, PoissonError, SplitMix64, poisson_disk};

const BINS: usize = 16;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = std::env::args().nth(1).map_or(Ok(1), |s| s.parse())?;
    let pd = PointDiffusion::with_default_size(0.1, seed)?;
    let (radius, bridson) = bridson_near(pd.count(), seed)?;
    let mut rng = SplitMix64::new(seed);
    let random: Vec<_> = (0..pd.count())
        .map(|_| [rng.next_f32(), rng.next_f32()])
        .collect();

    println!(
        "seed {seed}; spectrum in {BINS} rings of width {}",
        ring_width()
    );
    println!(
        "{:<28} {:>6} {:>8} {:>10} {:>10} {:>8}",
        "point set", "count", "norm d", "low mean", "peak", "peak |f|"
    );
    row("point diffusion 100x100 0.1", pd.points());
    row(&format!("Bridson r = {radius:.4}"), &bridson);
    row("uniform random", &random);
    println!("\nradial spectrum by ring (outer |f|):");
    print!("{:<16}", "ring");
    for b in 0..BINS {
        print!("{:>6.0}", (b + 1) as f32 * ring_width());
    }
    println!();
    for (name, pts) in [
        ("point diffusion", pd.points()),
        ("Bridson", &bridson),
        ("random", &random),
    ] {
        print!("{name:<16}");
        for p in radial_power_spectrum(pts, BINS) {
            print!("{p:>6.2}");
        }
        println!();
    }
    Ok(())
}

fn ring_width() -> f32 {
    MAX_FREQUENCY as f32 / BINS as f32
}

/// Bridson's set with about `target` points: N ≈ c/r², so r is rescaled by √(N/target)
/// a few times.
fn bridson_near(target: usize, seed: u64) -> Result<(f32, Vec<[f32; 2]>), PoissonError> {
    let mut radius = (0.7 / target as f32).sqrt();
    let mut pts = poisson_disk(radius, seed)?;
    for _ in 0..3 {
        radius *= (pts.len() as f32 / target as f32).sqrt();
        pts = poisson_disk(radius, seed)?;
    }
    Ok((radius, pts))
}

fn row(name: &str, pts: &[[f32; 2]]) {
    let s = radial_power_spectrum(pts, BINS);
    let low = s[..4].iter().sum::<f32>() / 4.0;
    let (peak_bin, peak) = s
        .iter()
        .copied()
        .enumerate()
        .fold((0, f32::MIN), |a, b| if b.1 > a.1 { b } else { a });
    println!(
        "{:<28} {:>6} {:>8.3} {:>10.3} {:>10.3} {:>8.0}",
        name,
        pts.len(),
        normalized_min_distance(pts),
        low,
        peak,
        (peak_bin as f32 + 0.5) * ring_width()
    );
}
