//! The search space: compact candidates (widths, roundings, truncations), their configs, and
//! the uniform configs of the comparison.

use super::Problem;
use crate::datapath::{Compensation, Config, InputSpec, StageSpec};
use crate::format::Round;
use crate::reference::Model;

/// One point of the space: the stages' fraction widths (mul, sq1..sq4), rounding modes and
/// the squarings' truncated columns (`"mean"` compensation when > 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Cand {
    /// Input fraction bits.
    pub in_frac: u32,
    /// Fraction bits of mul, sq1, sq2, sq3, sq4.
    pub fracs: [u32; 5],
    /// Rounding of mul, sq1, sq2, sq3, sq4.
    pub rounds: [Round; 5],
    /// Truncated columns of sq1..sq4.
    pub trunc: [u32; 4],
}

impl Cand {
    /// The largest truncation squaring `k` (0-based) allows: `2P − F` (see `docs/datapath.md`).
    pub fn max_trunc(fracs: &[u32; 5], k: usize) -> u32 {
        (2 * fracs[k]).saturating_sub(fracs[k + 1])
    }

    /// The config of this point (no coefficient stage: the lobe is the output), Phong.
    pub fn config(&self, name: &str) -> Config {
        let mut cfg = Config::uniform(
            name,
            self.in_frac,
            Round::Trunc,
            Model::Phong,
            Default::default(),
        );
        cfg.input = InputSpec { frac: self.in_frac };
        cfg.coef_mul = None;
        cfg.mul = StageSpec::new(self.fracs[0], self.rounds[0]);
        for k in 0..4 {
            cfg.square[k] = StageSpec::new(self.fracs[k + 1], self.rounds[k + 1]);
            if self.trunc[k] > 0 {
                cfg.square[k].truncate = Some(self.trunc[k]);
                cfg.square[k].compensation = Some(Compensation::Mean);
            }
        }
        cfg
    }

    /// The uniform point: every internal stage `w` bits and rounding `r`, sq4 the output
    /// width `out_frac`, no truncation.
    pub fn uniform(in_frac: u32, out_frac: u32, w: u32, r: Round) -> Cand {
        Cand {
            in_frac,
            fracs: [w, w, w, w, out_frac],
            rounds: [r; 5],
            trunc: [0; 4],
        }
    }
}

/// The internal widths of the space: `F..=F + extra`.
pub fn widths(pr: &Problem) -> std::ops::RangeInclusive<u32> {
    pr.out_frac..=pr.out_frac + pr.extra
}

/// The truncation choices of a squaring with `tmax` droppable columns, without repeats:
/// 0, ⌊tmax/2⌋, tmax − 2, tmax − 1, tmax. Near tmax each column dropped halves the error it
/// adds (the column's weight) while the bits saved grow with t, so the last columns are
/// the ones worth resolving one by one.
pub fn trunc_choices(tmax: u32, allow: bool) -> Vec<u32> {
    let mut v = vec![0];
    if allow {
        for t in [
            tmax / 2,
            tmax.saturating_sub(2),
            tmax.saturating_sub(1),
            tmax,
        ] {
            if !v.contains(&t) {
                v.push(t);
            }
        }
    }
    v
}

/// Every rounding assignment of the five rounding stages, in a fixed order.
pub fn round_choices(pr: &Problem) -> Vec<[Round; 5]> {
    let r = &pr.roundings;
    let nr = r.len();
    (0..nr.pow(5))
        .map(|code| {
            let mut c = code;
            let mut pick = [Round::Trunc; 5];
            for p in pick.iter_mut() {
                *p = r[c % nr];
                c /= nr;
            }
            pick
        })
        .collect()
}

/// Every point of the space with widths `fracs`, in a fixed order (roundings, then
/// truncations).
pub fn points_at(pr: &Problem, in_frac: u32, fracs: [u32; 5], out: &mut Vec<Cand>) {
    let tc: Vec<Vec<u32>> = (0..4)
        .map(|k| trunc_choices(Cand::max_trunc(&fracs, k), pr.allow_truncation))
        .collect();
    for rounds in round_choices(pr) {
        for &t0 in &tc[0] {
            for &t1 in &tc[1] {
                for &t2 in &tc[2] {
                    for &t3 in &tc[3] {
                        out.push(Cand {
                            in_frac,
                            fracs,
                            rounds,
                            trunc: [t0, t1, t2, t3],
                        });
                    }
                }
            }
        }
    }
}

/// The width tuples (mul, sq1, sq2, sq3, sq4 = F) of the space, in a fixed order.
pub fn width_tuples(pr: &Problem) -> Vec<[u32; 5]> {
    let mut v = vec![];
    for fm in widths(pr) {
        for a in widths(pr) {
            for b in widths(pr) {
                for c in widths(pr) {
                    v.push([fm, a, b, c, pr.out_frac]);
                }
            }
        }
    }
    v
}

/// Every point of the problem's space (every searched input width), in the fixed order of
/// the search's ties.
pub fn candidates(pr: &Problem) -> Vec<Cand> {
    let mut out = vec![];
    for i in pr.in_fracs() {
        for fr in width_tuples(pr) {
            points_at(pr, i, fr, &mut out);
        }
    }
    out
}

/// Every config of the problem's space, in the order of [`candidates`].
pub fn space(pr: &Problem) -> Vec<Config> {
    candidates(pr).iter().map(|c| c.config("opt")).collect()
}

/// The rounding modes in the packed code's order.
const ROUNDS: [Round; 5] = [
    Round::Trunc,
    Round::Ceil,
    Round::HalfUp,
    Round::HalfDown,
    Round::HalfEven,
];

impl Cand {
    /// The point in 64 bits (sq4's width is the problem's F and not stored): input 5 bits,
    /// mul..sq3 widths 5 bits each, five roundings 3 bits each, four truncations 6 bits each.
    pub fn pack(&self) -> u64 {
        let mut v = self.in_frac as u64;
        for &f in &self.fracs[..4] {
            v = v << 5 | f as u64;
        }
        for r in self.rounds {
            v = v << 3 | ROUNDS.iter().position(|&q| q == r).unwrap() as u64;
        }
        for t in self.trunc {
            v = v << 6 | t as u64;
        }
        v
    }

    /// The point of [`Cand::pack`]'s code, sq4 `out_frac` bits wide.
    pub fn unpack(mut v: u64, out_frac: u32) -> Cand {
        let mut take = |bits: u32| {
            let x = v & ((1 << bits) - 1);
            v >>= bits;
            x as u32
        };
        let mut c = Cand {
            in_frac: 0,
            fracs: [0, 0, 0, 0, out_frac],
            rounds: [Round::Trunc; 5],
            trunc: [0; 4],
        };
        for k in (0..4).rev() {
            c.trunc[k] = take(6);
        }
        for k in (0..5).rev() {
            c.rounds[k] = ROUNDS[take(3) as usize];
        }
        for k in (0..4).rev() {
            c.fracs[k] = take(5);
        }
        c.in_frac = take(5);
        c
    }
}
