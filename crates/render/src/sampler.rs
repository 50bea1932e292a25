//! Sample numbers: Owen-scrambled Sobol points (Burley 2020, `sobol_burley`), four
//! dimensions at a time, decorrelated between pixels by a hashed seed. A pixel's n-th
//! sample depends only on (pixel, n, seed), so images do not depend on the thread count.

use sobol_burley::parts::{
    Int4, hash as sobol_hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev, sobol_int4_rev,
};

/// The numbers of one sample of one pixel.
#[derive(Debug, Clone, Copy)]
pub struct PixelSampler {
    index: u32,
    seed: u32,
    set: u32,
    /// The sample index shuffled by the seed of the current round of sets (what
    /// `sobol_burley::sample_4d` computes anew on every call: a path asks for 16 or more
    /// sets of one index and seed).
    shuffled: u32,
}

/// A 32-bit integer hash (Wellons' lowbias32).
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The Sobol sequence has 2^16 points; later samples use fresh scrambles.
const MAX_INDEX: u32 = 1 << 16;
/// Four-dimensional sets in one scramble (256 dimensions).
const SETS: u32 = 64;

impl PixelSampler {
    pub fn new(pixel: u32, sample: u32, seed: u32) -> PixelSampler {
        let round = sample / MAX_INDEX;
        let index = sample % MAX_INDEX;
        let seed = hash(pixel ^ hash(seed.wrapping_add(round.wrapping_mul(0x9e37_79b9))));
        PixelSampler {
            index,
            seed,
            set: 0,
            shuffled: shuffle(index, seed),
        }
    }

    /// The numbers of branch `k` of a path split at a surface: the same sample, with
    /// its own scramble from here on.
    pub fn branch(&self, k: u32) -> PixelSampler {
        let seed = hash(self.seed ^ hash(k.wrapping_mul(0x85eb_ca6b)));
        PixelSampler {
            seed,
            shuffled: shuffle(self.index, seed.wrapping_add(self.set / SETS)),
            ..*self
        }
    }

    /// The next four dimensions: `sobol_burley::sample_4d(index, set % SETS, seed + set /
    /// SETS)`, with the shuffled index kept from the previous call.
    pub fn next4(&mut self) -> [f32; 4] {
        let (dims, round) = (self.set % SETS, self.set / SETS);
        let seed = self.seed.wrapping_add(round);
        if dims == 0 && round > 0 {
            self.shuffled = shuffle(self.index, seed);
        }
        self.set += 1;
        #[cfg(target_arch = "x86_64")]
        if dims + 1 < SETS && std::is_x86_feature_detected!("avx2") {
            // Eight lanes cost what four do: the second set is thrown away.
            // SAFETY: AVX2 was detected on this processor just above.
            let v = unsafe { avx2::sample8(self.shuffled, seed, dims) };
            return [v[0], v[1], v[2], v[3]];
        }
        scramble4(sobol_int4_rev(self.shuffled, dims), seed, dims)
    }

    /// The next eight dimensions: what two calls of [`Self::next4`] give, the two sets
    /// scrambled together in eight lanes where the processor has AVX2 (SSE2 has no
    /// 32-bit multiply: the four-lane scramble emulates it).
    pub fn next8(&mut self) -> [f32; 8] {
        let (dims, round) = (self.set % SETS, self.set / SETS);
        if dims + 1 >= SETS || (dims == 0 && round > 0) {
            // The two sets would straddle a round, or this one starts a new round.
            let (a, b) = (self.next4(), self.next4());
            return [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]];
        }
        self.set += 2;
        let seed = self.seed.wrapping_add(round);
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected on this processor just above.
            return unsafe { avx2::sample8(self.shuffled, seed, dims) };
        }
        let a = sobol_int4_rev(self.shuffled, dims);
        let b = sobol_int4_rev(self.shuffled, dims + 1);
        let (a, b) = (scramble4(a, seed, dims), scramble4(b, seed, dims + 1));
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }
}

/// Owen-scrambles one set's Sobol numbers (bits reversed) and makes them floats in [0, 1),
/// as `sobol_burley::sample_4d` does.
fn scramble4(sobol: Int4, seed: u32, dims: u32) -> [f32; 4] {
    // The multiply on `seed` keeps it from cancelling with `dims` (as `sample_4d`).
    let scramble = Int4::from([seed.wrapping_mul(0x9c8f_2d3b); 4])
        ^ Int4::from([dims; 4])
        ^ Int4::from(LANE_KEYS);
    owen_scramble_int4_rev(sobol, hash_int4(scramble))
        .reverse_bits()
        .to_f32_norm()
}

/// Per-lane constants of `sobol_burley`'s scramble.
const LANE_KEYS: [u32; 4] = [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8];

const _: () = assert!(SETS == sobol_burley::NUM_DIMENSION_SETS_4D);

/// Rows of the Sobol direction numbers (bits reversed) by dimension.
#[cfg(target_arch = "x86_64")]
type Row = [u32; 4 * SETS as usize];

/// The Sobol numbers of the index's top 16 bits, a nibble at a time: `[j][n]` holds, in
/// each of the 256 dimensions, what nibble `j` (from the top) of value `n` alone gives,
/// the direction numbers of its bits XORed. Four loads make a point where one load per
/// set bit took up to sixteen, each waiting on the last (the loop ran 4 % of a canopy
/// render). Two sets side by side are one 32-byte load. From `sobol_burley`'s direction
/// numbers (its own table is private).
#[cfg(target_arch = "x86_64")]
fn nibble_directions() -> &'static [[Row; 16]; 4] {
    static TABLE: std::sync::OnceLock<Box<[[Row; 16]; 4]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new([[[0; 4 * SETS as usize]; 16]; 4]);
        for (j, rows) in t.iter_mut().enumerate() {
            for (n, row) in rows.iter_mut().enumerate() {
                let bits = (n as u32) << (28 - 4 * j);
                for (dim, v) in row.iter_mut().enumerate() {
                    *v = sobol_burley::parts::sobol_rev(bits, dim as u32);
                }
            }
        }
        t
    })
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{LANE_KEYS, nibble_directions};
    use std::arch::x86_64::*;

    /// Sets `dims` and `dims + 1` of the shuffled index in eight lanes: the Sobol numbers
    /// from [`directions`], then [`super::scramble4`]'s hash and Owen scramble (Burley
    /// 2020, Practical Hash-based Owen Scrambling), bits reversed by byte shuffles.
    #[target_feature(enable = "avx2")]
    pub fn sample8(shuffled: u32, seed: u32, dims: u32) -> [f32; 8] {
        let set1 = |x: u32| _mm256_set1_epi32(x as i32);
        let mul = |x: __m256i, k: u32| _mm256_mullo_epi32(x, set1(k));
        let table = nibble_directions();
        let at = 4 * dims as usize;
        let mut sobol = _mm256_setzero_si256();
        // Only the top 16 bits of the reversed index count (2^16 points).
        for (j, rows) in table.iter().enumerate() {
            let v = &rows[(shuffled >> (28 - 4 * j) & 0xf) as usize][at..at + 8];
            // SAFETY: `v` holds eight u32 (the slice above would have panicked otherwise).
            sobol = _mm256_xor_si256(sobol, unsafe { _mm256_loadu_si256(v.as_ptr().cast()) });
        }
        let keys = [
            LANE_KEYS[0],
            LANE_KEYS[1],
            LANE_KEYS[2],
            LANE_KEYS[3],
            LANE_KEYS[0],
            LANE_KEYS[1],
            LANE_KEYS[2],
            LANE_KEYS[3],
        ];
        // SAFETY: `keys` holds eight u32; unaligned loads are allowed.
        let keys = unsafe { _mm256_loadu_si256(keys.as_ptr().cast()) };
        let d = _mm256_setr_epi32(
            dims as i32,
            dims as i32,
            dims as i32,
            dims as i32,
            dims as i32 + 1,
            dims as i32 + 1,
            dims as i32 + 1,
            dims as i32 + 1,
        );
        // hash_int4 of the scramble.
        let mut h = _mm256_xor_si256(set1(seed.wrapping_mul(0x9c8f_2d3b)), d);
        h = _mm256_xor_si256(h, keys);
        h = _mm256_xor_si256(h, set1(0xe6fe_3beb));
        h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 16));
        h = mul(h, 0x7feb_352d);
        h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 15));
        h = mul(h, 0x846c_a68b);
        h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 16));
        // owen_scramble_int4_rev.
        let mut n = _mm256_xor_si256(sobol, mul(sobol, 0x3d20_adea));
        n = _mm256_add_epi32(n, h);
        n = _mm256_mullo_epi32(n, _mm256_or_si256(_mm256_srli_epi32(h, 16), set1(1)));
        n = _mm256_xor_si256(n, mul(n, 0x0552_6c56));
        n = _mm256_xor_si256(n, mul(n, 0x53a2_2864));
        // Reverse the bits of each lane: bytes in reverse order, then each byte's bits
        // through a table of reversed nibbles.
        let bytes = _mm256_setr_epi8(
            3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10,
            9, 8, 15, 14, 13, 12,
        );
        n = _mm256_shuffle_epi8(n, bytes);
        let nibbles = _mm256_setr_epi8(
            0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf, 0x0,
            0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf,
        );
        let low = _mm256_and_si256(n, _mm256_set1_epi8(0x0f));
        let high = _mm256_and_si256(_mm256_srli_epi16(n, 4), _mm256_set1_epi8(0x0f));
        n = _mm256_or_si256(
            _mm256_slli_epi16(_mm256_shuffle_epi8(nibbles, low), 4),
            _mm256_shuffle_epi8(nibbles, high),
        );
        // u32_to_f32_norm: the top 23 bits as a mantissa of [1, 2), minus one.
        let f = _mm256_or_si256(_mm256_srli_epi32(n, 9), set1(0x3f80_0000));
        let f = _mm256_sub_ps(_mm256_castsi256_ps(f), _mm256_set1_ps(1.0));
        let mut out = [0.0f32; 8];
        // SAFETY: `out` has room for eight floats; unaligned stores are allowed.
        unsafe { _mm256_storeu_ps(out.as_mut_ptr(), f) };
        out
    }
}

/// The index shuffled by the seed: a statistically independent Sobol sequence per seed.
fn shuffle(index: u32, seed: u32) -> u32 {
    owen_scramble_rev(index.reverse_bits(), sobol_hash(seed ^ 0x79c6_8e4a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next4_gives_what_sample_4d_gives() {
        for (pixel, sample, seed) in [(0, 0, 0), (7, 3, 1), (123_456, 70_000, 9), (5, 1, 2)] {
            let mut s = PixelSampler::new(pixel, sample, seed);
            let mut b = s.branch(3);
            for set in 0..(2 * SETS + 5) {
                let (dims, round) = (set % SETS, set / SETS);
                let want = sobol_burley::sample_4d(s.index, dims, s.seed.wrapping_add(round));
                assert_eq!(s.next4(), want, "set {set}");
                let want = sobol_burley::sample_4d(b.index, dims, b.seed.wrapping_add(round));
                assert_eq!(b.next4(), want, "branch, set {set}");
            }
            // Eight at a time, through both paths, from every set (rounds straddled too).
            for start in 0..(2 * SETS + 3) {
                let mut one = PixelSampler::new(pixel, sample, seed);
                for _ in 0..start {
                    one.next4();
                }
                let (base, mut eight) = (one, one);
                let (a, b) = (one.next4(), one.next4());
                let want = [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]];
                assert_eq!(eight.next8(), want, "set {start}");
                assert_eq!(eight.next4(), one.next4(), "after next8, set {start}");
                let dims = start % SETS;
                let seed = base.seed.wrapping_add(start / SETS);
                // The portable lanes, where `next8` takes them (its `shuffled` current).
                if dims + 1 < SETS && !(dims == 0 && start >= SETS) {
                    let (a, b) = (
                        scramble4(sobol_int4_rev(base.shuffled, dims), seed, dims),
                        scramble4(sobol_int4_rev(base.shuffled, dims + 1), seed, dims + 1),
                    );
                    assert_eq!(&want[..4], &a[..], "portable, set {start}");
                    assert_eq!(&want[4..], &b[..], "portable, set {start}");
                }
            }
            // A branch taken part-way through a round.
            let b = s.branch(1);
            let mut c = b;
            let want =
                sobol_burley::sample_4d(b.index, b.set % SETS, b.seed.wrapping_add(b.set / SETS));
            assert_eq!(c.next4(), want);
        }
    }

    #[test]
    fn stratified_and_decorrelated() {
        // The first 16 samples of a pixel fall one in each cell of a 4×4 grid.
        let mut cells = [0; 16];
        for i in 0..16 {
            let [x, y, _, _] = PixelSampler::new(7, i, 1).next4();
            cells[(x * 4.0) as usize * 4 + (y * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        // Neighbouring pixels get different points; the same inputs the same ones.
        assert_ne!(
            PixelSampler::new(7, 0, 1).next4(),
            PixelSampler::new(8, 0, 1).next4()
        );
        assert_eq!(
            PixelSampler::new(7, 3, 1).next4(),
            PixelSampler::new(7, 3, 1).next4()
        );
        assert_ne!(
            PixelSampler::new(7, 3, 1).next4(),
            PixelSampler::new(7, 3, 2).next4()
        );
    }
}
