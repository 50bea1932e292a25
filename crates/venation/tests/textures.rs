//! The checks of issue 12 item 2 (textures, thesis Appendix A automated): coverage that
//! integrates to the vein's width, troughs that deepen with the vein, one output on any
//! thread count, sizes checked, PNGs of the right kinds.

use sprig_venation::{
    Blade, Pattern, TextureParams, VeinTextures, Venation, VenationError, VenationParams,
    blade_picture, grow, rasterize,
};

/// A rectangular blade, 0.5 across and 1 long, so every row has the same pixel width.
fn strip() -> Blade {
    Blade::new(vec![0.5, 0.5], 1.0).unwrap()
}

/// Straight veins along the blade, each (x, width), from base to tip.
fn straight_veins(veins: &[(f32, f32)]) -> Venation {
    let mut nodes = Vec::new();
    let mut edges = Vec::new();
    for &(x, w) in veins {
        let a = nodes.len() as u32;
        nodes.push([x, 0.0, w]);
        nodes.push([x, 1.0, w]);
        edges.push((a, a + 1));
    }
    Venation {
        nodes,
        edges,
        root: 0,
    }
}

fn params(width: u32, height: u32) -> TextureParams {
    TextureParams {
        width,
        height,
        ..TextureParams::default()
    }
}

fn row(t: &VeinTextures, map: &[f32], j: u32) -> Vec<f32> {
    let w = t.width as usize;
    map[j as usize * w..(j as usize + 1) * w].to_vec()
}

/// The column of blade point x on the strip.
fn column(x: f32, width: u32) -> usize {
    ((x / 0.5 + 0.5) * width as f32) as usize
}

#[test]
fn a_vein_covers_its_centre_and_its_width() {
    let w = 0.02; // 8 pixels of 0.0025
    let t = rasterize(&straight_veins(&[(0.0, w)]), &strip(), &params(200, 100)).unwrap();
    let m = row(&t, &t.mask, 50);
    assert!(m[99] > 0.99 && m[100] > 0.99, "{} {}", m[99], m[100]);
    assert_eq!(m[0], 0.0);
    assert_eq!(m[150], 0.0);
    let covered: f32 = m.iter().sum::<f32>() * 0.5 / 200.0;
    assert!((covered - w).abs() < 0.05 * w, "{covered} vs {w}");
}

#[test]
fn a_vein_thinner_than_a_pixel_keeps_its_width() {
    let w = 0.001; // 0.4 of a pixel
    let t = rasterize(&straight_veins(&[(0.0013, w)]), &strip(), &params(200, 100)).unwrap();
    let m = row(&t, &t.mask, 50);
    let covered: f32 = m.iter().sum::<f32>() * 0.5 / 200.0;
    assert!((covered - w).abs() < 0.05 * w, "{covered} vs {w}");
    let peak = m.iter().copied().fold(0.0, f32::max);
    assert!(
        peak > 0.2 && peak < 0.5,
        "a partial pixel, not a full one: {peak}"
    );
}

#[test]
fn thicker_veins_dig_deeper_troughs_and_the_blade_stays_flat() {
    let veins = straight_veins(&[(-0.1, 0.02), (0.1, 0.004)]);
    let t = rasterize(&veins, &strip(), &params(400, 100)).unwrap();
    let b = row(&t, &t.bump, 50);
    let (thick, thin) = (b[column(-0.1, 400)], b[column(0.1, 400)]);
    assert!(thick < 0.1, "the thickest vein reaches the bottom: {thick}");
    assert!(thick < thin && thin < 0.9, "{thick} {thin}");
    assert_eq!(b[column(0.0, 400)], 1.0);
    assert_eq!(b[column(0.22, 400)], 1.0);
    // The thick vein's trough is wider: still below 1 at 2.5 widths from its centre,
    // where the thin one's (at 0.0125 of 0.004 · 3 = 0.012) has ended.
    assert!(b[column(-0.1 + 0.05, 400)] < 1.0);
    assert!(b[column(0.1 + 0.0125, 400)] > 0.999);
    // Specular: lowered on the veins, 1 elsewhere.
    let s = row(&t, &t.specular, 50);
    assert!((s[column(-0.1, 400)] - 0.4).abs() < 1e-3);
    assert_eq!(s[column(0.0, 400)], 1.0);
}

#[test]
fn loop_edges_are_drawn() {
    // A V of two tree edges and a loop edge across its top.
    let v = Venation {
        nodes: vec![[0.0, 0.1, 0.02], [-0.2, 0.9, 0.02], [0.2, 0.9, 0.02]],
        edges: vec![(0, 1), (0, 2), (1, 2)],
        root: 0,
    };
    let t = rasterize(&v, &strip(), &params(200, 200)).unwrap();
    // Blade point (0, 0.9): v = 0.9, row 200·0.1 − ½ ≈ 19.5 → rows 19 and 20 straddle it.
    let m = row(&t, &t.mask, 20);
    assert!(m[100] > 0.5, "{}", m[100]);
}

fn small_pattern(pattern: Pattern) -> (Venation, Blade) {
    let blade = Blade::from_fn(1.0, 33, |v| {
        0.6 * (std::f32::consts::PI * v.powf(0.8)).sin().max(0.0)
    })
    .unwrap();
    let p = VenationParams {
        pattern,
        ..VenationParams::default()
    };
    (grow(&blade, &p).unwrap(), blade)
}

#[test]
fn same_textures_on_one_and_two_threads() {
    let (v, blade) = small_pattern(Pattern::Closed);
    let p = params(160, 192);
    let on = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| rasterize(&v, &blade, &p).unwrap())
    };
    let one = on(1);
    assert_eq!(one, on(2));
    assert_eq!(one, on(3));
}

#[test]
fn a_grown_pattern_looks_like_a_leaf() {
    let (v, blade) = small_pattern(Pattern::Open);
    let t = rasterize(&v, &blade, &params(192, 256)).unwrap();
    let n = t.mask.len() as f32;
    let max = t.mask.iter().copied().fold(0.0, f32::max);
    assert!(max > 0.99, "the midrib is covered: {max}");
    let veined = t.mask.iter().filter(|&&m| m > 0.1).count() as f32 / n;
    assert!(
        veined > 0.02 && veined < 0.6,
        "veins, not all vein: {veined}"
    );
    let low = t.bump.iter().copied().fold(1.0, f32::min);
    assert!(low < 0.2, "{low}");
    assert!(t.color.iter().flatten().all(|c| c.is_finite()));
    // Greenish: on average green over red over blue.
    let mean: Vec<f32> = (0..3)
        .map(|k| t.color.iter().map(|c| c[k]).sum::<f32>() / n)
        .collect();
    assert!(mean[1] > mean[0] && mean[0] > mean[2], "{mean:?}");
    // The clouds vary the blade colour.
    let greens: Vec<f32> = t
        .color
        .iter()
        .zip(&t.mask)
        .filter(|(_, m)| **m == 0.0)
        .map(|(c, _)| c[1])
        .collect();
    let (lo, hi) = greens
        .iter()
        .fold((1.0f32, 0.0f32), |(l, h), &g| (l.min(g), h.max(g)));
    assert!(hi - lo > 0.05, "{lo} {hi}");
}

#[test]
fn other_seed_other_clouds_same_veins() {
    let (v, blade) = small_pattern(Pattern::Open);
    let a = rasterize(&v, &blade, &params(64, 64)).unwrap();
    let b = rasterize(
        &v,
        &blade,
        &TextureParams {
            seed: 2,
            ..params(64, 64)
        },
    )
    .unwrap();
    assert_eq!(a.mask, b.mask);
    assert_ne!(a.color, b.color);
}

#[test]
fn rows_without_width_have_no_veins_and_no_nans() {
    // The blade pinches to nothing over v ∈ [⅓, ⅔].
    let blade = Blade::new(vec![0.5, 0.0, 0.0, 0.5], 1.0).unwrap();
    let t = rasterize(&straight_veins(&[(0.0, 0.02)]), &blade, &params(50, 60)).unwrap();
    assert!(t.mask.iter().chain(&t.bump).all(|x| x.is_finite()));
    assert!(row(&t, &t.mask, 30).iter().all(|&m| m == 0.0));
    assert!(row(&t, &t.mask, 5).iter().any(|&m| m > 0.5));
}

fn out_of_range_name(e: VenationError) -> &'static str {
    match e {
        VenationError::OutOfRange { name, .. } => name,
        e => panic!("{e}"),
    }
}

#[test]
fn bad_parameters_name_themselves() {
    let v = straight_veins(&[(0.0, 0.01)]);
    let cases: [(TextureParams, &str); 7] = [
        (params(0, 10), "width"),
        (params(10, 0), "height"),
        (params(16385, 10), "width"),
        (params(10, 1 << 20), "height"),
        (
            TextureParams {
                noise_scale: 0.0,
                ..params(8, 8)
            },
            "noise_scale",
        ),
        (
            TextureParams {
                vein_color: [0.5, 1.5, 0.5],
                ..params(8, 8)
            },
            "vein_color",
        ),
        (
            TextureParams {
                vein_specular: f32::NAN,
                ..params(8, 8)
            },
            "vein_specular",
        ),
    ];
    for (p, name) in cases {
        assert_eq!(out_of_range_name(p.validate().unwrap_err()), name);
        let e = rasterize(&v, &strip(), &p).unwrap_err();
        assert_eq!(out_of_range_name(e), name);
    }
    assert!(TextureParams::default().validate().is_ok());
    let bad = Venation {
        edges: vec![(0, 5)],
        ..v
    };
    assert_eq!(
        out_of_range_name(rasterize(&bad, &strip(), &params(8, 8)).unwrap_err()),
        "venation.edges"
    );
}

fn scratch_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sprig-vtex-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn write_pngs_writes_four_maps_of_the_right_kinds() {
    let (v, blade) = small_pattern(Pattern::Open);
    let t = rasterize(&v, &blade, &params(48, 80)).unwrap();
    let dir = scratch_dir("pngs");
    t.write_pngs(&dir).unwrap();
    for (name, color) in [
        ("mask", image::ColorType::L8),
        ("color", image::ColorType::Rgb8),
        ("bump", image::ColorType::L16),
        ("specular", image::ColorType::L8),
    ] {
        let img = image::open(dir.join(format!("{name}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (48, 80), "{name}");
        assert_eq!(img.color(), color, "{name}");
    }
    // The bump map keeps its 16 bits: the deepest trough reads back as written.
    let bump = image::open(dir.join("bump.png")).unwrap().into_luma16();
    let low = t.bump.iter().copied().fold(1.0, f32::min);
    let read = bump.pixels().map(|p| p.0[0]).min().unwrap();
    assert_eq!(read, (low * 65535.0).round() as u16);
    // No temporary files are left.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["bump.png", "color.png", "mask.png", "specular.png"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn write_pngs_names_the_file_and_leaves_no_half_set() {
    let t = VeinTextures {
        width: 4,
        height: 4,
        mask: vec![0.0; 16],
        color: vec![[0.0; 3]; 16],
        bump: vec![1.0; 3], // wrong size
        specular: vec![1.0; 16],
    };
    let dir = scratch_dir("bad");
    let e = t.write_pngs(&dir).unwrap_err();
    assert!(e.to_string().contains("bump.png"), "{e}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn blade_picture_has_the_blades_aspect_and_dark_veins() {
    let v = straight_veins(&[(0.0, 0.02)]);
    let img = blade_picture(&v, &strip(), 200);
    assert_eq!((img.width(), img.height()), (100, 200));
    let centre = img.get_pixel(50, 100).0;
    let blade = img.get_pixel(25, 100).0;
    assert!(centre[1] < 80, "vein dark: {centre:?}");
    assert!(blade[1] > 200, "blade light: {blade:?}");
    // An ovate blade: white paper in the corners beside its narrow tip.
    let (v, ovate) = small_pattern(Pattern::Open);
    let img = blade_picture(&v, &ovate, 100);
    assert_eq!((img.width(), img.height()), (60, 100));
    assert_eq!(img.get_pixel(0, 0).0, [255, 255, 255]);
}

/// A thick vein's trough, wide enough at this resolution to be sampled on a lattice
/// and interpolated, keeps the documented profile: 1 − depth·(1 − (d/R)²)², R = 3w.
#[test]
fn a_wide_trough_keeps_its_profile() {
    let w = 0.02;
    let t = rasterize(&straight_veins(&[(0.0, w)]), &strip(), &params(1000, 1000)).unwrap();
    let b = row(&t, &t.bump, 500);
    let r = 3.0 * w;
    let mut worst = 0.0f32;
    for (i, &h) in b.iter().enumerate() {
        let d = ((i as f32 + 0.5) / 1000.0 - 0.5) * 0.5;
        let u = (1.0 - (d / r).powi(2)).max(0.0);
        worst = worst.max((h - (1.0 - u * u)).abs());
    }
    assert!(worst < 0.02, "{worst}");
}

/// Fuzzing `read_venation` (artifacts `timeout-b53babd7` and `timeout-7086b97b`: width
/// functions reaching 30 and 500 000 on a blade 1 long) found 16 × 16 textures taking
/// seconds: the mottling sampled its noise on a lattice fitted to the noise's scale over
/// the whole blade, eight million values for 256 pixels. The lattice now has at most a
/// few samples a pixel; the textures still come out whole and in range.
#[test]
fn a_small_texture_of_a_wide_blade_samples_little_noise() {
    for width in [30.0, 5e5] {
        small_texture_of(width);
    }
}

fn small_texture_of(width: f32) {
    let blade = Blade::new(vec![0.06, width, width, 0.2], 1.0).unwrap();
    let veins = straight_veins(&[(0.0, 0.02)]);
    let t = rasterize(&veins, &blade, &params(16, 16)).unwrap();
    assert_eq!(t.color.len(), 256);
    assert!(
        t.color.iter().flatten().all(|c| (0.0..=1.0).contains(c)),
        "colours in range"
    );
    // Mottled: the pixels are not all one colour.
    let first = t.color[0];
    assert!(t.color.iter().any(|c| *c != first));
}
