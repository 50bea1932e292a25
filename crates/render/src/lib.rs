//! The built-in renderer (thesis Ch. 3, §5.4): a parallel, progressive, unidirectional Monte
//! Carlo path tracer with a spherical sun and a hemispherical sky.
//!
//! [`prepare`] turns a [`Scene`] into what is traced (triangles, spheres, hairs as curve
//! segments shaded by [`hair_bsdf`], materials, textures, lights, camera, the
//! accelerator); [`render`] runs passes of samples into a
//! [`Film`] until the sample count, a time limit or a cancel flag stops it. [`mitsuba`]
//! writes the same prepared scene as a Mitsuba 3 scene, so that both renderers can be
//! compared on the same triangles and lights.
//!
//! Radiometric units: the default sun gives an irradiance of 2.4 on a surface facing it and
//! the default sky a radiance of about 0.24, so a white Lambert surface lit by both reads
//! about 1 (white) in the image.

pub mod accel;
pub mod bake;
pub mod bsdf;
pub mod camera;
pub mod film;
pub mod hair_bsdf;
pub mod hair_chiang;
pub mod integrator;
pub mod light;
#[cfg(feature = "cli")]
pub mod light_args;
pub mod math;
pub mod mitsuba;
pub mod prepare;
pub mod progressive;
pub mod sampler;
pub mod settings;
pub mod shade;
pub mod texture;
#[cfg(feature = "cli")]
pub mod transport_args;
pub mod venation;

pub use film::Film;
pub use integrator::{Background, Mode};
pub use progressive::Progress;
pub use settings::{ParseError, SettingsError};

use camera::RayCamera;
use integrator::Integrator;
use light::{Lights, Preetham, Sky, SphereLight, Sun};
use math::Vec3;
use prepare::{Ground, RenderScene};
use sprig_scene::{LightKind, Scene};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// Irradiance of the default sun, and of a view-file light of diffuse colour 1.
pub const SUN_IRRADIANCE: f32 = 2.4;
/// The sun's angular diameter in degrees.
pub const SUN_SIZE: f32 = 0.53;
/// The default sky's radiance.
pub const SKY: [f32; 3] = [0.20, 0.24, 0.32];

#[derive(Debug, Clone, PartialEq)]
pub enum SunSetting {
    /// The view file's lights; without any, a sun above and behind the camera's right.
    FromView,
    Off,
    /// Towards the sun.
    Direction(Vec3),
}

#[derive(Debug, Clone, PartialEq)]
pub enum SkySetting {
    Off,
    Constant(Vec3),
    /// From every direction, below the horizon too.
    Uniform(Vec3),
    Gradient {
        zenith: Vec3,
        horizon: Vec3,
    },
    /// An equirectangular photograph, times a scale.
    Photo(PathBuf, f32),
    /// Preetham's daylight with this turbidity, the zenith at this luminance.
    Preetham {
        turbidity: f32,
        zenith: f32,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct LightSettings {
    pub sun: SunSetting,
    /// Angular diameter in degrees.
    pub sun_size: f32,
    /// The sun's radiance; by default the radiance that gives [`SUN_IRRADIANCE`].
    pub sun_radiance: Option<Vec3>,
    pub sky: SkySetting,
    /// A ground plane of this albedo under the plant.
    pub ground: Option<Vec3>,
}

impl Default for LightSettings {
    fn default() -> Self {
        LightSettings {
            sun: SunSetting::FromView,
            sun_size: SUN_SIZE,
            sun_radiance: None,
            sky: SkySetting::Constant(Vec3::from(SKY)),
            ground: None,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub seed: u32,
    pub max_depth: u32,
    pub mode: Mode,
    /// What camera rays that miss show; `None`: the scene's background colour.
    pub background: Option<Background>,
    pub lights: LightSettings,
    pub time_limit: Option<Duration>,
    /// The ray-tracing backend.
    pub accel: accel::Backend,
    /// Limits the luminance of light arriving after a bounce (`--clamp-indirect`).
    pub clamp_indirect: Option<f32>,
    /// Procedural textures (outlines, veins) average over each hit's footprint (ray
    /// cones); false samples them at the point, as the thesis did.
    pub filter_textures: bool,
    /// Only these rows of the image, `[first, end)`: one tile of a render shared among
    /// machines ([`tile_rows`]); the others keep no samples.
    pub rows: Option<(u32, u32)>,
}

/// The rows of tile `k` of `n` (0-based) of an image `height` rows high: bands as even
/// as whole rows allow.
pub fn tile_rows(k: u32, n: u32, height: u32) -> (u32, u32) {
    let n = n.max(1) as u64;
    let at = |i: u64| (i * height as u64 / n) as u32;
    (at(k as u64), at(k as u64 + 1))
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 800,
            height: 800,
            spp: 64,
            seed: 0,
            max_depth: 8,
            mode: Mode::Path,
            background: None,
            lights: LightSettings::default(),
            time_limit: None,
            accel: accel::Backend::best(),
            clamp_indirect: None,
            filter_textures: true,
            rows: None,
        }
    }
}

/// A scene ready to render.
pub struct Prepared {
    pub scene: RenderScene,
    pub lights: Lights,
    pub camera: RayCamera,
    pub background: Background,
    /// Problems that do not stop the render, as plain messages (no `warning:` prefix).
    pub warnings: Vec<String>,
}

fn sun_radiance(s: &LightSettings, irradiance: Vec3) -> Vec3 {
    let probe = Sun::with_irradiance(Vec3::Y, s.sun_size, irradiance);
    s.sun_radiance.unwrap_or(probe.radiance)
}

/// The default sun: 50° high, from behind the camera's right shoulder.
fn default_sun(camera: &RayCamera) -> Vec3 {
    let f = camera.forward();
    let right = f.cross(Vec3::Y).normalize_or(Vec3::X);
    let flat =
        (right * 0.6 - Vec3::new(f.x, 0.0, f.z).normalize_or(Vec3::Z) * 0.8).normalize_or(Vec3::X);
    let e = 50f32.to_radians();
    (flat * e.cos() + Vec3::Y * e.sin()).normalize()
}

/// Builds everything a render needs: the render scene and its accelerator, the camera,
/// the lights from the view file and the settings (which must pass
/// [`RenderSettings::validate`]).
pub fn prepare(scene: &Scene, s: &RenderSettings) -> Result<Prepared, String> {
    let camera = RayCamera::new(
        &scene.camera,
        &scene.view_volume,
        &scene.bounds(),
        s.width,
        s.height,
    );
    prepare_with_camera(scene, s, camera)
}

/// [`prepare`] through another camera than the view file's (a viewer's moved camera,
/// [`RayCamera::zoomed`]), for an image of `s.width`×`s.height`, which the camera must
/// have been made for. Lines a number of pixels wide and the default sun follow it.
pub fn prepare_with_camera(
    scene: &Scene,
    s: &RenderSettings,
    camera: RayCamera,
) -> Result<Prepared, String> {
    s.validate().map_err(|e| e.to_string())?;
    let ground = s.lights.ground.map(|albedo| Ground { albedo });
    let mut rs = prepare::prepare(scene, &camera, ground, s.accel)?;
    let centre = (rs.bounds.0 + rs.bounds.1) / 2.0;
    let diag = (rs.bounds.1 - rs.bounds.0).length();
    let centre = if centre.is_finite() {
        centre
    } else {
        Vec3::ZERO
    };
    let mut suns = Vec::new();
    let mut spheres = Vec::new();
    match &s.lights.sun {
        SunSetting::Off => {}
        SunSetting::Direction(d) => {
            let irr = Vec3::splat(SUN_IRRADIANCE);
            let mut sun = Sun::with_irradiance(*d, s.lights.sun_size, irr);
            sun.radiance = sun_radiance(&s.lights, irr);
            suns.push(sun);
        }
        SunSetting::FromView if scene.lights.is_empty() => {
            let irr = Vec3::splat(SUN_IRRADIANCE);
            let mut sun = Sun::with_irradiance(default_sun(&camera), s.lights.sun_size, irr);
            sun.radiance = sun_radiance(&s.lights, irr);
            suns.push(sun);
        }
        SunSetting::FromView => {
            for l in &scene.lights {
                let irr = Vec3::from(l.diffuse) * SUN_IRRADIANCE;
                match l.kind {
                    LightKind::Directional { towards } => {
                        let mut sun =
                            Sun::with_irradiance(Vec3::from(towards), s.lights.sun_size, irr);
                        sun.radiance = sun_radiance(&s.lights, irr);
                        suns.push(sun);
                    }
                    LightKind::Point { position } | LightKind::Spot { position, .. } => {
                        // A small sphere giving the same irradiance at the plant's centre.
                        let c = Vec3::from(position);
                        let r = (diag * 0.01).max(1e-4);
                        let d2 = (c - centre).length_squared().max(4.0 * r * r);
                        spheres.push(SphereLight {
                            center: c,
                            radius: r,
                            radiance: irr * d2 / (std::f32::consts::PI * r * r),
                        });
                    }
                }
            }
        }
    }
    let sun_dir = suns.first().map_or(Vec3::Y, |s| s.direction);
    let sky = match &s.lights.sky {
        SkySetting::Off => Sky::None,
        SkySetting::Constant(c) => Sky::Constant(*c),
        SkySetting::Uniform(c) => Sky::Uniform(*c),
        SkySetting::Gradient { zenith, horizon } => Sky::Gradient {
            zenith: *zenith,
            horizon: *horizon,
        },
        SkySetting::Photo(path, scale) => Sky::Photo {
            image: texture::Texture::open(path)?,
            scale: *scale,
        },
        SkySetting::Preetham { turbidity, zenith } => {
            Sky::Preetham(Preetham::new(sun_dir, *turbidity, *zenith))
        }
    };
    prepare::add_sphere_lights(&mut rs, &spheres)?;
    let lights = Lights::new(suns, spheres, sky, centre);
    let background = s
        .background
        .unwrap_or(Background::Color(Vec3::from(scene.background)));
    let mut warnings = std::mem::take(&mut rs.warnings);
    if lights.is_empty() && s.mode != Mode::Ambient(Vec3::ZERO) {
        warnings.push("the scene has no lights (no sun, no sky); it renders black".into());
    }
    Ok(Prepared {
        scene: rs,
        lights,
        camera,
        background,
        warnings,
    })
}

/// Renders a prepared scene: progressive passes until `s.spp` samples per pixel, the time
/// limit, or `cancel`. The film keeps whatever was computed.
pub fn render(
    p: &Prepared,
    s: &RenderSettings,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Film {
    render_observed(p, s, cancel, &mut |pr, _| progress(pr))
}

/// [`render`], `progress` also shown the film after every pass (a viewer shows each pass
/// as it finishes); the film returned is the one [`render`] returns.
pub fn render_observed(
    p: &Prepared,
    s: &RenderSettings,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(&Progress, &Film),
) -> Film {
    let integrator = Integrator {
        scene: &p.scene,
        lights: &p.lights,
        max_depth: s.max_depth,
        mode: s.mode,
        background: p.background,
        clamp: s.clamp_indirect.unwrap_or(f32::INFINITY),
        cone: if s.filter_textures {
            p.camera.pixel_cone()
        } else {
            (0.0, 0.0)
        },
    };
    let mut film = Film::new(s.width, s.height);
    let schedule = progressive::Schedule {
        spp: s.spp,
        seed: s.seed,
        time_limit: s.time_limit,
        rows: s.rows,
    };
    progressive::render_observed(
        &integrator,
        &p.camera,
        &mut film,
        &schedule,
        cancel,
        progress,
    );
    film
}

#[cfg(test)]
mod test_sampling;
#[cfg(test)]
mod tests;
