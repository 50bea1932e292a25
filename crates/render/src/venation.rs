//! Venation textures grown when the scene is built (issue 12 item 4; thesis §6.2.4 and
//! Appendix A, which had to do this outside the renderer): each distinct `venation` node
//! becomes one [`VenationJob`], grown and rasterized once however many leaves use it, and
//! its textures take their place among the scene's textures.

use crate::math::Vec3;
use crate::texture::Texture;
use rayon::prelude::*;
use sprig_material::shade_node::VeinOutput;
pub use sprig_material::shade_node::VenationJob;
use sprig_venation::VeinTextures;
use std::path::PathBuf;

/// Where a texture of a shade tree comes from.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum TextureSource {
    /// An image file (`texture_rgb`, `texture_bumpmap_normal`).
    File(PathBuf),
    /// One texture of `Compiler::venations[job]`.
    Venation { job: u32, channel: Channel },
}

/// The textures one venation pattern gives (`VeinOutput` without `Context`, which the
/// compiler has resolved by then).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    Color,
    Mask,
    Height,
    Specular,
}

impl Channel {
    /// The channel an `output` asks for, `by_context` where it leaves it to the use.
    pub fn of(output: VeinOutput, by_context: Channel) -> Channel {
        match output {
            VeinOutput::Context => by_context,
            VeinOutput::Color => Channel::Color,
            VeinOutput::Mask => Channel::Mask,
            VeinOutput::Height => Channel::Height,
            VeinOutput::Specular => Channel::Specular,
        }
    }
}

/// Grows every job (in parallel: each is deterministic on its own) and returns the
/// textures the sources name, in order; a job that fails gives empty textures and a
/// warning.
pub fn textures(
    jobs: &[VenationJob],
    sources: &[TextureSource],
    warnings: &mut Vec<String>,
) -> Vec<Texture> {
    let grown: Vec<Result<VeinTextures, String>> = jobs.par_iter().map(VenationJob::run).collect();
    for e in grown.iter().filter_map(|g| g.as_ref().err()) {
        warnings.push(format!("{e}; the surfaces using it show no veins"));
    }
    sources
        .par_iter()
        .map(|s| match s {
            TextureSource::File(path) => Texture::open(path),
            TextureSource::Venation { job, channel } => match &grown[*job as usize] {
                Ok(t) => Ok(texture(t, *channel)),
                Err(_) => Ok(Texture::empty()),
            },
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|t| {
            t.unwrap_or_else(|e| {
                warnings.push(format!("{e}; the surfaces using it are untextured"));
                Texture::empty()
            })
        })
        .collect()
}

/// One channel as a render texture (linear RGB; the grey maps are weights, not colours,
/// and stay as they are).
fn texture(t: &VeinTextures, channel: Channel) -> Texture {
    let grey = |x: &[f32]| x.iter().map(|&g| Vec3::splat(g)).collect();
    let texels = match channel {
        Channel::Color => t
            .color
            .iter()
            .map(|c| Vec3::from(c.map(sprig_material::color::srgb_to_linear)))
            .collect(),
        Channel::Mask => grey(&t.mask),
        Channel::Height => grey(&t.bump),
        Channel::Specular => grey(&t.specular),
    };
    Texture {
        width: t.width as usize,
        height: t.height as usize,
        texels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;
    use crate::shade::Compiler;
    use sprig_material::{CreateMaterial, MaterialLibrary, Node, NodeId, Value};

    /// A model folder holding an elliptic blade's width function, one per test: tests run
    /// in parallel threads of one process, and one rewriting the file another is reading
    /// gave the other an empty function.
    fn folder(test: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("sprig-venation-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("w.func"),
            "fver 1 1\nname: w\nsamples: 20\nflip: off\npoints: 5\n0 0.2\n0.25 0.5\n0.5 0.6\n0.75 0.5\n1 0\n",
        )
        .unwrap();
        dir
    }

    fn venation(lib: &mut MaterialLibrary, seed: i32) -> NodeId {
        lib.intern(Node::new(
            "venation",
            vec![
                ("width_function", Value::String("w.func".into())),
                ("seed", Value::Int(seed)),
                ("kill_distance", Value::Float(0.01)),
                ("birth_distance", Value::Float(0.04)),
                ("growth_step", Value::Float(0.005)),
                ("resolution", Value::Int(128)),
            ],
        ))
    }

    #[test]
    fn a_venation_node_weights_colours_and_bumps_from_one_shared_pattern() {
        let mut lib = MaterialLibrary::default();
        let v = venation(&mut lib, 1);
        let red = Value::Color([1.0, 0.0, 0.0].into());
        let blue = Value::Color([0.0, 0.0, 1.0].into());
        let blend = lib.intern(Node::new(
            "blend",
            vec![("weight", Value::Node(v)), ("a", red), ("b", blue)],
        ));
        let weighted = lib.intern(Node::new("lambert", vec![("diffuse", Value::Node(blend))]));
        let coloured = lib.intern(Node::new("lambert", vec![("diffuse", Value::Node(v))]));
        let bumped = lib.intern(Node::new(
            "bumpmap",
            vec![("bump", Value::Node(v)), ("shader", Value::Node(coloured))],
        ));
        let other = venation(&mut lib, 2);
        let other = lib.intern(Node::new("lambert", vec![("diffuse", Value::Node(other))]));

        let mut c = Compiler::new(&lib, folder("shared"), 0);
        let (_, weighted) = c.create_material(weighted);
        let (_, coloured) = c.create_material(coloured);
        let (_, bumped) = c.create_material(bumped);
        c.create_material(other);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        // Seeds 1 and 2: two patterns; seed 1's mask, colour and height textures, seed
        // 2's colour.
        assert_eq!(c.venations.len(), 2);
        assert_eq!(c.textures.len(), 4);
        let channels: Vec<_> = c
            .textures
            .iter()
            .map(|t| match t {
                TextureSource::Venation { job, channel } => (*job, *channel),
                TextureSource::File(_) => panic!("{t:?}"),
            })
            .collect();
        assert_eq!(
            channels,
            [
                (0, Channel::Mask),
                (0, Channel::Color),
                (0, Channel::Height),
                (1, Channel::Color)
            ]
        );
        assert!(bumped.bump.is_some());

        let mut warnings = Vec::new();
        let textures = textures(&c.venations, &c.textures, &mut warnings);
        assert!(warnings.is_empty(), "{warnings:?}");
        // 128 along v; across by the blade's aspect (the function's widest, about 0.55,
        // over the length 1).
        let across = (128.0 * c.venations[0].blade.max_width()).round() as usize;
        assert!((65..75).contains(&across), "{across}");
        assert_eq!((textures[0].width, textures[0].height), (across, 128));
        // The midvein runs up the axis from the base: red there, blue at the margin.
        let diffuse = |uv: Vec2| weighted.eval(uv, false, &textures).diffuse;
        let on = diffuse(Vec2::new(0.5, 0.05));
        let off = diffuse(Vec2::new(0.03, 0.5));
        assert!(on.x > 0.5 && on.z < 0.5, "{on}");
        assert!(off.z > 0.5, "{off}");
        // The colour texture is the blade's green where there is no vein.
        let g = coloured
            .eval(Vec2::new(0.03, 0.5), false, &textures)
            .diffuse;
        assert!(g.y > g.x && g.y > g.z, "{g}");
        // Troughs: the height map is lower on the midvein than at the margin.
        let h = |uv: Vec2| textures[2].sample(uv, false).x;
        assert!(h(Vec2::new(0.5, 0.05)) < h(Vec2::new(0.03, 0.5)));
    }

    #[test]
    fn a_venation_node_without_its_width_function_warns_and_shades_plain() {
        let mut lib = MaterialLibrary::default();
        let v = lib.intern(Node::new("venation", vec![]));
        let root = lib.intern(Node::new("lambert", vec![("diffuse", Value::Node(v))]));
        let mut c = Compiler::new(&lib, folder("plain"), 0);
        c.create_material(root);
        assert!(c.venations.is_empty() && c.textures.is_empty());
        assert!(
            c.warnings[0].contains("needs a `width_function`"),
            "{:?}",
            c.warnings
        );
    }
}
