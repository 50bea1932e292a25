//! Template hairs from small L-systems (thesis §7.2.2, Fig. 7.3): the turtle's path,
//! base first, as the vertices of a hair axis, with the line width relative to the
//! first as each vertex's radius scale (App. B, Fig. B.1).

use crate::Turtle;
use glam::DVec3;
use sprig_lsystem::{Interpreter, Module};

/// Records where the turtle goes: every move on the main axis (branches are left out: a
/// hair is one axis).
#[derive(Debug, Clone)]
pub struct HairPath {
    pub turtle: Turtle,
    /// Position and line width after each move, the start of the first first.
    pub points: Vec<(DVec3, f32)>,
    depth: usize,
    /// Moves inside branches, which the path leaves out.
    pub branch_moves: usize,
    /// Commands left out for a NaN or infinite parameter.
    pub non_finite: usize,
}

impl HairPath {
    pub fn new(turtle: Turtle) -> Self {
        HairPath {
            turtle,
            points: Vec::new(),
            depth: 0,
            branch_moves: 0,
            non_finite: 0,
        }
    }

    /// The axis vertices and radius scales (widths over the first non-zero width).
    pub fn axis(&self) -> (Vec<[f32; 3]>, Vec<f32>) {
        let base = self
            .points
            .iter()
            .map(|p| p.1)
            .find(|&w| w > 0.0)
            .unwrap_or(1.0);
        self.points
            .iter()
            .map(|(p, w)| (p.as_vec3().to_array(), (w / base).max(0.0)))
            .unzip()
    }

    fn record(&mut self) {
        let s = &self.turtle.state;
        self.points.push((s.position, s.width));
    }
}

impl Interpreter for HairPath {
    fn begin(&mut self) {
        self.turtle.begin();
        self.points.clear();
        self.depth = 0;
        self.branch_moves = 0;
        self.non_finite = 0;
    }

    fn command(&mut self, modules: &[Module<'_>], origin: u32) {
        let Some(m) = modules.first() else {
            return;
        };
        if crate::has_non_finite(modules) {
            self.non_finite += 1;
            return;
        }
        let moves = matches!(m.symbol, b'F' | b'f' | b'G' | b'g');
        // The base: where the first move starts, with the width it starts with.
        if moves && self.depth == 0 && self.points.is_empty() {
            self.record();
        }
        self.turtle.command(modules, origin);
        match m.symbol {
            b'[' => self.depth += 1,
            b']' => self.depth = self.depth.saturating_sub(1),
            b'F' | b'f' | b'G' | b'g' if self.depth == 0 => self.record(),
            b'F' | b'f' | b'G' | b'g' => self.branch_moves += 1,
            _ => {}
        }
    }

    fn query(&mut self, letter: u8) -> Option<[f64; 4]> {
        self.turtle.query(letter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Settings;
    use sprig_lsystem::{DeriveOptions, LSystem, LoadOptions};

    #[test]
    fn a_hair_lsystem_becomes_its_turtle_path() {
        let text = "Lsystem: 1\nderivation length: 1\nAxiom: !(2) A\nA --> F(0.5) &(90) !(1) F(0.25) [ F(9) ] F(0.25)\nendlsystem\n";
        let ls = LSystem::from_source("h.l", text, &LoadOptions::default()).unwrap();
        let mut d = ls.derive(DeriveOptions::default()).unwrap();
        d.run().unwrap();
        let mut p = HairPath::new(Turtle::new(Settings::default()));
        d.interpret(&mut p).unwrap();
        let (v, r) = p.axis();
        assert_eq!(v.len(), 4, "{v:?}");
        assert_eq!(p.branch_moves, 1);
        assert!((glam::Vec3::from(v[1]) - glam::Vec3::new(0.0, 0.5, 0.0)).length() < 1e-6);
        // Pitched down by 90°: the next steps leave the y axis at height 0.5.
        assert!(
            (v[3][1] - 0.5).abs() < 1e-6
                && (glam::Vec3::from(v[3]) - glam::Vec3::from(v[1])).length() > 0.49
        );
        assert_eq!(r, [1.0, 1.0, 0.5, 0.5]);
    }
}
