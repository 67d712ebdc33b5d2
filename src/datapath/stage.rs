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
pub fn mul(d: u128, n: u16, f_in: u32, f_mul: u32, round: Round) -> u128 {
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

/// The dropped part `D_t(a)` of a truncated square: the bits of the folded matrix of
/// `a`'s `p` fraction bits in the columns below `t` (raw, 2p fraction bits), row by row —
/// row `j` holds the diagonal bit `a_j·2^(2j)` and the pairs `(a_i ∧ a_j)·2^(i+j+1)`, `i < j`.
/// `a² = T_t(a) + D_t(a)`.
///
/// ```
/// use glint::datapath::stage::dropped;
/// assert_eq!(dropped(0b11, 2, 0), 0);
/// // a = 0b11: diagonal bits at 2^0 and 2^2, the pair (a_0 ∧ a_1) at 2^(0+1+1) = 2^2;
/// // t = 2 drops only the column 2^0 … 2^1, i.e. the diagonal bit 2^0
/// assert_eq!(dropped(0b11, 2, 2), 1);
/// assert_eq!(dropped(0b11, 2, 4), 9);
/// ```
pub fn dropped(a: u128, p: u32, t: u32) -> u128 {
    let mut d = 0;
    for j in 0..p.min(t) {
        let aj = (a >> j) & 1;
        if 2 * j < t {
            d += aj << (2 * j);
        }
        // pairs i < j with i + j + 1 < t: i < min(j, t − 1 − j)
        let w = j.min(t - 1 - j);
        d += aj * ((a & ((1u128 << w) - 1)) << (j + 1));
    }
    d
}

/// The `"mean"` compensation of a squarer of `p` fraction bits truncated by `t` columns:
/// `E4` (four times the expectation of the dropped bits for uniform independent bits),
/// rounded to a multiple of 2^t, capped at 2^(p+1) − 1.
///
/// ```
/// use glint::datapath::stage::mean_compensation;
/// assert_eq!(mean_compensation(8, 0), 0);
/// // t = 6: E4 = 2 + 8 + 32 (diagonal) + 4 + 8 + 16 + 32 + 16 + 32 (pairs) = 150,
/// // C = 64·⌊(150 + 128)/256⌋ = 64 (the expectation 37.5 is nearer 64 than 0)
/// assert_eq!(mean_compensation(8, 6), 64);
/// ```
pub fn mean_compensation(p: u32, t: u32) -> u128 {
    let mut e4: u128 = 0;
    for i in 0..p {
        if 2 * i < t {
            e4 += 1 << (2 * i + 1);
        }
        for j in i + 1..p {
            if i + j + 1 < t {
                e4 += 1 << (i + j + 1);
            }
        }
    }
    let c = ((e4 + (1u128 << (t + 1))) >> (t + 2)) << t;
    c.min((1u128 << (p + 1)) - 1)
}

/// A truncated squaring (`tsquare` of `docs/datapath.md`): 1.0 stays 1.0, any other `a`
/// becomes `round(T_t(a) + C)` from `2p` to `f` fraction bits. `t = 0, c = 0` is [`square`].
///
/// ```
/// use glint::{datapath::stage::{square, tsquare}, format::Round};
/// assert_eq!(tsquare(200, 8, 8, 0, 0, Round::Trunc), square(200, 8, 8, Round::Trunc));
/// assert_eq!(tsquare(256, 8, 8, 8, 300, Round::Ceil), 256);
/// ```
pub fn tsquare(a: u128, p: u32, f: u32, t: u32, c: u128, round: Round) -> u128 {
    if a == 1u128 << p {
        return 1u128 << f;
    }
    requantize((a * a - dropped(a, p, t) + c) as i128, 2 * p, f, round) as u128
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
