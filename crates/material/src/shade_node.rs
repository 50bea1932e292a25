//! Typed shade-tree nodes (thesis §4.6): a bound [`Node`] of a built-in shader read into
//! a struct of its parameters, one variant of [`ShadeNode`] per shader that sprig
//! describes in `default.shaders`, and [`ShadeNode::User`] for a shader of a model's own
//! shader file. Backends match on it exhaustively, so a new node makes the compiler name
//! every backend that must learn it.
//!
//! `default.shaders` is the one source of defaults: a parameter the node does not carry
//! (a model's shader file may describe a built-in shader with fewer parameters) takes the
//! bundled description's default, and each struct's `Default` is its description's
//! defaults (tested by `every_description_default_is_the_typed_default`).

use crate::color::Rgb;
use crate::library::{Node, NodeId};
use crate::shader_file::ShaderFile;
use crate::value::Value;
use std::sync::OnceLock;

/// A parameter given by a constant or by a sub-material (`%m`, §4.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input<T> {
    Value(T),
    Node(NodeId),
}

/// A node whose values do not fit its shader's parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NodeError {
    #[error("`{param}` of `{shader}` is {value}, which does not fit the parameter")]
    Type {
        shader: &'static str,
        param: &'static str,
        value: Value,
    },
    #[error("`{param}` of `{shader}` has no value and no default")]
    Missing {
        shader: &'static str,
        param: &'static str,
    },
}

/// A parameter type of the typed nodes: how it is read from a bound value and written
/// back.
pub trait Param: Sized {
    fn from_value(v: &Value) -> Option<Self>;
    fn to_value(&self) -> Option<Value>;
    /// The value of a parameter the node does not carry, where that is not the built-in
    /// default (an optional parameter is absent).
    fn absent() -> Option<Self> {
        None
    }
}

impl Param for f32 {
    fn from_value(v: &Value) -> Option<f32> {
        v.number()
    }
    fn to_value(&self) -> Option<Value> {
        Some(Value::Float(*self))
    }
}

impl Param for i32 {
    fn from_value(v: &Value) -> Option<i32> {
        match v {
            Value::Int(i) => Some(*i),
            Value::Float(x) => Some(*x as i32),
            _ => None,
        }
    }
    fn to_value(&self) -> Option<Value> {
        Some(Value::Int(*self))
    }
}

impl Param for String {
    fn from_value(v: &Value) -> Option<String> {
        match v {
            Value::String(s) => Some(s.clone()),
            _ => None,
        }
    }
    fn to_value(&self) -> Option<Value> {
        Some(Value::String(self.clone()))
    }
}

impl Param for NodeId {
    fn from_value(v: &Value) -> Option<NodeId> {
        match v {
            Value::Node(n) => Some(*n),
            _ => None,
        }
    }
    fn to_value(&self) -> Option<Value> {
        Some(Value::Node(*self))
    }
}

impl Param for Rgb {
    fn from_value(v: &Value) -> Option<Rgb> {
        v.color()
    }
    fn to_value(&self) -> Option<Value> {
        Some(Value::Color(*self))
    }
}

impl<T: Param> Param for Input<T> {
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::Node(n) => Some(Input::Node(*n)),
            v => T::from_value(v).map(Input::Value),
        }
    }
    fn to_value(&self) -> Option<Value> {
        match self {
            Input::Value(x) => x.to_value(),
            Input::Node(n) => Some(Value::Node(*n)),
        }
    }
}

impl<T: Param> Param for Option<T> {
    fn from_value(v: &Value) -> Option<Self> {
        T::from_value(v).map(Some)
    }
    fn to_value(&self) -> Option<Value> {
        self.as_ref().and_then(T::to_value)
    }
    fn absent() -> Option<Self> {
        Some(None)
    }
}

/// The bundled shader descriptions, parsed once.
fn built_in() -> &'static ShaderFile {
    static FILE: OnceLock<ShaderFile> = OnceLock::new();
    FILE.get_or_init(ShaderFile::defaults)
}

/// The bundled description's default of a parameter.
fn built_in_default(shader: &str, param: &str) -> Option<&'static Value> {
    let d = built_in()
        .descriptions
        .iter()
        .rev()
        .find(|d| d.name == shader)?;
    d.param(param).and_then(|(_, p)| p.default.as_ref())
}

fn read<T: Param>(node: &Node, shader: &'static str, param: &'static str) -> Result<T, NodeError> {
    match node.get(param) {
        Some(v) => T::from_value(v).ok_or_else(|| NodeError::Type {
            shader,
            param,
            value: v.clone(),
        }),
        None => T::absent()
            .or_else(|| built_in_default(shader, param).and_then(T::from_value))
            .ok_or(NodeError::Missing { shader, param }),
    }
}

macro_rules! shade_nodes {
    ($(
        $(#[$doc:meta])*
        $variant:ident($ty:ident) = $name:literal {
            $( $(#[$fdoc:meta])* $field:ident: $fty:ty, )*
        }
    )*) => {
        $(
            $(#[$doc])*
            #[derive(Debug, Clone, PartialEq)]
            pub struct $ty {
                $( $(#[$fdoc])* pub $field: $fty, )*
            }

            impl $ty {
                /// The shader's name in shader files.
                pub const SHADER: &'static str = $name;
                /// Its parameters, in the description's order.
                pub const PARAMS: &'static [&'static str] = &[$(stringify!($field)),*];

                fn read(node: &Node) -> Result<$ty, NodeError> {
                    Ok($ty { $( $field: read(node, $name, stringify!($field))?, )* })
                }

                /// The parameters as a bound node carries them (absent ones left out).
                pub fn params(&self) -> Vec<(String, Value)> {
                    let mut out = Vec::new();
                    $( if let Some(v) = Param::to_value(&self.$field) {
                        out.push((stringify!($field).to_string(), v));
                    } )*
                    out
                }
            }

            impl Default for $ty {
                /// The bundled description's defaults.
                fn default() -> $ty {
                    // Every parameter that is not optional has a default in
                    // default.shaders (`every_description_default_is_the_typed_default`).
                    $ty::read(&Node { shader: $name.into(), params: Vec::new() })
                        .expect("default.shaders gives every required parameter a default")
                }
            }
        )*

        /// A shade-tree node read into its shader's typed parameters.
        #[derive(Debug, Clone, PartialEq)]
        pub enum ShadeNode {
            $( $variant($ty), )*
            /// A shader of the model's own shader file, which no backend knows.
            User(String),
        }

        impl ShadeNode {
            /// The names of the built-in shaders.
            pub const BUILT_IN: &'static [&'static str] = &[$($name),*];

            /// The typed form of a bound node.
            pub fn from_node(node: &Node) -> Result<ShadeNode, NodeError> {
                Ok(match node.shader.as_str() {
                    $( $name => ShadeNode::$variant($ty::read(node)?), )*
                    other => ShadeNode::User(other.to_string()),
                })
            }

            /// The parameters of a built-in shader's typed node, in order.
            pub fn param_names(shader: &str) -> Option<&'static [&'static str]> {
                match shader {
                    $( $name => Some($ty::PARAMS), )*
                    _ => None,
                }
            }

            /// The shader's name.
            pub fn shader(&self) -> &str {
                match self {
                    $( ShadeNode::$variant(_) => $name, )*
                    ShadeNode::User(name) => name,
                }
            }

            /// The parameters as a bound node carries them (none for a user's shader).
            pub fn params(&self) -> Vec<(String, Value)> {
                match self {
                    $( ShadeNode::$variant(n) => n.params(), )*
                    ShadeNode::User(_) => Vec::new(),
                }
            }
        }
    };
}

shade_nodes! {
    /// The conglomerate (§4.6): surface, shadow (§5.3.1) and displacement shaders.
    Material(Conglomerate) = "material" {
        surface: Option<NodeId>,
        shadow: Option<NodeId>,
        displacement: Option<NodeId>,
    }
    /// Two shaders or colours blended by a weight (1: a, 0: b; thesis Fig. 6.9, where an
    /// outline's rim, weight 1, takes a).
    Blend(Blend) = "blend" {
        weight: Input<f32>,
        a: Input<Rgb>,
        b: Input<Rgb>,
    }
    Lambert(Lambert) = "lambert" {
        diffuse: Input<Rgb>,
    }
    /// Phong as the thesis's Fig. 4.8 gives it.
    Phong(Phong) = "phong" {
        ambient: Input<Rgb>,
        diffuse: Input<Rgb>,
        specular: Input<Rgb>,
        /// The specular exponent.
        coefficient: f32,
        specular_scale: f32,
    }
    /// An image's colour at the texture coordinates.
    TextureRgb(TextureRgb) = "texture_rgb" {
        texture: Option<String>,
        /// 0: the edges clamp.
        wrap: i32,
    }
    /// A shader whose normal a height texture perturbs.
    Bumpmap(Bumpmap) = "bumpmap" {
        bump: Option<NodeId>,
        shader: Option<NodeId>,
    }
    TextureBumpmapNormal(TextureBumpmapNormal) = "texture_bumpmap_normal" {
        texture: Option<String>,
        /// 3: the surface's own texture coordinates.
        project: i32,
        bump_scale: f32,
        wrap: i32,
    }
    /// The light passing the surface on shadow rays (§5.3.1).
    ShadowScale(ShadowScale) = "shadow_scale" {
        scale: Input<Rgb>,
    }
    /// Diffuse transmission.
    Transmission(Transmission) = "transmission" {
        color: Input<Rgb>,
        strength: f32,
    }
    /// The preview's OpenGL material (Fig. 4.3).
    Gl(Gl) = "GL" {
        ambient: Input<Rgb>,
        diffuse: Input<Rgb>,
        specular: Input<Rgb>,
        coefficient: f32,
    }
    /// The leaf and petal BDF (§5.5, Algorithm 3; Fig. 6.10's order).
    LeafBdf(LeafBdf) = "leaf_bdf" {
        diffuse: Input<Rgb>,
        specular: Input<Rgb>,
        specular_power: f32,
        value: f32,
        saturation: f32,
        translucency: f32,
        transparency: f32,
        /// Degrees.
        cone_angle: f32,
        samples: i32,
        /// The back side's diffuse colour, where it differs (§5.2).
        back_diffuse: Option<Input<Rgb>>,
    }
    /// The translucent rim of a blade (§6.2.1).
    Outline(Outline) = "outline" {
        /// Object space.
        width: f32,
        /// A .func file; without it, the blade's width from its geometry.
        width_function: Option<String>,
        /// 0: across u (the thesis); 1: perpendicular to the edge.
        perpendicular: i32,
        /// The transition, as a fraction of the rim's width.
        softness: f32,
    }
    /// Parallel veins (§6.2.3, Algorithm 4).
    ParallelVeins(ParallelVeins) = "parallel_veins" {
        veins: i32,
        /// Object space, at the base.
        vein_width: f32,
        /// Tip width = base width / width_decay.
        width_decay: f32,
        control_points: i32,
        branchings: i32,
        fade: f32,
        width_function: Option<String>,
        /// A fraction of the shoulder region.
        jitter: f32,
        /// −1: the module's place in the string (set when bound).
        seed: i32,
    }
    /// A venation pattern grown with the leaf (§6.2.4, Runions et al. 2005) and its
    /// textures (Appendix A).
    Venation(Venation) = "venation" {
        /// A .func file: the blade's width along v, object space. Required.
        width_function: Option<String>,
        /// Object space.
        length: f32,
        /// Multiplies the width function's values.
        width_scale: f32,
        closed: i32,
        /// −1: the module's place in the string (set when bound).
        seed: i32,
        kill_distance: f32,
        birth_distance: f32,
        growth_step: f32,
        /// 0 uniform, 1 basipetal, 2 acropetal.
        growth: i32,
        pipe_exponent: f32,
        tip_width: f32,
        /// Texture pixels along v.
        resolution: i32,
        /// 0 by context, 1 colour, 2 vein mask, 3 height, 4 specular.
        output: i32,
        /// sRGB when written as a literal in sRGB, else linear, like every colour.
        blade_color: Rgb,
        blade_color2: Rgb,
        vein_color: Rgb,
        bump_scale: f32,
    }
    /// Hair shading (§7.4: Kajiya–Kay with backscattering, or with `model` 1 Chiang et
    /// al. 2016); provisional parameters.
    Hair(Hair) = "hair" {
        diffuse: Input<Rgb>,
        specular: Input<Rgb>,
        specular_power: f32,
        backscatter: f32,
        model: i32,
        roughness: f32,
        eta: f32,
        tilt: f32,
    }
}

impl ShadeNode {
    /// Values a shader cannot work with, found when its module is bound (so the error
    /// points at the module in the L-system file); `asset_dir`: where the files it names
    /// are looked for (the model's folder), if they are to be checked.
    pub fn check(&self, asset_dir: Option<&std::path::Path>) -> Result<(), String> {
        let file = |name: &Option<String>, what: &str| -> Result<(), String> {
            match (name, asset_dir) {
                (Some(f), Some(dir)) if !dir.join(f).is_file() => Err(format!(
                    "`{}`'s {what} `{f}` is not in the model's folder ({})",
                    self.shader(),
                    dir.display()
                )),
                _ => Ok(()),
            }
        };
        match self {
            ShadeNode::Outline(o) => {
                positive(o.width, "width", Outline::SHADER)?;
                if !(o.softness.is_finite() && o.softness >= 0.0) {
                    return Err(format!(
                        "`softness` of `outline` is {}; it takes 0 (a sharp rim) or more",
                        o.softness
                    ));
                }
                if !matches!(o.perpendicular, 0 | 1) {
                    return Err(format!(
                        "`perpendicular` of `outline` is {}; it takes 0 (across u) or 1",
                        o.perpendicular
                    ));
                }
                file(&o.width_function, "width function")
            }
            ShadeNode::Hair(h) => {
                if !matches!(h.model, 0 | 1) {
                    return Err(format!(
                        "`model` of `hair` is {}; it takes 0 (Kajiya–Kay with backscatter) or 1 (Chiang et al. 2016)",
                        h.model
                    ));
                }
                if !(h.roughness > 0.0 && h.roughness <= 1.0) {
                    return Err(format!(
                        "`roughness` of `hair` is {}; it takes a value in (0, 1]",
                        h.roughness
                    ));
                }
                if !(h.eta > 1.0 && h.eta.is_finite()) {
                    return Err(format!(
                        "`eta` of `hair` is {}; a hair's index of refraction is above 1",
                        h.eta
                    ));
                }
                Ok(())
            }
            ShadeNode::Venation(v) => {
                v.checked()?;
                v.output()?;
                if v.width_function.is_none() {
                    return Err(format!(
                        "`{}` needs a `width_function` (the blade's width along its length, a .func file)",
                        Venation::SHADER
                    ));
                }
                file(&v.width_function, "width function")
            }
            ShadeNode::ParallelVeins(p) => {
                sprig_pattern::ParallelVeins::new(&p.pattern()?).map_err(|e| e.to_string())?;
                file(&p.width_function, "width function")
            }
            _ => Ok(()),
        }
    }
}

impl ParallelVeins {
    /// The pattern's parameters (thesis §6.2.3): a count below 0 is an error here, the
    /// ranges are the pattern's (`sprig_pattern::ParallelVeins::new`).
    pub fn pattern(&self) -> Result<sprig_pattern::VeinParams, String> {
        let count = |x: i32, name: &str| {
            u32::try_from(x)
                .map_err(|_| format!("`{name}` of `parallel_veins` is {x}; it takes 0 or more"))
        };
        Ok(sprig_pattern::VeinParams {
            veins: count(self.veins, "veins")?,
            width: self.vein_width,
            width_decay: self.width_decay,
            control_points: count(self.control_points, "control_points")?,
            branchings: count(self.branchings, "branchings")?,
            fade: self.fade,
            jitter: self.jitter,
            seed: self.seed as u32 as u64,
        })
    }
}

/// One venation pattern to grow and rasterize (`Venation::job`); `key` tells jobs apart,
/// so that backends grow one pattern per distinct parameters.
#[derive(Debug, Clone)]
pub struct VenationJob {
    pub key: String,
    pub blade: sprig_venation::Blade,
    pub params: sprig_venation::VenationParams,
    pub textures: sprig_venation::TextureParams,
}

impl VenationJob {
    /// Grows the pattern and rasterizes its textures.
    pub fn run(&self) -> Result<sprig_venation::VeinTextures, String> {
        let v = sprig_venation::grow(&self.blade, &self.params).map_err(|e| e.to_string())?;
        sprig_venation::rasterize(&v, &self.blade, &self.textures).map_err(|e| e.to_string())
    }

    /// [`VenationJob::run`], shared: the textures of the last [`SHARED_VENATIONS`]
    /// patterns grown in this process are kept by key, so that backends drawing the same
    /// scene (the viewer's preview colours and its compiled shade trees, each rebuild)
    /// grow a pattern once. Growth runs outside the lock.
    pub fn run_shared(&self) -> Result<std::sync::Arc<sprig_venation::VeinTextures>, String> {
        use std::sync::{Arc, Mutex};
        type Shared = Mutex<Vec<(String, Arc<sprig_venation::VeinTextures>)>>;
        static GROWN: Shared = Mutex::new(Vec::new());
        let find = || {
            // A panic elsewhere while holding the lock leaves a usable list.
            let grown = GROWN.lock().unwrap_or_else(|e| e.into_inner());
            grown
                .iter()
                .find(|(k, _)| *k == self.key)
                .map(|(_, t)| t.clone())
        };
        if let Some(t) = find() {
            return Ok(t);
        }
        let t = Arc::new(self.run()?);
        let mut grown = GROWN.lock().unwrap_or_else(|e| e.into_inner());
        if !grown.iter().any(|(k, _)| *k == self.key) {
            if grown.len() >= SHARED_VENATIONS {
                grown.remove(0);
            }
            grown.push((self.key.clone(), t.clone()));
        }
        Ok(t)
    }
}

/// Venation patterns [`VenationJob::run_shared`] keeps (the oldest dropped first).
pub const SHARED_VENATIONS: usize = 8;

/// What a `venation` node gives (its `output`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VeinOutput {
    /// By where it is used: colour, a blend's weight (the mask), a bumpmap's height.
    Context,
    Color,
    Mask,
    Height,
    Specular,
}

impl Venation {
    pub fn output(&self) -> Result<VeinOutput, String> {
        Ok(match self.output {
            0 => VeinOutput::Context,
            1 => VeinOutput::Color,
            2 => VeinOutput::Mask,
            3 => VeinOutput::Height,
            4 => VeinOutput::Specular,
            x => {
                return Err(format!(
                    "`output` of `venation` is {x}; it takes 0 (by context), 1 colour, 2 vein mask, 3 height or 4 specular"
                ));
            }
        })
    }

    /// The simulation's parameters for `blade` (thesis §6.2.4), its ranges checked.
    pub fn params_for(
        &self,
        blade: &sprig_venation::Blade,
    ) -> Result<sprig_venation::VenationParams, String> {
        use sprig_venation::{Growth, Pattern};
        let pattern = match self.closed {
            0 => Pattern::Open,
            1 => Pattern::Closed,
            x => {
                return Err(format!(
                    "`closed` of `venation` is {x}; it takes 0 (open) or 1 (closed)"
                ));
            }
        };
        let growth = match self.growth {
            0 => Growth::Uniform,
            1 => Growth::basipetal(),
            2 => Growth::acropetal(),
            x => {
                return Err(format!(
                    "`growth` of `venation` is {x}; it takes 0 (uniform), 1 (basipetal) or 2 (acropetal)"
                ));
            }
        };
        let p = sprig_venation::VenationParams {
            growth,
            pipe_exponent: self.pipe_exponent,
            tip_width: self.tip_width,
            seed: self.seed as u32 as u64,
            ..sprig_venation::VenationParams::for_blade(
                blade,
                pattern,
                self.kill_distance,
                self.birth_distance,
                self.growth_step,
            )
        };
        p.validate_ranges()
            .map_err(|e| format!("`venation`: {e}"))?;
        if !(16..=16384).contains(&self.resolution) {
            return Err(format!(
                "`resolution` of `venation` is {}; it takes 16 to 16384 pixels",
                self.resolution
            ));
        }
        Ok(p)
    }

    /// What a backend grows for this node, its width function sampled uniformly over v
    /// as `widths` (before `width_scale`): the blade, the simulation's parameters, and
    /// the textures' (`resolution` along v, across by the blade's aspect so that texels
    /// are square where it is widest; colours as sRGB), each checked.
    pub fn job(&self, widths: &[f32]) -> Result<VenationJob, String> {
        let scaled = widths.iter().map(|w| w * self.width_scale).collect();
        let blade = sprig_venation::Blade::new(scaled, self.length).map_err(|e| {
            format!(
                "`venation`'s width function `{}`: {e}",
                self.width_function.as_deref().unwrap_or("")
            )
        })?;
        let params = self.params_for(&blade)?;
        params
            .validate(&blade)
            .map_err(|e| format!("`venation`: {e}"))?;
        let height = self.resolution as u32;
        let width = (height as f32 * blade.max_width() / blade.length())
            .round()
            .clamp(16.0, 16384.0) as u32;
        let textures = sprig_venation::TextureParams {
            width,
            height,
            blade_colors: [self.blade_color.to_srgb(), self.blade_color2.to_srgb()],
            vein_color: self.vein_color.to_srgb(),
            noise_scale: 0.1 * blade.length(),
            seed: params.seed,
            ..sprig_venation::TextureParams::default()
        };
        textures
            .validate()
            .map_err(|e| format!("`venation`: {e}"))?;
        Ok(VenationJob {
            key: format!("{blade:?} {params:?} {textures:?}"),
            blade,
            params,
            textures,
        })
    }

    /// `params_for` on a blade of the node's length (what can be checked before the
    /// width function is read).
    pub fn checked(&self) -> Result<sprig_venation::VenationParams, String> {
        positive(self.length, "length", Venation::SHADER)?;
        positive(self.width_scale, "width_scale", Venation::SHADER)?;
        let blade = sprig_venation::Blade::new(vec![self.length; 2], self.length)
            .map_err(|e| format!("`venation`: {e}"))?;
        self.params_for(&blade)
    }
}

/// A width or other length that must be finite and above 0.
fn positive(x: f32, param: &str, shader: &str) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "`{param}` of `{shader}` is {x}; it takes a length above 0 (object space)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Renderer;

    /// The node a material module with no values binds to: the description's defaults.
    fn default_node(d: &crate::ShaderDescription) -> Node {
        Node {
            shader: d.name.clone(),
            params: d
                .params
                .iter()
                .filter_map(|p| p.default.clone().map(|v| (p.name.clone(), v)))
                .collect(),
        }
    }

    #[test]
    fn every_description_default_is_the_typed_default() {
        let file = ShaderFile::defaults();
        let mut seen = Vec::new();
        for d in &file.descriptions {
            let node = default_node(d);
            let typed = ShadeNode::from_node(&node).unwrap();
            assert!(
                !matches!(typed, ShadeNode::User(_)),
                "`{}` has no typed variant",
                d.name
            );
            // The typed node gives back the description's defaults, in its order.
            assert_eq!(typed.params(), node.params, "{}", d.name);
            seen.push(d.name.clone());
        }
        // And every variant has a description.
        for name in ShadeNode::BUILT_IN {
            assert!(seen.iter().any(|s| s == name), "`{name}` is not described");
        }
        // The structs' own defaults are the same values.
        assert_eq!(
            ShadeNode::LeafBdf(LeafBdf::default()).params(),
            default_node(file.find("leaf_bdf", Renderer::Sprig).unwrap()).params
        );
    }

    #[test]
    fn every_parameter_of_a_description_is_a_field() {
        let file = ShaderFile::defaults();
        for d in &file.descriptions {
            let names: Vec<&str> = d.params.iter().map(|p| p.name.as_str()).collect();
            assert_eq!(
                Some(names.as_slice()),
                ShadeNode::param_names(&d.name),
                "{}",
                d.name
            );
        }
    }

    #[test]
    fn a_shared_venation_is_grown_once() {
        let file = ShaderFile::defaults();
        let node = Node {
            params: vec![
                ("resolution".into(), Value::Int(32)),
                ("seed".into(), Value::Int(12345)),
            ],
            ..default_node(file.find("venation", Renderer::Sprig).unwrap())
        };
        let ShadeNode::Venation(v) = ShadeNode::from_node(&node).unwrap() else {
            panic!()
        };
        let widths: Vec<f32> = (0..257)
            .map(|i| (i as f32 / 256.0 * 3.1).sin() * 0.4)
            .collect();
        let job = v.job(&widths).unwrap();
        let (a, b) = (job.run_shared().unwrap(), job.run_shared().unwrap());
        assert!(std::sync::Arc::ptr_eq(&a, &b), "grown twice");
        assert_eq!(a.width, job.run().unwrap().width);
    }

    #[test]
    fn a_node_missing_parameters_takes_the_bundled_defaults() {
        // A model's file may describe `phong` with only a diffuse colour.
        let node = Node {
            shader: "phong".into(),
            params: vec![("diffuse".into(), Value::linear([1.0, 0.0, 0.0]))],
        };
        let ShadeNode::Phong(p) = ShadeNode::from_node(&node).unwrap() else {
            panic!()
        };
        assert_eq!(p.diffuse, Input::Value(Rgb::linear([1.0, 0.0, 0.0])));
        assert_eq!(p.coefficient, 20.0);
        assert_eq!(p.specular_scale, 1.0);
    }

    #[test]
    fn outlines_with_impossible_values_or_missing_files_are_refused() {
        let outline = |params: Vec<(&str, Value)>| {
            ShadeNode::from_node(&Node::new("outline", params)).unwrap()
        };
        let dir = std::env::temp_dir();
        assert!(outline(vec![]).check(Some(&dir)).is_ok());
        for (params, want) in [
            (
                vec![("width", Value::Float(0.0))],
                "`width` of `outline` is 0",
            ),
            (
                vec![("width", Value::Float(f32::NAN))],
                "`width` of `outline` is NaN",
            ),
            (vec![("softness", Value::Float(-1.0))], "`softness`"),
            (vec![("perpendicular", Value::Int(2))], "`perpendicular`"),
            (
                vec![("width_function", Value::String("gone.func".into()))],
                "width function `gone.func` is not in the model's folder",
            ),
        ] {
            let e = outline(params).check(Some(&dir)).unwrap_err();
            assert!(e.contains(want), "{e}");
        }
        // Without a folder to look in, files are not checked.
        let f = vec![("width_function", Value::String("gone.func".into()))];
        assert!(outline(f).check(None).is_ok());
    }

    #[test]
    fn impossible_hair_values_are_refused() {
        let hair =
            |params: Vec<(&str, Value)>| ShadeNode::from_node(&Node::new("hair", params)).unwrap();
        assert!(hair(vec![]).check(None).is_ok());
        for (params, want) in [
            (vec![("model", Value::Int(2))], "`model` of `hair` is 2"),
            (vec![("roughness", Value::Float(0.0))], "`roughness`"),
            (vec![("eta", Value::Float(0.9))], "`eta`"),
        ] {
            let e = hair(params).check(None).unwrap_err();
            assert!(e.contains(want), "{e}");
        }
    }

    #[test]
    fn sub_materials_unknown_shaders_and_bad_values() {
        let node = Node {
            shader: "blend".into(),
            params: vec![("weight".into(), Value::Node(NodeId(4)))],
        };
        let ShadeNode::Blend(b) = ShadeNode::from_node(&node).unwrap() else {
            panic!()
        };
        assert_eq!(b.weight, Input::Node(NodeId(4)));
        assert_eq!(b.b, Input::Value(Rgb::linear([1.0; 3])));
        let user = Node {
            shader: "marble".into(),
            params: Vec::new(),
        };
        assert_eq!(
            ShadeNode::from_node(&user).unwrap(),
            ShadeNode::User("marble".into())
        );
        let bad = Node {
            shader: "phong".into(),
            params: vec![("coefficient".into(), Value::String("x".into()))],
        };
        let e = ShadeNode::from_node(&bad).unwrap_err().to_string();
        assert!(e.contains("`coefficient` of `phong`"), "{e}");
    }
}
