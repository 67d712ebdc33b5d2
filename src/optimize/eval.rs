//! A config's exhaustive error against the reference over every input code and every n
//! ([`measure`]: the library's max-error sweep, `sweep::max_error`, with its early exit at the
//! first sample over a limit), and the search's per-sample paths: a point's lobe, error and
//! analytic bound computed from the point without building a pipeline.
//!
//! Per n, the codes whose exact `m = n·d/16` is ≥ 1 have `b = 0` for every rounding mode
//! (`docs/datapath.md`, "Monotonicity and the clamp"): the reference is 0 there for cs_16 and
//! increasing in x for cos^n, which [`first_lit_code`] lets the reference's floor use.

use super::space::Cand;
use super::Reference;
use crate::datapath::{rounding_error, stage, truncation_error, Pipeline, Requant, SqTrunc};
use crate::exact::{Stat, Target};
use crate::reference::cs16;
use rayon::prelude::*;
use std::ops::RangeInclusive;

/// A measured error: the max |lobe − reference| in LSB of 2^−F and where it is reached.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Measure {
    /// Max |error| in LSB.
    pub lsb: f64,
    /// The input code of the maximum.
    pub x: u64,
    /// The exponent of the maximum.
    pub n: u16,
    /// Whether every sample was evaluated (else `lsb` is a lower bound: the sweep stopped at a
    /// row over the limit).
    pub complete: bool,
}

/// The reference value at code `x` of `2^f_in` and exponent `n`, in LSB of 2^−F (`scale`).
#[inline]
pub fn reference_lsb(r: Reference, x: u64, f_in: u32, n: u16, scale: f64) -> f64 {
    let xf = x as f64 / (f_in as f64).exp2();
    let v = match r {
        Reference::Cs16 => cs16(xf, n as f64),
        Reference::CosN => xf.powi(n as i32),
    };
    v * scale
}

/// The first code whose exact `n·(2^I − x)/16 < 1` (every lower code has `b = 0`).
pub fn first_lit_code(f_in: u32, n: u16) -> u64 {
    let one = 1u64 << f_in;
    // d < 2^(I+4)/n  ⇔  d ≤ ⌈2^(I+4)/n⌉ − 1
    let dmax = (one << 4).div_ceil(n as u64) - 1;
    one - dmax.min(one)
}

/// The exhaustive max |lobe − reference| of `p` over every code and every n of the problem
/// (`sweep::max_error`); with `limit`, it may stop at the first sample over it (the result is
/// then incomplete: that sample's error, a lower bound of the max).
pub fn measure(p: &Pipeline, pr: &super::Problem, limit: Option<f64>) -> crate::Result<Measure> {
    if pr.input_error != super::InputError::Exclude {
        let q = super::input::max_error_quantized(
            p,
            pr.n.clone(),
            pr.reference,
            pr.input_error,
            limit,
        )?;
        return Ok(Measure {
            lsb: q.max_lsb,
            x: q.x,
            n: q.n,
            complete: !q.stopped_early,
        });
    }
    let stat = Stat {
        target: Target::Lobe,
        reference: pr.reference,
    };
    let m = crate::sweep::max_error(p, pr.n.clone(), stat, limit)?;
    let (x, n) = m.argmax.as_ref().map_or((0, *pr.n.start()), |a| (a.x, a.n));
    Ok(Measure {
        lsb: m.max_lsb,
        x,
        n,
        complete: !m.stopped_early,
    })
}

/// The `"mean"` compensations `C(P, t)` of every operand width and truncation of the space
/// (`stage::mean_compensation`), so that a point's lobe needs no built pipeline.
pub struct Compensations(Vec<u128>);

impl Compensations {
    const T: usize = 64;

    /// The table for operands up to `MAX_INTERNAL` fraction bits.
    pub fn new() -> Compensations {
        let pmax = super::MAX_INTERNAL as usize + 1;
        let mut v = vec![0; pmax * Self::T];
        for p in 0..pmax {
            for t in 1..Self::T.min(2 * p + 1) {
                v[p * Self::T + t] = stage::mean_compensation(p as u32, t as u32);
            }
        }
        Compensations(v)
    }

    /// `C(P, t)` (0 for t = 0).
    pub fn get(&self, p: u32, t: u32) -> u128 {
        self.0[p as usize * Self::T + t as usize]
    }
}

impl Default for Compensations {
    fn default() -> Compensations {
        Compensations::new()
    }
}

/// The lobe of point `c` at (x, n): the stages of `docs/datapath.md` (the functions of
/// `datapath::stage`, as `Pipeline::eval` composes them), without building a pipeline.
pub fn lobe_of(c: &Cand, comp: &Compensations, x: u64, n: u16) -> u128 {
    let d = stage::sub(x as u128, c.in_frac);
    let m = stage::mul(d, n, c.in_frac, c.fracs[0], c.rounds[0]);
    let mut s = stage::clamp(m, c.fracs[0]);
    let mut p = c.fracs[0];
    for k in 0..4 {
        let (f, t) = (c.fracs[k + 1], c.trunc[k]);
        s = stage::tsquare(s, p, f, t, comp.get(p, t), c.rounds[k + 1]);
        p = f;
    }
    s
}

/// The error of point `c` at one sample, in LSB.
pub fn cand_error_at(c: &Cand, comp: &Compensations, r: Reference, x: u64, n: u16) -> f64 {
    let scale = (c.fracs[4] as f64).exp2();
    (lobe_of(c, comp, x, n) as f64 - reference_lsb(r, x, c.in_frac, n, scale)).abs()
}

/// How far (LSB) an f64 error at one sample must exceed a target to prove the exact error
/// does: the f64 references are within ~10⁻¹² LSB of the exact values at these widths, so a
/// rejection by [`cand_error_at`] never rests on the reference's own rounding.
pub const SCREEN_MARGIN: f64 = 1e-9;

/// A sample of point `c` whose error exceeds `limit` by more than [`SCREEN_MARGIN`], as
/// (error, x, n): a measured proof that the point misses `limit`. It looks at the lit codes
/// ([`first_lit_code`]) of each row, from x = 2^I down in steps of `stride`, the rows by
/// increasing n (on all cores; the answer is the first in that order). `None`: every sample
/// looked at is within `limit` (with `stride` 1, every lit sample; the unlit codes are not
/// looked at, so the point still needs its exhaustive sweep).
pub fn first_lit_over(
    c: &Cand,
    comp: &Compensations,
    r: Reference,
    n: RangeInclusive<u16>,
    limit: f64,
    stride: usize,
) -> Option<(f64, u64, u16)> {
    let over = limit + SCREEN_MARGIN;
    let one = 1u64 << c.in_frac;
    n.into_par_iter().find_map_first(|n| {
        (first_lit_code(c.in_frac, n)..=one)
            .rev()
            .step_by(stride)
            .find_map(|x| {
                let e = cand_error_at(c, comp, r, x, n);
                (e > over).then_some((e, x, n))
            })
    })
}

/// [`first_lit_over`] every 16th lit code, then (when that finds none) every lit code: most
/// points that miss the target miss it at many samples, and the sparse pass finds one at a
/// sixteenth of the cost.
pub fn lit_scan(
    c: &Cand,
    comp: &Compensations,
    r: Reference,
    n: RangeInclusive<u16>,
    limit: f64,
) -> Option<(f64, u64, u16)> {
    first_lit_over(c, comp, r, n.clone(), limit, 16)
        .or_else(|| first_lit_over(c, comp, r, n, limit, 1))
}

/// The analytic bound of point `c` in LSB: `Pipeline::lobe_error_bound` of its config
/// (`datapath/bound.rs`), from the point.
pub fn cand_bound_lsb(c: &Cand, comp: &Compensations) -> f64 {
    let mut e = rounding_error(&Requant::new(c.in_frac + 4, c.fracs[0], c.rounds[0]));
    let mut p = c.fracs[0];
    for k in 0..4 {
        let (f, t) = (c.fracs[k + 1], c.trunc[k]);
        let r = Requant::new(2 * p, f, c.rounds[k + 1]);
        let tr = SqTrunc {
            t,
            c: comp.get(p, t),
        };
        e = 2.0 * e + rounding_error(&r) + truncation_error(p, &tr);
        p = f;
    }
    e * (c.fracs[4] as f64).exp2()
}
