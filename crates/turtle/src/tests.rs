use super::*;
use sprig_lsystem::{Derivation, DeriveOptions, LSystem, LoadOptions, NoLibrary};

fn run(text: &str, settings: Settings) -> String {
    let ls = LSystem::from_source("t.l", text, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render()));
    let mut d = Derivation::with(
        &ls,
        DeriveOptions::default(),
        &NoLibrary,
        Box::new(Turtle::new(settings)),
    )
    .unwrap();
    d.run().unwrap();
    d.string().to_text().split_whitespace().collect()
}

fn close(a: DVec3, b: [f64; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-9)
}

#[test]
fn initial_frame_and_rotations() {
    let mut t = Turtle::new(Settings {
        angle: 90.0,
        ..Settings::default()
    });
    assert_eq!(t.state.left.cross(t.state.heading), t.state.up);
    let s = sprig_lsystem::ModuleString::parse_text("+F&F/F").unwrap();
    for m in s.iter() {
        t.command(&[m], 0);
    }
    // + turns H towards L: (−1, 0, 0); & pitches it towards U: (0, 0, −1).
    assert!(
        close(t.state.position, [-1.0, 0.0, -2.0]),
        "{:?}",
        t.state.position
    );
    // / rolls: H unchanged.
    assert!(close(t.state.heading, [0.0, 0.0, -1.0]));
}

#[test]
fn branches_restore_the_state_and_scale_applies_to_moves() {
    let out = run(
        "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> F [+(90) F(2) ?P(0,0,0)] @D(3) F ?P(0,0,0)\nendlsystem\n",
        Settings::default(),
    );
    assert_eq!(out, "F[+(90)F(2)?P(-2,1,0)]@D(3)F?P(0,4,0)");
}

#[test]
fn query_heading_left_up() {
    let out = run(
        "Lsystem: 1\nderivation length: 1\nAxiom: A\nA --> -(90) ?H(0,0,0) ?L(0,0,0) ?U(0,0,0)\nendlsystem\n",
        Settings::default(),
    );
    // No snapping: cos 90° in double is 6.12323e-17, as in cpfg.
    assert_eq!(
        out,
        "-(90)?H(1,6.12323e-17,0)?L(-6.12323e-17,1,0)?U(0,0,-1)"
    );
}

#[test]
fn old_tropism_bends_towards_its_direction() {
    let settings = Settings {
        old_tropism: OldTropism {
            direction: [1.0, 0.0, 0.0],
            elasticity: 0.2,
            increment: 0.0,
        },
        ..Settings::default()
    };
    let mut t = Turtle::new(settings);
    let s = sprig_lsystem::ModuleString::parse_text("FFFF").unwrap();
    for m in s.iter() {
        t.command(&[m], 0);
    }
    // The tropism points to +x, which is −L: the heading leans to +x.
    assert!(t.state.heading[0] > 0.5, "{:?}", t.state.heading);
}

#[test]
fn new_tropism_turns_by_at_most_one_radian() {
    let settings = Settings {
        movements: vec![Movement {
            torque: false,
            direction: [1.0, 0.0, 0.0],
            cos_angle: 1.0,
            sin_angle: 0.0,
            elasticity: 0.1,
            step: 0.0,
        }],
        ..Settings::default()
    };
    let mut t = Turtle::new(settings);
    let s = sprig_lsystem::ModuleString::parse_text("F").unwrap();
    t.command(&[s.iter().next().unwrap()], 0);
    // |H × V| = 0.1: H turns 0.1 rad towards +x before the move.
    assert!(
        (t.state.heading[0] - 0.1f64.sin()).abs() < 1e-12,
        "{:?}",
        t.state.heading
    );
}
