//! Hairs (thesis Ch. 7): instances of template hairs. A template is an axis from base to
//! tip in its own frame (the view file's `hair:` axis files, App. B Fig. B.1: growing
//! along its first segment); a hair places one at an attachment point with a rotation, a
//! length (scaling the template's vertices) and a radius (scaling the template's radius
//! scales). Renderers and exporters expand a hair with [`Hair::vertices`].

use crate::{AppearanceId, Vec3};
use glam::{Quat, Vec3 as GVec3};

/// A template hair.
#[derive(Debug, Clone, PartialEq)]
pub struct HairTemplate {
    /// Base first; the base is the attachment point (vertices are taken relative to it).
    pub vertices: Vec<Vec3>,
    /// Per vertex: multiplies the hair's radius.
    pub radius_scales: Vec<f32>,
}

impl HairTemplate {
    /// A straight hair of length 1 along +y, of constant radius: what hairs are drawn
    /// with when the view file names no templates.
    pub fn straight() -> Self {
        HairTemplate {
            vertices: vec![[0.0; 3], [0.0, 1.0, 0.0]],
            radius_scales: vec![1.0, 1.0],
        }
    }

    /// The direction of the first segment, which placement aligns with the hair
    /// direction (thesis §7.2.2); +y for a degenerate template.
    pub fn axis(&self) -> GVec3 {
        match self.vertices.as_slice() {
            [a, b, ..] => (GVec3::from(*b) - GVec3::from(*a)).normalize_or(GVec3::Y),
            _ => GVec3::Y,
        }
    }
}

/// Where on a surface a hair grows (App. B's `loc`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum HairSite {
    Front = 0,
    Back = 1,
    Edge = 2,
}

/// One hair: 44 bytes (issue 13: at most 64 per hair besides the templates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hair {
    /// The attachment point, world coordinates.
    pub base: Vec3,
    /// Takes template space to world space (about the base).
    pub rotation: [f32; 4],
    /// Scales the template's vertices.
    pub length: f32,
    /// Scales the template's radius scales.
    pub radius: f32,
    /// Index into `Scene::hair_templates`.
    pub template: u16,
    pub site: HairSite,
    /// How it is shaded (`@Hm`'s material, else the surface's colour).
    pub appearance: AppearanceId,
}

impl Hair {
    pub fn rotation(&self) -> Quat {
        Quat::from_array(self.rotation)
    }

    /// The hair's axis in world coordinates, base first, with the radius at each vertex.
    pub fn vertices<'t>(
        &self,
        template: &'t HairTemplate,
    ) -> impl Iterator<Item = (GVec3, f32)> + 't {
        let (q, base, length, radius) = (
            self.rotation(),
            GVec3::from(self.base),
            self.length,
            self.radius,
        );
        let origin = template.vertices.first().copied().unwrap_or_default();
        template
            .vertices
            .iter()
            .zip(&template.radius_scales)
            .map(move |(v, s)| {
                let local = (GVec3::from(*v) - GVec3::from(origin)) * length;
                (base + q * local, radius * s)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hair_is_small_and_expands_its_template() {
        assert!(
            std::mem::size_of::<Hair>() <= 64,
            "{}",
            std::mem::size_of::<Hair>()
        );
        let t = HairTemplate {
            vertices: vec![[0.0; 3], [0.0, 0.5, 0.0], [0.0, 1.0, 0.5]],
            radius_scales: vec![1.0, 0.5, 0.25],
        };
        // Template +y onto world +x, length 2, radius 0.1, based at (1, 2, 3).
        let q = Quat::from_rotation_arc(GVec3::Y, GVec3::X);
        let h = Hair {
            base: [1.0, 2.0, 3.0],
            rotation: q.to_array(),
            length: 2.0,
            radius: 0.1,
            template: 0,
            site: HairSite::Front,
            appearance: 0,
        };
        let v: Vec<(GVec3, f32)> = h.vertices(&t).collect();
        assert!((v[0].0 - GVec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
        assert!((v[1].0 - GVec3::new(2.0, 2.0, 3.0)).length() < 1e-6);
        assert!((v[2].0 - GVec3::new(3.0, 2.0, 4.0)).length() < 1e-5);
        assert_eq!(
            v.iter().map(|x| x.1).collect::<Vec<_>>(),
            [0.1, 0.05, 0.025]
        );
    }

    #[test]
    fn the_scene_bounds_hold_its_hairs() {
        let s = crate::Scene {
            hairs: vec![Hair {
                base: [0.0; 3],
                rotation: Quat::IDENTITY.to_array(),
                length: 3.0,
                radius: 0.1,
                template: 0,
                site: HairSite::Front,
                appearance: 0,
            }],
            hair_templates: vec![HairTemplate::straight()],
            ..crate::Scene::default()
        };
        let b = s.bounds();
        assert!(b.max[1] >= 3.0 && b.min[0] <= -0.1, "{b:?}");
    }
}
