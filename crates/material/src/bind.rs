//! Material modules bound into shade trees (thesis §4.4–4.6, App. B). `@Mt("shader", …)`
//! starts a material; each `%m` among its values is filled, in preorder, by the next
//! sub-material module `@Ms("shader", …)`. Values bind positionally in the description's
//! order (a color or vector takes three numbers or one token), then by name
//! (`name = v`, written by the parser as the string `"name="` and the values);
//! parameters left out take their defaults, or are left out without one.

use crate::color::MaterialColor;
use crate::library::{MaterialLibrary, Node, NodeId};
use crate::renderer::Renderer;
use crate::shader_file::{ParamDecl, ShaderFile};
use crate::value::{ParamType, Value};

/// One value of a material module as the L-system wrote it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Arg<'a> {
    Number(f32),
    Text(&'a str),
}

/// What a material module did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A material is complete: it applies to the surfaces that follow.
    Material(NodeId),
    /// Waiting for the sub-material modules of its `%m` tokens.
    Pending,
    /// The shader has no description for the target renderer: skipped (its
    /// sub-material modules too).
    Skipped(String),
}

/// How deep a shade tree may nest (`%m` within `%m`): the thesis's trees are a few
/// levels deep, and backends compile and print trees recursively.
pub const MAX_TREE_DEPTH: usize = 64;

/// A node whose `%m` parameters are not all filled yet.
#[derive(Debug)]
struct Partial {
    node: Node,
    /// Indices into `node.params` that wait for a sub-material, in order.
    waiting: std::collections::VecDeque<usize>,
}

/// Binds material modules one after another, keeping the shade tree being built.
#[derive(Debug)]
pub struct Binder {
    pub shaders: ShaderFile,
    pub renderer: Renderer,
    /// `--set` values that nodes of their shader take, whatever the module gave.
    pub overrides: Vec<crate::Override>,
    /// Where files named by shaders are looked for when a node is bound (the model's
    /// folder); `None`: not checked.
    pub asset_dir: Option<std::path::PathBuf>,
    /// The place in the string of the module being bound: an int `seed` left at −1
    /// takes it, so that every leaf's pattern differs (thesis Fig. 6.12) and the same
    /// string gives the same patterns.
    pub place: u32,
    stack: Vec<Partial>,
    /// Sub-material modules still to skip (of a skipped material).
    skip: usize,
}

impl Binder {
    pub fn new(shaders: ShaderFile, renderer: Renderer) -> Binder {
        Binder {
            shaders,
            renderer,
            overrides: Vec::new(),
            asset_dir: None,
            place: 0,
            stack: Vec::new(),
            skip: 0,
        }
    }

    /// Whether a tree is waiting for sub-material modules.
    pub fn pending(&self) -> bool {
        !self.stack.is_empty() || self.skip > 0
    }

    /// Something other than a sub-material module came: a tree still waiting is an error
    /// (`%m` without its `@Ms`).
    pub fn interrupt(&mut self) -> Result<(), String> {
        self.skip = 0;
        if self.stack.is_empty() {
            return Ok(());
        }
        let missing: usize = self.stack.iter().map(|p| p.waiting.len()).sum();
        let root = self.stack[0].node.shader.clone();
        self.stack.clear();
        Err(format!(
            "material `{root}` has {missing} `%m` token{} without a sub-material module (`@Ms`) to fill {}",
            if missing == 1 { "" } else { "s" },
            if missing == 1 { "it" } else { "them" }
        ))
    }

    /// A material module (`sub`: `@Ms`, else `@Mt`) with its shader name and values.
    pub fn module(
        &mut self,
        lib: &mut MaterialLibrary,
        sub: bool,
        shader: &str,
        args: &[Arg],
        table: Option<&MaterialColor>,
    ) -> Result<Outcome, String> {
        if !sub {
            self.interrupt()?;
        } else if self.skip > 0 {
            self.skip -= 1;
            self.skip += count_m(args);
            return Ok(Outcome::Skipped(format!(
                "`{shader}` belongs to a skipped material"
            )));
        } else if self.stack.is_empty() {
            return Err(format!(
                "sub-material module `@Ms(\"{shader}\", …)` with no `%m` to fill: a shade tree starts with `@Mt`"
            ));
        }
        let Some(desc) = self.shaders.find(shader, self.renderer) else {
            if self.shaders.knows(shader) {
                self.skip = count_m(args);
                return Ok(Outcome::Skipped(format!(
                    "shader `{shader}` has no description for {}",
                    self.renderer
                )));
            }
            return Err(format!(
                "unknown shader `{shader}`: no shader file describes it"
            ));
        };
        let (mut node, waiting) = bind(&desc.name, &desc.params, args, table)?;
        for o in &self.overrides {
            o.apply(&mut node);
        }
        for (name, v) in &mut node.params {
            if name == "seed" && *v == Value::Int(-1) {
                *v = Value::Int((self.place & 0x7fff_ffff) as i32);
            }
        }
        let partial = Partial {
            node,
            waiting: waiting.into(),
        };
        if !partial.waiting.is_empty() {
            if self.stack.len() >= MAX_TREE_DEPTH {
                let root = self.stack[0].node.shader.clone();
                // The rest of the tree's sub-material modules are skipped, not each an
                // error of its own.
                self.skip = partial.waiting.len()
                    + self.stack.iter().map(|p| p.waiting.len()).sum::<usize>();
                self.stack.clear();
                return Err(format!(
                    "material `{root}` nests sub-materials more than {MAX_TREE_DEPTH} deep (every backend walks a shade tree recursively)"
                ));
            }
            self.stack.push(partial);
            return Ok(Outcome::Pending);
        }
        self.check(&partial.node)?;
        let mut id = lib.intern(partial.node);
        // Fill the parents' slots, finishing each complete parent in turn.
        while let Some(top) = self.stack.last_mut() {
            let Some(slot) = top.waiting.pop_front() else {
                break;
            };
            top.node.params[slot].1 = Value::Node(id);
            if !top.waiting.is_empty() {
                return Ok(Outcome::Pending);
            }
            let done = self.stack.pop().map(|p| p.node);
            match done {
                Some(n) => {
                    self.check(&n)?;
                    id = lib.intern(n)
                }
                None => break,
            }
        }
        lib.add_material(id);
        Ok(Outcome::Material(id))
    }
}

impl Binder {
    /// A complete node's values against what its shader can work with.
    fn check(&self, node: &Node) -> Result<(), String> {
        crate::ShadeNode::from_node(node)
            .map_err(|e| e.to_string())?
            .check(self.asset_dir.as_deref())
    }
}

fn count_m(args: &[Arg]) -> usize {
    args.iter().filter(|a| **a == Arg::Text("%m")).count()
}

/// Binds the values to a description: the node (with placeholders where `%m` stands) and
/// the indices of those placeholders.
fn bind(
    shader: &str,
    decls: &[ParamDecl],
    args: &[Arg],
    table: Option<&MaterialColor>,
) -> Result<(Node, Vec<usize>), String> {
    let mut values: Vec<Option<Value>> = vec![None; decls.len()];
    let mut waiting_decl: Vec<usize> = Vec::new();
    let mut i = 0;
    let mut next_decl = 0;
    // Positional values.
    while i < args.len() && !is_name(args[i]) {
        let Some(decl) = decls.get(next_decl) else {
            return Err(format!(
                "too many values for `{shader}`: it takes {} parameter{} ({})",
                decls.len(),
                if decls.len() == 1 { "" } else { "s" },
                decls
                    .iter()
                    .map(|d| format!("{} {}", d.ty.name(), d.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        let (v, used) = value(shader, decl, &args[i..], table)?;
        if v.is_none() {
            waiting_decl.push(next_decl);
        }
        values[next_decl] = v.or(Some(Value::Int(0)));
        i += used;
        next_decl += 1;
    }
    // Named values.
    let mut named = vec![false; decls.len()];
    while i < args.len() {
        let Arg::Text(t) = args[i] else {
            return Err(format!(
                "in `{shader}`, a positional value follows named ones; write positional values first"
            ));
        };
        let Some(name) = t.strip_suffix('=').filter(|_| is_name(args[i])) else {
            return Err(format!(
                "in `{shader}`, the positional value \"{t}\" follows named ones; write positional values first"
            ));
        };
        let Some(k) = decls.iter().position(|d| d.name == name) else {
            return Err(format!(
                "`{shader}` has no parameter `{name}` (it has: {})",
                decls
                    .iter()
                    .map(|d| d.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        if k < next_decl || named[k] {
            return Err(format!("`{name}` of `{shader}` is given twice"));
        }
        named[k] = true;
        if i + 1 >= args.len() || is_name(args[i + 1]) {
            return Err(format!("`{name} =` of `{shader}` has no value"));
        }
        let (v, used) = value(shader, &decls[k], &args[i + 1..], table)?;
        if v.is_none() {
            waiting_decl.push(k);
        }
        values[k] = v.or(Some(Value::Int(0)));
        i += 1 + used;
    }
    waiting_decl.sort_unstable();
    let mut params = Vec::new();
    let mut waiting = Vec::new();
    for (k, (decl, v)) in decls.iter().zip(values).enumerate() {
        let v = v.or_else(|| decl.default.clone());
        if let Some(v) = v {
            if waiting_decl.contains(&k) {
                waiting.push(params.len());
            }
            params.push((decl.name.clone(), v));
        }
    }
    Ok((
        Node {
            shader: shader.to_string(),
            params,
        },
        waiting,
    ))
}

fn is_name(a: Arg) -> bool {
    matches!(a, Arg::Text(t) if t.len() > 1 && t.ends_with('=') && !t.starts_with('%'))
}

/// One parameter's value from the front of `args`: the value (`None` for `%m`) and how
/// many arguments it took.
fn value(
    shader: &str,
    decl: &ParamDecl,
    args: &[Arg],
    table: Option<&MaterialColor>,
) -> Result<(Option<Value>, usize), String> {
    let what = format!("{} `{}` of `{shader}`", decl.ty.name(), decl.name);
    if let Arg::Text(t) = args[0] {
        if t == "%m" {
            return Ok((None, 1));
        }
        if let Some(tok) = t.strip_prefix('%').filter(|s| s.len() == 1) {
            let Some(m) = table else {
                return Err(format!(
                    "`{t}` for the {what} reads the material table, but the model has none (give one with -M or `;` colours from a .mat)"
                ));
            };
            let v = match (tok, decl.ty) {
                // The table's values as it holds them, with their colour space (§4.5).
                ("a", ParamType::Color | ParamType::Vector) => Value::Color(m.ambient()),
                ("d", ParamType::Color | ParamType::Vector) => Value::Color(m.diffuse()),
                ("s", ParamType::Color | ParamType::Vector) => Value::Color(m.specular()),
                ("h", ParamType::Float) => Value::Float(m.shininess),
                ("h", ParamType::Int) => Value::Int(m.shininess as i32),
                ("a" | "d" | "s" | "h", _) => {
                    return Err(format!("`{t}` does not fit the {what}"));
                }
                _ => {
                    return Err(format!(
                        "unknown token `{t}` for the {what} (tokens: %a %d %s %h %m)"
                    ));
                }
            };
            return Ok((Some(cast(v, decl.ty)), 1));
        }
        return match decl.ty {
            ParamType::String => Ok((Some(Value::String(t.to_string())), 1)),
            _ => Err(format!(
                "the string \"{t}\" is given where the {what} is declared"
            )),
        };
    }
    let n = decl.ty.numbers();
    if n == 0 {
        return Err(match decl.ty {
            ParamType::Shader => format!("the {what} takes a sub-material (`%m`), not a number"),
            _ => format!("a number is given where the {what} is declared (a quoted string)"),
        });
    }
    let nums: Vec<f32> = args
        .iter()
        .take(n)
        .map_while(|a| match a {
            Arg::Number(x) => Some(*x),
            Arg::Text(_) => None,
        })
        .collect();
    if nums.len() < n {
        return Err(format!(
            "the {what} takes three numbers or one token, but {} number{} given",
            nums.len(),
            if nums.len() == 1 { " is" } else { "s are" }
        ));
    }
    if let Some(x) = nums.iter().find(|x| !x.is_finite()) {
        return Err(format!(
            "the {what} is given {x}, which is not a finite number"
        ));
    }
    let v = match decl.ty {
        ParamType::Int => Value::Int(nums[0] as i32),
        ParamType::Float => Value::Float(nums[0]),
        ParamType::Color => Value::linear([nums[0], nums[1], nums[2]]),
        _ => Value::Vector([nums[0], nums[1], nums[2]]),
    };
    Ok((Some(v), n))
}

fn cast(v: Value, ty: ParamType) -> Value {
    match (v, ty) {
        (Value::Color(c), ParamType::Vector) => Value::Vector(c.rgb),
        (v, _) => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn binder() -> Binder {
        Binder::new(ShaderFile::defaults(), Renderer::Sprig)
    }

    /// Algorithm 2's table entry: specular 46 69 38 of 255.
    fn table() -> MaterialColor {
        MaterialColor {
            ambient: [0.1, 0.1, 0.1],
            diffuse: [0.2, 0.6, 0.1],
            specular: [46.0 / 255.0, 69.0 / 255.0, 38.0 / 255.0],
            shininess: 30.0,
            space: crate::ColorSpace::Srgb,
            ..MaterialColor::default()
        }
    }

    #[test]
    fn the_lupine_leaf_of_algorithm_2_gives_figure_4_8() {
        let mut lib = MaterialLibrary::default();
        let mut b = binder();
        let d = 0.056f32;
        let (r, g, bl) = (0.663296, 0.708069, 0.079677);
        let bumpiness = 2.3 - 2.0 * d;
        let coefficient = 20.0 - d * 18.0;
        let specular_scale = 0.2 + 0.8 * d;
        use Arg::{Number as N, Text as T};
        let t = table();
        let m = T("%m");
        assert_eq!(
            b.module(&mut lib, false, "material", &[m, m], Some(&t)),
            Ok(Outcome::Pending)
        );
        assert_eq!(
            b.module(&mut lib, true, "bumpmap", &[m, m], Some(&t)),
            Ok(Outcome::Pending)
        );
        b.module(
            &mut lib,
            true,
            "texture_bumpmap_normal",
            &[T("bumpy.png"), N(3.0), N(bumpiness), N(1.0)],
            Some(&t),
        )
        .unwrap();
        b.module(
            &mut lib,
            true,
            "phong",
            &[
                N(0.0),
                N(0.0),
                N(0.0),
                N(r),
                N(g),
                N(bl),
                T("%s"),
                N(coefficient),
                N(specular_scale),
            ],
            Some(&t),
        )
        .unwrap();
        let out = b
            .module(
                &mut lib,
                true,
                "shadow_scale",
                &[N(0.2), N(0.25), N(0.2)],
                Some(&t),
            )
            .unwrap();
        let Outcome::Material(root) = out else {
            panic!("{out:?}")
        };
        let text = lib.print(root, "material_107");
        for want in [
            "\"surface\" \"bumpmap\" {",
            "\"bump\" \"texture_bumpmap_normal\" {",
            "\"texture\" \"bumpy.png\"",
            "\"project\" 3",
            "\"bump_scale\" 2.188",
            "\"wrap\" 1",
            "\"shader\" \"phong\" {",
            "\"diffuse\" 0.663296 0.708069 0.079677",
            "\"specular\" 0.18039216 0.27058825 0.14901961 /* sRGB */",
            "\"coefficient\" 18.992",
            "\"specular_scale\" 0.2448",
            "\"shadow\" \"shadow_scale\" {",
            "\"scale\" 0.2 0.25 0.2",
        ] {
            assert!(text.contains(want), "{want} in\n{text}");
        }
        assert!(!b.pending());
    }

    #[test]
    fn a_seed_left_at_minus_one_takes_the_modules_place() {
        let mut lib = MaterialLibrary::default();
        let mut b = binder();
        let mut seed = |place: u32, args: &[Arg]| {
            b.place = place;
            let Ok(Outcome::Material(id)) = b.module(&mut lib, false, "parallel_veins", args, None)
            else {
                panic!()
            };
            lib.node(id).get("seed").cloned()
        };
        assert_eq!(seed(17, &[]), Some(Value::Int(17)));
        assert_eq!(seed(40, &[]), Some(Value::Int(40)));
        // A seed the module gives stays.
        let given = [Arg::Text("seed="), Arg::Number(5.0)];
        assert_eq!(seed(40, &given), Some(Value::Int(5)));
    }

    #[test]
    fn defaults_named_values_and_casts() {
        let mut lib = MaterialLibrary::default();
        let mut b = binder();
        use Arg::{Number as N, Text as T};
        let out = b
            .module(
                &mut lib,
                false,
                "phong",
                &[
                    N(0.1),
                    N(0.2),
                    N(0.3),
                    T("coefficient="),
                    N(7.9),
                    T("diffuse="),
                    N(1.0),
                    N(0.0),
                    N(0.0),
                ],
                None,
            )
            .unwrap();
        let Outcome::Material(id) = out else { panic!() };
        let n = lib.node(id);
        assert_eq!(n.get("ambient"), Some(&Value::linear([0.1, 0.2, 0.3])));
        assert_eq!(n.get("diffuse"), Some(&Value::linear([1.0, 0.0, 0.0])));
        assert_eq!(n.get("coefficient"), Some(&Value::Float(7.9)));
        assert_eq!(n.get("specular_scale"), Some(&Value::Float(1.0)));
        // An int parameter truncates; a parameter without default is left out.
        let f = ShaderFile::parse(Path::new("s"), "SPRIG t { int n; string file; };").unwrap();
        let mut b = Binder::new(f, Renderer::Sprig);
        let Outcome::Material(id) = b.module(&mut lib, false, "t", &[N(2.7)], None).unwrap() else {
            panic!()
        };
        assert_eq!(lib.node(id).params, vec![("n".to_string(), Value::Int(2))]);
    }

    #[test]
    fn errors() {
        let mut lib = MaterialLibrary::default();
        use Arg::{Number as N, Text as T};
        let e = |shader: &str, args: &[Arg], table: Option<&MaterialColor>| {
            binder()
                .module(&mut MaterialLibrary::default(), false, shader, args, table)
                .unwrap_err()
        };
        assert!(e("marble", &[], None).contains("unknown shader `marble`"));
        assert!(
            e("lambert", &[N(1.0), N(0.0), N(0.0), N(4.0)], None)
                .contains("too many values for `lambert`")
        );
        assert!(
            e(
                "phong",
                &[
                    N(0.0),
                    N(0.0),
                    N(0.0),
                    N(1.0),
                    N(1.0),
                    N(1.0),
                    N(0.0),
                    N(0.0),
                    N(0.0),
                    T("x")
                ],
                None
            )
            .contains("the string \"x\" is given where the float `coefficient`")
        );
        assert!(e("lambert", &[T("%d")], None).contains("material table"));
        assert!(e("lambert", &[N(1.0), N(0.5)], None).contains("three numbers or one token"));
        assert!(e("lambert", &[T("colour="), N(1.0)], None).contains("no parameter `colour`"));
        let mut b = binder();
        assert_eq!(
            b.module(&mut lib, false, "material", &[T("%m"), T("%m")], None),
            Ok(Outcome::Pending)
        );
        b.module(&mut lib, true, "lambert", &[], None).unwrap();
        assert!(
            b.interrupt()
                .unwrap_err()
                .contains("1 `%m` token without a sub-material module")
        );
        assert!(
            b.module(&mut lib, true, "lambert", &[], None)
                .unwrap_err()
                .contains("no `%m` to fill")
        );
    }

    #[test]
    fn a_shader_for_another_renderer_is_skipped_with_its_subtree() {
        let mut lib = MaterialLibrary::default();
        let mut b = binder();
        use Arg::{Number as N, Text as T};
        let s = b
            .module(
                &mut lib,
                false,
                "GL",
                &[T("%m"), N(1.0), N(0.0), N(0.0)],
                None,
            )
            .unwrap();
        assert!(matches!(s, Outcome::Skipped(_)), "{s:?}");
        assert!(matches!(
            b.module(&mut lib, true, "lambert", &[], None),
            Ok(Outcome::Skipped(_))
        ));
        assert!(!b.pending());
        let gl = Binder::new(ShaderFile::defaults(), Renderer::OpenGl)
            .module(
                &mut lib,
                false,
                "GL",
                &[N(0.1), N(0.1), N(0.1), N(1.0), N(0.0), N(0.0)],
                None,
            )
            .unwrap();
        assert!(matches!(gl, Outcome::Material(_)));
    }
}

/// The daylily leaf of the thesis's Fig. 6.10 builds the tree of Fig. 6.9 even before the
/// path tracer has its outline, vein and leaf nodes. (The figure's text as extracted
/// gives the outer `blend` two `%m` for three sub-materials; with blend's weight, a and b
/// all from sub-shaders — the outline chooses between rim and blade — it takes three.)
#[cfg(test)]
mod daylily {
    use super::*;

    #[test]
    fn figure_6_10_builds_the_shade_tree_of_figure_6_9() {
        use Arg::{Number as N, Text as T};
        let mut lib = MaterialLibrary::default();
        let mut b = Binder::new(ShaderFile::defaults(), Renderer::Sprig);
        let t = MaterialColor {
            specular: [0.1, 0.1, 0.1],
            ..Default::default()
        };
        let m = T("%m");
        let modules: Vec<(bool, &str, Vec<Arg>)> = vec![
            (false, "material", vec![m, m]),
            (true, "blend", vec![m, m, m]),
            (true, "outline", vec![N(0.05), T("leafWidth.func")]),
            (true, "transmission", vec![N(0.6), N(0.94), N(0.1), N(0.5)]),
            (
                true,
                "leaf_bdf",
                vec![
                    m,
                    T("%s"),
                    N(2.0),
                    N(0.9),
                    N(0.9),
                    N(0.7),
                    N(0.2),
                    N(10.0),
                    N(4.0),
                ],
            ),
            (true, "blend", vec![m, m]),
            (true, "blend", vec![m, m]),
            (
                true,
                "parallel_veins",
                vec![
                    N(24.0),
                    N(0.01),
                    N(1.6),
                    N(20.0),
                    N(0.0),
                    N(0.0),
                    T("leafWidth.func"),
                ],
            ),
            (true, "texture_rgb", vec![T("veins.png")]),
            (true, "texture_rgb", vec![T("leafBlade.png")]),
            (true, "shadow_scale", vec![N(0.5), N(0.5), N(0.5)]),
        ];
        let mut last = Outcome::Pending;
        for (sub, shader, args) in &modules {
            last = b.module(&mut lib, *sub, shader, args, Some(&t)).unwrap();
        }
        let Outcome::Material(root) = last else {
            panic!("{last:?}")
        };
        // Node types and nesting.
        let shape = |id: NodeId| -> String {
            fn walk(lib: &MaterialLibrary, id: NodeId, out: &mut String) {
                let n = lib.node(id);
                out.push_str(&n.shader);
                let kids: Vec<_> = n
                    .params
                    .iter()
                    .filter_map(|(_, v)| match v {
                        Value::Node(c) => Some(*c),
                        _ => None,
                    })
                    .collect();
                if !kids.is_empty() {
                    out.push('(');
                    for (i, k) in kids.iter().enumerate() {
                        if i > 0 {
                            out.push(' ');
                        }
                        walk(lib, *k, out);
                    }
                    out.push(')');
                }
            }
            let mut s = String::new();
            walk(&lib, id, &mut s);
            s
        };
        assert_eq!(
            shape(root),
            "material(blend(outline transmission leaf_bdf(blend(blend(parallel_veins texture_rgb) texture_rgb))) shadow_scale)"
        );
        let bdf = lib.node(
            lib.nodes()
                .iter()
                .position(|n| n.shader == "leaf_bdf")
                .map(|i| NodeId(i as u32))
                .unwrap(),
        );
        assert_eq!(bdf.get("cone_angle"), Some(&Value::Float(10.0)));
        assert_eq!(bdf.get("samples"), Some(&Value::Int(4)));
        assert_eq!(bdf.get("specular"), Some(&Value::linear([0.1, 0.1, 0.1])));
    }
}
