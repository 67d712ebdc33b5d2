//! Planning one config's sweep: the resolved context ([`Ctx`]), its fixed list of chunks,
//! the exact-energy plan of a sampled sweep and the skip plan of an exhaustive one.

use super::spec::{Mode, Spec};
use super::state::{Acc, RowPaths};
use crate::bisect::first_true;
use crate::datapath::{coef_f64, Pipeline, N_MAX, N_MIN};
use crate::kernel::Kernel;
use rayon::prelude::*;

/// Codes per exhaustive chunk.
pub const BLOCK: u64 = 4096;
/// Exponents per exhaustive chunk.
pub const N_GROUP: u16 = 64;
/// A sampled sweep computes its energy sums exactly over the lit input grid (every code from
/// [`Pipeline::first_lit`] up, every n) when that grid has at most this many samples (q24
/// over all n: about 1.1·10⁹); otherwise they are estimated from the strata.
pub const EXACT_ENERGY_LIMIT: u64 = 1 << 31;

/// A chunk of work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Chunk {
    /// Codes `lo..hi` × n in `n_lo..=n_hi`.
    Block {
        lo: u64,
        hi: u64,
        n_lo: u16,
        n_hi: u16,
    },
    /// Stratified samples at one n.
    Strata { n: u16 },
    /// The hard cases.
    Hard,
    /// Sampled mode with exact energy: the output's energy sum over the lit codes of
    /// `lo..hi`, every n.
    Energy { lo: u64, hi: u64 },
}

/// Everything a chunk needs, resolved once per config.
pub(super) struct Ctx {
    pub(super) p: Pipeline,
    pub(super) k: Kernel,
    pub(super) spec: Spec,
    pub(super) mode: Mode,
    pub(super) one: u64,
    /// coef_f64(n), index n − 16 (1.0 when there is no coef stage).
    pub(super) coef: Vec<f64>,
    pub(super) lobe_scale: f64,
    pub(super) out_scale: f64,
    pub(super) nl_one: Option<u64>,
    pub(super) model: crate::reference::Model,
    /// First lit code per n (index n − 16; sampled mode with exact energy only).
    pub(super) lit: Vec<u64>,
    /// Whether the energy sums are exact (exhaustive, or sampled with the lit grid small
    /// enough: [`EXACT_ENERGY_LIMIT`]).
    pub(super) energy_exact: bool,
    /// Exhaustive mode: per n (index n − 16) the codes below which every sample is skipped
    /// and added in bulk (see [`Ctx::with_skip_plan`]); empty: nothing is skipped.
    pub(super) cut: Vec<u64>,
    /// Exhaustive mode, beside `cut`: per n the codes below which lobe = out = 0 and the
    /// f64 cs_16 is exactly 0 (`min(cs_16 end, first lit code)`, ≥ `cut`); used only while
    /// `cut` is not empty (see `exhaustive.rs`).
    pub(super) zero: Vec<u64>,
    /// 2W per statistic for the exact maxima (`exact.rs`; 0 until [`Ctx::windows`] is set).
    pub(super) window: [f64; 4],
    /// The largest |error| any chunk has seen so far per statistic (f64 bits; |e| ≥ 0, so
    /// the bits order like the values): lets every chunk skip rows that cannot hold a
    /// candidate for the exact maximum. Only a filter: the candidates kept do not depend on it.
    pub(super) seen: [std::sync::atomic::AtomicU64; 4],
}

/// What one chunk (or a merge of chunks) produced.
#[derive(Debug, Default)]
pub(super) struct Part {
    pub(super) acc: Acc,
    pub(super) skip: Skip,
    pub(super) paths: RowPaths,
    /// The candidates for the exact maxima, per statistic (`exact.rs`).
    pub(super) near: [super::exact::Near; 4],
}

impl Part {
    /// Merge two parts (exact and order-independent, like [`Acc::merge`]).
    pub(super) fn merge(mut self, o: Part) -> Part {
        self.acc.merge(&o.acc);
        self.skip = self.skip.or(o.skip);
        self.paths.merge(&o.paths);
        for (a, b) in self.near.iter_mut().zip(&o.near) {
            a.merge(b);
        }
        self
    }
}

/// What skipping did in a chunk (or a merge of chunks): whether any sample was skipped and
/// whether a skipped region's neighbour code turned out lit (then the skip is not valid).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Skip {
    pub(super) any: bool,
    pub(super) bad: bool,
}

impl Skip {
    pub(super) fn or(self, o: Skip) -> Skip {
        Skip {
            any: self.any || o.any,
            bad: self.bad || o.bad,
        }
    }
}

/// Whether a skipping run's result equals the unskipped one: no skipped region was lit, and
/// every maximum is reached above what a skipped sample can reach (exactly 0 vs cs_16, below
/// [`SKIP_TOL`] vs cos^n), so no skipped sample can be or tie the maximum. Counts and sums
/// are equal by construction ([`Ctx::with_skip_plan`]).
pub(super) fn skip_is_exact(acc: &Acc, skip: Skip) -> bool {
    !skip.bad
        && (!skip.any
            || (acc.lobe_cs16.max_lsb > 0.0
                && acc.out_cs16.max_lsb > 0.0
                && acc.lobe_cos_n.max_lsb > SKIP_TOL
                && acc.out_cos_n.max_lsb > SKIP_TOL))
}

impl Acc {
    /// Per statistic ([`crate::exact::Stat::ALL`]'s order), when its measured maximum does not
    /// exceed what a skipped sample can reach (see [`skip_is_exact`]): a bound of the skipped
    /// samples' exact |error| that is above every one of them (the least positive normal f64
    /// for cs_16, whose skipped errors are exactly 0, and [`SKIP_TOL`] for cos^n); else 0.
    pub(super) fn skipped_bounds(&self) -> [f64; 4] {
        let open = |m: f64, tol: f64| {
            if m > tol {
                0.0
            } else {
                tol.max(f64::MIN_POSITIVE)
            }
        };
        [
            open(self.lobe_cs16.max_lsb, 0.0),
            open(self.lobe_cos_n.max_lsb, SKIP_TOL),
            open(self.out_cs16.max_lsb, 0.0),
            open(self.out_cos_n.max_lsb, SKIP_TOL),
        ]
    }
}

/// Every skipped sample's |error| vs cos^n (lobe and output) is below this many LSBs, so it
/// adds exactly what an error of 0 adds to the counts and fixed-point sums
/// (`trunc(e·2^24) = 0` needs |e| < 2^−24, `trunc(e²·2^16) = 0` needs |e| < 2^−8).
pub(super) const SKIP_TOL: f64 = 1.0 / (1u64 << 24) as f64;

impl Ctx {
    pub(super) fn new(p: &Pipeline, spec: &Spec) -> Ctx {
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
            zero: vec![],
            window: [0.0; 4],
            seen: Default::default(),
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
    ///    cos^n (relative error below 2.5·10⁻¹³, see [`super::CosPow`]) times either scale is below
    ///    [`SKIP_TOL`], so both cos^n errors are in (−2^−24, 0] LSB: exact, faithful, and 0 in
    ///    both fixed-point sums.
    ///
    /// Such a sample adds to every statistic what an error of 0 adds, except possibly to the
    /// maximum; [`super::run_config`] checks that the measured maxima exceed what a skipped sample
    /// can reach (and otherwise reruns without skipping, or in a shard leaves the maximum open
    /// for the merge), so the result is bit-identical.
    fn with_skip_plan(mut self) -> Ctx {
        if self.mode != Mode::Exhaustive {
            return self;
        }
        let one = self.one;
        let inv = 1.0 / one as f64;
        (self.cut, self.zero) = (N_MIN..=N_MAX)
            .map(|n| {
                if !self.spec.has_n(n) {
                    return (0, 0);
                }
                let a = n as f64 / 16.0;
                // smallest code with 1 − a·d > 0 (cs_16 > 0 from there on)
                let cs_pos = |x: u64| 1.0 - a * (1.0 - x as f64 * inv) > 0.0;
                let cs_end = first_true(0, one, cs_pos);
                let c = self.coef[(n - N_MIN) as usize].abs();
                let k = self.lobe_scale.max(c * self.out_scale);
                if !k.is_finite() {
                    return (0, 0);
                }
                let lit = self.p.first_lit(n);
                // x/2^F < xl ⇒ (x/2^F)^n · K < SKIP_TOL / 2 (up to ~10⁻¹² relative)
                let xl = (((SKIP_TOL / 2.0).ln() - k.ln()) / n as f64).exp();
                let cos_end = if xl.is_finite() && xl > 0.0 {
                    ((xl * one as f64).floor() as u64).min(one)
                } else {
                    0
                };
                let hi = cs_end.min(cos_end);
                let cut = if hi == 0 { 0 } else { hi.min(lit) };
                // a NaN coefficient makes the output's cs_16 error NaN, not 0
                (cut, if c.is_finite() { cs_end.min(lit) } else { 0 })
            })
            .unzip();
        self
    }

    /// Decide whether a sampled sweep computes its energy exactly over the lit grid.
    fn with_energy_plan(mut self) -> Ctx {
        if let Mode::Sampled { .. } = self.mode {
            self.lit = (N_MIN..=N_MAX)
                .map(|n| {
                    if self.spec.has_n(n) {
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

    /// `chunks().len()`, computed without listing them (to check a count read from a file
    /// before anything is allocated for it).
    pub(super) fn chunk_count(&self) -> u64 {
        let codes = self.one + 1;
        match self.mode {
            Mode::Exhaustive => {
                codes.div_ceil(BLOCK) * ((self.spec.n_hi - self.spec.n_lo) / N_GROUP + 1) as u64
            }
            Mode::Sampled { .. } => {
                let strata = (self.spec.n_hi - self.spec.n_lo + 1) as u64 + 1;
                if self.energy_exact {
                    let lo = *self.lit.iter().min().unwrap_or(&codes);
                    strata + codes.div_ceil(BLOCK) - lo / BLOCK
                } else {
                    strata
                }
            }
        }
    }

    /// Chunk `i` of [`Ctx::chunk_count`] (computed from the index: nothing is listed, so a
    /// 32-bit sweep's 16.8 M chunks per config take no memory).
    pub(super) fn chunk(&self, i: u64) -> Chunk {
        let codes = self.one + 1;
        let block = |b: u64| (b * BLOCK, ((b + 1) * BLOCK).min(codes));
        match self.mode {
            Mode::Exhaustive => {
                let groups = ((self.spec.n_hi - self.spec.n_lo) / N_GROUP + 1) as u64;
                let (lo, hi) = block(i / groups);
                let n_lo = self.spec.n_lo + (i % groups) as u16 * N_GROUP;
                Chunk::Block {
                    lo,
                    hi,
                    n_lo,
                    n_hi: (n_lo + N_GROUP - 1).min(self.spec.n_hi),
                }
            }
            Mode::Sampled { .. } => {
                let n_count = (self.spec.n_hi - self.spec.n_lo + 1) as u64;
                if i < n_count {
                    Chunk::Strata {
                        n: self.spec.n_lo + i as u16,
                    }
                } else if i == n_count {
                    Chunk::Hard
                } else {
                    let first = *self.lit.iter().min().unwrap_or(&codes) / BLOCK;
                    let (lo, hi) = block(first + i - n_count - 1);
                    Chunk::Energy { lo, hi }
                }
            }
        }
    }

    /// Every chunk, in order, as a parallel iterator.
    pub(super) fn chunks(&self) -> impl IndexedParallelIterator<Item = Chunk> + '_ {
        (0..self.chunk_count() as usize)
            .into_par_iter()
            .map(|i| self.chunk(i as u64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;

    /// The chunk list as it was built before chunks were computed from their index: every
    /// block × n group, block-major; the strata, the hard cases, then the energy blocks.
    fn listed(ctx: &Ctx) -> Vec<Chunk> {
        let codes = ctx.one + 1;
        let mut v = vec![];
        match ctx.mode {
            Mode::Exhaustive => {
                for b in 0..codes.div_ceil(BLOCK) {
                    let mut n = ctx.spec.n_lo;
                    while n <= ctx.spec.n_hi {
                        let hi = (n + N_GROUP - 1).min(ctx.spec.n_hi);
                        v.push(Chunk::Block {
                            lo: b * BLOCK,
                            hi: ((b + 1) * BLOCK).min(codes),
                            n_lo: n,
                            n_hi: hi,
                        });
                        n = hi + 1;
                    }
                }
            }
            Mode::Sampled { .. } => {
                v.extend((ctx.spec.n_lo..=ctx.spec.n_hi).map(|n| Chunk::Strata { n }));
                v.push(Chunk::Hard);
                if ctx.energy_exact {
                    let lo = *ctx.lit.iter().min().unwrap_or(&codes);
                    let mut b = lo / BLOCK;
                    while b * BLOCK < codes {
                        v.push(Chunk::Energy {
                            lo: b * BLOCK,
                            hi: ((b + 1) * BLOCK).min(codes),
                        });
                        b += 1;
                    }
                }
            }
        }
        v
    }

    #[test]
    fn the_chunks_computed_from_their_index_are_the_listed_ones() {
        for (cfg, mode, n_lo, n_hi) in [
            ("q8", None, 16, 1024),
            ("q8", None, 16, 79),
            ("q8", None, 300, 300),
            ("q12", Some(Mode::Exhaustive), 17, 1000),
            (
                "q16",
                Some(Mode::Sampled {
                    samples: 1000,
                    seed: 1,
                }),
                16,
                1024,
            ),
            ("q24", None, 16, 1024),
            ("q24", None, 900, 1024),
        ] {
            let p = Pipeline::new(&Config::preset(cfg).unwrap()).unwrap();
            let spec = Spec {
                n_lo,
                n_hi,
                mode,
                ..Spec::default()
            };
            let ctx = Ctx::new(&p, &spec);
            let computed: Vec<Chunk> = ctx.chunks().collect();
            assert_eq!(computed, listed(&ctx), "{cfg} {mode:?} {n_lo}..={n_hi}");
        }
    }
}
