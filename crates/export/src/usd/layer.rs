//! The USD layer as a stream of specs: prims, their attributes and relationships, and the
//! layer's metadata, told to a [`Layer`] in the order the scene is walked. The exporter
//! walks the scene once; [`Text`] writes `.usda`, [`super::crate_file::Crate`] the binary
//! `.usdc`. A stream rather than a tree in memory because a million hairs are hundreds of
//! megabytes of points: the text is written as it comes, and the crate file writes each
//! value's data as it comes and keeps only the (small) structure until the end.

use std::io::Write;

/// A value of an attribute, a layer's metadata or its custom data. Arrays are borrowed:
/// the exporter holds them only while they are written.
#[derive(Debug, Clone, Copy)]
pub enum Value<'a> {
    Bool(bool),
    Int(i32),
    Int64(i64),
    Float(f32),
    Double(f64),
    Token(&'a str),
    String(&'a str),
    /// An asset path, as written between the `@`s.
    Asset(&'a str),
    Float2([f32; 2]),
    Float3([f32; 3]),
    Float4([f32; 4]),
    Ints(&'a [i32]),
    Floats(&'a [f32]),
    Float2s(&'a [[f32; 2]]),
    Float3s(&'a [[f32; 3]]),
    /// Half-precision quaternions, each (real, i, j, k) as the text writes them.
    Quaths(&'a [[f32; 4]]),
}

/// A prim's metadata.
#[derive(Debug, Clone, Copy)]
pub enum PrimMeta<'a> {
    /// `prepend apiSchemas = [...]`.
    ApiSchemas(&'a [&'a str]),
    /// `kind = "..."`.
    Kind(&'a str),
}

/// An attribute: `[uniform] TYPE NAME [= VALUE] [.connect = <PATH>] [(METADATA)]`.
#[derive(Debug, Clone, Copy)]
pub struct Attribute<'a> {
    pub name: &'a str,
    /// The USD value type's name: `point3f[]`, `color3f`, `token`, …
    pub type_name: &'a str,
    pub uniform: bool,
    pub value: Option<Value<'a>>,
    /// The path of the attribute it is connected to.
    pub connection: Option<&'a str>,
    /// Token-valued metadata: `interpolation`, `colorSpace`.
    pub meta: &'a [(&'a str, &'a str)],
}

impl<'a> Attribute<'a> {
    /// A varying attribute with a value and no metadata.
    pub fn new(type_name: &'a str, name: &'a str, value: Value<'a>) -> Self {
        Attribute {
            name,
            type_name,
            uniform: false,
            value: Some(value),
            connection: None,
            meta: &[],
        }
    }

    /// A uniform attribute with a value.
    pub fn uniform(type_name: &'a str, name: &'a str, value: Value<'a>) -> Self {
        Attribute {
            uniform: true,
            ..Attribute::new(type_name, name, value)
        }
    }

    /// A declared output or input without a value.
    pub fn declared(type_name: &'a str, name: &'a str) -> Self {
        Attribute {
            value: None,
            ..Attribute::new(type_name, name, Value::Bool(false))
        }
    }

    /// An attribute connected to `path`.
    pub fn connected(type_name: &'a str, name: &'a str, path: &'a str) -> Self {
        Attribute {
            connection: Some(path),
            ..Attribute::declared(type_name, name)
        }
    }

    pub fn with_meta(self, meta: &'a [(&'a str, &'a str)]) -> Self {
        Attribute { meta, ..self }
    }
}

/// The layer's own metadata.
#[derive(Debug, Clone)]
pub struct LayerInfo<'a> {
    /// `customLayerData`, in the order written.
    pub custom: Vec<(&'a str, Value<'a>)>,
    pub default_prim: &'a str,
    pub meters_per_unit: f64,
    pub up_axis: &'a str,
}

/// Receives a layer as the scene is walked: [`Layer::start`] once, then prims opened and
/// closed in nesting order with their properties between, then [`Layer::finish`].
pub trait Layer {
    fn start(&mut self, info: &LayerInfo) -> std::io::Result<()>;
    /// `def TYPE "NAME"`, inside the prim open now (the layer's root when none is).
    fn begin_prim(&mut self, type_name: &str, name: &str, meta: &[PrimMeta])
    -> std::io::Result<()>;
    fn end_prim(&mut self) -> std::io::Result<()>;
    /// An attribute of the prim open now.
    fn attribute(&mut self, a: &Attribute) -> std::io::Result<()>;
    /// `rel NAME = <T>` or, where `list`, `rel NAME = [<T>, …]` (the same targets; the text
    /// keeps the form it was written in).
    fn relationship(&mut self, name: &str, targets: &[&str], list: bool) -> std::io::Result<()>;
    fn finish(&mut self) -> std::io::Result<()>;
}

/// Writes the layer as USD text (`.usda`), four spaces of indent a level.
pub struct Text<W: Write> {
    out: W,
    depth: usize,
}

impl<W: Write> Text<W> {
    pub fn new(out: W) -> Self {
        Text { out, depth: 0 }
    }

    fn indent(&mut self, extra: usize) -> std::io::Result<()> {
        write!(self.out, "{:1$}", "", (self.depth + extra) * 4)
    }
}

/// A string as a USD string literal.
pub fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn list<T>(
    out: &mut impl Write,
    v: &[T],
    mut item: impl FnMut(&mut dyn Write, &T) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write!(out, "[")?;
    for (k, x) in v.iter().enumerate() {
        if k > 0 {
            write!(out, ", ")?;
        }
        item(out, x)?;
    }
    write!(out, "]")
}

fn tuple(out: &mut dyn Write, v: &[f32]) -> std::io::Result<()> {
    write!(out, "(")?;
    for (k, x) in v.iter().enumerate() {
        if k > 0 {
            write!(out, ", ")?;
        }
        write!(out, "{x}")?;
    }
    write!(out, ")")
}

/// A value as USD text.
pub fn write_value(out: &mut impl Write, v: &Value) -> std::io::Result<()> {
    match *v {
        Value::Bool(b) => write!(out, "{}", b as u8),
        Value::Int(x) => write!(out, "{x}"),
        Value::Int64(x) => write!(out, "{x}"),
        Value::Float(x) => write!(out, "{x}"),
        Value::Double(x) => write!(out, "{x}"),
        Value::Token(s) | Value::String(s) => write!(out, "{}", quoted(s)),
        Value::Asset(s) => write!(out, "@{s}@"),
        Value::Float2(x) => tuple(out, &x),
        Value::Float3(x) => tuple(out, &x),
        Value::Float4(x) => tuple(out, &x),
        Value::Ints(v) => list(out, v, |o, x| write!(o, "{x}")),
        Value::Floats(v) => list(out, v, |o, x| write!(o, "{x}")),
        Value::Float2s(v) => list(out, v, |o, x| tuple(o, x)),
        Value::Float3s(v) => list(out, v, |o, x| tuple(o, x)),
        Value::Quaths(v) => list(out, v, |o, x| tuple(o, x)),
    }
}

/// The text type name of a custom-data value.
fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Bool(_) => "bool",
        Value::Int(_) => "int",
        Value::Int64(_) => "int64",
        Value::Float(_) => "float",
        Value::Double(_) => "double",
        Value::Token(_) => "token",
        Value::String(_) => "string",
        Value::Asset(_) => "asset",
        Value::Float2(_) => "float2",
        Value::Float3(_) => "float3",
        Value::Float4(_) => "float4",
        Value::Ints(_) => "int[]",
        Value::Floats(_) => "float[]",
        Value::Float2s(_) => "float2[]",
        Value::Float3s(_) => "float3[]",
        Value::Quaths(_) => "quath[]",
    }
}

impl<W: Write> Layer for Text<W> {
    fn start(&mut self, info: &LayerInfo) -> std::io::Result<()> {
        let out = &mut self.out;
        writeln!(out, "#usda 1.0")?;
        writeln!(out, "(")?;
        writeln!(out, "    customLayerData = {{")?;
        for (key, v) in &info.custom {
            write!(out, "        {} {key} = ", type_name(v))?;
            write_value(out, v)?;
            writeln!(out)?;
        }
        writeln!(out, "    }}")?;
        writeln!(out, "    defaultPrim = {}", quoted(info.default_prim))?;
        writeln!(out, "    metersPerUnit = {}", info.meters_per_unit)?;
        writeln!(out, "    upAxis = {}", quoted(info.up_axis))?;
        writeln!(out, ")")?;
        writeln!(out)
    }

    fn begin_prim(
        &mut self,
        type_name: &str,
        name: &str,
        meta: &[PrimMeta],
    ) -> std::io::Result<()> {
        self.indent(0)?;
        write!(self.out, "def {type_name} {}", quoted(name))?;
        if !meta.is_empty() {
            writeln!(self.out, " (")?;
            for m in meta {
                self.indent(1)?;
                match m {
                    PrimMeta::ApiSchemas(s) => {
                        write!(self.out, "prepend apiSchemas = ")?;
                        list(&mut self.out, s, |o, x| write!(o, "{}", quoted(x)))?;
                        writeln!(self.out)?;
                    }
                    PrimMeta::Kind(k) => writeln!(self.out, "kind = {}", quoted(k))?,
                }
            }
            self.indent(0)?;
            write!(self.out, ")")?;
        }
        writeln!(self.out)?;
        self.indent(0)?;
        writeln!(self.out, "{{")?;
        self.depth += 1;
        Ok(())
    }

    fn end_prim(&mut self) -> std::io::Result<()> {
        self.depth -= 1;
        self.indent(0)?;
        writeln!(self.out, "}}")
    }

    fn attribute(&mut self, a: &Attribute) -> std::io::Result<()> {
        let uniform = if a.uniform { "uniform " } else { "" };
        if let Some(v) = &a.value {
            self.indent(0)?;
            write!(self.out, "{uniform}{} {} = ", a.type_name, a.name)?;
            write_value(&mut self.out, v)?;
        }
        if let Some(path) = a.connection {
            if a.value.is_some() {
                writeln!(self.out)?;
            }
            self.indent(0)?;
            write!(
                self.out,
                "{uniform}{} {}.connect = <{path}>",
                a.type_name, a.name
            )?;
        }
        if a.value.is_none() && a.connection.is_none() {
            self.indent(0)?;
            write!(self.out, "{uniform}{} {}", a.type_name, a.name)?;
        }
        if !a.meta.is_empty() {
            writeln!(self.out, " (")?;
            for (key, v) in a.meta {
                self.indent(1)?;
                writeln!(self.out, "{key} = {}", quoted(v))?;
            }
            self.indent(0)?;
            write!(self.out, ")")?;
        }
        writeln!(self.out)
    }

    fn relationship(&mut self, name: &str, targets: &[&str], list: bool) -> std::io::Result<()> {
        self.indent(0)?;
        write!(self.out, "rel {name} = ")?;
        if list {
            self::list(&mut self.out, targets, |o, t| write!(o, "<{t}>"))?;
            writeln!(self.out)
        } else {
            writeln!(
                self.out,
                "<{}>",
                targets.first().copied().unwrap_or_default()
            )
        }
    }

    fn finish(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
