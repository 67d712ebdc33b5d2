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
//! `exp(n₀·ln x)` at the first n and then multiplied by x for each next n (relative error
//! ≤ 1009·2⁻⁵³ ≈ 10⁻¹³, far below any LSB here). The output is compared with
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
//! every value fits) and reduces the row with [`Kernel::row_sums`]: the four errors per
//! sample (the f64 cs_16 is four squarings, cos^n one multiply per n), exact/faithful counts,
//! integer sums, the maximum as a bit pattern, monotonicity and energy, all vectorized. The
//! argmax is searched in a second scalar pass over the row only when the row's maximum can
//! replace the running one. A block of a row whose maximum reaches
//! [`crate::kernel::stats::EXACT_BELOW`] (2^17) LSBs is summed again on a wide exact path
//! (each fixed-point integer split into high and low 32-bit parts); a statistic whose row
//! maximum reaches [`crate::kernel::stats::WIDE_BELOW`] (2^33) LSBs, or is NaN, is redone
//! with the scalar [`Stats::add`].
//! The result is bit-identical to adding every sample with [`Stats::add`] (tested).
//!
//! Below a cutoff per n (under the first lit code, where f64 cs_16 is exactly 0 and
//! cos^n · scale < 2^−30 LSB) the codes are not evaluated: they add exactly what an error of 0
//! adds (count, exact, faithful; 0 to the sums, pairs without decrease, no energy), which the
//! sweep adds in bulk. Only the maximum could differ, so [`run_config`] checks that every
//! measured maximum lies above what a skipped sample can reach and otherwise reruns without
//! skipping. Chunk boundaries are unchanged.

mod stats;

pub use stats::{ArgMax, Stats, SQ_SCALE, SUM_SCALE};

use crate::datapath::{coef_f64, energy_weight, Config, Pipeline, N_COUNT, N_MAX, N_MIN};
use crate::error::{Error, Result};
use crate::format::Round;
use crate::kernel::Kernel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Codes per exhaustive chunk.
pub const BLOCK: u64 = 4096;
/// Exponents per exhaustive chunk.
pub const N_GROUP: u32 = 64;
/// Exhaustive is the default when codes × exponents is at most this.
pub const EXHAUSTIVE_LIMIT: u64 = 1 << 30;
/// A sampled sweep computes its energy sums exactly over the lit input grid (every code from
/// [`Pipeline::first_lit`] up, every n) when that grid has at most this many samples (q24
/// over all n: about 1.1·10⁹); otherwise they are estimated from the strata.
pub const EXACT_ENERGY_LIMIT: u64 = 1 << 31;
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
}

/// Parse a width list: `8..=24`, `8..24`, `8,12,16` or `16`; every width in 4..=48.
///
/// ```
/// use glint::sweep::parse_widths;
/// assert_eq!(parse_widths("8..=10").unwrap(), [8, 9, 10]);
/// assert_eq!(parse_widths("8,12").unwrap(), [8, 12]);
/// assert!(parse_widths("20..=8").is_err());
/// assert!(parse_widths("2..=8").is_err());
/// assert!(parse_widths("8,8").is_err()); // two configs of one name
/// ```
pub fn parse_widths(s: &str) -> Result<Vec<u32>> {
    let bad = |why: &str| {
        Error::Input(format!(
            "--widths '{s}': {why} (e.g. 8..=24 or 8,12,16; each 4..=48)"
        ))
    };
    let v: Vec<u32> = if let Some((a, b)) = s.split_once("..") {
        let (incl, b) = match b.strip_prefix('=') {
            Some(b) => (true, b),
            None => (false, b),
        };
        let a: u32 = a.trim().parse().map_err(|_| bad("not a range"))?;
        let b: u32 = b.trim().parse().map_err(|_| bad("not a range"))?;
        let hi = if incl { b } else { b.saturating_sub(1) };
        if hi < a {
            return Err(bad("empty range"));
        }
        (a..=hi).collect()
    } else {
        s.split(',')
            .map(|t| t.trim().parse().map_err(|_| bad("not a number")))
            .collect::<Result<_>>()?
    };
    if v.is_empty() || v.iter().any(|w| !(4..=48).contains(w)) {
        return Err(bad("width out of range"));
    }
    if let Some(w) = v
        .iter()
        .enumerate()
        .find_map(|(i, w)| v[..i].contains(w).then_some(w))
    {
        return Err(bad(&format!("{w} is given twice")));
    }
    Ok(v)
}

/// Parse a rounding list: `trunc,half-even`.
///
/// ```
/// use glint::{format::Round, sweep::parse_roundings};
/// assert_eq!(parse_roundings("trunc,half-even").unwrap(), [Round::Trunc, Round::HalfEven]);
/// assert!(parse_roundings("nearest").is_err());
/// assert!(parse_roundings("trunc,trunc").is_err());
/// ```
pub fn parse_roundings(s: &str) -> Result<Vec<Round>> {
    let v: Vec<Round> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<Round>()
                .map_err(|e| Error::Input(format!("--rounding: {e}")))
        })
        .collect::<Result<_>>()?;
    if let Some(r) = v
        .iter()
        .enumerate()
        .find_map(|(i, r)| v[..i].contains(r).then_some(r))
    {
        return Err(Error::Input(format!(
            "--rounding '{s}': {r} is given twice (each mode once)"
        )));
    }
    Ok(v)
}

/// Parse an exponent range `16..=1024` (or one n).
///
/// ```
/// assert_eq!(glint::sweep::parse_n_range("16..=64").unwrap(), (16, 64));
/// assert!(glint::sweep::parse_n_range("8..=64").is_err());
/// ```
pub fn parse_n_range(s: &str) -> Result<(u32, u32)> {
    let bad = || {
        Error::Input(format!(
            "--n '{s}' is not a range within {N_MIN}..={N_MAX} (e.g. 16..=1024)"
        ))
    };
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => {
            let (incl, b) = match b.strip_prefix('=') {
                Some(b) => (true, b),
                None => (false, b),
            };
            let a: u32 = a.trim().parse().map_err(|_| bad())?;
            let b: u32 = b.trim().parse().map_err(|_| bad())?;
            (
                a,
                if incl {
                    b
                } else {
                    b.checked_sub(1).ok_or_else(bad)?
                },
            )
        }
        None => {
            let a = s.trim().parse().map_err(|_| bad())?;
            (a, a)
        }
    };
    if a < N_MIN || b > N_MAX || a > b {
        return Err(bad());
    }
    Ok((a, b))
}

/// Expand a base config into a family: every `width` (all stages' fraction bits, including
/// the input, N·L and output; the coefficient constants follow the output width unless the
/// base fixes them) × every `rounding` (all rounding stages; the constants' rounding is kept).
/// `None` keeps the base's widths or roundings. Names are `BASE-wW-ROUND`.
///
/// ```
/// use glint::{datapath::Config, format::Round, sweep::expand};
/// let f = expand(&Config::preset("q16").unwrap(), Some(&[8, 12]), Some(&[Round::HalfEven]));
/// assert_eq!(f.len(), 2);
/// assert_eq!(f[1].name, "q16-w12-half-even");
/// assert!(f[1].square.iter().all(|s| s.frac == 12 && s.round == Round::HalfEven));
/// assert_eq!(expand(&Config::preset("q8").unwrap(), None, None)[0].name, "q8");
/// ```
pub fn expand(base: &Config, widths: Option<&[u32]>, roundings: Option<&[Round]>) -> Vec<Config> {
    let ws: Vec<Option<u32>> = match widths {
        Some(w) => w.iter().map(|&w| Some(w)).collect(),
        None => vec![None],
    };
    let rs: Vec<Option<Round>> = match roundings {
        Some(r) => r.iter().map(|&r| Some(r)).collect(),
        None => vec![None],
    };
    let mut out = Vec::new();
    for &w in &ws {
        for &r in &rs {
            let mut c = base.clone();
            let mut name = base.name.clone();
            if let Some(w) = w {
                name.push_str(&format!("-w{w}"));
                c.input.frac = w;
                c.mul.frac = w;
                for s in &mut c.square {
                    s.frac = w;
                }
                if let Some(nl) = c.nl.as_mut() {
                    nl.input_frac = w;
                    nl.frac = w;
                }
                if let Some(cm) = c.coef_mul.as_mut() {
                    cm.frac = w;
                }
            }
            if let Some(r) = r {
                name.push_str(&format!("-{}", r.name()));
                c.mul.round = r;
                for s in &mut c.square {
                    s.round = r;
                }
                if let Some(nl) = c.nl.as_mut() {
                    nl.round = r;
                }
                if let Some(cm) = c.coef_mul.as_mut() {
                    cm.round = r;
                }
            }
            c.name = name;
            out.push(c);
        }
    }
    out
}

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

/// A chunk of work.
#[derive(Debug, Clone, Copy)]
enum Chunk {
    /// Codes `lo..hi` × n in `n_lo..=n_hi`.
    Block {
        lo: u64,
        hi: u64,
        n_lo: u32,
        n_hi: u32,
    },
    /// Stratified samples at one n.
    Strata { n: u32 },
    /// The hard cases.
    Hard,
    /// Sampled mode with exact energy: the output's energy sum over the lit codes of
    /// `lo..hi`, every n.
    Energy { lo: u64, hi: u64 },
}

/// Everything a chunk needs, resolved once per config.
struct Ctx {
    p: Pipeline,
    k: Kernel,
    spec: Spec,
    mode: Mode,
    one: u64,
    /// coef_f64(n), index n − 16 (1.0 when there is no coef stage).
    coef: Vec<f64>,
    lobe_scale: f64,
    out_scale: f64,
    nl_one: Option<u64>,
    model: crate::reference::Model,
    /// First lit code per n (index n − 16; sampled mode with exact energy only).
    lit: Vec<u64>,
    /// Whether the energy sums are exact (exhaustive, or sampled with the lit grid small
    /// enough: [`EXACT_ENERGY_LIMIT`]).
    energy_exact: bool,
    /// Exhaustive mode: per n (index n − 16) the codes below which every sample is skipped
    /// and added in bulk (see [`Ctx::with_skip_plan`]); empty: nothing is skipped.
    cut: Vec<u64>,
}

/// What skipping did in a chunk (or a merge of chunks): whether any sample was skipped and
/// whether a skipped region's neighbour code turned out lit (then the skip is not valid).
#[derive(Debug, Clone, Copy, Default)]
struct Skip {
    any: bool,
    bad: bool,
}

impl Skip {
    fn or(self, o: Skip) -> Skip {
        Skip {
            any: self.any || o.any,
            bad: self.bad || o.bad,
        }
    }
}

/// Every skipped sample's |error| vs cos^n (lobe and output) is below this many LSBs, so it
/// adds exactly what an error of 0 adds to the counts and fixed-point sums
/// (`trunc(e·2^24) = 0` needs |e| < 2^−24, `trunc(e²·2^16) = 0` needs |e| < 2^−8).
const SKIP_TOL: f64 = 1.0 / (1u64 << 30) as f64;

impl Ctx {
    fn new(p: &Pipeline, spec: &Spec) -> Ctx {
        let cfg = p.config();
        let coef = (N_MIN..=N_MAX)
            .map(|n| match &p.coef {
                Some(_) => coef_f64(cfg.coef, cfg.model, n as f64),
                None => 1.0,
            })
            .collect();
        Ctx {
            p: p.clone(),
            k: Kernel::new(p),
            spec: *spec,
            mode: spec.mode_for(p.f_in),
            one: 1u64 << p.f_in,
            coef,
            lobe_scale: (p.lobe_format().frac as f64).exp2(),
            out_scale: (p.out_format().frac as f64).exp2(),
            nl_one: p.nl.as_ref().map(|s| 1u64 << s.input_frac),
            model: cfg.model,
            lit: vec![],
            energy_exact: true,
            cut: vec![],
        }
        .with_energy_plan()
        .with_skip_plan()
    }

    /// Exhaustive mode: the skip cutoff per n. Below `cut(n)` every code x has
    ///
    /// 1. lobe = out = 0 (`cut ≤ first_lit(n)`; every stage is monotone, and the code
    ///    `cut − 1` is evaluated as the row's left neighbour and checked to be 0);
    /// 2. f64 cs_16 exactly 0: `1 − a·(1 − x·2^−F) ≤ 0` as the row computes it (a monotone
    ///    predicate in x: every operation rounds monotonically), so `pow16` gives +0 and both
    ///    cs_16 errors are exactly 0;
    /// 3. `(x/2^F)^n · K ≤ SKIP_TOL / 2` with `K = max(2^F_lobe, |c(n)|·2^F_out)`: the computed
    ///    cos^n (relative error ≤ 10⁻¹³, see the module docs) times either scale is below
    ///    [`SKIP_TOL`], so both cos^n errors are in (−2^−30, 0] LSB: exact, faithful, and 0 in
    ///    both fixed-point sums.
    ///
    /// Such a sample adds to every statistic what an error of 0 adds, except possibly to the
    /// maximum; [`run_config`] checks that the measured maxima exceed what a skipped sample
    /// can reach (and reruns without skipping otherwise), so the result is bit-identical.
    fn with_skip_plan(mut self) -> Ctx {
        if self.mode != Mode::Exhaustive {
            return self;
        }
        let one = self.one;
        let inv = 1.0 / one as f64;
        self.cut = (N_MIN..=N_MAX)
            .map(|n| {
                if !(self.spec.n_lo..=self.spec.n_hi).contains(&n) {
                    return 0;
                }
                let a = n as f64 / 16.0;
                // smallest code with 1 − a·d > 0 (cs_16 > 0 from there on)
                let cs_pos = |x: u64| 1.0 - a * (1.0 - x as f64 * inv) > 0.0;
                let (mut lo, mut hi) = (0u64, one);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if cs_pos(mid) {
                        hi = mid;
                    } else {
                        lo = mid + 1;
                    }
                }
                let cs_end = lo;
                let c = self.coef[(n - N_MIN) as usize].abs();
                let k = self.lobe_scale.max(c * self.out_scale);
                if !k.is_finite() {
                    return 0;
                }
                // x/2^F < xl ⇒ (x/2^F)^n · K < SKIP_TOL / 2 (up to ~10⁻¹² relative)
                let xl = (((SKIP_TOL / 2.0).ln() - k.ln()) / n as f64).exp();
                let cos_end = if xl.is_finite() && xl > 0.0 {
                    ((xl * one as f64).floor() as u64).min(one)
                } else {
                    0
                };
                let hi = cs_end.min(cos_end);
                if hi == 0 {
                    0
                } else {
                    hi.min(self.p.first_lit(n))
                }
            })
            .collect();
        self
    }

    /// Decide whether a sampled sweep computes its energy exactly over the lit grid.
    fn with_energy_plan(mut self) -> Ctx {
        if let Mode::Sampled { .. } = self.mode {
            self.lit = (N_MIN..=N_MAX)
                .map(|n| {
                    if (self.spec.n_lo..=self.spec.n_hi).contains(&n) {
                        self.p.first_lit(n)
                    } else {
                        self.one + 1
                    }
                })
                .collect();
            let total: u64 = self.lit.iter().map(|&l| self.one + 1 - l).sum();
            self.energy_exact = total <= EXACT_ENERGY_LIMIT;
        }
        self
    }

    fn chunks(&self) -> Vec<Chunk> {
        match self.mode {
            Mode::Exhaustive => {
                let codes = self.one + 1;
                let mut v = vec![];
                for b in 0..codes.div_ceil(BLOCK) {
                    let mut n = self.spec.n_lo;
                    while n <= self.spec.n_hi {
                        let hi = (n + N_GROUP - 1).min(self.spec.n_hi);
                        v.push(Chunk::Block {
                            lo: b * BLOCK,
                            hi: ((b + 1) * BLOCK).min(codes),
                            n_lo: n,
                            n_hi: hi,
                        });
                        n = hi + 1;
                    }
                }
                v
            }
            Mode::Sampled { .. } => {
                let mut v: Vec<Chunk> = (self.spec.n_lo..=self.spec.n_hi)
                    .map(|n| Chunk::Strata { n })
                    .chain(std::iter::once(Chunk::Hard))
                    .collect();
                if self.energy_exact {
                    let codes = self.one + 1;
                    let lo = *self.lit.iter().min().unwrap_or(&codes);
                    let mut b = lo / BLOCK;
                    while b * BLOCK < codes {
                        v.push(Chunk::Energy {
                            lo: b * BLOCK,
                            hi: ((b + 1) * BLOCK).min(codes),
                        });
                        b += 1;
                    }
                }
                v
            }
        }
    }
}

use crate::kernel::stats::{errors, pow16, ErrRow, Row, RowSums, Sample, WIDE_BELOW};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// Rows (per statistic) summed partly on the fast rows' wide path, and rows redone with the
/// scalar [`Stats::add`] since their errors reach [`WIDE_BELOW`]; see [`row_path_counts`].
static WIDE_ROWS: AtomicU64 = AtomicU64::new(0);
static SCALAR_ROWS: AtomicU64 = AtomicU64::new(0);

/// Process-wide counts of exhaustive rows (one per statistic) whose sums took the wide fast
/// path, and of rows redone with the scalar per-sample definition (for tests and profiling).
#[doc(hidden)]
pub fn row_path_counts() -> (u64, u64) {
    (WIDE_ROWS.load(Relaxed), SCALAR_ROWS.load(Relaxed))
}

/// Kernel storage for exhaustive blocks: u32 when every value fits, else u64.
trait Buf: Sample + Default {
    fn from_u64(v: u64) -> Self;
    fn eval(k: &Kernel, x: &[Self], n: &[u16], nl: Option<&[Self]>, l: &mut [Self], o: &mut [Self]);
}

impl Buf for u32 {
    fn from_u64(v: u64) -> u32 {
        v as u32
    }
    fn eval(k: &Kernel, x: &[u32], n: &[u16], nl: Option<&[u32]>, l: &mut [u32], o: &mut [u32]) {
        k.eval_u32(x, n, nl, l, o)
    }
}

impl Buf for u64 {
    fn from_u64(v: u64) -> u64 {
        v
    }
    fn eval(k: &Kernel, x: &[u64], n: &[u16], nl: Option<&[u64]>, l: &mut [u64], o: &mut [u64]) {
        k.eval(x, n, nl, l, o)
    }
}

/// Energy weight × half-cells of code `x`, split at 32 bits.
fn hw_split(model: crate::reference::Model, x: u64, one: u64, f_in: u32) -> (u32, u32) {
    let h = if x == 0 || x == one { 1 } else { 2 };
    let hw = energy_weight(model, x, f_in) * h;
    (hw as u32, (hw >> 32) as u32)
}

/// Merge one row's fast accumulators into `st` (count `cnt`); the argmax is searched in the
/// row only when the row's maximum can replace the running one.
fn merge_row<O: Sample>(
    st: &mut Stats,
    er: &ErrRow,
    k: usize,
    row: &Row<O>,
    x0: u64,
    n: u16,
    nl: Option<u64>,
) {
    st.count += (row.lobe.len() - row.first) as u64;
    st.exact += er.exact;
    st.faithful += er.faithful;
    st.sum += er.sum;
    st.sumsq += er.sumsq;
    let m = er.max_abs();
    let better = match st.argmax {
        None => true,
        Some(am) => m > st.max_lsb || (m == st.max_lsb && am.n > n),
    };
    if better && row.first < row.lobe.len() {
        // the samples before `max_from` are below the maximum
        let i = (row.first.max(er.max_from)..row.lobe.len())
            .find(|&i| errors(row, i)[k].abs().to_bits() == er.max_bits)
            .expect("the row maximum is one of its errors");
        let cand = ArgMax {
            x: x0 + i as u64,
            n,
            nl,
            err_lsb: errors(row, i)[k],
        };
        if st
            .argmax
            .is_none_or(|am| m > st.max_lsb || cand.key() < am.key())
        {
            st.max_lsb = m;
            st.argmax = Some(cand);
        }
    }
}

fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Buffers of one evaluation batch at one n.
struct Batch {
    x: Vec<u64>,
    n: Vec<u16>,
    nl: Vec<u64>,
    lobe: Vec<u64>,
    out: Vec<u64>,
}

impl Batch {
    fn new(len: usize, nl_one: Option<u64>) -> Batch {
        Batch {
            x: vec![0; len],
            n: vec![0; len],
            nl: vec![nl_one.unwrap_or(0); len],
            lobe: vec![0; len],
            out: vec![0; len],
        }
    }

    fn run(&mut self, k: &Kernel, has_nl: bool) {
        let nl = has_nl.then_some(&self.nl[..]);
        k.eval(&self.x, &self.n, nl, &mut self.lobe, &mut self.out);
    }
}

impl Ctx {
    /// An exhaustive chunk: codes `lo..hi` (plus `lo − 1` for the monotonicity pair) × n in
    /// `n_lo..=n_hi`, one kernel call and one vectorized row reduction per n.
    ///
    /// The codes below the skip cutoff ([`Ctx::with_skip_plan`]) of each n are not evaluated:
    /// they are added in bulk as samples with error 0 (count, exact, faithful; lobe and output
    /// 0, so no decrease and no energy). Each evaluated row starts one code before its first
    /// evaluated code, for the monotonicity pair (and that code is checked to be unlit).
    fn block<O: Buf>(&self, acc: &mut Acc, lo: u64, hi: u64, n_lo: u32, n_hi: u32) -> Skip {
        let inv = 1.0 / self.one as f64;
        let cut = |n: u32| {
            self.cut
                .get((n - N_MIN) as usize)
                .map_or(lo, |&c| c.clamp(lo, hi))
        };
        let g = (n_lo..=n_hi).map(cut).min().unwrap_or(lo);
        // the previous code (lo − 1) when lo > 0: the first code of the unskipped row
        let start = lo.saturating_sub(1);
        // the buffers cover base..hi
        let base = if g > lo { g - 1 } else { start };
        let len = (hi - base) as usize;
        let mut skip = Skip::default();
        let x: Vec<O> = (base..hi).map(O::from_u64).collect();
        let xf: Vec<f64> = (base..hi).map(|x| x as f64 * inv).collect();
        let d: Vec<f64> = xf.iter().map(|&x| 1.0 - x).collect();
        let (hw_lo, hw_hi): (Vec<u32>, Vec<u32>) = (base..hi)
            .map(|x| hw_split(self.model, x, self.one, self.p.f_in))
            .unzip();
        let n0 = n_lo as f64;
        let mut cpow: Vec<f64> = xf
            .iter()
            .map(|&x| if x > 0.0 { (n0 * x.ln()).exp() } else { 0.0 })
            .collect();
        let nl = vec![O::from_u64(self.nl_one.unwrap_or(0)); len];
        let nl = self.nl_one.is_some().then_some(&nl[..]);
        let mut nb = vec![0u16; len];
        let (mut lobe, mut out) = (vec![O::default(); len], vec![O::default(); len]);
        for n in n_lo..=n_hi {
            let s = cut(n);
            // the row: codes r0.. of the buffers; measured from `first`
            let (r0, first) = if s > lo {
                ((s - 1 - base) as usize, 1)
            } else {
                (0, (lo - base) as usize)
            };
            nb[r0..].fill(n as u16);
            O::eval(
                &self.k,
                &x[r0..],
                &nb[r0..],
                nl.map(|v| &v[r0..]),
                &mut lobe[r0..],
                &mut out[r0..],
            );
            if s > lo {
                skip.any = true;
                skip.bad |= lobe[r0].to_u64() != 0 || out[r0].to_u64() != 0;
            }
            let row = Row {
                lobe: &lobe[r0..],
                out: &out[r0..],
                first,
                d: &d[r0..],
                cpow: &cpow[r0..],
                hw_lo: &hw_lo[r0..],
                hw_hi: &hw_hi[r0..],
                a: n as f64 / 16.0,
                c: self.coef[(n - N_MIN) as usize] * 1.0,
                lobe_scale: self.lobe_scale,
                out_scale: self.out_scale,
            };
            let x0 = base + r0 as u64;
            let rlen = len - r0;
            let mut rs = RowSums::default();
            self.k.row_sums(&row, &mut rs);
            let n16 = n as u16;
            let stats = [
                &mut acc.lobe_cs16,
                &mut acc.lobe_cos_n,
                &mut acc.out_cs16,
                &mut acc.out_cos_n,
            ];
            let skipped = s - lo;
            for (k, st) in stats.into_iter().enumerate() {
                if rs.err[k].max_abs() < WIDE_BELOW {
                    if rs.err[k].wide_blocks > 0 {
                        WIDE_ROWS.fetch_add(1, Relaxed);
                    }
                    merge_row(st, &rs.err[k], k, &row, x0, n16, self.nl_one);
                } else {
                    SCALAR_ROWS.fetch_add(1, Relaxed);
                    // errors too large for the fast sums: the exact scalar definition
                    for i in first..rlen {
                        st.add(errors(&row, i)[k], x0 + i as u64, n16, self.nl_one);
                    }
                }
                // the skipped codes: error 0 to within the sums' resolution
                st.count += skipped;
                st.exact += skipped;
                st.faithful += skipped;
            }
            acc.albedo_sum[(n - N_MIN) as usize] += rs.albedo;
            acc.lobe_decreases += rs.lobe_dec;
            acc.out_decreases += rs.out_dec;
            // every pair (x − 1, x) of start..hi; the skipped ones are (0, 0)
            acc.pairs += hi - start - 1;
            for (c, &x) in cpow.iter_mut().zip(&xf) {
                *c *= x;
            }
        }
        skip
    }

    /// An exact-energy chunk of a sampled sweep: Σ out · w · half-cells over the lit codes of
    /// `lo..hi`, for every n of the spec.
    fn energy<O: Buf>(&self, acc: &mut Acc, lo: u64, hi: u64) {
        let len = (hi - lo) as usize;
        let x: Vec<O> = (lo..hi).map(O::from_u64).collect();
        let (hw_lo, hw_hi): (Vec<u32>, Vec<u32>) = (lo..hi)
            .map(|x| hw_split(self.model, x, self.one, self.p.f_in))
            .unzip();
        let nl = vec![O::from_u64(self.nl_one.unwrap_or(0)); len];
        let mut nb = vec![0u16; len];
        let (mut lobe, mut out) = (vec![O::default(); len], vec![O::default(); len]);
        for n in self.spec.n_lo..=self.spec.n_hi {
            let lit = self.lit[(n - N_MIN) as usize];
            if lit >= hi {
                continue;
            }
            let s = (lit.max(lo) - lo) as usize;
            nb[s..].fill(n as u16);
            let nl = self.nl_one.is_some().then_some(&nl[s..]);
            O::eval(
                &self.k,
                &x[s..],
                &nb[s..],
                nl,
                &mut lobe[s..],
                &mut out[s..],
            );
            acc.albedo_sum[(n - N_MIN) as usize] +=
                self.k.energy_sum(&out[s..], &hw_lo[s..], &hw_hi[s..]);
        }
    }

    /// Add one sample to `acc` given its evaluated lobe and output.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        acc: &mut Acc,
        x: u64,
        n: u32,
        nl: Option<u64>,
        nlf: f64,
        lobe: u64,
        out: u64,
        cs: f64,
        cosn: f64,
    ) {
        let n16 = n as u16;
        let c = self.coef[(n - N_MIN) as usize] * nlf;
        let lf = lobe as f64;
        let of = out as f64;
        acc.lobe_cs16.add(lf - cs * self.lobe_scale, x, n16, nl);
        acc.lobe_cos_n.add(lf - cosn * self.lobe_scale, x, n16, nl);
        acc.out_cs16.add(of - c * cs * self.out_scale, x, n16, nl);
        acc.out_cos_n
            .add(of - c * cosn * self.out_scale, x, n16, nl);
    }

    fn run_chunk(&self, chunk: Chunk) -> (Acc, Skip) {
        let mut acc = Acc::default();
        let mut skip = Skip::default();
        let has_nl = self.nl_one.is_some();
        let inv = 1.0 / self.one as f64;
        match chunk {
            Chunk::Block { lo, hi, n_lo, n_hi } => {
                skip = if self.k.eval_fits_u32() {
                    self.block::<u32>(&mut acc, lo, hi, n_lo, n_hi)
                } else {
                    self.block::<u64>(&mut acc, lo, hi, n_lo, n_hi)
                }
            }
            Chunk::Energy { lo, hi } => {
                if self.k.eval_fits_u32() {
                    self.energy::<u32>(&mut acc, lo, hi)
                } else {
                    self.energy::<u64>(&mut acc, lo, hi)
                }
            }
            Chunk::Strata { n } => {
                let Mode::Sampled { samples, seed } = self.mode else {
                    unreachable!()
                };
                let n_count = (self.spec.n_hi - self.spec.n_lo + 1) as u64;
                let codes = self.one + 1;
                let k = samples.div_ceil(n_count).clamp(1, codes);
                let mut rng = seed ^ (n as u64).wrapping_mul(0xA076_1D64_78BD_642F);
                // pairs (x − 1, x): even index the neighbour, odd index the sample
                let mut b = Batch::new(2 * k as usize, self.nl_one);
                let mut weight = vec![0u128; k as usize];
                for j in 0..k {
                    let lo = j * codes / k;
                    let hi = (j + 1) * codes / k;
                    let x = lo + splitmix(&mut rng) % (hi - lo);
                    b.x[2 * j as usize] = x.saturating_sub(1);
                    b.x[2 * j as usize + 1] = x;
                    let half_cells = 2 * (hi - lo) - (lo == 0) as u64 - (hi == codes) as u64;
                    weight[j as usize] = half_cells as u128;
                }
                b.n.fill(n as u16);
                b.run(&self.k, has_nl);
                let a = n as f64 / 16.0;
                let mut asum = 0u128;
                for (j, &wj) in weight.iter().enumerate() {
                    let i = 2 * j + 1;
                    let x = b.x[i];
                    let xf = x as f64 * inv;
                    let cs = pow16(1.0 - a * (1.0 - xf));
                    let cosn = if x == 0 {
                        0.0
                    } else {
                        (n as f64 * xf.ln()).exp()
                    };
                    self.record(
                        &mut acc,
                        x,
                        n,
                        self.nl_one,
                        1.0,
                        b.lobe[i],
                        b.out[i],
                        cs,
                        cosn,
                    );
                    asum +=
                        b.out[i] as u128 * energy_weight(self.model, x, self.p.f_in) as u128 * wj;
                    if x > 0 {
                        acc.pairs += 1;
                        acc.lobe_decreases += (b.lobe[i] < b.lobe[i - 1]) as u64;
                        acc.out_decreases += (b.out[i] < b.out[i - 1]) as u64;
                    }
                }
                if !self.energy_exact {
                    acc.albedo_sum[(n - N_MIN) as usize] += asum;
                }
            }
            Chunk::Hard => {
                let cases: Vec<_> = self
                    .p
                    .hard_cases()
                    .into_iter()
                    .filter(|c| (self.spec.n_lo..=self.spec.n_hi).contains(&(c.n as u32)))
                    .collect();
                let mut b = Batch::new(cases.len(), self.nl_one);
                for (i, c) in cases.iter().enumerate() {
                    b.x[i] = c.x;
                    b.n[i] = c.n;
                    b.nl[i] = c.nl.unwrap_or(0);
                }
                b.run(&self.k, has_nl);
                let nl_scale = self
                    .p
                    .nl
                    .as_ref()
                    .map(|s| 1.0 / (s.input_frac as f64).exp2());
                for (i, c) in cases.iter().enumerate() {
                    let n = c.n as u32;
                    let xf = c.x as f64 * inv;
                    let cs = pow16(1.0 - n as f64 / 16.0 * (1.0 - xf));
                    let cosn = if c.x == 0 {
                        0.0
                    } else {
                        (n as f64 * xf.ln()).exp()
                    };
                    let nlf = match (c.nl, nl_scale) {
                        (Some(v), Some(s)) => v as f64 * s,
                        _ => 1.0,
                    };
                    self.record(&mut acc, c.x, n, c.nl, nlf, b.lobe[i], b.out[i], cs, cosn);
                }
            }
        }
        (acc, skip)
    }

    /// Run the chunks `range` and merge them.
    fn run_range(
        &self,
        chunks: &[Chunk],
        range: std::ops::Range<usize>,
        progress: Progress,
    ) -> (Acc, Skip) {
        range
            .into_par_iter()
            .map(|i| {
                let (mut a, s) = self.run_chunk(chunks[i]);
                a.chunks.push(i as u32);
                progress(1);
                (a, s)
            })
            .reduce(
                || (Acc::default(), Skip::default()),
                |(mut a, sa), (b, sb)| {
                    a.merge(&b);
                    (a, sa.or(sb))
                },
            )
    }
}

/// Whether a skipping run's result equals the unskipped one: no skipped region was lit, and
/// every maximum is reached above what a skipped sample can reach (exactly 0 vs cs_16, below
/// [`SKIP_TOL`] vs cos^n), so no skipped sample can be or tie the maximum. Counts and sums
/// are equal by construction ([`Ctx::with_skip_plan`]).
fn skip_is_exact(acc: &Acc, skip: Skip) -> bool {
    !skip.bad
        && (!skip.any
            || (acc.lobe_cs16.max_lsb > 0.0
                && acc.out_cs16.max_lsb > 0.0
                && acc.lobe_cos_n.max_lsb > SKIP_TOL
                && acc.out_cos_n.max_lsb > SKIP_TOL))
}

/// The result of sweeping one config (or one shard of it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfigRun {
    /// The normalized config.
    pub config: Config,
    /// The mode used.
    pub mode: Mode,
    /// Total chunks of the whole (unsharded) sweep of this config.
    pub total_chunks: u32,
    /// The accumulators.
    pub acc: Acc,
}

/// Progress callback: called with the number of chunks just finished.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// How many chunks the sweep of `cfgs` has in `shard` (for a progress bar).
pub fn chunk_count(cfgs: &[Config], spec: &Spec, shard: Shard) -> Result<u64> {
    let mut t = 0;
    for c in cfgs {
        let p = Pipeline::new(c)?;
        let ctx = Ctx::new(&p, spec);
        t += shard.range(ctx.chunks().len()).len() as u64;
    }
    Ok(t)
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
    let p = Pipeline::new(cfg)?;
    let mut ctx = Ctx::new(&p, spec);
    let chunks = ctx.chunks();
    let range = shard.range(chunks.len());
    let (mut acc, skip) = ctx.run_range(&chunks, range.clone(), progress);
    if !skip_is_exact(&acc, skip) {
        // a skipped sample might hold a maximum (or the plan was wrong): redo without skipping
        ctx.cut.clear();
        acc = ctx.run_range(&chunks, range, &|_| {}).0;
    }
    Ok(ConfigRun {
        config: p.config().clone(),
        mode: ctx.mode,
        total_chunks: chunks.len() as u32,
        acc,
    })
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
    out.shard = Shard::ALL;
    Ok(out)
}
