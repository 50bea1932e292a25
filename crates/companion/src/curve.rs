//! Curves of the view file's `curve:` command (cpfg manual §5.5): B-spline curves read from
//! contour-style files with labelled lines, sampled by arc length so that `curveX(id, t)`
//! … take t as the fraction of the length, as cpfg does.

use crate::{ParseError, Reader};
use glam::DVec3;
use std::path::Path;

/// At most this many control points (multiplicities counted), and at most this many
/// arc-length samples (the view file's `curve: FILE N`): memory is not taken on a file's
/// word.
pub const MAX_CURVE_POINTS: usize = 100_000;
pub const MAX_CURVE_SAMPLES: usize = 100_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveType {
    /// Uniform cubic B-spline (cpfg's default).
    Bspline,
    /// Closed: the first three points are repeated at the end.
    Closed,
    /// Clamped knots: the curve starts and ends at the end points.
    Endpoint,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The control polygon after multiplicities (and closing) are applied.
    pub points: Vec<[f64; 3]>,
    pub kind: CurveType,
    /// Cumulative arc length at `samples` evenly spaced parameters, normalised to [0, 1].
    lengths: Vec<f64>,
    total: f64,
}

impl Curve {
    pub fn new(mut points: Vec<[f64; 3]>, kind: CurveType, samples: usize) -> Curve {
        if kind == CurveType::Closed && points.len() >= 3 {
            let first: Vec<[f64; 3]> = points[..3].to_vec();
            points.extend(first);
        }
        let mut c = Curve {
            points,
            kind,
            lengths: Vec::new(),
            total: 0.0,
        };
        let a = samples.max(2);
        let mut len = vec![0.0; a];
        let mut prev = c.at_parameter(0.0);
        for (i, l) in len.iter_mut().enumerate().skip(1) {
            let q = c.at_parameter(i as f64 / (a - 1) as f64);
            let d =
                ((q[0] - prev[0]).powi(2) + (q[1] - prev[1]).powi(2) + (q[2] - prev[2]).powi(2))
                    .sqrt();
            *l = d;
            prev = q;
        }
        for i in 1..a {
            len[i] += len[i - 1];
        }
        c.total = len[a - 1];
        c.lengths = len
            .iter()
            .map(|l| if c.total > 0.0 { l / c.total } else { 0.0 })
            .collect();
        c
    }

    /// The length of the sampled curve (`curveGAL`).
    pub fn length(&self) -> f64 {
        self.total
    }

    /// The point at fraction `t` of the arc length (`curveX/Y/Z`), t clamped to [0, 1].
    pub fn at_length(&self, t: f64) -> [f64; 3] {
        let t = t.clamp(0.0, 1.0);
        let a = self.lengths.len();
        let (mut lo, mut hi) = (0usize, a - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.lengths[mid] > t {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let span = self.lengths[hi] - self.lengths[lo];
        let f = if span > 0.0 {
            (t - self.lengths[lo]) / span
        } else {
            0.0
        };
        self.at_parameter((lo as f64 + f) / (a - 1) as f64)
    }

    /// The point at spline parameter t ∈ [0, 1].
    pub fn at_parameter(&self, t: f64) -> [f64; 3] {
        let n = self.points.len();
        if n < 4 {
            return self.points.first().copied().unwrap_or_default();
        }
        let mut acc = DVec3::ZERO;
        match self.kind {
            CurveType::Endpoint => {
                let u = t * (n as f64 - 3.000001);
                for (k, p) in self.points.iter().enumerate() {
                    acc += DVec3::from(*p) * clamped_basis(k, 4, u, n);
                }
            }
            _ => {
                let i = 3 + (t * (n as f64 - 3.000001)) as usize;
                let tt = 3.0 + t * (n as f64 - 3.000001);
                for j in i - 3..=i.min(n - 1) {
                    acc += DVec3::from(self.points[j]) * uniform_basis(j as f64, 4, tt);
                }
            }
        }
        acc.into()
    }
}

/// Uniform B-spline basis of order `k` on integer knots, starting at knot `j`.
fn uniform_basis(j: f64, k: usize, t: f64) -> f64 {
    if k == 1 {
        return if j <= t && t < j + 1.0 { 1.0 } else { 0.0 };
    }
    let d = (k - 1) as f64;
    (t - j) / d * uniform_basis(j, k - 1, t)
        + (j + k as f64 - t) / d * uniform_basis(j + 1.0, k - 1, t)
}

fn clamped_knot(k: usize, n: usize) -> f64 {
    if k < 4 {
        0.0
    } else if k > n - 1 {
        n as f64 - 3.0
    } else {
        k as f64 - 3.0
    }
}

fn clamped_basis(k: usize, t: usize, u: f64, n: usize) -> f64 {
    if t == 1 {
        return if clamped_knot(k, n) <= u && u < clamped_knot(k + 1, n) {
            1.0
        } else {
            0.0
        };
    }
    let mut v = 0.0;
    let d1 = clamped_knot(k + t - 1, n) - clamped_knot(k, n);
    if d1 != 0.0 {
        v += (u - clamped_knot(k, n)) / d1 * clamped_basis(k, t - 1, u, n);
    }
    let d2 = clamped_knot(k + t, n) - clamped_knot(k + 1, n);
    if d2 != 0.0 {
        v += (clamped_knot(k + t, n) - u) / d2 * clamped_basis(k + 1, t - 1, u, n);
    }
    v
}

/// Reads a curve file (`version:`, `points: N`, `dimension: D`, `type:`, then point lines
/// `x y [z [multiplicity]]`).
pub fn read_curve(path: &Path, samples: usize) -> Result<Curve, ParseError> {
    parse_curve(path, &crate::read_text(path)?, samples)
}

/// Parses a curve file's text (`path` names it in errors).
pub fn parse_curve(path: &Path, text: &str, samples: usize) -> Result<Curve, ParseError> {
    let mut r = Reader::new(path, text);
    if samples > MAX_CURVE_SAMPLES {
        return Err(ParseError {
            path: path.to_path_buf(),
            line: 0,
            message: format!(
                "the view file asks for {samples} samples of this curve; at most {MAX_CURVE_SAMPLES}"
            ),
        });
    }
    let mut dim = 2usize;
    let mut kind = CurveType::Bspline;
    let mut expected: Option<usize> = None;
    let mut points = Vec::new();
    let mut count = 0;
    while let Some(line) = r.next_line() {
        let t = line.trim();
        if t.is_empty() || t.starts_with("//") {
            continue;
        }
        if let Some((key, value)) = t.split_once(':') {
            let value = value.trim();
            match key.trim() {
                "points" => {
                    expected = Some(r.number(value.split_whitespace().next().unwrap_or(""))?)
                }
                "dim" | "dimension" => dim = r.number(value)?,
                "type" => {
                    kind = match value {
                        "bspline-closed" => CurveType::Closed,
                        "bspline-endpoint" => CurveType::Endpoint,
                        "bspline" | "bspline-phantom" | "bezier" | "bezier-surface" => {
                            CurveType::Bspline
                        }
                        other => return Err(r.error(format!("unknown curve type `{other}`"))),
                    }
                }
                _ => {}
            }
            continue;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() != dim.clamp(2, 4) {
            return Err(r.error(format!(
                "expected {} numbers on a point line, found {}",
                dim.clamp(2, 4),
                fields.len()
            )));
        }
        let mut v = [0.0f64; 4];
        for (k, f) in fields.iter().enumerate() {
            v[k] = r.number(f)?;
        }
        let m = if fields.len() == 4 {
            v[3].max(1.0) as usize
        } else {
            1
        };
        if m.min(1000) > MAX_CURVE_POINTS - points.len() {
            return Err(r.error(format!(
                "a curve has at most {MAX_CURVE_POINTS} control points (multiplicities counted)"
            )));
        }
        let p = [v[0], v[1], if fields.len() >= 3 { v[2] } else { 0.0 }];
        points.extend(std::iter::repeat_n(p, m.min(1000)));
        count += 1;
    }
    if let Some(n) = expected
        && n != count
    {
        return Err(r.error(format!("`points: {n}` but {count} point lines")));
    }
    if points.len() < 4 {
        return Err(r.error("a curve needs at least 4 control points"));
    }
    Ok(Curve::new(points, kind, samples))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_and_samples_are_limited() {
        // Multiplicities of up to 1000 a line had no bound in total: a megabyte of lines
        // asked for 10^8 points.
        let many = format!("dimension: 4\n{}", "0 0 0 1000\n".repeat(101));
        let e = parse_curve(Path::new("c.crv"), &many, 100).unwrap_err();
        assert_eq!(e.line, 102, "{e}");
        assert!(e.message.contains("at most 100000 control points"), "{e}");
        let ok = "points: 4\n0 0\n1 0\n2 0\n3 0\n";
        assert!(parse_curve(Path::new("c.crv"), ok, 100).is_ok());
        let e = parse_curve(Path::new("c.crv"), ok, 1 << 40).unwrap_err();
        assert!(e.message.contains("at most 100000"), "{e}");
    }

    #[test]
    fn straight_line_by_arc_length() {
        let pts = (0..6).map(|i| [i as f64, 0.0, 0.0]).collect();
        let c = Curve::new(pts, CurveType::Bspline, 100);
        // A uniform B-spline over collinear equidistant points runs from 1 to 4.
        assert!((c.length() - 3.0).abs() < 0.01, "{}", c.length());
        assert!((c.at_length(0.5)[0] - 2.5).abs() < 0.01);
        assert!((c.at_length(0.0)[0] - 1.0).abs() < 0.01);
    }
}
