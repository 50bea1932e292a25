//! Wavefront OBJ with an MTL material library: positions, normals and texture coordinates
//! of every mesh (instances placed), lines as tapered cylinders, spheres and discs as
//! triangles. One material per appearance side, coloured from the colormap or material
//! table; faces are grouped by mesh (`o`) and by the module that made them is not kept
//! (OBJ has no place for it).

use sprig_scene::tessellate::{self, Vertex};
use sprig_scene::{AppearanceId, MaterialColor, Scene, Side};
use std::collections::BTreeSet;
use std::io::{self, Write};
use std::path::Path;

#[derive(Debug, Clone)]
pub struct ObjOptions {
    /// The MTL file name written into the OBJ (`mtllib`).
    pub mtl_name: String,
    /// Sides of the polygons of lines, discs and spheres.
    pub round_sides: usize,
}

impl Default for ObjOptions {
    fn default() -> Self {
        ObjOptions {
            mtl_name: "scene.mtl".into(),
            round_sides: 8,
        }
    }
}

/// Counts written so far (OBJ indices are global and 1-based).
#[derive(Default)]
struct Counter {
    v: usize,
    vt: usize,
    vn: usize,
}

fn material_name(appearance: AppearanceId, side: Side) -> String {
    match side {
        Side::Front => format!("a{appearance}"),
        Side::Back => format!("a{appearance}_back"),
    }
}

/// Writes the scene as OBJ to `obj` and its materials as MTL to `mtl`; returns the number
/// of materials.
pub fn write_obj(
    scene: &Scene,
    opts: &ObjOptions,
    obj: &mut dyn Write,
    mtl: &mut dyn Write,
) -> io::Result<usize> {
    let mut used: BTreeSet<(AppearanceId, bool)> = BTreeSet::new();
    writeln!(obj, "# sprig scene")?;
    writeln!(obj, "mtllib {}", opts.mtl_name)?;
    let mut n = Counter::default();
    for (k, mesh) in scene.world_meshes().enumerate() {
        writeln!(obj, "o mesh{k}")?;
        for p in &mesh.positions {
            writeln!(obj, "v {} {} {}", p[0], p[1], p[2])?;
        }
        for t in &mesh.uvs {
            writeln!(obj, "vt {} {}", t[0], t[1])?;
        }
        for q in &mesh.normals {
            writeln!(obj, "vn {} {} {}", q[0], q[1], q[2])?;
        }
        // Back faces share the vertices and shade with the turned normals, written after
        // the front ones.
        let two_sided = mesh.sides.contains(&Side::Back);
        if two_sided {
            for q in &mesh.normals {
                writeln!(obj, "vn {} {} {}", -q[0], -q[1], -q[2])?;
            }
        }
        let mut current: Option<(AppearanceId, Side)> = None;
        for (i, t) in mesh.triangles.iter().enumerate() {
            let key = (mesh.appearances[i], mesh.sides[i]);
            if current != Some(key) {
                writeln!(obj, "usemtl {}", material_name(key.0, key.1))?;
                used.insert((key.0, key.1 == Side::Back));
                current = Some(key);
            }
            let turned = if mesh.sides[i] == Side::Back {
                mesh.normals.len()
            } else {
                0
            };
            let f = |x: u32| {
                let (v, vt, vn) = (
                    n.v + x as usize + 1,
                    n.vt + x as usize + 1,
                    n.vn + turned + x as usize + 1,
                );
                format!("{v}/{vt}/{vn}")
            };
            writeln!(obj, "f {} {} {}", f(t[0]), f(t[1]), f(t[2]))?;
        }
        n.v += mesh.positions.len();
        n.vt += mesh.uvs.len();
        n.vn += mesh.normals.len() * if two_sided { 2 } else { 1 };
    }
    let mut tris: Vec<[Vertex; 3]> = Vec::new();
    let mut groups: Vec<(AppearanceId, Vec<[Vertex; 3]>)> = Vec::new();
    for l in &scene.lines {
        tris.clear();
        tessellate::cylinder(
            l.start,
            l.end,
            l.width_start / 2.0,
            l.width_end / 2.0,
            opts.round_sides,
            &mut tris,
        );
        groups.push((l.appearance, tris.clone()));
    }
    for s in &scene.spheres {
        tris.clear();
        tessellate::sphere(
            s.center,
            s.radius,
            opts.round_sides / 2 + 1,
            opts.round_sides,
            &mut tris,
        );
        groups.push((s.appearance, tris.clone()));
    }
    for d in &scene.discs {
        tris.clear();
        tessellate::disc(
            d.center,
            d.normal,
            d.radius,
            opts.round_sides * 2,
            &mut tris,
        );
        groups.push((d.appearance, tris.clone()));
    }
    if !groups.is_empty() {
        writeln!(obj, "o primitives")?;
    }
    for (appearance, tris) in &groups {
        writeln!(obj, "usemtl {}", material_name(*appearance, Side::Front))?;
        used.insert((*appearance, false));
        for t in tris {
            for v in t {
                writeln!(
                    obj,
                    "v {} {} {}",
                    v.position[0], v.position[1], v.position[2]
                )?;
                writeln!(obj, "vn {} {} {}", v.normal[0], v.normal[1], v.normal[2])?;
            }
            writeln!(
                obj,
                "f {}//{} {}//{} {}//{}",
                n.v + 1,
                n.vn + 1,
                n.v + 2,
                n.vn + 2,
                n.v + 3,
                n.vn + 3
            )?;
            n.v += 3;
            n.vn += 3;
        }
    }
    write_hairs(scene, obj, &mut n, &mut used)?;
    writeln!(mtl, "# sprig materials")?;
    let materials = used.len();
    for (appearance, back) in used {
        let a = scene
            .appearances
            .get(appearance as usize)
            .copied()
            .unwrap_or_default();
        let index = if back { a.back_color } else { a.color };
        let side = if back { Side::Back } else { Side::Front };
        write_material(
            mtl,
            &material_name(appearance, side),
            &scene.colors.get(index),
        )?;
    }
    Ok(materials)
}

/// The OBJ exporter: `path` and its `.mtl` beside it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Obj;

impl crate::Exporter for Obj {
    fn export(
        &self,
        scene: &Scene,
        path: &Path,
        opts: &crate::ExportOptions,
        _: Option<&dyn crate::Baker>,
    ) -> Result<crate::Written, String> {
        let mtl = path.with_extension("mtl");
        let mtl_name = mtl
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene.mtl".into());
        let obj_opts = ObjOptions {
            mtl_name,
            round_sides: opts.round_sides.clamp(3, 256),
        };
        let (mut obj, mut m) = (crate::create(path)?, crate::create(&mtl)?);
        let materials = write_obj(scene, &obj_opts, &mut obj, &mut m)
            .and_then(|n| obj.flush().and(m.flush()).map(|_| n))
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        Ok(crate::Written {
            files: vec![path.to_path_buf(), mtl],
            triangles: scene.triangle_count(),
            materials,
            hairs: scene.hairs.len(),
            warnings: Vec::new(),
        })
    }
}

fn write_material(mtl: &mut dyn Write, name: &str, m: &MaterialColor) -> io::Result<()> {
    writeln!(mtl, "newmtl {name}")?;
    writeln!(mtl, "Ka {} {} {}", m.ambient[0], m.ambient[1], m.ambient[2])?;
    writeln!(mtl, "Kd {} {} {}", m.diffuse[0], m.diffuse[1], m.diffuse[2])?;
    writeln!(
        mtl,
        "Ks {} {} {}",
        m.specular[0], m.specular[1], m.specular[2]
    )?;
    if m.emission.iter().any(|&e| e > 0.0) {
        writeln!(
            mtl,
            "Ke {} {} {}",
            m.emission[0], m.emission[1], m.emission[2]
        )?;
    }
    // OBJ's Ns runs 0..1000 like OpenGL's shininess 0..128 scaled.
    writeln!(mtl, "Ns {}", m.shininess)?;
    writeln!(mtl, "d {}", 1.0 - m.transparency)?;
    writeln!(mtl, "illum 2")?;
    writeln!(mtl)
}

/// Hairs (thesis Ch. 7) as one OBJ polyline (`l`) each, base first, in the object
/// `hairs`, grouped by material. OBJ has no radius: the polylines carry the axes only.
fn write_hairs(
    scene: &Scene,
    obj: &mut dyn Write,
    n: &mut Counter,
    used: &mut BTreeSet<(AppearanceId, bool)>,
) -> std::io::Result<()> {
    if scene.hairs.is_empty() {
        return Ok(());
    }
    writeln!(obj, "o hairs")?;
    let mut order: Vec<usize> = (0..scene.hairs.len()).collect();
    order.sort_by_key(|&i| scene.hairs[i].appearance);
    let mut current = None;
    for i in order {
        let h = &scene.hairs[i];
        let Some(t) = scene.hair_templates.get(h.template as usize) else {
            continue;
        };
        if current != Some(h.appearance) {
            writeln!(obj, "usemtl {}", material_name(h.appearance, Side::Front))?;
            used.insert((h.appearance, false));
            current = Some(h.appearance);
        }
        let first = n.v + 1;
        let mut count = 0;
        for (p, _) in h.vertices(t) {
            writeln!(obj, "v {} {} {}", p.x, p.y, p.z)?;
            count += 1;
        }
        write!(obj, "l")?;
        for k in 0..count {
            write!(obj, " {}", first + k)?;
        }
        writeln!(obj)?;
        n.v += count;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_scene::{Appearance, ColorTable, Line, Mesh, MeshKind};

    fn scene() -> Scene {
        let mut s = Scene::default();
        let a = s.appearance(Appearance {
            color: 257,
            back_color: 258,
            ..Appearance::default()
        });
        s.colors = ColorTable::new(
            false,
            (0..300)
                .map(|i| MaterialColor::flat([i as f32 / 300.0, 0.5, 0.25]))
                .collect(),
        );
        let mut m = Mesh::new(MeshKind::GeneralizedCylinder { open: true });
        for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            m.vertex(p, [0.0, 0.0, 1.0], [p[0], p[1]], [1.0, 0.0, 0.0, 1.0]);
        }
        m.triangle([0, 1, 2], Side::Front, a, 0);
        m.triangle([0, 2, 1], Side::Back, a, 0);
        s.meshes.push(m);
        s.lines.push(Line {
            start: [0.0; 3],
            end: [0.0, 1.0, 0.0],
            width_start: 0.1,
            width_end: 0.1,
            appearance: a,
            module: 0,
        });
        s
    }

    #[test]
    fn two_sided_meshes_turn_the_back_normals() {
        let (mut obj, mut mtl) = (Vec::new(), Vec::new());
        let opts = ObjOptions {
            round_sides: 4,
            ..ObjOptions::default()
        };
        write_obj(&scene(), &opts, &mut obj, &mut mtl).unwrap();
        let obj = String::from_utf8(obj).unwrap();
        let mtl = String::from_utf8(mtl).unwrap();
        let count = |p: &str| obj.lines().filter(|l| l.starts_with(p)).count();
        // 3 mesh vertices + 4-sided tube (2 triangles a side, 3 vertices each).
        assert_eq!(count("v "), 3 + 4 * 2 * 3);
        assert_eq!(count("vt "), 3);
        assert_eq!(count("vn "), 6 + 4 * 2 * 3);
        assert_eq!(count("f "), 2 + 8);
        let faces: Vec<&str> = obj.lines().filter(|l| l.starts_with("f ")).collect();
        assert_eq!(faces[0], "f 1/1/1 2/2/2 3/3/3");
        assert_eq!(faces[1], "f 1/1/4 3/3/6 2/2/5");
        assert!(obj.contains("vn -0 -0 -1"));
        // Front and back materials from the colour table's entries 257 and 258.
        assert!(mtl.contains("newmtl a0\n") && mtl.contains("newmtl a0_back\n"));
        assert!(mtl.contains(&format!("Kd {} 0.5 0.25", 257.0f32 / 300.0)));
        assert!(mtl.contains(&format!("Kd {} 0.5 0.25", 258.0f32 / 300.0)));
    }
}
