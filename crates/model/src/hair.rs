//! `sprig hair-template`: a template hair from a small L-system (thesis §7.2.2, Fig.
//! 7.3), its turtle path as a hair axis (App. B, Fig. B.1).

use crate::Model;
use sprig_companion::HairAxis;
use sprig_lsystem::{DeriveOptions, Error};
use sprig_turtle::Turtle;
use sprig_turtle::hair_path::HairPath;

/// The hair a model's L-system draws, and how many moves inside branches it left out.
pub struct HairTemplateOutcome {
    pub axis: HairAxis,
    pub branch_moves: usize,
    /// Commands left out for a NaN or infinite parameter.
    pub non_finite: usize,
}

impl Model {
    /// Derives the model and records the turtle's path along its main axis (moves in
    /// branches are left out); the base is where the first move starts.
    pub fn hair_template(&self, options: DeriveOptions) -> Result<HairTemplateOutcome, Error> {
        let mut d = self.derivation(options)?;
        d.run()?;
        let mut path = HairPath::new(Turtle::new(self.turtle.clone()));
        d.interpret(&mut path)?;
        let (vertices, radius_scales) = path.axis();
        if vertices.len() < 2 {
            return Err(Error::plain(
                "the L-system draws no hair: its turtle makes no move (F, f, G or g) outside branches",
            ));
        }
        if vertices.len() > sprig_companion::hair::MAX_HAIR_VERTICES {
            return Err(Error::plain(format!(
                "the hair has {} vertices; a hair axis holds at most {}",
                vertices.len(),
                sprig_companion::hair::MAX_HAIR_VERTICES
            )));
        }
        Ok(HairTemplateOutcome {
            axis: HairAxis {
                vertices,
                radius_scales,
            },
            branch_moves: path.branch_moves,
            non_finite: path.non_finite,
        })
    }
}
