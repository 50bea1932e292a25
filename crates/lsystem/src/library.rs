//! What expressions read from outside the L-system file: function files (`func`), curves
//! (`curveX` …), the material table (`ambR` … `coef`, thesis App. B) and the view volume.
//! The model loader fills it from the view file and the companion files; the language
//! itself only knows this interface.

/// The colours of one material-table entry (cpfg `.mat`), for `ambR(i)` … `coef(i)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MaterialColors {
    pub ambient: [f64; 3],
    pub diffuse: [f64; 3],
    pub specular: [f64; 3],
    /// The specular exponent (`coef`).
    pub shininess: f64,
}

impl MaterialColors {
    /// Component `k` in the order ambR, ambG, ambB, difR, difG, difB, spcR, spcG, spcB, coef.
    pub fn component(&self, k: u8) -> f64 {
        match k {
            0..=2 => self.ambient[k as usize],
            3..=5 => self.diffuse[k as usize - 3],
            6..=8 => self.specular[k as usize - 6],
            _ => self.shininess,
        }
    }
}

/// The view volume cpfg's `vvXmin(…)` … `vvScale(…)` report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewVolume {
    XMin,
    XMax,
    YMin,
    YMax,
    ZMin,
    ZMax,
    Scale,
}

/// Outside data for expressions. Every method has a default meaning "not available";
/// the evaluator then returns 0 and warns once, as cpfg does for a missing function.
pub trait Library {
    /// `func(id, x)`: function `id` (1-based), x already as written (clamping is the
    /// function's business).
    fn func(&self, _id: i32, _x: f64) -> Option<f64> {
        None
    }

    /// `curveX/Y/Z(id, t)`: the point at t of curve `id`.
    fn curve(&self, _id: i32, _t: f64) -> Option<[f64; 3]> {
        None
    }

    /// `curveGAL(id)`: the length of curve `id`.
    fn curve_length(&self, _id: i32) -> Option<f64> {
        None
    }

    /// The material-table entry `index` (for `ambR(i)` … `coef(i)`).
    fn material(&self, _index: i32) -> Option<MaterialColors> {
        None
    }

    /// `vvXmin(…)` …: in a string-only run cpfg reports 0 for x and y and the view file's
    /// values for z and scale.
    fn view_volume(&self, _which: ViewVolume) -> f64 {
        0.0
    }
}

/// A library with nothing in it.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoLibrary;

impl Library for NoLibrary {}
