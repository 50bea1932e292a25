//! Shade trees compiled for the GPU: the viewer's "create material" (the dispatcher of
//! thesis §4.4 and Fig. 4.9, for the `OPENGL` renderer name, so that a model's OpenGL
//! shader descriptions apply as they do in `sprig preview`). Real-time display of
//! materials is the thesis's future work (Ch. 8).
//!
//! A material becomes a program of a small stack machine ([`Op`], postfix: a node's
//! inputs, then the node), checked on the CPU ([`Programs::check`]). Programs of the same
//! *shape* (the same instructions, whatever their operands: the daylily's nine materials
//! are one shape) are compiled to one WGSL function ([`shape_wgsl`]), straight-line code
//! that reads its operands from the program, in a shader of its own, and the triangles of
//! each shape are drawn with its pipeline. The formulas are the path tracer's, one light
//! at a time (`materials.wgsl`): lambert, phong, `GL`, textures, blends, bump maps, the
//! leaf BDF with its front and back colours and translucency, outlines, parallel veins,
//! venation textures, transmission and hairs (Kajiya–Kay).
//!
//! Why shapes: one shader for every material (a `switch` on the material, or a loop
//! interpreting the programs) is what a software GPU runs worst — lavapipe executes every
//! branch of a switch under a mask, so an interpreter made the daylily's leaves 40 times
//! slower than the preview's look — and WGSL for each material inlines the vein pattern
//! once per material, a shader that lavapipe's LLVM had not compiled after two hours.
//!
//! Numbers and colours are read from a buffer (`P`), so that the window's sliders change
//! them without compiling anything again; [`Programs::sliders`] says which entries each
//! shader parameter is in.

use sprig_material::shade_node::{
    Blend, Hair, LeafBdf, Outline, ParallelVeins, TextureBumpmapNormal, TextureRgb, Venation,
};
use sprig_material::{CreateMaterial, Input, MaterialLibrary, NodeId, Renderer, Rgb, ShadeNode};
use sprig_scene::Scene;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::Path;

/// The most values of vein patterns and width functions (`V`): 64 MiB.
const MAX_PACKED: usize = 1 << 24;
/// The side of a texture layer at most: every image is resampled to one square layer.
const MAX_LAYER_SIDE: u32 = 1024;
/// The most layers (images and venation patterns' textures).
pub const MAX_LAYERS: usize = 128;
/// How deep trees are followed (the library's own cap is 64).
const MAX_DEPTH: u32 = 64;
/// The most values a program holds at once (a bound on its shader's size).
pub const STACK: usize = 16;
/// Samples of a width function over v (as the path tracer's `WidthTable`).
const WIDTH_SAMPLES: usize = 257;

/// The stack machine's instructions. "Push" puts a vec4 on the stack (colours in xyz,
/// numbers in x); the lighting instructions push the light the surface sends to the eye.
/// [`shape_wgsl`] turns a sequence of them into WGSL, whose code reads each
/// instruction's operands from `O` ([`Op::encode`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// `P[slot]`.
    Const { slot: u32 },
    /// A texture layer at the point's uv (RGBA; the colour linear).
    Layer { layer: u32, wrap: bool },
    /// A layer's alpha as all four components (a venation pattern's mask or height).
    LayerAlpha { layer: u32 },
    /// The outline's weight (`outline_weight`); pops the softness and the width.
    Outline {
        width_function: Option<u32>,
        /// The rim measured perpendicular to the edge (with a width function).
        perpendicular: bool,
    },
    /// The parallel veins' weight (`pv_weight`) of the pattern packed at `V[pattern]`.
    Veins {
        pattern: u32,
        width_function: Option<u32>,
    },
    /// Pops w, a, b; pushes w · a + (1 − w) · b (thesis Fig. 6.9).
    Mix,
    /// Pops a colour; pushes the mean of its components.
    Mean,
    /// Pops a number and a colour; pushes their product.
    Scale,
    /// Pops the exponent, the specular, ambient and diffuse colours; pushes Phong, lit.
    Phong,
    /// Pops transparency, translucency, saturation, value, exponent, specular, back and
    /// front colours; pushes the leaf BDF, lit.
    Leaf,
    /// Pops a colour; pushes its diffuse transmission, lit.
    Transmit,
    /// Pops backscatter, exponent, specular and diffuse colour; pushes Kajiya–Kay on a
    /// hair, Phong on a surface.
    Hair,
    /// Pops the bump scale; perturbs the normal by a height layer until [`Op::Unbump`].
    /// `texel`: the slot of the image's texel size; `alpha`: the height is the alpha (a
    /// venation pattern's), not the mean of RGB.
    Bump {
        layer: u32,
        texel: u32,
        alpha: bool,
        wrap: bool,
    },
    /// The normal before the last [`Op::Bump`] again.
    Unbump,
}

impl Op {
    /// The instruction as `O` holds it: code (what a shape is made of), then three
    /// operands (what the shape's code reads).
    pub fn encode(self) -> [u32; 4] {
        let f = |o: Option<u32>| o.map_or(0, |x| x + 1);
        match self {
            Op::Const { slot } => [0, slot, 0, 0],
            Op::Layer { layer, wrap } => [1, layer, wrap as u32, 0],
            Op::LayerAlpha { layer } => [2, layer, 0, 0],
            Op::Outline {
                width_function,
                perpendicular,
            } => [3, f(width_function), perpendicular as u32, 0],
            Op::Veins {
                pattern,
                width_function,
            } => [4, pattern, f(width_function), 0],
            Op::Mix => [5, 0, 0, 0],
            Op::Mean => [6, 0, 0, 0],
            Op::Scale => [7, 0, 0, 0],
            Op::Phong => [8, 0, 0, 0],
            Op::Leaf => [9, 0, 0, 0],
            Op::Transmit => [10, 0, 0, 0],
            Op::Hair => [11, 0, 0, 0],
            Op::Bump {
                layer,
                texel,
                alpha,
                wrap,
            } => [12, layer, texel, alpha as u32 | (wrap as u32) << 1],
            Op::Unbump => [13, 0, 0, 0],
        }
    }

    /// How the instruction changes the stack's depth.
    fn depth_change(self) -> i32 {
        self.pushes() - self.pops()
    }

    /// The values the instruction takes from the stack.
    fn pops(self) -> i32 {
        match self {
            Op::Const { .. } | Op::Layer { .. } | Op::LayerAlpha { .. } | Op::Veins { .. } => 0,
            Op::Unbump => 0,
            Op::Mean | Op::Transmit | Op::Bump { .. } => 1,
            Op::Outline { .. } | Op::Scale => 2,
            Op::Mix => 3,
            Op::Phong | Op::Hair => 4,
            Op::Leaf => 8,
        }
    }

    /// The values it leaves (the bump instructions change the normal, not the stack).
    fn pushes(self) -> i32 {
        match self {
            Op::Bump { .. } | Op::Unbump => 0,
            _ => 1,
        }
    }
}

/// What the GPU needs to shade a scene's materials.
#[derive(Debug, Clone)]
pub struct Programs {
    /// Every material's program, one after another (`O`).
    pub ops: Vec<Op>,
    /// Each material's program, by its root node: where it starts and its length.
    pub programs: HashMap<u32, (u32, u32)>,
    /// The programs' numbers and colours (`P`).
    pub params: Vec<[f32; 4]>,
    /// Packed vein patterns and sampled width functions (`V`).
    pub packed: Vec<f32>,
    /// Texture layers, each `layer_side`² RGBA texels (sRGB colour, linear alpha).
    pub layers: Vec<Vec<u8>>,
    pub layer_side: u32,
    /// Shader parameters the sliders change, by `shader.param`.
    pub sliders: Vec<Slider>,
    /// What could not be compiled as the path tracer shades it.
    pub warnings: Vec<String>,
    /// The programs' distinct shapes, and each program's shape by its root.
    pub shapes: Vec<Shape>,
    pub shape_of: HashMap<u32, usize>,
}

/// A shader parameter of the scene's trees (what `--set shader.param=…` changes).
#[derive(Debug, Clone, PartialEq)]
pub struct Slider {
    /// `shader.param`, as `--set` names it.
    pub name: String,
    /// Entries of `P` that hold it (every node of the shader).
    pub slots: Vec<u32>,
    /// A colour (three components) or a number.
    pub color: bool,
}

impl Default for Programs {
    /// No materials.
    fn default() -> Self {
        Programs {
            ops: Vec::new(),
            programs: HashMap::new(),
            params: Vec::new(),
            packed: Vec::new(),
            layers: Vec::new(),
            layer_side: 1,
            sliders: Vec::new(),
            warnings: Vec::new(),
            shapes: Vec::new(),
            shape_of: HashMap::new(),
        }
    }
}

/// Where shape `k`'s programs are drawn from: its WGSL `shade_tree` function.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The instructions' codes (what the generated code depends on).
    pub codes: Vec<u32>,
    pub wgsl: String,
}

/// `shade_tree` for the triangles of no program (a shader needs one): neutral grey.
pub fn fallback_wgsl() -> String {
    "fn shade_tree(o: u32, s0: Surf) -> vec3<f32> {\n    return lit_phong(s0, vec3<f32>(0.2), vec3<f32>(0.8), vec3<f32>(0.0), 0.0);\n}\n".into()
}

/// A program shape as WGSL: `shade_tree(o, s)`, the program at O[o..] run as straight-line
/// code, the stack resolved at compile time into `let`s. `None` where the instructions do
/// not balance (`Programs::check` refuses such programs).
pub fn shape_wgsl(ops: &[Op]) -> Option<String> {
    let mut code =
        String::from("fn shade_tree(o: u32, s0: Surf) -> vec3<f32> {\n    var s = s0;\n");
    let mut stack: Vec<String> = Vec::new();
    let mut bumps: Vec<String> = Vec::new();
    for (i, op) in ops.iter().enumerate() {
        let arg = |k: char| format!("O[o + {i}u].{k}");
        let r = format!("r{i}");
        let mut pop = || stack.pop();
        let value = match op {
            Op::Const { .. } => format!("P[{}]", arg('y')),
            Op::Layer { .. } => format!("layer({}, s.uv, {} != 0u, s.lod)", arg('y'), arg('z')),
            Op::LayerAlpha { .. } => {
                format!("vec4<f32>(layer({}, s.uv, false, s.lod).w)", arg('y'))
            }
            Op::Outline { .. } => {
                let (k, w) = (pop()?, pop()?);
                let (f, perpendicular) = (arg('y'), arg('z'));
                format!(
                    "vec4<f32>(outline_weight(s.uv.x, blade_width(s, {f}), {w}.x * \
                     select(1.0, outline_lean(blade_slope(s, {f})), {perpendicular} != 0u), \
                     {k}.x, s.fp))"
                )
            }
            Op::Veins { .. } => format!(
                "vec4<f32>(pv_weight({}, s.uv.x, s.uv.y, blade_width(s, {}), s.fp))",
                arg('y'),
                arg('z')
            ),
            Op::Mix => {
                let (w, a, b) = (pop()?, pop()?, pop()?);
                format!("mix({b}, {a}, clamp({w}.x, 0.0, 1.0))")
            }
            Op::Mean => format!("vec4<f32>(dot({}.xyz, vec3<f32>(1.0 / 3.0)))", pop()?),
            Op::Scale => {
                let (k, c) = (pop()?, pop()?);
                format!("{c} * {k}.x")
            }
            Op::Phong => {
                let (e, sp, a, d) = (pop()?, pop()?, pop()?, pop()?);
                format!("vec4<f32>(lit_phong(s, {a}.xyz, {d}.xyz, {sp}.xyz, {e}.x), 0.0)")
            }
            Op::Leaf => {
                let (tp, tl, sat, val, pw, sp, back, front) = (
                    pop()?,
                    pop()?,
                    pop()?,
                    pop()?,
                    pop()?,
                    pop()?,
                    pop()?,
                    pop()?,
                );
                format!(
                    "vec4<f32>(lit_leaf(s, select({back}.xyz, {front}.xyz, s.front), {sp}.xyz, {pw}.x, {val}.x, {sat}.x, {tl}.x, {tp}.x), 0.0)"
                )
            }
            Op::Transmit => format!("vec4<f32>(lit_transmit(s, {}.xyz), 0.0)", pop()?),
            Op::Hair => {
                let (k, p, sp, d) = (pop()?, pop()?, pop()?, pop()?);
                format!("vec4<f32>(hair_shade(s, {d}.xyz, {sp}.xyz, {p}.x, {k}.x), 0.0)")
            }
            Op::Bump { .. } => {
                let scale = pop()?;
                let saved = format!("n{i}");
                let _ = writeln!(
                    code,
                    "    let {saved} = s.n;\n    s.n = bump_normal(s, {}, bump_channel({}), P[{}].xy, {scale}.x, ({} & 2u) != 0u);",
                    arg('y'),
                    arg('w'),
                    arg('z'),
                    arg('w')
                );
                bumps.push(saved);
                continue;
            }
            Op::Unbump => {
                if let Some(n) = bumps.pop() {
                    let _ = writeln!(code, "    s.n = {n};");
                }
                continue;
            }
        };
        let _ = writeln!(code, "    let {r} = {value};");
        stack.push(r);
    }
    let last = stack.pop()?;
    if !stack.is_empty() {
        return None;
    }
    let _ = write!(code, "    return {last}.xyz;\n}}\n");
    Some(code)
}

impl Programs {
    /// The distinct shapes of the programs, and each program's shape by its root.
    fn find_shapes(&self) -> (Vec<Shape>, HashMap<u32, usize>) {
        let mut shapes: Vec<Shape> = Vec::new();
        let mut of = HashMap::new();
        let mut roots: Vec<_> = self.programs.iter().collect();
        roots.sort();
        for (&root, &(start, len)) in roots {
            let ops = &self.ops[start as usize..(start + len) as usize];
            let codes: Vec<u32> = ops.iter().map(|o| o.encode()[0]).collect();
            let k = match shapes.iter().position(|s| s.codes == codes) {
                Some(k) => k,
                None => {
                    let Some(wgsl) = shape_wgsl(ops) else {
                        continue;
                    };
                    shapes.push(Shape { codes, wgsl });
                    shapes.len() - 1
                }
            };
            of.insert(root, k);
        }
        (shapes, of)
    }

    /// Compiles every material of `scene` (its library's roots).
    pub fn compile(scene: &Scene) -> Programs {
        let mut c = Compiler::new(&scene.materials, &scene.asset_dir);
        let mut programs = HashMap::new();
        for &(root, _) in scene.materials.materials() {
            let program = c.create_material(root);
            programs.insert(root.0, program);
        }
        let sliders = c
            .sliders
            .into_iter()
            .map(|(name, (slots, color))| Slider { name, slots, color })
            .collect();
        let mut p = Programs {
            ops: c.ops,
            programs,
            params: c.params,
            packed: c.packed,
            layer_side: c.layer_side,
            layers: c.layers,
            sliders,
            warnings: c.warnings,
            shapes: Vec::new(),
            shape_of: HashMap::new(),
        };
        (p.shapes, p.shape_of) = p.find_shapes();
        p
    }

    /// The program of the material rooted at `root`: its start and length, or `None`
    /// (drawn as the preview draws it).
    pub fn program(&self, root: Option<u32>) -> Option<(u32, u32)> {
        root.and_then(|r| self.programs.get(&r).copied())
    }

    /// Checks every program as the GPU will run it: each instruction finds the values it
    /// pops, leaves one value (the light) at the end, stays within [`STACK`], and names
    /// parameters, layers and packed values that exist. `Err` names the first fault.
    pub fn check(&self) -> Result<(), String> {
        for (&root, &(start, len)) in &self.programs {
            let ops = self
                .ops
                .get(start as usize..(start + len) as usize)
                .ok_or_else(|| format!("material {root}: its program is outside O"))?;
            let mut depth = 0i32;
            for (pc, op) in ops.iter().enumerate() {
                let fault =
                    |what: String| format!("material {root}, instruction {pc} ({op:?}): {what}");
                let pops = op.pops();
                if depth < pops {
                    return Err(fault(format!("pops {pops} of {depth} values")));
                }
                depth += op.depth_change();
                if depth > STACK as i32 {
                    return Err(fault(format!("{depth} values, more than {STACK}")));
                }
                let within = |i: u32, n: usize, what: &str| {
                    if (i as usize) < n {
                        Ok(())
                    } else {
                        Err(fault(format!("{what} {i} of {n}")))
                    }
                };
                match *op {
                    Op::Const { slot } => within(slot, self.params.len(), "slot")?,
                    Op::Bump { layer, texel, .. } => {
                        within(layer, self.layers.len(), "layer")?;
                        within(texel, self.params.len(), "slot")?;
                    }
                    Op::Layer { layer, .. } | Op::LayerAlpha { layer } => {
                        within(layer, self.layers.len(), "layer")?
                    }
                    Op::Veins {
                        pattern,
                        width_function,
                    } => {
                        within(pattern, self.packed.len(), "packed value")?;
                        if let Some(f) = width_function {
                            within(
                                f + WIDTH_SAMPLES as u32 - 1,
                                self.packed.len(),
                                "packed value",
                            )?;
                        }
                    }
                    Op::Outline {
                        width_function: Some(f),
                        ..
                    } => within(
                        f + WIDTH_SAMPLES as u32 - 1,
                        self.packed.len(),
                        "packed value",
                    )?,
                    _ => {}
                }
            }
            if depth != 1 {
                return Err(format!(
                    "material {root}: its program leaves {depth} values"
                ));
            }
        }
        Ok(())
    }

    /// Whether a program is a `hair` node of constants (four `Const`s, then `Hair`),
    /// which `fs_hairs` draws without the machine.
    pub fn is_plain_hair(&self, (start, len): (u32, u32)) -> bool {
        let ops = self.ops.get(start as usize..(start + len) as usize);
        matches!(
            ops,
            Some([
                Op::Const { .. },
                Op::Const { .. },
                Op::Const { .. },
                Op::Const { .. },
                Op::Hair
            ])
        )
    }

    /// The instructions as `O` holds them.
    pub fn encoded(&self) -> Vec<[u32; 4]> {
        self.ops.iter().map(|o| o.encode()).collect()
    }

    /// `P` with each slider's entries scaled by its factor (by name; 1 where absent).
    pub fn with_factors(&self, factors: &HashMap<String, f32>) -> Vec<[f32; 4]> {
        let mut p = self.params.clone();
        for s in &self.sliders {
            let Some(&f) = factors.get(&s.name) else {
                continue;
            };
            for &i in &s.slots {
                if let Some(v) = p.get_mut(i as usize) {
                    let n = if s.color { 3 } else { 1 };
                    for x in &mut v[..n] {
                        *x *= f;
                    }
                }
            }
        }
        p
    }

    /// A slider's value at its first entry scaled by `factor`, as `--set` writes it
    /// (colours as R,G,B, linear).
    pub fn value(&self, slider: &Slider, factor: f32) -> String {
        let Some(v) = slider
            .slots
            .first()
            .and_then(|&i| self.params.get(i as usize))
        else {
            return String::new();
        };
        if slider.color {
            format!("{},{},{}", v[0] * factor, v[1] * factor, v[2] * factor)
        } else {
            format!("{}", v[0] * factor)
        }
    }
}

/// A venation pattern's layers: colour with the vein mask as alpha, then height.
#[derive(Debug, Clone, Copy)]
struct VeinLayers {
    color: u32,
    height: u32,
    texel: [f32; 2],
}

struct Compiler<'a> {
    lib: &'a MaterialLibrary,
    asset_dir: &'a Path,
    ops: Vec<Op>,
    params: Vec<[f32; 4]>,
    packed: Vec<f32>,
    layers: Vec<Vec<u8>>,
    layer_side: u32,
    /// Layers of image files (and their texel sizes), `None` where unreadable.
    images: HashMap<String, Option<(u32, [f32; 2])>>,
    venations: HashMap<String, Option<VeinLayers>>,
    /// Packed vein patterns by their parameters, and width functions by file.
    patterns: HashMap<String, Option<u32>>,
    widths: HashMap<String, Option<u32>>,
    sliders: BTreeMap<String, (Vec<u32>, bool)>,
    warnings: Vec<String>,
}

impl CreateMaterial for Compiler<'_> {
    /// Where the material's program starts in `O`, and its length.
    type Material = (u32, u32);

    fn renderer(&self) -> Renderer {
        Renderer::OpenGl
    }

    fn create_material(&mut self, root: NodeId) -> (u32, u32) {
        // Far fewer than u32::MAX instructions: each is a node of a bounded tree.
        let start = self.ops.len();
        self.shader(Some(root), 0);
        if max_depth(&self.ops[start..]) > STACK as i32 {
            self.warn(format!(
                "a material needs more than the viewer's {STACK} values at once; it is drawn neutral grey"
            ));
            self.ops.truncate(start);
            self.default_shader();
        }
        (start as u32, (self.ops.len() - start) as u32)
    }
}

/// The most values a program holds on the stack at once.
fn max_depth(ops: &[Op]) -> i32 {
    let (mut d, mut most) = (0, 0);
    for op in ops {
        d += op.depth_change();
        most = most.max(d);
    }
    most
}

impl<'a> Compiler<'a> {
    fn new(lib: &'a MaterialLibrary, asset_dir: &'a Path) -> Self {
        Compiler {
            lib,
            asset_dir,
            ops: Vec::new(),
            params: Vec::new(),
            packed: Vec::new(),
            layers: Vec::new(),
            layer_side: 1,
            images: HashMap::new(),
            venations: HashMap::new(),
            patterns: HashMap::new(),
            widths: HashMap::new(),
            sliders: BTreeMap::new(),
            warnings: Vec::new(),
        }
    }

    fn warn(&mut self, w: String) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    fn push(&mut self, op: Op) {
        self.ops.push(op);
    }

    /// A slot of `P`; `slider`: the `shader.param` it belongs to, if the sliders may
    /// change it.
    fn slot(&mut self, v: [f32; 4], slider: Option<(&str, &str, bool)>) -> u32 {
        // Trees hold a few thousand values at most; `P` is far below u32::MAX entries.
        let i = self.params.len() as u32;
        self.params.push(v);
        if let Some((shader, param, color)) = slider {
            self.sliders
                .entry(format!("{shader}.{param}"))
                .or_insert_with(|| (Vec::new(), color))
                .0
                .push(i);
        }
        i
    }

    /// Pushes a number of a node's shader (a slider's).
    fn number(&mut self, shader: &str, param: &str, x: f32) {
        let slot = self.slot([x, 0.0, 0.0, 0.0], Some((shader, param, false)));
        self.push(Op::Const { slot });
    }

    /// Pushes a constant of the viewer's own (no slider).
    fn fixed(&mut self, v: [f32; 3]) {
        let slot = self.slot([v[0], v[1], v[2], 0.0], None);
        self.push(Op::Const { slot });
    }

    fn color_value(&mut self, shader: &str, param: &str, c: Rgb) {
        let [r, g, b] = c.to_linear();
        let slot = self.slot([r, g, b, 0.0], Some((shader, param, true)));
        self.push(Op::Const { slot });
    }

    /// Pushes a colour input: a constant or a sub-tree's colour.
    fn color(&mut self, shader: &str, param: &str, c: Input<Rgb>, depth: u32) {
        match c {
            Input::Value(c) => self.color_value(shader, param, c),
            Input::Node(n) => self.color_of(n, depth + 1),
        }
    }

    /// Pushes a weight input: a constant or a sub-tree's weight.
    fn weight(&mut self, shader: &str, param: &str, w: Input<f32>, depth: u32) {
        match w {
            Input::Value(w) => self.number(shader, param, w),
            Input::Node(n) => self.weight_of(n, depth + 1),
        }
    }

    /// A node read as its typed form; `None` (with a warning) where its values do not
    /// fit or the tree is too deep.
    fn typed(&mut self, id: NodeId, depth: u32) -> Option<ShadeNode> {
        if depth > MAX_DEPTH {
            self.warn(format!("shade trees deeper than {MAX_DEPTH} nodes are cut"));
            return None;
        }
        match ShadeNode::from_node(self.lib.node(id)) {
            Ok(n) => Some(n),
            Err(e) => {
                self.warn(format!("{e} (neutral grey instead)"));
                None
            }
        }
    }

    /// Lambert of neutral grey.
    fn default_shader(&mut self) {
        self.fixed([0.8; 3]);
        self.lambert();
    }

    /// Lambert of the colour on the stack, with OpenGL's default ambient reflectance
    /// (0.2), as the preview draws lambert.
    fn lambert(&mut self) {
        self.fixed([0.2; 3]);
        self.fixed([0.0; 3]);
        self.fixed([0.0; 3]);
        self.push(Op::Phong);
    }

    /// Pushes the light node `id` sends to the eye.
    fn shader(&mut self, id: Option<NodeId>, depth: u32) {
        let Some(node) = id.and_then(|id| self.typed(id, depth)) else {
            return self.default_shader();
        };
        let depth = depth + 1;
        match node {
            ShadeNode::Material(m) => self.shader(m.surface, depth),
            ShadeNode::Lambert(l) => {
                self.color("lambert", "diffuse", l.diffuse, depth);
                self.lambert();
            }
            ShadeNode::Phong(p) => {
                self.color("phong", "diffuse", p.diffuse, depth);
                self.color("phong", "ambient", p.ambient, depth);
                self.color("phong", "specular", p.specular, depth);
                self.number("phong", "specular_scale", p.specular_scale);
                self.push(Op::Scale);
                self.number("phong", "coefficient", p.coefficient);
                self.push(Op::Phong);
            }
            ShadeNode::Gl(g) => {
                self.color("GL", "diffuse", g.diffuse, depth);
                self.color("GL", "ambient", g.ambient, depth);
                self.color("GL", "specular", g.specular, depth);
                self.number("GL", "coefficient", g.coefficient);
                self.push(Op::Phong);
            }
            ShadeNode::LeafBdf(l) => self.leaf(&l, depth),
            ShadeNode::Blend(b) => {
                self.side("b", b.b, depth);
                self.side("a", b.a, depth);
                self.weight(Blend::SHADER, "weight", b.weight, depth);
                self.push(Op::Mix);
            }
            ShadeNode::Bumpmap(b) => {
                let bumped = b.bump.is_some_and(|n| self.bump(n, depth));
                self.shader(b.shader, depth);
                if bumped {
                    self.push(Op::Unbump);
                }
            }
            ShadeNode::Transmission(t) => {
                self.color("transmission", "color", t.color, depth);
                self.number("transmission", "strength", t.strength);
                self.push(Op::Scale);
                self.push(Op::Transmit);
            }
            ShadeNode::Hair(h) => self.hair(&h, depth),
            ShadeNode::ShadowScale(_) => {
                self.warn("`shadow_scale` as a surface shader is drawn neutral grey".into());
                self.default_shader();
            }
            ShadeNode::User(name) => {
                self.warn(format!(
                    "shader `{name}` of the model's shader file is drawn neutral grey (the viewer knows only sprig's shaders)"
                ));
                self.default_shader();
            }
            // Colours and weights used as a shader: lambert of them.
            other => {
                self.color_node(&other, depth);
                self.lambert();
            }
        }
    }

    /// A blend's side as a shader: a sub-tree, or a constant colour lit as lambert.
    fn side(&mut self, param: &str, c: Input<Rgb>, depth: u32) {
        match c {
            Input::Node(n) => self.shader(Some(n), depth),
            Input::Value(c) => {
                self.color_value(Blend::SHADER, param, c);
                self.lambert();
            }
        }
    }

    fn leaf(&mut self, l: &LeafBdf, depth: u32) {
        let s = LeafBdf::SHADER;
        self.color(s, "diffuse", l.diffuse, depth);
        match l.back_diffuse {
            Some(b) => self.color(s, "back_diffuse", b, depth),
            None => self.color(s, "diffuse", l.diffuse, depth),
        }
        self.color(s, "specular", l.specular, depth);
        for (p, x) in [
            ("specular_power", l.specular_power),
            ("value", l.value),
            ("saturation", l.saturation),
            ("translucency", l.translucency),
            ("transparency", l.transparency),
        ] {
            self.number(s, p, x);
        }
        self.push(Op::Leaf);
    }

    fn hair(&mut self, h: &Hair, depth: u32) {
        let s = Hair::SHADER;
        if h.model != 0 {
            self.warn(
                "`hair` with `model` 1 (Chiang et al.) is drawn with Kajiya–Kay in the viewer"
                    .into(),
            );
        }
        self.color(s, "diffuse", h.diffuse, depth);
        self.color(s, "specular", h.specular, depth);
        self.number(s, "specular_power", h.specular_power);
        self.number(s, "backscatter", h.backscatter);
        self.push(Op::Hair);
    }

    /// Pushes node `id`'s colour (a shader's: its diffuse colour).
    fn color_of(&mut self, id: NodeId, depth: u32) {
        match self.typed(id, depth) {
            Some(node) => self.color_node(&node, depth + 1),
            None => self.fixed([0.8; 3]),
        }
    }

    fn color_node(&mut self, node: &ShadeNode, depth: u32) {
        match node {
            ShadeNode::TextureRgb(t) => self.texture(t),
            ShadeNode::Venation(v) => match self.venation(v) {
                Some(l) => match v.output {
                    2 => self.push(Op::LayerAlpha { layer: l.color }),
                    3 => self.push(Op::LayerAlpha { layer: l.height }),
                    _ => self.push(Op::Layer {
                        layer: l.color,
                        wrap: false,
                    }),
                },
                None => self.color_value(Venation::SHADER, "blade_color", v.blade_color),
            },
            ShadeNode::Blend(b) => {
                self.color(Blend::SHADER, "b", b.b, depth);
                self.color(Blend::SHADER, "a", b.a, depth);
                self.weight(Blend::SHADER, "weight", b.weight, depth);
                self.push(Op::Mix);
            }
            ShadeNode::Lambert(l) => self.color("lambert", "diffuse", l.diffuse, depth),
            ShadeNode::Phong(p) => self.color("phong", "diffuse", p.diffuse, depth),
            ShadeNode::Gl(g) => self.color("GL", "diffuse", g.diffuse, depth),
            ShadeNode::LeafBdf(l) => self.color(LeafBdf::SHADER, "diffuse", l.diffuse, depth),
            ShadeNode::Hair(h) => self.color(Hair::SHADER, "diffuse", h.diffuse, depth),
            ShadeNode::Transmission(t) => self.color("transmission", "color", t.color, depth),
            ShadeNode::Material(m) => match m.surface {
                Some(n) => self.color_of(n, depth),
                None => self.fixed([0.8; 3]),
            },
            ShadeNode::Bumpmap(b) => match b.shader {
                Some(n) => self.color_of(n, depth),
                None => self.fixed([0.8; 3]),
            },
            ShadeNode::Outline(_) | ShadeNode::ParallelVeins(_) => self.weight_node(node, depth),
            ShadeNode::TextureBumpmapNormal(_) | ShadeNode::ShadowScale(_) | ShadeNode::User(_) => {
                self.fixed([0.8; 3])
            }
        }
    }

    /// Pushes node `id`'s weight in [0, 1].
    fn weight_of(&mut self, id: NodeId, depth: u32) {
        match self.typed(id, depth) {
            Some(node) => self.weight_node(&node, depth + 1),
            None => self.fixed([0.5; 3]),
        }
    }

    fn weight_node(&mut self, node: &ShadeNode, depth: u32) {
        match node {
            ShadeNode::Outline(o) => self.outline(o),
            ShadeNode::ParallelVeins(p) => self.parallel_veins(p),
            ShadeNode::Venation(v) => match self.venation(v) {
                Some(l) => self.push(Op::LayerAlpha { layer: l.color }),
                None => self.fixed([0.0; 3]),
            },
            ShadeNode::TextureRgb(_) => {
                self.color_node(node, depth);
                self.push(Op::Mean);
            }
            // As the preview: other trees weigh half.
            _ => self.fixed([0.5; 3]),
        }
    }

    /// Pushes a bump map's scale and [`Op::Bump`]; whether it did (else the normal stays).
    fn bump(&mut self, id: NodeId, depth: u32) -> bool {
        let (layer, texel, alpha, wrap, (shader, scale)) = match self.typed(id, depth) {
            Some(ShadeNode::TextureBumpmapNormal(b)) => {
                let Some(file) = &b.texture else {
                    return false;
                };
                if b.project != 3 {
                    self.warn("bump projections other than 3 (the surface's texture coordinates) are not available in the viewer".into());
                }
                let Some((layer, texel)) = self.image(file) else {
                    return false;
                };
                let k = (TextureBumpmapNormal::SHADER, b.bump_scale);
                (layer, texel, false, b.wrap != 0, k)
            }
            Some(ShadeNode::Venation(v)) => {
                let Some(l) = self.venation(&v) else {
                    return false;
                };
                (
                    l.height,
                    l.texel,
                    true,
                    false,
                    (Venation::SHADER, v.bump_scale),
                )
            }
            Some(other) => {
                let name = other.shader().to_string();
                self.warn(format!("bump shader `{name}` is drawn without its bumps"));
                return false;
            }
            None => return false,
        };
        let texel = self.slot([texel[0], texel[1], 0.0, 0.0], None);
        self.number(shader, "bump_scale", scale);
        self.push(Op::Bump {
            layer,
            texel,
            alpha,
            wrap,
        });
        true
    }

    fn texture(&mut self, t: &TextureRgb) {
        let Some(file) = &t.texture else {
            self.warn(format!("`{}` without a texture file", TextureRgb::SHADER));
            return self.fixed([1.0; 3]);
        };
        match self.image(file) {
            Some((layer, _)) => self.push(Op::Layer {
                layer,
                wrap: t.wrap != 0,
            }),
            // As the path tracer: an unreadable texture looks up as white.
            None => self.fixed([1.0; 3]),
        }
    }

    fn outline(&mut self, o: &Outline) {
        let width_function = o
            .width_function
            .as_deref()
            .and_then(|f| self.width_function(f));
        self.number(Outline::SHADER, "width", o.width);
        self.number(Outline::SHADER, "softness", o.softness);
        self.push(Op::Outline {
            width_function,
            perpendicular: o.perpendicular != 0,
        });
    }

    fn parallel_veins(&mut self, p: &ParallelVeins) {
        let key = format!("{:?}", p.pattern());
        let pattern = match self.patterns.get(&key) {
            Some(at) => *at,
            None => {
                let at = self.pack_veins(p);
                self.patterns.insert(key, at);
                at
            }
        };
        let Some(pattern) = pattern else {
            return self.fixed([0.0; 3]);
        };
        let width_function = p
            .width_function
            .as_deref()
            .and_then(|f| self.width_function(f));
        self.push(Op::Veins {
            pattern,
            width_function,
        });
    }

    /// A vein pattern packed into `V` (`None`: impossible parameters, or no room).
    fn pack_veins(&mut self, p: &ParallelVeins) -> Option<u32> {
        let pattern = p
            .pattern()
            .ok()
            .and_then(|params| sprig_pattern::ParallelVeins::new(&params).ok());
        let Some(pattern) = pattern else {
            self.warn("`parallel_veins` with parameters outside their ranges draws no veins (sprig render says which)".into());
            return None;
        };
        let room = MAX_PACKED.saturating_sub(self.packed.len());
        let Some(words) = pattern.packed(room) else {
            self.warn(format!(
                "vein patterns need more than the viewer's {MAX_PACKED} values; the rest draw no veins"
            ));
            return None;
        };
        // Below MAX_PACKED (2^24) values: the offset fits u32.
        let at = self.packed.len() as u32;
        self.packed.extend(words);
        Some(at)
    }

    /// A width function's samples in `V` (`None`: unreadable; the geometry's width then).
    fn width_function(&mut self, file: &str) -> Option<u32> {
        if let Some(o) = self.widths.get(file) {
            return *o;
        }
        let offset = match sprig_companion::read_function(&self.asset_dir.join(file), None) {
            Ok(f) if self.packed.len() + WIDTH_SAMPLES <= MAX_PACKED => {
                let at = self.packed.len() as u32;
                self.packed.extend(f.sampled(WIDTH_SAMPLES));
                Some(at)
            }
            Ok(_) => None,
            Err(e) => {
                self.warn(format!("{e} (the blade's width from its geometry instead)"));
                None
            }
        };
        self.widths.insert(file.to_string(), offset);
        offset
    }

    /// A new layer of RGBA bytes, `side`² of them, or `None` past [`MAX_LAYERS`].
    fn add_layer(&mut self, image: image::RgbaImage) -> Option<u32> {
        if self.layers.len() >= MAX_LAYERS {
            self.warn(format!(
                "the viewer holds at most {MAX_LAYERS} textures; the rest are drawn without"
            ));
            return None;
        }
        self.layers.push(image.into_raw());
        Some(self.layers.len() as u32 - 1)
    }

    /// An image resampled to a layer: the layers' side grows to the largest image (at
    /// most [`MAX_LAYER_SIDE`]); layers made before are resampled to it when it grows.
    fn layer_of(&mut self, image: image::RgbaImage) -> Option<u32> {
        let side = image.width().max(image.height()).clamp(1, MAX_LAYER_SIDE);
        if side > self.layer_side {
            let old = self.layer_side;
            for l in &mut self.layers {
                let img = image::RgbaImage::from_raw(old, old, std::mem::take(l))
                    // Every layer holds old² texels (made by this function).
                    .expect("a layer of the layers' side");
                *l = image::imageops::resize(
                    &img,
                    side,
                    side,
                    image::imageops::FilterType::Triangle,
                )
                .into_raw();
            }
            self.layer_side = side;
        }
        let s = self.layer_side;
        let fitted = if image.dimensions() == (s, s) {
            image
        } else {
            image::imageops::resize(&image, s, s, image::imageops::FilterType::Triangle)
        };
        self.add_layer(fitted)
    }

    /// An image file's layer and texel size.
    fn image(&mut self, file: &str) -> Option<(u32, [f32; 2])> {
        if let Some(l) = self.images.get(file) {
            return *l;
        }
        let layer = match sprig_render::texture::Texture::open(&self.asset_dir.join(file)) {
            Ok(t) if t.width > 0 && t.height > 0 => {
                let byte =
                    |x: f32| (sprig_material::color::linear_to_srgb(x) * 255.0).round() as u8;
                let img = image::RgbaImage::from_fn(t.width as u32, t.height as u32, |x, y| {
                    let c = t.texels[y as usize * t.width + x as usize];
                    image::Rgba([byte(c.x), byte(c.y), byte(c.z), 255])
                });
                let texel = [1.0 / t.width as f32, 1.0 / t.height as f32];
                self.layer_of(img).map(|i| (i, texel))
            }
            Ok(_) => None,
            Err(e) => {
                self.warn(e);
                None
            }
        };
        self.images.insert(file.to_string(), layer);
        layer
    }

    /// A venation pattern's layers, grown once for each distinct pattern.
    fn venation(&mut self, v: &Venation) -> Option<VeinLayers> {
        let file = v.width_function.as_deref()?;
        let f = match sprig_companion::read_function(&self.asset_dir.join(file), None) {
            Ok(f) => f,
            Err(e) => {
                self.warn(e.to_string());
                return None;
            }
        };
        let job = match v.job(&f.sampled(WIDTH_SAMPLES)) {
            Ok(j) => j,
            Err(e) => {
                self.warn(e);
                return None;
            }
        };
        if let Some(l) = self.venations.get(&job.key) {
            return *l;
        }
        let layers = match job.run_shared() {
            Ok(t) => self.vein_layers(&t),
            Err(e) => {
                self.warn(e);
                None
            }
        };
        self.venations.insert(job.key.clone(), layers);
        layers
    }

    fn vein_layers(&mut self, t: &sprig_venation::VeinTextures) -> Option<VeinLayers> {
        let (w, h) = (t.width, t.height);
        if w == 0 || h == 0 {
            return None;
        }
        let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
        let at = |x: u32, y: u32| y as usize * w as usize + x as usize;
        let color = image::RgbaImage::from_fn(w, h, |x, y| {
            let i = at(x, y);
            let [r, g, b] = t.color[i].map(byte);
            image::Rgba([r, g, b, byte(t.mask[i])])
        });
        let height = image::RgbaImage::from_fn(w, h, |x, y| {
            let i = at(x, y);
            image::Rgba([0, 0, 0, byte(t.bump[i])])
        });
        let color = self.layer_of(color)?;
        let height = self.layer_of(height)?;
        Some(VeinLayers {
            color,
            height,
            texel: [1.0 / w as f32, 1.0 / h as f32],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sprig_material::{Node, Value};

    /// A library of one `leaf_bdf` material.
    fn leaf_scene(translucency: f32) -> Scene {
        let mut lib = MaterialLibrary::default();
        let leaf = lib.intern(Node::new(
            "leaf_bdf",
            [("translucency", Value::Float(translucency))],
        ));
        lib.add_material(leaf);
        Scene {
            materials: lib,
            ..Scene::default()
        }
    }

    #[test]
    fn a_leaf_compiles_to_one_balanced_program_with_its_sliders() {
        let p = Programs::compile(&leaf_scene(0.7));
        assert_eq!(p.check(), Ok(()));
        assert_eq!(p.programs.len(), 1);
        assert_eq!(p.ops.last(), Some(&Op::Leaf));
        let names: Vec<&str> = p.sliders.iter().map(|s| s.name.as_str()).collect();
        assert!(names.contains(&"leaf_bdf.translucency"), "{names:?}");
        assert!(names.contains(&"leaf_bdf.diffuse"), "{names:?}");
    }

    #[test]
    fn sliders_scale_their_slots_and_say_the_value() {
        let p = Programs::compile(&leaf_scene(0.5));
        let k = p
            .sliders
            .iter()
            .position(|s| s.name == "leaf_bdf.translucency")
            .unwrap();
        let slot = p.sliders[k].slots[0] as usize;
        let factors = HashMap::from([("leaf_bdf.translucency".to_string(), 1.5f32)]);
        let scaled = p.with_factors(&factors);
        assert_eq!(scaled[slot][0], 0.75);
        // Every other slot is as compiled.
        let changed = (0..p.params.len())
            .filter(|&i| scaled[i] != p.params[i])
            .count();
        assert_eq!(changed, 1);
        assert_eq!(p.value(&p.sliders[k], 1.5), "0.75");
    }

    #[test]
    fn unbalanced_or_out_of_range_programs_are_refused() {
        let mut p = Programs::compile(&leaf_scene(0.5));
        let (start, len) = p.programs.values().next().copied().unwrap();
        // One value too few for the leaf BDF.
        p.ops.remove(start as usize);
        let root = *p.programs.keys().next().unwrap();
        p.programs.insert(root, (start, len - 1));
        assert!(
            p.check().unwrap_err().contains("pops 8 of 7"),
            "{:?}",
            p.check()
        );
        let mut q = Programs::compile(&leaf_scene(0.5));
        q.ops[0] = Op::Layer {
            layer: 3,
            wrap: true,
        };
        assert!(
            q.check().unwrap_err().contains("layer 3 of 0"),
            "{:?}",
            q.check()
        );
    }
}
