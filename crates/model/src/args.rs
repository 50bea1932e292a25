//! The cpfg command line of a `specifications` file (cpfg manual §1.2): options, then the
//! L-system, view and animation files.

use std::path::{Path, PathBuf};
use std::str::FromStr;

/// What a cpfg command line says about the model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CpfgArgs {
    pub lsystem: Option<String>,
    pub view: Option<String>,
    pub animation: Option<String>,
    /// `-m FILE` / `-mN FILE`: colormaps with their number (1 for `-m`).
    pub colormaps: Vec<(u32, PathBuf)>,
    /// `-M FILE`: the material table.
    pub materials: Option<PathBuf>,
    /// `-e FILE`: the environment program's settings.
    pub environment: Option<PathBuf>,
}

/// The highest colormap number cpfg reads (`-m1` … `-m11`).
pub const MAX_COLORMAP: u32 = 11;

/// A colormap given instead of the model's (as cpfg's `-m FILE` or `-mN FILE`), written
/// `FILE` (map 1) or `N=FILE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Colormap {
    /// 1 to [`MAX_COLORMAP`].
    pub number: u32,
    pub file: PathBuf,
}

/// A colormap argument that is not `FILE` or `N=FILE`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ColormapError {
    #[error("`{0}`: the map number is 1 to {MAX_COLORMAP}")]
    Number(String),
    #[error("`{0}`: the colormap's file is missing")]
    NoFile(String),
}

impl FromStr for Colormap {
    type Err = ColormapError;
    fn from_str(s: &str) -> Result<Colormap, ColormapError> {
        let (number, file) = match s.split_once('=') {
            Some((n, f)) => (
                n.trim()
                    .parse::<u32>()
                    .ok()
                    .filter(|n| (1..=MAX_COLORMAP).contains(n))
                    .ok_or_else(|| ColormapError::Number(s.into()))?,
                f,
            ),
            None => (1, s),
        };
        if file.is_empty() {
            return Err(ColormapError::NoFile(s.into()));
        }
        Ok(Colormap {
            number,
            file: PathBuf::from(file),
        })
    }
}

impl CpfgArgs {
    /// Replaces the model's colours as cpfg's `-m` and `-M` options would: colormaps, if
    /// any, replace its colormaps and material table; a material table replaces both.
    /// Relative files are taken from `base` (e.g. the working directory).
    pub fn replace_colors(
        &mut self,
        colormaps: &[Colormap],
        materials: Option<&Path>,
        base: &Path,
    ) {
        if !colormaps.is_empty() {
            self.colormaps = colormaps
                .iter()
                .map(|m| (m.number, base.join(&m.file)))
                .collect();
            self.materials = None;
        }
        if let Some(m) = materials {
            self.colormaps.clear();
            self.materials = Some(base.join(m));
        }
    }
}

/// Options of cpfg that take arguments, with how many.
const WITH_ARGS: &[(&str, usize)] = &[
    ("-w", 2),
    ("-wp", 2),
    ("-wpr", 2),
    ("-wr", 2),
    ("-wt", 1),
    ("-e", 1),
    ("-gls", 1),
    ("-m", 1),
    ("-M", 1),
    ("-ps", 1),
    ("-ray", 1),
    ("-str", 1),
    ("-strb", 1),
    ("-vv", 1),
    ("-rmode", 1),
    ("-C", 1),
    ("-c", 1),
    ("-s", 1),
    ("-S", 1),
    ("-rgb", 1),
    ("-tga", 1),
    ("-P", 1),
    ("-obj", 1),
    ("-pov", 1),
];

/// Reads the cpfg command in one line of a `specifications` file, if it has one
/// (`cpfg -M plant.mat plant.l plant.v`, also after `;` or as `cpfg3.2`).
pub fn parse_cpfg_command(line: &str) -> Option<CpfgArgs> {
    for part in line.split(';') {
        let words = shell_words(part);
        let Some(k) = words.iter().position(|w| {
            w == "cpfg"
                || (w.starts_with("cpfg") && w[4..].chars().all(|c| c.is_ascii_digit() || c == '.'))
        }) else {
            continue;
        };
        return Some(parse_args(&words[k + 1..]));
    }
    None
}

fn parse_args(words: &[String]) -> CpfgArgs {
    let mut a = CpfgArgs::default();
    let mut positional = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let w = &words[i];
        i += 1;
        if !w.starts_with('-') || w.len() == 1 {
            positional.push(w.clone());
            continue;
        }
        let colormap = w
            .strip_prefix("-m")
            .filter(|n| !n.is_empty())
            .and_then(|n| n.parse::<u32>().ok());
        let n = match colormap {
            Some(_) => 1,
            None => WITH_ARGS
                .iter()
                .find(|(o, _)| o == w)
                .map_or(0, |(_, n)| *n),
        };
        let values = &words[i.min(words.len())..(i + n).min(words.len())];
        i += n;
        match (w.as_str(), values.first()) {
            ("-m", Some(v)) => a.colormaps.push((1, PathBuf::from(v))),
            ("-M", Some(v)) => a.materials = Some(PathBuf::from(v)),
            ("-e", Some(v)) => a.environment = Some(PathBuf::from(v)),
            (_, Some(v)) if colormap.is_some() => {
                a.colormaps.push((colormap.unwrap_or(1), PathBuf::from(v)))
            }
            _ => {}
        }
    }
    let mut pos = positional.into_iter();
    a.lsystem = pos.next();
    a.view = pos.next();
    a.animation = pos.next();
    a
}

/// Splits on whitespace, keeping double-quoted words together.
fn shell_words(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in s.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_cpfg_lines() {
        let a = parse_cpfg_command(
            "\t\tcpfg -w 300 500 -m acrobasi.map -e x.e acrobasi.l acrobasi.v acrobasi.a",
        )
        .unwrap();
        assert_eq!(a.lsystem.as_deref(), Some("acrobasi.l"));
        assert_eq!(a.view.as_deref(), Some("acrobasi.v"));
        assert_eq!(a.animation.as_deref(), Some("acrobasi.a"));
        assert_eq!(a.colormaps, [(1, PathBuf::from("acrobasi.map"))]);
        assert_eq!(a.environment, Some(PathBuf::from("x.e")));
        let a = parse_cpfg_command("loadmap m.map;cpfg m.l m.v").unwrap();
        assert_eq!(a.lsystem.as_deref(), Some("m.l"));
        let a = parse_cpfg_command(
            "cpfg3.2 -sb -g -rgb \"/a b/c.rgb\" -m1 s.map -m2 s.map2 -M b.mat b.l b.v",
        )
        .unwrap();
        assert_eq!(a.lsystem.as_deref(), Some("b.l"));
        assert_eq!(a.colormaps.len(), 2);
        assert_eq!(a.materials, Some(PathBuf::from("b.mat")));
        assert!(parse_cpfg_command("EDIT plant.l").is_none());
    }

    #[test]
    fn colormap_arguments() {
        let m = |number, file: &str| Colormap {
            number,
            file: file.into(),
        };
        assert_eq!("a.map".parse(), Ok(m(1, "a.map")));
        assert_eq!("2=b.map".parse(), Ok(m(2, "b.map")));
        assert_eq!("11=/x/c.map".parse(), Ok(m(11, "/x/c.map")));
        let err = |s: &str| s.parse::<Colormap>().unwrap_err().to_string();
        assert_eq!(err("12=b.map"), "`12=b.map`: the map number is 1 to 11");
        assert_eq!(err("0=b.map"), "`0=b.map`: the map number is 1 to 11");
        assert_eq!(err("two=b.map"), "`two=b.map`: the map number is 1 to 11");
        assert_eq!(err("2="), "`2=`: the colormap's file is missing");
        assert_eq!(err(""), "``: the colormap's file is missing");
    }

    #[test]
    fn command_line_colours_replace_the_models() {
        let model = CpfgArgs {
            colormaps: vec![(1, "m.map".into())],
            materials: Some("m.mat".into()),
            ..CpfgArgs::default()
        };
        let base = Path::new("/cwd");
        let mut a = model.clone();
        a.replace_colors(&[], None, base);
        assert_eq!(a, model);
        let maps = ["x.map".parse().unwrap(), "3=/abs/y.map".parse().unwrap()];
        let mut a = model.clone();
        a.replace_colors(&maps, None, base);
        assert_eq!(
            a.colormaps,
            [
                (1, PathBuf::from("/cwd/x.map")),
                (3, PathBuf::from("/abs/y.map"))
            ]
        );
        assert_eq!(a.materials, None);
        let mut a = model.clone();
        a.replace_colors(&maps, Some(Path::new("t.mat")), base);
        assert!(a.colormaps.is_empty());
        assert_eq!(a.materials, Some("/cwd/t.mat".into()));
    }
}
