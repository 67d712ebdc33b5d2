//! What a sweep covers: the mode (exhaustive or sampled), the n range and the shard.

use crate::datapath::{N_MAX, N_MIN};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Exhaustive is the default when codes × exponents is at most this.
pub const EXHAUSTIVE_LIMIT: u64 = 1 << 30;
/// Default sample count of a sampled sweep (per config).
pub const DEFAULT_SAMPLES: u64 = 1 << 24;
/// Default seed.
pub const DEFAULT_SEED: u64 = 1;

/// How the (x, n) space is covered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Mode {
    /// Every input code × every n in range.
    Exhaustive,
    /// Stratified sampling (about `samples` grid samples) plus the hard cases.
    Sampled {
        /// About this many grid samples (split equally over the n in range).
        samples: u64,
        /// Seed of the SplitMix64 streams (one per n).
        seed: u64,
    },
}

/// One shard of a sweep: `k` of `of` (0-based `k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard's index, `0..of`.
    pub k: u32,
    /// How many shards the sweep is split into.
    pub of: u32,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 0, of: 1 };

    /// Parse `K/N` with 0 ≤ K < N.
    ///
    /// ```
    /// use glint::sweep::Shard;
    /// assert_eq!(Shard::parse("1/4").unwrap(), Shard { k: 1, of: 4 });
    /// assert!(Shard::parse("5/4").is_err());
    /// assert!(Shard::parse("x").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::Input(format!(
                "--shard '{s}' is not K/N with 0 <= K < N (e.g. 0/4 .. 3/4)"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, of): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if of == 0 || k >= of {
            return Err(bad());
        }
        Ok(Shard { k, of })
    }

    /// The chunk indices of this shard out of `c`.
    pub fn range(&self, c: usize) -> std::ops::Range<usize> {
        let (k, of) = (self.k as usize, self.of as usize);
        k * c / of..(k + 1) * c / of
    }
}

/// What a sweep covers (everything except the configs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Spec {
    /// Smallest n.
    pub n_lo: u32,
    /// Largest n.
    pub n_hi: u32,
    /// `None`: exhaustive where codes × n ≤ `exhaustive_limit`, else sampled with the
    /// defaults; `Some` forces a mode for every config.
    pub mode: Option<Mode>,
    /// The automatic choice's limit (default [`EXHAUSTIVE_LIMIT`]).
    pub exhaustive_limit: u64,
}

impl Default for Spec {
    fn default() -> Spec {
        Spec {
            n_lo: N_MIN,
            n_hi: N_MAX,
            mode: None,
            exhaustive_limit: EXHAUSTIVE_LIMIT,
        }
    }
}

impl Spec {
    /// The mode used for a config with `f_in` input fraction bits.
    ///
    /// ```
    /// use glint::sweep::{Mode, Spec};
    /// let s = Spec::default();
    /// assert_eq!(s.mode_for(16), Mode::Exhaustive);
    /// assert!(matches!(s.mode_for(24), Mode::Sampled { .. }));
    /// ```
    pub fn mode_for(&self, f_in: u32) -> Mode {
        if let Some(m) = self.mode {
            return m;
        }
        let total = ((1u64 << f_in) + 1).saturating_mul((self.n_hi - self.n_lo + 1) as u64);
        if total <= self.exhaustive_limit {
            Mode::Exhaustive
        } else {
            Mode::Sampled {
                samples: DEFAULT_SAMPLES,
                seed: DEFAULT_SEED,
            }
        }
    }

    /// Whether `n` is in the sweep's range.
    pub(super) fn has_n(&self, n: u32) -> bool {
        (self.n_lo..=self.n_hi).contains(&n)
    }
}
