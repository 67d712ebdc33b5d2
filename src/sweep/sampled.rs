//! Sampled chunks: the stratified samples at one n (each with its left neighbour for the
//! monotonicity pair), the hard cases, and the exact energy sums over the lit grid.

use super::exact::Near;
use super::exhaustive::{hw_split, Buf};
use super::plan::{Ctx, Part};
use super::refs::cos_n_at;
use super::state::Acc;
use crate::datapath::{energy_weight, N_MIN};
use crate::kernel::stats::cs16_f64;
use crate::kernel::Kernel;
use crate::rng::SplitMix64;

/// Buffers of one evaluation batch.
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
    /// A strata chunk: `samples / n_count` codes at `n`, one per equal stratum of the code
    /// range (drawn from the SplitMix64 stream of `(seed, n)`), each with its left neighbour.
    pub(super) fn strata(&self, part: &mut Part, n: u16, samples: u64, seed: u64) {
        let (acc, near) = (&mut part.acc, &mut part.near);
        let inv = 1.0 / self.one as f64;
        let n_count = (self.spec.n_hi - self.spec.n_lo + 1) as u64;
        let codes = self.one + 1;
        let k = samples.div_ceil(n_count).clamp(1, codes);
        let mut rng = SplitMix64::new(seed ^ (n as u64).wrapping_mul(0xA076_1D64_78BD_642F));
        // pairs (x − 1, x): even index the neighbour, odd index the sample
        let mut b = Batch::new(2 * k as usize, self.nl_one);
        let mut weight = vec![0u128; k as usize];
        for j in 0..k {
            let lo = j * codes / k;
            let hi = (j + 1) * codes / k;
            let x = lo + rng.next_u64() % (hi - lo);
            b.x[2 * j as usize] = x.saturating_sub(1);
            b.x[2 * j as usize + 1] = x;
            let half_cells = 2 * (hi - lo) - (lo == 0) as u64 - (hi == codes) as u64;
            weight[j as usize] = half_cells as u128;
        }
        b.n.fill(n);
        b.run(&self.k, self.nl_one.is_some());
        let a = n as f64 / 16.0;
        let mut asum = 0u128;
        for (j, &wj) in weight.iter().enumerate() {
            let i = 2 * j + 1;
            let x = b.x[i];
            let xf = x as f64 * inv;
            let (cs, cosn) = (cs16_f64(a, 1.0 - xf), cos_n_at(xf, n));
            let (lobe, out) = (b.lobe[i], b.out[i]);
            self.record(acc, near, x, n, self.nl_one, 1.0, lobe, out, cs, cosn);
            asum += out as u128 * energy_weight(self.model, x, self.p.f_in) as u128 * wj;
            if x > 0 {
                acc.pairs += 1;
                acc.lobe_decreases += (lobe < b.lobe[i - 1]) as u64;
                acc.out_decreases += (out < b.out[i - 1]) as u64;
            }
        }
        if !self.energy_exact {
            acc.albedo_sum[(n - N_MIN) as usize] += asum;
        }
    }

    /// The hard-cases chunk: [`crate::datapath::Pipeline::hard_cases`] in the n range, at
    /// their own N·L.
    pub(super) fn hard(&self, part: &mut Part) {
        let (acc, near) = (&mut part.acc, &mut part.near);
        let inv = 1.0 / self.one as f64;
        let cases: Vec<_> = self
            .p
            .hard_cases()
            .into_iter()
            .filter(|c| self.spec.has_n(c.n))
            .collect();
        let mut b = Batch::new(cases.len(), self.nl_one);
        for (i, c) in cases.iter().enumerate() {
            b.x[i] = c.x;
            b.n[i] = c.n;
            b.nl[i] = c.nl.unwrap_or(0);
        }
        b.run(&self.k, self.nl_one.is_some());
        let nl_scale = self
            .p
            .nl
            .as_ref()
            .map(|s| 1.0 / (s.input_frac as f64).exp2());
        for (i, c) in cases.iter().enumerate() {
            let n = c.n;
            let xf = c.x as f64 * inv;
            let (cs, cosn) = (cs16_f64(n as f64 / 16.0, 1.0 - xf), cos_n_at(xf, n));
            let nlf = match (c.nl, nl_scale) {
                (Some(v), Some(s)) => v as f64 * s,
                _ => 1.0,
            };
            self.record(acc, near, c.x, n, c.nl, nlf, b.lobe[i], b.out[i], cs, cosn);
        }
    }

    /// An exact-energy chunk of a sampled sweep: Σ out · w · half-cells over the lit codes of
    /// `lo..hi`, for every n of the spec.
    pub(super) fn energy<O: Buf>(&self, acc: &mut Acc, lo: u64, hi: u64) {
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
            nb[s..].fill(n);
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

    /// Add one sample to `acc` given its evaluated lobe and output and its f64 references.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        acc: &mut Acc,
        near: &mut [Near; 4],
        x: u64,
        n: u16,
        nl: Option<u64>,
        nlf: f64,
        lobe: u64,
        out: u64,
        cs: f64,
        cosn: f64,
    ) {
        let c = self.coef[(n - N_MIN) as usize] * nlf;
        let lf = lobe as f64;
        let of = out as f64;
        let e = [
            lf - cs * self.lobe_scale,
            lf - cosn * self.lobe_scale,
            of - c * cs * self.out_scale,
            of - c * cosn * self.out_scale,
        ];
        let stats = [
            &mut acc.lobe_cs16,
            &mut acc.lobe_cos_n,
            &mut acc.out_cs16,
            &mut acc.out_cos_n,
        ];
        for ((st, nr), e) in stats.into_iter().zip(near.iter_mut()).zip(e) {
            st.add(e, x, n, nl);
            nr.offer(e, x, n, nl);
        }
    }
}
