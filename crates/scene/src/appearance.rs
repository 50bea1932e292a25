//! How faces look: colour or material indices (cpfg's `;`, `,`, `@;`, `@,`), textures, and
//! — with the material issue — material modules. Geometry refers to appearances by index.

/// Linear RGB, 0..1.
pub type Color = [f32; 3];

/// Index into [`crate::Scene::appearances`].
pub type AppearanceId = u32;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Appearance {
    /// The colour or material index of the front side (`;(i)`).
    pub color: u16,
    /// The back side's (`@;(i)`); equal to `color` unless the view file's `initial color:`
    /// gives two values.
    pub back_color: u16,
    /// `@Tx(id)`: a texture of the view file (1-based), if any.
    pub texture: Option<u16>,
    /// A material created by material modules (`@Mt`), when there are any.
    pub material: Option<u32>,
}

/// One entry of a colour table: a colormap colour, or a material record (cpfg `.mat`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MaterialColor {
    pub ambient: Color,
    pub diffuse: Color,
    pub specular: Color,
    pub emission: Color,
    pub shininess: f32,
    pub transparency: f32,
}

impl MaterialColor {
    /// A colormap entry: the colour as diffuse, nothing else.
    pub fn flat(c: Color) -> Self {
        MaterialColor {
            diffuse: c,
            ..MaterialColor::default()
        }
    }
}

/// Where colour indices point: cpfg's colormaps (`-m`) or material table (`-M`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ColorTable {
    /// Colormap mode (true) or material mode.
    pub colormap: bool,
    pub entries: Vec<MaterialColor>,
}

impl ColorTable {
    /// The entry for index `i`; indices past the table repeat it, as a 256-entry table
    /// wraps in cpfg. An empty table gives a neutral grey.
    pub fn get(&self, i: u16) -> MaterialColor {
        if self.entries.is_empty() {
            return MaterialColor::flat([0.7, 0.7, 0.7]);
        }
        self.entries[i as usize % self.entries.len()]
    }
}
