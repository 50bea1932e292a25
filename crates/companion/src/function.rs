//! Function files (vlab tools manual §8.4–8.5, §9.2): functions of one variable drawn with
//! funcedit, as clamped cubic B-splines y(x) over x ∈ [0, 1], evaluated exactly as cpfg does
//! for `func(id, x)`: bisection on the spline parameter until x is within 0.001, optionally
//! through a table of precomputed samples with linear interpolation.

use crate::{ParseError, Reader};
use std::path::Path;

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
        let n = self.points.len() - 1;
        let u = d * (n as f64 - 2.0);
        let mut acc = [0.0, 0.0];
        for (k, p) in self.points.iter().enumerate() {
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
    let text = crate::read_text(path)?;
    let mut r = Reader::new(path, &text);
    parse_function(&mut r, view_samples)
}

/// Reads a `.fset` function gallery: its functions in file order.
pub fn read_function_set(path: &Path) -> Result<Vec<Function>, ParseError> {
    let text = crate::read_text(path)?;
    let mut r = Reader::new(path, &text);
    let head = r.line_or_eof("`funcgalleryver 1 1`")?;
    if head.trim() != "funcgalleryver 1 1" {
        return Err(r.error(format!(
            "expected `funcgalleryver 1 1` on the first line of a function set, found `{}`",
            head.trim()
        )));
    }
    let count: usize = r.keyword_value("items")?;
    (0..count).map(|_| parse_function(&mut r, None)).collect()
}

fn parse_function(r: &mut Reader, view_samples: Option<usize>) -> Result<Function, ParseError> {
    let head = r.line_or_eof("`fver 1 1` or `range:`")?;
    let head = head.trim().to_string();
    if head.starts_with("range:") {
        let points = parse_points(r)?;
        return Ok(Function::new(r.stem(), points, view_samples));
    }
    if head != "fver 1 1" {
        return Err(r.error(format!(
            "expected `fver 1 1` or `range:` at the start of a function, found `{head}`"
        )));
    }
    let name: String = r.keyword_value("name")?;
    let samples: usize = r.keyword_value("samples")?;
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
            for _ in 0..m {
                r.next_line();
            }
        } else {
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
    let mut points = Vec::with_capacity(n);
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
        for _ in 0..m.min(1000) {
            points.push([x as f64, y as f64]);
        }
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
