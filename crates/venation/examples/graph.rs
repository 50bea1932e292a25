//! Grows a pattern on an ovate blade of length 1 and writes its graph.json:
//! `cargo run -p sprig-venation --example graph -- [open|closed] [seed] [kill_distance] [step]
//! [birth_distance] [darts_per_step] [steps] > graph.json`.

use sprig_venation::{Blade, Pattern, VenationParams, grow};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let pattern = match args.get(1).map(String::as_str) {
        Some("closed") => Pattern::Closed,
        _ => Pattern::Open,
    };
    let mut p = VenationParams {
        pattern,
        ..VenationParams::default()
    };
    if let Some(s) = args.get(2) {
        p.seed = s.parse().expect("seed");
    }
    if let Some(s) = args.get(3) {
        p.kill_distance = s.parse().expect("kill distance");
    }
    // Optional: step, birth distance (both kinds), darts per step, steps.
    if let Some(s) = args.get(4) {
        p.step = s.parse().expect("step");
    }
    if let Some(s) = args.get(5) {
        p.birth_distance_sources = s.parse().expect("birth distance");
        p.birth_distance_veins = p.birth_distance_sources;
        p.influence_radius = 2.0 * p.birth_distance_sources;
    }
    if let Some(s) = args.get(6) {
        p.darts_per_step = s.parse().expect("darts per step");
    }
    if let Some(s) = args.get(7) {
        p.steps = s.parse().expect("steps");
    }
    let t = std::time::Instant::now();
    let blade = Blade::from_fn(1.0, 33, |v| {
        0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
    })
    .unwrap();
    let v = grow(&blade, &p).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{:?}: {} nodes, {} edges, {} loops",
        t.elapsed(),
        v.nodes.len(),
        v.edges.len(),
        v.loop_edges().len()
    );
    v.write_graph_json(std::io::stdout().lock()).unwrap();
}
