//! Grows a pattern on an ovate blade and writes its textures and a picture of it:
//! `cargo run -p sprig-venation --release --example textures -- [DIR] [open|closed] [SIZE]`
//! (default /tmp/vtex, open, 1024). DIR gets mask.png, color.png, bump.png,
//! specular.png, blade.png and graph.json.

use sprig_venation::{
    Blade, Pattern, TextureParams, VenationParams, blade_picture, grow, rasterize,
};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "/tmp/vtex".into()));
    let pattern = match args.next().as_deref() {
        Some("closed") => Pattern::Closed,
        _ => Pattern::Open,
    };
    let size: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1024);
    let blade = Blade::from_fn(1.0, 65, |v| {
        0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
    })?;
    let vp = VenationParams {
        pattern,
        step: 0.002,
        kill_distance: 0.004,
        birth_distance_sources: 0.02,
        birth_distance_veins: 0.02,
        influence_radius: 0.04,
        darts_per_step: 200,
        ..VenationParams::default()
    };
    let t0 = Instant::now();
    let v = grow(&blade, &vp)?;
    eprintln!("{} nodes in {:.2?}", v.nodes.len(), t0.elapsed());
    let tp = TextureParams {
        width: size,
        height: size,
        ..TextureParams::default()
    };
    let t0 = Instant::now();
    let tex = rasterize(&v, &blade, &tp)?;
    eprintln!("{size}² textures in {:.2?}", t0.elapsed());
    tex.write_pngs(&dir)?;
    blade_picture(&v, &blade, size).save(dir.join("blade.png"))?;
    v.write_graph_json(std::fs::File::create(dir.join("graph.json"))?)?;
    eprintln!("wrote {}", dir.display());
    Ok(())
}
