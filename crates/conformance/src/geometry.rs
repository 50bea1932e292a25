//! Geometry against cpfg's own: `geometry/summary.json` gives, per model, the number, total
//! area and bounding box of the triangles cpfg wrote to Rayshade (generalized cylinders in
//! `line style: cylinder`, surface definitions, background scenes) and its primitive
//! counts. sprig's scene is compared with them: bounding box within 2 % of the diagonal,
//! area within 3 % (issue 3's criteria), and the counts of lines, spheres and discs.

use crate::{Case, load_case};
use sprig_model::GeometrySettings;
use sprig_scene::{Bounds, MeshKind, Scene, Side};
use std::path::Path;

/// The triangles of one side of the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Triangles {
    pub count: usize,
    pub area: f64,
    pub bounds: Option<([f64; 3], [f64; 3])>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Within both tolerances.
    Pass,
    /// Outside one of them: what differs.
    Differs(String),
    /// cpfg wrote no triangles: nothing to compare.
    NoTriangles,
    /// sprig or the suite could not produce a scene.
    Failed(String),
}

#[derive(Debug, Clone)]
pub struct GeometryResult {
    pub id: String,
    pub verdict: Verdict,
    pub sprig: Triangles,
    pub cpfg: Triangles,
    /// (sprig, cpfg) counts of lines (cylinders and cones), spheres, discs, polygons.
    pub primitives: [(usize, usize); 4],
}

impl GeometryResult {
    pub fn primitives_match(&self) -> bool {
        self.primitives.iter().all(|(a, b)| a == b)
    }
}

/// The triangles sprig has where cpfg writes `triangle`s: generalized cylinders (one
/// triangle per face, so front faces only), background scenes, and the surface definitions cpfg writes as plain
/// triangles in local coordinates (every surface whose `surface:` line names a texture,
/// placed or not).
pub fn sprig_triangles(scene: &Scene, geometry: &GeometrySettings) -> Triangles {
    let mut t = Triangles::default();
    let mut b = Bounds::default();
    for def in geometry.surfaces.iter().filter(|s| s.texture.is_some()) {
        let (sp, tp) = def.precision;
        let sm = def.surface.tessellate(def.size, sp, tp, def.per_surface_uv);
        for tri in &sm.triangles {
            let [p, q, r] = tri.map(|k| sm.positions[k as usize]);
            let (u, v) = (
                [0, 1, 2].map(|k| q[k] - p[k]),
                [0, 1, 2].map(|k| r[k] - p[k]),
            );
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            t.count += 1;
            t.area += 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            for c in [p, q, r] {
                b.extend(c.map(|x| x as f32));
            }
        }
    }
    let meshes = scene.meshes.iter().filter(|m| {
        matches!(
            m.kind,
            MeshKind::GeneralizedCylinder { .. } | MeshKind::Scenery
        )
    });
    for m in meshes {
        for i in 0..m.triangles.len() {
            if m.sides[i] != Side::Front {
                continue;
            }
            t.count += 1;
            t.area += m.triangle_area(i);
            for &v in &m.triangles[i] {
                b.extend(m.positions[v as usize]);
            }
        }
    }
    if !b.is_empty() {
        t.bounds = Some((b.min.map(f64::from), b.max.map(f64::from)));
    }
    t
}

fn summary_of(root: &Path, id: &str) -> Result<serde_json::Value, String> {
    let path = root.join("geometry/summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let all: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    all.get(id)
        .cloned()
        .ok_or_else(|| format!("no summary for {id}"))
}

fn cpfg_triangles(s: &serde_json::Value) -> Triangles {
    let count = s["triangles"].as_u64().unwrap_or(0) as usize;
    let area = s["triangle_area"].as_f64().unwrap_or(0.0);
    let corner = |v: &serde_json::Value| -> Option<[f64; 3]> {
        let a = v.as_array()?;
        Some([
            a.first()?.as_f64()?,
            a.get(1)?.as_f64()?,
            a.get(2)?.as_f64()?,
        ])
    };
    let bounds = s["bbox"]
        .as_array()
        .and_then(|b| Some((corner(b.first()?)?, corner(b.get(1)?)?)));
    Triangles {
        count,
        area,
        bounds,
    }
}

/// The verdict of issue 3's criteria.
pub fn judge(sprig: &Triangles, cpfg: &Triangles) -> Verdict {
    let Some((lo, hi)) = cpfg.bounds.filter(|_| cpfg.count > 0) else {
        return Verdict::NoTriangles;
    };
    let Some((slo, shi)) = sprig.bounds else {
        return Verdict::Differs(format!("sprig has no triangles, cpfg {}", cpfg.count));
    };
    let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let corner = (0..3)
        .map(|k| (slo[k] - lo[k]).abs().max((shi[k] - hi[k]).abs()))
        .fold(0.0, f64::max);
    let area = (sprig.area - cpfg.area).abs() / cpfg.area.max(1e-30);
    let mut problems = Vec::new();
    if corner > 0.02 * diag {
        problems.push(format!(
            "bounding box off by {:.2} % of the diagonal",
            100.0 * corner / diag.max(1e-30)
        ));
    }
    if area > 0.03 {
        problems.push(format!(
            "area {:.6} vs cpfg {:.6} ({:+.2} %)",
            sprig.area,
            cpfg.area,
            100.0 * (sprig.area - cpfg.area) / cpfg.area
        ));
    }
    if problems.is_empty() {
        Verdict::Pass
    } else {
        Verdict::Differs(problems.join("; "))
    }
}

/// Builds a case's scene and compares it with cpfg's geometry; a small preview is drawn
/// and the OBJ export written (to nowhere) too, so that every model is shown to work.
pub fn run_geometry(root: &Path, case: &Case) -> GeometryResult {
    let mut result = GeometryResult {
        id: case.id.clone(),
        verdict: Verdict::NoTriangles,
        sprig: Triangles::default(),
        cpfg: Triangles::default(),
        primitives: [(0, 0); 4],
    };
    let summary = match summary_of(root, &case.id) {
        Ok(s) => s,
        Err(e) => {
            result.verdict = Verdict::Failed(e);
            return result;
        }
    };
    let built = load_case(case).and_then(|(model, opts, scratch)| {
        let b = model
            .scene(opts)
            .map_err(|e| e.to_string().lines().next().unwrap_or("").to_string());
        let _ = std::fs::remove_dir_all(&scratch);
        Ok((model, b?))
    });
    let (model, built) = match built {
        Ok(x) => x,
        Err(e) => {
            result.verdict = Verdict::Failed(e);
            return result;
        }
    };
    let scene = &built.scene;
    let _ = sprig_preview::render(
        scene,
        &sprig_preview::Options {
            width: 48,
            height: 48,
            supersample: 1,
            ..Default::default()
        },
    );
    if let Err(e) = sprig_export::write_obj(
        scene,
        &sprig_export::ObjOptions::default(),
        &mut std::io::sink(),
        &mut std::io::sink(),
    ) {
        result.verdict = Verdict::Failed(format!("OBJ export: {e}"));
        return result;
    }
    result.sprig = sprig_triangles(scene, &model.geometry);
    result.cpfg = cpfg_triangles(&summary);
    let kind = |k: &str| summary["kinds"][k].as_u64().unwrap_or(0) as usize;
    result.primitives = [
        (scene.lines.len(), kind("cylinder") + kind("cone")),
        (scene.spheres.len(), kind("sphere")),
        (scene.discs.len(), kind("disc")),
        (
            scene
                .meshes
                .iter()
                .filter(|m| m.kind == MeshKind::Polygon)
                .count(),
            kind("poly"),
        ),
    ];
    result.verdict = judge(&result.sprig, &result.cpfg);
    result
}
