//! The turtle's settings (cpfg manual §8.1.1, §8.1.5, §8.1.8, §8.1.10): the default angle,
//! the initial scale, widths and colours, contour sides, and the tropisms and torques.
//!
//! They come from the view file's typed settings ([`ViewSettings`]), never from its command
//! lines: `sprig-view` is the one reader of the view file, so each line is limited and
//! warned about once.

use sprig_view::ViewSettings;
pub use sprig_view::settings::{MAX_MOVEMENTS, Movement, OldTropism};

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
    /// How many template hairs the view file's `hair:` names (for `@Hp`'s values).
    pub hair_templates: usize,
}

impl Default for Settings {
    /// cpfg's defaults: those of a view file without commands.
    fn default() -> Self {
        Settings::from(&ViewSettings::default())
    }
}

impl From<&ViewSettings> for Settings {
    /// The turtle's part of the view file's settings. Angles, scales and widths are kept in
    /// single precision, as cpfg computes them; `surface_ends` is left empty (the model
    /// fills it once the surfaces are read).
    fn from(v: &ViewSettings) -> Self {
        Settings {
            angle: v.angle as f32,
            initial_scale: v.initial_scale as f32,
            scale_multiplier: v.scale_multiplier as f32,
            initial_width: v.initial_width as f32,
            width_increment: v.width_increment as f32,
            old_tropism: v.old_tropism.clone(),
            movements: v.movements.clone(),
            initial_color: v.initial_color,
            initial_back_color: v.initial_back_color,
            color_increment: v.color_increment,
            back_color_increment: v.back_color_increment,
            contour_sides: v.contour_sides,
            surface_ends: Vec::new(),
            hair_templates: v.hairs.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_view_settings() {
        let v = ViewSettings {
            angle: 360.0 / 7.0,
            initial_scale: 0.1,
            initial_color: 3,
            initial_back_color: Some(5),
            contour_sides: 16,
            ..ViewSettings::default()
        };
        let s = Settings::from(&v);
        assert_eq!(s.angle, (360.0f64 / 7.0) as f32);
        assert_eq!(s.initial_scale, 0.1f32);
        assert_eq!((s.initial_color, s.initial_back_color), (3, Some(5)));
        assert_eq!(s.contour_sides, 16);
        let d = Settings::default();
        assert_eq!((d.angle, d.initial_color, d.contour_sides), (45.0, 128, 8));
        assert_eq!(d.old_tropism.direction, [0.0, 1.0, 0.0]);
    }
}
