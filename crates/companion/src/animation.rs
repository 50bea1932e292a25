//! cpfg's animation file (`.a`, cpfg manual §8.2): which derivation steps become frames.
//! A frame is the string after that many derivation steps (0: the axiom). `first frame`,
//! `last frame` (−1 or absent: the derivation length) and `step` pick every step-th
//! step; `frame intervals` (`1, 3-5, 10-16 step 2, 11-100 rotate 1.5 0 0, 1-100 scale
//! 0.9 0.9 0.9`) overrides them, wherever it stands in the file. A range's `rotate`
//! turns the view after each of its frames by the angles (degrees, about x, y, z) and
//! `scale` scales it, both cumulatively. Display settings (`double buffer`, `clear
//! between frames`, `swap interval`, …) concern cpfg's window and are read and kept
//! only as far as they change the pictures; unknown commands are warnings.

use crate::{ParseError, read_text};
use std::path::Path;

/// One range of `frame intervals`.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    pub first: u32,
    pub last: u32,
    pub step: u32,
    /// Degrees about x, y and z after each frame.
    pub rotate: [f32; 3],
    pub scale: [f32; 3],
}

/// The animation file's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    pub first: u32,
    /// None: the derivation length.
    pub last: Option<u32>,
    pub step: u32,
    /// `frame intervals`, which take precedence over first, last and step.
    pub intervals: Option<Vec<Interval>>,
    /// `clear between frames: off` superimposes frames in cpfg (sprig draws each alone).
    pub clear_between_frames: bool,
    /// Lines sprig did not use, as `FILE:LINE: …`.
    pub warnings: Vec<String>,
}

impl Default for Animation {
    fn default() -> Self {
        Animation {
            first: 1,
            last: None,
            step: 1,
            intervals: None,
            clear_between_frames: true,
            warnings: Vec::new(),
        }
    }
}

/// A frame to draw: the derivation step, and the view's rotation (degrees about x, y,
/// z) and scale accumulated from earlier frames' intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub step: u32,
    pub rotate: [f32; 3],
    pub scale: [f32; 3],
}

impl Animation {
    /// The frames of a derivation of `length` steps, in order.
    pub fn frames(&self, length: u32) -> Vec<Frame> {
        let mut rotate = [0.0f32; 3];
        let mut scale = [1.0f32; 3];
        let mut out = Vec::new();
        let whole = [Interval {
            first: self.first,
            last: self.last.unwrap_or(length).min(length),
            step: self.step,
            rotate: [0.0; 3],
            scale: [1.0; 3],
        }];
        let intervals = self.intervals.as_deref().unwrap_or(&whole);
        for iv in intervals {
            let mut s = iv.first;
            while s <= iv.last.min(length) {
                out.push(Frame {
                    step: s,
                    rotate,
                    scale,
                });
                for k in 0..3 {
                    rotate[k] += iv.rotate[k];
                    scale[k] *= iv.scale[k];
                }
                match s.checked_add(iv.step.max(1)) {
                    Some(n) => s = n,
                    None => break,
                }
            }
        }
        out
    }
}

/// Reads an animation file.
pub fn read_animation(path: &Path) -> Result<Animation, ParseError> {
    parse_animation(path, &read_text(path)?)
}

/// Parses an animation file's text (`path` names it in errors).
pub fn parse_animation(path: &Path, text: &str) -> Result<Animation, ParseError> {
    let mut a = Animation::default();
    for (i, line) in text.lines().enumerate() {
        let err = |message: String| ParseError {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            a.warnings.push(format!(
                "{}:{}: `{line}` is not an animation command (`name: value`): ignored",
                path.display(),
                i + 1
            ));
            continue;
        };
        let value = value.trim();
        let integer = |v: &str| -> Result<i64, ParseError> {
            v.parse::<i64>()
                .map_err(|_| err(format!("`{key}:` expects a whole number, found `{v}`")))
        };
        let step = |v: &str| -> Result<u32, ParseError> {
            match integer(v)? {
                n if (1..=u32::MAX as i64).contains(&n) => Ok(n as u32),
                n => Err(err(format!("`{key}:` must be at least 1, found {n}"))),
            }
        };
        match key.trim() {
            "first frame" => {
                a.first = integer(value)?.clamp(0, u32::MAX as i64) as u32;
            }
            "last frame" => {
                let n = integer(value)?;
                a.last = (n >= 0).then(|| n.min(u32::MAX as i64) as u32);
            }
            "step" => a.step = step(value)?,
            "clear between frames" => a.clear_between_frames = value != "off",
            "frame intervals" => {
                let mut list = a.intervals.take().unwrap_or_default();
                for item in value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    list.push(interval(item).map_err(&err)?);
                }
                a.intervals = Some(list);
            }
            "double buffer"
            | "swap interval"
            | "new view between frames"
            | "scale between frames"
            | "hcenter between frames"
            | "frame numbers"
            | "display on request" => {}
            other => a.warnings.push(format!(
                "{}:{}: unknown animation command `{other}:`: ignored",
                path.display(),
                i + 1
            )),
        }
    }
    Ok(a)
}

/// `N`, `A-B`, `A-B step S`, `A-B rotate X Y Z` or `A-B scale X Y Z`.
fn interval(item: &str) -> Result<Interval, String> {
    let mut words = item.split_whitespace();
    let range = words.next().unwrap_or_default();
    let frame = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{item}`: `{t}` is not a frame number"))
    };
    let (first, last) = match range.split_once('-') {
        Some((a, b)) => (frame(a)?, frame(b)?),
        None => (frame(range)?, frame(range)?),
    };
    if last < first {
        return Err(format!("`{item}`: the range ends before it begins"));
    }
    let mut iv = Interval {
        first,
        last,
        step: 1,
        rotate: [0.0; 3],
        scale: [1.0; 3],
    };
    // Any of `step S`, `rotate X Y Z`, `scale X Y Z`, in any order.
    let rest: Vec<&str> = words.collect();
    let mut i = 0;
    while i < rest.len() {
        let (keyword, n) = match rest[i] {
            "step" => ("step", 1),
            "rotate" => ("rotate", 3),
            "scale" => ("scale", 3),
            w => {
                return Err(format!(
                    "`{item}`: expected `step`, `rotate` or `scale` after the range, found `{w}`"
                ));
            }
        };
        let values: Option<Vec<f32>> = rest
            .get(i + 1..i + 1 + n)
            .map(|ws| {
                ws.iter()
                    .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
                    .collect()
            })
            .unwrap_or(None);
        let Some(v) = values else {
            let what = if n == 1 { "a number" } else { "three numbers" };
            return Err(format!("`{item}`: expected {what} after `{keyword}`"));
        };
        match keyword {
            "step" if v[0] >= 1.0 && v[0].fract() == 0.0 => iv.step = v[0] as u32,
            "step" => {
                return Err(format!(
                    "`{item}`: the step must be a whole number, at least 1"
                ));
            }
            "rotate" => iv.rotate.copy_from_slice(&v),
            _ => iv.scale.copy_from_slice(&v),
        }
        i += 1 + n;
    }
    Ok(iv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Animation, ParseError> {
        parse_animation(Path::new("plant.a"), text)
    }

    fn steps(a: &Animation, length: u32) -> Vec<u32> {
        a.frames(length).iter().map(|f| f.step).collect()
    }

    #[test]
    fn first_last_and_step_pick_the_frames() {
        let a =
            parse("double buffer: on\nfirst frame: 2\nlast frame: -1\nstep: 3\nswap interval: 0\n")
                .unwrap();
        assert_eq!(steps(&a, 10), [2, 5, 8]);
        assert!(a.warnings.is_empty(), "{:?}", a.warnings);
        // Without a file: every step from 1 to the derivation length.
        assert_eq!(steps(&Animation::default(), 4), [1, 2, 3, 4]);
        let a = parse("first frame: 0\nlast frame: 2\n").unwrap();
        assert_eq!(steps(&a, 10), [0, 1, 2]);
    }

    #[test]
    fn frame_intervals_override_and_accumulate_turns() {
        // The manual's examples.
        let a = parse("step: 7\nframe intervals: 1, 3-5, 10-16 step 2, 19, 21\n").unwrap();
        assert_eq!(steps(&a, 30), [1, 3, 4, 5, 10, 12, 14, 16, 19, 21]);
        let a = parse("frame intervals: 1-2, 3-5 rotate 1.5 0 0\n").unwrap();
        let f = a.frames(10);
        assert_eq!(
            f.iter().map(|f| f.rotate[0]).collect::<Vec<_>>(),
            [0.0, 0.0, 0.0, 1.5, 3.0]
        );
        let a = parse("frame intervals: 1-9 step 4 rotate 0 10 0\n").unwrap();
        let f = a.frames(10);
        assert_eq!(
            f.iter().map(|f| (f.step, f.rotate[1])).collect::<Vec<_>>(),
            [(1, 0.0), (5, 10.0), (9, 20.0)]
        );
        let a = parse("frame intervals: 1-3 scale 0.9 0.9 0.9\n").unwrap();
        let s: Vec<f32> = a.frames(10).iter().map(|f| f.scale[1]).collect();
        assert!((s[2] - 0.81).abs() < 1e-6, "{s:?}");
        // Past the derivation's end nothing is drawn.
        let a = parse("frame intervals: 5-50\n").unwrap();
        assert_eq!(steps(&a, 7), [5, 6, 7]);
    }

    #[test]
    fn bad_lines_are_located_errors_or_warnings() {
        let e = parse("first frame: 1\nstep: 0\n").unwrap_err();
        assert_eq!(
            (e.line, e.to_string().contains("at least 1")),
            (2, true),
            "{e}"
        );
        let e = parse("frame intervals: 1-3 spin 2\n").unwrap_err();
        assert!(e.to_string().contains("plant.a:1: `1-3 spin 2`"), "{e}");
        let e = parse("frame intervals: 9-3\n").unwrap_err();
        assert!(e.to_string().contains("ends before it begins"), "{e}");
        let e = parse("last frame: many\n").unwrap_err();
        assert!(e.to_string().contains("whole number"), "{e}");
        let a = parse("colour: red\n").unwrap();
        assert!(
            a.warnings[0].starts_with("plant.a:1: unknown"),
            "{:?}",
            a.warnings
        );
    }
}
