//! From a model to a scene: the view file's geometry settings and companion files for the
//! scene builder (contours, surfaces, textures), the colour table of cpfg's `-m`/`-M`
//! options, the camera and the lights.

use crate::{Model, Warning};
use sprig_companion::{read_colormap, read_contour, read_materials, read_surface};
use sprig_lsystem::{DeriveOptions, Diagnostic, Error};
use sprig_material::{Binder, Renderer, ShaderFile};
use sprig_scene::vector::f32x3;
use sprig_scene::{
    Appearance, Bounds, Camera, Color, ColorTable, Disc, Light, LightKind, Line, MaterialColor,
    Mesh, MeshKind, Rgb, Scene, Side, Sphere,
};
use sprig_turtle::builder::material::{MaterialIssue, MaterialModules};
use sprig_turtle::{GeometrySettings, SceneBuilder, SurfaceDef, TextureV, Turtle};
use sprig_view::background::{BackgroundItem, BackgroundScene, read_background};
use sprig_view::settings::{self, ViewSettings};
use std::path::{Path, PathBuf};

/// A file a view file or `specifications` names; when the name's case is wrong (models
/// written on case-insensitive systems), the one file whose name matches ignoring case,
/// with a warning.
pub(crate) fn locate(path: &Path, warnings: &mut Vec<String>) -> Option<PathBuf> {
    if path.is_file() {
        return Some(path.to_path_buf());
    }
    let dir = path.parent()?;
    let name = path.file_name()?.to_string_lossy().to_lowercase();
    let found: Vec<PathBuf> = std::fs::read_dir(if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    })
    .ok()?
    .filter_map(|e| e.ok().map(|e| e.path()))
    .filter(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().to_lowercase() == name)
    })
    .collect();
    match found.as_slice() {
        [one] => {
            warnings.push(format!(
                "`{}` does not exist; using `{}` (same name, other case)",
                path.display(),
                one.display()
            ));
            Some(one.clone())
        }
        _ => None,
    }
}

fn missing(path: &Path, what: &str) -> String {
    format!("{what} `{}` does not exist; ignored", path.display())
}

/// Loads what the view file's geometry commands name. Missing files are warnings (cpfg
/// goes on without them); files that exist but are wrong are errors naming file and line.
pub(crate) fn geometry(
    s: &ViewSettings,
    warnings: &mut Vec<String>,
) -> Result<GeometrySettings, Error> {
    let mut g = GeometrySettings {
        line_style: s.line_style,
        twist: s.twist_of_cylinders,
        ..GeometrySettings::default()
    };
    for c in &s.contours {
        let Some(path) = locate(&c.path, warnings) else {
            warnings.push(missing(&c.path, "contour file"));
            continue;
        };
        let contour = read_contour(&path).map_err(|e| Error::plain(e.to_string()))?;
        g.contours.push((c.id, contour));
    }
    for c in &s.surfaces {
        let Some(path) = locate(&c.path, warnings) else {
            warnings.push(missing(&c.path, "surface file"));
            continue;
        };
        let surface = read_surface(&path).map_err(|e| Error::plain(e.to_string()))?;
        let precision = surface.precision_for(c.subdivisions);
        let texture = c.texture.map(|t| t as u16);
        let per_surface_uv = texture
            .and_then(|t| s.textures.get((t as usize).wrapping_sub(1)))
            .is_some_and(|t| t.per_surface);
        g.surfaces.push(SurfaceDef {
            id: c.id,
            surface,
            size: c.scale,
            precision,
            texture,
            per_surface_uv,
        });
    }
    hair_templates(s, &mut g, warnings)?;
    for t in &s.textures {
        let image_aspect = match locate(&t.path, warnings) {
            Some(p) => match image::image_dimensions(&p) {
                Ok((w, h)) if h > 0 => w as f64 / h as f64,
                Ok(_) => 1.0,
                Err(e) => {
                    warnings.push(format!(
                        "texture `{}` cannot be read ({e}); its aspect is taken as 1",
                        p.display()
                    ));
                    1.0
                }
            },
            None => {
                warnings.push(missing(&t.path, "texture"));
                1.0
            }
        };
        let surface = t.mapping == Some(settings::TextureMapping::Surface);
        g.textures.push(match (t.tiles, t.mapping) {
            (Some(tiles), _) => TextureV::TwoPass { tiles, surface },
            (None, Some(_)) => TextureV::OnePass {
                aspect: t.aspect_ratio,
                surface,
            },
            (None, None) => TextureV::Cpfg {
                aspect: t.aspect_ratio,
                image_aspect,
            },
        });
    }
    Ok(g)
}

/// The view file's `hair:` axis files (thesis App. B): each template with its placement
/// probability, 1/n where none is given, all renormalized to sum to 1. A missing file is a
/// warning (its template is left out); a malformed one an error at its line.
fn hair_templates(
    s: &ViewSettings,
    g: &mut GeometrySettings,
    warnings: &mut Vec<String>,
) -> Result<(), Error> {
    let n = s.hairs.len();
    for (path, p) in &s.hairs {
        let Some(found) = locate(path, warnings) else {
            warnings.push(missing(path, "hair axis file"));
            continue;
        };
        let axis =
            sprig_companion::read_hair_axis(&found).map_err(|e| Error::plain(e.to_string()))?;
        g.hair_templates.push(sprig_scene::HairTemplate {
            vertices: axis.vertices,
            radius_scales: axis.radius_scales,
        });
        g.hair_probabilities
            .push(p.unwrap_or(1.0 / n as f64).max(0.0));
    }
    let total: f64 = g.hair_probabilities.iter().sum();
    if total > 0.0 {
        for p in &mut g.hair_probabilities {
            *p /= total;
        }
    } else if !g.hair_probabilities.is_empty() {
        warnings
            .push("the `hair:` probabilities are all 0: every template is equally likely".into());
        let k = g.hair_probabilities.len() as f64;
        g.hair_probabilities.iter_mut().for_each(|p| *p = 1.0 / k);
    }
    Ok(())
}

/// The view file's background scenes; a missing file is a warning.
pub(crate) fn backgrounds(
    s: &ViewSettings,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<BackgroundScene>, Error> {
    let mut out = Vec::new();
    for p in &s.background_scenes {
        let mut plain = Vec::new();
        let found = locate(p, &mut plain);
        warnings.extend(plain.into_iter().map(Warning::Message));
        let Some(path) = found else {
            warnings.push(Warning::Message(missing(p, "background scene")));
            continue;
        };
        let (bg, w) = read_background(&path)?;
        warnings.extend(w.into_iter().map(Warning::Diagnostic));
        out.push(bg);
    }
    Ok(out)
}

/// cpfg's grey for indices no loaded colormap covers (200, 200, 200).
fn grey() -> MaterialColor {
    MaterialColor::flat(Rgb::srgb([200.0 / 255.0; 3]))
}

/// The colour table from `-m`/`-mN` colormaps or the `-M` material table, by absolute
/// index (256·set + index), and the background colour (cpfg-view notes §5.1).
/// The material table's records as cpfg's `ambR(i)` … `coef(i)` read them (not
/// linearized); empty without a table. Problems were reported by [`colors`].
pub(crate) fn raw_materials(
    model_dir: &Path,
    args: &crate::CpfgArgs,
) -> Vec<sprig_lsystem::MaterialColors> {
    let Some(m) = &args.materials else {
        return Vec::new();
    };
    let Some(path) = locate(&model_dir.join(m), &mut Vec::new()) else {
        return Vec::new();
    };
    let Ok((mats, _)) = read_materials(&path) else {
        return Vec::new();
    };
    mats.iter()
        .map(|m| sprig_lsystem::MaterialColors {
            ambient: m.ambient.map(f64::from),
            diffuse: m.diffuse.map(f64::from),
            specular: m.specular.map(f64::from),
            shininess: f64::from(m.shininess),
        })
        .collect()
}

pub(crate) fn colors(
    model_dir: &Path,
    args: &crate::CpfgArgs,
    warnings: &mut Vec<String>,
) -> Result<(ColorTable, Color), Error> {
    if let Some(m) = &args.materials {
        let Some(path) = locate(&model_dir.join(m), warnings) else {
            warnings.push(missing(&model_dir.join(m), "material file"));
            return Ok((ColorTable::default(), [0.0; 3]));
        };
        let (mats, w) = read_materials(&path).map_err(|e| Error::plain(e.to_string()))?;
        warnings.extend(w.into_iter().map(|w| format!("{}: {w}", path.display())));
        let mut entries = vec![grey(); 256];
        entries.extend(mats);
        let table = ColorTable::new(false, entries);
        let background = table.get(256).emission;
        return Ok((table, background));
    }
    let mut entries: Vec<MaterialColor> = Vec::new();
    for (set, file) in &args.colormaps {
        let Some(path) = locate(&model_dir.join(file), warnings) else {
            warnings.push(missing(&model_dir.join(file), "colormap"));
            continue;
        };
        let map = read_colormap(&path).map_err(|e| Error::plain(e.to_string()))?;
        let base = 256 * *set as usize;
        if entries.len() < base + 256 {
            entries.resize(base + 256, grey());
        }
        for (i, c) in map.iter().enumerate() {
            entries[base + i] = MaterialColor::flat(Rgb::srgb(*c));
        }
    }
    if entries.is_empty() {
        return Ok((ColorTable::default(), [1.0; 3]));
    }
    let table = ColorTable::new(true, entries);
    let background = table.get(256).diffuse;
    Ok((table, background))
}

/// The camera of the view file (cpfg-view notes §3).
pub(crate) fn camera(s: &ViewSettings) -> Camera {
    let (_, up) = s.view_vectors();
    Camera {
        eye: f32x3(s.eye()),
        target: f32x3(s.view_reference_point),
        up: f32x3(up),
        projection: s.projection,
        fov: s.viewing_angle as f32,
        height: 2.0,
        scale: s.scale_factor as f32,
        view_box: s.view_box.map(|(min, max)| Bounds {
            min: f32x3(min),
            max: f32x3(max),
        }),
    }
}

/// The lights: the view file's `light:` lines, else one directional light from `light
/// direction:` with cpfg's default colours.
pub(crate) fn lights(s: &ViewSettings) -> Vec<Light> {
    if s.lights.is_empty() {
        return vec![Light {
            kind: LightKind::Directional {
                towards: f32x3(s.light_direction),
            },
            ambient: [1.0; 3],
            diffuse: [1.0; 3],
            specular: [1.0; 3],
            attenuation: [1.0, 0.0, 0.0],
        }];
    }
    s.lights
        .iter()
        .map(|l| Light {
            kind: if l.directional {
                LightKind::Directional {
                    towards: f32x3(l.position),
                }
            } else if l.spot.2 != 180.0 {
                LightKind::Spot {
                    position: f32x3(l.position),
                    direction: f32x3(l.spot.0),
                    exponent: l.spot.1 as f32,
                    cutoff: l.spot.2 as f32,
                }
            } else {
                LightKind::Point {
                    position: f32x3(l.position),
                }
            },
            ambient: f32x3(l.ambient),
            diffuse: f32x3(l.diffuse),
            specular: f32x3(l.specular),
            attenuation: f32x3(l.attenuation),
        })
        .collect()
}

/// Adds a background scene: its triangles as one mesh, cones and spheres as primitives,
/// its materials as further colour-table entries (colour 0 of the model where it has none).
fn add_background(scene: &mut Scene, bg: &BackgroundScene) {
    let first = scene.colors.len().max(257) as u16;
    if !bg.materials.is_empty() && scene.colors.len() < first as usize {
        // An empty table's entries are the grey that `ColorTable::get` gives.
        let fill = scene.colors.written(256).unwrap_or(scene.colors.get(256));
        scene.colors.resize(first as usize, fill);
    }
    let colormap = scene.colors.colormap;
    for m in &bg.materials {
        scene.colors.push(if colormap {
            MaterialColor::flat(m.diffuse())
        } else {
            *m
        });
    }
    let look = |scene: &mut Scene, material: Option<usize>| {
        let color = material.map_or(256, |k| first + k as u16);
        scene.appearance(Appearance {
            color,
            back_color: color,
            texture: None,
            material: None,
        })
    };
    let mut mesh = Mesh::new(MeshKind::Scenery);
    for item in &bg.items {
        match item {
            BackgroundItem::Triangles {
                positions,
                normals,
                material,
            } => {
                let a = look(scene, *material);
                for (tri, ns) in positions.chunks_exact(3).zip(normals.chunks_exact(3)) {
                    let base = mesh.positions.len() as u32;
                    for (p, n) in tri.iter().zip(ns) {
                        mesh.vertex(f32x3(*p), f32x3(*n), [0.0, 0.0], [0.0, 0.0, 0.0, 1.0]);
                    }
                    mesh.triangle([base, base + 1, base + 2], Side::Front, a, 0);
                }
            }
            BackgroundItem::Cone {
                base,
                top,
                base_radius,
                top_radius,
                material,
            } => {
                let appearance = look(scene, *material);
                scene.lines.push(Line {
                    start: f32x3(*base),
                    end: f32x3(*top),
                    width_start: 2.0 * *base_radius as f32,
                    width_end: 2.0 * *top_radius as f32,
                    appearance,
                    module: 0,
                });
                let axis: [f32; 3] = std::array::from_fn(|k| (top[k] - base[k]) as f32);
                for (c, r, sign) in [(base, base_radius, -1.0f32), (top, top_radius, 1.0)] {
                    if *r > 0.0 {
                        scene.discs.push(Disc {
                            center: f32x3(*c),
                            normal: axis.map(|x| x * sign),
                            radius: *r as f32,
                            facing_viewer: false,
                            appearance,
                            module: 0,
                        });
                    }
                }
            }
            BackgroundItem::Sphere {
                center,
                radius,
                material,
            } => {
                let appearance = look(scene, *material);
                scene.spheres.push(Sphere {
                    center: f32x3(*center),
                    radius: *radius as f32,
                    appearance,
                    module: 0,
                });
            }
        }
    }
    if !mesh.triangles.is_empty() {
        mesh.compute_tangents();
        scene.meshes.push(mesh);
    }
}

/// Every warning as sprig's commands print them: the derivation's (rendered with their
/// snippets) first, then the scene's with a `warning:` prefix; one per line.
pub fn warnings_report(derivation: &[String], plain: &[String]) -> String {
    let mut out = String::new();
    for w in derivation {
        out += w;
        if !w.ends_with('\n') {
            out.push('\n');
        }
    }
    for w in plain {
        out += &format!("warning: {w}\n");
    }
    out
}

/// A derived model, its scene built.
#[derive(Debug)]
pub struct Built {
    pub scene: Scene,
    /// Warnings of building the scene, as plain messages (no `warning:` prefix).
    pub warnings: Vec<String>,
    /// Warnings of the derivation (division by zero, unknown functions, …: once per
    /// place, with a count), rendered with their snippets as `sprig derive` prints them.
    pub derivation_warnings: Vec<String>,
    /// Material modules skipped for the target renderer, each `FILE:LINE:COL: MESSAGE`
    /// (no `note:` prefix).
    pub notes: Vec<String>,
    pub modules: usize,
    pub steps: u32,
}

impl Model {
    /// The shader descriptions: sprig's bundled ones, then the view file's `shader:` file
    /// (already resolved against the view file's folder by the view reader), whose
    /// descriptions take precedence.
    pub fn shaders(&self) -> Result<ShaderFile, Error> {
        let mut shaders = ShaderFile::defaults();
        if let Some(path) = &self.settings.shader {
            let own = ShaderFile::read(path).map_err(|e| Error::plain(e.join("\n")))?;
            shaders.extend(own);
        }
        Ok(shaders)
    }

    /// Material-module errors at their modules' places in the L-system file; the notes
    /// (skipped modules) as text.
    fn material_issues(&self, issues: &[MaterialIssue]) -> Result<Vec<String>, Error> {
        let mut errors = Vec::new();
        let mut notes = Vec::new();
        for i in issues {
            let origin = i.string.and_then(|s| self.lsystem.string_origin(s));
            if i.error {
                if errors.len() < 50 {
                    errors.push(Diagnostic::error(origin, i.message.clone()));
                }
            } else {
                let at = origin.and_then(|o| {
                    let f = self.lsystem.sources.get(o.file)?;
                    let (line, col) = f.line_col(o.offset);
                    Some(format!("{}:{line}:{col}: ", f.path.display()))
                });
                notes.push(format!("{}{}", at.unwrap_or_default(), i.message));
            }
        }
        notes.dedup();
        if errors.is_empty() {
            Ok(notes)
        } else {
            Err(Error::new(errors, self.lsystem.sources.clone()))
        }
    }

    /// Derives the model and interprets the final string into a scene (the homomorphism
    /// applies; the scene pass is the final interpretation pass).
    pub fn scene(&self, options: DeriveOptions) -> Result<Built, Error> {
        self.scene_for(options, Renderer::Sprig)
    }

    /// As [`Model::scene`], with material modules bound for `renderer` (thesis §4.4: only
    /// the shader descriptions for the target renderer apply).
    pub fn scene_for(&self, options: DeriveOptions, renderer: Renderer) -> Result<Built, Error> {
        let mut d = self.derivation(DeriveOptions {
            final_pass: false,
            ..options
        })?;
        d.run()?;
        let mut builder =
            SceneBuilder::new(Turtle::new(self.turtle.clone()), self.geometry.clone());
        builder.set_colors(self.colors.clone());
        if self.settings.material_modules {
            let shaders = self.shaders()?;
            let overrides = self
                .overrides()
                .iter()
                .map(|o| o.check(&shaders).map_err(|e| format!("`{o}`: {e}")))
                .collect::<Result<Vec<_>, _>>()
                .map_err(Error::plain)?;
            let mut binder = Binder::new(shaders, renderer);
            binder.asset_dir = Some(self.files.dir.clone());
            binder.overrides = overrides;
            let strings = self.lsystem.program.code.strings.clone();
            builder.set_material_modules(MaterialModules::new(binder, strings));
        }
        d.interpret(&mut builder)?;
        let derivation_warnings = d
            .warnings()
            .iter()
            .map(|w| w.render(&self.lsystem.sources))
            .collect();
        let notes = self.material_issues(builder.material_issues())?;
        let warnings = builder.warnings();
        let mut scene = builder.into_scene();
        scene.colors = self.colors.clone();
        scene.asset_dir = self.files.dir.clone();
        scene.textures = self
            .settings
            .textures
            .iter()
            .map(|t| t.path.clone())
            .collect();
        for bg in &self.backgrounds {
            add_background(&mut scene, bg);
        }
        scene.background = self.background;
        scene.camera = camera(&self.settings);
        scene.lights = lights(&self.settings);
        scene.render_mode = self.settings.render_mode;
        scene.diffuse_reflection = self.settings.diffuse_reflection as f32;
        scene.surface_ambient = self.settings.surface_ambient as f32;
        scene.surface_diffuse = self.settings.surface_diffuse as f32;
        Ok(Built {
            scene,
            warnings,
            derivation_warnings,
            notes,
            modules: d.module_count(),
            steps: d.step_count(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Model, find};

    fn folder(name: &str, files: &[(&str, &[u8])]) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sprig-model-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for (f, bytes) in files {
            std::fs::write(d.join(f), bytes).unwrap();
        }
        d
    }

    fn material(i: u8, diffuse: [u8; 3], emission: [u8; 3]) -> Vec<u8> {
        let mut r = vec![i, 0, 10, 10, 10];
        r.extend(diffuse);
        r.extend(emission);
        r.extend([0, 0, 0, 0]);
        r
    }

    #[test]
    fn materials_background_and_case_fallback() {
        let mut mat = material(0, [0, 0, 0], [255, 0, 0]);
        mat.extend(material(2, [0, 255, 0], [0, 0, 0]));
        let d = folder(
            "mat",
            &[
                (
                    "plant.l",
                    b"Lsystem: 1\nAxiom: ;(2)!(2)@Gsf(1)@Ge(1)\nendlsystem\n",
                ),
                ("plant.v", b"line style: cylinder\ncontour: 1 Leaf.con\n"),
                ("leaf.con", b"4 2 open\n0 0\n1 0\n2 0\n3 0\n"),
                ("plant.mat", &mat),
            ],
        );
        let model = Model::open(&d, None).unwrap();
        // The contour's name has the wrong case: found anyway, with a warning.
        assert_eq!(model.geometry.contours.len(), 1);
        assert!(
            model
                .warnings()
                .iter()
                .any(|w| matches!(w, Warning::Message(m) if m.starts_with('`')
                    && m.ends_with("leaf.con` (same name, other case)"))),
            "{:?}",
            model.warnings()
        );
        let built = model.scene(model.derive_options()).unwrap();
        let s = &built.scene;
        assert!(!s.colors.colormap);
        assert_eq!(s.background, [1.0, 0.0, 0.0]);
        let a = s.appearances[s.meshes[0].appearances[0] as usize];
        assert_eq!(a.color, 258);
        assert_eq!(s.colors.get(258).diffuse, [0.0, 1.0, 0.0]);
        assert_eq!(s.meshes[0].triangles.len(), 16);
    }

    #[test]
    fn colormaps_by_number_and_missing_files() {
        let mut map = vec![0u8; 768];
        map[0..3].copy_from_slice(&[255, 255, 255]);
        let d = folder(
            "map",
            &[
                ("a.l", b"Lsystem: 1\nAxiom: F\nendlsystem\n"),
                ("a.v", b"surface: s gone.s 1\nbackground scene: bg.dat\n"),
                ("a.map", &map),
                ("bg.dat", b"polygon 0 0 0 1 0 0 1 1 0\n"),
            ],
        );
        let mut files = find(&d.join("a.l")).unwrap();
        assert_eq!(files.args.colormaps, vec![(1, PathBuf::from("a.map"))]);
        files.args.colormaps.push((2, PathBuf::from("a.map")));
        let model = Model::load(files, None).unwrap();
        assert!(model.warnings().iter().any(|w| w.text().contains("gone.s")));
        let built = model.scene(model.derive_options()).unwrap();
        let s = &built.scene;
        assert!(s.colors.colormap);
        assert_eq!(s.colors.len(), 3 * 256);
        assert_eq!(s.background, [1.0, 1.0, 1.0]);
        // The background scene: one triangle in colour 0 of the model (absolute 256).
        let bg: Vec<_> = s
            .meshes
            .iter()
            .filter(|m| m.kind == MeshKind::Scenery)
            .collect();
        assert_eq!(bg.len(), 1);
        assert_eq!(s.appearances[bg[0].appearances[0] as usize].color, 256);
        assert_eq!(s.lines.len(), 1);
    }

    /// The view file is typed once (by `sprig-view`), so a bad turtle line is not warned
    /// about again by the turtle.
    #[test]
    fn a_bad_view_line_is_warned_about_once() {
        let d = folder(
            "once",
            &[
                ("a.l", b"Lsystem: 1\nAxiom: F\nendlsystem\n"),
                (
                    "a.v",
                    b"contour sides: many\ninitial color:\ntropism: E: 1\ncontour sides: 5\n",
                ),
            ],
        );
        let model = Model::open(&d, None).unwrap();
        // The headlines of the view file's warnings (the snippets quote neighbouring lines).
        let w: Vec<String> = model
            .warnings()
            .iter()
            .filter_map(|w| w.text().lines().next())
            .filter(|h| h.contains("a.v:"))
            .map(str::to_string)
            .collect();
        for (command, line) in [
            ("`contour sides:`", "a.v:1"),
            ("`initial color:`", "a.v:2"),
            ("`tropism:`", "a.v:3"),
        ] {
            let hits: Vec<_> = w.iter().filter(|h| h.contains(command)).collect();
            assert_eq!(hits.len(), 1, "{command}: {w:?}");
            assert!(hits[0].contains(line), "{hits:?}");
        }
        assert_eq!(w.len(), 3, "{w:?}");
        // The good line after the bad one still counts, for the turtle too.
        assert_eq!(model.turtle.contour_sides, 5);
        assert_eq!(model.turtle.initial_color, 128);
        assert!(model.turtle.movements.is_empty());
    }

    #[test]
    fn a_broken_surface_is_an_error_with_its_line() {
        let d = folder(
            "bad",
            &[
                ("a.l", b"Lsystem: 1\nAxiom: ~s\nendlsystem\n"),
                ("a.v", b"surface: s s.s 1\n"),
                ("s.s", b"0 1 0 1 0 1\nCONTACT POINT X: 0 Y: zero Z: 0\n"),
            ],
        );
        let e = Model::open(&d, None).unwrap_err().to_string();
        assert!(e.contains("s.s:2"), "{e}");
    }
}
