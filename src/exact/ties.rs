//! How many inputs meet an exact tie at each rounding stage (the dropped bits exactly one
//! half), over every input code × a range of n: counted, not sampled.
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
//! is not counted (`None`).

use crate::bisect::first_true;
use crate::datapath::{inv_mod_pow2, Pipeline, StageKind};
use serde::Serialize;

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

/// How many codes x of the pipeline at exponent n give stage `kind` the output `v`.
fn codes_with(p: &Pipeline, n: u16, nl: Option<u64>, kind: StageKind, v: u128) -> u64 {
    let one = 1u64 << p.f_in();
    let tap = |x: u64| {
        p.eval(x, n, nl)
            .expect("valid inputs")
            .taps
            .iter()
            .find(|t| t.kind == kind)
            .expect("the pipeline has the stage")
            .bits
    };
    let ge = |w: u128| first_true(0, one + 1, |x| tap(x) >= w);
    ge(v + 1) - ge(v)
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
    let one = 1u64 << p.f_in();
    let nl = p.nl().map(|s| 1u64 << s.input_frac);
    let mut out = Vec::new();
    for st in p.stages() {
        let Some(rq) = p.requant(st.kind) else {
            continue;
        };
        if st.kind == StageKind::Sub || st.kind == StageKind::Clamp {
            continue;
        }
        let s = rq.s;
        let ties = match st.kind {
            StageKind::Mul => Some(
                (n_lo..=n_hi)
                    .map(|n| match product_class(n as u128, s) {
                        Some((v0, m)) if v0 <= one as u128 => ((one as u128 - v0) / m + 1) as u64,
                        _ => 0,
                    })
                    .sum(),
            ),
            kind => {
                let input = p.stage_before(kind).expect("a rounding stage has an input");
                let top = 1u128 << input.format.frac; // operands ≤ 1.0
                let sq = StageKind::SQUARES.contains(&kind);
                if sq
                    && !p.sqt()[StageKind::SQUARES.iter().position(|&k| k == kind).unwrap()]
                        .is_exact()
                {
                    None
                } else {
                    // the operand class per n: (v0, modulus), v0 + j·modulus < top (1.0 is
                    // not rounded by a squarer)
                    let class = |n: u16| -> Option<(u128, u128)> {
                        if sq {
                            (s % 2 == 1).then(|| (1u128 << ((s - 1) / 2), 1u128 << s.div_ceil(2)))
                        } else if kind == StageKind::Nl {
                            product_class(nl.unwrap() as u128, s)
                        } else {
                            product_class(p.coef().unwrap().coef.raw(n), s)
                        }
                    };
                    let limit = if sq { top - 1 } else { top };
                    let work: u128 = (n_lo..=n_hi)
                        .filter_map(class)
                        .map(|(v0, m)| if v0 > limit { 0 } else { (limit - v0) / m + 1 })
                        .sum();
                    if work > TIE_WORK as u128 {
                        None
                    } else {
                        Some(
                            (n_lo..=n_hi)
                                .map(|n| {
                                    let Some((v0, m)) = class(n) else { return 0 };
                                    let mut c = 0;
                                    let mut v = v0;
                                    while v <= limit {
                                        c += codes_with(p, n, nl, input.kind, v);
                                        v += m;
                                    }
                                    c
                                })
                                .sum(),
                        )
                    }
                }
            }
        };
        out.push(StageTies {
            stage: st.kind.name().into(),
            ties,
        });
    }
    out
}
