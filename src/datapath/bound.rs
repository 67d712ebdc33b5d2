//! An analytic bound on the lobe's error against f64 cs_16 at the same quantized input.
//!
//! # Derivation
//!
//! Let `u(stage)` be the largest error one rounding can make: `2^−F` for the directed modes
//! (`trunc`, `ceil`), `2^−(F+1)` for the nearest modes, and 0 when the stage keeps every bit
//! (its fraction is at least that of its exact input). Write `b` for the exact base
//! `max(0, 1 − (n/16)(1 − x))` and `s_k = b^(2^k)`, and hats for the datapath's values.
//!
//! - `mul`: `|m̂ − m| ≤ u(mul)`; `clamp` is 1-Lipschitz, so `e_0 = |b̂ − b| ≤ u(mul)`.
//! - `sq_k`: `ŝ_k = round(ŝ_{k−1}²)`, so
//!   `|ŝ_k − s_k| ≤ |ŝ_{k−1}² − s_{k−1}²| + u(sq_k) = (ŝ_{k−1} + s_{k−1})·|ŝ_{k−1} − s_{k−1}| + u(sq_k)`,
//!   and both values are at most 1: `e_k ≤ 2·e_{k−1} + u(sq_k)`.
//!
//! - A truncated `sq_k` (`t` columns dropped, compensation `C`, operand of `P` fraction
//!   bits, see `docs/datapath.md`) rounds `ŝ² − D_t(ŝ) + C` instead of `ŝ²` (1.0 is exact),
//!   with `0 ≤ D_t(ŝ) ≤ D_max = D_t(2^P − 1)` (every dropped bit set). Its pre-rounding
//!   error `C − D_t(ŝ)` lies in `[C − D_max, C]`, so the stage adds
//!   `τ(sq_k) = max(C, D_max − C)·2^−2P`: `e_k ≤ 2·e_{k−1} + u(sq_k) + τ(sq_k)`.
//!
//! Unrolled (exact squarers, τ = 0): `e_4 ≤ 16·u(mul) + 8·u(sq1) + 4·u(sq2) + 2·u(sq3) + u(sq4)`. The factor 2 per
//! squaring is reached only where the values are near 1 (x near 1), which is also where the
//! lobe is largest, so the bound is close to the worst case rather than to the typical one.

use super::{stage, Pipeline, Requant, SqTrunc};
use crate::format::Round;

/// The largest error of one requantization, in units of the output (0 when exact).
///
/// ```
/// use glint::{datapath::{rounding_error, Requant}, format::Round};
/// assert_eq!(rounding_error(&Requant::new(16, 8, Round::Trunc)), 1.0 / 256.0);
/// assert_eq!(rounding_error(&Requant::new(16, 8, Round::HalfEven)), 1.0 / 512.0);
/// assert_eq!(rounding_error(&Requant::new(8, 16, Round::Trunc)), 0.0);
/// ```
pub fn rounding_error(r: &Requant) -> f64 {
    if r.s == 0 {
        return 0.0;
    }
    let ulp = (-(r.to as f64)).exp2();
    match r.round {
        Round::Trunc | Round::Ceil => ulp,
        Round::HalfUp | Round::HalfDown | Round::HalfEven => ulp / 2.0,
    }
}

/// The bound `e_4` of the module docs (see [`Pipeline::lobe_error_bound`]).
pub(super) fn lobe_error_bound(p: &Pipeline) -> f64 {
    let mut e = rounding_error(&p.mul);
    for (r, t) in p.sq.iter().zip(&p.sqt) {
        e = 2.0 * e + rounding_error(r) + truncation_error(r.from / 2, t);
    }
    e
}

/// `τ` of the module docs: the largest pre-rounding error of a squarer of `p` fraction bits
/// truncated by `t` (0 for the exact square).
///
/// ```
/// use glint::datapath::{truncation_error, SqTrunc};
/// assert_eq!(truncation_error(8, &SqTrunc::default()), 0.0);
/// // t = 2 drops the columns 2^0 and 2^1: only the diagonal bit 2^0 (the first pair bit
/// // sits at 2^2), so D_max = 1; C = 0 → 2^−16
/// assert_eq!(truncation_error(8, &SqTrunc { t: 2, c: 0 }), 1.0 / 65536.0);
/// assert_eq!(truncation_error(8, &SqTrunc { t: 2, c: 2 }), 2.0 / 65536.0);
/// ```
pub fn truncation_error(p: u32, t: &SqTrunc) -> f64 {
    if t.is_exact() {
        return 0.0;
    }
    let dmax = stage::dropped((1u128 << p) - 1, p, t.t);
    let worst = t.c.max(dmax.saturating_sub(t.c));
    worst as f64 * (-2.0 * p as f64).exp2()
}
