//! How much work each chunk of a sweep is, for the progress bar's ETA.
//!
//! Chunks are far from equal: an exhaustive block of low codes is unlit and added in bulk
//! (a few operations per n), while a block of high codes evaluates every sample. Counting
//! chunks made the ETA of an exhaustive sweep several times too short through its first half.
//! The work of a chunk is the number of samples it evaluates one by one, plus one per n for
//! its bulk part, so the measured throughput (samples per second) stays nearly constant
//! through a config and the ETA follows it.

use super::plan::{Chunk, Ctx};
use super::spec::Mode;
use crate::datapath::N_MIN;
use rayon::prelude::*;

impl Ctx {
    /// The work of chunk `c`: the samples it evaluates one by one, plus one per n.
    pub(super) fn chunk_work(&self, c: &Chunk) -> u64 {
        match *c {
            Chunk::Block { lo, hi, n_lo, n_hi } => (n_lo..=n_hi)
                .map(|n| {
                    let cut = self.cut.get((n - N_MIN) as usize).copied().unwrap_or(0);
                    hi - lo.max(cut.min(hi)) + 1
                })
                .sum(),
            Chunk::Strata { .. } => match self.mode {
                Mode::Sampled { samples, .. } => {
                    let n_count = (self.spec.n_hi - self.spec.n_lo + 1) as u64;
                    2 * samples.div_ceil(n_count).clamp(1, self.one + 1) + 1
                }
                Mode::Exhaustive => 1,
            },
            Chunk::Hard => 1 + self.p.hard_cases().len() as u64,
            Chunk::Energy { lo, hi } => (self.spec.n_lo..=self.spec.n_hi)
                .map(|n| {
                    let lit = self.lit[(n - N_MIN) as usize];
                    hi - lo.max(lit.min(hi)) + 1
                })
                .sum(),
        }
    }

    /// The work of the chunks `range`.
    pub(super) fn work(&self, range: std::ops::Range<usize>) -> u64 {
        range
            .into_par_iter()
            .map(|i| self.chunk_work(&self.chunk(i as u64)))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use crate::datapath::{Config, Pipeline};
    use crate::sweep::{run_config, work_total, Shard, Spec};
    use std::sync::atomic::{AtomicU64, Ordering};

    /// The progress of an exhaustive sweep counts every lit sample, reaches exactly the total
    /// it announced, and gives the unlit codes (most of them at large n) next to nothing.
    #[test]
    fn work_counts_the_lit_samples_and_reaches_the_total() {
        for name in ["q10", "q12-half-even"] {
            let cfg = Config::preset(name).unwrap();
            let spec = Spec {
                n_lo: 16,
                n_hi: 300,
                mode: Some(crate::sweep::Mode::Exhaustive),
                ..Spec::default()
            };
            let total = work_total(std::slice::from_ref(&cfg), &spec, Shard::ALL).unwrap();
            let done = AtomicU64::new(0);
            let progress = |k: u64| {
                done.fetch_add(k, Ordering::Relaxed);
            };
            run_config(&cfg, &spec, Shard::ALL, &progress).unwrap();
            assert_eq!(done.load(Ordering::Relaxed), total, "{name}");
            let p = Pipeline::new(&cfg).unwrap();
            let codes = (1u64 << p.f_in()) + 1;
            let lit: u64 = (16..=300).map(|n| codes - p.first_lit(n)).sum();
            let nominal = codes * 285;
            assert!(total >= lit, "{name}: {total} < {lit} lit samples");
            assert!(
                total < lit + nominal / 4,
                "{name}: {total} counts most unlit codes ({lit} lit of {nominal})"
            );
        }
    }
}
