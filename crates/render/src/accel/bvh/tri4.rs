//! Leaf triangles four at a time: vertex and edges laid out by lane (structure of arrays),
//! so that one Möller–Trumbore test runs on all four in SIMD registers.

use glam::Vec3A;

/// Lanes per block.
pub const LANES: usize = 4;

/// Four triangles: the first vertex and the two edges from it, per axis and lane (144
/// bytes; their primitive ids, read only on a hit, are kept apart). Unused lanes hold NaN,
/// which fails every comparison of the test.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct Tri4 {
    v0: [[f32; LANES]; 3],
    e1: [[f32; LANES]; 3],
    e2: [[f32; LANES]; 3],
}

/// Each lane's hit distance (∞ for none), u and v.
type Lanes = ([f32; LANES], [f32; LANES], [f32; LANES]);

/// The primitive ids of a block's lanes (u32::MAX for unused ones).
pub type Ids4 = [u32; LANES];

/// A hit in a block: lane, distance, barycentrics.
#[derive(Debug, Clone, Copy)]
pub struct LaneHit {
    pub lane: usize,
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

impl Tri4 {
    /// A block of up to four triangles (vertex 0, edge 1, edge 2) with their ids.
    pub fn new(tris: &[([Vec3A; 3], u32)]) -> (Tri4, Ids4) {
        debug_assert!(!tris.is_empty() && tris.len() <= LANES);
        let mut b = Tri4 {
            v0: [[f32::NAN; LANES]; 3],
            e1: [[f32::NAN; LANES]; 3],
            e2: [[f32::NAN; LANES]; 3],
        };
        let mut ids = [u32::MAX; LANES];
        for (k, ([v0, e1, e2], id)) in tris.iter().enumerate() {
            for axis in 0..3 {
                b.v0[axis][k] = v0[axis];
                b.e1[axis][k] = e1[axis];
                b.e2[axis][k] = e2[axis];
            }
            ids[k] = *id;
        }
        (b, ids)
    }

    /// The nearest hit with t in (tmin, tmax), both sides, as `accel::triangle` computes it
    /// lane by lane (the same operations in the same order, so the same results).
    #[inline(always)]
    pub fn intersect(&self, o: &[f32; 3], d: &[f32; 3], tmin: f32, tmax: f32) -> Option<LaneHit> {
        #[cfg(target_arch = "x86_64")]
        let (t, us, vs) = self.lanes_sse(o, d, tmin, tmax);
        #[cfg(not(target_arch = "x86_64"))]
        let (t, us, vs) = self.lanes(o, d, tmin, tmax);
        // Most blocks are missed: one mask test, then the nearest lane among the hits.
        let mut mask = 0u32;
        for (k, t) in t.iter().enumerate() {
            mask |= ((*t < tmax) as u32) << k;
        }
        if mask == 0 {
            return None;
        }
        let mut lane = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        while mask != 0 {
            let k = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if t[k] < t[lane] {
                lane = k;
            }
        }
        Some(LaneHit {
            lane,
            t: t[lane],
            u: us[lane],
            v: vs[lane],
        })
    }

    /// Each lane's distance (∞ where missed), u and v: Möller–Trumbore lane by lane.
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    #[inline(always)]
    fn lanes(&self, o: &[f32; 3], d: &[f32; 3], tmin: f32, tmax: f32) -> Lanes {
        let mut t = [f32::INFINITY; LANES];
        let mut us = [0.0; LANES];
        let mut vs = [0.0; LANES];
        for k in 0..LANES {
            let (e1, e2) = (
                [self.e1[0][k], self.e1[1][k], self.e1[2][k]],
                [self.e2[0][k], self.e2[1][k], self.e2[2][k]],
            );
            let p = cross(d, &e2);
            let det = dot(&e1, &p);
            let inv = 1.0 / det;
            let s = [
                o[0] - self.v0[0][k],
                o[1] - self.v0[1][k],
                o[2] - self.v0[2][k],
            ];
            let u = dot(&s, &p) * inv;
            let q = cross(&s, &e1);
            let v = dot(d, &q) * inv;
            let tt = dot(&e2, &q) * inv;
            let ok = det.abs() >= 1e-20
                && (0.0..=1.0).contains(&u)
                && v >= 0.0
                && u + v <= 1.0
                && tt > tmin
                && tt < tmax;
            t[k] = if ok { tt } else { f32::INFINITY };
            us[k] = u;
            vs[k] = v;
        }
        (t, us, vs)
    }

    /// [`Self::lanes`] in SSE registers (every x86-64 processor has SSE2), the same
    /// operations in the same order: written out, as the compiler's vectorization of
    /// `lanes` took about 110 instructions a block against 75 here.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn lanes_sse(&self, o: &[f32; 3], d: &[f32; 3], tmin: f32, tmax: f32) -> Lanes {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; every load reads the four floats of one of the
        // block's 16-byte aligned rows (`repr(C, align(16))`), every store four floats.
        unsafe {
            let ld = |r: &[f32; LANES]| _mm_load_ps(r.as_ptr());
            let row = |m: &[[f32; LANES]; 3]| (ld(&m[0]), ld(&m[1]), ld(&m[2]));
            let (mul, sub, add) = (
                |a, b| _mm_mul_ps(a, b),
                |a, b| _mm_sub_ps(a, b),
                |a, b| _mm_add_ps(a, b),
            );
            let cross = |(a0, a1, a2): (__m128, __m128, __m128),
                         (b0, b1, b2): (__m128, __m128, __m128)| {
                (
                    sub(mul(a1, b2), mul(a2, b1)),
                    sub(mul(a2, b0), mul(a0, b2)),
                    sub(mul(a0, b1), mul(a1, b0)),
                )
            };
            let dot = |(a0, a1, a2): (__m128, __m128, __m128),
                       (b0, b1, b2): (__m128, __m128, __m128)| {
                add(add(mul(a0, b0), mul(a1, b1)), mul(a2, b2))
            };
            let (v0, e1, e2) = (row(&self.v0), row(&self.e1), row(&self.e2));
            let dir = (_mm_set1_ps(d[0]), _mm_set1_ps(d[1]), _mm_set1_ps(d[2]));
            let p = cross(dir, e2);
            let det = dot(e1, p);
            let inv = _mm_div_ps(_mm_set1_ps(1.0), det);
            let s = (
                sub(_mm_set1_ps(o[0]), v0.0),
                sub(_mm_set1_ps(o[1]), v0.1),
                sub(_mm_set1_ps(o[2]), v0.2),
            );
            let u = mul(dot(s, p), inv);
            let q = cross(s, e1);
            let v = mul(dot(dir, q), inv);
            let tt = mul(dot(e2, q), inv);
            let (zero, one) = (_mm_setzero_ps(), _mm_set1_ps(1.0));
            let abs = _mm_andnot_ps(_mm_set1_ps(-0.0), det);
            let ok = _mm_and_ps(
                _mm_and_ps(
                    _mm_and_ps(_mm_cmpge_ps(abs, _mm_set1_ps(1e-20)), _mm_cmpge_ps(u, zero)),
                    _mm_and_ps(_mm_cmple_ps(u, one), _mm_cmpge_ps(v, zero)),
                ),
                _mm_and_ps(
                    _mm_cmple_ps(add(u, v), one),
                    _mm_and_ps(
                        _mm_cmpgt_ps(tt, _mm_set1_ps(tmin)),
                        _mm_cmplt_ps(tt, _mm_set1_ps(tmax)),
                    ),
                ),
            );
            let t = _mm_or_ps(
                _mm_and_ps(ok, tt),
                _mm_andnot_ps(ok, _mm_set1_ps(f32::INFINITY)),
            );
            let mut out = ([0f32; LANES], [0f32; LANES], [0f32; LANES]);
            _mm_storeu_ps(out.0.as_mut_ptr(), t);
            _mm_storeu_ps(out.1.as_mut_ptr(), u);
            _mm_storeu_ps(out.2.as_mut_ptr(), v);
            out
        }
    }

    /// Every lane's hit with t in (tmin, tmax).
    pub fn intersect_all(
        &self,
        o: &[f32; 3],
        d: &[f32; 3],
        tmin: f32,
        tmax: f32,
        visit: &mut impl FnMut(LaneHit),
    ) {
        for lane in 0..LANES {
            if self.v0[0][lane].is_nan() {
                continue;
            }
            let mut one = *self;
            for other in (0..LANES).filter(|&k| k != lane) {
                for axis in 0..3 {
                    one.v0[axis][other] = f32::NAN;
                }
            }
            if let Some(h) = one.intersect(o, d, tmin, tmax) {
                visit(h);
            }
        }
    }
}

#[inline(always)]
fn cross(a: &[f32; 3], b: &[f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE form gives the lane-by-lane form's numbers bit for bit (grazing rays,
    /// degenerate and empty lanes included), so every processor traces alike.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse_lanes_equal_scalar_lanes() {
        let r = |i: u32| (crate::sampler::hash(i) as f32 / u32::MAX as f32) * 4.0 - 2.0;
        let v = |i: u32| Vec3A::new(r(3 * i), r(3 * i + 1), r(3 * i + 2));
        let mut checked = 0;
        for k in 0..4000u32 {
            let tris: Vec<([Vec3A; 3], u32)> = (0..1 + k % 4)
                .map(|j| {
                    let i = 16 * k + 4 * j;
                    // Every seventh triangle degenerate (its edges parallel).
                    let e2 = if i % 7 == 0 { v(i + 1) * 2.0 } else { v(i + 2) };
                    ([v(i), v(i + 1), e2], j)
                })
                .collect();
            let (b, _) = Tri4::new(&tris);
            let o = v(100_000 + k).to_array();
            let d = (v(200_000 + k) - v(100_000 + k)).to_array();
            for (tmin, tmax) in [(0.0, f32::INFINITY), (0.1, 0.7)] {
                let bits = |(t, u, w): Lanes| {
                    (
                        t.map(f32::to_bits),
                        u.map(f32::to_bits),
                        w.map(f32::to_bits),
                    )
                };
                let (a, c) = (b.lanes(&o, &d, tmin, tmax), b.lanes_sse(&o, &d, tmin, tmax));
                assert_eq!(bits(a), bits(c), "block {k}");
                checked += a.0.iter().filter(|t| t.is_finite()).count();
            }
        }
        assert!(checked > 200, "too few hits to compare: {checked}");
    }

    #[test]
    fn the_nearest_lane_answers_and_empty_lanes_never_do() {
        let tri = |z: f32| {
            [
                Vec3A::new(-1.0, -1.0, z),
                Vec3A::new(2.0, 0.0, 0.0),
                Vec3A::new(1.0, 2.0, 0.0),
            ]
        };
        let (b, ids) = Tri4::new(&[(tri(3.0), 10), (tri(1.0), 11), (tri(2.0), 12)]);
        let h = b
            .intersect(&[0.0, 0.0, -1.0], &[0.0, 0.0, 1.0], 0.0, f32::INFINITY)
            .unwrap();
        assert_eq!((h.lane, ids[h.lane]), (1, 11));
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!((h.u - 0.25).abs() < 1e-6 && (h.v - 0.5).abs() < 1e-6);
        // Behind the segment's end: nothing.
        assert!(
            b.intersect(&[0.0, 0.0, -1.0], &[0.0, 0.0, 1.0], 0.0, 1.5)
                .is_none()
        );
        let mut all = Vec::new();
        b.intersect_all(&[0.0, 0.0, -1.0], &[0.0, 0.0, 1.0], 0.0, 10.0, &mut |h| {
            all.push(ids[h.lane])
        });
        assert_eq!(all, vec![10, 11, 12]);
    }
}
