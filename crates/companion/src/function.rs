//! Function files (vlab tools manual §8.4–8.5, §9.2): functions of one variable drawn with
//! funcedit, as clamped cubic B-splines y(x) over x ∈ [0, 1], evaluated exactly as cpfg does
//! for `func(id, x)`: bisection on the spline parameter until x is within 0.001, optionally
//! through a table of precomputed samples with linear interpolation.

use crate::{ParseError, Reader};
use std::path::Path;

/// At most this many control points (multiplicities counted): funcedit's functions have
/// tens; a count beyond this is a mistake, and memory is not taken on its word.
pub const MAX_FUNCTION_POINTS: usize = 100_000;

/// At most this many precomputed samples (`samples:`, or the view file's `function: FILE
/// N`): cpfg's files ask for hundreds; the table is computed when the file is read.
pub const MAX_FUNCTION_SAMPLES: usize = 100_000;

/// One function, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    pub name: String,
    /// Control points after multiplicities are expanded; coordinates are f32 in the files.
    pub points: Vec<[f64; 2]>,
    /// Precomputed values at `i / (n - 1)` when the file asks for more than two samples.
    table: Option<Vec<f64>>,
}

impl Function {
    /// A function from control points; `samples > 2` precomputes a table as cpfg does.
    pub fn new(name: impl Into<String>, points: Vec<[f64; 2]>, samples: Option<usize>) -> Self {
        let mut f = Function {
            name: name.into(),
            points,
            table: None,
        };
        if let Some(s) = samples.filter(|&s| s > 2) {
            let table = (0..s).map(|i| f.exact(i as f64 / (s - 1) as f64)).collect();
            f.table = Some(table);
        }
        f
    }

    /// `n` values (at least 2) at uniform x from 0 to 1, in single precision: the tables
    /// width functions and growth profiles are read from.
    pub fn sampled(&self, n: usize) -> Vec<f32> {
        let n = n.max(2);
        (0..n)
            .map(|i| self.value(i as f64 / (n - 1) as f64) as f32)
            .collect()
    }

    /// `func(id, x)`: x is clamped to [0, 1].
    pub fn value(&self, x: f64) -> f64 {
        let x = x.clamp(0.0, 1.0);
        match &self.table {
            Some(t) => {
                let last = t.len() - 1;
                let idx = x * last as f64;
                let i = (idx.floor() as usize).min(last);
                if i == last {
                    t[i]
                } else {
                    let (w1, w2) = ((1.0 - idx) + i as f64, idx - i as f64);
                    w1 * t[i] + w2 * t[i + 1]
                }
            }
            None => self.exact(x),
        }
    }

    /// The value without the table: bisection on the spline parameter.
    pub fn exact(&self, x: f64) -> f64 {
        if self.points.len() < 4 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        // cpfg loops until the probe is within 0.001; a curve that never gets there (its
        // last x below 0.999) would hang cpfg. 200 halvings reach the float limit instead.
        let mut p = [0.0, 0.0];
        for _ in 0..200 {
            let d = (lo + hi) / 2.0;
            p = self.point(d);
            if p[0] > x {
                hi = d;
            } else {
                lo = d;
            }
            if (p[0] - x).abs() <= 0.001 {
                break;
            }
        }
        p[1]
    }

    /// The spline point at parameter d ∈ [0, 1]: clamped uniform cubic B-spline with integer
    /// knots, Cox–de Boor recursion.
    pub fn point(&self, d: f64) -> [f64; 2] {
        let Some(n) = self.points.len().checked_sub(1) else {
            return [0.0, 0.0];
        };
        let u = d * (n as f64 - 2.0);
        // Only the basis functions of the four control points around u are non-zero (and
        // one either side is summed to be safe): each point costs O(1), not O(n).
        let k0 = (u.floor().max(0.0) as usize).saturating_sub(1).min(n);
        let k1 = (k0 + 6).min(n + 1);
        let mut acc = [0.0, 0.0];
        for (k, p) in self.points.iter().enumerate().take(k1).skip(k0) {
            let b = basis(k, 4, u, n);
            acc[0] += p[0] * b;
            acc[1] += p[1] * b;
        }
        acc
    }
}

fn knot(j: usize, n: usize) -> f64 {
    if j < 4 {
        0.0
    } else if j > n {
        n as f64 - 2.0
    } else {
        j as f64 - 3.0
    }
}

fn basis(k: usize, t: usize, u: f64, n: usize) -> f64 {
    if t == 1 {
        return if knot(k, n) <= u && u < knot(k + 1, n) {
            1.0
        } else {
            0.0
        };
    }
    let mut v = 0.0;
    let d1 = knot(k + t - 1, n) - knot(k, n);
    if d1 != 0.0 {
        v += ((u - knot(k, n)) / d1) * basis(k, t - 1, u, n);
    }
    let d2 = knot(k + t, n) - knot(k + 1, n);
    if d2 != 0.0 {
        v += ((knot(k + t, n) - u) / d2) * basis(k + 1, t - 1, u, n);
    }
    v
}

/// Reads a `.func` file. `view_samples` is the `N` of the view file's `function: FILE N`,
/// which only the old `range:` format uses.
pub fn read_function(path: &Path, view_samples: Option<usize>) -> Result<Function, ParseError> {
    parse_function(path, &crate::read_text(path)?, view_samples)
}

/// Parses a `.func` file's text (`path` names it in errors and gives an old-format
/// function its name).
pub fn parse_function(
    path: &Path,
    text: &str,
    view_samples: Option<usize>,
) -> Result<Function, ParseError> {
    let mut r = Reader::new(path, text);
    function_at(&mut r, view_samples)
}

/// Reads a `.fset` function gallery: its functions in file order.
pub fn read_function_set(path: &Path) -> Result<Vec<Function>, ParseError> {
    parse_function_set(path, &crate::read_text(path)?)
}

/// Parses a `.fset` gallery's text (`path` names it in errors).
pub fn parse_function_set(path: &Path, text: &str) -> Result<Vec<Function>, ParseError> {
    let mut r = Reader::new(path, text);
    let head = r.line_or_eof("`funcgalleryver 1 1`")?;
    if head.trim() != "funcgalleryver 1 1" {
        return Err(r.error(format!(
            "expected `funcgalleryver 1 1` on the first line of a function set, found `{}`",
            head.trim()
        )));
    }
    let count: usize = r.keyword_value("items")?;
    (0..count).map(|_| function_at(&mut r, None)).collect()
}

fn function_at(r: &mut Reader, view_samples: Option<usize>) -> Result<Function, ParseError> {
    let head = r.line_or_eof("`fver 1 1` or `range:`")?;
    let head = head.trim().to_string();
    if head.starts_with("range:") {
        let points = parse_points(r)?;
        if let Some(n) = view_samples.filter(|&n| n > MAX_FUNCTION_SAMPLES) {
            return Err(r.error(format!(
                "the view file asks for {n} samples of this function; at most {MAX_FUNCTION_SAMPLES}"
            )));
        }
        return Ok(Function::new(r.stem(), points, view_samples));
    }
    if head != "fver 1 1" {
        return Err(r.error(format!(
            "expected `fver 1 1` or `range:` at the start of a function, found `{head}`"
        )));
    }
    let name: String = r.keyword_value("name")?;
    let samples: usize = r.keyword_value("samples")?;
    if samples > MAX_FUNCTION_SAMPLES {
        return Err(r.error(format!(
            "`samples: {samples}`: a function has at most {MAX_FUNCTION_SAMPLES} samples"
        )));
    }
    // Optional lines before `flip:`: background image (two lines) and markers.
    loop {
        let line = r.peek().unwrap_or_default().trim().to_string();
        if line.starts_with("flip:") {
            r.next_line();
            break;
        } else if line.starts_with('b') {
            r.next_line();
            r.next_line();
        } else if line.starts_with("markers:") {
            let m: usize = r.keyword_value("markers")?;
            r.skip_lines(m, "marker")?;
        } else {
            r.next_line();
            return Err(r.error(format!(
                "expected `flip:` in function `{name}`, found `{line}`"
            )));
        }
    }
    let points = parse_points(r)?;
    Ok(Function::new(name, points, Some(samples)))
}

fn parse_points(r: &mut Reader) -> Result<Vec<[f64; 2]>, ParseError> {
    let n: usize = r.keyword_value("points")?;
    if n < 4 {
        return Err(r.error(format!("a function needs at least 4 points, found {n}")));
    }
    if n > MAX_FUNCTION_POINTS {
        return Err(r.error(format!(
            "a function has at most {MAX_FUNCTION_POINTS} points, not {n}"
        )));
    }
    // Grown as the points are read: the count is not trusted for memory.
    let mut points = Vec::new();
    for _ in 0..n {
        let line = r.line_or_eof("a point `x y`")?;
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() < 2 {
            return Err(r.error(format!(
                "expected a point `x y [multiplicity]`, found `{}`",
                line.trim()
            )));
        }
        let x: f32 = r.number(fields[0])?;
        let y: f32 = r.number(fields[1])?;
        let m: usize = match fields.get(2) {
            Some(m) => r.number::<f64>(m)?.max(1.0) as usize,
            None => 1,
        };
        if m.min(1000) > MAX_FUNCTION_POINTS - points.len() {
            return Err(r.error(format!(
                "the multiplicities add up to more than {MAX_FUNCTION_POINTS} points"
            )));
        }
        points.extend(std::iter::repeat_n([x as f64, y as f64], m.min(1000)));
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear() -> Function {
        let pts = vec![
            [0.0, 0.0],
            [1.0 / 3.0, 1.0 / 3.0],
            [2.0 / 3.0, 2.0 / 3.0],
            [1.0, 1.0],
        ];
        Function::new("lin", pts, None)
    }

    #[test]
    fn collinear_points_give_a_line() {
        let f = linear();
        for x in [0.0, 0.1, 0.5, 0.77, 0.999] {
            assert!((f.value(x) - x).abs() < 0.002, "{x} -> {}", f.value(x));
        }
        // Clamped outside [0, 1].
        assert_eq!(f.value(-3.0), f.value(0.0));
    }

    #[test]
    fn table_interpolates() {
        let pts = linear().points;
        let f = Function::new("t", pts, Some(11));
        assert!((f.value(0.25) - 0.25).abs() < 0.002);
        assert_eq!(f.value(1.0), f.table.as_ref().unwrap()[10]);
    }

    #[test]
    fn the_local_sum_is_the_whole_sum() {
        let pts: Vec<[f64; 2]> = (0..23)
            .map(|i| [i as f64 / 22.0, ((i * 7919) % 13) as f64 / 13.0])
            .collect();
        let f = Function::new("w", pts.clone(), None);
        let n = pts.len() - 1;
        for i in 0..=200 {
            let d = i as f64 / 200.0;
            let u = d * (n as f64 - 2.0);
            let mut whole = [0.0, 0.0];
            for (k, p) in pts.iter().enumerate() {
                let b = basis(k, 4, u, n);
                whole[0] += p[0] * b;
                whole[1] += p[1] * b;
            }
            let local = f.point(d);
            assert!(
                (local[0] - whole[0]).abs() < 1e-12 && (local[1] - whole[1]).abs() < 1e-12,
                "{d}: {local:?} {whole:?}"
            );
        }
        assert_eq!(
            Function::new("none", Vec::new(), None).point(0.5),
            [0.0, 0.0]
        );
    }

    #[test]
    fn counts_are_not_trusted_for_memory_or_time() {
        // Fuzz finding (read_function): `points:12000000000` was allocated before a point
        // was read.
        let crash = include_bytes!("../testdata/fuzz/read_function-59188ad8");
        let e = parse_function(
            Path::new("crash.func"),
            &String::from_utf8_lossy(crash),
            None,
        )
        .unwrap_err();
        assert_eq!(e.line, 5, "{e}");
        assert!(e.message.contains("at most 100000 points"), "{e}");
        let e = parse_function(
            Path::new("a.func"),
            "fver 1 1\nname: A\nsamples: 10000000000\nflip: off\npoints: 4\n0 0\n0.3 0\n0.6 0\n1 0\n",
            None,
        )
        .unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert!(e.message.contains("at most 100000 samples"), "{e}");
        let old = "range: 0.0 1.0\npoints: 4\n0 1\n0.3 1\n0.6 1\n1 1\n";
        let e = parse_function(Path::new("b.func"), old, Some(100_000_000)).unwrap_err();
        assert!(e.message.contains("asks for 100000000 samples"), "{e}");
        let many = format!("range: 0.0 1.0\npoints: 101\n{}", "0 1 1000\n".repeat(101));
        let e = parse_function(Path::new("c.func"), &many, None)
            .map(|f| f.points.len())
            .unwrap_err();
        assert_eq!(e.line, 103, "{e}");
        assert!(e.message.contains("more than 100000 points"), "{e}");
    }

    #[test]
    fn parses_both_formats_and_galleries() {
        let dir = std::env::temp_dir().join(format!("sprig-func-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let new = dir.join("a.func");
        std::fs::write(&new, "fver 1 1\nname: A\nsamples: 10\nflip: off\npoints: 4\n0 0 1\n0.3 0.5 1\n0.6 0.5\n1 1\n").unwrap();
        let f = read_function(&new, None).unwrap();
        assert_eq!((f.name.as_str(), f.points.len()), ("A", 4));
        let old = dir.join("b.func");
        std::fs::write(&old, "range: 0.0 1.0\npoints: 4\n0 1\n0.3 1\n0.6 1\n1 1\n").unwrap();
        let f = read_function(&old, Some(100)).unwrap();
        assert!((f.value(0.4) - 1.0).abs() < 1e-9);
        let set = dir.join("s.fset");
        let item = "fver 1 1\nname: X\nsamples: 3\nflip: off\npoints: 4\n0 0\n0.3 0\n0.6 0\n1 0\n";
        std::fs::write(
            &set,
            format!(
                "funcgalleryver 1 1\nitems: 2\n{item}{}",
                item.replace('X', "Y")
            ),
        )
        .unwrap();
        let fs = read_function_set(&set).unwrap();
        assert_eq!(
            fs.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
            ["X", "Y"]
        );
        let bad = dir.join("c.func");
        std::fs::write(&bad, "fver 1 1\nname: A\nsamples: x\n").unwrap();
        let e = read_function(&bad, None).unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.to_string().contains("c.func:3"), "{e}");
    }
}
