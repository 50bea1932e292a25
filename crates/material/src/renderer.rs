//! Renderer names (thesis §4.4): a shader description lists the renderers it is for.

/// A backend that materials are created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Renderer {
    /// sprig's path tracer.
    Sprig,
    /// The preview renderer (cpfg's OpenGL window).
    OpenGl,
    Gltf,
    Usd,
    Mitsuba,
    Pbrt,
    /// The thesis's renderers, accepted so that its shader files parse.
    Dali,
    Rib,
    Rayshade,
}

impl Renderer {
    pub const ALL: [Renderer; 9] = [
        Renderer::Sprig,
        Renderer::OpenGl,
        Renderer::Gltf,
        Renderer::Usd,
        Renderer::Mitsuba,
        Renderer::Pbrt,
        Renderer::Dali,
        Renderer::Rib,
        Renderer::Rayshade,
    ];

    /// The name shader files use.
    pub fn name(self) -> &'static str {
        match self {
            Renderer::Sprig => "SPRIG",
            Renderer::OpenGl => "OPENGL",
            Renderer::Gltf => "GLTF",
            Renderer::Usd => "USD",
            Renderer::Mitsuba => "MITSUBA",
            Renderer::Pbrt => "PBRT",
            Renderer::Dali => "DALI",
            Renderer::Rib => "RIB",
            Renderer::Rayshade => "RAYSHADE",
        }
    }

    /// The renderer a name stands for (case-insensitive).
    pub fn from_name(s: &str) -> Option<Renderer> {
        Renderer::ALL
            .into_iter()
            .find(|r| r.name().eq_ignore_ascii_case(s))
    }
}

impl std::fmt::Display for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Renderer {
    type Err = String;
    fn from_str(s: &str) -> Result<Renderer, String> {
        Renderer::from_name(s).ok_or_else(|| {
            let names: Vec<_> = Renderer::ALL.iter().map(|r| r.name()).collect();
            format!(
                "unknown renderer `{s}` (expected one of {})",
                names.join(", ")
            )
        })
    }
}
