//! The cheapest lobe datapath within a target error, proven by exhaustive sweeps.
//!
//! The space: the input format UQ1.I and the lobe format UQ1.F are fixed; the `mul` stage and
//! the squarings sq1..sq3 take any fraction width in `F..=F + extra`, sq4 is F; every rounding
//! stage takes any mode of the given list; with truncation allowed, each squaring drops
//! `t ∈ {0, ⌊t_max/2⌋, t_max}` columns (`"mean"` compensation). The error of a config is its
//! exhaustive max |lobe − cs_16(x_q, n)| in LSB of 2^−F over every input code and every n of
//! the range.
//!
//! The search is exact over that space: the configs are visited in increasing cost (ties in a
//! fixed order) and the first one whose exhaustive error is at most the target wins (every
//! visited config is swept, so the winner comes with its proof).
//!
//! The cost ([`cost_bits`], the `bits` objective) counts the hardware's bits: the partial
//! products of the `mul` (operand I + 1 bits × n's 11 bits) and of each folded squarer
//! (`(P+1)(P+2)/2` for a P-fraction operand, less the dropped bits), one adder bit per
//! kept product column for a rounding mode other than `trunc`, and each stage's output
//! register.

use crate::datapath::{Compensation, Config, InputSpec, Pipeline, StageSpec, N_MAX, N_MIN};
use crate::error::{Error, Result};
use crate::format::Round;
use crate::kernel::Kernel;
use crate::reference::{cs16, Model};
use std::ops::RangeInclusive;

/// What to search.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Input fraction bits I.
    pub in_frac: u32,
    /// Lobe fraction bits F.
    pub out_frac: u32,
    /// The target: max error ≤ this many LSB of 2^−F.
    pub target_lsb: f64,
    /// The exponents every config must meet the target at.
    pub n: RangeInclusive<u16>,
    /// The rounding modes a stage may use.
    pub roundings: Vec<Round>,
    /// Whether squarings may be truncated.
    pub allow_truncation: bool,
    /// Internal widths searched: `F..=F + extra`.
    pub extra: u32,
}

impl Problem {
    /// Check the problem; a one-line error naming the bad value.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Invalid(m));
        if !(self.target_lsb > 0.0 && self.target_lsb.is_finite()) {
            return bad(format!(
                "--target-lsb {} is not allowed (a positive number of LSB, e.g. 1 for faithful)",
                self.target_lsb
            ));
        }
        for (what, f) in [("--in-frac", self.in_frac), ("--out-frac", self.out_frac)] {
            if !(4..=24).contains(&f) {
                return bad(format!("{what} {f} is out of range (allowed 4..=24)"));
            }
        }
        if self.out_frac + self.extra > 31 {
            return bad(format!(
                "--out-frac {} with --extra {} exceeds 31 internal fraction bits",
                self.out_frac, self.extra
            ));
        }
        if self.n.is_empty() || *self.n.start() < N_MIN || *self.n.end() > N_MAX {
            return bad(format!(
                "--n {}..={} is not allowed (a non-empty range within {N_MIN}..={N_MAX})",
                self.n.start(),
                self.n.end()
            ));
        }
        if self.roundings.is_empty() {
            return bad("--rounding needs at least one mode".into());
        }
        Ok(())
    }
}

/// The cost of a config in bits (see the module docs).
pub fn cost_bits(c: &Config) -> u64 {
    let kept = |p: u32, f: u32| -> u64 { (2 * p).saturating_sub(f) as u64 };
    let mut bits = (c.input.frac as u64 + 1) * 11 + c.mul.frac as u64 + 7;
    if c.mul.round != Round::Trunc {
        bits += kept(c.input.frac + 2, c.mul.frac).min(c.input.frac as u64 + 15);
    }
    let mut p = c.mul.frac;
    for s in &c.square {
        let t = s.truncate();
        let pp = ((p + 1) * (p + 2) / 2) as u64;
        let dropped_bits = dropped_bit_count(p, t);
        bits += pp - dropped_bits + s.frac as u64 + 1;
        if s.round != Round::Trunc || t > 0 {
            bits += (2 * p + 2 - t).saturating_sub(s.frac) as u64;
        }
        p = s.frac;
    }
    bits
}

/// The number of bits of the folded matrix in the columns below `t`.
fn dropped_bit_count(p: u32, t: u32) -> u64 {
    let mut n = 0;
    for i in 0..p {
        n += (2 * i < t) as u64;
        for j in i + 1..p {
            n += (i + j + 1 < t) as u64;
        }
    }
    n
}

/// A config's exhaustive max error: (max |lobe − cs_16| in LSB, its (x, n)).
pub fn max_error_lsb(p: &Pipeline, n: &RangeInclusive<u16>) -> (f64, u64, u16) {
    let k = Kernel::new(p);
    let one = 1u64 << p.f_in;
    let x: Vec<u64> = (0..=one).collect();
    let xf: Vec<f64> = x.iter().map(|&v| v as f64 / one as f64).collect();
    let scale = (p.sq[3].to as f64).exp2();
    let mut lobe = vec![0u64; x.len()];
    let mut best = (-1.0, 0, *n.start());
    for nn in n.clone() {
        let nv = vec![nn; x.len()];
        k.lobe(&x, &nv, &mut lobe);
        for (i, &l) in lobe.iter().enumerate() {
            let e = (l as f64 - cs16(xf[i], nn as f64) * scale).abs();
            if e > best.0 {
                best = (e, x[i], nn);
            }
        }
    }
    best
}

/// Every config of the problem's space, in the fixed order of the search.
pub fn space(pr: &Problem) -> Vec<Config> {
    let f = pr.out_frac;
    let widths: Vec<u32> = (f..=f + pr.extra).collect();
    let mut out = Vec::new();
    let mut fr = [0u32; 4];
    for &fm in &widths {
        fr[0] = fm;
        for &a in &widths {
            for &b in &widths {
                for &c in &widths {
                    let fracs = [a, b, c, f];
                    for_rounds(pr, fm, fracs, &mut out);
                }
            }
        }
    }
    out
}

fn for_rounds(pr: &Problem, fm: u32, fracs: [u32; 4], out: &mut Vec<Config>) {
    let r = &pr.roundings;
    let nr = r.len();
    let total = nr.pow(5);
    for code in 0..total {
        let mut c = code;
        let mut pick = [Round::Trunc; 5];
        for p in pick.iter_mut() {
            *p = r[c % nr];
            c /= nr;
        }
        let mut cfg = Config::uniform(
            "opt",
            pr.in_frac,
            Round::Trunc,
            Model::Phong,
            Default::default(),
        );
        cfg.input = InputSpec { frac: pr.in_frac };
        cfg.coef_mul = None;
        cfg.mul = StageSpec::new(fm, pick[0]);
        for k in 0..4 {
            cfg.square[k] = StageSpec::new(fracs[k], pick[k + 1]);
        }
        if !pr.allow_truncation {
            out.push(cfg);
            continue;
        }
        let mut tmax = [0u32; 4];
        let mut p = fm;
        for k in 0..4 {
            tmax[k] = (2 * p).saturating_sub(fracs[k]);
            p = fracs[k];
        }
        for tc in 0..81u32 {
            let mut c2 = cfg.clone();
            let mut tc = tc;
            let mut dup = false;
            for (k, &tm) in tmax.iter().enumerate() {
                let choice = tc % 3;
                tc /= 3;
                let t = [0, tm / 2, tm][choice as usize];
                // the same t from two choices (tmax ≤ 1) is one config
                if choice > 0 && t == [0, tm / 2, tm][choice as usize - 1] {
                    dup = true;
                }
                if t > 0 {
                    c2.square[k].truncate = Some(t);
                    c2.square[k].compensation = Some(Compensation::Mean);
                }
            }
            if !dup {
                out.push(c2);
            }
        }
    }
}

/// The search's result.
#[derive(Debug, Clone)]
pub struct Found {
    /// The winner.
    pub config: Config,
    /// Its cost in bits.
    pub cost: u64,
    /// Its exhaustive max error in LSB and the (x, n) where it is reached.
    pub error: (f64, u64, u16),
    /// How many configs were swept.
    pub swept: usize,
}

/// The cheapest config of the space whose exhaustive error is ≤ the target; `Err` with the
/// closest config seen if none is.
pub fn search(
    pr: &Problem,
    mut progress: impl FnMut(usize, usize),
) -> Result<std::result::Result<Found, Found>> {
    pr.check()?;
    let mut cands: Vec<(u64, usize, Config)> = space(pr)
        .into_iter()
        .enumerate()
        .map(|(i, c)| (cost_bits(&c), i, c))
        .collect();
    cands.sort_by_key(|(cost, i, _)| (*cost, *i));
    let mut closest: Option<Found> = None;
    let total = cands.len();
    for (swept, (cost, _, c)) in cands.into_iter().enumerate() {
        progress(swept, total);
        let p = Pipeline::new(&c)?;
        let error = max_error_lsb(&p, &pr.n);
        let found = Found {
            config: c,
            cost,
            error,
            swept: swept + 1,
        };
        if error.0 <= pr.target_lsb {
            return Ok(Ok(found));
        }
        if closest.as_ref().is_none_or(|b| error.0 < b.error.0) {
            closest = Some(found);
        }
    }
    Ok(Err(closest.expect("the space is never empty")))
}
