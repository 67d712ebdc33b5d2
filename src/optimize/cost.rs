//! The cost of a point: its hardware's bit counts ([`Features`]) and the objectives built on
//! them (the `bits` count and the area models fitted to `glint hw`, see [`super::area`]).
//!
//! **Monotonicity** (tested in `tests/optimize.rs` for `bits` and both area models, whose
//! coefficients are ≥ 0): with the roundings and truncations held fixed, the cost is
//! non-decreasing when any stage's fraction width grows by one (stage k moves one bit from
//! its rounding adder to its register, the next stage's partial products grow by P + 2 less
//! at most P + 1 dropped bits and its adder by 2); `trunc` is never dearer than another
//! rounding; and one more dropped column is never dearer at a squarer that already adds a
//! constant (t ≥ 1 or a rounding other than `trunc`). The first dropped column of a `trunc`
//! squarer can cost more: it adds the compensation adder.

use super::space::Cand;
use crate::format::Round;

/// The bit counts of a point's hardware.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Features {
    /// Partial-product bits: the `mul` (operand I + 1 bits × n's 11 bits) and each folded
    /// squarer (`(P+1)(P+2)/2` for a P-fraction operand, less the dropped bits).
    pub pp: f64,
    /// Adder bits: one per kept product column below the output of a rounding stage that
    /// adds a constant (any mode but `trunc`, or a truncated squarer's compensation).
    pub adder: f64,
    /// Register bits: every stage's output (mul UQ7.F, each square UQ1.F).
    pub reg: f64,
}

impl Features {
    /// The features of a point.
    pub fn of(c: &Cand) -> Features {
        let kept = |p: u32, f: u32| -> u64 { (2 * p).saturating_sub(f) as u64 };
        let i = c.in_frac as u64;
        let mut pp = (i + 1) * 11;
        let mut reg = c.fracs[0] as u64 + 7;
        let mut adder = 0;
        if c.rounds[0] != Round::Trunc {
            adder += kept(c.in_frac + 2, c.fracs[0]).min(i + 15);
        }
        let mut p = c.fracs[0];
        for k in 0..4 {
            let (f, t) = (c.fracs[k + 1], c.trunc[k]);
            pp += ((p + 1) * (p + 2) / 2) as u64 - dropped_bit_count(p, t);
            reg += f as u64 + 1;
            if c.rounds[k + 1] != Round::Trunc || t > 0 {
                adder += (2 * p + 2 - t).saturating_sub(f) as u64;
            }
            p = f;
        }
        Features {
            pp: pp as f64,
            adder: adder as f64,
            reg: reg as f64,
        }
    }

    /// The features as the fit's row: `[pp, adder, reg, 1]`.
    pub fn row(&self) -> [f64; 4] {
        [self.pp, self.adder, self.reg, 1.0]
    }
}

/// The `bits` objective: partial-product + adder + register bits.
pub fn cost_bits(c: &Cand) -> u64 {
    let f = Features::of(c);
    (f.pp + f.adder + f.reg) as u64
}

/// The number of bits of the folded matrix of a P-fraction square in the columns below `t`
/// (tabulated for P ≤ 31, t < 64: the search costs millions of points).
pub fn dropped_bit_count(p: u32, t: u32) -> u64 {
    static TABLE: std::sync::OnceLock<Vec<u64>> = std::sync::OnceLock::new();
    if p < 32 && t < 64 {
        let tab = TABLE.get_or_init(|| {
            (0..32 * 64)
                .map(|k| count_dropped(k / 64, k % 64))
                .collect()
        });
        return tab[(p * 64 + t) as usize];
    }
    count_dropped(p, t)
}

fn count_dropped(p: u32, t: u32) -> u64 {
    let mut n = 0;
    for i in 0..p {
        n += (2 * i < t) as u64;
        for j in i + 1..p {
            n += (i + j + 1 < t) as u64;
        }
    }
    n
}
