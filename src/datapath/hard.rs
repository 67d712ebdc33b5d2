//! The hard cases of a built pipeline: the corners of the input space, the codes on both
//! sides of the clamp (m = 1) for every n, and inputs that make each rounding stage meet an
//! exact tie. Sweeps add them to sampled runs and golden vectors lead with them.
//!
//! Ties are constructed, not searched for at random: every stage is monotone in x, so a
//! wanted value at a stage's input is found by bisection over x; which values make the
//! stage's dropped bits exactly one half follows from 2-adic arithmetic (see
//! [`tie_operands`]).

use super::{Pipeline, StageKind, N_MAX, N_MIN};
use crate::bisect::first_true;
use serde::Serialize;

/// Why an input is hard.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum HardClass {
    /// x ∈ {0, 1 LSB, 1 − 1 LSB, 1} × n ∈ {16, 17, 1023, 1024} (× N·L corners).
    Corner,
    /// The last lit code and the first clamped code (m reaches 1), for every n.
    ClampEdge,
    /// The stage's rounding meets an exact tie.
    Tie(StageKind),
}

impl HardClass {
    /// A short name for manifests and reports (`corner`, `clamp-edge`, `tie-sq2`, ...).
    ///
    /// ```
    /// use glint::datapath::{HardClass, StageKind};
    /// assert_eq!(HardClass::Tie(StageKind::Sq2).name(), "tie-sq2");
    /// ```
    pub fn name(&self) -> String {
        match self {
            HardClass::Corner => "corner".into(),
            HardClass::ClampEdge => "clamp-edge".into(),
            HardClass::Tie(k) => format!("tie-{}", k.name()),
        }
    }
}

/// One hard input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct HardCase {
    /// The x code.
    pub x: u64,
    /// The exponent.
    pub n: u16,
    /// N·L code when the pipeline has the N·L multiply.
    pub nl: Option<u64>,
    /// Why it is hard.
    pub class: HardClass,
}

/// The exponents the tie search uses (the corners, powers of two, odd values and a spread
/// in between).
pub const TIE_NS: [u16; 24] = [
    16, 17, 24, 31, 48, 64, 81, 100, 127, 160, 200, 255, 256, 320, 400, 511, 512, 640, 768, 850,
    960, 1000, 1023, 1024,
];

/// Tie targets tried per stage and exponent (each costs one bisection over x).
const TIE_TRIES: usize = 24;
/// Ties kept per stage and exponent.
const TIE_HITS: usize = 4;

/// `a^-1 mod 2^k` for odd `a` (Newton iteration).
pub(crate) fn inv_mod_pow2(a: u128, k: u32) -> u128 {
    let mut x: u128 = 1;
    for _ in 0..7 {
        x = x.wrapping_mul(2u128.wrapping_sub(a.wrapping_mul(x)));
    }
    if k >= 128 {
        x
    } else {
        x & ((1u128 << k) - 1)
    }
}

/// The operands `v` in `1..=limit` for which `v · c` has its lowest `s` bits equal to exactly
/// one half (`2^(s−1)`): with `c = 2^t·c'` (c' odd) they are
/// `v ≡ 2^(s−1−t) · c'^−1 (mod 2^(s−t))`, and none when `t ≥ s`. Returns up to `count` of
/// them, spread over the range from the largest (the lit end of the lobe) down.
///
/// ```
/// use glint::datapath::tie_operands;
/// for v in tie_operands(5, 4, 1000, 3) {
///     assert_eq!((v * 5) % 16, 8);
/// }
/// assert!(tie_operands(16, 4, 1000, 3).is_empty());
/// ```
pub fn tie_operands(c: u128, s: u32, limit: u128, count: usize) -> Vec<u128> {
    if s == 0 || c == 0 {
        return vec![];
    }
    let t = c.trailing_zeros();
    if t >= s {
        return vec![];
    }
    let modulus = 1u128 << (s - t);
    let odd = c >> t;
    let v0 = ((1u128 << (s - 1 - t)) * inv_mod_pow2(odd, s - t)) % modulus;
    if v0 > limit {
        return vec![];
    }
    // the solutions are v0 + j·modulus, j = 0..=jmax; pick `count` of them spread from the
    // top of the range down to the bottom
    let jmax = (limit - v0) / modulus;
    let count = (count as u128).min(jmax + 1);
    let mut v: Vec<u128> = (0..count)
        .map(|i| v0 + (jmax - i * jmax / count.max(1)) * modulus)
        .filter(|&v| v >= 1)
        .collect();
    v.dedup();
    v
}

/// The values `v` in `1..=limit` whose square has its lowest `s` bits equal to one half:
/// `v = 2^((s−1)/2) · odd`, which exist only for odd `s`. Up to `count`, spread over the range.
///
/// ```
/// use glint::datapath::square_tie_operands;
/// for v in square_tie_operands(5, 200, 4) {
///     assert_eq!((v * v) % 32, 16);
/// }
/// assert!(square_tie_operands(4, 200, 4).is_empty());
/// ```
pub fn square_tie_operands(s: u32, limit: u128, count: usize) -> Vec<u128> {
    if s == 0 || s.is_multiple_of(2) {
        return vec![];
    }
    let unit = 1u128 << ((s - 1) / 2);
    let odds = (limit / unit).div_ceil(2); // odd multipliers 1, 3, ... with unit·odd ≤ limit
    if odds == 0 {
        return vec![];
    }
    let count = (count as u128).min(odds);
    (0..count)
        .map(|i| {
            // spread the picks from the top of the range downwards
            let j = odds - 1 - i * (odds - 1) / count.max(1);
            unit * (2 * j + 1)
        })
        .collect()
}

/// A hard case.
fn case(x: u64, n: u16, nl: Option<u64>, class: HardClass) -> HardCase {
    HardCase { x, n, nl, class }
}

/// The output of stage `kind` (which the pipeline has) for one input.
fn tap(p: &Pipeline, x: u64, n: u16, nl: Option<u64>, kind: StageKind) -> u128 {
    let t = p.eval(x, n, nl).expect("valid inputs");
    t.taps
        .iter()
        .find(|t| t.kind == kind)
        .expect("the pipeline has the stage")
        .bits
}

/// The smallest x whose stage-`kind` output is at least `v` (the stages from `clamp` on are
/// non-decreasing in x; `sub` and `mul` are non-increasing and not bisected).
fn bisect_x(p: &Pipeline, n: u16, nl: Option<u64>, kind: StageKind, v: u128) -> Option<u64> {
    let one = 1u64 << p.f_in;
    if tap(p, one, n, nl, kind) < v {
        return None;
    }
    Some(first_true(0, one, |x| tap(p, x, n, nl, kind) >= v))
}

/// See [`Pipeline::hard_cases`]: the corners, the clamp edges, then for every exponent of
/// [`TIE_NS`] the ties of each rounding stage in pipeline order; duplicates are dropped
/// (the first occurrence is kept).
pub(super) fn hard_cases(p: &Pipeline) -> Vec<HardCase> {
    let nl_one = p.nl.as_ref().map(|s| 1u64 << s.input_frac);
    let mut out = corners(p, nl_one);
    out.extend(clamp_edges(p, nl_one));
    let stages = p.stages();
    for n in TIE_NS {
        for st in &stages {
            out.extend(ties(p, n, nl_one, st.kind));
        }
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|c| seen.insert(*c));
    out
}

/// x ∈ {0, 1 LSB, 1 − 1 LSB, 1} × n ∈ {16, 17, 1023, 1024} (× the N·L corners).
fn corners(p: &Pipeline, nl_one: Option<u64>) -> Vec<HardCase> {
    let one = 1u64 << p.f_in;
    let nls: Vec<Option<u64>> = match nl_one {
        None => vec![None],
        Some(o) => vec![Some(0), Some(1), Some(o - 1), Some(o)],
    };
    let mut v = Vec::new();
    for n in [16, 17, 1023, 1024] {
        for x in [0, 1, one - 1, one] {
            v.extend(nls.iter().map(|&nl| case(x, n, nl, HardClass::Corner)));
        }
    }
    v
}

/// For every n: the largest d (smallest x) whose clamp output is still not 0, and the next
/// code down.
fn clamp_edges(p: &Pipeline, nl_one: Option<u64>) -> Vec<HardCase> {
    let mut v = Vec::new();
    for n in N_MIN..=N_MAX {
        let Some(x) = bisect_x(p, n, nl_one, StageKind::Clamp, 1) else {
            continue;
        };
        v.push(case(x, n, nl_one, HardClass::ClampEdge));
        if x > 0 {
            v.push(case(x - 1, n, nl_one, HardClass::ClampEdge));
        }
    }
    v
}

/// The ties of stage `kind` at exponent `n` (none for the exact stages `sub` and `clamp`).
fn ties(p: &Pipeline, n: u16, nl_one: Option<u64>, kind: StageKind) -> Vec<HardCase> {
    let one = 1u64 << p.f_in;
    let tie = HardClass::Tie(kind);
    match kind {
        StageKind::Sub | StageKind::Clamp => vec![],
        // p = n·d with d = 1 − x chosen directly
        StageKind::Mul => tie_operands(n as u128, p.mul.s, one as u128, 3)
            .into_iter()
            .map(|d| case(one - d as u64, n, nl_one, tie))
            .collect(),
        StageKind::Sq1 | StageKind::Sq2 | StageKind::Sq3 | StageKind::Sq4 => {
            let input = p.stage_before(kind).expect("a squaring has an input stage");
            let s = p.requant(kind).expect("a squaring rounds").s;
            let targets = square_tie_operands(s, 1u128 << input.format.frac, TIE_TRIES);
            reaching(p, n, nl_one, input.kind, targets, tie)
        }
        StageKind::Nl => nl_ties(p, n, nl_one),
        StageKind::Coef => {
            let input = p.stage_before(kind).expect("coef has an input stage");
            let c = p.coef.as_ref().expect("the pipeline has coef");
            let limit = 1u128 << input.format.frac;
            let targets = tie_operands(c.coef.raw(n), c.rq.s, limit, TIE_TRIES);
            reaching(p, n, nl_one, input.kind, targets, tie)
        }
    }
}

/// Up to [`TIE_HITS`] inputs whose stage-`input` output is exactly one of `targets` (the
/// smallest x reaching a target; it is a tie only if the target is hit exactly).
fn reaching(
    p: &Pipeline,
    n: u16,
    nl: Option<u64>,
    input: StageKind,
    targets: Vec<u128>,
    class: HardClass,
) -> Vec<HardCase> {
    targets
        .into_iter()
        .filter_map(|v| bisect_x(p, n, nl, input, v).filter(|&x| tap(p, x, n, nl, input) == v))
        .take(TIE_HITS)
        .map(|x| case(x, n, nl, class))
        .collect()
}

/// lobe · nl: N·L chosen for the lobe of a few lit inputs.
fn nl_ties(p: &Pipeline, n: u16, nl_one: Option<u64>) -> Vec<HardCase> {
    let s = p.nl.expect("the pipeline has nl");
    let one = 1u64 << p.f_in;
    let mut v = Vec::new();
    for x in [one, one - 1, one - (one >> 6)] {
        let lobe = p.eval(x, n, nl_one).expect("valid inputs").lobe;
        for nl in tie_operands(lobe, s.rq.s, 1u128 << s.input_frac, 1) {
            v.push(case(x, n, Some(nl as u64), HardClass::Tie(StageKind::Nl)));
        }
    }
    v.truncate(TIE_HITS);
    v
}
