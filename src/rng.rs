//! The one random generator of the crate: SplitMix64 (Steele, Lea and Flood 2014; the
//! reference C code is Vigna's `splitmix64.c`). Small, fixed and portable: the bytes of a
//! golden vector set and the samples of a sweep must not change when a dependency does, so
//! the generator is ours and its output is pinned by a test.
//!
//! ```
//! use glint::rng::SplitMix64;
//! // the published reference outputs of SplitMix64 for seed 1234567
//! let mut g = SplitMix64::new(1234567);
//! let want = [6457827717110365317, 3203168211198807973, 9817491932198370423];
//! assert_eq!([g.next_u64(), g.next_u64(), g.next_u64()], want);
//! // below: the high 64 bits of next · bound
//! let mut g = SplitMix64::new(1234567);
//! assert_eq!(g.below(10), ((6457827717110365317u128 * 10) >> 64) as u64);
//! assert_eq!(g.below(1 << 40), 3203168211198807973 >> 24);
//! ```

/// SplitMix64: a 64-bit state advanced by the golden-ratio increment, each output a
/// bijective mix of the state.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed (the seed is the initial state, as in the reference code).
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in `0..bound` (multiply-shift; `bound` ≥ 1).
    pub fn below(&mut self, bound: u64) -> u64 {
        ((self.next_u64() as u128 * bound as u128) >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    /// The first five outputs for seed 1234567, computed with the reference C code
    /// (Vigna, `splitmix64.c`):
    ///
    /// ```c
    /// uint64_t x; /* = 1234567 */
    /// uint64_t next(void) {
    ///     uint64_t z = (x += 0x9e3779b97f4a7c15);
    ///     z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9;
    ///     z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
    ///     return z ^ (z >> 31);
    /// }
    /// ```
    #[test]
    fn matches_the_reference_outputs() {
        let mut g = SplitMix64::new(1234567);
        let got: Vec<u64> = (0..5).map(|_| g.next_u64()).collect();
        assert_eq!(
            got,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423,
                4593380528125082431,
                16408922859458223821
            ]
        );
    }

    #[test]
    fn below_stays_below_its_bound() {
        let mut g = SplitMix64::new(42);
        for bound in [1u64, 2, 3, 10, 1 << 33, u64::MAX] {
            for _ in 0..100 {
                assert!(g.below(bound) < bound);
            }
        }
    }
}
