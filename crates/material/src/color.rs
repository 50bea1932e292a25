//! Colours with their colour space, and the one material-colour record that cpfg's
//! material tables (`.mat`), colormaps (`.map`), background scenes, the scene's colour
//! table and the material-table tokens `%a %d %s %h` (thesis §4.5) all share.
//!
//! Colours from tables and colormaps are display-referred sRGB, as cpfg's OpenGL window
//! shows them; colours the L-system writes as numbers are linear. Each keeps the values
//! it was written with (so `sprig materials` prints what the user wrote, as the thesis's
//! Fig. 4.8 does), and a backend converts when it compiles a tree or a table entry.

/// How the numbers of a colour are to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ColorSpace {
    /// Linear RGB (radiometric): what the renderers compute with.
    #[default]
    Linear,
    /// sRGB-encoded, display-referred (IEC 61966-2-1): colormaps, material tables,
    /// OpenGL material colours.
    Srgb,
}

/// An RGB colour, 0..1 per channel, with its colour space.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rgb {
    pub rgb: [f32; 3],
    pub space: ColorSpace,
}

impl Rgb {
    pub const fn linear(rgb: [f32; 3]) -> Rgb {
        Rgb {
            rgb,
            space: ColorSpace::Linear,
        }
    }

    pub const fn srgb(rgb: [f32; 3]) -> Rgb {
        Rgb {
            rgb,
            space: ColorSpace::Srgb,
        }
    }

    /// The colour in linear RGB.
    pub fn to_linear(self) -> [f32; 3] {
        match self.space {
            ColorSpace::Linear => self.rgb,
            ColorSpace::Srgb => self.rgb.map(srgb_to_linear),
        }
    }

    /// The colour in sRGB (display values 0..1).
    pub fn to_srgb(self) -> [f32; 3] {
        match self.space {
            ColorSpace::Linear => self.rgb.map(linear_to_srgb),
            ColorSpace::Srgb => self.rgb,
        }
    }
}

impl From<[f32; 3]> for Rgb {
    /// A colour written as numbers: linear.
    fn from(rgb: [f32; 3]) -> Rgb {
        Rgb::linear(rgb)
    }
}

/// Algorithm 3's colour adjustment (thesis §5.5, lines 4–5): the colour's HSV saturation
/// and value scaled by `saturation` and `value`, its hue kept. Channels are clamped to
/// [0, 1] first.
pub fn adjust_saturation_value(c: [f32; 3], saturation: f32, value: f32) -> [f32; 3] {
    let c = c.map(|x| x.clamp(0.0, 1.0));
    let max = c[0].max(c[1]).max(c[2]);
    if max <= 0.0 {
        return [0.0; 3];
    }
    let min = c[0].min(c[1]).min(c[2]);
    let s = (max - min) / max;
    let (s2, v2) = (
        (s * saturation).clamp(0.0, 1.0),
        (max * value).clamp(0.0, 1.0),
    );
    if s <= 0.0 {
        return [v2; 3];
    }
    // Each channel is v·(1 − s·(1 − h)) for its hue weight h ∈ [0, 1]; the weights stay.
    c.map(|x| (1.0 - (1.0 - (x - min) / (max - min)) * s2) * v2)
}

/// The sRGB transfer function, decoded (IEC 61966-2-1), of a display value clamped to
/// 0..1. Computed in f64 so that a byte value /255 decodes to the nearest f32 of its
/// exact value.
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = (c as f64).clamp(0.0, 1.0);
    let l = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    l as f32
}

/// The sRGB transfer function, encoded: a linear value clamped to 0..1 as a display value.
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = (l as f64).clamp(0.0, 1.0);
    let c = if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    c as f32
}

/// One entry of a material table (cpfg's `.mat` record, a background scene's `material`
/// statement) or a colormap colour (as its diffuse colour): OpenGL's material.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MaterialColor {
    pub ambient: [f32; 3],
    pub diffuse: [f32; 3],
    pub specular: [f32; 3],
    pub emission: [f32; 3],
    /// The specular exponent, 0..128 as OpenGL's shininess.
    pub shininess: f32,
    /// 0 opaque … 1 fully transparent.
    pub transparency: f32,
    /// The space of the four colours.
    pub space: ColorSpace,
}

impl MaterialColor {
    /// A colormap entry: the colour as diffuse, nothing else (numbers: linear).
    pub fn flat(c: impl Into<Rgb>) -> MaterialColor {
        let c = c.into();
        MaterialColor {
            diffuse: c.rgb,
            space: c.space,
            ..MaterialColor::default()
        }
    }

    /// cpfg's entry for a material id a table does not define: white diffuse.
    pub fn undefined() -> MaterialColor {
        MaterialColor::flat(Rgb::srgb([1.0; 3]))
    }

    pub fn ambient(&self) -> Rgb {
        self.rgb(self.ambient)
    }

    pub fn diffuse(&self) -> Rgb {
        self.rgb(self.diffuse)
    }

    pub fn specular(&self) -> Rgb {
        self.rgb(self.specular)
    }

    pub fn emission(&self) -> Rgb {
        self.rgb(self.emission)
    }

    fn rgb(&self, c: [f32; 3]) -> Rgb {
        Rgb {
            rgb: c,
            space: self.space,
        }
    }

    /// The record with its colours in linear RGB (what renderers light with).
    pub fn to_linear(&self) -> MaterialColor {
        MaterialColor {
            ambient: self.ambient().to_linear(),
            diffuse: self.diffuse().to_linear(),
            specular: self.specular().to_linear(),
            emission: self.emission().to_linear(),
            space: ColorSpace::Linear,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decodes_and_linear_stays() {
        assert_eq!(Rgb::linear([0.5; 3]).to_linear(), [0.5; 3]);
        let l = Rgb::srgb([0.0, 0.5, 1.0]).to_linear();
        assert_eq!(l[0], 0.0);
        assert!((l[1] - 0.214_041).abs() < 1e-6, "{l:?}");
        assert_eq!(l[2], 1.0);
        // The linear segment near black.
        assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-9);
    }

    #[test]
    fn srgb_encoding_inverts_decoding() {
        for c in [0.0, 0.002, 0.04, 0.3, 0.5, 0.99, 1.0] {
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5, "{c}");
        }
        assert_eq!(Rgb::srgb([0.2; 3]).to_srgb(), [0.2; 3]);
        assert!((Rgb::linear([0.214_041; 3]).to_srgb()[0] - 0.5).abs() < 1e-5);
    }

    #[test]
    fn a_record_converts_its_four_colours_and_keeps_the_rest() {
        let m = MaterialColor {
            ambient: [0.5; 3],
            diffuse: [1.0, 0.5, 0.0],
            specular: [0.5; 3],
            emission: [0.0; 3],
            shininess: 20.0,
            transparency: 0.25,
            space: ColorSpace::Srgb,
        };
        let l = m.to_linear();
        assert_eq!(l.space, ColorSpace::Linear);
        assert_eq!(l.diffuse[0], 1.0);
        assert!((l.ambient[0] - 0.214_041).abs() < 1e-6);
        assert_eq!((l.shininess, l.transparency), (20.0, 0.25));
        assert_eq!(l.to_linear(), l);
    }
}
