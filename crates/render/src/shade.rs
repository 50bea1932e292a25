//! Shade trees made by material modules (thesis §4.6), turned into the path tracer's
//! materials. Nodes whose values are constant fold into one material: `phong`,
//! `lambert`, `material` (its surface; its `shadow_scale` shadow part), `blend` of two
//! colours or materials by a constant weight, `bumpmap` (its shader; the bumps are not
//! applied yet). Other node types are reported as not available for SPRIG yet, and the
//! surface falls back to neutral grey.

use crate::bsdf::Material;
use crate::math::Vec3;
use sprig_material::{MaterialLibrary, NodeId, Value};

/// What a node gives its parent: a colour, or a whole material.
enum Folded {
    Color(Vec3),
    Material(Material),
}

/// The render material of the tree rooted at `root`; problems go to `warnings` (each node
/// type once).
pub fn material_of_tree(
    lib: &MaterialLibrary,
    root: NodeId,
    warnings: &mut Vec<String>,
) -> Material {
    match fold(lib, root, warnings, 0) {
        Folded::Material(m) => m,
        Folded::Color(c) => Material::lambert(c.clamp(Vec3::ZERO, Vec3::ONE)),
    }
}

fn color(v: Option<&Value>, default: Vec3) -> Vec3 {
    match v {
        Some(Value::Color(c)) | Some(Value::Vector(c)) => Vec3::from(*c),
        Some(Value::Float(x)) => Vec3::splat(*x),
        Some(Value::Int(i)) => Vec3::splat(*i as f32),
        _ => default,
    }
}

fn number(v: Option<&Value>, default: f32) -> f32 {
    match v {
        Some(Value::Float(x)) => *x,
        Some(Value::Int(i)) => *i as f32,
        _ => default,
    }
}

fn warn_once(warnings: &mut Vec<String>, w: String) {
    if !warnings.contains(&w) {
        warnings.push(w);
    }
}

fn fold(lib: &MaterialLibrary, id: NodeId, warnings: &mut Vec<String>, depth: u32) -> Folded {
    let node = lib.node(id);
    if depth > 64 {
        return Folded::Color(Vec3::splat(0.5));
    }
    // A parameter that is a sub-material folds first.
    let sub = |name: &str, warnings: &mut Vec<String>| match node.get(name) {
        Some(Value::Node(c)) => Some(fold(lib, *c, warnings, depth + 1)),
        _ => None,
    };
    let col = |name: &str, default: Vec3, warnings: &mut Vec<String>| match sub(name, warnings) {
        Some(Folded::Color(c)) => c,
        Some(Folded::Material(m)) => m.diffuse,
        None => color(node.get(name), default),
    };
    match node.shader.as_str() {
        "lambert" => Folded::Material(Material::lambert(
            col("diffuse", Vec3::splat(0.8), warnings).clamp(Vec3::ZERO, Vec3::ONE),
        )),
        "phong" | "GL" => {
            let mut m = Material::phong(
                col("diffuse", Vec3::splat(0.8), warnings).max(Vec3::ZERO),
                col("specular", Vec3::ZERO, warnings).max(Vec3::ZERO),
                number(node.get("coefficient"), 20.0),
                number(node.get("specular_scale"), 1.0),
            );
            m.ambient = col("ambient", Vec3::ZERO, warnings);
            Folded::Material(m)
        }
        "material" => {
            let mut m = match sub("surface", warnings) {
                Some(Folded::Material(m)) => m,
                Some(Folded::Color(c)) => Material::lambert(c.clamp(Vec3::ZERO, Vec3::ONE)),
                None => Material::lambert(Vec3::splat(0.8)),
            };
            if let Some(Value::Node(s)) = node.get("shadow") {
                let shadow = lib.node(*s);
                if shadow.shader == "shadow_scale" {
                    m.shadow =
                        Some(color(shadow.get("scale"), Vec3::ZERO).clamp(Vec3::ZERO, Vec3::ONE));
                } else {
                    warn_once(
                        warnings,
                        format!(
                            "shadow shader `{}` is not available for SPRIG yet",
                            shadow.shader
                        ),
                    );
                }
            }
            if node.get("displacement").is_some() {
                warn_once(
                    warnings,
                    "displacement shaders are not available for SPRIG yet".into(),
                );
            }
            Folded::Material(m)
        }
        "blend" => {
            let w = match sub("weight", warnings) {
                Some(_) => {
                    warn_once(warnings, "a blend weight from a sub-shader (varying over the surface) is not available for SPRIG yet; 0.5 is used".into());
                    0.5
                }
                None => number(node.get("weight"), 0.5),
            };
            let side =
                |name: &str, default: Vec3, warnings: &mut Vec<String>| match sub(name, warnings) {
                    Some(Folded::Material(m)) => m,
                    Some(Folded::Color(c)) => Material::lambert(c.clamp(Vec3::ZERO, Vec3::ONE)),
                    None => Material::lambert(
                        color(node.get(name), default).clamp(Vec3::ZERO, Vec3::ONE),
                    ),
                };
            let (a, b) = (
                side("a", Vec3::ZERO, warnings),
                side("b", Vec3::ONE, warnings),
            );
            Folded::Material(Material {
                diffuse: a.diffuse.lerp(b.diffuse, w),
                specular: a.specular.lerp(b.specular, w),
                exponent: a.exponent + (b.exponent - a.exponent) * w,
                ambient: a.ambient.lerp(b.ambient, w),
                ..a
            })
        }
        "bumpmap" => {
            warn_once(warnings, "bump mapping (`bumpmap`) is not applied by SPRIG yet; its shader is used without bumps".into());
            match sub("shader", warnings) {
                Some(f) => f,
                None => Folded::Color(Vec3::splat(0.8)),
            }
        }
        other => {
            warn_once(
                warnings,
                format!("shader `{other}` is not available for SPRIG yet (neutral grey instead)"),
            );
            Folded::Color(Vec3::splat(0.5))
        }
    }
}
