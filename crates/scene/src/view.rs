//! Camera and lights, as the view file gives them (cpfg manual §8.1.2–8.1.3).

use crate::{Color, Vec3};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    #[default]
    Parallel,
    Perspective,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub projection: Projection,
    /// Vertical field of view in degrees (perspective).
    pub fov: f32,
    /// Height of the view in world units (parallel).
    pub height: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: [0.0, 0.0, 1.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            projection: Projection::Parallel,
            fov: 45.0,
            height: 2.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Light travelling along -`towards`: `towards` points from the scene to the light.
    Directional {
        towards: Vec3,
    },
    Point {
        position: Vec3,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        exponent: f32,
        cutoff: f32,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub ambient: Color,
    pub diffuse: Color,
    pub specular: Color,
    /// Constant, linear and quadratic attenuation.
    pub attenuation: [f32; 3],
}
