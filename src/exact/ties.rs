//! How many inputs meet an exact tie at each rounding stage (the dropped bits exactly one
//! half), over every input code × a range of n: counted, not sampled — and which inputs they
//! are ([`stage_ties`], runs of codes).
//!
//! A stage rounds a product `v·c` (mul: `n·d`; nl: `lobe·nl`; coef: `pre·c(n)`) or a square
//! `v²` from `from` to `to` fraction bits, `s = from − to` dropped bits. Its ties are the
//! operands v with `v·c ≡ 2^(s−1) (mod 2^s)` (with `c = 2^t·c'`: `v ≡ 2^(s−1−t)·c'^−1
//! (mod 2^(s−t))`, none when t ≥ s) or, for a square, `v = 2^((s−1)/2)·odd` (odd s only;
//! 1.0 is passed through unrounded). `mul`'s operand is d = 1 − x itself, so its ties are
//! counted in closed form; for the later stages the operand is the previous stage's output,
//! non-decreasing in x (`docs/datapath.md`), so the codes giving one operand value are an
//! interval, found by two bisections. A stage whose operand values would take more than
//! [`TIE_WORK`] bisections over the n range, or a truncated squarer (not proved monotone),
//! is not counted (`None`, [`NotCounted`]).
//!
//! A tie's direction is the parity of the kept bits `⌊v·c / 2^s⌋`: half-even rounds an odd
//! one up and an even one down ([`TieRun::up`]). For `mul` the kept bits of the operands
//! `d = v0 + j·2^(s−t)` are `⌊n·v0/2^s⌋ + j·c'` with c' odd, so the direction alternates
//! with j and each n has two runs of codes with a constant step.

use crate::bisect::{first_true, first_true_near};
use crate::datapath::{inv_mod_pow2, Pipeline, StageKind};
use serde::Serialize;
use std::fmt;

/// The most bisections [`tie_counts`] spends on one stage.
pub const TIE_WORK: u64 = 1 << 16;

/// The ties of one rounding stage.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct StageTies {
    /// The stage's name (`mul`, `sq1`…`sq4`, `nl`, `coef`).
    pub stage: String,
    /// Inputs (x, n) whose rounding at this stage is an exact tie; `None`: not counted.
    pub ties: Option<u64>,
}

/// Why the ties of a stage are not counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotCounted {
    /// A truncated squarer: not proved monotone in x, so no bisection finds its operands.
    TruncatedSquarer,
    /// Its tie operands over the n range would take this many bisections (more than
    /// [`TIE_WORK`]).
    Work(u128),
}

impl fmt::Display for NotCounted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NotCounted::TruncatedSquarer => {
                f.write_str("truncated squarer (not proved monotone in x)")
            }
            NotCounted::Work(w) => write!(
                f,
                "{w} tie operands to locate by bisection (more than {TIE_WORK})"
            ),
        }
    }
}

/// The tie inputs of one stage at one n that share a direction: the codes
/// `x0 + i·step` for `i < len`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TieRun {
    /// The exponent.
    pub n: u16,
    /// The first code.
    pub x0: u64,
    /// The distance between successive codes (negative: descending).
    pub step: i64,
    /// How many codes.
    pub len: u64,
    /// The kept bits are odd: half-even rounds the tie up (else down).
    pub up: bool,
}

impl TieRun {
    /// The `i`-th code of the run (`i < len`).
    pub fn x(&self, i: u64) -> u64 {
        (self.x0 as i128 + i as i128 * self.step as i128) as u64
    }
}

/// The residue class `(v0, modulus)` of the operands v with `v·c ≡ 2^(s−1) (mod 2^s)`.
fn product_class(c: u128, s: u32) -> Option<(u128, u128)> {
    if s == 0 || c == 0 || s > 126 {
        return None;
    }
    let t = c.trailing_zeros();
    if t >= s {
        return None;
    }
    let m = 1u128 << (s - t);
    Some((
        ((1u128 << (s - 1 - t)) * inv_mod_pow2(c >> t, s - t)) % m,
        m,
    ))
}

/// The codes x of the pipeline at exponent n that give stage `kind` the output `v`: an
/// interval `(first, len)`. Every code below `from` gives an output below `v` (the search
/// gallops up from it: callers visit increasing `v` and pass the end of the previous run).
fn codes_with(
    p: &Pipeline,
    n: u16,
    nl: Option<u64>,
    kind: StageKind,
    v: u128,
    from: u64,
) -> (u64, u64) {
    let one = 1u64 << p.f_in();
    let tap = |x: u64| {
        if kind == StageKind::Sq4 {
            // the last square is the lobe: the untapped evaluation (same code, no trace)
            return p.eval_raw(x, n, nl.unwrap_or(0)).0;
        }
        p.eval(x, n, nl)
            .expect("valid inputs")
            .taps
            .iter()
            .find(|t| t.kind == kind)
            .expect("the pipeline has the stage")
            .bits
    };
    let ge = |from: u64, w: u128| match from {
        0 => first_true(0, one + 1, |x| tap(x) >= w),
        _ => first_true_near(from, one + 1, |x| tap(x) >= w),
    };
    let lo = ge(from, v);
    (lo, ge(lo, v + 1) - lo)
}

/// The two runs of `mul`'s ties at exponent n (d = 1 − x is the operand itself).
fn mul_runs(one: u64, n: u16, s: u32, out: &mut Vec<TieRun>) {
    let Some((v0, m)) = product_class(n as u128, s) else {
        return;
    };
    if v0 > one as u128 {
        return;
    }
    let (v0, m) = (v0 as u64, m as u64);
    let jmax = (one - v0) / m;
    let k0_odd = ((n as u128 * v0 as u128) >> s) & 1 == 1;
    for (j0, len) in [(0, jmax / 2 + 1), (1, jmax.div_ceil(2))] {
        if len > 0 {
            out.push(TieRun {
                n,
                x0: one - v0 - j0 * m,
                step: -2 * m as i64,
                len,
                up: k0_odd ^ (j0 == 1),
            });
        }
    }
}

/// The ties of rounding stage `kind` over every input code × n in `n_lo..=n_hi` (N·L = 1.0
/// for the modified models), as runs in n order; an error says why they are not counted.
/// Empty for a stage that drops no bits or that the pipeline lacks.
pub fn stage_ties(
    p: &Pipeline,
    n_lo: u16,
    n_hi: u16,
    kind: StageKind,
) -> Result<Vec<TieRun>, NotCounted> {
    let one = 1u64 << p.f_in();
    let nl = p.nl().map(|s| 1u64 << s.input_frac);
    let Some(rq) = p.requant(kind) else {
        return Ok(vec![]);
    };
    let s = rq.s;
    let mut out = Vec::new();
    if kind == StageKind::Mul {
        for n in n_lo..=n_hi {
            mul_runs(one, n, s, &mut out);
        }
        return Ok(out);
    }
    let input = p.stage_before(kind).expect("a rounding stage has an input");
    let top = 1u128 << input.format.frac; // operands ≤ 1.0
    let sq = StageKind::SQUARES.iter().position(|&k| k == kind);
    if let Some(i) = sq {
        if !p.sqt()[i].is_exact() {
            return Err(NotCounted::TruncatedSquarer);
        }
    }
    // the operand class per n and its multiplier: (v0, modulus, c), v0 + j·modulus ≤ limit
    // (1.0 is not rounded by a squarer, c = 0 marks a square)
    let class = |n: u16| -> Option<(u128, u128, u128)> {
        if sq.is_some() {
            (s % 2 == 1).then(|| (1u128 << ((s - 1) / 2), 1u128 << s.div_ceil(2), 0))
        } else {
            let c = if kind == StageKind::Nl {
                nl.expect("an nl stage has an N·L input") as u128
            } else {
                p.coef().expect("a coef stage").coef.raw(n)
            };
            product_class(c, s).map(|(v0, m)| (v0, m, c))
        }
    };
    let limit = if sq.is_some() { top - 1 } else { top };
    let work: u128 = (n_lo..=n_hi)
        .filter_map(class)
        .map(|(v0, m, _)| if v0 > limit { 0 } else { (limit - v0) / m + 1 })
        .sum();
    if work > TIE_WORK as u128 {
        return Err(NotCounted::Work(work));
    }
    for n in n_lo..=n_hi {
        let Some((v0, m, c)) = class(n) else { continue };
        let (mut v, mut from) = (v0, 0);
        while v <= limit {
            let (x0, len) = codes_with(p, n, nl, input.kind, v, from);
            from = x0 + len;
            let kept = if c == 0 { v * v } else { v * c } >> s;
            if len > 0 {
                out.push(TieRun {
                    n,
                    x0,
                    step: 1,
                    len,
                    up: kept & 1 == 1,
                });
            }
            v += m;
        }
    }
    Ok(out)
}

/// The rounding stages of a pipeline whose ties [`tie_counts`] reports, in pipeline order.
pub fn tie_stages(p: &Pipeline) -> Vec<StageKind> {
    p.stages()
        .iter()
        .map(|st| st.kind)
        .filter(|&k| p.requant(k).is_some())
        .collect()
}

/// The ties per rounding stage over every input code × n in `n_lo..=n_hi` (N·L = 1.0 for the
/// modified models, as the sweep evaluates them).
///
/// ```
/// use glint::datapath::{Config, Pipeline, StageKind};
/// use glint::exact::tie_counts;
/// let p = Pipeline::new(&Config::preset("q8-half-even").unwrap()).unwrap();
/// let t = tie_counts(&p, 16, 40);
/// assert_eq!(t[0].stage, StageKind::Mul.name());
/// assert!(t.iter().all(|s| s.ties.is_some()));
/// ```
pub fn tie_counts(p: &Pipeline, n_lo: u16, n_hi: u16) -> Vec<StageTies> {
    tie_stages(p)
        .into_iter()
        .map(|kind| StageTies {
            stage: kind.name().into(),
            ties: stage_ties(p, n_lo, n_hi, kind)
                .ok()
                .map(|runs| runs.iter().map(|r| r.len).sum()),
        })
        .collect()
}
