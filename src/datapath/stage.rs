//! The datapath's operations, one small flat function each, on raw unsigned integers
//! (see `docs/datapath.md`). These are the plain scalar model: the batch path in
//! [`crate::datapath::Requant`] and the kernels are checked bit for bit against them.

use crate::format::{requantize, Format, Overflow, Round};

/// `sub`: d = 1 − x, exact. `x` is UQ1.`f_in` and at most 1.0.
///
/// ```
/// assert_eq!(glint::datapath::stage::sub(0x3000, 14), 0x1000);
/// ```
pub fn sub(x: u128, f_in: u32) -> u128 {
    (1u128 << f_in) - x
}

/// `mul`: m = n·d/16 rounded from `f_in + 4` to `f_mul` fraction bits.
///
/// ```
/// use glint::{datapath::stage::mul, format::Round};
/// // n = 32, d = 0.25 (UQ1.4 raw 4): m = 0.5 (UQ7.4 raw 8)
/// assert_eq!(mul(4, 32, 4, 4, Round::Trunc), 8);
/// ```
pub fn mul(d: u128, n: u32, f_in: u32, f_mul: u32, round: Round) -> u128 {
    requantize((d * n as u128) as i128, f_in + 4, f_mul, round) as u128
}

/// `clamp`: b = 0 where m ≥ 1, else 1 − m (exact, same fraction bits as m).
///
/// ```
/// use glint::datapath::stage::clamp;
/// assert_eq!(clamp(16, 4), 0);
/// assert_eq!(clamp(12, 4), 4);
/// ```
// Written as the contract states it; the batch path uses `saturating_sub`.
#[allow(clippy::implicit_saturating_sub)]
pub fn clamp(m: u128, f_mul: u32) -> u128 {
    let one = 1u128 << f_mul;
    if m >= one {
        0
    } else {
        one - m
    }
}

/// `sq1`..`sq4`: s², rounded from `2·f_prev` to `f` fraction bits.
///
/// ```
/// use glint::{datapath::stage::square, format::Round};
/// // 0.75² = 0.5625 → UQ1.2: trunc 0.5, half-up 0.5 (0.5625 is below the tie 0.625)
/// assert_eq!(square(3, 2, 2, Round::Trunc), 2);
/// assert_eq!(square(3, 2, 2, Round::Ceil), 3);
/// ```
pub fn square(s: u128, f_prev: u32, f: u32, round: Round) -> u128 {
    requantize((s * s) as i128, 2 * f_prev, f, round) as u128
}

/// `nl`: a·b with `fa + fb` fraction bits rounded to `f` (no overflow: both are ≤ 1.0).
///
/// ```
/// use glint::{datapath::stage::mul_round, format::Round};
/// assert_eq!(mul_round(8, 4, 8, 4, 4, Round::Trunc), 4); // 0.5 · 0.5 = 0.25
/// ```
pub fn mul_round(a: u128, fa: u32, b: u128, fb: u32, f: u32, round: Round) -> u128 {
    requantize((a * b) as i128, fa + fb, f, round) as u128
}

/// `coef`: pre·c(n), rounded to `out.frac` and overflowed into `out`.
///
/// ```
/// use glint::{datapath::stage::coef_mul, format::{Format, Overflow, Round}};
/// let out = Format::unsigned(2, 4); // 0 ..= 3.9375
/// // 0.5 · 10.0 = 5.0 saturates to 3.9375, wraps to 1.0
/// assert_eq!(coef_mul(8, 4, 160, 4, out, Round::Trunc, Overflow::Saturate), 63);
/// assert_eq!(coef_mul(8, 4, 160, 4, out, Round::Trunc, Overflow::Wrap), 16);
/// ```
pub fn coef_mul(
    pre: u128,
    f_pre: u32,
    c: u128,
    c_frac: u32,
    out: Format,
    round: Round,
    ovf: Overflow,
) -> u128 {
    out.quantize((pre * c) as i128, f_pre + c_frac, round, ovf) as u128
}
