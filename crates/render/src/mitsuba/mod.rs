//! Mitsuba 3 scenes: the exact triangles, spheres, materials, camera and lights the built-in
//! path tracer renders ([`crate::Prepared`]), as a `scene.xml` with binary PLY meshes
//! beside it, so that both renderers can be compared sample for sample.
//!
//! * Meshes: one PLY per material (positions, normals, uv); materials as `twosided`
//!   `diffuse` (front and back reflectance). Phong's specular part has no Mitsuba 3
//!   counterpart here and is dropped with a warning.
//! * The sun: an emitting sphere 10⁴ scene sizes away with the sun's angular size and
//!   radiance; sphere lights as emitting spheres.
//! * The sky: `constant` for a uniform sky; any other sky baked into an equirectangular
//!   `sky.exr` for an `envmap`, dark below the horizon.
//! * Camera: `perspective` (vertical field of view) or `orthographic`, `tent` filter, the
//!   `path` integrator with the same depth.
//! * Hairs: `bsplinecurve` shapes (one text file of `x y z radius` lines per material, a
//!   blank line between hairs) with Mitsuba's `hair` BSDF, Chiang et al. 2016, the model
//!   of sprig's `hair` node with `model = 1`; Kajiya–Kay hairs go as that model of their
//!   colour, with a warning. Each vertex of a hair's polyline is written three times: a
//!   uniform cubic B-spline whose control points come in threes is the polyline itself
//!   (each piece blends two vertices with the same weights for place and radius, so the
//!   radius stays linear along each segment). Not `linearcurve`: Mitsuba 3.9 gives its
//!   hits no tangent (dp/du = 0) and an arbitrary shading frame, and its `hair` BSDF
//!   takes the frame's t as the fibre's direction, so hairs that do not run along y shade
//!   wrongly (a tuft of straight hairs was 7 % too bright, twice too bright in sun light
//!   alone).

mod lobes;

use crate::light::Sky;
use crate::math::Vec3;
use crate::{Background, Mode, Prepared, RenderSettings};
use sprig_export::Written;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// The plugin name of Lambert reflection plus Lambert transmission (Mitsuba 3 has no
/// diffuse transmitter; scripts/mitsuba_sprig.py registers one).
pub const TRANSLUCENT: &str = "sprig_translucent";

fn v3(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

/// The Mitsuba 3 exporter of `sprig export -o scene.xml`: prepares the scene for the path
/// tracer with `settings` (camera, size, samples, lights) and writes what it would render.
#[derive(Debug, Clone)]
pub struct Mitsuba {
    pub settings: RenderSettings,
}

impl sprig_export::Exporter for Mitsuba {
    fn export(
        &self,
        scene: &sprig_scene::Scene,
        path: &Path,
        _: &sprig_export::ExportOptions,
        _: Option<&dyn sprig_export::Baker>,
    ) -> Result<Written, String> {
        let p = crate::prepare(scene, &self.settings)?;
        let mut w = write_mitsuba(&p, &self.settings, path)?;
        w.warnings.splice(0..0, p.warnings);
        Ok(w)
    }
}

/// Writes `xml` (and its meshes and sky beside it).
pub fn write_mitsuba(p: &Prepared, s: &RenderSettings, xml: &Path) -> Result<Written, String> {
    let dir = sprig_export::output_folder(xml)?;
    let stem = xml
        .file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let mesh_dir = format!("{stem}-meshes");
    std::fs::create_dir_all(dir.join(&mesh_dir))
        .map_err(|e| format!("cannot create `{}`: {e}", dir.join(&mesh_dir).display()))?;
    let mut warnings = Vec::new();
    let mut out = String::new();
    let _ = writeln!(out, "<scene version=\"3.0.0\">");
    if s.mode != Mode::Path {
        warnings.push(
            "the Mitsuba scene uses global illumination (`path`), not direct or ambient light"
                .into(),
        );
    }
    // sprig counts bounces after the camera segment; Mitsuba counts segments.
    let _ = writeln!(
        out,
        "  <integrator type=\"path\">\n    <integer name=\"max_depth\" value=\"{}\"/>\n    <integer name=\"rr_depth\" value=\"{}\"/>\n  </integrator>",
        s.max_depth + 1,
        crate::integrator::RR_DEPTH + 1
    );
    write_sensor(&mut out, p, s);
    let materials = write_materials_and_meshes(&mut out, p, dir, &mesh_dir, &mut warnings)?;
    let hairs = write_hairs(&mut out, p, dir, &mesh_dir, &mut warnings)?;
    write_lights(&mut out, p, dir, &stem, &mut warnings)?;
    if let Background::Color(c) = p.background
        && c != Vec3::ZERO
    {
        warnings.push(
            "Mitsuba shows the sky where rays miss; render sprig with the sky as background to compare"
                .into(),
        );
    }
    let _ = writeln!(out, "</scene>");
    std::fs::write(xml, out).map_err(|e| format!("cannot write `{}`: {e}", xml.display()))?;
    Ok(Written {
        files: vec![xml.to_path_buf(), dir.join(&mesh_dir)],
        triangles: p.scene.tris.len(),
        materials,
        hairs,
        warnings,
    })
}

fn write_sensor(out: &mut String, p: &Prepared, s: &RenderSettings) {
    let c = &p.camera;
    let eye = c.eye();
    let up = c.up();
    let film = format!(
        "    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"{}\"/>\n      <integer name=\"height\" value=\"{}\"/>\n      <string name=\"pixel_format\" value=\"rgb\"/>\n      <rfilter type=\"tent\"/>\n    </film>\n    <sampler type=\"independent\">\n      <integer name=\"sample_count\" value=\"{}\"/>\n    </sampler>",
        s.width, s.height, s.spp
    );
    if c.is_perspective() {
        let target = eye + c.forward();
        let _ = writeln!(
            out,
            "  <sensor type=\"perspective\">\n    <string name=\"fov_axis\" value=\"y\"/>\n    <float name=\"fov\" value=\"{}\"/>\n    <float name=\"near_clip\" value=\"0.001\"/>\n    <float name=\"far_clip\" value=\"1e7\"/>\n    <transform name=\"to_world\">\n      <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>\n    </transform>\n{film}\n  </sensor>",
            c.fov_y(),
            v3(eye),
            v3(target),
            v3(up)
        );
    } else {
        let ((cx, cy), (hw, hh)) = c.window();
        let origin = eye + c.right() * cx + up * cy - c.forward() * c.back();
        let _ = writeln!(
            out,
            "  <sensor type=\"orthographic\">\n    <float name=\"near_clip\" value=\"0.001\"/>\n    <float name=\"far_clip\" value=\"1e7\"/>\n    <transform name=\"to_world\">\n      <scale x=\"{hw}\" y=\"{hh}\"/>\n      <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>\n    </transform>\n{film}\n  </sensor>",
            v3(origin),
            v3(origin + c.forward()),
            v3(up)
        );
    }
}

/// One side's BSDF: Lambert, or `roughplastic` where the material has a Phong lobe
/// (Walter et al. 2007's Beckmann width for exponent n).
fn side_bsdf(m: &crate::bsdf::Material, reflectance: &str, gain: f32) -> String {
    if m.specular == Vec3::ZERO {
        return format!("<bsdf type=\"diffuse\">{reflectance}</bsdf>");
    }
    let alpha = (2.0 / (m.exponent.max(0.0) + 2.0)).sqrt();
    let reflectance = reflectance.replace("name=\"reflectance\"", "name=\"diffuse_reflectance\"");
    format!(
        "<bsdf type=\"roughplastic\"><string name=\"distribution\" value=\"beckmann\"/><float name=\"alpha\" value=\"{alpha}\"/><float name=\"int_ior\" value=\"1.5\"/>{reflectance}<rgb name=\"specular_reflectance\" value=\"{}\"/></bsdf>",
        v3((m.specular * gain).min(Vec3::ONE))
    )
}

/// One mesh corner: position, normal, uv.
type Corner = ([f32; 3], [f32; 3], [f32; 2]);

/// One binary PLY with `(position, normal, uv)` per corner.
fn write_ply(path: &Path, corners: &[Corner]) -> Result<(), String> {
    let f = std::fs::File::create(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let n = corners.len();
    let head = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        n / 3
    );
    let io = |e: std::io::Error| format!("cannot write `{}`: {e}", path.display());
    w.write_all(head.as_bytes()).map_err(io)?;
    for (p, nn, uv) in corners {
        for x in p.iter().chain(nn).chain(uv) {
            w.write_all(&x.to_le_bytes()).map_err(io)?;
        }
    }
    for t in 0..n / 3 {
        w.write_all(&[3u8]).map_err(io)?;
        for k in 0..3 {
            w.write_all(&((3 * t + k) as i32).to_le_bytes())
                .map_err(io)?;
        }
    }
    w.flush().map_err(io)
}

fn write_materials_and_meshes(
    out: &mut String,
    p: &Prepared,
    dir: &Path,
    mesh_dir: &str,
    warnings: &mut Vec<String>,
) -> Result<usize, String> {
    let rs = &p.scene;
    let mut groups: BTreeMap<(u32, u32), Vec<Corner>> = BTreeMap::new();
    for t in &rs.tris {
        let g = groups.entry((t.front, t.back)).or_default();
        for k in 0..3 {
            g.push((t.p[k].to_array(), t.n[k].to_array(), t.uv[k].to_array()));
        }
    }
    if rs.materials.iter().any(|m| m.specular != Vec3::ZERO) {
        warnings.push(
            "Phong materials go to Mitsuba as `roughplastic` (Beckmann α = √(2/(n+2)), index 1.5): their highlights are close, not equal".into(),
        );
    }
    if rs.materials.iter().any(|m| m.transmission != Vec3::ZERO) {
        warnings.push(format!(
            "translucent materials use the `{TRANSLUCENT}` BSDF, a Python plugin: run `import mitsuba_sprig` (scripts/mitsuba_sprig.py) after choosing a variant"
        ));
    }
    let mut masked = false;
    for (k, ((front, back), corners)) in groups.iter().enumerate() {
        let name = format!("{mesh_dir}/m{k}.ply");
        write_ply(&dir.join(&name), corners)?;
        let m = &rs.materials[*front as usize];
        let looks = lobes::Looks::new(rs, *front, *back, corners);
        let texture = |what: &str, side: &str, texels: Vec<Vec3>| -> Result<String, String> {
            let file = format!("{mesh_dir}/m{k}{side}_{what}.exr");
            lobes::write_exr(&dir.join(&file), &texels)?;
            Ok(format!(
                "<texture type=\"bitmap\" name=\"{what}\"><string name=\"filename\" value=\"{file}\"/></texture>"
            ))
        };
        let rgb = |what: &str, c: Vec3| format!("<rgb name=\"{what}\" value=\"{}\"/>", v3(c));
        let reflectance = |back: bool| -> Result<String, String> {
            match looks.reflectance(back) {
                lobes::Map::Constant(c) => Ok(rgb("reflectance", c)),
                lobes::Map::Texels(t) => texture("reflectance", if back { "_back" } else { "" }, t),
            }
        };
        let bsdf = if m.transmission != Vec3::ZERO || looks.transmits() {
            // Lambert reflection and transmission on both sides (the front's values).
            let transmittance = match looks.transmittance() {
                lobes::Map::Constant(c) => rgb("transmittance", c),
                lobes::Map::Texels(t) => texture("transmittance", "", t)?,
            };
            format!(
                "    <bsdf type=\"{TRANSLUCENT}\">\n      {}\n      {transmittance}\n    </bsdf>",
                reflectance(false)?
            )
        } else {
            let (f, b) = (reflectance(false)?, reflectance(true)?);
            format!(
                "    <bsdf type=\"twosided\">\n      {}\n      {}\n    </bsdf>",
                side_bsdf(&rs.materials[*front as usize], &f, looks.mean_gain()),
                side_bsdf(&rs.materials[*back as usize], &b, looks.mean_gain())
            )
        };
        // Light passing the leaf unscattered goes through a `mask`, which scales what
        // it wraps by its opacity: the lobes inside carry 1/opacity (`Looks`).
        let opacity = looks.opacity();
        if opacity.is_some() && !masked {
            masked = true;
            warnings.push(
                "leaf transparency goes to Mitsuba as a `mask` (light passing straight through): the fuzzy-translucency cone is lost".into(),
            );
        }
        let bsdf = match opacity {
            None => bsdf,
            Some(lobes::Map::Constant(o)) => format!(
                "    <bsdf type=\"mask\">\n      <float name=\"opacity\" value=\"{}\"/>\n{bsdf}\n    </bsdf>",
                o.x
            ),
            Some(lobes::Map::Texels(t)) => format!(
                "    <bsdf type=\"mask\">\n      {}\n{bsdf}\n    </bsdf>",
                texture("opacity", "", t)?
            ),
        };
        let _ = writeln!(
            out,
            "  <shape type=\"ply\">\n    <string name=\"filename\" value=\"{name}\"/>\n    <boolean name=\"face_normals\" value=\"false\"/>\n{bsdf}\n  </shape>"
        );
    }
    for s in rs.spheres.iter().filter(|s| s.light.is_none()) {
        let _ = writeln!(
            out,
            "  <shape type=\"sphere\">\n    <point name=\"center\" value=\"{}\"/>\n    <float name=\"radius\" value=\"{}\"/>\n    <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"{}\"/></bsdf>\n  </shape>",
            v3(s.center),
            s.radius,
            v3(rs.materials[s.material as usize].diffuse)
        );
    }
    Ok(groups.len())
}

/// Hairs as `bsplinecurve` shapes, one per material: segments that continue each other
/// (as a hair's do, in order) are joined into one polyline, each vertex written three
/// times (see the module doc).
fn write_hairs(
    out: &mut String,
    p: &Prepared,
    dir: &Path,
    mesh_dir: &str,
    warnings: &mut Vec<String>,
) -> Result<usize, String> {
    use crate::hair_bsdf::HairModel;
    let rs = &p.scene;
    let mut groups: BTreeMap<u32, String> = BTreeMap::new();
    let mut last: Option<(u32, Vec3)> = None;
    let mut hairs = 0;
    for (seg, &m) in rs.curves.iter().zip(&rs.curve_materials) {
        let text = groups.entry(m).or_default();
        let continues = last.is_some_and(|(lm, end)| lm == m && end == seg.p0);
        if !continues {
            hairs += 1;
            if !text.is_empty() {
                text.push('\n');
            }
            control_point(text, seg.p0, seg.r0);
        }
        control_point(text, seg.p1, seg.r1);
        last = Some((m, seg.p1));
    }
    for (k, (m, text)) in groups.iter().enumerate() {
        let name = format!("{mesh_dir}/hairs{k}.txt");
        std::fs::write(dir.join(&name), text)
            .map_err(|e| format!("cannot write `{}`: {e}", dir.join(&name).display()))?;
        let params = rs.materials[*m as usize].hair_params();
        let c = match params.model {
            HairModel::Chiang(c) => c,
            HairModel::KajiyaKay => {
                warnings.push("Kajiya–Kay hairs are exported as Mitsuba's `hair` (Chiang et al. 2016) of the same colour".into());
                crate::hair_chiang::ChiangParams::from_color(params.diffuse, 0.3, 1.55, 2.0)
            }
        };
        let _ = writeln!(
            out,
            "  <shape type=\"bsplinecurve\">\n    <string name=\"filename\" value=\"{name}\"/>\n    <bsdf type=\"hair\">\n      <float name=\"longitudinal_roughness\" value=\"{}\"/>\n      <float name=\"azimuthal_roughness\" value=\"{}\"/>\n      <float name=\"scale_tilt\" value=\"{}\"/>\n      <float name=\"int_ior\" value=\"{}\"/>\n      <rgb name=\"sigma_a\" value=\"{}\"/>\n    </bsdf>\n  </shape>",
            c.beta_m,
            c.beta_n,
            c.alpha.to_degrees(),
            c.eta,
            v3(c.sigma_a)
        );
    }
    Ok(hairs)
}

/// A polyline vertex as three equal B-spline control points.
fn control_point(text: &mut String, p: Vec3, r: f32) {
    for _ in 0..3 {
        let _ = writeln!(text, "{} {} {} {}", p.x, p.y, p.z, r);
    }
}

fn emitting_sphere(out: &mut String, c: Vec3, r: f32, radiance: Vec3) {
    let _ = writeln!(
        out,
        "  <shape type=\"sphere\">\n    <point name=\"center\" value=\"{}\"/>\n    <float name=\"radius\" value=\"{}\"/>\n    <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0\"/></bsdf>\n    <emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>\n  </shape>",
        v3(c),
        r,
        v3(radiance)
    );
}

fn write_lights(
    out: &mut String,
    p: &Prepared,
    dir: &Path,
    stem: &str,
    warnings: &mut Vec<String>,
) -> Result<(), String> {
    let (lo, hi) = p.scene.bounds;
    let (centre, size) = if lo.x.is_finite() {
        ((lo + hi) / 2.0, (hi - lo).length().max(1e-3))
    } else {
        (Vec3::ZERO, 1.0)
    };
    for sun in &p.lights.suns {
        let d = size * 1e4;
        let r = d * (1.0 - sun.cos_max * sun.cos_max).sqrt() / sun.cos_max;
        emitting_sphere(out, centre + sun.direction * d, r, sun.radiance);
    }
    for l in &p.lights.spheres {
        emitting_sphere(out, l.center, l.radius, l.radiance);
    }
    match &p.lights.sky {
        Sky::None => {}
        Sky::Uniform(c) => {
            let _ = writeln!(
                out,
                "  <emitter type=\"constant\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                v3(*c)
            );
        }
        sky => {
            let name = format!("{stem}-sky.exr");
            bake_sky(sky, &dir.join(&name))?;
            warnings.push(format!(
                "the sky is baked into `{name}` (512×256, equirectangular) for Mitsuba's envmap"
            ));
            let _ = writeln!(
                out,
                "  <emitter type=\"envmap\"><string name=\"filename\" value=\"{name}\"/></emitter>"
            );
        }
    }
    Ok(())
}

/// The sky as an equirectangular image in Mitsuba's envmap convention (+y up; u from the
/// azimuth atan2(x, −z), v from the polar angle).
fn bake_sky(sky: &Sky, path: &Path) -> Result<(), String> {
    let (w, h) = (512usize, 256usize);
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let u = (x as f32 + 0.5) / w as f32;
        let v = (y as f32 + 0.5) / h as f32;
        let phi = (u - 0.5) * std::f32::consts::TAU;
        let theta = v * std::f32::consts::PI;
        let d = Vec3::new(
            phi.sin() * theta.sin(),
            theta.cos(),
            -phi.cos() * theta.sin(),
        );
        let c = sky.radiance(d);
        (c.x, c.y, c.z)
    })
    .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}
