//! Parameter overrides from the command line (`--set SHADER.PARAM=VALUE`): every node of
//! one shader takes the value, whatever its material module gave. They let a user switch
//! a model's appearance without editing it, e.g. the translucency, transparency and cone
//! angle columns of the thesis's Table 5.1 (`--set leaf_bdf.cone_angle=0`).

use crate::library::Node;
use crate::shader_file::ShaderFile;
use crate::value::{ParamType, Value};

#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub shader: String,
    pub param: String,
    pub value: Value,
}

impl Override {
    /// Reads `SHADER.PARAM=VALUE` against the shader descriptions: the shader and its
    /// parameter must exist, the value must suit the parameter's type (a number; a colour
    /// or vector as `R,G,B` or one number; a string as it is).
    pub fn parse(text: &str, shaders: &ShaderFile) -> Result<Override, String> {
        let bad = |why: String| format!("error: `--set {text}`: {why}");
        let (target, value) = text.split_once('=').ok_or_else(|| {
            bad("write SHADER.PARAM=VALUE, e.g. leaf_bdf.translucency=0.8".into())
        })?;
        let (shader, param) = target.trim().split_once('.').ok_or_else(|| {
            bad("write SHADER.PARAM=VALUE, e.g. leaf_bdf.translucency=0.8".into())
        })?;
        let desc = shaders
            .descriptions
            .iter()
            .rev()
            .find(|d| d.name == shader)
            .ok_or_else(|| bad(format!("no shader file describes a shader `{shader}`")))?;
        let Some((_, decl)) = desc.param(param) else {
            let names: Vec<&str> = desc.params.iter().map(|p| p.name.as_str()).collect();
            return Err(bad(format!(
                "`{shader}` has no parameter `{param}` (it has {})",
                names.join(", ")
            )));
        };
        let value = parse_value(value.trim(), decl.ty).map_err(bad)?;
        Ok(Override {
            shader: shader.to_string(),
            param: param.to_string(),
            value,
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

fn parse_value(s: &str, ty: ParamType) -> Result<Value, String> {
    let number = |s: &str| {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{s}` is not a number"))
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
                _ => return Err(format!("`{s}` is not R,G,B or one number")),
            };
            Ok(if ty == ParamType::Color {
                Value::linear(c)
            } else {
                Value::Vector(c)
            })
        }
        ParamType::Shader => {
            Err("a shader parameter takes a sub-material module, not a value".into())
        }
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
        let e = Override::parse("leaf_bdf.fuzz=1", &s).unwrap_err();
        assert!(
            e.contains("`leaf_bdf` has no parameter `fuzz` (it has diffuse,"),
            "{e}"
        );
        assert!(
            Override::parse("leef_bdf.value=1", &s)
                .unwrap_err()
                .contains("no shader file describes")
        );
        assert!(
            Override::parse("leaf_bdf.value", &s)
                .unwrap_err()
                .contains("SHADER.PARAM=VALUE")
        );
        assert!(
            Override::parse("leaf_bdf.value=high", &s)
                .unwrap_err()
                .contains("not a number")
        );
        assert!(
            Override::parse("bumpmap.bump=1", &s)
                .unwrap_err()
                .contains("sub-material")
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
}
