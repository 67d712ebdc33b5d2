//! The resolved constants of a rounding right shift and of a squaring's truncation.

use super::config::{Compensation, StageSpec};
use super::stage;
use crate::format::Round;

/// A rounding right shift with its constants resolved once, so that applying it is
/// branch-free: `((p << l) + c + (((p << l) >> s) & 1)·e) >> s` (see `docs/datapath.md`).
///
/// ```
/// use glint::{datapath::Requant, format::{requantize, Round}};
/// for round in Round::ALL {
///     let r = Requant::new(8, 3, round);
///     for p in 0..1024u128 {
///         assert_eq!(r.apply(p), requantize(p as i128, 8, 3, round) as u128);
///     }
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Requant {
    /// Fraction bits of the exact input.
    pub from: u32,
    /// Fraction bits of the output.
    pub to: u32,
    /// The rounding mode.
    pub round: Round,
    /// Left shift (when `to > from`).
    pub l: u32,
    /// Right shift (when `to < from`).
    pub s: u32,
    /// The added constant.
    pub c: u128,
    /// 1 for half-even (add the kept LSB), else 0.
    pub e: u128,
}

impl Requant {
    /// The requantization from `from` to `to` fraction bits with `round`.
    pub fn new(from: u32, to: u32, round: Round) -> Requant {
        let (l, s) = if to >= from {
            (to - from, 0)
        } else {
            (0, from - to)
        };
        let h = if s == 0 { 0 } else { 1u128 << (s - 1) };
        let (c, e) = if s == 0 {
            (0, 0)
        } else {
            match round {
                Round::Trunc => (0, 0),
                Round::Ceil => ((1u128 << s) - 1, 0),
                Round::HalfUp => (h, 0),
                Round::HalfDown => (h - 1, 0),
                Round::HalfEven => (h - 1, 1),
            }
        };
        Requant {
            from,
            to,
            round,
            l,
            s,
            c,
            e,
        }
    }

    /// Apply to a raw value.
    #[inline(always)]
    pub fn apply(&self, p: u128) -> u128 {
        let p = p << self.l;
        (p + self.c + ((p >> self.s) & 1) * self.e) >> self.s
    }
}

/// A squaring's truncation, resolved: `t` columns dropped, the compensation `c` (raw, in
/// units of 2^−2P) added before the rounding. `t = 0, c = 0` is the exact square.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SqTrunc {
    /// Dropped columns.
    pub t: u32,
    /// The resolved compensation constant.
    pub c: u128,
}

impl SqTrunc {
    /// The truncation of a squaring stage `s` whose operand has `p` fraction bits.
    pub fn new(s: &StageSpec, p: u32) -> SqTrunc {
        let t = s.truncate();
        let comp = s.compensation.unwrap_or(if t > 0 {
            Compensation::Mean
        } else {
            Compensation::None
        });
        let c = match comp {
            Compensation::None => 0,
            Compensation::Mean => stage::mean_compensation(p, t),
            Compensation::Const(c) => c,
        };
        SqTrunc { t, c }
    }

    /// Whether this is the exact square.
    pub fn is_exact(&self) -> bool {
        self.t == 0 && self.c == 0
    }
}
