//! How faces look: colour or material indices (cpfg's `;`, `,`, `@;`, `@,`), textures, and
//! — with the material issue — material modules. Geometry refers to appearances by index.

pub use sprig_material::{ColorSpace, MaterialColor, Rgb};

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

/// Where colour indices point: cpfg's colormaps (`-m`) or material table (`-M`). Entries
/// keep the values they were written with (sRGB for tables and colormaps); renderers read
/// them in linear RGB through [`ColorTable::get`], the material-table tokens as written
/// through [`ColorTable::written`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ColorTable {
    /// Colormap mode (true) or material mode.
    pub colormap: bool,
    entries: Vec<MaterialColor>,
    /// The entries in linear RGB (converted once, not at every pixel).
    linear: Vec<MaterialColor>,
}

impl ColorTable {
    pub fn new(colormap: bool, entries: Vec<MaterialColor>) -> ColorTable {
        let linear = entries.iter().map(MaterialColor::to_linear).collect();
        ColorTable {
            colormap,
            entries,
            linear,
        }
    }

    /// The entry for index `i` in linear RGB; indices past the table repeat it, as a
    /// 256-entry table wraps in cpfg. An empty table gives a neutral grey.
    pub fn get(&self, i: u16) -> MaterialColor {
        if self.linear.is_empty() {
            return MaterialColor::flat(Rgb::linear([0.7, 0.7, 0.7]));
        }
        self.linear[i as usize % self.linear.len()]
    }

    /// The entry for index `i` as the table holds it (`None` for an empty table).
    pub fn written(&self, i: u16) -> Option<MaterialColor> {
        (!self.entries.is_empty()).then(|| self.entries[i as usize % self.entries.len()])
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn push(&mut self, entry: MaterialColor) {
        self.linear.push(entry.to_linear());
        self.entries.push(entry);
    }

    /// Grows (or shrinks) the table to `n` entries, new ones `fill`.
    pub fn resize(&mut self, n: usize, fill: MaterialColor) {
        self.entries.resize(n, fill);
        self.linear.resize(n, fill.to_linear());
    }

    /// Replaces entry `i` (nothing where the table has none).
    pub fn set(&mut self, i: usize, entry: MaterialColor) {
        if i < self.entries.len() {
            self.entries[i] = entry;
            self.linear[i] = entry.to_linear();
        }
    }
}
