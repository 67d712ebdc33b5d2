//! The sweep's results: the exactly mergeable accumulators of one config, a config's run,
//! and a whole (or sharded) sweep's state, with the merge of shard states.

use super::chunkset::ChunkSet;
use super::plan::Ctx;
use super::spec::{Mode, Shard, Spec, MAX_SAMPLES};
use super::stats::{self, Stats};
use crate::datapath::{Config, Pipeline, N_COUNT, N_MAX, N_MIN};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The largest sweep-state file read (bytes). A state lists its chunks as ranges (a few kB
/// whatever the sweep's size); this leaves room for a state written before the ranges, which
/// listed every chunk index (some 30 million of them fit).
pub const MAX_STATE_FILE: u64 = 256 << 20;

/// The raw accumulators of one config's sweep (or shard of it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Acc {
    /// Lobe vs f64 cs_16 at the same input (LSBs of the lobe).
    pub lobe_cs16: Stats,
    /// Lobe vs f64 cos^n (LSBs of the lobe).
    pub lobe_cos_n: Stats,
    /// Output vs coef_f64 · cs_16 (LSBs of the output).
    pub out_cs16: Stats,
    /// Output vs coef_f64 · cos^n.
    pub out_cos_n: Stats,
    /// Adjacent code pairs (x − 1, x) at fixed n that were compared.
    pub pairs: u64,
    /// Pairs where the lobe decreases as x increases.
    pub lobe_decreases: u64,
    /// Pairs where the output decreases as x increases.
    pub out_decreases: u64,
    /// Per n (index n − 16): Σ out_raw · w_raw · half-cells (see the module docs).
    #[serde(
        serialize_with = "stats::dec::ser_vu",
        deserialize_with = "stats::dec::de_vu"
    )]
    pub albedo_sum: Vec<u128>,
    /// Chunks included (for checking that shards cover the sweep exactly once).
    pub chunks: ChunkSet,
}

impl Default for Acc {
    fn default() -> Acc {
        Acc {
            lobe_cs16: Stats::default(),
            lobe_cos_n: Stats::default(),
            out_cs16: Stats::default(),
            out_cos_n: Stats::default(),
            pairs: 0,
            lobe_decreases: 0,
            out_decreases: 0,
            albedo_sum: vec![0; N_COUNT],
            chunks: ChunkSet::default(),
        }
    }
}

impl Acc {
    /// Merge (exact and order-independent; the chunk sets are joined, and must be disjoint
    /// for the result to be a sweep's: [`Merger`] checks).
    pub fn merge(&mut self, o: &Acc) {
        self.lobe_cs16.merge(&o.lobe_cs16);
        self.lobe_cos_n.merge(&o.lobe_cos_n);
        self.out_cs16.merge(&o.out_cs16);
        self.out_cos_n.merge(&o.out_cos_n);
        self.pairs += o.pairs;
        self.lobe_decreases += o.lobe_decreases;
        self.out_decreases += o.out_decreases;
        for (a, b) in self.albedo_sum.iter_mut().zip(&o.albedo_sum) {
            *a += b;
        }
        self.chunks.union(&o.chunks);
    }

    /// Whether [`Acc::merge`] with `o` keeps every count and sum in range.
    fn merge_fits(&self, o: &Acc) -> bool {
        let s = [
            (&self.lobe_cs16, &o.lobe_cs16),
            (&self.lobe_cos_n, &o.lobe_cos_n),
            (&self.out_cs16, &o.out_cs16),
            (&self.out_cos_n, &o.out_cos_n),
        ];
        s.iter().all(|(a, b)| {
            a.count.checked_add(b.count).is_some()
                && a.exact.checked_add(b.exact).is_some()
                && a.faithful.checked_add(b.faithful).is_some()
                && a.sum.checked_add(b.sum).is_some()
                && a.sumsq.checked_add(b.sumsq).is_some()
        }) && self.pairs.checked_add(o.pairs).is_some()
            && self.lobe_decreases.checked_add(o.lobe_decreases).is_some()
            && self.out_decreases.checked_add(o.out_decreases).is_some()
            && self
                .albedo_sum
                .iter()
                .zip(&o.albedo_sum)
                .all(|(a, b)| a.checked_add(*b).is_some())
    }
}

/// Which code paths an exhaustive run's rows took (one count per row and statistic): how
/// the result was computed, not part of it (not serialized, ignored by `==`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RowPaths {
    /// Rows summed partly on the wide exact fast path (a block's max |error| reaches
    /// [`crate::kernel::stats::EXACT_BELOW`] LSBs).
    pub wide_rows: u64,
    /// Rows redone with the scalar [`Stats::add`] (max |error| reaches
    /// [`crate::kernel::stats::sums_exact_below`] LSBs, or is NaN).
    pub scalar_rows: u64,
    /// Whether the run was redone without skipping (a maximum could hide among the
    /// skipped codes); the counts are the rerun's.
    pub reran_unskipped: bool,
}

impl RowPaths {
    /// Add another run's (or chunk's) counts.
    pub fn merge(&mut self, o: &RowPaths) {
        self.wide_rows += o.wide_rows;
        self.scalar_rows += o.scalar_rows;
        self.reran_unskipped |= o.reran_unskipped;
    }
}

/// The result of sweeping one config (or one shard of it).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConfigRun {
    /// The normalized config.
    pub config: Config,
    /// The mode used.
    pub mode: Mode,
    /// Total chunks of the whole (unsharded) sweep of this config.
    pub total_chunks: u32,
    /// The accumulators.
    pub acc: Acc,
    /// How this process computed them (zero in a state read from a file).
    #[serde(skip)]
    pub paths: RowPaths,
    /// Which figures were rechecked exactly (`sweep::exact`): the maxima and their
    /// arguments when every candidate within the f64 references' proven bound was.
    #[serde(default)]
    pub exact_checked: super::ExactChecked,
    /// Exhaustive runs: per rounding stage, the inputs (x, n) of the swept range where it
    /// meets an exact tie (`exact::tie_counts`; the same in every shard).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ties: Option<Vec<crate::exact::StageTies>>,
}

/// Equal results: everything but [`ConfigRun::paths`] (a shard may rerun where the whole
/// sweep does not, with the same accumulators).
impl PartialEq for ConfigRun {
    fn eq(&self, o: &ConfigRun) -> bool {
        self.config == o.config
            && self.mode == o.mode
            && self.total_chunks == o.total_chunks
            && self.acc == o.acc
    }
}

/// A whole sweep's raw state: what `glint sweep` writes as `sweep-state.json` and
/// `glint merge` combines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// The glint version that wrote the state.
    pub glint_version: String,
    /// What the sweep covers.
    pub spec: Spec,
    /// Which shard this is ([`Shard::ALL`] for a whole or merged sweep).
    pub shard: Shard,
    /// One run per config of the family.
    pub configs: Vec<ConfigRun>,
}

impl State {
    /// Read a state file (at most [`MAX_STATE_FILE`] bytes) and [`State::validate`] it.
    pub fn read(path: &Path) -> Result<State> {
        let text = crate::io::read::read_text(path, "sweep state", MAX_STATE_FILE)?;
        let s: State = serde_json::from_str(&text)
            .map_err(|e| Error::Invalid(format!("{}: not a sweep state: {e}", path.display())))?;
        s.validate()
            .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
        Ok(s)
    }

    /// Check a state read from a file against what a sweep writes: the spec's n range and
    /// sample count in range, a shard index below its count, every config buildable with the
    /// mode the spec gives it, its chunk count the one its sweep has (computed, not listed),
    /// exactly this shard's chunks, one albedo sum per n, and counts that agree (exact ≤
    /// faithful ≤ count, decreases ≤ pairs). Nothing is allocated by a claimed count.
    pub fn validate(&self) -> Result<()> {
        self.validate_spec()?;
        for c in &self.configs {
            self.validate_config(c)?;
        }
        Ok(())
    }

    /// The spec's n range and sample count, and the shard index.
    fn validate_spec(&self) -> Result<()> {
        let sp = &self.spec;
        if !(N_MIN <= sp.n_lo && sp.n_lo <= sp.n_hi && sp.n_hi <= N_MAX) {
            return bad(format!(
                "spec n range {}..={} (allowed: {N_MIN} <= n_lo <= n_hi <= {N_MAX})",
                sp.n_lo, sp.n_hi
            ));
        }
        let sampled_ok = |m: &Mode| match m {
            Mode::Sampled { samples, .. } => (1..=MAX_SAMPLES).contains(samples),
            Mode::Exhaustive => true,
        };
        if !sp.mode.as_ref().is_none_or(sampled_ok) {
            return bad(format!(
                "spec mode {:?} (allowed: 1..={MAX_SAMPLES} samples)",
                sp.mode
            ));
        }
        if self.shard.of == 0 || self.shard.k >= self.shard.of {
            return bad(format!(
                "shard {} of {} (allowed: an index below a count of at least 1)",
                self.shard.k, self.shard.of
            ));
        }
        Ok(())
    }

    /// One config: buildable, the spec's mode, its chunk count and this shard's chunks, one
    /// albedo sum per n, and its statistics.
    fn validate_config(&self, c: &ConfigRun) -> Result<()> {
        let sp = &self.spec;
        let name = &c.config.name;
        let p = Pipeline::new(&c.config)
            .map_err(|e| Error::Invalid(format!("not a sweep state: {e}")))?;
        let ctx = Ctx::new(&p, sp);
        if c.mode != ctx.mode {
            return bad(format!(
                "config {name}: mode {:?}, but the spec gives {:?}",
                c.mode, ctx.mode
            ));
        }
        let total = ctx.chunk_count();
        if c.total_chunks as u64 != total {
            return bad(format!(
                "config {name}: total_chunks {} (this config's sweep has {total})",
                c.total_chunks
            ));
        }
        let want = self.shard.range(total as usize);
        let a = &c.acc;
        if !a.chunks.is(want.start as u32..want.end as u32) {
            return bad(format!(
                "config {name}: chunks are not chunks {}..{} of shard {} of {}",
                want.start, want.end, self.shard.k, self.shard.of
            ));
        }
        if a.albedo_sum.len() != N_COUNT {
            return bad(format!(
                "config {name}: albedo_sum has {} entries (allowed: {N_COUNT}, one per n)",
                a.albedo_sum.len()
            ));
        }
        for (what, s) in [
            ("lobe_cs16", &a.lobe_cs16),
            ("lobe_cos_n", &a.lobe_cos_n),
            ("out_cs16", &a.out_cs16),
            ("out_cos_n", &a.out_cos_n),
        ] {
            validate_stats(name, what, s, &ctx, sp)?;
        }
        if a.lobe_decreases > a.pairs || a.out_decreases > a.pairs {
            return bad(format!(
                "config {name}: more decreases than the {} pairs compared",
                a.pairs
            ));
        }
        Ok(())
    }
}

/// The error of a state that is not what a sweep writes.
fn bad(m: String) -> Result<()> {
    Err(Error::Invalid(format!("not a sweep state: {m}")))
}

/// One statistic of a config: exact ≤ faithful ≤ count, a non-negative maximum, and an
/// argmax that is an input of the sweep (the report replays it).
fn validate_stats(name: &str, what: &str, s: &Stats, ctx: &Ctx, sp: &Spec) -> Result<()> {
    if !(s.exact <= s.faithful && s.faithful <= s.count) {
        return bad(format!(
            "config {name}: {what} counts exact {} <= faithful {} <= count {} do not hold",
            s.exact, s.faithful, s.count
        ));
    }
    if s.max_lsb < 0.0 {
        return bad(format!("config {name}: {what} max_lsb {}", s.max_lsb));
    }
    if let Some(m) = &s.argmax {
        let nl_ok = match (m.nl, ctx.nl_one) {
            (None, None) => true,
            (Some(v), Some(one)) => v <= one,
            _ => false,
        };
        if m.x > ctx.one || !sp.has_n(m.n) || !nl_ok {
            return bad(format!(
                "config {name}: {what} argmax (x {}, n {}, nl {:?}) is no input of the sweep (x <= {}, n in {}..={})",
                m.x, m.n, m.nl, ctx.one, sp.n_lo, sp.n_hi
            ));
        }
    }
    Ok(())
}

/// A merge of shard states fed one at a time (memory: the merged state and one input).
pub struct Merger {
    out: Option<State>,
}

impl Default for Merger {
    fn default() -> Merger {
        Merger::new()
    }
}

impl Merger {
    /// An empty merge.
    pub fn new() -> Merger {
        Merger { out: None }
    }

    /// Add a shard state; fails unless it has the same spec and configs as the first, none of
    /// its chunks is merged already, and the merged counts stay in range.
    pub fn add(&mut self, s: State) -> Result<()> {
        let Some(out) = &mut self.out else {
            self.out = Some(s);
            return Ok(());
        };
        if s.spec != out.spec || s.configs.len() != out.configs.len() {
            return Err(Error::Invalid(
                "merge: shards come from different sweeps (spec or config list differs)".into(),
            ));
        }
        for (o, c) in out.configs.iter().zip(&s.configs) {
            if o.config != c.config || o.mode != c.mode || o.total_chunks != c.total_chunks {
                return Err(Error::Invalid(format!(
                    "merge: shards come from different sweeps (config {} vs {})",
                    o.config.name, c.config.name
                )));
            }
            if let Some(r) = o.acc.chunks.overlap(&c.acc.chunks) {
                return Err(Error::Invalid(format!(
                    "merge: config {}: shard {} of {} repeats chunks {}..{} already merged (a shard given twice, or shards of different splits)",
                    o.config.name, s.shard.k, s.shard.of, r.start, r.end
                )));
            }
            if !o.acc.merge_fits(&c.acc) {
                return Err(Error::Invalid(format!(
                    "merge: config {}: the shards' counts overflow when added (not shards of one sweep)",
                    o.config.name
                )));
            }
        }
        for (o, c) in out.configs.iter_mut().zip(&s.configs) {
            let pairs = super::exact::equal_maxima(&o.acc, &c.acc);
            o.acc.merge(&c.acc);
            super::exact::settle_equal_maxima(&o.config, &mut o.acc, pairs);
            o.paths.merge(&c.paths);
            for (u, v) in o
                .exact_checked
                .uncertain
                .iter_mut()
                .zip(c.exact_checked.uncertain)
            {
                *u = u.max(v);
            }
        }
        Ok(())
    }

    /// The merged state; fails unless the shards covered every chunk (each at most once was
    /// checked by [`Merger::add`]).
    pub fn finish(self) -> Result<State> {
        let mut out = self
            .out
            .ok_or_else(|| Error::Invalid("merge: no shard states given".into()))?;
        for c in &out.configs {
            // shards were checked disjoint when added, so only gaps remain to be found
            let gaps = c.acc.chunks.gaps(c.total_chunks, 4);
            if !gaps.is_empty() {
                let list: Vec<String> = gaps
                    .iter()
                    .map(|r| format!("{}..{}", r.start, r.end))
                    .collect();
                return Err(Error::Invalid(format!(
                    "merge: config {}: the shards cover {} of {} chunks; chunks {}{} are missing (missing shards)",
                    c.config.name,
                    c.acc.chunks.len(),
                    c.total_chunks,
                    list.join(", "),
                    if gaps.len() == 4 { ", ..." } else { "" }
                )));
            }
        }
        // a statistic not certified in some shard is certified for the merge when its bound lies
        // below the merged maximum (which then comes from a certified shard)
        for c in &mut out.configs {
            let a = &c.acc;
            let max = [
                a.lobe_cs16.max_lsb,
                a.lobe_cos_n.max_lsb,
                a.out_cs16.max_lsb,
                a.out_cos_n.max_lsb,
            ];
            let ex = &mut c.exact_checked;
            for (u, m) in ex.uncertain.iter_mut().zip(max) {
                if *u < m {
                    *u = 0.0;
                }
            }
            ex.max_argmax = ex.uncertain.iter().all(|&u| u == 0.0);
        }
        out.shard = Shard::ALL;
        Ok(out)
    }
}

/// Merge shard states into the state of the whole sweep. Fails unless every state has the same
/// spec and configs and together they cover every chunk exactly once.
pub fn merge(states: &[State]) -> Result<State> {
    let mut m = Merger::new();
    for s in states {
        m.add(s.clone())?;
    }
    m.finish()
}
