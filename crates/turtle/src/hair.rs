//! The hair modules of thesis Table 7.1 and App. B as turtle state: `@Hf @Hb @He (bool)`
//! turn hairs on at the front, back and edges of generalized cylinders; `@Hd @Hl @Hr @Hi
//! @Ht @Hw (value, {rng, fun, loc})` set density, length, radius, incline, twist and wrap;
//! `@Hp(P1…Pn, {loc})` the templates' placement probabilities; `@Hm` takes the last
//! material module's material for the hairs. The state is saved by `[` with the rest of
//! the turtle's, and the generalized-cylinder builder reads it at every segment (§7.3).

/// Where on a generalized cylinder a hair grows (App. B's `loc`: 0, 1, 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HairSite {
    Front = 0,
    Back = 1,
    Edge = 2,
}

impl HairSite {
    pub const ALL: [HairSite; 3] = [HairSite::Front, HairSite::Back, HairSite::Edge];

    fn from_loc(loc: f32) -> Result<HairSite, String> {
        match loc {
            0.0 => Ok(HairSite::Front),
            1.0 => Ok(HairSite::Back),
            2.0 => Ok(HairSite::Edge),
            _ => Err(format!(
                "the location {loc} is not 0 (front), 1 (back) or 2 (edge)"
            )),
        }
    }
}

/// A hair property (thesis §7.3): its value, a random offset within ±`rng` per hair, and
/// the index of a view-file `function:` modulating it around the girth (0: none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairProperty {
    pub value: f32,
    pub rng: f32,
    pub function: u16,
}

impl HairProperty {
    const fn constant(value: f32) -> Self {
        HairProperty {
            value,
            rng: 0.0,
            function: 0,
        }
    }
}

/// The properties of hairs at one site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HairProperties {
    /// Hairs per unit of surface area (App. B: 1 gives one hair on a cylinder of width
    /// and circumference 1).
    pub density: HairProperty,
    /// Scales the template's vertices.
    pub length: HairProperty,
    /// Multiplies each vertex's radius scale.
    pub radius: HairProperty,
    /// Degrees about the incline axis n × h.
    pub incline: HairProperty,
    /// Degrees about the hair's own direction.
    pub twist: HairProperty,
    /// Degrees about the wrapping axis n × (n × h).
    pub wrap: HairProperty,
}

impl Default for HairProperties {
    fn default() -> Self {
        HairProperties {
            density: HairProperty::constant(1.0),
            length: HairProperty::constant(1.0),
            radius: HairProperty::constant(0.01),
            incline: HairProperty::constant(0.0),
            twist: HairProperty::constant(0.0),
            wrap: HairProperty::constant(0.0),
        }
    }
}

/// Templates whose probabilities `@Hp` can set; more are drawn with the view file's.
pub const MAX_HAIR_TEMPLATES: usize = 16;

/// Placement probabilities set by `@Hp`, as given (normalized where hairs are placed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probabilities {
    pub values: [f32; MAX_HAIR_TEMPLATES],
    pub count: u8,
}

impl Probabilities {
    pub fn as_slice(&self) -> &[f32] {
        &self.values[..self.count as usize]
    }
}

/// Everything the hair modules set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HairState {
    /// Hairs on at the front, back, edges.
    pub on: [bool; 3],
    /// Per site, indexed by `HairSite as usize`.
    pub properties: [HairProperties; 3],
    /// Per site; `None`: the view file's `hair:` probabilities.
    pub probabilities: [Option<Probabilities>; 3],
    /// The hairs' material (`@Hm`): a root node of the scene's material library.
    pub material: Option<u32>,
}

impl HairState {
    /// Applies `@H<letter>(params…)`; `templates` is the number of the view file's
    /// `hair:` templates, `material` the last material module's. A module that cannot
    /// apply, or applies by a rule the user may not expect, says why (the state keeps
    /// what could be applied).
    pub fn apply(
        &mut self,
        letter: u8,
        params: &[f32],
        templates: usize,
        material: Option<u32>,
    ) -> Result<(), String> {
        let switch = |on: &mut bool| match params.first() {
            Some(&b) => *on = b != 0.0,
            None => *on = true,
        };
        match letter {
            b'f' => switch(&mut self.on[HairSite::Front as usize]),
            b'b' => switch(&mut self.on[HairSite::Back as usize]),
            b'e' => switch(&mut self.on[HairSite::Edge as usize]),
            b'm' => self.material = material,
            b'p' => return self.probabilities(params, templates),
            b'd' | b'l' | b'r' | b'i' | b't' | b'w' => return self.property(letter, params),
            _ => {
                return Err(format!(
                    "`@H{}` is not a hair module (Table 7.1: @Hf @Hb @He @Hd @Hl @Hr @Hi @Ht @Hw @Hp @Hm)",
                    letter as char
                ));
            }
        }
        Ok(())
    }

    /// `@Hd @Hl @Hr @Hi @Ht @Hw (value, {rng, fun, loc})`.
    fn property(&mut self, letter: u8, params: &[f32]) -> Result<(), String> {
        let name = format!("@H{}", letter as char);
        let Some(&value) = params.first() else {
            return Err(format!("`{name}` needs a value"));
        };
        if !value.is_finite() {
            return Err(format!("`{name}({value})`: the value is not a number"));
        }
        if matches!(letter, b'd' | b'l' | b'r') && value < 0.0 {
            return Err(format!(
                "`{name}({value})`: a {} cannot be negative",
                match letter {
                    b'd' => "density",
                    b'l' => "length",
                    _ => "radius",
                }
            ));
        }
        let rng = params.get(1).copied().unwrap_or(0.0);
        if !(rng.is_finite() && rng >= 0.0) {
            return Err(format!(
                "`{name}`: the random range {rng} must be 0 or more"
            ));
        }
        let function = params.get(2).copied().unwrap_or(0.0);
        if !(function >= 0.0 && function <= u16::MAX as f32 && function.fract() == 0.0) {
            return Err(format!(
                "`{name}`: the function index {function} is not a view-file function's (1, 2, …; 0: none)"
            ));
        }
        let sites = match params.get(3) {
            Some(&loc) => vec![HairSite::from_loc(loc).map_err(|e| format!("`{name}`: {e}"))?],
            None => HairSite::ALL.to_vec(),
        };
        let p = HairProperty {
            value,
            rng,
            function: function as u16,
        };
        for site in sites {
            let props = &mut self.properties[site as usize];
            *match letter {
                b'd' => &mut props.density,
                b'l' => &mut props.length,
                b'r' => &mut props.radius,
                b'i' => &mut props.incline,
                b't' => &mut props.twist,
                _ => &mut props.wrap,
            } = p;
        }
        if params.len() > 4 {
            return Err(format!(
                "`{name}` takes (value, rng, fun, loc); the {} values after them are ignored",
                params.len() - 4
            ));
        }
        Ok(())
    }

    /// `@Hp(P1…Pn, {loc})`: with n templates, n + 1 values end with the location; any
    /// other count is taken as probabilities for the first templates (a warning says so).
    fn probabilities(&mut self, params: &[f32], templates: usize) -> Result<(), String> {
        if let Some(p) = params.iter().find(|p| !(p.is_finite() && **p >= 0.0)) {
            return Err(format!("`@Hp`: the probability {p} must be 0 or more"));
        }
        let (probs, sites, note) = if templates > 0 && params.len() == templates + 1 {
            let loc = params[templates];
            let site = HairSite::from_loc(loc).map_err(|e| format!("`@Hp`: {e}"))?;
            (&params[..templates], vec![site], None)
        } else {
            let note = (params.len() != templates).then(|| {
                format!(
                    "`@Hp` has {} values for {templates} hair templates (the view file's `hair:`): they are taken as the first templates' probabilities, the others get 0, at every location",
                    params.len()
                )
            });
            (params, HairSite::ALL.to_vec(), note)
        };
        let mut values = [0.0; MAX_HAIR_TEMPLATES];
        let count = probs.len().min(MAX_HAIR_TEMPLATES);
        values[..count].copy_from_slice(&probs[..count]);
        let set = Probabilities {
            values,
            count: count as u8,
        };
        for site in sites {
            self.probabilities[site as usize] = Some(set);
        }
        match note {
            Some(n) => Err(n),
            None if probs.len() > MAX_HAIR_TEMPLATES => Err(format!(
                "`@Hp` sets at most {MAX_HAIR_TEMPLATES} templates' probabilities; the rest keep the view file's"
            )),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_and_properties_per_location() {
        let mut h = HairState::default();
        h.apply(b'f', &[1.0], 2, None).unwrap();
        h.apply(b'e', &[1.0], 2, None).unwrap();
        h.apply(b'e', &[0.0], 2, None).unwrap();
        assert_eq!(h.on, [true, false, false]);
        // All locations, then the edge alone.
        h.apply(b'l', &[0.4, 0.1], 2, None).unwrap();
        h.apply(b'l', &[0.9, 0.0, 3.0, 2.0], 2, None).unwrap();
        assert_eq!(h.properties[0].length.value, 0.4);
        assert_eq!(h.properties[0].length.rng, 0.1);
        assert_eq!(h.properties[1].length.value, 0.4);
        assert_eq!(h.properties[2].length.value, 0.9);
        assert_eq!(h.properties[2].length.function, 3);
        h.apply(b'm', &[], 2, Some(7)).unwrap();
        assert_eq!(h.material, Some(7));
    }

    #[test]
    fn probabilities_with_and_without_a_location() {
        let mut h = HairState::default();
        h.apply(b'p', &[0.25, 0.75], 2, None).unwrap();
        assert!(
            h.probabilities
                .iter()
                .all(|p| p.unwrap().as_slice() == [0.25, 0.75])
        );
        h.apply(b'p', &[1.0, 0.0, 1.0], 2, None).unwrap();
        assert_eq!(h.probabilities[1].unwrap().as_slice(), [1.0, 0.0]);
        assert_eq!(h.probabilities[0].unwrap().as_slice(), [0.25, 0.75]);
        // A count other than the templates' is used and said.
        let e = h.apply(b'p', &[1.0, 2.0, 3.0, 4.0], 2, None).unwrap_err();
        assert!(e.contains("4 values for 2 hair templates"), "{e}");
        assert_eq!(h.probabilities[2].unwrap().as_slice(), [1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn bad_values_are_refused_with_the_module_named() {
        let mut h = HairState::default();
        for (letter, params, what) in [
            (b'd', &[-1.0][..], "density cannot be negative"),
            (b'l', &[-0.5][..], "length cannot be negative"),
            (b'i', &[10.0, 0.0, 1.5][..], "function index 1.5"),
            (b'i', &[10.0, 0.0, 0.0, 4.0][..], "location 4"),
            (b'p', &[0.5, -0.5][..], "probability -0.5"),
            (b'x', &[1.0][..], "not a hair module"),
            (b'd', &[][..], "needs a value"),
        ] {
            let e = h.apply(letter, params, 2, None).unwrap_err();
            assert!(e.contains(what), "{e}");
        }
        // A refused value leaves the property as it was.
        assert_eq!(h.properties[0].density.value, 1.0);
    }
}
