//! Background scene files (cpfg manual §8.3; cpfg-view notes §6): after the C preprocessor,
//! a sequence of `keyword number number …`. Primitives (`polygon`, `polygonuv`,
//! `rectangle`, `mesh`, `box`/`prism`, `cone`, `cylinder`, `sphere`) are placed by a matrix
//! stack (`pushmatrix`, `popmatrix`, `translate`, `rotate`, `scale`, `multmatrix`), coloured
//! by the last `material` (which stands in for colour index 0 of the model).

use glam::{DMat3, DMat4, DVec3};
use sprig_lsystem::diag::{Diagnostic, Error};
use sprig_lsystem::preprocess::{self, DiskLoader, FileLoader, Preprocessed};
use sprig_lsystem::source::SourceSet;
use sprig_material::{ColorSpace, MaterialColor};
use sprig_scene::vector::Unit;
use std::path::Path;

type V3 = [f64; 3];

/// One primitive, in world coordinates; `material` is the index of the material in effect
/// (`None`: the model's colour 0).
#[derive(Debug, Clone, PartialEq)]
pub enum BackgroundItem {
    /// Triangles with per-corner normals.
    Triangles {
        positions: Vec<V3>,
        normals: Vec<V3>,
        material: Option<usize>,
    },
    /// A cone or cylinder from `base` to `top` (with end discs).
    Cone {
        base: V3,
        top: V3,
        base_radius: f64,
        top_radius: f64,
        material: Option<usize>,
    },
    Sphere {
        center: V3,
        radius: f64,
        material: Option<usize>,
    },
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct BackgroundScene {
    pub items: Vec<BackgroundItem>,
    /// The `material` statements (OpenGL colours: sRGB; the diffuse alpha gives the
    /// transparency).
    pub materials: Vec<MaterialColor>,
}

/// The record of a `material` statement's RGBA groups.
fn material_color(groups: &[[f64; 4]; 4], shininess: f64) -> MaterialColor {
    let rgb = |g: [f64; 4]| [g[0] as f32, g[1] as f32, g[2] as f32];
    MaterialColor {
        ambient: rgb(groups[0]),
        diffuse: rgb(groups[1]),
        specular: rgb(groups[2]),
        emission: rgb(groups[3]),
        shininess: shininess as f32,
        transparency: (1.0 - groups[1][3]).clamp(0.0, 1.0) as f32,
        space: ColorSpace::Srgb,
    }
}

/// Normals go through the inverse transpose; the cofactor matrix is that up to a factor.
fn normal(m: &DMat4, n: DVec3) -> DVec3 {
    let [a, b, c] = [m.x_axis, m.y_axis, m.z_axis].map(|col| col.truncate());
    let cof = DMat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
    let v = cof * n;
    (if a.dot(cof.x_axis) < 0.0 { -v } else { v }).unit()
}

/// A word of the file with where it starts.
struct Word<'a> {
    text: &'a str,
    offset: usize,
}

struct Reader<'a> {
    words: Vec<Word<'a>>,
    at: usize,
}

impl<'a> Reader<'a> {
    fn number(&mut self) -> Option<f64> {
        let w = self.words.get(self.at)?;
        let v = w.text.parse().ok()?;
        self.at += 1;
        Some(v)
    }

    /// All numbers up to the next keyword.
    fn numbers(&mut self) -> Vec<f64> {
        let mut v = Vec::new();
        while let Some(x) = self.number() {
            v.push(x);
        }
        v
    }
}

struct Builder {
    stack: Vec<DMat4>,
    m: DMat4,
    material: Option<usize>,
    scene: BackgroundScene,
}

impl Builder {
    fn triangles(&mut self, corners: &[(DVec3, DVec3)]) {
        let positions = corners
            .iter()
            .map(|(p, _)| self.m.transform_point3(*p).into())
            .collect();
        let normals = corners
            .iter()
            .map(|(_, n)| normal(&self.m, *n).into())
            .collect();
        self.scene.items.push(BackgroundItem::Triangles {
            positions,
            normals,
            material: self.material,
        });
    }

    /// A fan over the points, with one normal from the first three.
    fn fan(&mut self, pts: &[DVec3], normals: Option<&[DVec3]>) {
        let flat = (pts[1] - pts[0]).cross(pts[2] - pts[0]).unit();
        let n = |i: usize| normals.map_or(flat, |ns| ns[i]);
        let mut corners = Vec::new();
        for i in 2..pts.len() {
            corners.extend([(pts[0], n(0)), (pts[i - 1], n(i - 1)), (pts[i], n(i))]);
        }
        self.triangles(&corners);
    }

    fn quad(&mut self, q: [DVec3; 4]) {
        self.fan(&q, None);
    }
}

fn triples(v: &[f64]) -> Vec<DVec3> {
    v.chunks_exact(3).map(DVec3::from_slice).collect()
}

/// Reads and preprocesses a background scene file. Unknown keywords are warnings (cpfg
/// skips them), returned rendered; a primitive with too few numbers is an error at its line.
pub fn read_background(path: &Path) -> Result<(BackgroundScene, Vec<String>), Error> {
    let mut sources = SourceSet::new();
    let pp = preprocess::preprocess(
        path,
        &DiskLoader,
        &preprocess::Options::default(),
        &mut sources,
    );
    background_from(pp, sources)
}

/// Preprocesses and reads `text` as the background scene file `path`, its `#include`s
/// read with `loader` (tests and fuzzing give an in-memory one).
pub fn parse_background(
    path: &Path,
    text: &str,
    loader: &dyn FileLoader,
) -> Result<(BackgroundScene, Vec<String>), Error> {
    let (pp, sources) = crate::preprocess_source(path, text, loader);
    background_from(pp, sources)
}

fn background_from(
    pp: Result<(Preprocessed, Vec<Diagnostic>), Vec<Diagnostic>>,
    sources: SourceSet,
) -> Result<(BackgroundScene, Vec<String>), Error> {
    let (pp, mut warnings) = pp.map_err(|d| Error::new(d, sources.clone()))?;
    let mut words = Vec::new();
    let mut offset = 0;
    for line in pp.text.split_inclusive('\n') {
        if !line.trim_start().starts_with('#') {
            let base = line.as_ptr() as usize;
            for w in line.split_whitespace() {
                words.push(Word {
                    text: w,
                    offset: offset + (w.as_ptr() as usize - base),
                });
            }
        }
        offset += line.len();
    }
    let mut r = Reader { words, at: 0 };
    let mut b = Builder {
        stack: Vec::new(),
        m: DMat4::IDENTITY,
        material: None,
        scene: BackgroundScene::default(),
    };
    // A `material` statement gives ambient, diffuse, specular and emission as RGBA and the
    // shininess; the groups it leaves out keep the values before it (OpenGL's defaults
    // at first). Of the alphas only the diffuse one means something (1 − transparency).
    let mut current: [[f64; 4]; 4] = [
        [0.2, 0.2, 0.2, 1.0],
        [0.8, 0.8, 0.8, 1.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let mut shininess = 0.0;
    while r.at < r.words.len() {
        let w = &r.words[r.at];
        let (keyword, at) = (w.text.to_ascii_lowercase(), pp.origin(w.offset));
        r.at += 1;
        let v = r.numbers();
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::new(
                vec![Diagnostic::error(
                    Some(at),
                    format!("`{keyword}` has `{x}`, which is not a finite number"),
                )],
                sources.clone(),
            ));
        }
        let need = |n: usize, what: &str| -> Result<(), Error> {
            if v.len() < n {
                Err(Error::new(
                    vec![Diagnostic::error(
                        Some(at),
                        format!("`{keyword}` needs {what}; it has {} numbers", v.len()),
                    )],
                    sources.clone(),
                ))
            } else {
                Ok(())
            }
        };
        match keyword.as_str() {
            "polygon" => {
                need(9, "at least three points (x y z)")?;
                b.fan(&triples(&v), None);
            }
            "polygonuv" => {
                need(18, "at least three points with normals (x y z nx ny nz)")?;
                let rows: Vec<&[f64]> = v.chunks_exact(6).collect();
                let pts: Vec<DVec3> = rows.iter().map(|c| DVec3::from_slice(c)).collect();
                let ns: Vec<DVec3> = rows
                    .iter()
                    .map(|c| DVec3::from_slice(&c[3..]).unit())
                    .collect();
                b.fan(&pts, Some(&ns));
            }
            "rectangle" => {
                need(2, "its sides a and b")?;
                let (x0, y0) = (
                    v.get(2).copied().unwrap_or(0.0),
                    v.get(3).copied().unwrap_or(0.0),
                );
                let (x1, y1) = (x0 + v[0], y0 + v[1]);
                b.quad(
                    [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]].map(DVec3::from),
                );
            }
            "mesh" => {
                need(12, "at least two pairs of points")?;
                let p = triples(&v);
                for k in (0..p.len().saturating_sub(3)).step_by(2) {
                    b.quad([p[k], p[k + 1], p[k + 3], p[k + 2]]);
                }
            }
            "box" | "prism" => {
                need(3, "its sides a b c")?;
                let (a, bb, c) = (v[0], v[1], v[2]);
                let p = |x: f64, y: f64, z: f64| DVec3::new(x * a, y * bb, z * c);
                let faces = [
                    [p(0., 0., 0.), p(0., 1., 0.), p(1., 1., 0.), p(1., 0., 0.)],
                    [p(0., 0., 1.), p(1., 0., 1.), p(1., 1., 1.), p(0., 1., 1.)],
                    [p(0., 0., 0.), p(1., 0., 0.), p(1., 0., 1.), p(0., 0., 1.)],
                    [p(0., 1., 0.), p(0., 1., 1.), p(1., 1., 1.), p(1., 1., 0.)],
                    [p(0., 0., 0.), p(0., 0., 1.), p(0., 1., 1.), p(0., 1., 0.)],
                    [p(1., 0., 0.), p(1., 1., 0.), p(1., 1., 1.), p(1., 0., 1.)],
                ];
                for f in faces {
                    b.quad(f);
                }
            }
            "cone" | "cylinder" => {
                let (r0, r1, h) = if keyword == "cone" {
                    need(3, "r1 r2 h")?;
                    (v[0], v[1], v[2])
                } else {
                    need(2, "r h")?;
                    (v[0], v[0], v[1])
                };
                // Radii follow the transform's scale across the axis.
                let across = b.m.transform_vector3(DVec3::X).length();
                b.scene.items.push(BackgroundItem::Cone {
                    base: b.m.transform_point3(DVec3::ZERO).into(),
                    top: b.m.transform_point3(DVec3::new(0.0, h, 0.0)).into(),
                    base_radius: r0 * across,
                    top_radius: r1 * across,
                    material: b.material,
                });
            }
            "sphere" => {
                need(1, "its radius")?;
                let [x, y, z] = [b.m.x_axis, b.m.y_axis, b.m.z_axis].map(|col| col.truncate());
                let det = x.dot(y.cross(z));
                b.scene.items.push(BackgroundItem::Sphere {
                    center: b.m.transform_point3(DVec3::ZERO).into(),
                    radius: v[0] * det.abs().cbrt(),
                    material: b.material,
                });
            }
            "material" => {
                for (g, chunk) in current.iter_mut().zip(v.chunks(4)) {
                    for (k, x) in chunk.iter().enumerate() {
                        g[k] = *x;
                    }
                }
                if let Some(s) = v.get(16) {
                    shininess = *s;
                }
                b.scene.materials.push(material_color(&current, shininess));
                b.material = Some(b.scene.materials.len() - 1);
            }
            "pushmatrix" => b.stack.push(b.m),
            "popmatrix" => {
                b.m = b.stack.pop().unwrap_or_else(|| {
                    warnings.push(Diagnostic::warning(
                        Some(at),
                        "`popmatrix` without a `pushmatrix` before it: the identity is used",
                    ));
                    DMat4::IDENTITY
                })
            }
            "translate" => {
                need(3, "x y z")?;
                b.m *= DMat4::from_translation(DVec3::from_slice(&v));
            }
            "scale" => {
                need(3, "x y z")?;
                b.m *= DMat4::from_scale(DVec3::from_slice(&v));
            }
            "rotate" => {
                need(4, "an angle and an axis x y z")?;
                b.m *= rotation(v[0], DVec3::from_slice(&v[1..]));
            }
            "multmatrix" => {
                need(16, "16 numbers (column by column)")?;
                b.m *= DMat4::from_cols_slice(&v);
            }
            _ => warnings.push(Diagnostic::warning(
                Some(at),
                format!("unknown background scene keyword `{keyword}`; skipped"),
            )),
        }
    }
    let rendered = warnings.iter().map(|d| d.render(&sources)).collect();
    Ok((b.scene, rendered))
}

/// OpenGL's `glRotate`: `angle` degrees about `axis`, counter-clockwise looking down it.
fn rotation(angle: f64, axis: DVec3) -> DMat4 {
    let (s, c) = angle.to_radians().sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis.unit().to_array();
    DMat4::from_cols_array(&[
        t * x * x + c,
        t * x * y + s * z,
        t * x * z - s * y,
        0.0,
        t * x * y - s * z,
        t * y * y + c,
        t * y * z + s * x,
        0.0,
        t * x * z + s * y,
        t * y * z - s * x,
        t * z * z + c,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<(BackgroundScene, Vec<String>), Error> {
        let dir =
            std::env::temp_dir().join(format!("sprig-bg-{}-{}", std::process::id(), text.len()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("b.dat");
        std::fs::write(&p, text).unwrap();
        read_background(&p)
    }

    fn triangles(s: &BackgroundScene) -> usize {
        s.items
            .iter()
            .map(|i| match i {
                BackgroundItem::Triangles { positions, .. } => positions.len() / 3,
                _ => 0,
            })
            .sum()
    }

    #[test]
    fn primitives_transforms_and_materials() {
        let (s, w) = read(
            "#define R 0.5\nmaterial 0.1 0.1 0.1 1  0 0.5 0 1\npushmatrix\ntranslate 1 2 3\nrotate 90 0 0 1\nsphere R\npopmatrix\npolygon\n0 0 0  1 0 0  1 1 0  0 1 0\nprism 1 2 3\nmesh 0 0 0 1 0 0  0 1 0 1 1 0  0 2 0 1 2 0\ncylinder 0.3 2\n",
        )
        .unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(triangles(&s), 2 + 12 + 4);
        assert_eq!(s.materials.len(), 1);
        assert_eq!(s.materials[0].diffuse, [0.0, 0.5, 0.0]);
        assert_eq!(s.materials[0].transparency, 0.0);
        let BackgroundItem::Sphere {
            center,
            radius,
            material,
        } = &s.items[0]
        else {
            panic!("{:?}", s.items[0]);
        };
        assert_eq!(
            (*center, *radius, *material),
            ([1.0, 2.0, 3.0], 0.5, Some(0))
        );
        let BackgroundItem::Cone { top, .. } = s.items.last().unwrap() else {
            panic!()
        };
        assert!((top[1] - 2.0).abs() < 1e-12);
        // The polygon faces +z.
        let BackgroundItem::Triangles { normals, .. } = &s.items[1] else {
            panic!()
        };
        assert!((normals[0][2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rotation_follows_opengl() {
        let p = rotation(90.0, DVec3::Z).transform_point3(DVec3::X);
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn errors_and_warnings_name_the_line() {
        let e = read("polygon\n0 0 0\n1 1 1\n").unwrap_err();
        assert!(e.to_string().contains("b.dat:1"), "{e}");
        let (_, w) = read("sphere 1\nloadidentity\n").unwrap();
        assert_eq!(w.len(), 1);
    }
}
