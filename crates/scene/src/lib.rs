//! The scene: what turtle interpretation makes of a module string, and what every renderer
//! backend and exporter reads (the thesis's pipeline, Fig. 4.9).
//!
//! * Meshes keep, per face, which side of the surface it is (front, back; open generalized
//!   cylinders and patches are two-sided) and its appearance; per vertex, texture
//!   coordinates and tangents; per generalized-cylinder segment, the measurements of the
//!   thesis's Fig. 2.3 (axis, mid-arc and rim lengths) that texture space, veins and hairs
//!   use; open cylinders keep their two outer edges as curves.
//! * Lines (turtle `F` outside cylinders), spheres, discs and polygons stay primitives.
//! * Repeated geometry (Bezier surfaces placed with `~`) is a prototype mesh with instances.
//! * Every primitive records the index of the module that made it.
//! * Appearances are indices into a table, so that material modules (shade trees) and hair
//!   materials can be added as further entries without changing the geometry.

pub mod appearance;
pub mod bounds;
pub mod hair;
pub mod mesh;
pub mod tessellate;
pub mod vector;
pub mod view;

pub use appearance::{Appearance, AppearanceId, Color, ColorSpace, ColorTable, MaterialColor, Rgb};
pub use bounds::Bounds;
pub use hair::{Hair, HairSite, HairTemplate};
pub use mesh::{EdgeCurve, Mesh, MeshKind, Segment, Side};
pub use view::{Camera, Light, LightKind, Projection, RenderMode};

use glam::Mat3;

/// 3D vectors of the scene (f32: what renderers and files use; geometry is computed in f64).
pub type Vec3 = [f32; 3];

/// How lines are drawn (the view file's `line style:`): their widths are pixels (`Pixel`)
/// or world units (`Polygon`: flat ribbons facing the viewer, `Cylinder`: tubes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    #[default]
    Pixel,
    Polygon,
    Cylinder,
}

/// A line drawn by the turtle outside a generalized cylinder (`F`, `G`): a (possibly
/// tapered) cylinder from `start` to `end`.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub start: Vec3,
    pub end: Vec3,
    /// Widths (diameters) at the two ends: world units, or pixels in [`LineStyle::Pixel`].
    pub width_start: f32,
    pub width_end: f32,
    pub appearance: AppearanceId,
    pub module: u32,
}

/// A sphere (`@O`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    pub appearance: AppearanceId,
    pub module: u32,
}

/// A disc (`@c` in the turtle's HL plane, `@o` facing the viewer).
#[derive(Debug, Clone, PartialEq)]
pub struct Disc {
    pub center: Vec3,
    pub normal: Vec3,
    pub radius: f32,
    /// `@o`: turned towards the camera when drawn.
    pub facing_viewer: bool,
    pub appearance: AppearanceId,
    pub module: u32,
}

/// A placed copy of a prototype mesh: `world = linear * local + translation`.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    pub prototype: usize,
    /// Columns of the 3×3 linear part.
    pub linear: [Vec3; 3],
    pub translation: Vec3,
    pub appearance: AppearanceId,
    /// Per-part appearances: a prototype's triangles name a part in their appearance
    /// field (a Bezier surface's patch, which may have colours of its own); parts past
    /// this list use `appearance`.
    pub part_appearances: Vec<AppearanceId>,
    pub module: u32,
}

impl Instance {
    pub fn apply(&self, p: Vec3) -> Vec3 {
        (Mat3::from_cols_array_2d(&self.linear) * glam::Vec3::from(p)
            + glam::Vec3::from(self.translation))
        .into()
    }

    /// A direction (normal, tangent) through the linear part, not normalised.
    pub fn apply_vector(&self, v: Vec3) -> Vec3 {
        (Mat3::from_cols_array_2d(&self.linear) * glam::Vec3::from(v)).into()
    }
}

/// Everything one interpretation of a string produced.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Generalized cylinders and polygons, in world coordinates.
    pub meshes: Vec<Mesh>,
    /// Prototype meshes (Bezier surfaces), placed by `instances`.
    pub prototypes: Vec<Mesh>,
    pub instances: Vec<Instance>,
    pub lines: Vec<Line>,
    pub spheres: Vec<Sphere>,
    pub discs: Vec<Disc>,
    /// Hairs (thesis Ch. 7), instances of `hair_templates`.
    pub hairs: Vec<Hair>,
    /// The view file's `hair:` templates (a straight hair where it names none).
    pub hair_templates: Vec<HairTemplate>,
    pub appearances: Vec<Appearance>,
    pub colors: ColorTable,
    /// Image files of the view file's textures (`Appearance::texture` 1 is the first).
    pub textures: Vec<std::path::PathBuf>,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub background: Color,
    pub line_style: LineStyle,
    pub render_mode: RenderMode,
    /// `diffuse reflection:` of colormap lighting: the index offset at full light.
    pub diffuse_reflection: f32,
    /// `surface ambient:` and `surface diffuse:` of colormap lighting on bicubic surfaces.
    pub surface_ambient: f32,
    pub surface_diffuse: f32,
    /// The model folder: files named by materials (textures) are found from it.
    pub asset_dir: std::path::PathBuf,
    /// Materials made by material modules (`Appearance::material` is a root node here).
    pub materials: sprig_material::MaterialLibrary,
    /// cpfg's view volume: the points the turtle visited (moves, branches, control points,
    /// disc and sphere corners, mesh vertices), which parallel views are framed on
    /// (cpfg-view notes §3.3). Empty before interpretation.
    pub view_volume: Bounds,
}

impl Scene {
    /// The appearance with these values, added once.
    pub fn appearance(&mut self, a: Appearance) -> AppearanceId {
        if let Some(i) = self.appearances.iter().rposition(|x| *x == a) {
            return i as AppearanceId;
        }
        self.appearances.push(a);
        (self.appearances.len() - 1) as AppearanceId
    }

    /// Every mesh in world coordinates: the meshes and the placed prototypes.
    pub fn world_meshes(&self) -> impl Iterator<Item = std::borrow::Cow<'_, Mesh>> {
        let direct = self.meshes.iter().map(std::borrow::Cow::Borrowed);
        let placed = self.instances.iter().filter_map(|inst| {
            let proto = self.prototypes.get(inst.prototype)?;
            Some(std::borrow::Cow::Owned(proto.transformed(inst)))
        });
        direct.chain(placed)
    }

    /// Triangles of all meshes (prototypes counted once per instance).
    pub fn triangle_count(&self) -> usize {
        let direct: usize = self.meshes.iter().map(|m| m.triangles.len()).sum();
        let placed: usize = self
            .instances
            .iter()
            .filter_map(|i| self.prototypes.get(i.prototype))
            .map(|m| m.triangles.len())
            .sum();
        direct + placed
    }

    /// The bounds of all geometry (meshes, instances, lines with their widths, spheres,
    /// discs).
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::default();
        for m in self.world_meshes() {
            b.extend_points(&m.positions);
        }
        for l in &self.lines {
            b.extend_sphere(l.start, l.width_start / 2.0);
            b.extend_sphere(l.end, l.width_end / 2.0);
        }
        for s in &self.spheres {
            b.extend_sphere(s.center, s.radius);
        }
        for d in &self.discs {
            b.extend_sphere(d.center, d.radius);
        }
        for h in &self.hairs {
            if let Some(t) = self.hair_templates.get(h.template as usize) {
                for (p, r) in h.vertices(t) {
                    b.extend_sphere(p.into(), r);
                }
            }
        }
        b
    }
}
