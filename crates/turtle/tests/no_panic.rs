//! Any module string, with any parameters (huge, tiny, negative values), becomes a scene
//! without a panic, and the scene draws and exports.

use proptest::prelude::*;
use sprig_lsystem::{Derivation, DeriveOptions, LSystem, LoadOptions};
use sprig_scene::LineStyle;
use sprig_turtle::{GeometrySettings, SceneBuilder, Settings, Turtle};

const MODULES: &[&str] = &[
    "F", "f", "G", "g", "+", "-", "&", "^", "/", "\\", "|", "[", "]", ";", ",", "#", "!", "@;",
    "@,", "@o", "@c", "@O", "@v", "@Gs", "@Gc", "@Ge", "@Gt", "@Gr", "@#", "@!", "@Tx", "{", "}",
    ".", "~s", "@M", "@R", "@D", "@Di", "@Dd", "%",
];

const VALUES: &[&str] = &[
    "0", "1", "-1", "2.5", "1e30", "-1e30", "1e-30", "90", "400", "3", "0.5",
];

fn module() -> impl Strategy<Value = String> {
    (
        0..MODULES.len(),
        proptest::collection::vec(0..VALUES.len(), 0..5),
    )
        .prop_map(|(m, ps)| {
            let params: Vec<&str> = ps.iter().map(|&p| VALUES[p]).collect();
            if params.is_empty() {
                MODULES[m].to_string()
            } else {
                format!("{}({})", MODULES[m], params.join(","))
            }
        })
}

fn build(axiom: &str, style: LineStyle, twist: bool) {
    let text = format!("Lsystem: 1\nderivation length: 0\nAxiom: {axiom}\nendlsystem\n");
    let Ok(ls) = LSystem::from_source("t.l", &text, &LoadOptions::default()) else {
        return;
    };
    let mut d = Derivation::new(&ls, DeriveOptions::default()).expect("derivation starts");
    let geometry = GeometrySettings {
        line_style: style,
        twist,
        ..GeometrySettings::default()
    };
    let mut b = SceneBuilder::new(Turtle::new(Settings::default()), geometry);
    d.interpret(&mut b).expect("interpretation runs");
    let s = b.into_scene();
    let _ = s.bounds();
    let _ = s.triangle_count();
    // And the scene draws and exports.
    let opts = sprig_preview::Options {
        width: 16,
        height: 16,
        supersample: 1,
        ..Default::default()
    };
    let _ = sprig_preview::render(&s, &opts);
    let (mut a, mut b) = (std::io::sink(), std::io::sink());
    sprig_export::write_obj(&s, &Default::default(), &mut a, &mut b).expect("OBJ to a sink");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]
    #[test]
    fn any_string_builds_a_scene(
        ms in proptest::collection::vec(module(), 0..60),
        style in 0..3usize,
        twist: bool,
    ) {
        let style = [LineStyle::Pixel, LineStyle::Polygon, LineStyle::Cylinder][style];
        build(&ms.concat(), style, twist);
    }
}

#[test]
fn degenerate_cylinders() {
    for axiom in [
        "@Gs@Ge",
        "@Gc@Gc@Gc",
        "!(0)@Gsf(1)@Ge(0)",
        "@!(1e30)@Gsf@Ge",
        "@Gsf(1e30)@Gc(1e30)",
        "{(3)f.f.f.f}(3)",
        "{(4)f.f.f.f.}(4)",
        "{f}{.}",
        "@Gr(1,1,1,1)@Gt(0,0)@Gsf@Gc(3)",
        "[@Gsf]]]f@Ge",
    ] {
        build(axiom, LineStyle::Cylinder, false);
        build(axiom, LineStyle::Cylinder, true);
    }
}
