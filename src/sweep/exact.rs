//! The maxima made exact: every sample whose f64-measured error could be the exact maximum
//! (within the proven bounds of `docs/exactness.md`) is kept as a candidate while the sweep
//! runs ([`Near`]), and at the end of a run the candidates are rechecked exactly
//! ([`certify`]): each statistic's `max_lsb` and `argmax` become the exact maximum |error|
//! (rounded to the nearest f64) and its input.
//!
//! With `W` a bound on `|e_f64 − e|` over the config's samples (in LSBs, the per-width bound
//! of each reference, scaled through the coefficient for the output) and `M` the f64
//! maximum, the exact maximum is at least `M − W − u·M` (the f64 argmax's exact error), and a
//! sample can reach it only if `|e_f64| ≥ M − 2W − 4u·M` ([`Near::threshold`]). Candidates
//! are capped at [`CAP`] (the largest kept; if a dropped one reaches the threshold the
//! statistic stays f64-measured and [`ExactChecked::max_argmax`] is false). The exact and
//! faithful counts are not rechecked ([`ExactChecked::counts`] is false).
//!
//! Among candidates whose exact errors round to the same f64, the maximum is the one with
//! the larger exact |error|, then the smaller (n, x, nl) ([`wins_tie`]); a merge of shards
//! breaks such ties the same way ([`settle_equal_maxima`]).

use super::plan::Ctx;
use super::state::Acc;
use super::stats::{ArgMax, Stats};
use super::N_GROUP;
use crate::datapath::{Config, Pipeline, N_MIN};
use crate::exact::{
    check, exact_error, f64_ref_error_bound, measured, Dyadic, F64Form, Prepared, Sample, Stat, U,
};
use serde::{Deserialize, Serialize};

/// The most candidates kept per statistic.
pub const CAP: usize = 4096;

/// Which figures of a config's run were rechecked exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ExactChecked {
    /// The four maxima and their arguments are exact (every candidate rechecked).
    pub max_argmax: bool,
    /// The exact and faithful counts are exact (not done: they are f64-classified).
    pub counts: bool,
    /// Per statistic ([`Stat::ALL`]'s order) that was not certified: an upper bound of its
    /// exact maximum (0 when certified). A merge of shards is certified when every such
    /// bound lies below the merged maximum (the maximum then comes from a certified shard).
    #[serde(default, skip_serializing_if = "all_zero")]
    pub uncertain: [f64; 4],
}

impl ExactChecked {
    /// Leave open the statistics whose maximum might be among a shard's skipped samples:
    /// `bound[k] > 0` bounds those samples' |error| (see `Acc::skipped_bounds`). The exact
    /// maximum of such a statistic is at most the larger of its certified maximum and that
    /// bound, so the statistic is uncertain with at least that bound.
    pub(super) fn leave_open(&mut self, bound: [f64; 4], max: [f64; 4]) {
        for k in 0..4 {
            if bound[k] > 0.0 {
                self.uncertain[k] = self.uncertain[k].max(bound[k]).max(max[k]);
            }
        }
        self.max_argmax = self.uncertain.iter().all(|&u| u == 0.0);
    }
}

fn all_zero(v: &[f64; 4]) -> bool {
    v.iter().all(|&x| x == 0.0)
}

/// The candidates for one statistic's exact maximum (see the module docs).
#[derive(Debug, Clone, Default)]
pub(super) struct Near {
    /// 2W of the module docs.
    window: f64,
    /// The running f64 maximum |error|.
    max: f64,
    items: Vec<ArgMax>,
    /// The largest |error| dropped by the cap (−1: none).
    dropped: f64,
}

impl Near {
    pub(super) fn new(window: f64) -> Near {
        Near {
            window,
            max: 0.0,
            items: vec![],
            dropped: -1.0,
        }
    }

    /// `M − 2W − 4u·M` at the running maximum.
    pub(super) fn threshold(&self) -> f64 {
        self.max - self.window - 4.0 * U * self.max
    }

    /// The threshold given that some sample of the sweep reached `seen`: samples below it
    /// cannot be candidates.
    #[inline]
    pub(super) fn threshold_at(&self, seen: f64) -> f64 {
        let m = self.max.max(seen);
        m - self.window - 4.0 * U * m
    }

    /// Whether a row whose largest |error| is `row_max` can hold a candidate, given that
    /// some sample of the sweep reached `seen`.
    #[inline]
    pub(super) fn wants(&self, row_max: f64, seen: f64) -> bool {
        // NaN rows are scanned (their samples are skipped one by one)
        row_max.is_nan() || row_max >= self.threshold_at(seen)
    }

    /// The running maximum.
    pub(super) fn max(&self) -> f64 {
        self.max
    }

    /// Offer one sample.
    #[inline]
    pub(super) fn offer(&mut self, e: f64, x: u64, n: u16, nl: Option<u64>) {
        let a = e.abs();
        if a.is_nan() {
            return;
        }
        if a > self.max {
            self.max = a;
        }
        // a sample at or below a dropped one is never needed: if the final threshold lies
        // at or below the dropped |error| the statistic is not certified anyway, otherwise
        // the sample is below that threshold too (and the candidates beyond CAP reaching the
        // threshold are found as before: every one of them is above what was dropped)
        if a >= self.threshold() && a > self.dropped {
            self.items.push(ArgMax {
                x,
                n,
                nl,
                err_lsb: e,
            });
            if self.items.len() > 2 * CAP {
                self.prune();
            }
        }
    }

    /// Drop what is below the threshold, and the smallest beyond [`CAP`].
    fn prune(&mut self) {
        let t = self.threshold();
        let d = self.dropped;
        self.items
            .retain(|c| c.err_lsb.abs() >= t && c.err_lsb.abs() > d);
        if self.items.len() > CAP {
            // the CAP largest (a total order: larger |error|, then smaller key) in linear
            // time; their order does not matter ([`certify_one`] takes the best of all)
            self.items.select_nth_unstable_by(CAP, |a, b| {
                b.err_lsb
                    .abs()
                    .total_cmp(&a.err_lsb.abs())
                    .then(a.key().cmp(&b.key()))
            });
            self.dropped = self.dropped.max(self.items[CAP].err_lsb.abs());
            self.items.truncate(CAP);
        }
    }

    pub(super) fn merge(&mut self, o: &Near) {
        self.window = self.window.max(o.window);
        self.max = self.max.max(o.max);
        self.dropped = self.dropped.max(o.dropped);
        self.items.extend_from_slice(&o.items);
        self.prune();
    }
}

impl Ctx {
    /// 2W per statistic (lobe vs cs_16, lobe vs cos^n, output vs c·cs_16, output vs c·cos^n):
    /// the per-width bounds of the f64 references (`exact::f64_ref_error_bound`) as the sweep
    /// forms them (exhaustive: cos^n restarted every [`N_GROUP`] exponents; sampled and hard
    /// cases: `exp(n·ln x)`), the output's through the coefficient (at most two rounded
    /// products, N·L ≤ 1).
    pub(super) fn windows(&self) -> [f64; 4] {
        let f = self.p.f_in;
        let exhaustive = matches!(self.mode, super::Mode::Exhaustive);
        let g2 = 2.0 * U / (1.0 - 2.0 * U);
        let tiny = f64::from_bits(1);
        let mut w = [0.0f64; 4];
        for n in self.spec.n_lo..=self.spec.n_hi {
            let steps = if exhaustive {
                (n - self.spec.n_lo) % N_GROUP
            } else {
                0
            };
            let cs = f64_ref_error_bound(f, n, F64Form::Cs16).abs;
            let cos = f64_ref_error_bound(f, n, F64Form::CosNExpLn { steps }).abs;
            let c = self.coef[(n - N_MIN) as usize];
            for (k, b) in [cs, cos].into_iter().enumerate() {
                w[k] = w[k].max(b * self.lobe_scale);
                let o = (c * (b * (1.0 + g2) + g2) + tiny) * self.out_scale;
                w[k + 2] = w[k + 2].max(o);
            }
        }
        w.map(|v| 2.0 * v * (1.0 + 1e-9))
    }
}

/// Recheck the candidates exactly and put the exact maxima into `stats` (in
/// [`Stat::ALL`]'s order). Returns whether every statistic was certified.
pub(super) fn certify(ctx: &Ctx, stats: [&mut Stats; 4], near: &mut [Near; 4]) -> ExactChecked {
    let mut uncertain = [0.0f64; 4];
    for (k, ((st, nr), stat)) in stats
        .into_iter()
        .zip(near.iter_mut())
        .zip(Stat::ALL)
        .enumerate()
    {
        uncertain[k] = certify_one(ctx, st, nr, stat);
    }
    ExactChecked {
        max_argmax: uncertain.iter().all(|&u| u == 0.0),
        counts: false,
        uncertain,
    }
}

/// The exact error of sample (x, n, nl) for `stat` (`None` if it cannot be measured).
pub(super) fn exact_at(ctx: &Ctx, c: &ArgMax, stat: Stat) -> Option<f64> {
    let s = Sample {
        x: c.x,
        n: c.n,
        nl: c.nl,
    };
    let m = measured(&ctx.p, &s, stat.target)
        .and_then(Prepared::new)
        .ok()?;
    Some(check(&m, stat.reference, s.x, ctx.p.f_in, s.n).err)
}

/// [`certify`] for one statistic: puts the exact maximum into `st` and returns 0, or returns
/// an upper bound of the exact maximum when it is not certified.
pub(super) fn certify_one(ctx: &Ctx, st: &mut Stats, nr: &mut Near, stat: Stat) -> f64 {
    // the exact maximum is at most M + W (+ u·M)
    let up = (nr.max + nr.window + 4.0 * U * nr.max).max(f64::MIN_POSITIVE);
    nr.prune();
    if st.count == 0 {
        return 0.0;
    }
    // a threshold ≤ 0 would take in the skipped codes (added in bulk, never offered)
    if nr.dropped >= nr.threshold() || nr.items.is_empty() || nr.threshold() <= 0.0 {
        return up;
    }
    let mut all = true;
    let mut best: Option<(f64, ArgMax)> = None;
    for c in &nr.items {
        let Some(err) = exact_at(ctx, c, stat) else {
            all = false;
            continue;
        };
        let a = err.abs();
        let cand = ArgMax { err_lsb: err, ..*c };
        let better = match &best {
            None => true,
            Some((b, am)) => a > *b || (a == *b && wins_tie(&ctx.p, stat, &cand, am)),
        };
        if better {
            best = Some((a, cand));
        }
    }
    if let Some((a, am)) = best {
        st.max_lsb = a;
        st.argmax = Some(am);
    }
    if all {
        0.0
    } else {
        up
    }
}

/// Of two inputs whose |errors| round to the same f64: `a` goes first when its exact
/// |error| is larger, or when both are equal (or unknown) and its (n, x, nl) is smaller.
pub(super) fn tie_order(
    a: (Option<&Dyadic>, (u16, u64, u64)),
    b: (Option<&Dyadic>, (u16, u64, u64)),
) -> bool {
    match (a.0, b.0) {
        (Some(x), Some(y)) if x != y => x > y,
        _ => a.1 < b.1,
    }
}

/// The exact |error| of a candidate for `stat` (`None` when it cannot be computed).
fn exact_abs(p: &Pipeline, stat: Stat, c: &ArgMax) -> Option<Dyadic> {
    let s = Sample {
        x: c.x,
        n: c.n,
        nl: c.nl,
    };
    exact_error(p, &s, stat).ok().map(|e| e.abs())
}

/// Whether candidate `c` goes before `best` when their |errors| round to the same f64
/// ([`tie_order`], exact errors computed with big integers: this is rare).
pub(super) fn wins_tie(p: &Pipeline, stat: Stat, c: &ArgMax, best: &ArgMax) -> bool {
    if c.key() == best.key() {
        return false;
    }
    let (ea, eb) = (exact_abs(p, stat, c), exact_abs(p, stat, best));
    tie_order((ea.as_ref(), c.key()), (eb.as_ref(), best.key()))
}

/// The four statistics of an accumulator, in [`Stat::ALL`]'s order.
fn stats_of(a: &Acc) -> [&Stats; 4] {
    [&a.lobe_cs16, &a.lobe_cos_n, &a.out_cs16, &a.out_cos_n]
}

/// Before `o` is merged into `acc`: per statistic, both arguments where the two have the same
/// maximum at different inputs.
pub(super) fn equal_maxima(acc: &Acc, o: &Acc) -> [Option<(ArgMax, ArgMax)>; 4] {
    let (a, b) = (stats_of(acc), stats_of(o));
    std::array::from_fn(|k| match (a[k].argmax, b[k].argmax) {
        (Some(x), Some(y)) if a[k].max_lsb == b[k].max_lsb && x.key() != y.key() => Some((x, y)),
        _ => None,
    })
}

/// After the merge: such a maximum goes to the input [`wins_tie`] puts first, as
/// [`certify`] picks it in one run, so shards merge to the unsharded result.
pub(super) fn settle_equal_maxima(
    cfg: &Config,
    acc: &mut Acc,
    pairs: [Option<(ArgMax, ArgMax)>; 4],
) {
    if pairs.iter().all(Option::is_none) {
        return;
    }
    let Ok(p) = Pipeline::new(cfg) else { return };
    let stats = [
        &mut acc.lobe_cs16,
        &mut acc.lobe_cos_n,
        &mut acc.out_cs16,
        &mut acc.out_cos_n,
    ];
    for ((st, pair), stat) in stats.into_iter().zip(pairs).zip(Stat::ALL) {
        if let Some((a, b)) = pair {
            let first = if wins_tie(&p, stat, &b, &a) { b } else { a };
            st.argmax = Some(first);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{tie_order, Near, CAP};
    use crate::exact::Dyadic;

    #[test]
    fn equal_rounded_maxima_go_to_the_larger_exact_error_then_the_smaller_input() {
        // 1 + 2^-60 and 1 round to the same f64
        let big = "1152921504606846977/2^60".parse::<Dyadic>().unwrap();
        let one = Dyadic::int(1);
        assert_eq!(big.to_f64(), one.to_f64());
        let (hi, lo) = ((20, 5, 0), (16, 3, 0));
        for (a, b, first) in [
            // the larger exact error wins although its (n, x) is larger
            ((Some(&big), hi), (Some(&one), lo), true),
            ((Some(&one), lo), (Some(&big), hi), false),
            // equal exact errors (or unknown ones): the smaller (n, x, nl)
            ((Some(&one), lo), (Some(&one), hi), true),
            ((Some(&one), hi), (Some(&one), lo), false),
        ] {
            assert_eq!(tie_order(a, b), first, "{a:?} {b:?}");
        }
        assert!(tie_order((None, (16, 9, 0)), (Some(&big), (17, 0, 0))));
    }

    /// With more candidates than CAP in play, the candidates kept and whether one reaching the
    /// final threshold was dropped are what the samples alone decide (every sample reaching
    /// the threshold kept when at most CAP do, else a dropped one reaching it), whatever the
    /// order of the samples and the merge tree.
    #[test]
    fn capped_candidates_do_not_depend_on_order_or_merges() {
        let mut rng = crate::rng::SplitMix64::new(7);
        for (samples, window) in [(3 * CAP, 0.5), (3 * CAP, 0.001), (20 * CAP, 0.01)] {
            // errors in [0, 1) LSB, many of them near the top
            let errs: Vec<f64> = (0..samples)
                .map(|_| 1.0 - (rng.below(1 << 20) as f64 / (1 << 20) as f64).powi(3))
                .collect();
            let run = |parts: usize, rev: bool| {
                let mut all = Near::new(window);
                let mut order: Vec<usize> = (0..samples).collect();
                if rev {
                    order.reverse();
                }
                for part in order.chunks(samples.div_ceil(parts)) {
                    let mut nr = Near::new(window);
                    for &i in part {
                        nr.offer(errs[i], i as u64, 16, None);
                    }
                    all.merge(&nr);
                }
                all.prune();
                let t = all.threshold();
                let mut kept: Vec<u64> = all
                    .items
                    .iter()
                    .filter(|c| c.err_lsb.abs() >= t)
                    .map(|c| c.x)
                    .collect();
                kept.sort_unstable();
                (all.dropped >= t, kept, t)
            };
            let first = run(1, false);
            let t = first.2;
            let reaching: Vec<u64> = (0..samples as u64)
                .filter(|&i| errs[i as usize] >= t)
                .collect();
            if reaching.len() <= CAP {
                assert_eq!(
                    (first.0, &first.1),
                    (false, &reaching),
                    "{samples} {window}"
                );
            } else {
                assert!(first.0, "{samples} {window}: {} reach", reaching.len());
            }
            for (parts, rev) in [(1, true), (7, false), (64, true), (1000, false)] {
                let r = run(parts, rev);
                assert_eq!(r.0, first.0, "{samples} {window} {parts} {rev}");
                if !first.0 {
                    assert_eq!(r.1, first.1, "{samples} {window} {parts} {rev}");
                }
            }
        }
    }
}
