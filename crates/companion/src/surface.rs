//! Bicubic surfaces (`.s`, bezieredit; cpfg-files notes §2): Bezier patches with a contact
//! point (attached to the turtle), an end point (where the turtle goes after `~`), a heading
//! and up vector, and a size. The patches are brought into surface-local coordinates as cpfg
//! does (offset by the contact point, scaled by size/SIZE, mapped through the file's frame)
//! and tessellated into a grid of triangles.

use crate::ParseError;
use glam::{DMat3, DVec3};
use sprig_scene::vector::Unit;
use std::path::Path;

/// One Bezier patch: 4×4 control points (row by row), colours and neighbours.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub name: String,
    pub top_color: u32,
    pub top_diffuse: f64,
    pub bottom_color: u32,
    pub bottom_diffuse: f64,
    /// AL, A, AR, L, R, BL, B, BR; `None` for `~`.
    pub neighbours: [Option<String>; 8],
    pub points: [[f64; 3]; 16],
}

#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    pub contact: [f64; 3],
    pub end: [f64; 3],
    pub heading: [f64; 3],
    pub up: [f64; 3],
    pub size: f64,
    /// `PRECISION S: a T: b` (cpfg uses S for both).
    pub precision: Option<(u32, u32)>,
    pub patches: Vec<Patch>,
}

/// A tessellated surface in local coordinates (x along the turtle's L, y along H, z along U).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceMesh {
    pub positions: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub uvs: Vec<[f64; 2]>,
    pub triangles: Vec<[u32; 3]>,
    /// The patch of each triangle.
    pub patch_of: Vec<u32>,
}

/// Free-format words with their line numbers (the `.s` reader is `fscanf`-like).
struct Words<'a> {
    path: &'a Path,
    words: Vec<(usize, &'a str)>,
    at: usize,
}

impl<'a> Words<'a> {
    fn new(path: &'a Path, text: &'a str) -> Self {
        let words = text
            .lines()
            .enumerate()
            .flat_map(|(i, l)| l.split_whitespace().map(move |w| (i + 1, w)))
            .collect();
        Words { path, words, at: 0 }
    }

    fn line(&self) -> usize {
        self.words
            .get(self.at.min(self.words.len().saturating_sub(1)))
            .map_or(1, |w| w.0)
    }

    fn error(&self, msg: impl Into<String>) -> ParseError {
        ParseError {
            path: self.path.to_path_buf(),
            line: self.line(),
            message: msg.into(),
        }
    }

    fn peek(&self) -> Option<&'a str> {
        self.words.get(self.at).map(|w| w.1)
    }

    fn next(&mut self, what: &str) -> Result<&'a str, ParseError> {
        let w = self
            .peek()
            .ok_or_else(|| self.error(format!("the file ends where {what} was expected")))?;
        self.at += 1;
        Ok(w)
    }

    fn number(&mut self, what: &str) -> Result<f64, ParseError> {
        let w = self.next(what)?;
        match w.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            parsed => {
                self.at -= 1;
                Err(self.error(if parsed.is_ok() {
                    format!("`{w}` is not a finite number (expected {what})")
                } else {
                    format!("expected {what}, found `{w}`")
                }))
            }
        }
    }

    /// The literal words of a label (`CONTACT POINT`), as one or several words.
    fn expect(&mut self, label: &str) -> Result<(), ParseError> {
        let mut rest = label;
        while !rest.is_empty() {
            let w = self.next(&format!("`{label}`"))?;
            match rest.strip_prefix(w) {
                Some(r) => rest = r.trim_start(),
                None => {
                    self.at -= 1;
                    return Err(self.error(format!("expected `{label}`, found `{w}`")));
                }
            }
        }
        Ok(())
    }

    fn xyz(&mut self, label: &str) -> Result<[f64; 3], ParseError> {
        self.expect(label)?;
        let mut v = [0.0; 3];
        for (k, axis) in ["X:", "Y:", "Z:"].iter().enumerate() {
            self.expect(axis)?;
            v[k] = self.number(&format!("the {axis} of `{label}`"))?;
        }
        Ok(v)
    }
}

/// Reads a `.s` file.
pub fn read_surface(path: &Path) -> Result<Surface, ParseError> {
    parse_surface(path, &crate::read_text(path)?)
}

/// Parses a `.s` file's text (`path` names it in errors).
pub fn parse_surface(path: &Path, text: &str) -> Result<Surface, ParseError> {
    let mut w = Words::new(path, text);
    for k in 0..6 {
        w.number(&format!("bound {} of 6 at the top of the file", k + 1))?;
    }
    let mut precision = None;
    if w.peek() == Some("PRECISION") {
        w.expect("PRECISION S:")?;
        let s = w.number("the `S:` precision")?;
        w.expect("T:")?;
        let t = w.number("the `T:` precision")?;
        precision = Some((s.max(0.0) as u32, t.max(0.0) as u32));
    }
    let contact = w.xyz("CONTACT POINT")?;
    let end = w.xyz("END POINT")?;
    let heading = w.xyz("HEADING")?;
    let up = w.xyz("UP")?;
    w.expect("SIZE:")?;
    let size = w.number("the `SIZE:`")?;
    if size <= 0.0 {
        return Err(w.error(format!("`SIZE:` must be positive, not {size}")));
    }
    let mut patches = Vec::new();
    while w.peek().is_some() {
        patches.push(read_patch(&mut w)?);
    }
    if patches.is_empty() {
        return Err(w.error("the surface has no patch"));
    }
    let s = Surface {
        contact,
        end,
        heading,
        up,
        size,
        precision,
        patches,
    };
    s.check_neighbours().map_err(|m| ParseError {
        path: path.to_path_buf(),
        line: 0,
        message: m,
    })?;
    Ok(s)
}

fn read_patch(w: &mut Words) -> Result<Patch, ParseError> {
    let name = w.next("a patch name")?.to_string();
    w.expect("TOP COLOR:")?;
    let top_color = w.number("the top colour")?.max(0.0) as u32;
    w.expect("DIFFUSE:")?;
    let top_diffuse = w.number("the top diffuse value")?;
    w.expect("BOTTOM COLOR:")?;
    let bottom_color = w.number("the bottom colour")?.max(0.0) as u32;
    w.expect("DIFFUSE:")?;
    let bottom_diffuse = w.number("the bottom diffuse value")?;
    let mut neighbours: [Option<String>; 8] = Default::default();
    for (k, label) in ["AL:", "A:", "AR:", "L:", "R:", "BL:", "B:", "BR:"]
        .iter()
        .enumerate()
    {
        w.expect(label)?;
        let n = w.next(&format!("the `{label}` neighbour"))?;
        neighbours[k] = (n != "~").then(|| n.to_string());
    }
    let mut points = [[0.0; 3]; 16];
    for (i, p) in points.iter_mut().enumerate() {
        for (k, x) in p.iter_mut().enumerate() {
            *x = w.number(&format!(
                "coordinate {} of control point {} of patch `{name}`",
                k + 1,
                i + 1
            ))?;
        }
    }
    Ok(Patch {
        name,
        top_color,
        top_diffuse,
        bottom_color,
        bottom_diffuse,
        neighbours,
        points,
    })
}

const OPPOSITE: [usize; 8] = [7, 6, 5, 4, 3, 2, 1, 0];

impl Surface {
    /// Every named neighbour exists and names this patch back in the opposite direction.
    fn check_neighbours(&self) -> Result<(), String> {
        for p in &self.patches {
            for (k, n) in p.neighbours.iter().enumerate() {
                let Some(n) = n else { continue };
                let Some(q) = self.patches.iter().find(|q| &q.name == n) else {
                    return Err(format!(
                        "patch `{}` names a neighbour `{n}` that the surface does not have",
                        p.name
                    ));
                };
                if q.neighbours[OPPOSITE[k]].as_deref() != Some(&p.name) {
                    return Err(format!(
                        "patches `{}` and `{n}` do not name each other as neighbours",
                        p.name
                    ));
                }
            }
        }
        Ok(())
    }

    /// The file's frame: left λ = h × u, up re-made as λ × h (all unit).
    fn frame(&self) -> DMat3 {
        let h = DVec3::from(self.heading).unit();
        let u = DVec3::from(self.up).unit();
        let l = h.cross(u).unit();
        DMat3::from_cols(l, h, l.cross(h).unit())
    }

    /// A file point in surface-local coordinates for a `surface:` size σ: cpfg's
    /// q = [λ h u]·((p − contact)·σ/SIZE), λ, h, u as columns.
    pub fn local(&self, p: [f64; 3], sigma: f64) -> [f64; 3] {
        let k = sigma / self.size;
        (self.frame() * ((DVec3::from(p) - DVec3::from(self.contact)) * k)).into()
    }

    /// Where the turtle goes after placing the surface, in local coordinates.
    pub fn end_vector(&self, sigma: f64) -> [f64; 3] {
        self.local(self.end, sigma)
    }

    /// The precision cpfg uses: the view file's if non-zero, else the file's S for both
    /// directions (cpfg ignores the file's T), else 5; clamped to 1…10.
    pub fn precision_for(&self, view: (u32, u32)) -> (u32, u32) {
        let file = self.precision.map(|(s, _)| s);
        let pick = |v: u32| if v != 0 { v } else { file.unwrap_or(5) };
        (pick(view.0).clamp(1, 10), pick(view.1).clamp(1, 10))
    }

    /// The patches as triangles in local coordinates, `(sp + 1) × (tp + 1)` points a patch;
    /// uv is (s, t) per patch, or normalised over the whole surface with `per_surface`.
    pub fn tessellate(&self, sigma: f64, sp: u32, tp: u32, per_surface: bool) -> SurfaceMesh {
        let (sp, tp) = (sp.max(1) as usize, tp.max(1) as usize);
        let mut mesh = SurfaceMesh::default();
        for (pi, patch) in self.patches.iter().enumerate() {
            let q: Vec<[f64; 3]> = patch.points.iter().map(|&p| self.local(p, sigma)).collect();
            let base = mesh.positions.len() as u32;
            for a in 0..=sp {
                for b in 0..=tp {
                    let (s, t) = (a as f64 / sp as f64, b as f64 / tp as f64);
                    let (p, ds, dt) = bezier(&q, s, t);
                    let mut n = dt.cross(ds);
                    if n.dot(n) == 0.0 {
                        n = DVec3::Y;
                    }
                    mesh.positions.push(p.into());
                    mesh.normals.push(n.unit().into());
                    mesh.uvs.push([s, t]);
                }
            }
            let at = |a: usize, b: usize| base + (a * (tp + 1) + b) as u32;
            for a in 0..sp {
                for b in 1..=tp {
                    mesh.triangles
                        .push([at(a, b - 1), at(a, b), at(a + 1, b - 1)]);
                    mesh.triangles
                        .push([at(a + 1, b - 1), at(a, b), at(a + 1, b)]);
                    mesh.patch_of.push(pi as u32);
                    mesh.patch_of.push(pi as u32);
                }
            }
        }
        if per_surface {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in &mesh.positions {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            for (uv, p) in mesh.uvs.iter_mut().zip(&mesh.positions) {
                *uv = [0, 1].map(|k| {
                    if hi[k] > lo[k] {
                        (p[k] - lo[k]) / (hi[k] - lo[k])
                    } else {
                        0.0
                    }
                });
            }
        }
        mesh
    }
}

/// A bicubic Bezier patch (rows along s, columns along t): point and partial derivatives.
fn bezier(q: &[[f64; 3]], s: f64, t: f64) -> (DVec3, DVec3, DVec3) {
    let b = |u: f64| {
        [
            (1.0 - u).powi(3),
            3.0 * u * (1.0 - u).powi(2),
            3.0 * u * u * (1.0 - u),
            u.powi(3),
        ]
    };
    let db = |u: f64| {
        [
            -3.0 * (1.0 - u).powi(2),
            3.0 * (1.0 - u).powi(2) - 6.0 * u * (1.0 - u),
            6.0 * u * (1.0 - u) - 3.0 * u * u,
            3.0 * u * u,
        ]
    };
    let (bs, bt, dbs, dbt) = (b(s), b(t), db(s), db(t));
    let (mut p, mut ds, mut dt) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for r in 0..4 {
        for c in 0..4 {
            let cp = DVec3::from(q[r * 4 + c]);
            p += cp * (bs[r] * bt[c]);
            ds += cp * (dbs[r] * bt[c]);
            dt += cp * (bs[r] * dbt[c]);
        }
    }
    (p, ds, dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEAF: &str = "-1 1 -1 1 -1 1\nCONTACT POINT  X: 0 Y: -1 Z: 0\nEND POINT  X: 0 Y: 1 Z: 0\nHEADING  X: 0 Y: 1 Z: 0\nUP  X: 0 Y: 0 Z: -1\nSIZE: 2\npatch\nTOP COLOR: 0 DIFFUSE: 0.0 BOTTOM COLOR: 0 DIFFUSE: 0.0\nAL: ~ A: ~ AR: ~\nL: ~ R: ~\nBL: ~ B: ~ BR: ~\n\
-1 -1 0  -0.33 -1 0  0.33 -1 0  1 -1 0\n-1 -0.33 0  -0.33 -0.33 0  0.33 -0.33 0  1 -0.33 0\n-1 0.33 0  -0.33 0.33 0  0.33 0.33 0  1 0.33 0\n-1 1 0  -0.33 1 0  0.33 1 0  1 1 0\n";

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sprig-surf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn reads_and_tessellates_a_flat_square() {
        let s = read_surface(&write("leaf.s", LEAF)).unwrap();
        assert_eq!(s.patches.len(), 1);
        // The contact point (0, -1) goes to the origin; size 2 with σ = 2 keeps the scale.
        let q = s.local([0.0, -1.0, 0.0], 2.0);
        assert!(q.iter().all(|x| x.abs() < 1e-12), "{q:?}");
        // The editor frame (heading y, up −z) gives q = (−x, y, −z).
        assert_eq!(s.local([1.0, -1.0, 0.0], 2.0), [-1.0, 0.0, 0.0]);
        assert_eq!(s.end_vector(2.0), [0.0, 2.0, 0.0]);
        let m = s.tessellate(2.0, 4, 4, false);
        assert_eq!((m.positions.len(), m.triangles.len()), (25, 32));
        let area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| DVec3::from(m.positions[i as usize]));
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        assert!((area - 4.0).abs() < 0.05, "{area}");
    }

    #[test]
    fn errors_name_the_line() {
        let e = read_surface(&write("bad.s", &LEAF.replace("SIZE: 2", "SIZ: 2"))).unwrap_err();
        assert_eq!(e.line, 6);
        assert!(e.to_string().contains("expected `SIZE:`"), "{e}");
        let e = read_surface(&write(
            "bad2.s",
            &LEAF.replace("AL: ~ A: ~", "AL: ~ A: other"),
        ))
        .unwrap_err();
        assert!(e.message.contains("other"), "{e}");
    }
}
