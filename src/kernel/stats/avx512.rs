//! The row reductions on AVX-512 with the errors kept in registers: each 8-sample vector of
//! a block is formed and reduced at once (counts, maximum and sums of every error) instead of
//! being stored and read back once per statistic. The arithmetic is the generic loops'
//! ([`super::form`], [`super::reduce`]), operation for operation, and every sum is the same
//! exact integer.
//!
//! Each error's block is reduced in a *mode* chosen from the previous block's maximum, and
//! the mode is checked against the block's own maximum afterwards: a block outside its
//! mode's range has its sums (and, in [`Mode::Small`], its counts) dropped and redone by the
//! generic paths over its stored errors.
//!
//! The lit loop also counts the monotonicity pairs and sums the energy of its samples, from
//! the same loads.

use super::{
    counts_max, form, form_zero, mark, raise, sums, Row, RowSums, Sample, EXACT_BELOW, NO_SQ_BELOW,
    SQ_SCALE, SUB, SUM_SCALE, WIDE_BELOW,
};
use std::arch::x86_64::*;

/// How one error's block is reduced (see the module docs).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Max and Σ `trunc(e·2^24)` only: every count is the block's length and every
    /// `trunc(e²·2^16)` is 0. Valid below [`NO_SQ_BELOW`].
    Small,
    /// Counts, max and both sums in 64-bit lanes. Valid below [`EXACT_BELOW`].
    Narrow,
    /// As narrow, with each `trunc(e²·2^16)` split at 2^32 and Σ `trunc(e·2^24)` moved out
    /// of the lanes after every block. Valid below [`WIDE_BELOW`].
    Wide,
}

impl Mode {
    /// The f64 bits of the maximum from which the mode's sums are not exact.
    fn limit(self) -> u64 {
        match self {
            Mode::Small => NO_SQ_BELOW.to_bits(),
            Mode::Narrow => EXACT_BELOW.to_bits(),
            Mode::Wide => WIDE_BELOW.to_bits(),
        }
    }
}

/// One error's accumulators in lanes, since the last [`flush`]: `cnt` holds the samples with
/// |e| ≤ ½ in its low and those with |e| < 1 in its high 32 bits, `sb` Σ `trunc(e·2^24)`,
/// `qb` Σ `trunc(e²·2^16)` (in [`Mode::Wide`] its part below 2^32, and `qh` the part above,
/// in units of 2^32); `mx` is the maximum of the current block. Outside a mode's range the
/// conversions still return a defined value, which [`close`] drops.
#[derive(Clone, Copy)]
struct Acc {
    cnt: __m512i,
    mx: __m512i,
    sb: __m512i,
    qb: __m512i,
    qh: __m512i,
}

/// Blocks between two [`flush`]es: per lane at most 16·256/8 = 512 samples, so the counts
/// stay below 2^32 and the sums' lanes below 2^41·512 (Σ `trunc(e·2^24)`, moved out after
/// every wide block, whose lanes stay below 2^57·32) and 2^50·512, their sums over the 8
/// lanes inside i64 (u64 for the squares).
const FLUSH: usize = 16;

/// The lit loop's other accumulators, in 64-bit lanes since the last flush: the decreasing
/// monotonicity pairs (the lobe's in the low, the output's in the high 32 bits) and the
/// energy Σ out·(hw_hi·2^32 + hw_lo) as [`super::energy`] splits it (`lo`: the low halves
/// of out_lo·hw_lo; `mid`: the middle products; `top`: out_hi·hw_hi).
#[derive(Clone, Copy)]
struct Side {
    dec: __m512i,
    lo: __m512i,
    mid: __m512i,
    top: __m512i,
}

/// The constants of the reductions as vectors.
#[derive(Clone, Copy)]
struct K {
    half: __m512d,
    one: __m512d,
    sum: __m512d,
    sq: __m512d,
    m32: __m512d,
    p32: __m512d,
    /// 1 in the low 32-bit word of a lane (the first of two packed counts).
    one_lo: __m512i,
    /// 1 in the high word (the second count).
    one_hi: __m512i,
}

#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn consts() -> K {
    K {
        half: _mm512_set1_pd(0.5),
        one: _mm512_set1_pd(1.0),
        sum: _mm512_set1_pd(SUM_SCALE),
        sq: _mm512_set1_pd(SQ_SCALE),
        m32: _mm512_set1_pd(1.0 / (1u64 << 32) as f64),
        p32: _mm512_set1_pd((1u64 << 32) as f64),
        one_lo: _mm512_set1_epi64(1),
        one_hi: _mm512_set1_epi64(1 << 32),
    }
}

/// A row's constants as vectors, with [`K`].
#[derive(Clone, Copy)]
struct Vecs {
    k: K,
    /// n/16.
    a: __m512d,
    ls: __m512d,
    os: __m512d,
    /// The coefficient.
    c: __m512d,
    zero: __m512d,
    lo32: __m512i,
}

#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn vecs<O: Sample>(r: &Row<O>) -> Vecs {
    Vecs {
        k: consts(),
        a: _mm512_set1_pd(r.a),
        ls: _mm512_set1_pd(r.lobe_scale),
        os: _mm512_set1_pd(r.out_scale),
        c: _mm512_set1_pd(r.c),
        zero: _mm512_setzero_pd(),
        lo32: _mm512_set1_epi64(0xFFFF_FFFF),
    }
}

#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn acc0() -> Acc {
    let z = _mm512_setzero_si512();
    Acc {
        cnt: z,
        mx: z,
        sb: z,
        qb: z,
        qh: z,
    }
}

/// Add the errors `e` (the lanes outside `k` are 0 and not counted) to `a` in mode `M`
/// (`Mode as u8`): the max and Σ `trunc(e·2^24)` always, the counts and the squares' sum
/// outside [`Mode::Small`] — what [`super::counts_max`] and [`super::sums`] do.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn add<const M: u8>(a: &mut Acc, c: &K, e: __m512d, k: __mmask8) {
    let v = _mm512_abs_pd(e);
    a.mx = _mm512_max_epu64(a.mx, _mm512_castpd_si512(v));
    let t = _mm512_cvttpd_epi64(_mm512_mul_pd(e, c.sum));
    a.sb = _mm512_add_epi64(a.sb, t);
    if M == Mode::Small as u8 {
        return;
    }
    // `a <= 0.5`, `a < 1.0`: false for NaN, like the scalar comparisons
    let ex = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(k, v, c.half);
    let fa = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(k, v, c.one);
    a.cnt = _mm512_mask_add_epi64(a.cnt, ex, a.cnt, c.one_lo);
    a.cnt = _mm512_mask_add_epi64(a.cnt, fa, a.cnt, c.one_hi);
    let q = _mm512_mul_pd(_mm512_mul_pd(e, e), c.sq);
    if M == Mode::Narrow as u8 {
        a.qb = _mm512_add_epi64(a.qb, _mm512_cvttpd_epi64(q));
    } else {
        // trunc(q) = h·2^32 + l with h = trunc(q·2^−32) (< 2^50) and l = trunc(q − h·2^32):
        // the difference (below 2^32, a multiple of q's ulp) is exact
        let h = _mm512_roundscale_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(_mm512_mul_pd(
            q, c.m32,
        ));
        let l = _mm512_fnmadd_pd(h, c.p32, q);
        a.qh = _mm512_add_epi64(a.qh, _mm512_cvttpd_epi64(h));
        a.qb = _mm512_add_epi64(a.qb, _mm512_cvttpd_epi64(l));
    }
}

/// The lanes `i..i + 8` of `v` (those outside `k` as 0) in 64-bit lanes.
///
/// # Safety
/// Every lane in `k` must be in bounds of `v`.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn load_u64<O: Sample>(v: &[O], i: usize, k: __mmask8) -> __m512i {
    // SAFETY: the caller's bounds (a masked-off lane is not read); `Sample` is sealed: O is
    // u64 if `O::WIDE`, else u32
    unsafe {
        let p = v.as_ptr().wrapping_add(i);
        if O::WIDE {
            _mm512_maskz_loadu_epi64(k, p.cast())
        } else {
            _mm512_cvtepu32_epi64(_mm256_maskz_loadu_epi32(k, p.cast()))
        }
    }
}

/// The lanes `i..i + 8` of `v` (those outside `k` as 0).
///
/// # Safety
/// Every lane in `k` must be in bounds of `v`.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn load_pd(v: &[f64], i: usize, k: __mmask8) -> __m512d {
    // SAFETY: the caller's bounds
    unsafe { _mm512_maskz_loadu_pd(k, v.as_ptr().add(i)) }
}

/// The lanes of the vector at sample `j` of an `m`-sample block.
#[inline]
fn lanes(j: usize, m: usize) -> __mmask8 {
    if j + 8 <= m {
        0xFF
    } else {
        (1u8 << (m - j)) - 1
    }
}

/// The sum of the 8 i64 lanes of `v` as i128.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn lanes_i128(v: __m512i) -> i128 {
    let mut l = [0i64; 8];
    // SAFETY: 64 bytes into an array of 64 bytes
    unsafe { _mm512_storeu_si512(l.as_mut_ptr().cast(), v) };
    l.iter().map(|&v| v as i128).sum()
}

/// Close error `k`'s block of `m` samples from `start`, reduced in `mode` from the sums
/// `keep`: raise and mark its maximum, and settle what the mode leaves (a small block's
/// counts, a wide block's Σ `trunc(e·2^24)`). Returns the maximum (f64 bits) and whether the
/// block is outside its mode: then its sums are back at `keep`, and the caller adds the
/// block's counts (small mode only) and sums by the generic paths.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
#[allow(clippy::too_many_arguments)]
fn close(
    a: &mut Acc,
    keep: (__m512i, __m512i, __m512i),
    mode: Mode,
    res: &mut RowSums,
    k: usize,
    above: f64,
    start: usize,
    m: usize,
) -> (u64, bool) {
    let mx = _mm512_reduce_max_epu64(a.mx) as u64;
    a.mx = _mm512_setzero_si512();
    let acc = &mut res.err[k];
    raise(acc, mx, start);
    mark(&mut res.hot[k], mx, above, start, m);
    if mx >= mode.limit() {
        (a.sb, a.qb, a.qh) = keep;
        return (mx, true);
    }
    match mode {
        Mode::Small => {
            acc.exact += m as u64;
            acc.faithful += m as u64;
        }
        Mode::Narrow => {}
        Mode::Wide => {
            acc.sum += lanes_i128(_mm512_sub_epi64(a.sb, keep.0));
            a.sb = keep.0;
            acc.wide_blocks += (mx >= EXACT_BELOW.to_bits()) as u64;
        }
    }
    (mx, false)
}

/// Move the counts and the sums of `a` into `res.err[k]`.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn flush(a: &mut Acc, res: &mut RowSums, k: usize) {
    let lo = _mm512_and_si512(a.cnt, _mm512_set1_epi64(0xFFFF_FFFF));
    let acc = &mut res.err[k];
    acc.exact += _mm512_reduce_add_epi64(lo) as u64;
    acc.faithful += _mm512_reduce_add_epi64(_mm512_srli_epi64::<32>(a.cnt)) as u64;
    acc.sum += _mm512_reduce_add_epi64(a.sb) as i128;
    acc.sumsq += _mm512_reduce_add_epi64(a.qb) as u64 as u128
        + ((_mm512_reduce_add_epi64(a.qh) as u64 as u128) << 32);
    *a = acc0();
}

#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn side0() -> Side {
    let z = _mm512_setzero_si512();
    Side {
        dec: z,
        lo: z,
        mid: z,
        top: z,
    }
}

/// Move the pairs and the energy of `s` into `res`.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn flush_side(s: &mut Side, res: &mut RowSums) {
    let lo32 = _mm512_set1_epi64(0xFFFF_FFFF);
    res.lobe_dec += _mm512_reduce_add_epi64(_mm512_and_si512(s.dec, lo32)) as u64;
    res.out_dec += _mm512_reduce_add_epi64(_mm512_srli_epi64::<32>(s.dec)) as u64;
    let sum = |v: __m512i| _mm512_reduce_add_epi64(v) as u64 as u128;
    res.albedo += sum(s.lo) + (sum(s.mid) << 32) + (sum(s.top) << 64);
    *s = side0();
}

/// The mode of an error's next block after one whose maximum had the f64 bits `mx`: the
/// cheapest whose range is 8 times that maximum (the errors along a row change slowly), at
/// least `min`.
fn next_mode(mx: u64, min: Mode) -> Mode {
    let v = f64::from_bits(mx) * 8.0;
    if min == Mode::Small && v < NO_SQ_BELOW {
        Mode::Small
    } else if v < EXACT_BELOW {
        Mode::Narrow
    } else {
        Mode::Wide
    }
}

/// The vector of the known-zero samples `i..i + 8` of `r` in the lanes `k` (the others, when
/// `TAIL`, as error 0): the cos^n errors 1 and 3 (the lobe's and the output's) in the modes
/// `M1` and `M3`.
///
/// # Safety
/// Every lane in `k` must be in bounds of `r.cpow`.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn zero_vec<const M1: u8, const M3: u8, const TAIL: bool>(
    v: &Vecs,
    cpow: &[f64],
    i: usize,
    k: __mmask8,
    a: &mut [Acc; 2],
) {
    // SAFETY: the caller's bounds
    let cn = unsafe { load_pd(cpow, i, k) };
    let mut e1 = _mm512_sub_pd(v.zero, _mm512_mul_pd(cn, v.ls));
    let mut e3 = _mm512_sub_pd(v.zero, _mm512_mul_pd(_mm512_mul_pd(v.c, cn), v.os));
    if TAIL {
        (e1, e3) = (_mm512_maskz_mov_pd(k, e1), _mm512_maskz_mov_pd(k, e3));
    }
    add::<M1>(&mut a[0], &v.k, e1, k);
    add::<M3>(&mut a[1], &v.k, e3, k);
}

/// One known-zero block (`m` samples of `r` from `start`) by [`zero_vec`].
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn zero_block<O: Sample, const M1: u8, const M3: u8>(
    r: &Row<O>,
    v: &Vecs,
    start: usize,
    m: usize,
    a: &mut [Acc; 2],
) {
    let cpow = &r.cpow[start..start + m];
    let full = m / 8 * 8;
    for j in (0..full).step_by(8) {
        // SAFETY: j + 8 ≤ m = cpow.len()
        unsafe { zero_vec::<M1, M3, false>(v, cpow, j, 0xFF, a) };
    }
    if full < m {
        // SAFETY: the lanes of `lanes(full, m)` are below m
        unsafe { zero_vec::<M1, M3, true>(v, cpow, full, lanes(full, m), a) };
    }
}

/// [`super::zero_blocks`] (the known-zero samples `from..z` of `r`), bit for bit.
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
pub(super) fn zero_blocks<O: Sample>(
    r: &Row<O>,
    from: usize,
    z: usize,
    above: &[f64; 4],
    res: &mut RowSums,
) {
    assert!(from <= z && z <= r.cpow.len());
    const S: u8 = Mode::Small as u8;
    const N: u8 = Mode::Narrow as u8;
    const W: u8 = Mode::Wide as u8;
    let v = vecs(r);
    let mut a = [acc0(); 2];
    let mut mode = [Mode::Small; 2];
    let mut e = [[0f64; SUB]; 2];
    let (mut start, mut blocks) = (from, 0);
    while start < z {
        let m = SUB.min(z - start);
        let keep = a.map(|a| (a.sb, a.qb, a.qh));
        match (mode[0] as u8, mode[1] as u8) {
            (S, S) => zero_block::<O, S, S>(r, &v, start, m, &mut a),
            (S, N) => zero_block::<O, S, N>(r, &v, start, m, &mut a),
            (S, W) => zero_block::<O, S, W>(r, &v, start, m, &mut a),
            (N, S) => zero_block::<O, N, S>(r, &v, start, m, &mut a),
            (N, N) => zero_block::<O, N, N>(r, &v, start, m, &mut a),
            (N, W) => zero_block::<O, N, W>(r, &v, start, m, &mut a),
            (W, S) => zero_block::<O, W, S>(r, &v, start, m, &mut a),
            (W, N) => zero_block::<O, W, N>(r, &v, start, m, &mut a),
            _ => zero_block::<O, W, W>(r, &v, start, m, &mut a),
        }
        let mut formed = false;
        for (i, k) in [(0, 1), (1, 3)] {
            let (mx, redo) = close(&mut a[i], keep[i], mode[i], res, k, above[k], start, m);
            if redo {
                if !formed {
                    form_zero(r, start, m, &mut e);
                    formed = true;
                }
                let acc = &mut res.err[k];
                if mode[i] == Mode::Small {
                    let (ex, fa, _) = counts_max(&e[i][..m]);
                    acc.exact += ex;
                    acc.faithful += fa;
                }
                sums::<true>(acc, &e[i][..m], mx);
            }
            mode[i] = next_mode(mx, Mode::Small);
        }
        start += m;
        blocks += 1;
        if blocks % FLUSH == 0 {
            flush(&mut a[0], res, 1);
            flush(&mut a[1], res, 3);
        }
    }
    flush(&mut a[0], res, 1);
    flush(&mut a[1], res, 3);
}

/// The vector of the samples `i..i + 8` of `r` in the lanes `k` (the others, when `TAIL`, as
/// error 0): errors 0 and 2 (against cs_16) in [`Mode::Narrow`], 1 and 3 (against cos^n) in
/// the modes `M1` and `M3`.
///
/// # Safety
/// Every lane in `k` must be in bounds of each of `r`'s slices.
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
unsafe fn lit_vec<O: Sample, const M1: u8, const M3: u8, const TAIL: bool>(
    r: &Row<O>,
    v: &Vecs,
    i: usize,
    k: __mmask8,
    a: &mut [Acc; 4],
    side: &mut Side,
) {
    const N: u8 = Mode::Narrow as u8;
    // the pairs (i − 1, i) of the lanes, but none before sample 0
    let kp = if i == 0 { k & !1 } else { k };
    // SAFETY: the caller's bounds; the previous samples of `kp` are at i − 1 ≥ 0
    let (lobe, out, plobe, pout, d, cn, hlo, hhi) = unsafe {
        (
            load_u64(r.lobe, i, k),
            load_u64(r.out, i, k),
            load_u64(r.lobe, i.wrapping_sub(1), kp),
            load_u64(r.out, i.wrapping_sub(1), kp),
            load_pd(r.d, i, k),
            load_pd(r.cpow, i, k),
            _mm512_cvtepu32_epi64(_mm256_maskz_loadu_epi32(k, r.hw_lo.as_ptr().add(i).cast())),
            _mm512_cvtepu32_epi64(_mm256_maskz_loadu_epi32(k, r.hw_hi.as_ptr().add(i).cast())),
        )
    };
    // values below 2^53: exact
    let (lf, of) = (_mm512_cvtepu64_pd(lobe), _mm512_cvtepu64_pd(out));
    let ld = _mm512_mask_cmplt_epu64_mask(kp, lobe, plobe);
    let od = _mm512_mask_cmplt_epu64_mask(kp, out, pout);
    side.dec = _mm512_mask_add_epi64(side.dec, ld, side.dec, v.k.one_lo);
    side.dec = _mm512_mask_add_epi64(side.dec, od, side.dec, v.k.one_hi);
    // the energy products (out below 2^48, hw_hi below 2^16, as `energy` requires)
    let p1 = _mm512_mul_epu32(out, hlo);
    side.lo = _mm512_add_epi64(side.lo, _mm512_and_si512(p1, v.lo32));
    let mut mid = _mm512_add_epi64(_mm512_srli_epi64::<32>(p1), _mm512_mul_epu32(out, hhi));
    if O::WIDE {
        let ohi = _mm512_srli_epi64::<32>(out);
        mid = _mm512_add_epi64(mid, _mm512_mul_epu32(ohi, hlo));
        side.top = _mm512_add_epi64(side.top, _mm512_mul_epu32(ohi, hhi));
    }
    side.mid = _mm512_add_epi64(side.mid, mid);
    // cs16_f64: max(1 − a·d, 0)^16 by four squarings
    let b = _mm512_max_pd(_mm512_sub_pd(v.k.one, _mm512_mul_pd(v.a, d)), v.zero);
    let b2 = _mm512_mul_pd(b, b);
    let b4 = _mm512_mul_pd(b2, b2);
    let b8 = _mm512_mul_pd(b4, b4);
    let cs = _mm512_mul_pd(b8, b8);
    let mut e = [
        _mm512_sub_pd(lf, _mm512_mul_pd(cs, v.ls)),
        _mm512_sub_pd(lf, _mm512_mul_pd(cn, v.ls)),
        _mm512_sub_pd(of, _mm512_mul_pd(_mm512_mul_pd(v.c, cs), v.os)),
        _mm512_sub_pd(of, _mm512_mul_pd(_mm512_mul_pd(v.c, cn), v.os)),
    ];
    if TAIL {
        e = e.map(|e| _mm512_maskz_mov_pd(k, e));
    }
    let [a0, a1, a2, a3] = a;
    add::<N>(a0, &v.k, e[0], k);
    add::<M1>(a1, &v.k, e[1], k);
    add::<N>(a2, &v.k, e[2], k);
    add::<M3>(a3, &v.k, e[3], k);
}

/// One block of the four errors (`m` samples of `r` from `start`) by [`lit_vec`].
#[inline]
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
fn lit_block<O: Sample, const M1: u8, const M3: u8>(
    r: &Row<O>,
    v: &Vecs,
    start: usize,
    m: usize,
    a: &mut [Acc; 4],
    side: &mut Side,
) {
    let len = r.lobe.len();
    assert!(
        start + m <= len
            && [
                r.out.len(),
                r.d.len(),
                r.cpow.len(),
                r.hw_lo.len(),
                r.hw_hi.len()
            ] == [len; 5]
    );
    let full = m / 8 * 8;
    for j in (0..full).step_by(8) {
        // SAFETY: start + j + 8 ≤ start + m ≤ len, the length of every slice
        unsafe { lit_vec::<O, M1, M3, false>(r, v, start + j, 0xFF, a, side) };
    }
    if full < m {
        // SAFETY: the lanes of `lanes(full, m)` are below start + m ≤ len
        unsafe { lit_vec::<O, M1, M3, true>(r, v, start + full, lanes(full, m), a, side) };
    }
}

/// [`super::lit_blocks`] (the samples `z..` of `r`, all four errors), bit for bit, with the
/// decreasing pairs (i − 1, i) for i in `max(z, 1)..` and the energy of `z..`.
#[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
pub(super) fn lit_blocks<O: Sample>(r: &Row<O>, z: usize, above: &[f64; 4], res: &mut RowSums) {
    let len = r.lobe.len();
    const N: u8 = Mode::Narrow as u8;
    const W: u8 = Mode::Wide as u8;
    let v = vecs(r);
    let mut a = [acc0(); 4];
    let mut side = side0();
    let mut mode = [Mode::Narrow; 4];
    let mut e = [[0f64; SUB]; 4];
    let (mut start, mut blocks) = (z, 0);
    while start < len {
        let m = SUB.min(len - start);
        let keep = a.map(|a| (a.sb, a.qb, a.qh));
        match (mode[1] as u8, mode[3] as u8) {
            (N, N) => lit_block::<O, N, N>(r, &v, start, m, &mut a, &mut side),
            (N, W) => lit_block::<O, N, W>(r, &v, start, m, &mut a, &mut side),
            (W, N) => lit_block::<O, W, N>(r, &v, start, m, &mut a, &mut side),
            _ => lit_block::<O, W, W>(r, &v, start, m, &mut a, &mut side),
        }
        let mut formed = false;
        for k in 0..4 {
            let (mx, redo) = close(&mut a[k], keep[k], mode[k], res, k, above[k], start, m);
            if redo {
                if !formed {
                    form(r, start, m, &mut e);
                    formed = true;
                }
                sums::<true>(&mut res.err[k], &e[k][..m], mx);
            }
            if k % 2 == 1 {
                mode[k] = next_mode(mx, Mode::Narrow);
            }
        }
        start += m;
        blocks += 1;
        if blocks % FLUSH == 0 {
            for (k, a) in a.iter_mut().enumerate() {
                flush(a, res, k);
            }
            flush_side(&mut side, res);
        }
    }
    for (k, a) in a.iter_mut().enumerate() {
        flush(a, res, k);
    }
    flush_side(&mut side, res);
}
