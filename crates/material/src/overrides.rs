//! Parameter overrides from the command line (`--set SHADER.PARAM=VALUE`): every node of
//! one shader takes the value, whatever its material module gave. They let a user switch
//! a model's appearance without editing it, e.g. the translucency, transparency and cone
//! angle columns of the thesis's Table 5.1 (`--set leaf_bdf.cone_angle=0`).

use crate::library::Node;
use crate::shader_file::ShaderFile;
use crate::value::{ParamType, Value};
use std::fmt;
use std::str::FromStr;

/// One parameter of one shader, set to one value.
///
/// `"SHADER.PARAM=VALUE".parse()` reads the form and keeps the value as text
/// ([`Value::String`]); [`Override::check`] then types it against the shader descriptions.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub shader: String,
    pub param: String,
    pub value: Value,
}

/// An override that is not `SHADER.PARAM=VALUE`, or does not suit the shader descriptions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    #[error("write SHADER.PARAM=VALUE, e.g. leaf_bdf.translucency=0.8")]
    Syntax,
    #[error("no shader file describes a shader `{0}`")]
    NoShader(String),
    #[error("`{shader}` has no parameter `{param}` (it has {})", .known.join(", "))]
    NoParam {
        shader: String,
        param: String,
        /// The parameters the shader has.
        known: Vec<String>,
    },
    #[error("`{0}` is not a number")]
    NotANumber(String),
    #[error("`{0}` is not R,G,B or one number")]
    NotATriple(String),
    #[error("a shader parameter takes a sub-material module, not a value")]
    ShaderParam,
}

/// `SHADER.PARAM=VALUE`; the value stays text until [`Override::check`].
impl FromStr for Override {
    type Err = OverrideError;
    fn from_str(text: &str) -> Result<Override, OverrideError> {
        let (target, value) = text.split_once('=').ok_or(OverrideError::Syntax)?;
        let (shader, param) = target
            .trim()
            .split_once('.')
            .filter(|(s, p)| !s.is_empty() && !p.is_empty())
            .ok_or(OverrideError::Syntax)?;
        Ok(Override {
            shader: shader.to_string(),
            param: param.to_string(),
            value: Value::String(value.trim().to_string()),
        })
    }
}

/// `SHADER.PARAM=VALUE` as it is written on a command line.
impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}=", self.shader, self.param)?;
        match value_text(&self.value) {
            Some(v) => f.write_str(&v),
            None => write!(f, "{}", self.value),
        }
    }
}

/// A value as override text (`R,G,B` for colours and vectors).
fn value_text(v: &Value) -> Option<String> {
    Some(match v {
        Value::Int(i) => i.to_string(),
        Value::Float(x) => x.to_string(),
        Value::String(s) => s.clone(),
        Value::Color(crate::Rgb { rgb: c, .. }) | Value::Vector(c) => {
            format!("{},{},{}", c[0], c[1], c[2])
        }
        Value::Node(_) => return None,
    })
}

impl Override {
    /// Reads `SHADER.PARAM=VALUE` against the shader descriptions (see [`Override::check`]).
    pub fn parse(text: &str, shaders: &ShaderFile) -> Result<Override, OverrideError> {
        text.parse::<Override>()?.check(shaders)
    }

    /// The override typed against the shader descriptions: the shader and its parameter
    /// must exist, the value must suit the parameter's type (a number; a colour or vector
    /// as `R,G,B` or one number; a string as it is). A checked override checks again.
    pub fn check(&self, shaders: &ShaderFile) -> Result<Override, OverrideError> {
        let desc = shaders
            .descriptions
            .iter()
            .rev()
            .find(|d| d.name == self.shader)
            .ok_or_else(|| OverrideError::NoShader(self.shader.clone()))?;
        let Some((_, decl)) = desc.param(&self.param) else {
            return Err(OverrideError::NoParam {
                shader: self.shader.clone(),
                param: self.param.clone(),
                known: desc.params.iter().map(|p| p.name.clone()).collect(),
            });
        };
        let text = value_text(&self.value).ok_or(OverrideError::ShaderParam)?;
        Ok(Override {
            value: parse_value(text.trim(), decl.ty)?,
            ..self.clone()
        })
    }

    /// Sets the parameter on `node` if it is of this shader.
    pub fn apply(&self, node: &mut Node) {
        if node.shader != self.shader {
            return;
        }
        match node.params.iter_mut().find(|(n, _)| *n == self.param) {
            Some((_, v)) => *v = self.value.clone(),
            None => node.params.push((self.param.clone(), self.value.clone())),
        }
    }
}

fn parse_value(s: &str, ty: ParamType) -> Result<Value, OverrideError> {
    let number = |s: &str| {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| OverrideError::NotANumber(s.to_string()))
    };
    match ty {
        ParamType::Int => Ok(Value::Int(number(s)? as i32)),
        ParamType::Float => Ok(Value::Float(number(s)?)),
        ParamType::String => Ok(Value::String(s.to_string())),
        ParamType::Color | ParamType::Vector => {
            let v: Vec<f32> = s.split(',').map(number).collect::<Result<_, _>>()?;
            let c = match v.as_slice() {
                [x] => [*x; 3],
                [r, g, b] => [*r, *g, *b],
                _ => return Err(OverrideError::NotATriple(s.to_string())),
            };
            Ok(if ty == ParamType::Color {
                Value::linear(c)
            } else {
                Value::Vector(c)
            })
        }
        ParamType::Shader => Err(OverrideError::ShaderParam),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_are_checked_against_the_descriptions() {
        let s = ShaderFile::defaults();
        let o = Override::parse("leaf_bdf.cone_angle=0", &s).unwrap();
        assert_eq!(o.value, Value::Float(0.0));
        let o = Override::parse("leaf_bdf.samples=4.7", &s).unwrap();
        assert_eq!(o.value, Value::Int(4));
        let o = Override::parse("phong.diffuse=0.1,0.5,0.2", &s).unwrap();
        assert_eq!(o.value, Value::linear([0.1, 0.5, 0.2]));
        let e = Override::parse("leaf_bdf.fuzz=1", &s)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("`leaf_bdf` has no parameter `fuzz` (it has diffuse,"),
            "{e}"
        );
        let err = |t: &str| Override::parse(t, &s).unwrap_err().to_string();
        assert_eq!(
            err("leef_bdf.value=1"),
            "no shader file describes a shader `leef_bdf`"
        );
        assert_eq!(err("leaf_bdf.value=high"), "`high` is not a number");
        assert_eq!(err("phong.diffuse=1,2"), "`1,2` is not R,G,B or one number");
        assert_eq!(err("phong.diffuse=1,x,2"), "`x` is not a number");
        assert_eq!(
            err("bumpmap.bump=1"),
            "a shader parameter takes a sub-material module, not a value"
        );
        let mut n = Node {
            shader: "leaf_bdf".into(),
            params: vec![("value".into(), Value::Float(1.0))],
        };
        Override::parse("leaf_bdf.value=0.5", &s)
            .unwrap()
            .apply(&mut n);
        Override::parse("leaf_bdf.transparency=0.25", &s)
            .unwrap()
            .apply(&mut n);
        Override::parse("phong.coefficient=3", &s)
            .unwrap()
            .apply(&mut n);
        assert_eq!(
            n.params,
            vec![
                ("value".into(), Value::Float(0.5)),
                ("transparency".into(), Value::Float(0.25))
            ]
        );
    }

    #[test]
    fn overrides_parse_from_text() {
        let o: Override = " leaf_bdf.cone_angle = 0.5 ".parse().unwrap();
        assert_eq!(o.shader, "leaf_bdf");
        assert_eq!(o.param, "cone_angle");
        assert_eq!(o.value, Value::String("0.5".into()));
        assert_eq!(o.to_string(), "leaf_bdf.cone_angle=0.5");
        let syntax = "write SHADER.PARAM=VALUE, e.g. leaf_bdf.translucency=0.8";
        for bad in [
            "leaf_bdf.value",
            "leaf_bdf=1",
            ".value=1",
            "leaf_bdf.=1",
            "",
            "=1",
        ] {
            let e = bad.parse::<Override>().unwrap_err();
            assert_eq!(e, OverrideError::Syntax, "{bad}");
            assert_eq!(e.to_string(), syntax);
        }
        // Checking types the value; a checked override checks again to the same.
        let s = ShaderFile::defaults();
        let c = o.check(&s).unwrap();
        assert_eq!(c.value, Value::Float(0.5));
        assert_eq!(c.check(&s), Ok(c.clone()));
        let d = Override::parse("phong.diffuse=0.5", &s).unwrap();
        assert_eq!(d.value, Value::linear([0.5; 3]));
        assert_eq!(d.to_string(), "phong.diffuse=0.5,0.5,0.5");
        assert_eq!(d.check(&s), Ok(d.clone()));
    }
}
