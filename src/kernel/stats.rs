//! Vectorized per-row sweep statistics: one exponent n × a contiguous block of samples whose
//! lobe and output the kernel has just computed, reduced into narrow integer accumulators
//! that the sweep turns into its exact, mergeable `Stats`.
//!
//! Everything here is branch-free and compiled per ISA like the kernel loops (see
//! [`super::Kernel::row_sums`]). The floating-point expressions are exactly the sweep's
//! definitions (same operations in the same order, no FMA contraction), so the results are
//! bit-identical to a scalar loop over the same formulas.

use super::{dispatch, Isa, Job};
use crate::reference::pow16;

#[cfg(target_arch = "x86_64")]
mod avx512;

/// Scale of the error sums: errors in LSBs × 2^24, truncated toward 0 per sample (here and
/// in `sweep::Stats::sum`, which re-exports it as `sweep::SUM_SCALE`).
pub const SUM_SCALE: f64 = (1u64 << 24) as f64;
/// Scale of the squared-error sums: LSB² × 2^16, truncated per sample (here and in
/// `sweep::Stats::sumsq`, re-exported as `sweep::SQ_SCALE`).
pub const SQ_SCALE: f64 = (1u64 << 16) as f64;
/// Below this many LSBs a block's sums take the narrow path: `|trunc(e·2^24)| < 2^41` and
/// `trunc(e²·2^16) < 2^50`, so one f64 → integer conversion per value (direct on AVX-512, by
/// the 2^52 offset elsewhere) is exact and a block's u64 sums cannot overflow. A block whose
/// max |e| reaches it takes the wide path (see [`WIDE_BELOW`], [`WIDE_CVT_BELOW`]).
pub const EXACT_BELOW: f64 = (1u64 << 17) as f64;
/// The row's sums are exact only while every |error| is below this many LSBs: the wide path
/// splits each per-sample integer `t = trunc(e·2^24)` (|t| < 2^57) and `q = trunc(e²·2^16)`
/// (q < 2^82) into `hi·2^32 + lo` with `hi = trunc(t·2^−32)` (|hi| < 2^50) and
/// `lo = t − hi·2^32` (|lo| < 2^32, same sign as t), both exact in f64 (power-of-two scaling
/// of an integer ≥ 1 or 0; a correctly rounded difference whose exact value, an integer below
/// 2^32, is representable), then converts each part by the 2^52 offset. The scalar
/// definition's `as i64` does not saturate there (|t| < 2^63). The limit of the ISAs without
/// packed f64 → i64 conversions (see [`sums_exact_below`]).
pub const WIDE_BELOW: f64 = (1u64 << 33) as f64;
/// With the packed f64 → i64 conversions of AVX-512 DQ the sums stay exact up to this many
/// LSBs (2^39, see [`wider_sums`]); [`sums_exact_below`] gives the limit of an ISA.
pub const WIDE_CVT_BELOW: f64 = (1u64 << 39) as f64;

/// The row's sums are exact on `isa` while every |error| is below this: [`WIDE_CVT_BELOW`]
/// on AVX-512, else [`WIDE_BELOW`]. Callers redo a statistic of a row whose
/// [`ErrRow::max_abs`] reaches it (or is NaN) with the exact scalar definition.
///
/// ```
/// use glint::kernel::{stats::{sums_exact_below, WIDE_BELOW}, Isa};
/// assert_eq!(sums_exact_below(Isa::Scalar), WIDE_BELOW);
/// ```
pub fn sums_exact_below(isa: Isa) -> f64 {
    if has_cvt(isa) {
        WIDE_CVT_BELOW
    } else {
        WIDE_BELOW
    }
}

/// Whether `isa` runs the row reductions with direct f64 → i64 conversions (AVX-512 DQ).
fn has_cvt(isa: Isa) -> bool {
    matches!(isa, Isa::Avx512 | Isa::Avx512Ifma)
}

/// 2^32 and 2^−32 (exact power-of-two scalings).
const P32: f64 = (1u64 << 32) as f64;
const M32: f64 = 1.0 / P32;

/// 1.5·2^52: `(v + M51).to_bits() − M51.to_bits() = v` for every integer |v| < 2^51.
const M51: f64 = 6_755_399_441_055_744.0;
/// 2^52: `(q + M52).to_bits() − M52.to_bits() = q` for every integer 0 ≤ q < 2^52.
const M52: f64 = 4_503_599_627_370_496.0;

/// Samples per inner block (the error buffers stay in L1).
const SUB: usize = 256;

mod sealed {
    pub trait Sealed {}
    impl Sealed for u32 {}
    impl Sealed for u64 {}
}

/// A stored kernel output that converts to f64: `u32` or `u64` (sealed: the vector row
/// reductions load slices of these two types directly).
///
/// ```
/// use glint::kernel::stats::Sample;
/// assert_eq!(7u32.to_f64(), 7.0);
/// assert_eq!(u32::WIDE, false);
/// ```
pub trait Sample: Copy + Send + Sync + sealed::Sealed {
    /// Whether the type is `u64` (else `u32`).
    const WIDE: bool;
    /// The value as f64 (exact: every value is below 2^53).
    fn to_f64(self) -> f64;
    /// The value as u64.
    fn to_u64(self) -> u64;
}

impl Sample for u32 {
    const WIDE: bool = false;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn to_u64(self) -> u64 {
        self as u64
    }
}

impl Sample for u64 {
    const WIDE: bool = true;
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn to_u64(self) -> u64 {
        self
    }
}

/// One row's accumulators for one error (datapath − reference, in LSBs): exact while
/// [`ErrRow::max_abs`] < [`sums_exact_below`] of the ISA.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ErrRow {
    /// Samples with |e| ≤ ½.
    pub exact: u64,
    /// Samples with |e| < 1.
    pub faithful: u64,
    /// Σ `trunc(e·2^24)`.
    pub sum: i128,
    /// Σ `trunc(e²·2^16)`.
    pub sumsq: u128,
    /// max |e| as its (monotone, since |e| ≥ 0) f64 bit pattern.
    pub max_bits: u64,
    /// Every sample of the row before this index has |e| below `max_bits` (the start of the
    /// first block that raised the maximum; 0 if none did): where an argmax search can start.
    pub max_from: usize,
    /// Blocks (of up to 256 samples) whose sums took the wide path (max |e| ≥ [`EXACT_BELOW`]).
    pub wide_blocks: u64,
}

impl ErrRow {
    /// max |e|.
    pub fn max_abs(&self) -> f64 {
        f64::from_bits(self.max_bits)
    }
}

/// One row of a sweep: a fixed n over a contiguous block of samples. Slices `lobe`, `out`,
/// `d`, `cpow`, `hw_lo`, `hw_hi` have the same length; index `first` and later are
/// measured, the samples before only take part in the monotonicity pairs (`i − 1`, `i`).
#[derive(Debug, Clone, Copy)]
pub struct Row<'a, O> {
    /// The lobe (sq4) raw values.
    pub lobe: &'a [O],
    /// The output raw values.
    pub out: &'a [O],
    /// The first measured index.
    pub first: usize,
    /// `1 − x` in f64 per sample.
    pub d: &'a [f64],
    /// f64 cos^n(x) per sample.
    pub cpow: &'a [f64],
    /// Low 32 bits of the energy weight × half-cells per sample.
    pub hw_lo: &'a [u32],
    /// High bits of the energy weight × half-cells per sample.
    pub hw_hi: &'a [u32],
    /// `n / 16`.
    pub a: f64,
    /// The f64 coefficient c(n) (1.0 without a coefficient stage).
    pub c: f64,
    /// 2^(lobe fraction bits).
    pub lobe_scale: f64,
    /// 2^(output fraction bits).
    pub out_scale: f64,
}

/// What [`super::Kernel::row_sums`] returns for one [`Row`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RowSums {
    /// Lobe vs cs_16, lobe vs cos^n, output vs c·cs_16, output vs c·cos^n.
    pub err: [ErrRow; 4],
    /// Pairs over the whole row where the lobe decreases.
    pub lobe_dec: u64,
    /// Pairs over the whole row where the output decreases.
    pub out_dec: u64,
    /// Σ out · hw over the measured samples.
    pub albedo: u128,
    /// Per error: the groups of [`HOT`] samples (bit `i / HOT` for sample `i`; the last bit
    /// stands for every group from it on) marked by [`row_sums_hot`]: every group holding an
    /// |error| not below its threshold (NaN counts as not below) and the other groups of that
    /// group's 256-sample reduction block; without a threshold (+∞) only those of NaN errors.
    pub hot: [u128; 4],
}

/// Samples per bit of [`RowSums::hot`].
pub const HOT: usize = 64;

/// The sweep's f64 cs_16 from `a = n/16` and `d = 1 − x`: `max(1 − a·d, 0)^16` by four
/// squarings ([`pow16`]). Equal to [`crate::reference::cs16`]`(x, n)` for every x in [0, 1]
/// (the same operations; `max` instead of a branch so that the row loop vectorizes).
#[inline(always)]
pub(crate) fn cs16_f64(a: f64, d: f64) -> f64 {
    pow16((1.0 - a * d).max(0.0))
}

/// The four signed errors of sample `i` of a row, exactly as the vector loop computes them.
#[inline(always)]
pub(crate) fn errors<O: Sample>(r: &Row<O>, i: usize) -> [f64; 4] {
    let lf = r.lobe[i].to_f64();
    let of = r.out[i].to_f64();
    let cs = cs16_f64(r.a, r.d[i]);
    let cn = r.cpow[i];
    [
        lf - cs * r.lobe_scale,
        lf - cn * r.lobe_scale,
        of - r.c * cs * r.out_scale,
        of - r.c * cn * r.out_scale,
    ]
}

/// f64 bits of ½: a block whose max |e| is at most this is exact and faithful throughout.
const HALF_BITS: u64 = 0x3FE0_0000_0000_0000;
/// Below 2^−24 LSB every `trunc(e·2^24)` and `trunc(e²·2^16)` is 0.
const NO_SUM_BELOW: f64 = 1.0 / (1u64 << 24) as f64;
/// Below 2^−9 LSB every `trunc(e²·2^16)` is 0 (`e·e` rounds to at most 2^−18).
const NO_SQ_BELOW: f64 = 1.0 / (1u64 << 9) as f64;

/// Samples with |e| ≤ ½, with |e| < 1, and the max |e| as f64 bits, of one block (one pass).
#[inline(always)]
fn counts_max(e: &[f64]) -> (u64, u64, u64) {
    let (mut ex, mut fa, mut mx) = (0u64, 0u64, 0u64);
    for &e in e {
        let a = e.abs();
        ex += (a <= 0.5) as u64;
        fa += (a < 1.0) as u64;
        mx = mx.max(a.to_bits());
    }
    (ex, fa, mx)
}

/// The counts and the maximum of one block in one pass, then its sums ([`sums`]).
#[inline(always)]
fn reduce<const CVT: bool>(acc: &mut ErrRow, e: &[f64], start: usize) -> u64 {
    let (ex, fa, mx) = counts_max(e);
    acc.exact += ex;
    acc.faithful += fa;
    raise(acc, mx, start);
    sums::<CVT>(acc, e, mx);
    mx
}

/// [`reduce`] for blocks that are mostly far below one LSB (the known-zero samples' cos^n
/// errors): the maximum first, the counts only when it exceeds ½.
#[inline(always)]
fn reduce_small<const CVT: bool>(acc: &mut ErrRow, e: &[f64], start: usize) -> u64 {
    let mut mx = 0u64;
    for &e in e {
        mx = mx.max(e.abs().to_bits());
    }
    if mx <= HALF_BITS {
        acc.exact += e.len() as u64;
        acc.faithful += e.len() as u64;
    } else {
        let (ex, fa, _) = counts_max(e);
        acc.exact += ex;
        acc.faithful += fa;
    }
    raise(acc, mx, start);
    sums::<CVT>(acc, e, mx);
    mx
}

#[inline(always)]
fn raise(acc: &mut ErrRow, mx: u64, start: usize) {
    if mx > acc.max_bits {
        acc.max_bits = mx;
        acc.max_from = start;
    }
}

/// `trunc(v)` of a finite f64 with |v| < 2^63 as i64 (one `vcvttpd2qq` per vector on
/// AVX-512 DQ).
#[inline(always)]
fn cvt(v: f64) -> i64 {
    debug_assert!(v.abs() < 9.2e18);
    // SAFETY: callers pass finite values with |v| < 2^63 (each states its bound)
    unsafe { v.to_int_unchecked::<i64>() }
}

/// `trunc(v)` as a term of a wrapping u64 sum, for |v| below the offset's range (2^51 for
/// [`M51`], 0 ≤ v < 2^52 for [`M52`]): with `CVT` converted directly ([`cvt`]), else as the
/// bits of `trunc(v) + off` (vectorizes, unlike `as`), which [`untermed`] corrects.
#[inline(always)]
fn term<const CVT: bool>(v: f64, off: f64) -> u64 {
    if CVT {
        cvt(v) as u64
    } else {
        (v.trunc() + off).to_bits()
    }
}

/// The sum of `m` [`term`]s with the offset `off` taken out again.
#[inline(always)]
fn untermed<const CVT: bool>(sum: u64, m: u64, off: f64) -> u64 {
    if CVT {
        sum
    } else {
        sum.wrapping_sub(m.wrapping_mul(off.to_bits()))
    }
}

/// The fixed-point sums of one block whose max |e| has the f64 bits `mx`, by the cheapest
/// exact path: none below [`NO_SUM_BELOW`], Σ `trunc(e·2^24)` alone below [`NO_SQ_BELOW`],
/// the narrow path below [`EXACT_BELOW`], else the wide one (exact while `mx` is below
/// [`WIDE_BELOW`], with `CVT` below [`WIDE_CVT_BELOW`] by [`wider_sums`]; the caller checks
/// the row's maximum against [`sums_exact_below`]). With `CVT` (AVX-512 DQ) the truncations
/// convert directly to i64; without it (no packed conversion on AVX2) by the 2^52 offset,
/// which vectorizes there.
#[inline(always)]
fn sums<const CVT: bool>(acc: &mut ErrRow, e: &[f64], mx: u64) {
    let m = e.len() as u64;
    if mx < NO_SUM_BELOW.to_bits() {
        // every |e·2^24| < 1
    } else if mx < NO_SQ_BELOW.to_bits() {
        let mut sb = 0u64;
        for &e in e {
            // |e·2^24| < 2^15
            sb = sb.wrapping_add(term::<CVT>(e * SUM_SCALE, M51));
        }
        acc.sum += untermed::<CVT>(sb, m, M51) as i64 as i128;
    } else if mx < EXACT_BELOW.to_bits() {
        let (mut sb, mut qb) = (0u64, 0u64);
        for &e in e {
            // |e·2^24| < 2^41, e²·2^16 < 2^50
            sb = sb.wrapping_add(term::<CVT>(e * SUM_SCALE, M51));
            qb = qb.wrapping_add(term::<CVT>(e * e * SQ_SCALE, M52));
        }
        acc.sum += untermed::<CVT>(sb, m, M51) as i64 as i128;
        acc.sumsq += untermed::<CVT>(qb, m, M52) as u128;
    } else if CVT && mx < WIDE_BELOW.to_bits() {
        // |trunc(e·2^24)| < 2^57: 64 of them sum below 2^63
        for part in e.chunks(64) {
            let mut sb = 0i64;
            for &e in part {
                sb = sb.wrapping_add(cvt(e * SUM_SCALE));
            }
            acc.sum += sb as i128;
        }
        wide_sumsq(acc, e);
        acc.wide_blocks += 1;
    } else if CVT && mx < WIDE_CVT_BELOW.to_bits() {
        wider_sums(acc, e);
        acc.wide_blocks += 1;
    } else {
        // exact while mx < WIDE_BELOW
        wide_sum(acc, e);
        wide_sumsq(acc, e);
        acc.wide_blocks += 1;
    }
}

/// Both sums of one block whose |e| are below [`WIDE_CVT_BELOW`] (2^39 LSB), with the direct
/// conversions: `t = trunc(e·2^24)` (|t| < 2^63) converts at once and splits into its high
/// (arithmetic shift) and low 32 bits; `q = trunc(e²·2^16)` (q < 2^94) splits in f64 into
/// `qhi = trunc(q·2^−32)` (< 2^62) and `qlo = q − qhi·2^32` (exact: an integer below 2^32),
/// and `qhi` again into 32-bit halves after its conversion. No part sum of a block (256
/// samples) can overflow.
#[inline(always)]
fn wider_sums(acc: &mut ErrRow, e: &[f64]) {
    let (mut sh, mut sl) = (0i64, 0u64);
    let (mut q2, mut q1, mut q0) = (0u64, 0u64, 0u64);
    for &e in e {
        let t = cvt(e * SUM_SCALE);
        sh = sh.wrapping_add(t >> 32);
        sl = sl.wrapping_add(t as u64 & 0xFFFF_FFFF);
        let q = (e * e * SQ_SCALE).trunc();
        let qhi = (q * M32).trunc();
        let qlo = q - qhi * P32;
        let h = cvt(qhi) as u64;
        q2 = q2.wrapping_add(h >> 32);
        q1 = q1.wrapping_add(h & 0xFFFF_FFFF);
        q0 = q0.wrapping_add(cvt(qlo) as u64);
    }
    acc.sum += ((sh as i128) << 32) + sl as i128;
    acc.sumsq += ((q2 as u128) << 64) + ((q1 as u128) << 32) + q0 as u128;
}

/// Mark the samples `start..start + m` in `hot` when their max |error| `mx` (f64 bits) is not
/// below `above`.
#[inline(always)]
fn mark(hot: &mut u128, mx: u64, above: f64, start: usize, m: usize) {
    // NaN counts as not below
    let below = f64::from_bits(mx) < above;
    if !below && m > 0 {
        let (a, b) = ((start / HOT).min(127), ((start + m - 1) / HOT).min(127));
        // bits a..=b
        *hot |= (u128::MAX >> (127 - b)) & (u128::MAX << a);
    }
}

/// Σ `trunc(e·2^24)` of one block on the wide path: each integer split into `hi·2^32 + lo`,
/// both parts converted exactly (see [`WIDE_BELOW`]); a block's part sums cannot overflow
/// (256 · 2^50 < 2^63 for the high parts, 256 · 2^32 for the low ones).
#[inline(always)]
fn wide_sum(acc: &mut ErrRow, e: &[f64]) {
    let (mut sh, mut sl) = (0u64, 0u64);
    for &e in e {
        let t = (e * SUM_SCALE).trunc();
        let th = (t * M32).trunc();
        let tl = t - th * P32;
        sh = sh.wrapping_add((th + M51).to_bits());
        sl = sl.wrapping_add((tl + M51).to_bits());
    }
    let m = e.len() as u64;
    let s = |v: u64| v.wrapping_sub(m.wrapping_mul(M51.to_bits())) as i64 as i128;
    acc.sum += (s(sh) << 32) + s(sl);
}

/// Σ `trunc(e²·2^16)` of one block on the wide path, split like [`wide_sum`].
#[inline(always)]
fn wide_sumsq(acc: &mut ErrRow, e: &[f64]) {
    let (mut qh, mut ql) = (0u64, 0u64);
    for &e in e {
        let q = (e * e * SQ_SCALE).trunc();
        let qhi = (q * M32).trunc();
        let qlo = q - qhi * P32;
        qh = qh.wrapping_add((qhi + M52).to_bits());
        ql = ql.wrapping_add((qlo + M52).to_bits());
    }
    let m = e.len() as u64;
    let s = |v: u64| v.wrapping_sub(m.wrapping_mul(M52.to_bits())) as u128;
    acc.sumsq += (s(qh) << 32) + s(ql);
}

/// The reductions of the known-zero samples `from..z` of a row (lobe = out = 0, cs_16 = +0):
/// only the two cos^n errors are formed (`0 − reference`), each block by [`reduce_small`].
#[inline(always)]
fn zero_blocks<O: Sample, const CVT: bool>(
    r: &Row<O>,
    from: usize,
    z: usize,
    above: &[f64; 4],
    res: &mut RowSums,
) {
    let mut e = [[0f64; SUB]; 2];
    let mut start = from;
    while start < z {
        let m = SUB.min(z - start);
        form_zero(r, start, m, &mut e);
        let [e1, e3] = &e;
        let mx1 = reduce_small::<CVT>(&mut res.err[1], &e1[..m], start);
        let mx3 = reduce_small::<CVT>(&mut res.err[3], &e3[..m], start);
        mark(&mut res.hot[1], mx1, above[1], start, m);
        mark(&mut res.hot[3], mx3, above[3], start, m);
        start += m;
    }
}

/// The cos^n errors 1 and 3 (`0 − reference`) of the known-zero samples `start..start + m`
/// of a row into `e`.
#[inline(always)]
fn form_zero<O: Sample>(r: &Row<O>, start: usize, m: usize, e: &mut [[f64; SUB]; 2]) {
    let cpow = &r.cpow[start..start + m];
    let [e1, e3] = e;
    for j in 0..m {
        let cn = cpow[j];
        e1[j] = 0.0 - cn * r.lobe_scale;
        e3[j] = 0.0 - r.c * cn * r.out_scale;
    }
}

/// The four errors of the samples `start..start + m` of a row into `e` (what [`errors`]
/// gives, vectorized).
#[inline(always)]
fn form<O: Sample>(r: &Row<O>, start: usize, m: usize, e: &mut [[f64; SUB]; 4]) {
    let (lobe, out) = (&r.lobe[start..start + m], &r.out[start..start + m]);
    let (d, cpow) = (&r.d[start..start + m], &r.cpow[start..start + m]);
    let [e0, e1, e2, e3] = e;
    for j in 0..m {
        let lf = lobe[j].to_f64();
        let of = out[j].to_f64();
        let cs = cs16_f64(r.a, d[j]);
        let cn = cpow[j];
        e0[j] = lf - cs * r.lobe_scale;
        e1[j] = lf - cn * r.lobe_scale;
        e2[j] = of - r.c * cs * r.out_scale;
        e3[j] = of - r.c * cn * r.out_scale;
    }
}

/// The reductions of the samples `z..` of a row: the four errors formed a block at a time
/// into buffers, each then reduced by [`reduce`].
#[inline(always)]
fn lit_blocks<O: Sample, const CVT: bool>(
    r: &Row<O>,
    z: usize,
    above: &[f64; 4],
    res: &mut RowSums,
) {
    let len = r.lobe.len();
    let mut e = [[0f64; SUB]; 4];
    let mut start = z;
    while start < len {
        let m = SUB.min(len - start);
        form(r, start, m, &mut e);
        for ((acc, ek), (hot, &above)) in res
            .err
            .iter_mut()
            .zip(&e)
            .zip(res.hot.iter_mut().zip(above))
        {
            let mx = reduce::<CVT>(acc, &ek[..m], start);
            mark(hot, mx, above, start, m);
        }
        start += m;
    }
}

pub(super) struct RowJob<'a, 'b, O, const CVT: bool> {
    pub(super) r: &'b Row<'a, O>,
    /// See [`row_sums_zero`].
    pub(super) zero: usize,
    /// See [`row_sums_hot`].
    pub(super) above: [f64; 4],
    pub(super) res: &'b mut RowSums,
}

impl<O: Sample, const CVT: bool> Job for RowJob<'_, '_, O, CVT> {
    #[inline(always)]
    fn run(self) {
        let r = self.r;
        let len = r.lobe.len();
        assert!(
            r.out.len() == len
                && r.d.len() == len
                && r.cpow.len() == len
                && r.hw_lo.len() == len
                && r.hw_hi.len() == len
                && r.first <= len
        );
        let res = self.res;
        // the known-zero samples: lobe = out = 0 and cs_16 = +0, so both cs_16 errors are
        // +0 (exact, faithful, 0 in the sums, never above a maximum) and the cos^n errors are
        // the same expressions with the value 0
        let z = self.zero.clamp(r.first, len);
        // the pairs before `z` (those from `zero` on; the known-zero ones do not decrease)
        let pairs_from = self.zero.clamp(1, len.max(1));
        let fused = cfg!(target_arch = "x86_64") && CVT;
        #[cfg(target_arch = "x86_64")]
        if fused {
            // SAFETY: `run_job` sets CVT only for an AVX-512 ISA, which a Kernel holds only
            // when it is available
            unsafe {
                avx512::zero_blocks(r, r.first, z, &self.above, res);
                // with the pairs from max(z, 1) and the energy
                avx512::lit_blocks(r, z, &self.above, res);
            }
        }
        if !fused {
            zero_blocks::<O, CVT>(r, r.first, z, &self.above, res);
            lit_blocks::<O, CVT>(r, z, &self.above, res);
        }
        for k in [0, 2] {
            res.err[k].exact += (z - r.first) as u64;
            res.err[k].faithful += (z - r.first) as u64;
            // their errors are +0
            mark(&mut res.hot[k], 0, self.above[k], r.first, z - r.first);
        }
        let pairs_to = if fused { z.max(pairs_from) } else { len };
        let (mut ld, mut od) = (0u64, 0u64);
        for i in pairs_from..pairs_to {
            ld += (r.lobe[i].to_u64() < r.lobe[i - 1].to_u64()) as u64;
            od += (r.out[i].to_u64() < r.out[i - 1].to_u64()) as u64;
        }
        res.lobe_dec += ld;
        res.out_dec += od;
        if !fused {
            res.albedo += energy(&r.out[z..], &r.hw_lo[z..], &r.hw_hi[z..]);
        }
    }
}

pub(super) fn run<O: Sample>(isa: Isa, r: &Row<O>, res: &mut RowSums) {
    run_job(isa, r, 0, [f64::INFINITY; 4], res)
}

/// [`RowJob`] on `isa`, with the direct f64 → i64 conversions where the ISA has them packed
/// (AVX-512 DQ).
fn run_job<O: Sample>(isa: Isa, r: &Row<O>, zero: usize, above: [f64; 4], res: &mut RowSums) {
    if has_cvt(isa) {
        dispatch(
            isa,
            RowJob::<O, true> {
                r,
                zero,
                above,
                res,
            },
        )
    } else {
        dispatch(
            isa,
            RowJob::<O, false> {
                r,
                zero,
                above,
                res,
            },
        )
    }
}

/// [`super::Kernel::row_sums`] of a row whose samples before index `zero` are known to have
/// lobe = out = 0 and f64 cs_16 = +0 (the caller proves it): the same sums, bit for bit,
/// without forming the cs_16 errors, the monotonicity pairs or the energy there.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, kernel::{stats::{row_sums_zero, Row, RowSums}, Kernel}};
/// let k = Kernel::new(&Pipeline::new(&Config::preset("q8").unwrap()).unwrap());
/// // x = 0.75 and 0.8 at n = 1024: lobe, output and cs_16 are 0 there; cos^n is not
/// let (lobe, out) = ([0u32, 0], [0u32, 0]);
/// let (d, cpow) = ([0.25, 0.2], [0.75f64.powi(1024), 0.8f64.powi(1024)]);
/// let r = Row { lobe: &lobe, out: &out, first: 0, d: &d, cpow: &cpow, hw_lo: &[1, 1],
///     hw_hi: &[0, 0], a: 64.0, c: 1.0, lobe_scale: 256.0, out_scale: 256.0 };
/// let (mut full, mut known) = (RowSums::default(), RowSums::default());
/// k.row_sums(&r, &mut full);
/// row_sums_zero(&k, &r, 2, &mut known);
/// assert_eq!(full, known);
/// ```
pub fn row_sums_zero<O: Sample>(k: &super::Kernel, r: &Row<O>, zero: usize, res: &mut RowSums) {
    row_sums_hot(k, r, zero, [f64::INFINITY; 4], res)
}

/// [`row_sums_zero`] that also marks in [`RowSums::hot`], per error, the groups of [`HOT`]
/// samples holding an |error| not below `above` (so that a caller looking for the samples
/// above a threshold scans only those groups). The marks are made a reduction block (256
/// samples from the row's first measured one) at a time: every group holding such an error is
/// marked, and so are the other groups of its block.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, kernel::{stats::{row_sums_hot, Row, RowSums}, Kernel}};
/// let k = Kernel::new(&Pipeline::new(&Config::preset("q8").unwrap()).unwrap());
/// // 1000 samples with lobe and output 0; cos^n is 0 except at sample 700
/// let (lobe, out, d, hw) = (vec![0u32; 1000], vec![0u32; 1000], vec![1.0; 1000], vec![1u32; 1000]);
/// let mut cpow = vec![0.0f64; 1000];
/// cpow[700] = 0.5;
/// let r = Row { lobe: &lobe, out: &out, first: 0, d: &d, cpow: &cpow, hw_lo: &hw,
///     hw_hi: &vec![0; 1000], a: 1.0, c: 1.0, lobe_scale: 256.0, out_scale: 256.0 };
/// let mut rs = RowSums::default();
/// row_sums_hot(&k, &r, 0, [1.0, 100.0, f64::INFINITY, 200.0], &mut rs);
/// // the lobe's error vs cos^n there is −128 LSB: its block, samples 512..768, is groups 8..=11
/// assert_eq!(rs.hot, [0, 0xF00, 0, 0]);
/// ```
pub fn row_sums_hot<O: Sample>(
    k: &super::Kernel,
    r: &Row<O>,
    zero: usize,
    above: [f64; 4],
    res: &mut RowSums,
) {
    run_job(k.isa(), r, zero, above, res)
}

pub(super) struct EnergyJob<'a, 'b, O> {
    pub(super) out: &'a [O],
    pub(super) hw_lo: &'a [u32],
    pub(super) hw_hi: &'a [u32],
    pub(super) res: &'b mut u128,
}

impl<O: Sample> Job for EnergyJob<'_, '_, O> {
    #[inline(always)]
    fn run(self) {
        *self.res += energy(self.out, self.hw_lo, self.hw_hi);
    }
}

/// Σ out_i · (hw_hi_i · 2^32 + hw_lo_i), exactly, for out < 2^48 and hw_hi < 2^16.
#[inline(always)]
fn energy<O: Sample>(out: &[O], hw_lo: &[u32], hw_hi: &[u32]) -> u128 {
    let len = out.len();
    assert!(hw_lo.len() == len && hw_hi.len() == len);
    let mut total = 0u128;
    let mut start = 0;
    while start < len {
        let m = 4096.min(len - start);
        let (mut p1lo, mut mid, mut top) = (0u64, 0u64, 0u64);
        for i in start..start + m {
            let o = out[i].to_u64();
            let (olo, ohi) = (o & 0xFFFF_FFFF, o >> 32);
            let (hlo, hhi) = (hw_lo[i] as u64, hw_hi[i] as u64);
            let p1 = olo * hlo;
            p1lo += p1 & 0xFFFF_FFFF;
            mid += (p1 >> 32) + olo * hhi + ohi * hlo;
            top += ohi * hhi;
        }
        total += p1lo as u128 + ((mid as u128) << 32) + ((top as u128) << 64);
        start += m;
    }
    total
}

pub(super) fn run_energy<O: Sample>(isa: Isa, out: &[O], hw_lo: &[u32], hw_hi: &[u32]) -> u128 {
    let mut res = 0;
    dispatch(
        isa,
        EnergyJob {
            out,
            hw_lo,
            hw_hi,
            res: &mut res,
        },
    );
    res
}

/// One row of a max-only reduction ([`super::Kernel::row_max`]): one value (lobe or output)
/// against one reference at a fixed n. The error of sample `i` is `v_i − c·r_i·scale`, with
/// `r_i` = [`cs16_f64`]`(a, d_i)` when `cpow` is empty, else `cpow_i` — for `c` = 1.0 (the
/// lobe, or no coefficient stage) bit for bit the lobe errors of [`errors`], and for the
/// output with `c` = c(n) its output errors (the same operations in the same order).
#[derive(Debug, Clone, Copy)]
pub struct MaxRow<'a, O> {
    /// The raw values (lobe or output).
    pub v: &'a [O],
    /// `1 − x` in f64 per sample.
    pub d: &'a [f64],
    /// f64 cos^n per sample, or empty for the cs_16 reference.
    pub cpow: &'a [f64],
    /// `n / 16`.
    pub a: f64,
    /// The coefficient (1.0 for the lobe).
    pub c: f64,
    /// 2^(fraction bits of the value).
    pub scale: f64,
}

impl<O: Sample> MaxRow<'_, O> {
    /// The signed error of sample `i`, exactly as the vector loop computes it.
    #[inline(always)]
    pub fn error(&self, i: usize) -> f64 {
        let r = if self.cpow.is_empty() {
            cs16_f64(self.a, self.d[i])
        } else {
            self.cpow[i]
        };
        self.v[i].to_f64() - self.c * r * self.scale
    }
}

pub(super) struct MaxJob<'a, 'b, O> {
    pub(super) r: &'b MaxRow<'a, O>,
    pub(super) res: &'b mut u64,
}

impl<O: Sample> Job for MaxJob<'_, '_, O> {
    #[inline(always)]
    fn run(self) {
        let r = self.r;
        let len = r.v.len();
        assert!(r.d.len() == len && (r.cpow.is_empty() || r.cpow.len() == len));
        let (v, d) = (&r.v[..len], &r.d[..len]);
        let mut mx = 0u64;
        if r.cpow.is_empty() {
            for i in 0..len {
                let e = v[i].to_f64() - r.c * cs16_f64(r.a, d[i]) * r.scale;
                mx = mx.max(e.abs().to_bits());
            }
        } else {
            let cp = &r.cpow[..len];
            for i in 0..len {
                let e = v[i].to_f64() - r.c * cp[i] * r.scale;
                mx = mx.max(e.abs().to_bits());
            }
        }
        *self.res = mx;
    }
}

/// max |error| of a row as its f64 bit pattern (NaN above every number; 0 for an empty row).
pub(super) fn run_max<O: Sample>(isa: Isa, r: &MaxRow<O>) -> u64 {
    let mut res = 0;
    dispatch(isa, MaxJob { r, res: &mut res });
    res
}

#[cfg(test)]
mod tests {
    use super::cs16_f64;
    use crate::datapath::{N_MAX, N_MIN};

    /// The sweep's cs_16 form is [`crate::reference::cs16`] bit for bit, over every code of
    /// a 10-bit input (and a sample of 20-bit codes near 1) and every n.
    #[test]
    fn cs16_f64_is_the_reference_cs16() {
        let codes = (0..=1u64 << 10)
            .map(|k| k as f64 / 1024.0)
            .chain((0..=4096u64).map(|k| ((1u64 << 20) - k) as f64 / (1u64 << 20) as f64));
        for x in codes {
            for n in N_MIN..=N_MAX {
                let (got, want) = (
                    cs16_f64(n as f64 / 16.0, 1.0 - x),
                    crate::reference::cs16(x, n as f64),
                );
                assert_eq!(got.to_bits(), want.to_bits(), "x {x}, n {n}");
            }
        }
    }
}
