//! The lean max-error-only sweep: every input code × every n of a range, one statistic
//! (one value against one reference), only its maximum |error| and argmax, made exact like
//! the full sweep's ([`super::ExactChecked`]), with an optional early exit once some sample's
//! exact |error| exceeds a threshold.
//!
//! It runs the full exhaustive sweep's chunks, skip plan and f64 references (so its maximum
//! and argmax are the full sweep's bit for bit), but per row it evaluates only the value it
//! needs (the lobe alone for a lobe statistic), forms only the one reference (no cos^n for
//! cs_16) and reduces only the maximum ([`Kernel::row_max`]).

use super::exact::{certify_one, exact_at, Near};
use super::exhaustive::Buf;
use super::plan::{Ctx, Skip, SKIP_TOL};
use super::refs::CosPow;
use super::spec::{Mode, Spec};
use super::stats::{ArgMax, Stats};
use crate::datapath::{Pipeline, N_MAX, N_MIN};
use crate::error::{Error, Result};
use crate::exact::{Reference, Stat, Target};
use crate::kernel::stats::{MaxRow, Sample};
use crate::kernel::{Isa, Kernel};
use rayon::prelude::*;
use serde::Serialize;
use std::ops::RangeInclusive;
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
use std::sync::Mutex;

/// What [`max_error`] found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaxError {
    /// The statistic (value and reference).
    pub stat: Stat,
    /// max |error| in LSBs: the full sweep's `max_lsb` of this statistic (exact when
    /// `exact_checked`). After an early exit: the exact |error| of `argmax`, above the
    /// threshold (not necessarily the largest).
    pub max_lsb: f64,
    /// Where it is (ties: the smallest `(n, x, nl)`), with its signed error.
    pub argmax: Option<ArgMax>,
    /// Whether `max_lsb` and `argmax` are exact (rechecked like the full sweep's).
    pub exact_checked: bool,
    /// The early-exit threshold given, in LSBs.
    pub stop_above: Option<f64>,
    /// Whether the run stopped early at a sample whose exact |error| exceeds `stop_above`.
    pub stopped_early: bool,
    /// Whether the run was redone without skipping unlit codes (a maximum could have hidden
    /// among them).
    pub reran_unskipped: bool,
    /// Nominal samples of the range (codes × exponents), skipped ones included.
    pub samples: u64,
}

impl MaxError {
    /// Whether the exact maximum |error| exceeds `e` LSBs (`None` when not exact and too
    /// close to tell).
    pub fn exceeds(&self, e: f64) -> Option<bool> {
        (self.exact_checked || self.stopped_early).then_some(self.max_lsb > e)
    }
}

/// The statistic of a sweep field name (`lobe_cs16`, `lobe_cos_n`, `out_cs16`, `out_cos_n`).
///
/// ```
/// use glint::sweep::stat_by_name;
/// assert_eq!(stat_by_name("out_cs16").unwrap().name(), "out_cs16");
/// assert!(stat_by_name("lobe").is_err());
/// ```
pub fn stat_by_name(name: &str) -> Result<Stat> {
    Stat::ALL
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or_else(|| {
            Error::Input(format!(
                "statistic '{name}' is unknown (allowed lobe_cs16, lobe_cos_n, out_cs16, out_cos_n)"
            ))
        })
}

/// max |error| and its argmax of one statistic over every input code × every n in `n`,
/// bit-identical to the `max_lsb` and `argmax` of an exhaustive [`super::run_config`] over
/// the same range, on all cores. With `stop_above` = Some(E) the run ends as soon as some
/// sample's exact |error| is found above E.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, exact::Stat, sweep::{max_error, run_config, Mode, Shard, Spec}};
/// let cfg = Config::preset("q8").unwrap();
/// let p = Pipeline::new(&cfg).unwrap();
/// let m = max_error(&p, 16..=80, Stat::ALL[2], None).unwrap();
/// let spec = Spec { n_lo: 16, n_hi: 80, mode: Some(Mode::Exhaustive), ..Spec::default() };
/// let full = run_config(&cfg, &spec, Shard::ALL, &|_| {}).unwrap();
/// assert_eq!(m.max_lsb.to_bits(), full.acc.out_cs16.max_lsb.to_bits());
/// assert_eq!(m.argmax, full.acc.out_cs16.argmax);
/// assert!(m.exact_checked && m.max_lsb > 0.0);
/// let s = max_error(&p, 16..=80, Stat::ALL[2], Some(m.max_lsb / 2.0)).unwrap();
/// assert!(s.exceeds(m.max_lsb / 2.0).unwrap());
/// ```
pub fn max_error(
    p: &Pipeline,
    n: RangeInclusive<u16>,
    stat: Stat,
    stop_above: Option<f64>,
) -> Result<MaxError> {
    max_error_on(p, n, stat, stop_above, Isa::detect())
}

/// The arguments of a max-error sweep: a non-empty n range within `N_MIN..=N_MAX` and a
/// finite threshold ≥ 0.
pub(crate) fn check_args(n: &RangeInclusive<u16>, stop_above: Option<f64>) -> Result<()> {
    let (n_lo, n_hi) = (*n.start(), *n.end());
    if !(N_MIN <= n_lo && n_lo <= n_hi && n_hi <= N_MAX) {
        return Err(Error::Input(format!(
            "n range {n_lo}..={n_hi}: allowed {N_MIN} <= lo <= hi <= {N_MAX}"
        )));
    }
    if let Some(e) = stop_above.filter(|e| !(*e >= 0.0 && e.is_finite())) {
        return Err(Error::Input(format!(
            "stop threshold {e}: allowed a finite number >= 0 (LSBs)"
        )));
    }
    Ok(())
}

/// [`max_error`] on a given ISA (for tests comparing the paths).
#[doc(hidden)]
pub fn max_error_on(
    p: &Pipeline,
    n: RangeInclusive<u16>,
    stat: Stat,
    stop_above: Option<f64>,
    isa: Isa,
) -> Result<MaxError> {
    check_args(&n, stop_above)?;
    let (n_lo, n_hi) = (*n.start(), *n.end());
    let isa_err = || Error::Input(format!("ISA {} is not available here", isa.name()));
    let spec = Spec {
        n_lo,
        n_hi,
        mode: Some(Mode::Exhaustive),
        ..Spec::default()
    };
    let mut ctx = Ctx::new(p, &spec);
    ctx.k = Kernel::with_isa(p, isa).ok_or_else(isa_err)?;
    ctx.window = ctx.windows();
    let first = Run::new(&ctx, stat, stop_above);
    let part = first.all();
    let tol = if stat.reference == Reference::Cs16 {
        0.0
    } else {
        SKIP_TOL
    };
    if first.stopped() || !(part.skip.bad || (part.skip.any && part.st.max_lsb <= tol)) {
        return Ok(first.finish(part, false));
    }
    // a skipped sample might hold the maximum (or the plan was wrong): redo without skipping
    ctx.cut.clear();
    let again = Run::new(&ctx, stat, stop_above);
    let part = again.all();
    Ok(again.finish(part, true))
}

/// One max-only run of a config.
struct Run<'a> {
    ctx: &'a Ctx,
    stat: Stat,
    /// The index of `stat` in [`Stat::ALL`].
    k: usize,
    stop_above: Option<f64>,
    stop: AtomicBool,
    /// A sample whose exact |error| exceeds `stop_above`.
    witness: Mutex<Option<ArgMax>>,
}

/// What a chunk (or a merge of chunks) of a max-only run produced.
#[derive(Debug, Default)]
struct MaxPart {
    /// Only `max_lsb` and `argmax` are used; `count` is the measured samples.
    st: Stats,
    near: Near,
    skip: Skip,
}

impl MaxPart {
    fn merge(mut self, o: MaxPart) -> MaxPart {
        self.st.merge(&o.st);
        self.near.merge(&o.near);
        self.skip = self.skip.or(o.skip);
        self
    }
}

impl Run<'_> {
    fn new(ctx: &Ctx, stat: Stat, stop_above: Option<f64>) -> Run<'_> {
        Run {
            ctx,
            stat,
            k: Stat::ALL.iter().position(|&s| s == stat).unwrap(),
            stop_above,
            stop: AtomicBool::new(false),
            witness: Mutex::new(None),
        }
    }

    fn stopped(&self) -> bool {
        self.stop.load(Relaxed)
    }

    fn all(&self) -> MaxPart {
        let ctx = self.ctx;
        let narrow = match self.stat.target {
            Target::Lobe => ctx.k.lobe_is_narrow(),
            Target::Output => ctx.k.eval_fits_u32(),
        };
        ctx.chunks()
            .into_par_iter()
            .map(|c| {
                let super::plan::Chunk::Block { lo, hi, n_lo, n_hi } = c else {
                    unreachable!("an exhaustive sweep has only blocks")
                };
                if narrow {
                    self.block::<u32>(lo, hi, n_lo, n_hi)
                } else {
                    self.block::<u64>(lo, hi, n_lo, n_hi)
                }
            })
            .reduce(MaxPart::default, MaxPart::merge)
    }

    fn finish(self, mut part: MaxPart, reran: bool) -> MaxError {
        let ctx = self.ctx;
        let samples = (ctx.one + 1) * (ctx.spec.n_hi - ctx.spec.n_lo + 1) as u64;
        let base = MaxError {
            stat: self.stat,
            max_lsb: part.st.max_lsb,
            argmax: part.st.argmax,
            exact_checked: false,
            stop_above: self.stop_above,
            stopped_early: false,
            reran_unskipped: reran,
            samples,
        };
        if let Some(w) = self.witness.into_inner().unwrap() {
            return MaxError {
                max_lsb: w.err_lsb.abs(),
                argmax: Some(w),
                exact_checked: true,
                stopped_early: true,
                ..base
            };
        }
        let uncertain = certify_one(ctx, &mut part.st, &mut part.near, self.stat);
        MaxError {
            max_lsb: part.st.max_lsb,
            argmax: part.st.argmax,
            exact_checked: uncertain == 0.0,
            ..base
        }
    }

    /// One exhaustive chunk, the rows laid out like [`Ctx::block`]'s.
    fn block<O: Buf>(&self, lo: u64, hi: u64, n_lo: u16, n_hi: u16) -> MaxPart {
        let ctx = self.ctx;
        let mut part = MaxPart {
            near: Near::new(ctx.window[self.k]),
            ..MaxPart::default()
        };
        let lay = ctx.layout(lo, hi, n_lo, n_hi);
        let base = lay.base;
        let len = (hi - base) as usize;
        let inv = 1.0 / ctx.one as f64;
        let xf: Vec<f64> = (base..hi).map(|x| x as f64 * inv).collect();
        let d: Vec<f64> = xf.iter().map(|&x| 1.0 - x).collect();
        let x: Vec<O> = (base..hi).map(O::from_u64).collect();
        let mut cos = (self.stat.reference == Reference::CosN).then(|| CosPow::new(xf, n_lo));
        let nl = ctx.nl_one.map(|v| vec![O::from_u64(v); len]);
        let mut nb = vec![0u16; len];
        let (mut lobe, mut out) = (vec![O::default(); len], vec![O::default(); len]);
        let cs16 = self.stat.reference == Reference::Cs16;
        for n in n_lo..=n_hi {
            if self.stopped() {
                break;
            }
            let (s, r0, first) = lay.row(ctx, n);
            // vs cs_16 the known-zero codes have error +0: only the rest is evaluated
            let q = if cs16 { lay.known_zero(ctx, n, r0) } else { 0 };
            let e0 = r0 + q;
            nb[e0..].fill(n);
            let (xq, nbq) = (&x[e0..], &nb[e0..]);
            let (c, scale, v) = match self.stat.target {
                Target::Lobe => {
                    lobe[r0..e0].fill(O::default());
                    O::lobe(&ctx.k, xq, nbq, &mut lobe[e0..]);
                    (1.0, ctx.lobe_scale, &lobe[r0..])
                }
                Target::Output => {
                    let nl = nl.as_ref().map(|v| &v[e0..]);
                    out[r0..e0].fill(O::default());
                    O::eval(&ctx.k, xq, nbq, nl, &mut lobe[e0..], &mut out[e0..]);
                    (ctx.coef[(n - N_MIN) as usize], ctx.out_scale, &out[r0..])
                }
            };
            if s > lo {
                part.skip.any = true;
            }
            if s > lo || q > 0 {
                // the highest code assumed unlit (lobe and output are monotone in x)
                part.skip.bad |= v[q].to_u64() != 0;
            }
            let row = |from: usize| MaxRow {
                v: &v[from..],
                d: &d[r0 + from..],
                cpow: cos.as_ref().map_or(&[][..], |c| &c.values()[r0 + from..]),
                a: n as f64 / 16.0,
                c,
                scale,
            };
            let x0 = base + (r0 + first) as u64;
            let known = q.saturating_sub(first);
            let rest = row(first + known);
            let bits = ctx.k.row_max(&rest);
            if known == 0 || self.zeros_change_nothing(&part, f64::from_bits(bits)) {
                part.st.count += known as u64;
                self.add_row(&mut part, &rest, bits, x0 + known as u64, n);
            } else {
                let full = row(first);
                self.add_row(&mut part, &full, ctx.k.row_max(&full), x0, n);
            }
            if let Some(c) = cos.as_mut() {
                c.step();
            }
        }
        part
    }

    /// Whether a row whose first samples have error +0 and whose other samples have the
    /// maximum |error| `m` gives the same as those others alone: `m` is above 0 (no +0 can be
    /// or tie the maximum; false for NaN) and, if the row holds candidates for the exact
    /// maximum, +0 is below the candidate threshold (offering it would change nothing).
    fn zeros_change_nothing(&self, part: &MaxPart, m: f64) -> bool {
        let seen = f64::from_bits(self.ctx.seen[self.k].load(Relaxed));
        m > 0.0 && (!part.near.wants(m, seen) || part.near.threshold() > 0.0)
    }

    /// Reduce one row (codes from `x0` on, at `n`) into `part`: its maximum and argmax, the
    /// candidates for the exact maximum, and the early exit.
    /// `bits` is the row's maximum ([`Kernel::row_max`]).
    fn add_row<O: Sample>(&self, part: &mut MaxPart, row: &MaxRow<O>, bits: u64, x0: u64, n: u16) {
        let ctx = self.ctx;
        let len = row.v.len();
        part.st.count += len as u64;
        if len == 0 {
            return;
        }
        let m = f64::from_bits(bits);
        let nl = ctx.nl_one;
        let seen = &ctx.seen[self.k];
        if part.near.wants(m, f64::from_bits(seen.load(Relaxed))) {
            for i in 0..len {
                part.near.offer(row.error(i), x0 + i as u64, n, nl);
            }
            seen.fetch_max(part.near.max().to_bits(), Relaxed);
        }
        if m.is_nan() {
            // NaN errors are passed over one by one, as by `Stats::add`
            for i in 0..len {
                part.st.add(row.error(i), x0 + i as u64, n, nl);
            }
            part.st.count -= len as u64;
            return;
        }
        let better = match part.st.argmax {
            None => true,
            Some(am) => m > part.st.max_lsb || (m == part.st.max_lsb && am.n > n),
        };
        if !better {
            return;
        }
        let i = (0..len)
            .find(|&i| row.error(i).abs().to_bits() == bits)
            .expect("the row maximum is one of its errors");
        let cand = ArgMax {
            x: x0 + i as u64,
            n,
            nl,
            err_lsb: row.error(i),
        };
        part.st.merge(&Stats {
            max_lsb: m,
            argmax: Some(cand),
            ..Stats::default()
        });
        if let Some(e) = self.stop_above.filter(|&e| m > e) {
            self.check_stop(&cand, e);
        }
    }

    /// Recheck `cand` exactly; stop the run when its |error| exceeds `e`.
    fn check_stop(&self, cand: &ArgMax, e: f64) {
        if let Some(err) = exact_at(self.ctx, cand, self.stat).filter(|v| v.abs() > e) {
            let mut w = self.witness.lock().unwrap();
            let c = ArgMax {
                err_lsb: err,
                ..*cand
            };
            if w.is_none_or(|o| c.key() < o.key()) {
                *w = Some(c);
            }
            self.stop.store(true, Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::plan::Ctx;
    use super::super::spec::{Mode, Spec};
    use super::Run;
    use crate::datapath::{Config, Pipeline, N_MIN};
    use crate::exact::Stat;

    /// Vs cs_16 the known-zero codes are not evaluated: the maximum and argmax equal those of
    /// evaluating them, and a zero cutoff planted into the lit codes is caught.
    #[test]
    fn known_zero_codes_change_nothing_and_a_wrong_cutoff_is_caught() {
        let p = Pipeline::new(&Config::preset("q10").unwrap()).unwrap();
        let spec = Spec {
            n_lo: 16,
            n_hi: 150,
            mode: Some(Mode::Exhaustive),
            ..Spec::default()
        };
        for stat in [Stat::ALL[0], Stat::ALL[2]] {
            let mut ctx = Ctx::new(&p, &spec);
            ctx.window = ctx.windows();
            let zero = ctx.zero.clone();
            let with = Run::new(&ctx, stat, None).all();
            assert!(!with.skip.bad);
            ctx.zero = ctx.cut.clone();
            let without = Run::new(&ctx, stat, None).all();
            assert_eq!(with.st, without.st, "{}", stat.name());
            assert_eq!(with.near.max(), without.near.max(), "{}", stat.name());
            ctx.zero = zero;
            ctx.zero[(100 - N_MIN) as usize] = p.first_lit(100) + 1;
            assert!(Run::new(&ctx, stat, None).all().skip.bad, "{}", stat.name());
        }
    }
}
