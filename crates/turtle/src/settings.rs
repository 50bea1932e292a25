//! The turtle's settings from the view file (cpfg manual §8.1.1, §8.1.8): the default
//! angle, the initial scale and widths, and the tropisms and torques.

use sprig_lsystem::diag::Diagnostic;
use sprig_view::{Command, View};

/// A `tropism:` or `torque:` line.
#[derive(Debug, Clone, PartialEq)]
pub struct Movement {
    pub torque: bool,
    /// The direction, of length 1 scaled by the intensity (clamped as cpfg does).
    pub direction: [f64; 3],
    /// cos and sin of the angle `A:` to the direction that segments try to reach.
    pub cos_angle: f64,
    pub sin_angle: f64,
    /// The initial elasticity `E:`.
    pub elasticity: f64,
    /// The step of `@Ti` and `@Td` without a value (`S:`).
    pub step: f64,
}

/// cpfg's old tropism: `tropism direction:`, `initial elasticity:`, `elasticity increment:`.
#[derive(Debug, Clone, PartialEq)]
pub struct OldTropism {
    pub direction: [f64; 3],
    pub elasticity: f32,
    pub increment: f32,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The angle of `+ - & ^ / \` without a parameter, in degrees.
    pub angle: f32,
    pub initial_scale: f32,
    pub scale_multiplier: f32,
    pub initial_width: f32,
    pub width_increment: f32,
    pub old_tropism: OldTropism,
    /// At most 10, tropisms and torques numbered together from 1 (`@Ts(id, e)`).
    pub movements: Vec<Movement>,
    /// `initial color:` (relative to colour set 1) and its optional back colour: with two
    /// numbers, surfaces are double-sided.
    pub initial_color: u16,
    pub initial_back_color: Option<u16>,
    pub color_increment: u16,
    pub back_color_increment: u16,
    /// `contour sides:` (cpfg's default 8).
    pub contour_sides: u32,
    /// The end vector of each bicubic surface `~x` (in surface-local coordinates, for the
    /// surface's size): the turtle jumps by it after placing the surface (cpfg-turtle
    /// notes §3.4). The model fills it from the view file's `surface:` lines.
    pub surface_ends: Vec<(u8, [f64; 3])>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            angle: 45.0,
            initial_scale: 1.0,
            scale_multiplier: 1.0,
            initial_width: 1.0,
            width_increment: 0.0,
            old_tropism: OldTropism {
                direction: [0.0, 1.0, 0.0],
                elasticity: 0.0,
                increment: 0.0,
            },
            movements: Vec::new(),
            initial_color: 128,
            initial_back_color: None,
            color_increment: 1,
            back_color_increment: 1,
            contour_sides: 8,
            surface_ends: Vec::new(),
        }
    }
}

/// Most `tropism:` and `torque:` lines cpfg takes.
pub const MAX_MOVEMENTS: usize = 10;

fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map_while(|t| t.parse().ok())
        .collect()
}

impl Settings {
    /// The settings of a view file; problems come back as warnings at their lines.
    pub fn from_view(view: &View) -> (Settings, Vec<Diagnostic>) {
        let mut s = Settings::default();
        let mut warnings = Vec::new();
        for c in &view.commands {
            s.apply(c, &mut warnings);
        }
        (s, warnings)
    }

    fn apply(&mut self, c: &Command, warnings: &mut Vec<Diagnostic>) {
        let v = numbers(&c.args);
        let mut need = |n: usize| -> bool {
            if v.len() < n {
                warnings.push(Diagnostic::warning(
                    Some(c.origin),
                    format!(
                        "`{}:` needs {n} number{}; ignored",
                        c.name,
                        if n == 1 { "" } else { "s" }
                    ),
                ));
                false
            } else {
                true
            }
        };
        match c.name.as_str() {
            "angle increment" if need(1) => self.angle = v[0] as f32,
            "angle factor" if need(1) => self.angle = (360.0 / v[0]) as f32,
            "initial scale" if need(1) => {
                self.initial_scale = if v[0] == 0.0 { 1.0 } else { v[0] as f32 }
            }
            "scale multiplier" if need(1) => {
                self.scale_multiplier = if v[0] == 0.0 { 1.0 } else { v[0] as f32 }
            }
            "initial line width" if need(1) => self.initial_width = v[0] as f32,
            "initial color" if need(1) => {
                self.initial_color = v[0].clamp(0.0, 2815.0) as u16;
                self.initial_back_color = v.get(1).map(|b| b.clamp(0.0, 2815.0) as u16);
            }
            "color increment" if need(1) => {
                self.color_increment = v[0].clamp(0.0, 2815.0) as u16;
                self.back_color_increment = v
                    .get(1)
                    .map_or(self.color_increment, |b| b.clamp(0.0, 2815.0) as u16);
            }
            "contour sides" if need(1) => self.contour_sides = (v[0] as u32).max(3),
            "polygonization level" if need(1) => {
                self.contour_sides = (2f64.powf(v[0] + 1.0).round() as u32).max(3)
            }
            "line width increment" if need(1) => self.width_increment = v[0] as f32,
            "tropism direction" if need(3) => {
                // Normalised in single precision, as cpfg does.
                let d = [v[0] as f32, v[1] as f32, v[2] as f32];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                self.old_tropism.direction =
                    [(d[0] / n) as f64, (d[1] / n) as f64, (d[2] / n) as f64];
            }
            "initial elasticity" if need(1) => self.old_tropism.elasticity = v[0] as f32,
            "elasticity increment" if need(1) => self.old_tropism.increment = v[0] as f32,
            "tropism" | "torque" => {
                match parse_movement(&c.args, c.name == "torque") {
                    Ok(_) if self.movements.len() >= MAX_MOVEMENTS => {
                        warnings.push(Diagnostic::warning(Some(c.origin), format!("more than {MAX_MOVEMENTS} tropisms and torques; this one is ignored")));
                    }
                    Ok(m) => self.movements.push(m),
                    Err(e) => warnings.push(Diagnostic::warning(
                        Some(c.origin),
                        format!("`{}:` {e}; ignored", c.name),
                    )),
                }
            }
            _ => {}
        }
    }
}

/// `T: x y z  A: angle  I: intensity  E: elasticity  S: step`.
fn parse_movement(args: &str, torque: bool) -> Result<Movement, String> {
    let text = args.replace([':', ','], " ");
    let mut tokens = text.split_whitespace().peekable();
    let mut dir: Option<[f64; 3]> = None;
    let mut k = 1.0f64;
    let (mut angle, mut elasticity, mut step) = (0.0f64, 0.0f64, 0.0f64);
    while let Some(t) = tokens.next() {
        let mut num = || {
            tokens
                .next()
                .and_then(|n| n.parse::<f64>().ok())
                .ok_or_else(|| format!("`{t}` needs a number"))
        };
        match t.chars().next().map(|c| c.to_ascii_uppercase()) {
            Some('T') => {
                let d = [num()?, num()?, num()?];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if n == 0.0 {
                    return Err("has a zero direction `T:`".into());
                }
                k = 1.0 / n;
                dir = Some(d);
            }
            Some('I') => {
                if dir.is_none() {
                    return Err("gives `I:` before `T:`".into());
                }
                k = (k * num()?).clamp(-1.0, 1.0);
            }
            Some('A') => angle = num()?,
            Some('E') => elasticity = num()?,
            Some('S') => step = num()?,
            _ => return Err(format!("has an unknown part `{t}`")),
        }
    }
    let d = dir.ok_or("needs a direction `T: x y z`")?;
    let a = (angle * std::f64::consts::PI) / 180.0;
    Ok(Movement {
        torque,
        direction: [d[0] * k, d[1] * k, d[2] * k],
        cos_angle: a.cos(),
        sin_angle: a.sin(),
        elasticity,
        step,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn movements() {
        let m = parse_movement("T: 0,2,0 A: 90 E: 0.2 S: 0.1", false).unwrap();
        assert_eq!(m.direction, [0.0, 1.0, 0.0]);
        assert!(m.cos_angle.abs() < 1e-15 && (m.sin_angle - 1.0).abs() < 1e-15);
        assert_eq!((m.elasticity, m.step), (0.2, 0.1));
        let m = parse_movement("T: 0 1 0 I: 3", true).unwrap();
        assert_eq!(m.direction, [0.0, 1.0, 0.0]);
        assert!(parse_movement("E: 1", false).is_err());
        assert!(parse_movement("T: 0 0 0", false).is_err());
    }
}
