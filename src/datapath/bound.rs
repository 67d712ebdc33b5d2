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
//! Unrolled: `e_4 ≤ 16·u(mul) + 8·u(sq1) + 4·u(sq2) + 2·u(sq3) + u(sq4)`. The factor 2 per
//! squaring is reached only where the values are near 1 (x near 1), which is also where the
//! lobe is largest, so the bound is close to the worst case rather than to the typical one.

use super::{Pipeline, Requant};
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
    for r in &p.sq {
        e = 2.0 * e + rounding_error(r);
    }
    e
}
