//! The sweep's results: the exactly mergeable accumulators of one config, a config's run,
//! and a whole (or sharded) sweep's state, with the merge of shard states.

use super::spec::{Mode, Shard, Spec};
use super::stats::{self, Stats};
use crate::datapath::{Config, N_COUNT};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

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
    pub chunks: Vec<u32>,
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
            chunks: vec![],
        }
    }
}

impl Acc {
    /// Merge (exact and order-independent; the chunk list is kept sorted).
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
        self.chunks.extend_from_slice(&o.chunks);
        self.chunks.sort_unstable();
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
    /// [`crate::kernel::stats::WIDE_BELOW`] LSBs, or is NaN).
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

/// Merge shard states into the state of the whole sweep. Fails unless every state has the same
/// spec and configs and together they cover every chunk exactly once.
pub fn merge(states: &[State]) -> Result<State> {
    let first = states
        .first()
        .ok_or_else(|| Error::Invalid("merge: no shard states given".into()))?;
    let mut out = first.clone();
    for s in &states[1..] {
        if s.spec != first.spec || s.configs.len() != first.configs.len() {
            return Err(Error::Invalid(
                "merge: shards come from different sweeps (spec or config list differs)".into(),
            ));
        }
        for (o, c) in out.configs.iter_mut().zip(&s.configs) {
            if o.config != c.config || o.mode != c.mode {
                return Err(Error::Invalid(format!(
                    "merge: shards come from different sweeps (config {} vs {})",
                    o.config.name, c.config.name
                )));
            }
            o.acc.merge(&c.acc);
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
    }
    for c in &out.configs {
        let want: Vec<u32> = (0..c.total_chunks).collect();
        if c.acc.chunks != want {
            return Err(Error::Invalid(format!(
                "merge: config {}: the shards cover {} of {} chunks (missing or duplicated shards)",
                c.config.name,
                c.acc.chunks.len(),
                c.total_chunks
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
