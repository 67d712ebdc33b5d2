//! Exhaustive chunks: every code of a block × a group of consecutive n, one kernel call and
//! one vectorized row reduction ([`Kernel::row_sums`]) per n; the codes below the skip
//! cutoff ([`Ctx::with_skip_plan`]) are added in bulk.

use super::plan::{Ctx, Part};
use super::refs::CosPow;
use super::stats::{ArgMax, Stats};
use crate::datapath::{energy_weight, N_MAX, N_MIN};
use crate::kernel::stats::{
    errors, row_sums_hot, sums_exact_below, ErrRow, Row, RowSums, Sample, HOT,
};
use crate::kernel::Kernel;
use crate::reference::Model;
use std::sync::atomic::Ordering::Relaxed;

/// Kernel storage for exhaustive blocks: u32 when every value fits, else u64.
pub(super) trait Buf: Sample + Default {
    fn from_u64(v: u64) -> Self;
    fn eval(k: &Kernel, x: &[Self], n: &[u16], nl: Option<&[Self]>, l: &mut [Self], o: &mut [Self]);
    fn lobe(k: &Kernel, x: &[Self], n: &[u16], l: &mut [Self]);
    /// This type's block buffers in `s`.
    fn block(s: &mut Scratch) -> &mut Block<Self>;
}

impl Buf for u32 {
    fn from_u64(v: u64) -> u32 {
        v as u32
    }
    fn eval(k: &Kernel, x: &[u32], n: &[u16], nl: Option<&[u32]>, l: &mut [u32], o: &mut [u32]) {
        k.eval_u32(x, n, nl, l, o)
    }
    fn lobe(k: &Kernel, x: &[u32], n: &[u16], l: &mut [u32]) {
        k.lobe_u32(x, n, l)
    }
    fn block(s: &mut Scratch) -> &mut Block<u32> {
        &mut s.b32
    }
}

impl Buf for u64 {
    fn from_u64(v: u64) -> u64 {
        v
    }
    fn eval(k: &Kernel, x: &[u64], n: &[u16], nl: Option<&[u64]>, l: &mut [u64], o: &mut [u64]) {
        k.eval(x, n, nl, l, o)
    }
    fn lobe(k: &Kernel, x: &[u64], n: &[u16], l: &mut [u64]) {
        k.lobe(x, n, l)
    }
    fn block(s: &mut Scratch) -> &mut Block<u64> {
        &mut s.b64
    }
}

/// Energy weight × half-cells of code `x`, split at 32 bits.
pub(super) fn hw_split(model: Model, x: u64, one: u64, f_in: u32) -> (u32, u32) {
    let h = if x == 0 || x == one { 1 } else { 2 };
    let hw = energy_weight(model, x, f_in) * h;
    (hw as u32, (hw >> 32) as u32)
}

/// One exhaustive block's per-code inputs and kernel outputs, over the codes `base..hi`
/// (refilled for every chunk: the buffers are reused, see [`Scratch`]).
pub(super) struct Block<O> {
    x: Vec<O>,
    /// `1 − x` in f64.
    d: Vec<f64>,
    hw_lo: Vec<u32>,
    hw_hi: Vec<u32>,
    /// f64 cos^n at the current n.
    cos: CosPow,
    /// N·L = 1.0 (modified models only).
    nl: Option<Vec<O>>,
    n: Vec<u16>,
    lobe: Vec<O>,
    out: Vec<O>,
    /// Every `lobe` and `out` value below this index is 0 (the lowest index [`Block::eval`]
    /// has written since [`Block::fill`]).
    dirty: usize,
}

impl<O: Buf> Default for Block<O> {
    fn default() -> Block<O> {
        Block {
            x: vec![],
            d: vec![],
            hw_lo: vec![],
            hw_hi: vec![],
            cos: CosPow::new(vec![], N_MIN),
            nl: None,
            n: vec![],
            lobe: vec![],
            out: vec![],
            dirty: 0,
        }
    }
}

/// A thread's exhaustive block buffers, kept from chunk to chunk so that a chunk allocates
/// nothing.
#[derive(Default)]
pub(super) struct Scratch {
    b32: Block<u32>,
    b64: Block<u64>,
}

impl<O: Buf> Block<O> {
    /// Refill for the codes `base..hi`, cos^n at `n0`; the energy weights only from code
    /// `hw_from` on (0 below it: no row reads them, see [`Ctx::block`]).
    fn fill(&mut self, ctx: &Ctx, base: u64, hi: u64, n0: u16, hw_from: u64) {
        let inv = 1.0 / ctx.one as f64;
        let len = (hi - base) as usize;
        let codes = base..hi;
        self.x.clear();
        self.x.extend(codes.clone().map(O::from_u64));
        self.d.clear();
        self.d.extend(codes.clone().map(|x| 1.0 - x as f64 * inv));
        self.hw_lo.clear();
        self.hw_hi.clear();
        let hw_from = hw_from.clamp(base, hi);
        self.hw_lo.resize((hw_from - base) as usize, 0);
        self.hw_hi.resize((hw_from - base) as usize, 0);
        for x in hw_from..hi {
            let (l, h) = hw_split(ctx.model, x, ctx.one, ctx.p.f_in);
            self.hw_lo.push(l);
            self.hw_hi.push(h);
        }
        self.cos.restart(codes.map(|x| x as f64 * inv), n0);
        match ctx.nl_one {
            Some(v) => {
                let nl = self.nl.get_or_insert_with(Vec::new);
                nl.clear();
                nl.resize(len, O::from_u64(v));
            }
            None => self.nl = None,
        }
        for v in [&mut self.lobe, &mut self.out] {
            v.clear();
            v.resize(len, O::default());
        }
        self.dirty = len;
        self.n.clear();
        self.n.resize(len, 0);
    }

    /// Evaluate the codes from buffer index `r0 + q` on at `n`; the `q` before it are known
    /// to be 0 (lobe and output).
    fn eval(&mut self, k: &Kernel, n: u16, r0: usize, q: usize) {
        // only what an earlier row wrote needs clearing
        let clear = r0.max(self.dirty)..r0 + q;
        if !clear.is_empty() {
            self.lobe[clear.clone()].fill(O::default());
            self.out[clear].fill(O::default());
        }
        let r0 = r0 + q;
        self.dirty = self.dirty.min(r0);
        self.n[r0..].fill(n);
        O::eval(
            k,
            &self.x[r0..],
            &self.n[r0..],
            self.nl.as_ref().map(|v| &v[r0..]),
            &mut self.lobe[r0..],
            &mut self.out[r0..],
        );
    }

    /// The row of the codes from buffer index `r0` on at `n`, measured from its index `first`.
    fn row<'a>(&'a self, ctx: &Ctx, n: u16, r0: usize, first: usize) -> Row<'a, O> {
        Row {
            lobe: &self.lobe[r0..],
            out: &self.out[r0..],
            first,
            d: &self.d[r0..],
            cpow: &self.cos.values()[r0..],
            hw_lo: &self.hw_lo[r0..],
            hw_hi: &self.hw_hi[r0..],
            a: n as f64 / 16.0,
            c: ctx.coef[(n - N_MIN) as usize],
            lobe_scale: ctx.lobe_scale,
            out_scale: ctx.out_scale,
        }
    }
}

/// Where the rows of an exhaustive chunk (codes `lo..hi`) sit in its buffers, which cover
/// the codes `base..hi`.
pub(super) struct Layout {
    lo: u64,
    hi: u64,
    /// `lo − 1` when lo > 0 (the left neighbour of the first code), else 0.
    pub(super) start: u64,
    /// The first buffered code.
    pub(super) base: u64,
    /// Every code of the chunk is skipped at every n of its group.
    pub(super) all_skipped: bool,
}

impl Layout {
    /// The row at `n`: its skip cutoff `s` (codes `lo..s` skipped), the buffer index `r0` it
    /// starts at and the index `first` (relative to `r0`) its measured codes start at. A
    /// skipping row starts one code before the cutoff, for the monotonicity pair (that code
    /// is checked to be unlit).
    pub(super) fn row(&self, ctx: &Ctx, n: u16) -> (u64, usize, usize) {
        let s = ctx.cut_at(n, self.lo, self.hi);
        if s > self.lo {
            (s, (s - 1 - self.base) as usize, 1)
        } else {
            (s, 0, (self.lo - self.base) as usize)
        }
    }

    /// How many codes of the row at `n` that starts at buffer index `r0` are known to be 0
    /// without evaluating them: those below `z − 1` with `z` the row's [`Ctx::zero`] cutoff.
    /// The code `z − 1` itself is evaluated and checked to be unlit (lobe and output are
    /// monotone in x, so the check covers every code below it). At least the row's last code
    /// is evaluated.
    pub(super) fn known_zero(&self, ctx: &Ctx, n: u16, r0: usize) -> usize {
        if ctx.cut.is_empty() {
            return 0;
        }
        let rs = self.base + r0 as u64;
        (self.checked_from(ctx, n).min(self.hi - 1).max(rs) - rs) as usize
    }

    /// The first code of `lo..hi` at `n` not assumed zero: `zero(n) − 1`, the highest code
    /// below the [`Ctx::zero`] cutoff, is evaluated and checked (`cut` must not be empty).
    fn checked_from(&self, ctx: &Ctx, n: u16) -> u64 {
        ctx.zero[(n - N_MIN) as usize]
            .clamp(self.lo, self.hi)
            .saturating_sub(1)
    }
}

impl Ctx {
    /// The skip cutoff at `n` clamped to `lo..=hi`.
    fn cut_at(&self, n: u16, lo: u64, hi: u64) -> u64 {
        self.cut
            .get((n - N_MIN) as usize)
            .map_or(lo, |&c| c.clamp(lo, hi))
    }

    /// The buffer layout of the chunk `lo..hi` × `n_lo..=n_hi`.
    pub(super) fn layout(&self, lo: u64, hi: u64, n_lo: u16, n_hi: u16) -> Layout {
        let g = (n_lo..=n_hi)
            .map(|n| self.cut_at(n, lo, hi))
            .min()
            .unwrap_or(lo);
        // the previous code (lo − 1) when lo > 0: the first code of the unskipped row
        let start = lo.saturating_sub(1);
        let base = if g > lo { g - 1 } else { start };
        Layout {
            lo,
            hi,
            start,
            base,
            all_skipped: g >= hi,
        }
    }

    /// An exhaustive chunk: codes `lo..hi` (plus `lo − 1` for the monotonicity pair) × n in
    /// `n_lo..=n_hi`, one kernel call and one vectorized row reduction per n.
    ///
    /// The codes below the skip cutoff ([`Ctx::with_skip_plan`]) of each n are not evaluated:
    /// they are added in bulk as samples with error 0 (count, exact, faithful; lobe and output
    /// 0, so no decrease and no energy). Each evaluated row starts one code before its first
    /// evaluated code, for the monotonicity pair (and that code is checked to be unlit).
    ///
    /// A chunk whose codes are all skipped at every n of its group evaluates nothing: that
    /// every skipped code is unlit is checked once per n by [`Ctx::cut_is_unlit`], which a
    /// caller of `block` must run (`run_range` does).
    pub(super) fn block<O: Buf>(
        &self,
        part: &mut Part,
        scratch: &mut Scratch,
        lo: u64,
        hi: u64,
        n_lo: u16,
        n_hi: u16,
    ) {
        let lay = self.layout(lo, hi, n_lo, n_hi);
        let (start, base) = (lay.start, lay.base);
        if lay.all_skipped {
            self.add_skipped(part, hi - lo, hi - start - 1, n_lo, n_hi);
            return;
        }
        // the energy sums read the weights from each row's first code not known to be zero
        // on (`Layout::known_zero`: at least `zero(n) − 1`), so the codes below the smallest
        // of those need none (and computing them is most of a known-zero chunk's set-up)
        let hw_from = if self.cut.is_empty() {
            base
        } else {
            (n_lo..=n_hi)
                .map(|n| lay.checked_from(self, n))
                .min()
                .unwrap_or(base)
        };
        let b = O::block(scratch);
        b.fill(self, base, hi, n_lo, hw_from);
        let rows: Vec<_> = (n_lo..=n_hi).map(|n| lay.row(self, n)).collect();
        // cos^n is needed from the smallest start of the rows still to come
        let mut from: Vec<usize> = rows.iter().map(|r| r.1).collect();
        for i in (0..from.len().saturating_sub(1)).rev() {
            from[i] = from[i].min(from[i + 1]);
        }
        for (i, (n, &(s, r0, first))) in (n_lo..=n_hi).zip(&rows).enumerate() {
            let q = lay.known_zero(self, n, r0);
            b.eval(&self.k, n, r0, q);
            if s > lo {
                part.skip.any = true;
            }
            if s > lo || q > 0 {
                // the highest code assumed unlit
                part.skip.bad |= b.lobe[r0 + q].to_u64() != 0 || b.out[r0 + q].to_u64() != 0;
            }
            let row = b.row(self, n, r0, first);
            let mut rs = RowSums::default();
            let seen = |k: usize| f64::from_bits(self.seen[k].load(Relaxed));
            let above = std::array::from_fn(|k| part.near[k].threshold_at(seen(k)));
            row_sums_hot(&self.k, &row, q, above, &mut rs);
            self.add_row(part, &row, &rs, base + r0 as u64, n, s - lo);
            // every pair (x − 1, x) of start..hi; the skipped ones are (0, 0)
            part.acc.pairs += hi - start - 1;
            if let Some(&f) = from.get(i + 1) {
                b.cos.step_from(f);
            }
        }
    }

    /// Add a chunk whose `codes` are all skipped at every n in `n_lo..=n_hi` (with `pairs`
    /// monotonicity pairs per n, all (0, 0)): what [`Ctx::add_row`] adds for them.
    fn add_skipped(&self, part: &mut Part, codes: u64, pairs: u64, n_lo: u16, n_hi: u16) {
        let rows = (n_hi - n_lo + 1) as u64;
        let acc = &mut part.acc;
        for st in [
            &mut acc.lobe_cs16,
            &mut acc.lobe_cos_n,
            &mut acc.out_cs16,
            &mut acc.out_cos_n,
        ] {
            st.count += codes * rows;
            st.exact += codes * rows;
            st.faithful += codes * rows;
        }
        acc.pairs += pairs * rows;
        part.skip.any = true;
    }

    /// Whether every skipped code is unlit (lobe and output 0): the code below each n's skip
    /// cutoff is evaluated with the scalar model (every stage is monotone in x, so the codes
    /// below it are unlit too). A run whose cutoff fails this is redone without skipping.
    pub(super) fn cut_is_unlit(&self) -> bool {
        (N_MIN..=N_MAX).all(|n| match self.cut.get((n - N_MIN) as usize) {
            Some(&c) if c > 0 => self.p.eval_raw(c - 1, n, self.nl_one.unwrap_or(0)) == (0, 0),
            _ => true,
        })
    }

    /// Add one row's sums `rs` (its codes from `x0` on, at `n`) and the `skipped` codes below
    /// it to `part`. A statistic whose row maximum reaches [`sums_exact_below`] (or is NaN) is redone
    /// with the scalar [`Stats::add`].
    fn add_row<O: Sample>(
        &self,
        part: &mut Part,
        row: &Row<O>,
        rs: &RowSums,
        x0: u64,
        n: u16,
        skipped: u64,
    ) {
        let (acc, paths, near) = (&mut part.acc, &mut part.paths, &mut part.near);
        let stats = [
            &mut acc.lobe_cs16,
            &mut acc.lobe_cos_n,
            &mut acc.out_cs16,
            &mut acc.out_cos_n,
        ];
        // the candidates for the exact maxima (`exact.rs`): the groups of samples the row
        // reduction marked as reaching the threshold ([`Near::threshold_at`])
        let any = rs.hot.iter().fold(0, |a, &h| a | h);
        if any != 0 {
            let len = row.lobe.len();
            for b in (0..128).filter(|&b| any >> b & 1 == 1) {
                let end = if b == 127 {
                    len
                } else {
                    ((b + 1) * HOT).min(len)
                };
                for i in (b * HOT).max(row.first)..end {
                    let e = errors(row, i);
                    for k in (0..4).filter(|&k| rs.hot[k] >> b & 1 == 1) {
                        near[k].offer(e[k], x0 + i as u64, n, self.nl_one);
                    }
                }
            }
            for (k, nr) in near.iter().enumerate() {
                self.seen[k].fetch_max(nr.max().to_bits(), Relaxed);
            }
        }
        for (k, st) in stats.into_iter().enumerate() {
            if rs.err[k].max_abs() < sums_exact_below(self.k.isa()) {
                paths.wide_rows += (rs.err[k].wide_blocks > 0) as u64;
                merge_row(st, &rs.err[k], k, row, x0, n, self.nl_one);
            } else {
                paths.scalar_rows += 1;
                // errors too large for the fast sums: the exact scalar definition
                for i in row.first..row.lobe.len() {
                    st.add(errors(row, i)[k], x0 + i as u64, n, self.nl_one);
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
    }
}

/// Merge one row's fast accumulators `er` of statistic `k` into `st`; the argmax is searched
/// in the row only when the row's maximum can replace the running one.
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
        // every candidate of the row has a key ≥ (n, its first measured code)
        Some(am) => {
            m > st.max_lsb || (m == st.max_lsb && (n, x0 + row.first as u64) < (am.n, am.x))
        }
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

#[cfg(test)]
mod tests {
    use super::super::exact::Near;
    use super::super::plan::{Chunk, Ctx, Part};
    use super::super::spec::{Mode, Spec};
    use super::Scratch;
    use crate::datapath::{Config, Pipeline, N_MIN};

    fn run(ctx: &Ctx) -> Part {
        (0..ctx.chunk_count())
            .map(|i| ctx.chunk(i))
            .map(|c| {
                let Chunk::Block { lo, hi, n_lo, n_hi } = c else {
                    unreachable!("an exhaustive sweep has only blocks")
                };
                let mut part = Part {
                    near: ctx.window.map(Near::new),
                    ..Part::default()
                };
                ctx.block::<u32>(&mut part, &mut Scratch::default(), lo, hi, n_lo, n_hi);
                part
            })
            .fold(Part::default(), |a, b| {
                let mut m = a.merge(b);
                m.skip.bad |= !ctx.cut_is_unlit();
                m
            })
    }

    /// The known-zero codes (not evaluated) give the statistics of evaluating them, bit for
    /// bit; a zero cutoff planted into the lit codes is caught by the check of the highest
    /// code assumed unlit.
    #[test]
    fn known_zero_codes_are_exact_and_a_wrong_cutoff_is_caught() {
        for name in ["q10", "q9-half-even"] {
            let p = Pipeline::new(&Config::preset(name).unwrap()).unwrap();
            let spec = Spec {
                n_lo: 16,
                n_hi: 150,
                mode: Some(Mode::Exhaustive),
                ..Spec::default()
            };
            let mut ctx = Ctx::new(&p, &spec);
            ctx.window = ctx.windows();
            let zero = ctx.zero.clone();
            let known: u64 = (16..=150)
                .map(|n| (n - N_MIN) as usize)
                .map(|i| zero[i].saturating_sub(ctx.cut[i] + 1))
                .sum();
            assert!(known > 1000, "{name}: {known} known-zero samples");
            let with = run(&ctx);
            assert!(!with.skip.bad, "{name}");
            // no known-zero codes beyond the skipped ones: every other code evaluated
            ctx.zero = ctx.cut.clone();
            let without = run(&ctx);
            assert_eq!(with.acc, without.acc, "{name}");
            for (n, past) in [(16u16, 1u64), (100, 1), (150, 7)] {
                ctx.zero = zero.clone();
                ctx.zero[(n - N_MIN) as usize] = p.first_lit(n) + past;
                assert!(
                    run(&ctx).skip.bad,
                    "{name}: n {n}, {past} past the first lit"
                );
            }
            // a skip cutoff planted into the lit codes: caught by `cut_is_unlit` (the chunks
            // skipped at every n of their group check nothing themselves)
            let cut = ctx.cut.clone();
            for (n, past) in [(16u16, 1u64), (100, 1), (150, 7)] {
                let i = (n - N_MIN) as usize;
                (ctx.cut, ctx.zero) = (cut.clone(), zero.clone());
                ctx.cut[i] = p.first_lit(n) + past;
                ctx.zero[i] = ctx.zero[i].max(ctx.cut[i]);
                assert!(
                    !ctx.cut_is_unlit(),
                    "{name}: n {n}, cut {past} past the first lit"
                );
                assert!(run(&ctx).skip.bad, "{name}: n {n}");
            }
        }
    }
}
