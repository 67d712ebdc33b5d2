//! The cost-ordered search, pruned ([`search`]) and plain ([`search_unpruned`]), the uniform
//! comparison ([`uniform_best`]) and the reference's floor ([`reference_floor`]).

use super::eval::{
    cand_bound_lsb, first_lit_code, lit_scan, measure, reference_lsb, Compensations, Measure,
    SCREEN_MARGIN,
};
use super::input::{cand_error_at, Widths};
use super::space::{points_at, width_tuples, Cand};
use super::{cost_bits, Problem, Reference};
use crate::datapath::{Config, Pipeline};
use crate::error::Result;
use crate::reference::cs16;
use std::time::Instant;

/// A cost function over the space.
pub type CostFn<'a> = &'a (dyn Fn(&Cand) -> f64 + Sync);

/// One evaluated point.
#[derive(Debug, Clone)]
pub struct Found {
    /// The point.
    pub cand: Cand,
    /// Its config.
    pub config: Config,
    /// Its cost under the search's objective.
    pub cost: f64,
    /// Its cost in bits ([`cost_bits`]).
    pub bits: u64,
    /// Its analytic bound in LSB.
    pub bound_lsb: f64,
    /// Its measured error (complete for a winner).
    pub error: Measure,
}

impl Found {
    fn new(cand: Cand, cost: f64, p: &Pipeline, error: Measure) -> Found {
        Found {
            cand,
            config: cand.config("opt"),
            cost,
            bits: cost_bits(&cand),
            bound_lsb: bound_lsb(p),
            error,
        }
    }
}

/// What a search did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct SearchStats {
    /// Points of the space.
    pub space: usize,
    /// Points left after the bound's cost cut (the candidates).
    pub candidates: usize,
    /// The cost cut: the cheapest untruncated point whose analytic bound meets the target.
    pub bound_cut: Option<f64>,
    /// Candidates visited (in cost order, up to the winner).
    pub visited: usize,
    /// Rejected by a proven lower bound.
    pub lower_bound: usize,
    /// Rejected at a sample that failed an earlier point.
    pub screened: usize,
    /// Rejected by a scan of the lit codes (the first sample over the target).
    pub scanned: usize,
    /// Sweeps stopped early (a row over the target).
    pub early_exits: usize,
    /// Complete sweeps.
    pub full_sweeps: usize,
    /// Where the time went (not written: it varies from run to run).
    #[serde(skip)]
    pub phases: Phases,
}

/// Wall-clock seconds per phase of a search.
#[derive(Debug, Clone, Copy, Default)]
pub struct Phases {
    /// The bound cut (shared by every target's walk).
    pub bound_cut: f64,
    /// Enumerating and sorting the candidates (shared by every target's walk).
    pub enumerate: f64,
    /// Lower bounds and the screening at earlier failures.
    pub screen: f64,
    /// The lit-code scans.
    pub scan: f64,
    /// The exhaustive sweeps (`sweep::max_error`).
    pub sweep: f64,
    /// The closest points' complete sweeps (no winner).
    pub closest: f64,
}

impl std::fmt::Display for Phases {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "bound cut {:.2} s, enumeration {:.2} s, screening {:.2} s, lit scans {:.2} s, sweeps {:.2} s, closest {:.2} s",
            self.bound_cut, self.enumerate, self.screen, self.scan, self.sweep, self.closest
        )
    }
}

/// Add the seconds since `t` to `acc` and restart `t`.
fn lap(t: &mut Instant, acc: &mut f64) {
    let now = Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

/// A search's result: the winner (if any point meets the target), else the closest point
/// found (completely swept), and what it took.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The cheapest point meeting the target.
    pub winner: Option<Found>,
    /// Without a winner: the closest point found.
    pub closest: Option<Found>,
    /// A target below the reference's floor: why it is impossible (nothing was searched).
    pub impossible: Option<String>,
    /// Counts.
    pub stats: SearchStats,
}

/// The analytic bound of a pipeline in LSB of its lobe.
pub fn bound_lsb(p: &Pipeline) -> f64 {
    p.lobe_error_bound() * (p.sq[3].to as f64).exp2()
}

/// What no point can beat: the largest error every F-bit lobe has.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Floor {
    /// The grid distance: max over samples of the reference's distance to the F-bit grid.
    pub grid_lsb: f64,
    /// Against cos^n: max |cos^n − cs_16| in LSB (0 against cs_16).
    pub approx_lsb: f64,
    /// Where `approx_lsb` is reached (x code, n).
    pub approx_at: (u64, u16),
}

impl Floor {
    /// What the reference adds to a bound measured against cs_16: `approx_lsb` plus 1e-6 LSB
    /// for the f64 references (|lobe − cos^n| ≤ |lobe − cs_16| + |cs_16 − cos^n|); 0 against
    /// cs_16.
    pub fn approx_term(&self) -> f64 {
        if self.approx_lsb > 0.0 {
            self.approx_lsb + 1e-6
        } else {
            0.0
        }
    }

    /// The proven lower bound of a point's error given its analytic bound.
    pub fn of(&self, bound: f64) -> f64 {
        // 1e-6 LSB covers the f64 references' own rounding
        self.grid_lsb.max(self.approx_lsb - bound) - 1e-6
    }
}

/// The reference's floor over the problem's samples (the lit codes of every n, and the end
/// points of the unlit region, where cs_16 is 0 and cos^n increases).
pub fn reference_floor(pr: &Problem) -> Floor {
    let (f_in, scale) = (pr.in_frac, (pr.out_frac as f64).exp2());
    let mut fl = Floor {
        grid_lsb: 0.0,
        approx_lsb: 0.0,
        approx_at: (0, *pr.n.start()),
    };
    for n in pr.n.clone() {
        let x0 = first_lit_code(f_in, n);
        for x in x0.saturating_sub(1)..=1u64 << f_in {
            let r = reference_lsb(pr.reference, x, f_in, n, scale);
            fl.grid_lsb = fl.grid_lsb.max((r - r.round()).abs());
            if pr.reference == Reference::CosN {
                let c = cs16(x as f64 / (f_in as f64).exp2(), n as f64) * scale;
                if (r - c).abs() > fl.approx_lsb {
                    fl.approx_lsb = (r - c).abs();
                    fl.approx_at = (x, n);
                }
            }
        }
    }
    fl
}

/// The cut: the lowest cost of an untruncated point whose analytic bound is ≤ the target;
/// and the least bound of an untruncated point (truncation only adds to the bound) with the
/// point.
fn bound_cut(
    pr: &Problem,
    cost: CostFn,
    comp: &Compensations,
    wd: &Widths,
) -> (Option<f64>, f64, Cand) {
    let mut cut: Option<f64> = None;
    let mut least = (f64::INFINITY, None);
    let mut untruncated = pr.clone();
    untruncated.allow_truncation = false;
    for i in pr.in_fracs() {
        // the input's quantization adds at most this (0 at the code), and against cos^n the
        // reference's own distance from cs_16 (the analytic bound is against cs_16)
        let q = wd.quant(i) + wd.approx(i);
        for fr in width_tuples(pr) {
            let mut pts = vec![];
            points_at(&untruncated, i, fr, &mut pts);
            for c in pts {
                let (k, b) = (cost(&c), cand_bound_lsb(&c, comp));
                if b < least.0 {
                    least = (b, Some(c));
                }
                if b + q <= pr.target_lsb && cut.is_none_or(|u| k < u) {
                    cut = Some(k);
                }
            }
        }
    }
    (cut, least.0, least.1.expect("the space is never empty"))
}

/// The candidates at cost ≤ `cut` as (cost, packed point), sorted by (cost, space order);
/// also the size of the space.
fn sorted_candidates(pr: &Problem, cost: CostFn, cut: Option<f64>) -> (usize, Vec<(f64, u64)>) {
    let mut all = vec![];
    let mut space = 0;
    let mut pts = vec![];
    for i in pr.in_fracs() {
        for fr in width_tuples(pr) {
            pts.clear();
            points_at(pr, i, fr, &mut pts);
            space += pts.len();
            all.extend(
                pts.iter()
                    .map(|c| (cost(c), c.pack()))
                    .filter(|(k, _)| cut.is_none_or(|c| *k <= c)),
            );
        }
    }
    // a stable sort keeps the space's order among equal costs
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    (space, all)
}

/// Samples that failed earlier points, most recent first (the code as a fraction of
/// [`HARD_FRAC`] bits, so that it carries over to every input width).
struct Hard(Vec<(u64, u16)>);

/// The input grid the hard samples are kept on (the widest input).
const HARD_FRAC: u32 = *super::FRAC_RANGE.end();

impl Hard {
    const CAP: usize = 64;

    /// The error at the first sample over `target` for `c`, that sample moved to the front.
    fn fails(&mut self, c: &Cand, comp: &Compensations, pr: &Problem) -> Option<f64> {
        let target = pr.target_lsb;
        let (i, e) = self.0.iter().enumerate().find_map(|(i, &(x, n))| {
            let e = cand_error_at(c, comp, pr, x >> (HARD_FRAC - c.in_frac), n);
            (e > target + SCREEN_MARGIN).then_some((i, e))
        })?;
        let s = self.0.remove(i);
        self.0.insert(0, s);
        Some(e)
    }

    fn push(&mut self, s: (u64, u16)) {
        self.0.retain(|&t| t != s);
        self.0.insert(0, s);
        self.0.truncate(Self::CAP);
    }
}

/// The cheapest point of the problem's space whose exhaustive error is ≤ the target (see the
/// module docs of [`super`] for what prunes it); `progress(visited, candidates)`.
pub fn search(
    pr: &Problem,
    cost: CostFn,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Outcome> {
    Ok(search_targets(pr, cost, &[pr.target_lsb], progress)?.remove(0))
}

/// [`search`] for each of `targets` (the problem's own target ignored): one enumeration and
/// sort of the space (the cost order does not depend on the target), one walk per target;
/// `progress(visited, candidates)` over all walks.
pub fn search_targets(
    pr: &Problem,
    cost: CostFn,
    targets: &[f64],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Outcome>> {
    pr.check()?;
    let largest = targets.iter().copied().fold(0.0, f64::max);
    let wd = match Widths::new(pr, largest) {
        Ok(w) => w,
        Err(f) => {
            let why = |&t| Outcome::impossible(super::input::input_impossible(pr, t, &f));
            return Ok(targets.iter().map(why).collect());
        }
    };
    let pr = &wd.problem;
    let comp = Compensations::new();
    let lowest = targets.iter().copied().fold(f64::INFINITY, f64::min);
    let low = Problem {
        target_lsb: lowest,
        ..pr.clone()
    };
    let mut shared = Phases::default();
    let mut t = Instant::now();
    let (cut, least, least_at) = bound_cut(&low, cost, &comp, &wd);
    lap(&mut t, &mut shared.bound_cut);
    let (space, cands) = sorted_candidates(pr, cost, cut);
    lap(&mut t, &mut shared.enumerate);
    let total = cands.len() * targets.len();
    // the largest target first: a sample over a larger target is over every smaller one, so
    // the failures found carry over to the next walk
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by(|&a, &b| targets[b].total_cmp(&targets[a]));
    let mut out: Vec<Option<Outcome>> = vec![None; targets.len()];
    let mut hard = Hard(vec![]);
    for (j, &ti) in order.iter().enumerate() {
        let p = Problem {
            target_lsb: targets[ti],
            ..pr.clone()
        };
        if let Some(why) = wd.impossible(&p, least) {
            out[ti] = Some(Outcome::impossible(why));
            continue;
        }
        let base = j * cands.len();
        let mut prog = |i: usize| progress(base + i, total);
        let ctx = Walk {
            cands: &cands,
            floor: &wd,
            comp: &comp,
            least_at,
        };
        let mut o = walk(&p, cost, &ctx, &mut hard, &mut prog)?;
        o.stats.space = space;
        o.stats.bound_cut = cut;
        o.stats.phases.bound_cut = shared.bound_cut;
        o.stats.phases.enumerate = shared.enumerate;
        out[ti] = Some(o);
    }
    let out = out
        .into_iter()
        .map(|o| o.expect("every target walked"))
        .collect();
    progress(total, total);
    Ok(out)
}

/// What every walk shares.
struct Walk<'a> {
    cands: &'a [(f64, u64)],
    floor: &'a Widths,
    comp: &'a Compensations,
    least_at: Cand,
}

/// One target's walk over the sorted candidates.
fn walk(
    pr: &Problem,
    cost: CostFn,
    w: &Walk,
    hard: &mut Hard,
    progress: &mut dyn FnMut(usize),
) -> Result<Outcome> {
    let (cands, floor, comp) = (w.cands, w.floor, w.comp);
    let mut st = SearchStats::default();
    // the lowest lower bounds seen, (bound, point), best first
    let mut near: Vec<(f64, Cand)> = vec![];
    let mut t = Instant::now();
    for (i, &(k, code)) in cands.iter().enumerate() {
        if i % 4096 == 0 {
            progress(i);
        }
        let c = Cand::unpack(code, pr.out_frac);
        st.visited = i + 1;
        let lb = if floor.may_reject() && floor.lower(&c, cand_bound_lsb(&c, comp)) > pr.target_lsb
        {
            st.lower_bound += 1;
            floor.lower(&c, cand_bound_lsb(&c, comp))
        } else if let Some(e) = hard.fails(&c, comp, pr) {
            st.screened += 1;
            e
        } else {
            lap(&mut t, &mut st.phases.screen);
            // the scan measures at the code: with `nearest`/`trunc` the code lies in its
            // interval and the reference is monotone, so that error is a lower bound of the
            // quantized one and a rejection stays sound
            let scan = lit_scan(&c, comp, pr.reference, pr.n.clone(), pr.target_lsb);
            lap(&mut t, &mut st.phases.scan);
            if let Some((e, x, n)) = scan {
                st.scanned += 1;
                hard.push((x << (HARD_FRAC - c.in_frac), n));
                e
            } else {
                let p = Pipeline::new(&c.config("opt"))?;
                let m = measure(&p, pr, Some(pr.target_lsb))?;
                lap(&mut t, &mut st.phases.sweep);
                st.early_exits += !m.complete as usize;
                st.full_sweeps += m.complete as usize;
                if m.lsb <= pr.target_lsb {
                    st.candidates = cands.len();
                    return Ok(Outcome::won(Found::new(c, k, &p, m), st));
                }
                hard.push((m.x << (HARD_FRAC - c.in_frac), m.n));
                m.lsb
            }
        };
        if near.len() < 8 || lb < near[7].0 {
            near.push((lb, c));
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            near.truncate(8);
        }
    }
    lap(&mut t, &mut st.phases.screen);
    st.candidates = cands.len();
    // the closest: the least complete error of the lowest lower bounds and the least-bound
    // point
    let mut closest: Option<Found> = None;
    for c in near.iter().map(|n| n.1).chain([w.least_at]) {
        keep_closest(&mut closest, complete(pr, cost, c)?);
    }
    lap(&mut t, &mut st.phases.closest);
    Ok(Outcome::none_meeting(closest, st))
}

/// Keep `f` in `closest` when its error is below the one kept.
fn keep_closest(closest: &mut Option<Found>, f: Found) {
    if closest.as_ref().is_none_or(|b| f.error.lsb < b.error.lsb) {
        *closest = Some(f);
    }
}

impl Outcome {
    /// `f` met the target.
    fn won(f: Found, stats: SearchStats) -> Outcome {
        Outcome {
            winner: Some(f),
            closest: None,
            impossible: None,
            stats,
        }
    }

    /// The target is impossible (nothing searched): why.
    fn impossible(why: String) -> Outcome {
        Outcome {
            winner: None,
            closest: None,
            impossible: Some(why),
            stats: SearchStats::default(),
        }
    }

    /// No point met the target: the closest one found.
    fn none_meeting(closest: Option<Found>, stats: SearchStats) -> Outcome {
        Outcome {
            winner: None,
            closest,
            impossible: None,
            stats,
        }
    }
}

/// A point completely swept.
fn complete(pr: &Problem, cost: CostFn, c: Cand) -> Result<Found> {
    let p = Pipeline::new(&c.config("opt"))?;
    let m = measure(&p, pr, None)?;
    Ok(Found::new(c, cost(&c), &p, m))
}

/// The first point of `cands` (in their order) whose complete sweep meets the target, else
/// the one of least error.
fn first_meeting(pr: &Problem, cost: CostFn, cands: &[(f64, Cand)]) -> Result<Outcome> {
    let mut closest: Option<Found> = None;
    let mut st = SearchStats {
        space: cands.len(),
        candidates: cands.len(),
        ..Default::default()
    };
    for &(_, c) in cands {
        let f = complete(pr, cost, c)?;
        st.visited += 1;
        st.full_sweeps += 1;
        if f.error.lsb <= pr.target_lsb {
            return Ok(Outcome::won(f, st));
        }
        keep_closest(&mut closest, f);
    }
    Ok(Outcome::none_meeting(closest, st))
}

/// The search without any pruning: every point in cost order, each swept completely, the
/// first meeting the target wins (the reference the pruned search is tested against).
pub fn search_unpruned(pr: &Problem, cost: CostFn) -> Result<Outcome> {
    pr.check()?;
    let (_, cands) = sorted_candidates(pr, cost, None);
    let cands: Vec<(f64, Cand)> = cands
        .iter()
        .map(|&(k, v)| (k, Cand::unpack(v, pr.out_frac)))
        .collect();
    first_meeting(pr, cost, &cands)
}

/// The cheapest uniform point meeting the target: every internal stage (mul, sq1..sq3) the
/// same width `w ∈ F..=min(F + 8, 31)` and every stage the same rounding, no truncation.
/// In cost order, a point is rejected by a lit-code scan's sample over the target or by its
/// complete sweep; the first whose complete sweep meets the target wins. When none does, every
/// point is swept completely for the closest.
pub fn uniform_best(pr: &Problem, cost: CostFn) -> Result<Outcome> {
    pr.check()?;
    let top = (pr.out_frac + 8).min(super::MAX_INTERNAL);
    let mut cands: Vec<(f64, Cand)> = (pr.out_frac..=top)
        .flat_map(|w| pr.roundings.iter().map(move |&r| (w, r)))
        .map(|(w, r)| Cand::uniform(pr.in_frac, pr.out_frac, w, r))
        .map(|c| (cost(&c), c))
        .collect();
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let comp = Compensations::new();
    let mut st = SearchStats {
        space: cands.len(),
        candidates: cands.len(),
        ..Default::default()
    };
    for &(_, c) in &cands {
        st.visited += 1;
        if lit_scan(&c, &comp, pr.reference, pr.n.clone(), pr.target_lsb).is_some() {
            st.scanned += 1;
            continue;
        }
        let f = complete(pr, cost, c)?;
        st.full_sweeps += 1;
        if f.error.lsb <= pr.target_lsb {
            return Ok(Outcome::won(f, st));
        }
    }
    first_meeting(pr, cost, &cands)
}

/// For a target below the floor: what the reference allows and why.
pub fn impossible(pr: &Problem, fl: &Floor, min_bound: f64) -> Option<String> {
    let lb = fl.of(min_bound);
    (pr.target_lsb < lb).then(|| {
        let why = if fl.approx_lsb - min_bound > fl.grid_lsb {
            format!(
                "cs_16 differs from cos^n by up to {:.4} LSB (x code {}, n {}) and every config of the space is within its analytic bound (at least {:.4} LSB) of cs_16",
                fl.approx_lsb, fl.approx_at.0, fl.approx_at.1, min_bound
            )
        } else {
            format!(
                "the reference lies up to {:.6} LSB from the nearest {}-bit value, so no {}-bit lobe is closer",
                fl.grid_lsb, pr.out_frac, pr.out_frac
            )
        };
        format!(
            "a target of {} LSB is impossible against {}: every config's error is at least {lb:.4} LSB ({why})",
            pr.target_lsb,
            pr.reference.name()
        )
    })
}
