//! The exact references at an input code, and a fast enclosure of them.
//!
//! Exact: `cs_16 = B^16 / 2^(16(F+4))` with `B = 16·2^F − n·(2^F − k)` (0 where `B ≤ 0`) and
//! `x^n = k^n / 2^(F·n)`, as [`Dyadic`]s (big integers by exponentiation by squaring).
//!
//! Fast: the same powers with 128-bit mantissas, every product rounded down for a lower
//! bound and up for an upper bound ([`Enclosure`]). After at most 20 products the two bounds
//! are within about 20·2^−127 relative of each other, so comparisons with ½ and 1 LSB are
//! decided unless the error lies within about 2^−60 LSB of them; only then does a check fall
//! back to the big integers.

use super::Dyadic;
use num_bigint::BigInt;

/// Which reference an error is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reference {
    /// `cs_16(x, n) = max(0, 1 − (n/16)(1 − x))^16`.
    Cs16,
    /// `cos^n θ = x^n`.
    CosN,
}

impl Reference {
    /// `cs16` or `cos_n`.
    pub fn name(self) -> &'static str {
        match self {
            Reference::Cs16 => "cs16",
            Reference::CosN => "cos_n",
        }
    }
}

fn check_args(k: u64, f_in: u32, n: u16) {
    assert!(
        (1..=63).contains(&f_in) && k <= 1u64 << f_in && n >= 1,
        "exact reference: x code {k} out of range for UQ1.{f_in}, or n = {n} < 1"
    );
}

/// The clamp's base as an integer: `B = 16·2^F − n·(2^F − k)`, so that the base is
/// `B / 2^(F+4)`.
///
/// ```
/// // n = 16: the base is x itself
/// assert_eq!(glint::exact::cs16_base(3, 4, 16), 3 * 16);
/// ```
pub fn cs16_base(k: u64, f_in: u32, n: u16) -> i128 {
    check_args(k, f_in, n);
    let one = 1i128 << f_in;
    16 * one - n as i128 * (one - k as i128)
}

/// Exact `cs_16(k / 2^F, n)`.
///
/// ```
/// use glint::exact::{cs16, Dyadic};
/// // x = 1/2, n = 16: (1/2)^16
/// assert_eq!(cs16(8, 4, 16), Dyadic::new(1.into(), -16));
/// // past the clamp edge: 0
/// assert!(cs16(0, 4, 32).is_zero());
/// ```
pub fn cs16(k: u64, f_in: u32, n: u16) -> Dyadic {
    let b = cs16_base(k, f_in, n);
    if b <= 0 {
        return Dyadic::zero();
    }
    Dyadic::new(BigInt::from(b).pow(16), -16 * (f_in as i64 + 4))
}

/// Exact `(k / 2^F)^n`.
///
/// ```
/// use glint::exact::{cos_n, Dyadic};
/// assert_eq!(cos_n(3, 2, 16), Dyadic::new(3u64.pow(16).into(), -32));
/// assert_eq!(cos_n(4, 2, 500), Dyadic::int(1));
/// ```
pub fn cos_n(k: u64, f_in: u32, n: u16) -> Dyadic {
    check_args(k, f_in, n);
    if k == 0 {
        return Dyadic::zero();
    }
    let t = k.trailing_zeros();
    let odd = BigInt::from(k >> t);
    Dyadic::new(odd.pow(u32::from(n)), (t as i64 - f_in as i64) * n as i64)
}

/// The exact reference `which` at code `k`.
pub fn reference(which: Reference, k: u64, f_in: u32, n: u16) -> Dyadic {
    match which {
        Reference::Cs16 => cs16(k, f_in, n),
        Reference::CosN => cos_n(k, f_in, n),
    }
}

/// A positive float with a 128-bit mantissa: `m · 2^e`, `m` in `[2^127, 2^128)` (or 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Fp {
    m: u128,
    e: i64,
}

/// The full 256-bit product (high, low).
#[inline(always)]
fn mul256(a: u128, b: u128) -> (u128, u128) {
    const M: u128 = u64::MAX as u128;
    let (a0, a1, b0, b1) = (a & M, a >> 64, b & M, b >> 64);
    let (p00, p01, p10, p11) = (a0 * b0, a0 * b1, a1 * b0, a1 * b1);
    let mid = (p00 >> 64) + (p01 & M) + (p10 & M);
    let lo = (p00 & M) | (mid << 64);
    let hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
    (hi, lo)
}

impl Fp {
    pub(super) const ZERO: Fp = Fp { m: 0, e: 0 };

    /// `v · 2^e`, exactly.
    #[inline(always)]
    pub(super) fn new(v: u128, e: i64) -> Fp {
        if v == 0 {
            return Fp::ZERO;
        }
        let lz = v.leading_zeros();
        Fp {
            m: v << lz,
            e: e - lz as i64,
        }
    }

    /// The product rounded down (`up = false`) or up.
    #[inline(always)]
    pub(super) fn mul(self, o: Fp, up: bool) -> Fp {
        if self.m == 0 || o.m == 0 {
            return Fp::ZERO;
        }
        let (hi, lo) = mul256(self.m, o.m);
        let (mut m, dropped, mut e) = if hi >> 127 == 1 {
            (hi, lo != 0, self.e + o.e + 128)
        } else {
            ((hi << 1) | (lo >> 127), lo << 1 != 0, self.e + o.e + 127)
        };
        if up && dropped {
            m = m.wrapping_add(1);
            if m == 0 {
                m = 1 << 127;
                e += 1;
            }
        }
        Fp { m, e }
    }

    /// `self^n` rounded down or up (square and multiply; every operand is positive, so
    /// rounding each product in one direction bounds the power in that direction).
    #[inline(always)]
    pub(super) fn pow(self, mut n: u16, up: bool) -> Fp {
        let mut acc: Option<Fp> = None;
        let mut b = self;
        loop {
            if n & 1 == 1 {
                acc = Some(match acc {
                    None => b,
                    Some(a) => a.mul(b, up),
                });
            }
            n >>= 1;
            if n == 0 {
                break;
            }
            b = b.mul(b, up);
        }
        acc.unwrap_or(Fp::new(1, 0))
    }

    /// ⌊log2⌋ (the value is 0 only when `m = 0`).
    pub(super) fn ilog2(self) -> i64 {
        127 + self.e
    }

    pub(super) fn is_zero(self) -> bool {
        self.m == 0
    }

    /// `self · 2^k`.
    pub(super) fn shl(self, k: i64) -> Fp {
        if self.m == 0 {
            self
        } else {
            Fp {
                m: self.m,
                e: self.e + k,
            }
        }
    }

    /// The nearest f64 (ties to even; subnormals and ±∞ included).
    pub(super) fn to_f64(self) -> f64 {
        if self.m == 0 {
            return 0.0;
        }
        let top = self.ilog2();
        if top > 1023 {
            return f64::INFINITY;
        }
        let unit = (top - 52).max(-1074);
        let shift = unit - self.e; // ≥ 75: the mantissa has 128 bits
        if shift >= 129 {
            // below half the smallest subnormal (or exactly half: the tie goes to 0)
            return 0.0;
        }
        let (q, rem) = if shift == 128 {
            (0u128, self.m)
        } else {
            (self.m >> shift, self.m & ((1u128 << shift) - 1))
        };
        let half = 1u128 << (shift - 1);
        let q = q + (rem > half || (rem == half && q & 1 == 1)) as u128;
        super::dyadic::ldexp(q as f64, unit)
    }

    /// `⌊self · 2^g⌋` (`up = false`) or `⌈self · 2^g⌉`; `None` if it reaches 2^127.
    #[inline(always)]
    pub(super) fn to_fixed(self, g: u32, up: bool) -> Option<u128> {
        if self.m == 0 {
            return Some(0);
        }
        let r = -(self.e + g as i64);
        if r <= 0 {
            return None;
        }
        if r >= 128 {
            return Some(up as u128);
        }
        let q = self.m >> r;
        let rem = self.m & ((1u128 << r) - 1);
        Some(q + (up && rem != 0) as u128)
    }
}

/// The 128-bit bounds [`super::check`] starts from: `lo ≤ exact ≤ hi`, each a 128-bit
/// mantissa times a power of two, within about 2^−122 relative of each other.
///
/// ```
/// use glint::exact::{cos_n, enclosure, Reference};
/// let (lo, hi) = enclosure(Reference::CosN, 12345, 16, 1024);
/// let e = cos_n(12345, 16, 1024);
/// assert!(lo <= e && e <= hi);
/// ```
pub fn enclosure(which: Reference, k: u64, f_in: u32, n: u16) -> (Dyadic, Dyadic) {
    let (lo, hi) = enclose(which, k, f_in, n);
    let d = |v: Fp| Dyadic::new(BigInt::from(v.m), v.e);
    (d(lo), d(hi))
}

/// Lower and upper bounds of a reference at a code: `lo ≤ exact ≤ hi`.
pub(super) fn enclose(which: Reference, k: u64, f_in: u32, n: u16) -> (Fp, Fp) {
    match which {
        Reference::Cs16 => {
            let b = cs16_base(k, f_in, n);
            if b <= 0 {
                return (Fp::ZERO, Fp::ZERO);
            }
            let base = Fp::new(b as u128, -(f_in as i64 + 4));
            let sq = |up| {
                let mut s = base;
                for _ in 0..4 {
                    s = s.mul(s, up);
                }
                s
            };
            (sq(false), sq(true))
        }
        Reference::CosN => {
            check_args(k, f_in, n);
            if k == 0 {
                return (Fp::ZERO, Fp::ZERO);
            }
            let x = Fp::new(k as u128, -(f_in as i64));
            (x.pow(n, false), x.pow(n, true))
        }
    }
}
