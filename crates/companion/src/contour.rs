//! Contours (vlab tools manual §7, cpfg-files notes §1): cross-sections of generalized
//! cylinders drawn with cuspy, in the old format (`N DIM open|closed`) and the `cver 1 1`,
//! `1 2`, `1 3` formats, and `.cset` galleries. A contour is a uniform cubic B-spline over
//! its control points (multiplicities expanded); cpfg resamples it by arc length (in x and
//! y) into as many points as the cylinder has sides.

use crate::{ParseError, Reader};
use std::path::Path;

/// At most this many control points (multiplicities counted): cuspy's contours have tens;
/// a count beyond this is a mistake, not a contour, and memory is not taken on its word.
pub const MAX_CONTOUR_POINTS: usize = 100_000;

fn check_limit(r: &Reader, n: usize) -> Result<(), ParseError> {
    if n > MAX_CONTOUR_POINTS {
        return Err(r.error(format!(
            "a contour has at most {MAX_CONTOUR_POINTS} control points, not {n}"
        )));
    }
    Ok(())
}

/// A contour as read: control points and whether the curve is closed.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    pub name: String,
    /// Control points after multiplicities are expanded.
    pub points: Vec<[f64; 3]>,
    pub closed: bool,
}

/// A contour resampled for a cylinder with `sides` sides: `sides + 1` points (the last one
/// repeats the first on closed contours), their 2D normals, and the orientation sign.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossSection {
    pub points: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 2]>,
    pub closed: bool,
    /// +1 counter-clockwise around the origin, −1 clockwise.
    pub orientation: f64,
}

impl CrossSection {
    /// cpfg's default contour: a unit circle starting on +x (which becomes the turtle's up).
    pub fn circle(sides: usize) -> CrossSection {
        let sides = sides.max(3);
        let mut points = Vec::with_capacity(sides + 1);
        let mut normals = Vec::with_capacity(sides + 1);
        for i in 0..=sides {
            let a = std::f64::consts::TAU * (i % sides) as f64 / sides as f64;
            points.push([a.cos(), a.sin(), 0.0]);
            normals.push([a.cos(), a.sin()]);
        }
        CrossSection {
            points,
            normals,
            closed: true,
            orientation: 1.0,
        }
    }
}

impl Contour {
    fn segments(&self) -> usize {
        let n = self.points.len();
        if self.closed { n } else { n.saturating_sub(3) }
    }

    /// The uniform cubic B-spline at parameter t ∈ [0, segments), and its derivative.
    fn eval(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let n = self.points.len();
        let k = (t.floor().max(0.0) as usize).min(self.segments().saturating_sub(1));
        let u = t - k as f64;
        let (u2, u3) = (u * u, u * u * u);
        let b = [
            (1.0 - u).powi(3) / 6.0,
            (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
            (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0,
            u3 / 6.0,
        ];
        let d = [
            -(1.0 - u).powi(2) / 2.0,
            (3.0 * u2 - 4.0 * u) / 2.0,
            (-3.0 * u2 + 2.0 * u + 1.0) / 2.0,
            u2 / 2.0,
        ];
        let mut p = [0.0; 3];
        let mut dp = [0.0; 3];
        for j in 0..4 {
            let c = self.points[(k + j) % n];
            for a in 0..3 {
                p[a] += b[j] * c[a];
                dp[a] += d[j] * c[a];
            }
        }
        (p, dp)
    }

    /// The cross-section with `sides` segments: points at equal arc length (measured in x
    /// and y, 10 samples per curve segment, as cpfg does). An open contour's last point is
    /// the curve at t = segments − 0.1, cpfg's table ending there; a closed contour is turned
    /// about the origin so that its first point lies on +x.
    pub fn cross_section(&self, sides: usize) -> CrossSection {
        let sides = sides.max(3);
        let segs = self.segments();
        if segs == 0 {
            return CrossSection::circle(sides);
        }
        let samples = 10 * segs;
        let mut ts = Vec::with_capacity(samples + 1);
        let mut len = Vec::with_capacity(samples + 1);
        let mut prev = self.eval(0.0).0;
        let mut acc = 0.0;
        for s in 0..samples {
            let t = s as f64 / 10.0;
            let p = self.eval(t).0;
            acc += ((p[0] - prev[0]).powi(2) + (p[1] - prev[1]).powi(2)).sqrt();
            prev = p;
            ts.push(t);
            len.push(acc);
        }
        let mut total = acc;
        if self.closed {
            let first = self.eval(0.0).0;
            total += ((first[0] - prev[0]).powi(2) + (first[1] - prev[1]).powi(2)).sqrt();
            ts.push(segs as f64);
            len.push(total);
        }
        let step = total / sides as f64;
        let count = if self.closed { sides } else { sides + 1 };
        let mut params = Vec::with_capacity(count);
        for i in 0..count {
            let target = step * i as f64;
            let k = len
                .iter()
                .position(|&l| l >= target)
                .unwrap_or(len.len() - 1);
            if k == 0 {
                params.push(0.0);
                continue;
            }
            let mut k2 = k - 1;
            while k2 > 0 && len[k] - len[k2] <= 1e-10 / step.max(1e-300) {
                k2 -= 1;
            }
            let span = len[k] - len[k2];
            let f = if span > 0.0 {
                (target - len[k2]) / span
            } else {
                0.0
            };
            params.push(ts[k2] + f * (ts[k] - ts[k2]));
        }
        let mut points = Vec::with_capacity(count + 1);
        let mut normals = Vec::with_capacity(count + 1);
        for &t in &params {
            let (p, mut d) = self.eval(t.min(segs as f64 - 1e-9));
            if d[0] == 0.0 && d[1] == 0.0 {
                d = self.eval(if t == 0.0 { t + 0.01 } else { t - 0.01 }).1;
            }
            let l = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-300);
            points.push(p);
            normals.push([d[1] / l, -d[0] / l]);
        }
        if self.closed {
            // Turn about the origin so that the first point is on +x.
            let a = points[0][1].atan2(points[0][0]);
            let (s, c) = (-a).sin_cos();
            for p in &mut points {
                *p = [p[0] * c - p[1] * s, p[0] * s + p[1] * c, p[2]];
            }
            for n in &mut normals {
                *n = [n[0] * c - n[1] * s, n[0] * s + n[1] * c];
            }
            points.push(points[0]);
            normals.push(normals[0]);
        }
        let n = self.points.len();
        let mut sum = 0.0;
        for i in 0..n {
            let (a, b) = (self.points[(i + n - 1) % n], self.points[i]);
            sum += (a[0] * b[1] - a[1] * b[0]).signum();
        }
        CrossSection {
            points,
            normals,
            closed: self.closed,
            orientation: if sum > 0.0 { 1.0 } else { -1.0 },
        }
    }
}

/// Reads a `.con` file.
pub fn read_contour(path: &Path) -> Result<Contour, ParseError> {
    parse_contour(path, &crate::read_text(path)?)
}

/// Parses a `.con` file's text (`path` names it in errors and gives an old-format
/// contour its name).
pub fn parse_contour(path: &Path, text: &str) -> Result<Contour, ParseError> {
    let mut r = Reader::new(path, text);
    contour_at(&mut r)
}

/// Reads a `.cset` gallery: its contours numbered 1, 2, … in file order (as lpfg does;
/// cpfg itself has no galleries).
pub fn read_contour_set(path: &Path) -> Result<Vec<Contour>, ParseError> {
    parse_contour_set(path, &crate::read_text(path)?)
}

/// Parses a `.cset` gallery's text (`path` names it in errors).
pub fn parse_contour_set(path: &Path, text: &str) -> Result<Vec<Contour>, ParseError> {
    let mut r = Reader::new(path, text);
    let head = r.line_or_eof("`contourgalleryver 1 1`")?;
    if head.trim() != "contourgalleryver 1 1" {
        return Err(r.error(format!(
            "expected `contourgalleryver 1 1`, found `{}`",
            head.trim()
        )));
    }
    let n: usize = r.keyword_value("items")?;
    (0..n).map(|_| contour_at(&mut r)).collect()
}

fn contour_at(r: &mut Reader) -> Result<Contour, ParseError> {
    let head = r
        .line_or_eof("a contour (`cver 1 3` or `N 3 open`)")?
        .trim()
        .to_string();
    if head.starts_with("contourgalleryver") {
        return Err(r.error(
            "this is a contour gallery (`.cset`); a contour file holds one contour (`cver 1 3` or `N 3 open`)",
        ));
    }
    if let Some(version) = head.strip_prefix("cver") {
        let v: Vec<u32> = version
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        if v.len() != 2 || v[0] != 1 || !(1..=3).contains(&v[1]) {
            return Err(r.error(format!(
                "unknown contour format `{head}` (cver 1 1, 1 2 or 1 3)"
            )));
        }
        return parse_cver(r, v[1]);
    }
    parse_old(r, &head)
}

fn parse_cver(r: &mut Reader, minor: u32) -> Result<Contour, ParseError> {
    let name_line = r.line_or_eof("`name:`")?;
    let name = name_line
        .trim()
        .strip_prefix("name:")
        .map(|n| n.trim().to_string())
        .unwrap_or_default();
    let points_line = r.line_or_eof("`points: N TOTAL`")?;
    let counts: Vec<usize> = points_line
        .trim()
        .strip_prefix("points:")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    if counts.len() != 2 {
        return Err(r.error(format!(
            "expected `points: N TOTAL`, found `{}`",
            points_line.trim()
        )));
    }
    check_limit(r, counts[0])?;
    check_limit(r, counts[1])?;
    let type_line = r.line_or_eof("`type:`")?;
    let ty = type_line
        .trim()
        .strip_prefix("type:")
        .map(str::trim)
        .unwrap_or("");
    let closed = match (minor, ty) {
        // Version 1.1 says `open` or `closed`; anything else is a mistake, not "closed".
        (1, "open") => false,
        (1, "closed") => true,
        (1, _) => {
            return Err(r.error(format!(
                "expected `type: open` or `type: closed` (contour version 1.1), found `{}`",
                type_line.trim()
            )));
        }
        (_, t)
            if t.len() == 2
                && matches!(t.as_bytes()[0], b'o' | b'c')
                && matches!(t.as_bytes()[1], b'r' | b'e') =>
        {
            t.starts_with('c')
        }
        _ => {
            return Err(r.error(format!(
                "expected `type: or`, `oe`, `cr` or `ce`, found `{}`",
                type_line.trim()
            )));
        }
    };
    if minor >= 3 {
        r.keyword_value::<String>("samples")?;
    }
    // Optional background and markers lines (cuspy writes them; cpfg chokes on them).
    loop {
        let next = r.peek().unwrap_or_default().trim().to_string();
        if next.starts_with("background") {
            r.next_line();
        } else if next.starts_with("markers:") {
            let m: usize = r.keyword_value("markers")?;
            r.skip_lines(m, "marker")?;
        } else {
            break;
        }
    }
    let mut points = Vec::new();
    for _ in 0..counts[0] {
        let line = r.line_or_eof("a point `x y z multiplicity`")?;
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 4 {
            return Err(r.error(format!(
                "expected `x y z multiplicity`, found `{}`",
                line.trim()
            )));
        }
        let p = [r.number(f[0])?, r.number(f[1])?, r.number(f[2])?];
        let m: usize = r.number(f[3])?;
        if m > counts[1] - points.len() {
            return Err(r.error(format!(
                "`points: {} {}` but the multiplicities add up to more than {}",
                counts[0], counts[1], counts[1]
            )));
        }
        points.extend(std::iter::repeat_n(p, m));
    }
    if points.len() != counts[1] {
        return Err(r.error(format!(
            "`points: {} {}` but the multiplicities add up to {}",
            counts[0],
            counts[1],
            points.len()
        )));
    }
    check_count(r, &points, closed)?;
    Ok(Contour {
        name,
        points,
        closed,
    })
}

fn parse_old(r: &mut Reader, head: &str) -> Result<Contour, ParseError> {
    let f: Vec<&str> = head.split_whitespace().collect();
    if f.len() < 3 {
        return Err(r.error(format!(
            "expected `N DIM open|closed` or `cver 1 3`, found `{head}`"
        )));
    }
    let n: usize = r.number(f[0])?;
    let dim: usize = r.number(f[1])?;
    if dim != 2 && dim != 3 {
        return Err(r.error(format!("a contour has dimension 2 or 3, not {dim}")));
    }
    let closed = f[2] == "closed";
    check_limit(r, n)?;
    // Grown as the numbers are read: the count is not trusted for memory.
    let mut numbers: Vec<f64> = Vec::new();
    while numbers.len() < n * dim {
        let line = r.line_or_eof(&format!("{n} points"))?;
        for w in line.split_whitespace() {
            numbers.push(r.number(w)?);
        }
    }
    let points: Vec<[f64; 3]> = numbers
        .chunks(dim)
        .take(n)
        .map(|c| [c[0], c[1], if dim == 3 { c[2] } else { 0.0 }])
        .collect();
    check_count(r, &points, closed)?;
    Ok(Contour {
        name: r.stem(),
        points,
        closed,
    })
}

fn check_count(r: &Reader, points: &[[f64; 3]], closed: bool) -> Result<(), ParseError> {
    let need = if closed { 3 } else { 4 };
    if points.len() < need {
        return Err(r.error(format!(
            "a{} contour needs at least {need} control points (multiplicities counted), found {}",
            if closed { " closed" } else { "n open" },
            points.len()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sprig-con-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn reads_both_formats() {
        let c = read_contour(&write("a.con", "cver 1 3\nname: leaf\npoints: 4 6\ntype: or\nsamples: 8\n0 0 0 2\n1 1 0 1\n2 1 0 1\n3 0 0 2\n")).unwrap();
        assert_eq!((c.points.len(), c.closed), (6, false));
        let c = read_contour(&write("b.con", "4 2 closed\n1 0\n0 1\n-1 0\n0 -1\n")).unwrap();
        assert!(c.closed && c.points.len() == 4);
        let e = read_contour(&write(
            "c.con",
            "cver 1 3\nname: x\npoints: 2 3\ntype: or\nsamples: 8\n0 0 0 2\n1 1 0\n",
        ))
        .unwrap_err();
        assert_eq!(e.line, 7);
        // Version 1.1 spells the type out; sprig's old examples wrote `o r`, which was
        // silently read as closed.
        let one_one =
            |ty: &str| format!("cver 1 1\nname: x\npoints: 2 4\ntype: {ty}\n0 0 0 2\n1 1 0 2\n");
        let c = read_contour(&write("d.con", &one_one("open"))).unwrap();
        assert!(!c.closed);
        let e = read_contour(&write("e.con", &one_one("o r"))).unwrap_err();
        assert_eq!(e.line, 4);
        assert!(
            e.to_string()
                .contains("expected `type: open` or `type: closed`"),
            "{e}"
        );
    }

    #[test]
    fn counts_are_not_trusted_for_memory() {
        // Fuzz finding (read_contour): an old-format count of 2.2·10^16 points was
        // allocated before a single number was read.
        let crash = include_bytes!("../testdata/fuzz/read_contour-1481c45d");
        let e = parse_contour(Path::new("crash.con"), &String::from_utf8_lossy(crash)).unwrap_err();
        assert_eq!(e.line, 1, "{e}");
        assert!(e.message.contains("at most 100000 control points"), "{e}");
        let e =
            parse_contour(Path::new("a.con"), "18446744073709551615 3 open\n1 2 3\n").unwrap_err();
        assert!(e.message.contains("at most 100000"), "{e}");
        let cver = |counts: &str, rows: &str| {
            parse_contour(
                Path::new("b.con"),
                &format!("cver 1 3\nname: x\npoints: {counts}\ntype: or\nsamples: 8\n{rows}"),
            )
        };
        let e = cver("7 1000000000", "0 0 0 1\n").unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert!(e.message.contains("at most 100000"), "{e}");
        // Multiplicities beyond the total stop at their line.
        let e = cver("2 4", "0 0 0 1000000000\n1 1 0 1\n").unwrap_err();
        assert_eq!(e.line, 6, "{e}");
        assert!(e.message.contains("add up to more than 4"), "{e}");
        assert_eq!(cver("2 4", "0 0 0 3\n1 1 0 1\n").unwrap().points.len(), 4);
    }

    #[test]
    fn a_marker_count_is_not_trusted_for_time() {
        // Fuzz finding (read_contour, a timeout): `markers: 244444444444` skipped that many
        // lines past the end of the file, one by one.
        let crash = include_bytes!("../testdata/fuzz/read_contour-timeout-0a4e6fa3");
        let e = parse_contour(Path::new("crash.con"), &String::from_utf8_lossy(crash)).unwrap_err();
        assert!(
            e.message
                .contains("expected 244444444444 marker lines, found 4"),
            "{e}"
        );
        let ok = "cver 1 3\nname: x\npoints: 4 4\ntype: or\nsamples: 8\nmarkers: 1\nm\n0 0 0 1\n1 0 0 1\n2 0 0 1\n3 0 0 1\n";
        assert_eq!(
            parse_contour(Path::new("m.con"), ok).unwrap().points.len(),
            4
        );
    }

    #[test]
    fn resampling_by_arc_length() {
        // A straight open contour with triple end points: equal steps along x.
        let pts: Vec<[f64; 3]> = [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0]
            .iter()
            .map(|&x| [x, 0.0, 0.0])
            .collect();
        let c = Contour {
            name: "line".into(),
            points: pts,
            closed: false,
        };
        let s = c.cross_section(6);
        assert_eq!(s.points.len(), 7);
        let xs: Vec<f64> = s.points.iter().map(|p| p[0]).collect();
        for w in xs.windows(2).take(5) {
            assert!(((w[1] - w[0]) - 0.5).abs() < 0.02, "{xs:?}");
        }
        // A closed square turns into a ring starting on +x.
        let sq = Contour {
            name: "sq".into(),
            points: vec![
                [1.0, 1.0, 0.0],
                [-1.0, 1.0, 0.0],
                [-1.0, -1.0, 0.0],
                [1.0, -1.0, 0.0],
            ],
            closed: true,
        };
        let s = sq.cross_section(8);
        assert_eq!(s.points.len(), 9);
        assert!(s.points[0][1].abs() < 1e-9 && s.points[0][0] > 0.0);
        assert_eq!(s.points[0], s.points[8]);
        assert_eq!(s.orientation, 1.0);
    }
}
