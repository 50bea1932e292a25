//! The binary buffer of a glTF file: buffer views, accessors with the bounds glTF asks
//! for, and the GLB container (or a `.gltf` with its `.bin`).

use super::Prim;
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Default)]
pub(super) struct Buffers {
    bin: Vec<u8>,
}

fn buffer0() -> json::Index<json::Buffer> {
    json::Index::new(0)
}

impl Buffers {
    /// A view of `bytes`, aligned to 4 bytes (every accessor type's component size
    /// divides 4).
    pub fn view(
        &mut self,
        root: &mut json::Root,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        root.push(json::buffer::View {
            buffer: buffer0(),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: None,
        })
    }

    /// An accessor of float vectors (`N` components), with min and max where asked
    /// (glTF requires them for positions).
    pub fn floats<const N: usize>(
        &mut self,
        root: &mut json::Root,
        data: &[[f32; N]],
        target: Option<json::buffer::Target>,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let view = self.view(root, &bytes, target);
        let (min, max) = if bounds {
            let mut lo = [f32::INFINITY; N];
            let mut hi = [f32::NEG_INFINITY; N];
            for v in data {
                for k in 0..N {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            (
                Some(serde_json::json!(lo.to_vec())),
                Some(serde_json::json!(hi.to_vec())),
            )
        } else {
            (None, None)
        };
        let type_ = match N {
            2 => json::accessor::Type::Vec2,
            3 => json::accessor::Type::Vec3,
            4 => json::accessor::Type::Vec4,
            _ => json::accessor::Type::Scalar,
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(data.len()),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: None,
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    pub fn indices(&mut self, root: &mut json::Root, idx: &[u32]) -> json::Index<json::Accessor> {
        let bytes: Vec<u8> = idx.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(root, &bytes, Some(json::buffer::Target::ElementArrayBuffer));
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(idx.len()),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::U32,
            )),
            extensions: None,
            extras: None,
            type_: Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    pub fn primitive(
        &mut self,
        root: &mut json::Root,
        p: &Prim,
        material: json::Index<json::Material>,
        mode: json::mesh::Mode,
    ) -> json::mesh::Primitive {
        use json::buffer::Target::ArrayBuffer;
        use json::mesh::Semantic;
        let mut attributes = BTreeMap::new();
        attributes.insert(
            Valid(Semantic::Positions),
            self.floats(root, &p.positions, Some(ArrayBuffer), true),
        );
        if !p.normals.is_empty() {
            attributes.insert(
                Valid(Semantic::Normals),
                self.floats(root, &p.normals, Some(ArrayBuffer), false),
            );
        }
        // sprig's v runs up the image (OpenGL's convention, as USD's st); glTF's runs
        // down: v becomes 1 − v, which turns the bitangent over (w negated).
        if !p.uvs.is_empty() {
            let uvs: Vec<[f32; 2]> = p.uvs.iter().map(|&[u, v]| [u, 1.0 - v]).collect();
            attributes.insert(
                Valid(Semantic::TexCoords(0)),
                self.floats(root, &uvs, Some(ArrayBuffer), false),
            );
        }
        if !p.tangents.is_empty() {
            let tangents: Vec<[f32; 4]> = p
                .tangents
                .iter()
                .map(|&[x, y, z, w]| [x, y, z, -w])
                .collect();
            attributes.insert(
                Valid(Semantic::Tangents),
                self.floats(root, &tangents, Some(ArrayBuffer), false),
            );
        }
        json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: None,
            indices: Some(self.indices(root, &p.indices)),
            material: Some(material),
            mode: Valid(mode),
            targets: None,
        }
    }

    /// Writes the root and the buffer: one GLB, or the JSON and a `.bin` beside it.
    pub fn write(
        mut self,
        mut root: json::Root,
        path: &Path,
        binary: bool,
    ) -> Result<Vec<PathBuf>, String> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let bin_path = path.with_extension("bin");
        let uri = (!binary).then(|| {
            bin_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene.bin".into())
        });
        if !self.bin.is_empty() {
            root.buffers = vec![json::Buffer {
                byte_length: USize64::from(self.bin.len()),
                name: None,
                uri: uri.clone(),
                extensions: None,
                extras: None,
            }];
        }
        let text = root
            .to_vec()
            .map_err(|e| format!("cannot serialize the glTF JSON: {e}"))?;
        let cannot = |p: &Path, e: std::io::Error| format!("cannot write `{}`: {e}", p.display());
        if !binary {
            std::fs::write(path, &text).map_err(|e| cannot(path, e))?;
            if self.bin.is_empty() {
                return Ok(vec![path.to_path_buf()]);
            }
            std::fs::write(&bin_path, &self.bin).map_err(|e| cannot(&bin_path, e))?;
            return Ok(vec![path.to_path_buf(), bin_path]);
        }
        let mut json_chunk = text;
        while !json_chunk.len().is_multiple_of(4) {
            json_chunk.push(b' ');
        }
        let mut glb = Vec::with_capacity(28 + json_chunk.len() + self.bin.len());
        let total = 12
            + 8
            + json_chunk.len()
            + if self.bin.is_empty() {
                0
            } else {
                8 + self.bin.len()
            };
        let total = u32::try_from(total).map_err(|_| {
            format!(
                "`{}`: the scene is over 4 GiB, more than a GLB holds; write `.gltf` instead",
                path.display()
            )
        })?;
        glb.extend_from_slice(b"glTF");
        glb.extend_from_slice(&2u32.to_le_bytes());
        glb.extend_from_slice(&total.to_le_bytes());
        glb.extend_from_slice(&(json_chunk.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"JSON");
        glb.extend_from_slice(&json_chunk);
        if !self.bin.is_empty() {
            glb.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
            glb.extend_from_slice(b"BIN\0");
            glb.extend_from_slice(&self.bin);
        }
        std::fs::write(path, &glb).map_err(|e| cannot(path, e))?;
        Ok(vec![path.to_path_buf()])
    }
}
