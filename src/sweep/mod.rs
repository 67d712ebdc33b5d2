//! Sweeps: a family of configs evaluated over (x, n), exhaustively or by seeded stratified
//! sampling, into streaming statistics that merge exactly (so shards merge to the unsharded
//! result bit for bit).
//!
//! # Work split
//!
//! A sweep of one config is a fixed list of *chunks* that depends only on the config and the
//! [`Spec`], never on threads or shards:
//!
//! - exhaustive: the input codes `0..=2^F` cut into blocks of [`BLOCK`] codes; each chunk is
//!   one block × a group of [`N_GROUP`] consecutive n (the previous block's last code is evaluated again so that
//!   monotonicity is checked across block boundaries);
//! - sampled: one chunk per n, holding `samples / n_count` stratified codes (one per equal
//!   stratum of the code range, drawn with a SplitMix64 stream seeded by `(seed, n)`), each
//!   evaluated with its left neighbour `x − 1` for the monotonicity check, plus one chunk with
//!   [`Pipeline::hard_cases`].
//!
//! Shard `K/N` takes chunks `[K·C/N, (K+1)·C/N)` of every config. Chunks run in parallel with
//! rayon; all accumulators ([`Stats`], counts, per-n albedo sums) are integers or maxima with
//! a total-order tie-break, so any reduction order gives the same bits.
//!
//! # References
//!
//! The lobe (sq4) is compared with f64 `cs_16(x_q, n)` (quantization error alone) and f64
//! `cos^n(x_q)` (quantization plus approximation). `cos^n` is computed per block as
//! `exp(n₀·ln x)` at the first n and then multiplied by x for each next n ([`CosPow`];
//! relative error below 2200·2⁻⁵³ ≈ 2.5·10⁻¹³ of powf, far below any LSB here: derivation in
//! `refs.rs`). The output is compared with
//! `coef_f64(n) · cs_16` and `coef_f64(n) · cos^n` (the unquantized coefficient of the
//! config's source), evaluated with N·L = 1.0 for the modified models (the N·L multiply is
//! then a plain requantization of the lobe).
//!
//! # Energy
//!
//! For each n the hemispherical reflectance of the bit-accurate output is
//! `R(n) = 2π Σ_k out(x_k, n) · w(x_k) · cell_k` over the input codes x_k (see
//! [`crate::datapath::energy_weight`] for the measure w of each model); `cell_k` is the code
//! spacing, halved at x = 0 and x = 1 (the trapezoid rule). Sums are exact integers (w is
//! quantized to 32 fraction bits). A sampled sweep computes them over the full lit grid too
//! (extra chunks of [`BLOCK`] codes × every n, from [`Pipeline::first_lit`] up) when that grid
//! has at most [`EXACT_ENERGY_LIMIT`] samples; beyond it (widths above about 24 bits) they are
//! estimated from the strata (each sample weighted by its stratum's width).
//!
//! # Fast path
//!
//! An exhaustive chunk calls the kernel once per n on its block of codes (u32 storage when
//! every value fits) and reduces the row with [`crate::kernel::Kernel::row_sums`]: the four errors per
//! sample (the f64 cs_16 is four squarings, `kernel::stats::cs16_f64`; cos^n one
//! multiply per n), exact/faithful counts,
//! integer sums, the maximum as a bit pattern, monotonicity and energy, all vectorized. The
//! argmax is searched in a second scalar pass over the row only when the row's maximum can
//! replace the running one. Each 256-sample block of a row takes the cheapest exact sums for
//! its maximum: a block whose maximum reaches [`crate::kernel::stats::EXACT_BELOW`] (2^17)
//! LSBs takes a wide exact path (each fixed-point integer split into parts); a statistic whose row
//! maximum reaches [`crate::kernel::stats::sums_exact_below`] (2^39 LSBs on AVX-512, 2^33
//! elsewhere), or is NaN, is redone
//! with the scalar [`Stats::add`].
//! The result is bit-identical to adding every sample with [`Stats::add`] (tested).
//!
//! Below a cutoff per n (under the first lit code, where f64 cs_16 is exactly 0 and
//! cos^n · scale < 2^−24 LSB) the codes are not evaluated: they add exactly what an error of 0
//! adds (count, exact, faithful; 0 to the sums, pairs without decrease, no energy), which the
//! sweep adds in bulk. Only the maximum could differ, so [`run_config`] checks that every
//! measured maximum lies above what a skipped sample can reach and otherwise reruns without
//! skipping ([`ConfigRun::paths`] says whether it did). A shard does not rerun: it leaves such
//! a maximum open (uncertain, bounded by what a skipped sample can reach, see
//! [`ExactChecked`]) and the merge settles it when the merged maximum lies above that bound,
//! which is then bit-identical to the unsharded run. (When it does not, the sweep's maximum
//! is at most 2^−24 LSB, or 0 for cs_16, and the merge reports it as not exact-checked where
//! the unsharded run would have rerun.) Chunk boundaries are unchanged.
//!
//! # Files
//!
//! `spec` ([`Mode`], [`Shard`], [`Spec`]), `parse` (the command-line lists), `family`
//! ([`expand`]), `stats` ([`Stats`]), `state` ([`Acc`], [`ConfigRun`], [`State`], [`merge`]), `chunkset` (a state's
//! chunks as ranges: [`ChunkSet`]),
//! `plan` (the chunk list, the skip and energy plans), `refs` (the f64 cos^n: [`CosPow`]),
//! `exhaustive` and `sampled` (the chunks), `maxerr` (the lean
//! max-error-only sweep: [`max_error`]); this file runs them ([`run_config`], [`run`]).

mod chunkset;
mod exact;
mod exhaustive;
mod family;
mod maxerr;
mod parse;
mod plan;
mod refs;
mod sampled;
mod spec;
mod state;
mod stats;
mod work;

pub use chunkset::ChunkSet;
pub use exact::ExactChecked;
pub use family::{expand, expand_bases, value_text, vary, Vary, MAX_FAMILY};
pub(crate) use maxerr::check_args as check_max_error_args;
pub use maxerr::{max_error, max_error_on, stat_by_name, MaxError};
pub use parse::{parse_n_range, parse_roundings, parse_widths};
pub use plan::{BLOCK, EXACT_ENERGY_LIMIT, N_GROUP};
pub use refs::{cos_n_at, CosPow};
pub use spec::{
    Mode, Shard, Spec, COUNT_VAR, DEFAULT_SAMPLES, DEFAULT_SEED, EXHAUSTIVE_LIMIT, MAX_SAMPLES,
};
pub use state::{merge, Acc, ConfigRun, Merger, RowPaths, State, MAX_STATE_FILE};
pub use stats::{ArgMax, Stats, SQ_SCALE, SUM_SCALE};

use crate::datapath::{Config, Pipeline};
use crate::error::Result;
use plan::{skip_is_exact, Chunk, Ctx, Part};
use rayon::prelude::*;

/// Progress callback: called with the number of chunks just finished.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// What [`run_config_with`] does with the skip plan (for tests; [`run_config`] plans).
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SkipPlan {
    /// Skip as planned; when a maximum could hide among the skipped codes, rerun without
    /// skipping (the whole sweep) or leave that maximum open for the merge (a shard).
    #[default]
    Planned,
    /// Never skip.
    Never,
    /// Skip as planned, then always rerun without skipping.
    ForceRerun,
}

impl Ctx {
    /// Run `chunk`, adding what it measures to `part`.
    fn run_chunk(&self, part: &mut Part, scratch: &mut exhaustive::Scratch, chunk: Chunk) {
        let fits = self.k.eval_fits_u32();
        match chunk {
            Chunk::Block { lo, hi, n_lo, n_hi } if fits => {
                self.block::<u32>(part, scratch, lo, hi, n_lo, n_hi)
            }
            Chunk::Block { lo, hi, n_lo, n_hi } => {
                self.block::<u64>(part, scratch, lo, hi, n_lo, n_hi)
            }
            Chunk::Energy { lo, hi } if fits => self.energy::<u32>(&mut part.acc, lo, hi),
            Chunk::Energy { lo, hi } => self.energy::<u64>(&mut part.acc, lo, hi),
            Chunk::Strata { n } => {
                let Mode::Sampled { samples, seed } = self.mode else {
                    unreachable!("strata chunks exist only in sampled mode")
                };
                self.strata(part, n, samples, seed)
            }
            Chunk::Hard => self.hard(part),
        }
    }

    /// Run the chunks `range` and merge them.
    ///
    /// Each of rayon's jobs adds its chunks into one [`Part`] with one set of buffers (a
    /// chunk allocates and merges nothing); the jobs' parts are merged at the end (exact and
    /// order-independent). The chunks are visited in the order of a golden-ratio stride
    /// ([`spread`]), so that every job gets its share of the costly chunks: an exhaustive
    /// sweep's lit chunks are bunched at the top codes, and a job's chunks run one after the
    /// other (in the plain order one job got all of them and the other core idled).
    fn run_range(&self, range: std::ops::Range<usize>, progress: Progress) -> Part {
        let mut part = self.run_spread(range.clone(), range.len() as u64, progress);
        part.acc.chunks = ChunkSet::from_range(range.start as u32..range.end as u32);
        // the all-skipped chunks check nothing themselves (`Ctx::block`)
        part.skip.bad |= !self.cut_is_unlit();
        part
    }

    /// Run the first `count` chunks of the golden-ratio stride over `range` (all of them when
    /// `count` is its length) and merge them; `progress` gets each chunk's work.
    fn run_spread(&self, range: std::ops::Range<usize>, count: u64, progress: Progress) -> Part {
        let new = || {
            let part = Part {
                near: self.window.map(exact::Near::new),
                ..Part::default()
            };
            (part, exhaustive::Scratch::default())
        };
        let len = range.len() as u64;
        let step = spread(len.max(1));
        (0..count.min(len))
            .into_par_iter()
            .fold(new, |(mut part, mut scratch), j| {
                let chunk = self.chunk(range.start as u64 + (j * step) % len);
                self.run_chunk(&mut part, &mut scratch, chunk);
                progress(self.chunk_work(&chunk));
                (part, scratch)
            })
            .map(|(part, _)| part)
            .reduce(Part::default, Part::merge)
    }
}

/// A step coprime with `len` near `len / φ`: `j ↦ j·step mod len` visits every index of
/// `0..len` once, and any run of consecutive `j` spreads evenly over `0..len`.
fn spread(len: u64) -> u64 {
    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }
    let mut s = ((len as f64 * 0.618_033_988_749_895) as u64).max(1);
    while gcd(s, len) > 1 {
        s += 1;
    }
    s
}

/// How many chunks the sweep of `cfgs` has in `shard` (for a progress bar).
pub fn chunk_count(cfgs: &[Config], spec: &Spec, shard: Shard) -> Result<u64> {
    let mut t = 0;
    for c in cfgs {
        let p = Pipeline::new(c)?;
        let ctx = Ctx::new(&p, spec);
        t += shard.range(ctx.chunk_count() as usize).len() as u64;
    }
    Ok(t)
}

/// The work of the sweep of `cfgs` in `shard`, in the units its progress reports: the
/// samples evaluated one by one, plus one per n of each chunk's bulk part (unlit codes).
pub fn work_total(cfgs: &[Config], spec: &Spec, shard: Shard) -> Result<u64> {
    let mut t = 0;
    for c in cfgs {
        let p = Pipeline::new(c)?;
        let ctx = Ctx::new(&p, spec);
        t += ctx.work(shard.range(ctx.chunk_count() as usize));
    }
    Ok(t)
}

/// A timed sample of one config's chunks ([`time_chunks`]): what sizes a sharded sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChunkTiming {
    /// Chunks run.
    pub chunks: u64,
    /// Chunks of the config's whole sweep.
    pub total: u64,
    /// Grid samples of the chunks run (skipped codes included).
    pub samples: u64,
    /// Wall time of running them on all cores (the sweep's set-up excluded).
    pub seconds: f64,
}

impl ChunkTiming {
    /// The whole sweep's estimated wall time on all cores: `seconds · total / chunks`.
    pub fn sweep_seconds(&self) -> f64 {
        self.seconds * self.total as f64 / self.chunks.max(1) as f64
    }
}

/// Run `count` chunks of `cfg`'s sweep on all cores, timed, and discard what they measure.
/// The chunks are the first `count` of the golden-ratio stride over the whole chunk list
/// (the order the sweep visits them in, see `run_range`): spread evenly over every region of
/// it, so that their time × total / count estimates the whole sweep's without the bias of a
/// contiguous slice (an exhaustive sweep's lit chunks are bunched at the top codes) and
/// without the per-run set-up of many small shards.
///
/// ```
/// use glint::{datapath::Config, sweep::{time_chunks, Spec}};
/// let spec = Spec { n_lo: 16, n_hi: 200, ..Spec::default() };
/// let t = time_chunks(&Config::preset("q12").unwrap(), &spec, 2).unwrap();
/// // 4 097 codes in 2 blocks × n in 3 groups of 64
/// assert_eq!((t.chunks, t.total), (2, 6));
/// assert!(t.samples > 0 && t.sweep_seconds() >= t.seconds);
/// ```
pub fn time_chunks(cfg: &Config, spec: &Spec, count: u64) -> Result<ChunkTiming> {
    let p = Pipeline::new(cfg)?;
    let mut ctx = Ctx::new(&p, spec);
    ctx.window = ctx.windows();
    let total = ctx.chunk_count();
    let count = count.clamp(1, total.max(1)).min(total);
    let t0 = std::time::Instant::now();
    // the chunks as a real run visits them, with its candidate windows
    let part = ctx.run_spread(0..total as usize, count, &|_| {});
    Ok(ChunkTiming {
        chunks: count,
        total,
        samples: part.acc.lobe_cs16.count,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Sweep one config over its shard of chunks, on all cores.
///
/// ```
/// use glint::{datapath::Config, sweep::{run_config, Shard, Spec}};
/// let spec = Spec { n_lo: 16, n_hi: 20, ..Spec::default() };
/// let r = run_config(&Config::preset("q8").unwrap(), &spec, Shard::ALL, &|_| {}).unwrap();
/// assert_eq!(r.acc.lobe_cs16.count, 257 * 5);
/// assert_eq!(r.acc.lobe_decreases, 0); // every stage is monotone
/// ```
pub fn run_config(
    cfg: &Config,
    spec: &Spec,
    shard: Shard,
    progress: Progress,
) -> Result<ConfigRun> {
    run_config_with(cfg, spec, shard, progress, SkipPlan::Planned)
}

/// [`run_config`] with the skip plan overridden (`SkipPlan::Planned` is `run_config`).
#[doc(hidden)]
pub fn run_config_with(
    cfg: &Config,
    spec: &Spec,
    shard: Shard,
    progress: Progress,
    plan: SkipPlan,
) -> Result<ConfigRun> {
    let p = Pipeline::new(cfg)?;
    let mut ctx = Ctx::new(&p, spec);
    ctx.window = ctx.windows();
    if plan == SkipPlan::Never {
        ctx.cut.clear();
    }
    let total = ctx.chunk_count();
    let total_chunks = u32::try_from(total).map_err(|_| {
        crate::error::Error::Invalid(format!(
            "sweep: config {}: {total} chunks (at most {}: an exhaustive sweep reaches about 44 input bits)",
            cfg.name,
            u32::MAX
        ))
    })?;
    let range = shard.range(total as usize);
    // the tie counts (one thread, a few bisections per n) run beside the chunks, not after
    let (mut part, ties) = rayon::join(
        || ctx.run_range(range.clone(), progress),
        || {
            (ctx.mode == Mode::Exhaustive)
                .then(|| crate::exact::tie_counts(&p, spec.n_lo, spec.n_hi))
        },
    );
    // A part of the sweep (a shard) whose maximum might be among its skipped samples leaves
    // that maximum open instead of redoing its range without skipping (its shard of a 32-bit
    // sweep may be nothing but skipped codes): the statistic is marked uncertain, bounded by
    // what a skipped sample can reach, and the merge settles it ([`Merger::finish`]). The
    // whole sweep reruns.
    let open = range != (0..total as usize) && !part.skip.bad;
    let exact = skip_is_exact(&part.acc, part.skip);
    if plan == SkipPlan::ForceRerun || (!exact && !open) {
        // a skipped sample might hold a maximum (or the plan was wrong): redo without skipping
        ctx.cut.clear();
        part = ctx.run_range(range, &|_| {});
        part.paths.reran_unskipped = true;
    }
    let skipped_bound = (!ctx.cut.is_empty() && part.skip.any).then(|| part.acc.skipped_bounds());
    let a = &mut part.acc;
    let stats = [
        &mut a.lobe_cs16,
        &mut a.lobe_cos_n,
        &mut a.out_cs16,
        &mut a.out_cos_n,
    ];
    let mut exact_checked = exact::certify(&ctx, stats, &mut part.near);
    if let Some(b) = skipped_bound {
        let a = &part.acc;
        let max = [&a.lobe_cs16, &a.lobe_cos_n, &a.out_cs16, &a.out_cos_n].map(|s| s.max_lsb);
        exact_checked.leave_open(b, max);
    }
    Ok(ConfigRun {
        config: p.config().clone(),
        mode: ctx.mode,
        total_chunks,
        acc: part.acc,
        paths: part.paths,
        exact_checked,
        ties,
    })
}

/// Sweep every config of a family.
pub fn run(cfgs: &[Config], spec: &Spec, shard: Shard, progress: Progress) -> Result<State> {
    let configs = cfgs
        .iter()
        .map(|c| run_config(c, spec, shard, progress))
        .collect::<Result<_>>()?;
    Ok(State {
        glint_version: env!("CARGO_PKG_VERSION").into(),
        spec: *spec,
        shard,
        configs,
    })
}

#[cfg(test)]
mod tests {
    use super::spread;

    /// The golden-ratio stride visits every chunk once, and its first half of the visits
    /// covers each half of the range about equally (the lit chunks sit at the top).
    #[test]
    fn the_stride_is_a_permutation_that_spreads() {
        for len in [1u64, 2, 3, 16, 17, 1000, 4096, 65_537, 1_048_577] {
            let s = spread(len);
            let mut seen = vec![false; len as usize];
            for j in 0..len {
                let i = (j * s % len) as usize;
                assert!(!seen[i], "len {len}: {i} twice");
                seen[i] = true;
            }
            if len >= 1000 {
                let top = (0..len / 2).filter(|j| j * s % len >= len / 2).count() as u64;
                let d = top.abs_diff(len / 4);
                assert!(
                    d * 50 < len,
                    "len {len}: {top} of the first half in the top half"
                );
            }
        }
    }
}
