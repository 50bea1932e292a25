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
