//! Appearance parameter types and values (thesis §4.4: int, float, string, color, vector,
//! shader).

use crate::color::{ColorSpace, Rgb};
use crate::library::NodeId;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamType {
    Int,
    Float,
    String,
    Color,
    Vector,
    Shader,
}

impl ParamType {
    pub fn from_name(s: &str) -> Option<ParamType> {
        Some(match s {
            "int" => ParamType::Int,
            "float" => ParamType::Float,
            "string" => ParamType::String,
            "color" => ParamType::Color,
            "vector" => ParamType::Vector,
            "shader" => ParamType::Shader,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            ParamType::Int => "int",
            ParamType::Float => "float",
            ParamType::String => "string",
            ParamType::Color => "color",
            ParamType::Vector => "vector",
            ParamType::Shader => "shader",
        }
    }

    /// How many L-system numbers a value of this type takes.
    pub fn numbers(self) -> usize {
        match self {
            ParamType::Color | ParamType::Vector => 3,
            ParamType::Int | ParamType::Float => 1,
            ParamType::String | ParamType::Shader => 0,
        }
    }
}

/// A bound appearance parameter. `Node` is a sub-material (`%m`): for a `shader`
/// parameter the sub-shader itself, for the others the value it returns.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Int(i32),
    Float(f32),
    String(String),
    /// A colour as written, with its colour space (material-table tokens give sRGB).
    Color(Rgb),
    Vector([f32; 3]),
    Node(NodeId),
}

impl Value {
    /// The value as a number (floats and ints), if it is one.
    pub fn number(&self) -> Option<f32> {
        match self {
            Value::Float(x) => Some(*x),
            Value::Int(i) => Some(*i as f32),
            _ => None,
        }
    }

    /// The value as a colour: a colour, a vector or a number for all three channels (both
    /// linear).
    pub fn color(&self) -> Option<Rgb> {
        match self {
            Value::Color(c) => Some(*c),
            Value::Vector(c) => Some(Rgb::linear(*c)),
            _ => self.number().map(|x| Rgb::linear([x; 3])),
        }
    }

    /// A linear colour value.
    pub fn linear(rgb: [f32; 3]) -> Value {
        Value::Color(Rgb::linear(rgb))
    }

    /// Bits that identify the value exactly (for the material library's hashing).
    pub(crate) fn key(&self, out: &mut Vec<u32>) {
        match self {
            Value::Int(i) => out.extend([0, *i as u32]),
            Value::Float(f) => out.extend([1, f.to_bits()]),
            Value::String(s) => {
                out.extend([2, s.len() as u32]);
                out.extend(s.bytes().map(u32::from));
            }
            Value::Color(Rgb { rgb: c, space }) => {
                let space = match space {
                    ColorSpace::Linear => 3,
                    ColorSpace::Srgb => 6,
                };
                out.extend([space, c[0].to_bits(), c[1].to_bits(), c[2].to_bits()])
            }
            Value::Vector(c) => out.extend([4, c[0].to_bits(), c[1].to_bits(), c[2].to_bits()]),
            Value::Node(n) => out.extend([5, n.0]),
        }
    }
}

impl std::fmt::Display for Value {
    /// As the thesis's Fig. 4.8 writes values; an sRGB colour (from a material table) with
    /// a comment saying so.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The shortest text that reads back as the same f32.
        let g = |x: f32| format!("{x}");
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => f.write_str(&g(*x)),
            Value::String(s) => write!(f, "\"{s}\""),
            Value::Color(Rgb { rgb: c, space }) => {
                write!(f, "{} {} {}", g(c[0]), g(c[1]), g(c[2]))?;
                match space {
                    ColorSpace::Linear => Ok(()),
                    ColorSpace::Srgb => f.write_str(" /* sRGB */"),
                }
            }
            Value::Vector(c) => write!(f, "{} {} {}", g(c[0]), g(c[1]), g(c[2])),
            Value::Node(n) => write!(f, "<node {}>", n.0),
        }
    }
}
