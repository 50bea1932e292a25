//! The random number generators of cpfg, reproduced bit for bit: POSIX `drand48`/`erand48`,
//! a 48-bit linear congruential generator. Stochastic models then derive exactly the strings
//! cpfg derives (see `cpfg-conformance/README.md`).

const A: u64 = 0x5_DEEC_E66D;
const C: u64 = 0xB;
const MASK: u64 = (1 << 48) - 1;

/// The state of one `erand48` sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rand48 {
    state: u64,
}

impl Rand48 {
    /// The state given as three 16-bit words, low word first (`seed48`, `erand48`'s `xsubi`).
    pub fn from_words(words: [u16; 3]) -> Self {
        Rand48 {
            state: u64::from(words[0]) | u64::from(words[1]) << 16 | u64::from(words[2]) << 32,
        }
    }

    /// The state `srand48(seed)` makes: the seed in the high 32 bits, `0x330E` below.
    pub fn from_srand48(seed: u32) -> Self {
        Rand48 {
            state: u64::from(seed) << 16 | 0x330E,
        }
    }

    /// cpfg's generator for stochastic productions: `seed48({seed, 0, 155})`.
    pub fn for_productions(seed: i64) -> Self {
        Self::from_words([seed as u16, 0, 155])
    }

    /// cpfg's generator for `ran`, `nran`, `bran`, `biran` before any `srand`.
    pub fn for_functions() -> Self {
        Self::from_words([0x330E, 0, 0])
    }

    /// The state after `srand(s)` in an L-system (`s` converted to an integer first).
    pub fn for_functions_seeded(seed: i64) -> Self {
        Self::from_words([0x330E, seed as u16, (seed >> 16) as u16])
    }

    /// The next number, uniform in [0, 1): exactly `erand48`.
    pub fn next_f64(&mut self) -> f64 {
        self.state = (A.wrapping_mul(self.state).wrapping_add(C)) & MASK;
        self.state as f64 / (1u64 << 48) as f64
    }

    pub fn words(&self) -> [u16; 3] {
        [
            self.state as u16,
            (self.state >> 16) as u16,
            (self.state >> 32) as u16,
        ]
    }
}

#[cfg(test)]
// The expected values are glibc's output printed with %.17g.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    #[test]
    fn matches_glibc_drand48_after_srand48() {
        // Values printed by glibc's drand48 with %.17g.
        let mut r = Rand48::from_srand48(1);
        let v: Vec<f64> = (0..3).map(|_| r.next_f64()).collect();
        assert_eq!(
            v,
            [
                0.041630344771878214,
                0.45449244472862915,
                0.8348172181669149
            ]
        );
        let mut r = Rand48::for_productions(7);
        assert_eq!(r.next_f64(), 0.51623681054936554);
        let mut r = Rand48::for_functions();
        assert_eq!(
            [r.next_f64(), r.next_f64()],
            [0.17082803610628972, 0.74990198048496381]
        );
    }

    #[test]
    fn srand_words_match_the_documented_layout() {
        let r = Rand48::for_functions_seeded(0x0012_3456);
        assert_eq!(r.words(), [0x330E, 0x3456, 0x0012]);
        assert_eq!(r, Rand48::from_srand48(0x0012_3456));
        assert_eq!(Rand48::for_productions(7).words(), [7, 0, 155]);
    }
}
