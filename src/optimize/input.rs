//! The input's own quantization in a config's error (`--input-error`), and what it costs at
//! least at each input width.
//!
//! **The intervals.** The real input c = cos θ ∈ [0, 1] becomes the code k of UQ1.I
//! (`2^I + 1` codes, 0..=2^I). With h = 2^−I, the reals that map to k are, on the grid of
//! h/2 (the "half grid", codes j of UQ1.(I+1)):
//!
//! | mode | code k covers | end points (half-grid codes) |
//! |---|---|---|
//! | `exclude` | the code itself, x_k = k·h | 2k, 2k |
//! | `nearest` | [(k − ½)h, (k + ½)h] ∩ [0, 1] (half-way points belong to both codes) | max(2k − 1, 0), min(2k + 1, 2^(I+1)) |
//! | `trunc` | [k·h, (k + 1)h) ∩ [0, 1]; code 2^I is x = 1 alone | 2k, min(2k + 2, 2^(I+1)) |
//!
//! So at the ends, `nearest` gives code 0 the interval [0, h/2] and code 2^I [1 − h/2, 1];
//! `trunc` gives code 2^I − 1 the interval [1 − h, 1) (its supremum at 1 is used) and code 2^I
//! the point 1.
//!
//! **The error of a code** is the supremum over its interval of |lobe(k, n) − R(x, n)|. Both
//! references (cs_16 and cos^n) are continuous and non-decreasing in x, so |L − R(x)| over an
//! interval is largest at one of its end points: the error is `max(|L − R(lo)|, |L − R(hi)|)`,
//! exact from two reference values. With `exclude` it is today's |L − R(x_k)|.
//!
//! **The sweep** ([`max_error_quantized`]) takes every code × every n. The codes below
//! [`first_lit_code`] all have b = 0 after the clamp, so they share one lobe L₀; R being
//! monotone on the union of their intervals, their largest error is at code 0's lower end or
//! at the last unlit code's upper end: those two codes stand for all of them (and are the
//! smallest codes reaching it, see the function). The errors are formed in f64 (the reference
//! `b^16` or `x^n` from exact dyadic arguments: relative error below n·2^−53); every sample
//! within a window W = 2^(F−40) LSB of the maximum (far above that error) is rechecked with
//! exact dyadic arithmetic (`exact::reference` at the half-grid code), so the maximum and its
//! argmax are exact (ties: the smallest (n, code, end point)). With `stop_above` = E the run
//! stops at a sample whose exact error is > E. With `exclude` the function is
//! `sweep::max_error` itself (bit-identical to the full sweep's lobe statistic).
//!
//! **Bounds at a width** ([`quant_bound_lsb`], [`input_floor`]): R is convex as well, so its
//! largest rise over a half-interval of length δ (h/2 for `nearest`, h for `trunc`) is
//! R(1) − R(1 − δ) at the largest n: the datapath's analytic bound plus that rise bounds the
//! error with quantization. No F-bit lobe can do better at code k than
//! `min over integers L of max(|L − R(lo)|, |L − R(hi)|)` (about half the reference's spread
//! over the interval); its maximum over the top codes of every n is the width's floor.

use super::eval::first_lit_code;
use super::search::{impossible as reference_impossible, reference_floor, Floor};
use super::space::Cand;
use super::{Problem, Reference};
use crate::datapath::Pipeline;
use crate::error::{Error, Result};
use crate::exact::{self, Dyadic, Stat, Target};
use crate::kernel::Kernel;
use rayon::prelude::*;
use std::ops::RangeInclusive;
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
use std::sync::Mutex;

/// How the input's quantization counts in the error (`--input-error`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputError {
    /// The error at the input code (the input format is part of the problem, fixed).
    #[default]
    Exclude,
    /// The real input is rounded to the nearest code.
    Nearest,
    /// The real input is truncated to the code below.
    Trunc,
}

impl InputError {
    /// The three modes.
    pub const ALL: [InputError; 3] = [InputError::Exclude, InputError::Nearest, InputError::Trunc];

    /// `exclude`, `nearest` or `trunc`.
    pub fn name(self) -> &'static str {
        match self {
            InputError::Exclude => "exclude",
            InputError::Nearest => "nearest",
            InputError::Trunc => "trunc",
        }
    }

    /// Parse a mode name.
    ///
    /// ```
    /// use glint::optimize::InputError;
    /// assert_eq!(InputError::parse("nearest").unwrap(), InputError::Nearest);
    /// assert!(InputError::parse("round").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<InputError> {
        InputError::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                Error::Input(format!(
                    "'{s}' is not an input-error mode (allowed: exclude, nearest, trunc)"
                ))
            })
    }

    /// The end points of code `k`'s interval of UQ1.`f_in`, as codes of the half grid
    /// UQ1.(`f_in` + 1) (the table of the module docs).
    ///
    /// ```
    /// use glint::optimize::InputError;
    /// assert_eq!(InputError::Nearest.ends(0, 4), (0, 1));
    /// assert_eq!(InputError::Nearest.ends(16, 4), (31, 32));
    /// assert_eq!(InputError::Trunc.ends(15, 4), (30, 32));
    /// assert_eq!(InputError::Trunc.ends(16, 4), (32, 32));
    /// assert_eq!(InputError::Exclude.ends(5, 4), (10, 10));
    /// ```
    pub fn ends(self, k: u64, f_in: u32) -> (u64, u64) {
        let top = 2u64 << f_in;
        match self {
            InputError::Exclude => (2 * k, 2 * k),
            InputError::Nearest => ((2 * k).saturating_sub(1), (2 * k + 1).min(top)),
            InputError::Trunc => (2 * k, (2 * k + 2).min(top)),
        }
    }

    /// The longest half-interval (from the code to an end point) in half-grid steps.
    fn reach(self) -> u64 {
        match self {
            InputError::Exclude => 0,
            InputError::Nearest => 1,
            InputError::Trunc => 2,
        }
    }
}

/// The reference at half-grid code `j` of UQ1.`fh`, in f64: `b^16` or `x^n` from an exact
/// argument (relative error below n·2^−53).
#[inline]
fn ref_f64(r: Reference, j: u64, fh: u32, n: u16) -> f64 {
    let inv = (-(fh as f64)).exp2();
    match r {
        Reference::Cs16 => {
            let b = exact::cs16_base(j, fh, n);
            if b <= 0 {
                0.0
            } else {
                (b as f64 * inv / 16.0).powi(16)
            }
        }
        Reference::CosN => (j as f64 * inv).powi(n as i32),
    }
}

/// The exact signed error `L·2^−F − R(j / 2^fh)` in LSB of 2^−F.
fn exact_err(r: Reference, lobe: u64, f_out: u32, j: u64, fh: u32, n: u16) -> Dyadic {
    Dyadic::fixed(lobe as u128, f_out)
        .sub(&exact::reference(r, j, fh, n))
        .shl(f_out as i64)
}

/// What [`max_error_quantized`] found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QuantError {
    /// The mode.
    pub input_error: InputError,
    /// The exact max error in LSB of 2^−F (after an early exit: the exact error of a sample
    /// above the threshold, not necessarily the largest).
    pub max_lsb: f64,
    /// The input code of the maximum.
    pub x: u64,
    /// The exponent of the maximum.
    pub n: u16,
    /// The real input where it is reached: `at / 2^(I+1)` (an end point of the code's
    /// interval).
    pub at: u64,
    /// The signed error there, lobe − reference, in LSB.
    pub err_lsb: f64,
    /// The early-exit threshold given.
    pub stop_above: Option<f64>,
    /// Whether the run stopped at a sample over `stop_above`.
    pub stopped_early: bool,
    /// Nominal samples (codes × exponents).
    pub samples: u64,
}

/// One sample's f64 error: |e|, code, n, half-grid end point, signed e.
#[derive(Debug, Clone, Copy)]
struct Cand64 {
    abs: f64,
    x: u64,
    n: u16,
    j: u64,
}

impl Cand64 {
    fn key(&self) -> (u16, u64, u64) {
        (self.n, self.x, self.j)
    }
}

/// The exact checks of one run.
struct Exact<'a> {
    p: &'a Pipeline,
    r: Reference,
    f_out: u32,
    fh: u32,
}

impl Exact<'_> {
    fn err(&self, c: &Cand64) -> Dyadic {
        let lobe = self
            .p
            .eval(c.x, c.n, None)
            .expect("a code of the input")
            .lobe as u64;
        exact_err(self.r, lobe, self.f_out, c.j, self.fh, c.n)
    }
}

/// Samples within `2w` of the largest f64 error seen (the exact maximum is among them).
#[derive(Default)]
struct Near {
    max: f64,
    items: Vec<Cand64>,
}

impl Near {
    fn offer(&mut self, c: Cand64, w: f64) {
        if c.abs < self.max - 2.0 * w {
            return;
        }
        if c.abs > self.max {
            self.max = c.abs;
            if self.items.len() >= 64 {
                self.items.retain(|i| i.abs >= c.abs - 2.0 * w);
            }
        }
        self.items.push(c);
    }

    fn merge(mut self, o: Near, w: f64) -> Near {
        for c in o.items {
            self.offer(c, w);
        }
        self
    }
}

/// The exact max error of the lobe of `p` with the input's quantization `mode` over every
/// input code × every n of `n` (see the module docs for the intervals, the end-point argument
/// and the exact recheck); with `stop_above` = Some(E) it stops once a sample's exact error
/// is found above E. With [`InputError::Exclude`] it is `sweep::max_error` of the lobe
/// statistic.
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::optimize::{input::max_error_quantized, InputError, Reference};
/// let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
/// let ex = max_error_quantized(&p, 16..=40, Reference::Cs16, InputError::Exclude, None).unwrap();
/// let ne = max_error_quantized(&p, 16..=40, Reference::Cs16, InputError::Nearest, None).unwrap();
/// // the input's own quantization only adds
/// assert!(ne.max_lsb > ex.max_lsb);
/// let (lo, hi) = InputError::Nearest.ends(ne.x, 8);
/// assert!(lo <= ne.at && ne.at <= hi);
/// ```
pub fn max_error_quantized(
    p: &Pipeline,
    n: RangeInclusive<u16>,
    reference: Reference,
    mode: InputError,
    stop_above: Option<f64>,
) -> Result<QuantError> {
    crate::sweep::check_max_error_args(&n, stop_above)?;
    let (n_lo, n_hi) = (*n.start(), *n.end());
    let (f_in, f_out) = (p.f_in, p.sq[3].to);
    let samples = ((1u64 << f_in) + 1) * (n_hi - n_lo + 1) as u64;
    if mode == InputError::Exclude {
        let stat = Stat {
            target: Target::Lobe,
            reference,
        };
        let m = crate::sweep::max_error(p, n, stat, stop_above)?;
        let a = m.argmax.expect("a sweep has samples");
        return Ok(QuantError {
            input_error: mode,
            max_lsb: m.max_lsb,
            x: a.x,
            n: a.n,
            at: 2 * a.x,
            err_lsb: a.err_lsb,
            stop_above,
            stopped_early: m.stopped_early,
            samples,
        });
    }
    let run = Rows {
        k: Kernel::new(p),
        ex: Exact {
            p,
            r: reference,
            f_out,
            fh: f_in + 1,
        },
        mode,
        w: (f_out as f64 - 40.0).exp2(),
        scale: (f_out as f64).exp2(),
        stop_above,
        stop: AtomicBool::new(false),
        witness: Mutex::new(None),
    };
    let near = (n_lo..=n_hi)
        .into_par_iter()
        .map(|nn| run.row(nn))
        .reduce(Near::default, |a, b| a.merge(b, run.w));
    let done = |c: Cand64, e: &Dyadic, stopped| QuantError {
        input_error: mode,
        max_lsb: e.abs().to_f64(),
        x: c.x,
        n: c.n,
        at: c.j,
        err_lsb: e.to_f64(),
        stop_above,
        stopped_early: stopped,
        samples,
    };
    if let Some((c, e)) = run.witness.into_inner().unwrap() {
        return Ok(done(c, &e, true));
    }
    let mut best: Option<(Dyadic, Cand64, Dyadic)> = None;
    for c in near.items {
        let e = run.ex.err(&c);
        let a = e.abs();
        let better = match &best {
            None => true,
            Some((b, bc, _)) => a > *b || (a == *b && c.key() < bc.key()),
        };
        if better {
            best = Some((a, c, e));
        }
    }
    let (_, c, e) = best.expect("a sweep has samples");
    Ok(done(c, &e, false))
}

/// The per-row state of a quantized sweep.
struct Rows<'a> {
    k: Kernel,
    ex: Exact<'a>,
    mode: InputError,
    /// The recheck window in LSB.
    w: f64,
    /// 2^F.
    scale: f64,
    stop_above: Option<f64>,
    stop: AtomicBool,
    witness: Mutex<Option<(Cand64, Dyadic)>>,
}

impl Rows<'_> {
    const CHUNK: u64 = 4096;

    /// Every code of row `n` that can hold its maximum: codes 0 and x₀ − 1 for the unlit
    /// codes below x₀ (one lobe, R monotone over their union), then x₀..=2^I.
    fn row(&self, n: u16) -> Near {
        let fin = self.ex.fh - 1;
        let one = 1u64 << fin;
        let x0 = first_lit_code(fin, n);
        let mut near = Near::default();
        let mut spans = vec![];
        if x0 >= 2 {
            spans.push((0, 1));
            spans.push((x0 - 1, one + 1));
        } else {
            spans.push((0, one + 1));
        }
        let (mut x, mut nv, mut lobe) = (vec![], vec![], vec![]);
        for (a, b) in spans {
            let mut lo = a;
            while lo < b {
                if self.stop.load(Relaxed) {
                    return near;
                }
                let hi = (lo + Self::CHUNK).min(b);
                x.clear();
                x.extend(lo..hi);
                nv.clear();
                nv.resize(x.len(), n);
                lobe.clear();
                lobe.resize(x.len(), 0);
                self.k.lobe(&x, &nv, &mut lobe);
                for (&k, &l) in x.iter().zip(&lobe) {
                    self.sample(&mut near, k, l, n);
                }
                lo = hi;
            }
        }
        near
    }

    #[inline]
    fn sample(&self, near: &mut Near, k: u64, l: u64, n: u16) {
        let (r, fh) = (self.ex.r, self.ex.fh);
        let (jl, jh) = self.mode.ends(k, fh - 1);
        let lf = l as f64;
        let el = (lf - ref_f64(r, jl, fh, n) * self.scale).abs();
        let eh = (lf - ref_f64(r, jh, fh, n) * self.scale).abs();
        let c = if eh > el {
            Cand64 {
                abs: eh,
                x: k,
                n,
                j: jh,
            }
        } else {
            Cand64 {
                abs: el,
                x: k,
                n,
                j: jl,
            }
        };
        if let Some(e) = self.stop_above.filter(|&e| c.abs > e - self.w) {
            // the other end point may be the one over E when both are close
            for j in [jl, jh] {
                let cj = Cand64 { j, ..c };
                let d = exact_err(r, l, self.ex.f_out, j, fh, n);
                if d.abs() > Dyadic::from_f64(e).expect("finite") {
                    let mut w = self.witness.lock().unwrap();
                    if w.as_ref().is_none_or(|(o, _)| cj.key() < o.key()) {
                        *w = Some((cj, d));
                    }
                    self.stop.store(true, Relaxed);
                    return;
                }
            }
        }
        near.offer(c, self.w);
        // the other end point, when it is as far within the window (a tie to settle exactly)
        let other = if c.j == jh { el } else { eh };
        if jl != jh && other >= c.abs - 2.0 * self.w {
            let j = if c.j == jh { jl } else { jh };
            near.offer(Cand64 { abs: other, j, ..c }, self.w);
        }
    }
}

/// The largest rise of the reference over a half-interval of an `f_in`-bit input under
/// `mode`, over every n ≤ `n_hi`, in LSB of 2^−`f_out` (rounded up): R(1) − R(1 − δ) at
/// `n_hi` (R convex and non-decreasing in x, the rise non-decreasing in n). The analytic
/// bound plus this bounds the error with quantization.
pub fn quant_bound_lsb(r: Reference, mode: InputError, f_in: u32, f_out: u32, n_hi: u16) -> f64 {
    if mode == InputError::Exclude {
        return 0.0;
    }
    let (fh, top) = (f_in + 1, 2u64 << f_in);
    let rise = exact::reference(r, top, fh, n_hi)
        .sub(&exact::reference(r, top - mode.reach(), fh, n_hi))
        .shl(f_out as i64)
        .to_f64();
    rise * (1.0 + 1e-12)
}

/// A width's floor: no `f_out`-bit lobe has a smaller error with quantization `mode`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct InputFloor {
    /// The input width.
    pub in_frac: u32,
    /// The floor in LSB (less 1e-6 LSB for the f64 references).
    pub lsb: f64,
    /// Where: code, n, and the reference's range over the code's interval in LSB.
    pub x: u64,
    /// The exponent.
    pub n: u16,
    /// R at the interval's lower end, in LSB.
    pub r_lo: f64,
    /// R at its upper end, in LSB.
    pub r_hi: f64,
}

/// The least error an integer `L` can have against every value in `[a, b]`.
fn interval_floor(a: f64, b: f64) -> f64 {
    let m = 0.5 * (a + b);
    [m.floor(), m.ceil()]
        .into_iter()
        .map(|l| (l - a).abs().max((b - l).abs()))
        .fold(f64::INFINITY, f64::min)
}

/// The floor of input width `f_in` (see [`InputFloor`]) over the top 1024 codes of every n
/// of `n` (where the reference rises fastest); 0 with `exclude`.
pub fn input_floor(
    r: Reference,
    mode: InputError,
    f_in: u32,
    f_out: u32,
    n: RangeInclusive<u16>,
) -> InputFloor {
    let mut best = InputFloor {
        in_frac: f_in,
        lsb: 0.0,
        x: 1 << f_in,
        n: *n.start(),
        r_lo: 0.0,
        r_hi: 0.0,
    };
    if mode == InputError::Exclude {
        return best;
    }
    let (fh, one, scale) = (f_in + 1, 1u64 << f_in, (f_out as f64).exp2());
    for nn in n {
        for k in one.saturating_sub(1023)..=one {
            let (jl, jh) = mode.ends(k, f_in);
            let (a, b) = (
                ref_f64(r, jl, fh, nn) * scale,
                ref_f64(r, jh, fh, nn) * scale,
            );
            let f = interval_floor(a, b) - 1e-6;
            if f > best.lsb {
                best = InputFloor {
                    in_frac: f_in,
                    lsb: f,
                    x: k,
                    n: nn,
                    r_lo: a,
                    r_hi: b,
                };
            }
        }
    }
    best
}

/// The lower bounds and quantization bounds of every searched input width.
#[derive(Debug, Clone)]
pub struct Widths {
    /// The problem with its input widths narrowed to those whose floor allows the largest
    /// target.
    pub problem: Problem,
    /// Per width of `problem.in_fracs()`: the reference's floor (`search::reference_floor`
    /// at that width), the input floor and the quantization bound.
    per: Vec<(Floor, InputFloor, f64)>,
}

impl Widths {
    /// The widths of `pr` whose input floor is ≤ `largest` (the largest target), with their
    /// floors; `Err(floor of the widest)` when none is (every target is impossible, see
    /// [`input_impossible`]).
    pub fn new(pr: &Problem, largest: f64) -> std::result::Result<Widths, InputFloor> {
        let fl: Vec<InputFloor> = pr
            .in_fracs()
            .map(|i| input_floor(pr.reference, pr.input_error, i, pr.out_frac, pr.n.clone()))
            .collect();
        let ok: Vec<u32> = fl
            .iter()
            .filter(|f| f.lsb <= largest)
            .map(|f| f.in_frac)
            .collect();
        let (Some(&lo), Some(&hi)) = (ok.first(), ok.last()) else {
            return Err(*fl.last().expect("a width"));
        };
        let problem = Problem {
            in_frac: hi,
            in_frac_min: lo,
            ..pr.clone()
        };
        let per = fl
            .into_iter()
            .filter(|f| (lo..=hi).contains(&f.in_frac))
            .map(|f| {
                let at = Problem {
                    in_frac: f.in_frac,
                    in_frac_min: f.in_frac,
                    ..pr.clone()
                };
                let q = quant_bound_lsb(
                    pr.reference,
                    pr.input_error,
                    f.in_frac,
                    pr.out_frac,
                    *pr.n.end(),
                );
                (reference_floor(&at), f, q)
            })
            .collect();
        Ok(Widths { problem, per })
    }

    fn at(&self, in_frac: u32) -> &(Floor, InputFloor, f64) {
        &self.per[(in_frac - self.problem.in_frac_min) as usize]
    }

    /// The quantization bound of width `in_frac` (0 with `exclude`).
    pub fn quant(&self, in_frac: u32) -> f64 {
        self.at(in_frac).2
    }

    /// What the reference adds to a bound measured against cs_16 at width `in_frac`
    /// ([`super::search::Floor::approx_term`] of the width's floor).
    pub fn approx(&self, in_frac: u32) -> f64 {
        self.at(in_frac).0.approx_term()
    }

    /// Whether [`Widths::lower`] can reject a point (against cos^n, or with quantization).
    pub fn may_reject(&self) -> bool {
        self.per
            .iter()
            .any(|(f, i, _)| f.approx_lsb > 0.0 || i.lsb > 0.0)
    }

    /// A proven lower bound of point `c`'s error given its analytic bound.
    pub fn lower(&self, c: &Cand, bound: f64) -> f64 {
        let (f, i, _) = self.at(c.in_frac);
        f.of(bound).max(i.lsb)
    }

    /// For a target below every width's floor: why it is impossible.
    pub fn impossible(&self, pr: &Problem, least: f64) -> Option<String> {
        let all = self
            .per
            .iter()
            .all(|(f, i, _)| pr.target_lsb < f.of(least).max(i.lsb));
        if !all {
            return None;
        }
        let (f, i, _) = self.per.last().expect("a width");
        if i.lsb > f.of(least) {
            return Some(input_impossible(pr, pr.target_lsb, i));
        }
        let at = Problem {
            in_frac: i.in_frac,
            in_frac_min: i.in_frac,
            ..pr.clone()
        };
        reference_impossible(&at, f, least)
    }
}

/// Why `target` is impossible with quantization: the widest width's floor `f`, and the
/// narrowest input width that would allow it.
pub fn input_impossible(pr: &Problem, target: f64, f: &InputFloor) -> String {
    let need = (f.in_frac + 1..=*super::FRAC_RANGE.end()).find(|&i| {
        input_floor(pr.reference, pr.input_error, i, pr.out_frac, pr.n.clone()).lsb <= target
    });
    let hint = need.map_or(
        format!(
            "no input of up to {} bits allows it",
            super::FRAC_RANGE.end()
        ),
        |i| format!("it needs at least {i} input bits"),
    );
    format!(
        "a target of {target} LSB is impossible with input error {} at {} input bits: the input's quantization alone costs at least {:.4} LSB (code {:#x}, n {}: {} spans {:.4}..{:.4} LSB over the code's interval); {hint}",
        pr.input_error.name(),
        f.in_frac,
        f.lsb,
        f.x,
        f.n,
        pr.reference.name(),
        f.r_lo,
        f.r_hi
    )
}

/// The error with quantization of point `c` at one sample (code `x` of its width), in LSB
/// (f64): the larger of its interval's end points.
pub fn cand_error_at(
    c: &Cand,
    comp: &super::eval::Compensations,
    pr: &Problem,
    x: u64,
    n: u16,
) -> f64 {
    if pr.input_error == InputError::Exclude {
        return super::eval::cand_error_at(c, comp, pr.reference, x, n);
    }
    let l = super::eval::lobe_of(c, comp, x, n) as f64;
    let scale = (c.fracs[4] as f64).exp2();
    let (jl, jh) = pr.input_error.ends(x, c.in_frac);
    let fh = c.in_frac + 1;
    let e = |j| (l - ref_f64(pr.reference, j, fh, n) * scale).abs();
    e(jl).max(e(jh))
}

/// The input widths of `--in-frac`: `I` (with `exclude` that width alone, with `nearest` or
/// `trunc` every width from 4 up to I) or `A..=B` (those widths, `nearest` or `trunc`
/// only); as `(narrowest, widest)`. The range is checked by [`Problem::check`].
///
/// ```
/// use glint::optimize::{input::in_fracs, InputError};
/// assert_eq!(in_fracs("16", InputError::Exclude).unwrap(), (16, 16));
/// assert_eq!(in_fracs("16", InputError::Nearest).unwrap(), (4, 16));
/// assert_eq!(in_fracs("18..=20", InputError::Trunc).unwrap(), (18, 20));
/// assert!(in_fracs("18..20", InputError::Trunc).is_err());
/// assert!(in_fracs("x", InputError::Trunc).is_err());
/// ```
pub fn in_fracs(s: &str, mode: InputError) -> Result<(u32, u32)> {
    let bad = || {
        Error::Input(format!(
            "'{s}' is not an input width (allowed: I, or A..=B when the input error is nearest or trunc; widths within 4..=24)"
        ))
    };
    let num = |t: &str| t.trim().parse::<u32>().map_err(|_| bad());
    match s.split_once("..=") {
        Some((a, b)) => Ok((num(a)?, num(b)?)),
        None if mode == InputError::Exclude => num(s).map(|i| (i, i)),
        None => num(s).map(|i| (*super::FRAC_RANGE.start(), i)),
    }
}

/// The end point of code `x`'s interval where the lobe of `cfg` at `n` is farthest from the
/// reference, exactly: (half-grid code j, the real input j / 2^(I+1) in f64, the signed error
/// in LSB). With `exclude`, the code itself.
pub fn worst_end(
    cfg: &crate::datapath::Config,
    r: Reference,
    mode: InputError,
    x: u64,
    n: u16,
) -> Result<(u64, f64, f64)> {
    let p = Pipeline::new(cfg)?;
    let ex = Exact {
        p: &p,
        r,
        f_out: p.sq[3].to,
        fh: p.f_in + 1,
    };
    let (lo, hi) = mode.ends(x, p.f_in);
    let e = |j| ex.err(&Cand64 { abs: 0.0, x, n, j });
    let (el, eh) = (e(lo), e(hi));
    let (j, err) = if eh.abs() > el.abs() {
        (hi, eh)
    } else {
        (lo, el)
    };
    Ok((j, j as f64 / ((p.f_in + 1) as f64).exp2(), err.to_f64()))
}
