//! The lights of a render as command-line options (`--sun`, `--sky`, `--ground`, …), one
//! definition for every command that path-traces: `sprig render`, `sprig export`,
//! `sprig animate --engine render` and the viewer's refinement. Behind the `cli` feature
//! (clap), so that the renderer itself needs no command-line parser.

use crate::settings::{LinearRgb, SkyPhoto};
use crate::{LightSettings, SUN_SIZE, SkySetting, SunSetting};

#[derive(clap::Args, Debug, Clone)]
pub struct LightArgs {
    /// Direction towards the sun (instead of the view file's lights).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub sun: Option<SunSetting>,
    /// The sun's angular diameter in degrees.
    #[arg(long, value_name = "DEG", default_value_t = SUN_SIZE, allow_hyphen_values = true)]
    pub sun_size: f32,
    /// The sun's radiance (default: what gives an irradiance of 2.4 on a surface facing it).
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub sun_radiance: Option<LinearRgb>,
    /// No sun.
    #[arg(long)]
    pub no_sun: bool,
    /// The sky: `R,G,B` (constant), `R,G,B:R,G,B` (zenith to horizon), `preetham` or
    /// `preetham:T` (Preetham daylight of turbidity T, default 3), `uniform:R,G,B` (also
    /// below the horizon).
    #[arg(long, allow_hyphen_values = true)]
    pub sky: Option<SkySetting>,
    /// The sky from a photograph: an equirectangular panorama (PNG/JPEG), `FILE[:SCALE]`.
    #[arg(long, value_name = "FILE[:SCALE]", allow_hyphen_values = true)]
    pub sky_photo: Option<SkyPhoto>,
    /// No sky.
    #[arg(long)]
    pub no_sky: bool,
    /// A ground plane of this albedo under the plant.
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub ground: Option<LinearRgb>,
}

impl Default for LightArgs {
    /// No option given: the default lights.
    fn default() -> Self {
        LightArgs {
            sun: None,
            sun_size: SUN_SIZE,
            sun_radiance: None,
            no_sun: false,
            sky: None,
            sky_photo: None,
            no_sky: false,
            ground: None,
        }
    }
}

impl LightArgs {
    /// The lights the options ask for (unchecked: `RenderSettings::validate` checks them).
    pub fn lights(&self) -> LightSettings {
        let mut lights = LightSettings {
            sun_size: self.sun_size,
            sun_radiance: self.sun_radiance.map(Into::into),
            ground: self.ground.map(Into::into),
            ..LightSettings::default()
        };
        if let Some(sun) = &self.sun {
            lights.sun = sun.clone();
        }
        if self.no_sun {
            lights.sun = SunSetting::Off;
        }
        if let Some(s) = &self.sky {
            lights.sky = s.clone();
        }
        if let Some(p) = &self.sky_photo {
            lights.sky = p.clone().into();
        }
        if self.no_sky {
            lights.sky = SkySetting::Off;
        }
        lights
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        lights: LightArgs,
    }

    #[test]
    fn no_options_are_the_default_lights() {
        let cli = Cli::try_parse_from(["x"]).unwrap();
        assert_eq!(cli.lights.lights(), LightSettings::default());
        assert_eq!(LightArgs::default().lights(), LightSettings::default());
    }

    #[test]
    fn options_set_the_lights_and_off_wins() {
        let cli = Cli::try_parse_from(["x", "--sun", "1,2,0", "--ground", "0.2,0.2,0.2"]).unwrap();
        let l = cli.lights.lights();
        assert_ne!(l.sun, SunSetting::FromView);
        assert!(l.ground.is_some());
        let cli = Cli::try_parse_from(["x", "--sun", "1,2,0", "--no-sun", "--no-sky"]).unwrap();
        let l = cli.lights.lights();
        assert_eq!((l.sun, l.sky), (SunSetting::Off, SkySetting::Off));
        assert!(Cli::try_parse_from(["x", "--sky", "purple"]).is_err());
    }
}
