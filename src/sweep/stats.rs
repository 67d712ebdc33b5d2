//! Streaming, exactly mergeable error statistics.
//!
//! Every field merges associatively and commutatively *bit for bit*: counts are integers, the
//! sums are fixed-point integers (`i128`/`u128`), and the maximum carries its argument with
//! ties broken by the smallest key `(n, x, nl)`. So a sweep gives identical statistics however
//! it is split into chunks, threads or shards, and merged.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Scales of [`Stats::sum`] (errors in LSBs × 2^24, truncated toward 0 per sample) and
/// [`Stats::sumsq`] (squared errors in LSB² × 2^16): one definition with the vectorized row
/// sums, which must agree with [`Stats::add`] bit for bit.
pub use crate::kernel::stats::{SQ_SCALE, SUM_SCALE};

pub(crate) mod dec {
    //! 128-bit integers as decimal strings in JSON.
    use super::*;
    pub fn ser_i<S: Serializer>(v: &i128, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&v.to_string())
    }
    pub fn de_i<'de, D: Deserializer<'de>>(d: D) -> Result<i128, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
    pub fn ser_u<S: Serializer>(v: &u128, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&v.to_string())
    }
    pub fn de_u<'de, D: Deserializer<'de>>(d: D) -> Result<u128, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
    pub fn ser_vu<S: Serializer>(v: &[u128], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.to_string()))
    }
    pub fn de_vu<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u128>, D::Error> {
        Vec::<String>::deserialize(d)?
            .into_iter()
            .map(|s| s.parse().map_err(serde::de::Error::custom))
            .collect()
    }
}

/// The input where a maximum was reached: replay it with
/// `glint eval --config C --n N --x-bits X`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArgMax {
    /// The input code x (raw bits).
    pub x: u64,
    /// The exponent.
    pub n: u16,
    /// The N·L code (modified models only).
    pub nl: Option<u64>,
    /// The signed error there, in output LSBs (datapath − reference).
    pub err_lsb: f64,
}

impl ArgMax {
    pub(crate) fn key(&self) -> (u16, u64, u64) {
        (self.n, self.x, self.nl.unwrap_or(0))
    }
}

/// Error statistics of one output against one reference, errors measured in LSBs.
///
/// ```
/// use glint::sweep::Stats;
/// let mut a = Stats::default();
/// a.add(0.25, 5, 16, None);
/// a.add(-1.5, 6, 16, None);
/// let mut b = Stats::default();
/// b.add(1.5, 2, 17, None);
/// let mut ab = a.clone();
/// ab.merge(&b);
/// let mut ba = b.clone();
/// ba.merge(&a);
/// assert_eq!(ab, ba);
/// assert_eq!(ab.count, 3);
/// assert_eq!(ab.max_lsb, 1.5);
/// assert_eq!(ab.argmax.unwrap().x, 6); // tie 1.5 = 1.5: the smaller n wins
/// assert!((ab.mean_lsb() - 0.25 / 3.0).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Stats {
    /// Samples.
    pub count: u64,
    /// Samples with |error| ≤ ½ LSB (the output is the reference rounded to nearest).
    pub exact: u64,
    /// Samples with |error| < 1 LSB (faithful).
    pub faithful: u64,
    /// Σ error · [`SUM_SCALE`].
    #[serde(serialize_with = "dec::ser_i", deserialize_with = "dec::de_i")]
    pub sum: i128,
    /// Σ error² · [`SQ_SCALE`].
    #[serde(serialize_with = "dec::ser_u", deserialize_with = "dec::de_u")]
    pub sumsq: u128,
    /// max |error| in LSBs.
    pub max_lsb: f64,
    /// Where the maximum is (smallest `(n, x, nl)` among equal maxima).
    pub argmax: Option<ArgMax>,
}

impl Stats {
    /// Add one sample's signed error `e` (LSBs) at input (x, n, nl).
    #[inline(always)]
    pub fn add(&mut self, e: f64, x: u64, n: u16, nl: Option<u64>) {
        let a = e.abs();
        self.count += 1;
        self.exact += (a <= 0.5) as u64;
        self.faithful += (a < 1.0) as u64;
        self.sum += (e * SUM_SCALE) as i64 as i128;
        self.sumsq += (e * e * SQ_SCALE) as u128;
        if a >= self.max_lsb {
            let cand = ArgMax {
                x,
                n,
                nl,
                err_lsb: e,
            };
            if a > self.max_lsb || self.argmax.is_none_or(|m| cand.key() < m.key()) {
                self.max_lsb = a;
                self.argmax = Some(cand);
            }
        }
    }

    /// Merge another accumulator into this one (exact, order-independent).
    pub fn merge(&mut self, o: &Stats) {
        self.count += o.count;
        self.exact += o.exact;
        self.faithful += o.faithful;
        self.sum += o.sum;
        self.sumsq += o.sumsq;
        if let Some(m) = o.argmax {
            let better = match self.argmax {
                None => true,
                Some(s) => {
                    o.max_lsb > self.max_lsb || (o.max_lsb == self.max_lsb && m.key() < s.key())
                }
            };
            if better {
                self.max_lsb = o.max_lsb;
                self.argmax = Some(m);
            }
        }
    }

    /// Mean (signed) error in LSBs: the bias.
    pub fn mean_lsb(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        self.sum as f64 / SUM_SCALE / self.count as f64
    }

    /// Root-mean-square error in LSBs.
    pub fn rms_lsb(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        (self.sumsq as f64 / SQ_SCALE / self.count as f64).sqrt()
    }
}
