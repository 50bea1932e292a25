//! The material library (thesis §4.7): shade-tree nodes stored once each (structural
//! hashing: a node is its shader, its bound parameters and its children's ids), and the
//! materials the L-system created with how many material modules produced each.

use crate::value::Value;
use std::collections::HashMap;

/// A node of the library (a material or sub-material).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// A shader with its appearance parameters bound (in description order; parameters
/// without a value or default are left out).
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub shader: String,
    pub params: Vec<(String, Value)>,
}

impl Node {
    /// A node of `shader` with these parameters, as bound.
    pub fn new<'a>(shader: &str, params: impl IntoIterator<Item = (&'a str, Value)>) -> Node {
        Node {
            shader: shader.to_string(),
            params: params
                .into_iter()
                .map(|(n, v)| (n.to_string(), v))
                .collect(),
        }
    }

    pub fn get(&self, name: &str) -> Option<&Value> {
        self.params.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    fn key(&self) -> Vec<u32> {
        let mut k = vec![self.shader.len() as u32];
        k.extend(self.shader.bytes().map(u32::from));
        for (name, v) in &self.params {
            k.push(name.len() as u32);
            k.extend(name.bytes().map(u32::from));
            v.key(&mut k);
        }
        k
    }
}

#[derive(Debug, Clone, Default)]
pub struct MaterialLibrary {
    nodes: Vec<Node>,
    index: HashMap<Vec<u32>, NodeId>,
    /// Root nodes in the order they were first created, with their module counts.
    roots: Vec<(NodeId, u32)>,
    root_index: HashMap<NodeId, usize>,
}

impl MaterialLibrary {
    /// The node's id: an identical node already stored is reused.
    pub fn intern(&mut self, node: Node) -> NodeId {
        let key = node.key();
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(node);
        self.index.insert(key, id);
        id
    }

    /// Records that a material module produced the material rooted at `root`.
    pub fn add_material(&mut self, root: NodeId) {
        match self.root_index.get(&root) {
            Some(&i) => self.roots[i].1 += 1,
            None => {
                self.root_index.insert(root, self.roots.len());
                self.roots.push((root, 1));
            }
        }
    }

    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.0 as usize]
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The materials (roots) with how many material modules produced each.
    pub fn materials(&self) -> &[(NodeId, u32)] {
        &self.roots
    }

    pub fn is_empty(&self) -> bool {
        self.roots.is_empty()
    }

    /// The material as a tree in the layout of the thesis's Fig. 4.8.
    pub fn print(&self, root: NodeId, name: &str) -> String {
        let mut out = format!("material {name} {{\n");
        self.print_params(root, 1, &mut out);
        out.push_str("}\n");
        out
    }

    fn print_params(&self, id: NodeId, depth: usize, out: &mut String) {
        let node = self.node(id);
        let pad = "   ".repeat(depth);
        for (name, v) in &node.params {
            match v {
                Value::Node(child) => {
                    let c = self.node(*child);
                    out.push_str(&format!("{pad}\"{name}\" \"{}\" {{\n", c.shader));
                    self.print_params(*child, depth + 1, out);
                    out.push_str(&format!("{pad}}}\n"));
                }
                v => out.push_str(&format!("{pad}\"{name}\" {v}\n")),
            }
        }
    }

    /// The root shader's name and its tree, for a material of a single node: the
    /// shader itself is the surface.
    pub fn describe(&self, root: NodeId) -> String {
        let n = self.node(root);
        let mut out = format!("\"{}\" {{\n", n.shader);
        self.print_params(root, 1, &mut out);
        out.push_str("}\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_nodes_are_stored_once() {
        let mut lib = MaterialLibrary::default();
        let leaf = |g: f32| Node {
            shader: "lambert".into(),
            params: vec![("diffuse".into(), Value::linear([0.0, g, 0.0]))],
        };
        let a = lib.intern(leaf(0.5));
        let b = lib.intern(leaf(0.5));
        let c = lib.intern(leaf(0.6));
        assert_eq!(a, b);
        assert_ne!(a, c);
        let root = |child| Node {
            shader: "material".into(),
            params: vec![("surface".into(), Value::Node(child))],
        };
        let r1 = lib.intern(root(a));
        let r2 = lib.intern(root(b));
        assert_eq!(r1, r2);
        lib.add_material(r1);
        lib.add_material(r2);
        assert_eq!(lib.materials(), &[(r1, 2)]);
        assert_eq!(lib.nodes().len(), 3);
        assert!(
            lib.describe(r1)
                .contains("\"surface\" \"lambert\" {\n      \"diffuse\" 0 0.5 0\n")
        );
    }
}
