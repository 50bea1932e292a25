//! Render settings as text, and their checks: colours (`R,G,B`), the sun's direction
//! (`X,Y,Z`), skies, sky photographs (`FILE[:SCALE]`), backgrounds, image sizes, exposure
//! and time limits parse with [`str::parse`] into typed values, with [`ParseError`]s;
//! [`RenderSettings::validate`] checks a whole set of settings, with [`SettingsError`]s.
//!
//! The messages name the value and what is wrong with it; front ends add where it came
//! from (a command-line option, a file).

use crate::math::Vec3;
use crate::{Background, LightSettings, Mode, RenderSettings, SkySetting, SunSetting};
use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;

/// The largest image side, in pixels.
pub const MAX_SIZE: u32 = 16384;
/// The most samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;
/// What a render holds per pixel: the film's radiance sums and sample count (28 bytes),
/// the 8-bit PNG (3) and an EXR's linear channels (16), rounded up.
pub const BYTES_PER_PIXEL: u64 = 48;
/// The most a render's images may take ([`BYTES_PER_PIXEL`] per pixel): 8 GiB, as the
/// preview's samples (`sprig_preview::MAX_SAMPLE_BYTES`).
pub const MAX_IMAGE_BYTES: u64 = 8 << 30;
/// Preetham's turbidity when `preetham` names none.
pub const TURBIDITY: f32 = 3.0;
/// The zenith luminance of a Preetham sky given as text.
pub const PREETHAM_ZENITH: f32 = 0.3;

/// Text that is not the value it should be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    #[error("`{0}` is not three numbers R,G,B")]
    NotRgb(String),
    #[error("`{0}`: a colour has no negative components")]
    NegativeColor(String),
    #[error("`{0}` is not a direction X,Y,Z")]
    NotDirection(String),
    #[error("`{0}`: the direction is zero")]
    ZeroDirection(String),
    #[error("`{0}`: turbidity is a number")]
    Turbidity(String),
    #[error("`{0}`: write preetham or preetham:T")]
    Preetham(String),
    #[error("`{0}`: the sky photograph's file is missing (write FILE or FILE:SCALE)")]
    NoPhoto(String),
    #[error("`{0}`: the sky photograph's scale is a number of at least 0")]
    PhotoScale(String),
    #[error("`{0}` is not an image size (use WxH, e.g. 800x600)")]
    NotImageSize(String),
    #[error("`{0}`: width and height must be 1 to {MAX_SIZE} pixels")]
    ImageSizeRange(String),
    #[error("`{0}`: the exposure is a number of at least 0")]
    Exposure(String),
    #[error("`{0}` is not a number of seconds of at least 0")]
    Seconds(String),
}

/// A colour or radiance, `R,G,B` or one number for all three; finite, not negative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearRgb(pub Vec3);

impl From<LinearRgb> for Vec3 {
    fn from(c: LinearRgb) -> Vec3 {
        c.0
    }
}

/// `A,B,C` or one number for all three, each finite.
fn triple(s: &str) -> Option<Vec3> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    match v.as_slice() {
        [r, g, b] => Some(Vec3::new(*r, *g, *b)),
        [x] => Some(Vec3::splat(*x)),
        _ => None,
    }
}

impl FromStr for LinearRgb {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<LinearRgb, ParseError> {
        let c = triple(s).ok_or_else(|| ParseError::NotRgb(s.into()))?;
        if c.min_element() < 0.0 {
            return Err(ParseError::NegativeColor(s.into()));
        }
        Ok(LinearRgb(c))
    }
}

/// `X,Y,Z`: towards the sun.
impl FromStr for SunSetting {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<SunSetting, ParseError> {
        let d = triple(s).ok_or_else(|| ParseError::NotDirection(s.into()))?;
        if d == Vec3::ZERO {
            return Err(ParseError::ZeroDirection(s.into()));
        }
        Ok(SunSetting::Direction(d))
    }
}

/// `R,G,B` (constant), `R,G,B:R,G,B` (zenith to horizon), `preetham` or `preetham:T`
/// (Preetham daylight of turbidity T, default [`TURBIDITY`]), `uniform:R,G,B` (also below
/// the horizon).
impl FromStr for SkySetting {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<SkySetting, ParseError> {
        if let Some(t) = s.strip_prefix("preetham") {
            let turbidity = match t.strip_prefix(':') {
                Some(t) => t
                    .trim()
                    .parse::<f32>()
                    .ok()
                    .filter(|t| t.is_finite())
                    .ok_or_else(|| ParseError::Turbidity(s.into()))?,
                None if t.is_empty() => TURBIDITY,
                None => return Err(ParseError::Preetham(s.into())),
            };
            return Ok(SkySetting::Preetham {
                turbidity,
                zenith: PREETHAM_ZENITH,
            });
        }
        if let Some(c) = s.strip_prefix("uniform:") {
            return Ok(SkySetting::Uniform(c.parse::<LinearRgb>()?.0));
        }
        match s.split_once(':') {
            Some((z, h)) => Ok(SkySetting::Gradient {
                zenith: z.parse::<LinearRgb>()?.0,
                horizon: h.parse::<LinearRgb>()?.0,
            }),
            None => Ok(SkySetting::Constant(s.parse::<LinearRgb>()?.0)),
        }
    }
}

/// A sky from a photograph: an equirectangular panorama and a scale, `FILE[:SCALE]` (a
/// last `:` part that is not a number belongs to the file name).
#[derive(Debug, Clone, PartialEq)]
pub struct SkyPhoto {
    pub path: PathBuf,
    pub scale: f32,
}

impl FromStr for SkyPhoto {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<SkyPhoto, ParseError> {
        let (file, scale) = match s.rsplit_once(':') {
            Some((f, k)) => match k.trim().parse::<f32>() {
                Ok(k) if k.is_finite() && k >= 0.0 => (f, k),
                Ok(_) => return Err(ParseError::PhotoScale(s.into())),
                Err(_) => (s, 1.0),
            },
            None => (s, 1.0),
        };
        if file.is_empty() {
            return Err(ParseError::NoPhoto(s.into()));
        }
        Ok(SkyPhoto {
            path: PathBuf::from(file),
            scale,
        })
    }
}

impl From<SkyPhoto> for SkySetting {
    fn from(p: SkyPhoto) -> SkySetting {
        SkySetting::Photo(p.path, p.scale)
    }
}

/// `sky`, or a colour `R,G,B`.
impl FromStr for Background {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<Background, ParseError> {
        if s == "sky" {
            Ok(Background::Sky)
        } else {
            Ok(Background::Color(s.parse::<LinearRgb>()?.0))
        }
    }
}

/// An image size `WxH`, e.g. `800x600`, each side 1 to [`MAX_SIZE`] pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageSize {
    pub width: u32,
    pub height: u32,
}

impl FromStr for ImageSize {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<ImageSize, ParseError> {
        let bad = || ParseError::NotImageSize(s.into());
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
        let (width, height): (u32, u32) = (
            w.trim().parse().map_err(|_| bad())?,
            h.trim().parse().map_err(|_| bad())?,
        );
        if !(1..=MAX_SIZE).contains(&width) || !(1..=MAX_SIZE).contains(&height) {
            return Err(ParseError::ImageSizeRange(s.into()));
        }
        Ok(ImageSize { width, height })
    }
}

/// What the radiance is multiplied by before it is tone-mapped: a finite number, at least 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exposure(pub f32);

impl FromStr for Exposure {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<Exposure, ParseError> {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 0.0)
            .map(Exposure)
            .ok_or_else(|| ParseError::Exposure(s.into()))
    }
}

/// A duration in seconds, e.g. `0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seconds(pub Duration);

impl FromStr for Seconds {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<Seconds, ParseError> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| *x >= 0.0)
            .and_then(|x| Duration::try_from_secs_f64(x).ok())
            .map(Seconds)
            .ok_or_else(|| ParseError::Seconds(s.into()))
    }
}

/// A setting out of its range (see [`RenderSettings::validate`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    #[error("the image is {width}x{height}; width and height must be 1 to {MAX_SIZE} pixels")]
    Size { width: u32, height: u32 },
    #[error(
        "a {width}x{height} render needs {:.1} GiB for its images, more than the {} GiB allowed; lower the size",
        *bytes as f64 / (1u64 << 30) as f64,
        MAX_IMAGE_BYTES >> 30
    )]
    Memory { width: u32, height: u32, bytes: u64 },
    #[error("the samples per pixel are 1 to {MAX_SPP}, not {0}")]
    Spp(u32),
    #[error("the indirect clamp is a positive luminance, not {0}")]
    ClampIndirect(f32),
    #[error("the ambient light is a colour of finite components of at least 0, not {0}")]
    Ambient(Vec3),
    #[error("the sun's angular diameter is more than 0 and less than 180 degrees, not {0}")]
    SunSize(f32),
    #[error("the direction towards the sun is finite and not zero, not {0}")]
    SunDirection(Vec3),
    #[error("the sun's radiance has finite components of at least 0, not {0}")]
    SunRadiance(Vec3),
    #[error("the sky's colours have finite components of at least 0")]
    SkyColor,
    #[error("the sky's turbidity is finite, not {0}")]
    Turbidity(f32),
    #[error("the sky photograph's scale is finite and at least 0, not {0}")]
    PhotoScale(f32),
    #[error("the ground's albedo has finite components of at least 0, not {0}")]
    Ground(Vec3),
    #[error("the background colour has finite components of at least 0, not {0}")]
    Background(Vec3),
}

fn color_ok(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0
}

impl LightSettings {
    /// Checks the sun and sky settings.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if !(self.sun_size > 0.0 && self.sun_size < 180.0) {
            return Err(SettingsError::SunSize(self.sun_size));
        }
        if let SunSetting::Direction(d) = self.sun
            && !(d.is_finite() && d != Vec3::ZERO)
        {
            return Err(SettingsError::SunDirection(d));
        }
        if let Some(r) = self.sun_radiance
            && !color_ok(r)
        {
            return Err(SettingsError::SunRadiance(r));
        }
        match &self.sky {
            SkySetting::Off => {}
            SkySetting::Constant(c) | SkySetting::Uniform(c) if !color_ok(*c) => {
                return Err(SettingsError::SkyColor);
            }
            SkySetting::Gradient { zenith, horizon }
                if !color_ok(*zenith) || !color_ok(*horizon) =>
            {
                return Err(SettingsError::SkyColor);
            }
            SkySetting::Photo(_, k) if !(k.is_finite() && *k >= 0.0) => {
                return Err(SettingsError::PhotoScale(*k));
            }
            SkySetting::Preetham { turbidity, zenith } => {
                if !turbidity.is_finite() {
                    return Err(SettingsError::Turbidity(*turbidity));
                }
                if !(zenith.is_finite() && *zenith >= 0.0) {
                    return Err(SettingsError::SkyColor);
                }
            }
            _ => {}
        }
        if let Some(g) = self.ground
            && !color_ok(g)
        {
            return Err(SettingsError::Ground(g));
        }
        Ok(())
    }
}

/// An image of `width × height` pixels: 1 to [`MAX_SIZE`] a side and at most
/// [`MAX_IMAGE_BYTES`] at [`BYTES_PER_PIXEL`] (a render's size, or the display window of
/// the parts `sprig merge` joins).
pub fn check_image_size(width: u64, height: u64) -> Result<(), SettingsError> {
    let side = |x: u64| (1..=MAX_SIZE as u64).contains(&x);
    // Sides beyond u32 (from a file) are shown as u32::MAX: refused either way.
    let (w, h) = (
        width.min(u32::MAX as u64) as u32,
        height.min(u32::MAX as u64) as u32,
    );
    if !side(width) || !side(height) {
        return Err(SettingsError::Size {
            width: w,
            height: h,
        });
    }
    let bytes = width * height * BYTES_PER_PIXEL;
    if bytes > MAX_IMAGE_BYTES {
        return Err(SettingsError::Memory {
            width: w,
            height: h,
            bytes,
        });
    }
    Ok(())
}

impl RenderSettings {
    /// Checks that the settings describe a render: an image of 1 to [`MAX_SIZE`] pixels a
    /// side, 1 to [`MAX_SPP`] samples per pixel, a positive indirect clamp, and finite,
    /// non-negative colours and a sun of a direction and a size.
    pub fn validate(&self) -> Result<(), SettingsError> {
        check_image_size(self.width as u64, self.height as u64)?;
        if !(1..=MAX_SPP).contains(&self.spp) {
            return Err(SettingsError::Spp(self.spp));
        }
        if let Some(c) = self.clamp_indirect
            && !(c > 0.0 && c.is_finite())
        {
            return Err(SettingsError::ClampIndirect(c));
        }
        if let Mode::Ambient(a) = self.mode
            && !color_ok(a)
        {
            return Err(SettingsError::Ambient(a));
        }
        if let Some(Background::Color(c)) = self.background
            && !color_ok(c)
        {
            return Err(SettingsError::Background(c));
        }
        self.lights.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err<T: FromStr<Err = ParseError> + std::fmt::Debug>(s: &str) -> String {
        s.parse::<T>().unwrap_err().to_string()
    }

    #[test]
    fn colours() {
        assert_eq!(
            "0.1, 0.2,0.3".parse(),
            Ok(LinearRgb(Vec3::new(0.1, 0.2, 0.3)))
        );
        assert_eq!("2".parse(), Ok(LinearRgb(Vec3::splat(2.0))));
        assert_eq!(err::<LinearRgb>("1,2"), "`1,2` is not three numbers R,G,B");
        assert_eq!(err::<LinearRgb>("red"), "`red` is not three numbers R,G,B");
        assert_eq!(
            err::<LinearRgb>("1,nan,1"),
            "`1,nan,1` is not three numbers R,G,B"
        );
        assert_eq!(
            err::<LinearRgb>("1,2,3,4"),
            "`1,2,3,4` is not three numbers R,G,B"
        );
        assert_eq!(
            err::<LinearRgb>("1,-1,1"),
            "`1,-1,1`: a colour has no negative components"
        );
    }

    #[test]
    fn sun_directions() {
        assert_eq!(
            "0.25,0.5,-1".parse(),
            Ok(SunSetting::Direction(Vec3::new(0.25, 0.5, -1.0)))
        );
        assert_eq!(err::<SunSetting>("up"), "`up` is not a direction X,Y,Z");
        assert_eq!(
            err::<SunSetting>("1,inf,0"),
            "`1,inf,0` is not a direction X,Y,Z"
        );
        assert_eq!(err::<SunSetting>("0,0,0"), "`0,0,0`: the direction is zero");
    }

    #[test]
    fn skies() {
        let c = Vec3::new(0.2, 0.24, 0.32);
        assert_eq!("0.2,0.24,0.32".parse(), Ok(SkySetting::Constant(c)));
        assert_eq!("uniform:0.2,0.24,0.32".parse(), Ok(SkySetting::Uniform(c)));
        assert_eq!(
            "0.2,0.24,0.32:1".parse(),
            Ok(SkySetting::Gradient {
                zenith: c,
                horizon: Vec3::ONE
            })
        );
        assert_eq!(
            "preetham".parse(),
            Ok(SkySetting::Preetham {
                turbidity: 3.0,
                zenith: 0.3
            })
        );
        assert_eq!(
            "preetham:5".parse(),
            Ok(SkySetting::Preetham {
                turbidity: 5.0,
                zenith: 0.3
            })
        );
        assert_eq!(err::<SkySetting>("1,2"), "`1,2` is not three numbers R,G,B");
        assert_eq!(
            err::<SkySetting>("preetham:x"),
            "`preetham:x`: turbidity is a number"
        );
        assert_eq!(
            err::<SkySetting>("preetham:inf"),
            "`preetham:inf`: turbidity is a number"
        );
        assert_eq!(
            err::<SkySetting>("preetham5"),
            "`preetham5`: write preetham or preetham:T"
        );
        assert_eq!(
            err::<SkySetting>("uniform:"),
            "`` is not three numbers R,G,B"
        );
        assert_eq!(
            err::<SkySetting>("1:blue"),
            "`blue` is not three numbers R,G,B"
        );
        assert_eq!(err::<SkySetting>(""), "`` is not three numbers R,G,B");
    }

    #[test]
    fn sky_photos() {
        let p = |path: &str, scale| SkyPhoto {
            path: path.into(),
            scale,
        };
        assert_eq!("sky.png".parse(), Ok(p("sky.png", 1.0)));
        assert_eq!("sky.png:0.5".parse(), Ok(p("sky.png", 0.5)));
        assert_eq!("a:b/sky.png".parse(), Ok(p("a:b/sky.png", 1.0)));
        assert_eq!(
            SkySetting::from(p("sky.png", 2.0)),
            SkySetting::Photo("sky.png".into(), 2.0)
        );
        assert_eq!(
            err::<SkyPhoto>(":2"),
            "`:2`: the sky photograph's file is missing (write FILE or FILE:SCALE)"
        );
        assert_eq!(
            err::<SkyPhoto>(""),
            "``: the sky photograph's file is missing (write FILE or FILE:SCALE)"
        );
        assert_eq!(
            err::<SkyPhoto>("sky.png:-1"),
            "`sky.png:-1`: the sky photograph's scale is a number of at least 0"
        );
        assert_eq!(
            err::<SkyPhoto>("sky.png:inf"),
            "`sky.png:inf`: the sky photograph's scale is a number of at least 0"
        );
    }

    #[test]
    fn backgrounds() {
        assert_eq!("sky".parse(), Ok(Background::Sky));
        assert_eq!("1,1,1".parse(), Ok(Background::Color(Vec3::ONE)));
        assert_eq!(
            err::<Background>("skies"),
            "`skies` is not three numbers R,G,B"
        );
    }

    #[test]
    fn image_sizes_exposures_and_seconds() {
        assert_eq!(
            "800x600".parse(),
            Ok(ImageSize {
                width: 800,
                height: 600
            })
        );
        assert_eq!(
            " 32 X 16".parse(),
            Ok(ImageSize {
                width: 32,
                height: 16
            })
        );
        assert_eq!(
            err::<ImageSize>("800"),
            "`800` is not an image size (use WxH, e.g. 800x600)"
        );
        assert_eq!(
            err::<ImageSize>("-1x5"),
            "`-1x5` is not an image size (use WxH, e.g. 800x600)"
        );
        assert_eq!(
            err::<ImageSize>("0x5"),
            "`0x5`: width and height must be 1 to 16384 pixels"
        );
        assert_eq!(
            err::<ImageSize>("5x16385"),
            "`5x16385`: width and height must be 1 to 16384 pixels"
        );
        assert_eq!("0.5".parse(), Ok(Exposure(0.5)));
        assert_eq!(
            err::<Exposure>("nan"),
            "`nan`: the exposure is a number of at least 0"
        );
        assert_eq!(
            err::<Exposure>("-1"),
            "`-1`: the exposure is a number of at least 0"
        );
        assert_eq!("0.5".parse(), Ok(Seconds(Duration::from_millis(500))));
        assert_eq!(
            err::<Seconds>("inf"),
            "`inf` is not a number of seconds of at least 0"
        );
        assert_eq!(
            err::<Seconds>("-2"),
            "`-2` is not a number of seconds of at least 0"
        );
        assert_eq!(
            err::<Seconds>("soon"),
            "`soon` is not a number of seconds of at least 0"
        );
    }

    #[test]
    fn render_settings_validate_themselves() {
        let ok = RenderSettings::default();
        assert_eq!(ok.validate(), Ok(()));
        let check = |f: &dyn Fn(&mut RenderSettings)| {
            let mut s = RenderSettings::default();
            f(&mut s);
            s.validate().unwrap_err().to_string()
        };
        assert_eq!(
            check(&|s| s.width = 0),
            "the image is 0x800; width and height must be 1 to 16384 pixels"
        );
        assert_eq!(
            check(&|s| s.height = 20000),
            "the image is 800x20000; width and height must be 1 to 16384 pixels"
        );
        assert_eq!(
            check(&|s| s.spp = 0),
            "the samples per pixel are 1 to 1048576, not 0"
        );
        // Within the sides' limit, the images' memory: 16384² would take 12 GiB.
        let big = |s: &mut RenderSettings| {
            s.width = MAX_SIZE;
            s.height = MAX_SIZE;
        };
        assert_eq!(
            check(&big),
            "a 16384x16384 render needs 12.0 GiB for its images, more than the 8 GiB allowed; lower the size"
        );
        let mut fits = RenderSettings::default();
        (fits.width, fits.height) = (13000, 13000);
        assert_eq!(fits.validate(), Ok(()));
        assert_eq!(
            check(&|s| s.clamp_indirect = Some(-1.0)),
            "the indirect clamp is a positive luminance, not -1"
        );
        assert_eq!(
            check(&|s| s.clamp_indirect = Some(f32::NAN)),
            "the indirect clamp is a positive luminance, not NaN"
        );
        assert!(check(&|s| s.mode = Mode::Ambient(Vec3::NAN)).starts_with("the ambient light"));
        assert!(
            check(&|s| s.background = Some(Background::Color(-Vec3::ONE)))
                .starts_with("the background colour")
        );
        assert_eq!(
            check(&|s| s.lights.sun_size = 0.0),
            "the sun's angular diameter is more than 0 and less than 180 degrees, not 0"
        );
        assert!(
            check(&|s| s.lights.sun = SunSetting::Direction(Vec3::ZERO))
                .starts_with("the direction towards the sun")
        );
        assert!(
            check(&|s| s.lights.sun_radiance = Some(Vec3::INFINITY))
                .starts_with("the sun's radiance")
        );
        assert_eq!(
            check(&|s| s.lights.sky = SkySetting::Uniform(Vec3::new(0.0, -1.0, 0.0))),
            "the sky's colours have finite components of at least 0"
        );
        assert_eq!(
            check(&|s| s.lights.sky = SkySetting::Preetham {
                turbidity: f32::NAN,
                zenith: 0.3
            }),
            "the sky's turbidity is finite, not NaN"
        );
        assert_eq!(
            check(&|s| s.lights.sky = SkySetting::Photo("x.png".into(), -1.0)),
            "the sky photograph's scale is finite and at least 0, not -1"
        );
        assert!(check(&|s| s.lights.ground = Some(Vec3::NAN)).starts_with("the ground's albedo"));
    }
}
