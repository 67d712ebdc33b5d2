//! The wide path: any width up to 48 fraction bits (1.0 = 2^48 and its square do not fit
//! `u64`). The lobe chain runs on 64-bit lanes with exact squares from two 52-bit
//! multiply-adds on AVX-512 IFMA ([`ifma`]) or from 32-bit limbs elsewhere ([`VecConsts`],
//! vectorized like the narrow path); truncated or widening squarers run on scalar `u128`,
//! with the stages fixed per call (no per-sample config branch). The stages after a vector
//! lobe (N·L, coefficient) run on u64 limb pairs ([`MulRq`], AVX-512 intrinsics in
//! [`avx512`]) where they fit them ([`PostConsts`]), else on scalar `u128` too.

use super::narrow::{Rq, RM_ADD, RM_TRUNC};
use crate::datapath::{stage, Pipeline, Requant, N_MAX, N_MIN};
use crate::format::Overflow;

/// One sample's lobe on u128. `TR`: whether any squarer is truncated (fixed per call).
#[inline(always)]
fn lobe1<const TR: bool>(p: &Pipeline, one_in: u128, one_mul: u128, x: u64, n: u16) -> u128 {
    let d = one_in - x as u128;
    let m = p.mul.apply(d * n as u128);
    let mut s = one_mul.saturating_sub(m);
    if TR {
        for (r, t) in p.sq.iter().zip(&p.sqt) {
            let pf = r.from / 2;
            let one = 1u128 << pf;
            // 1.0 is exact; any other operand rounds a² − D_t(a) + C
            let a = if s == one { 0 } else { s };
            let y = r.apply(a * a - stage::dropped(a, pf, t.t) + t.c);
            s = if s == one { 1u128 << r.to } else { y };
        }
    } else {
        for r in &p.sq {
            s = r.apply(s * s);
        }
    }
    s
}

/// Whether `p` has a truncated squarer (selects the `TR` loops).
pub(crate) fn truncates(p: &Pipeline) -> bool {
    p.sqt.iter().any(|t| !t.is_exact())
}

#[inline(always)]
pub(crate) fn lobe_loop<const TR: bool>(p: &Pipeline, x: &[u64], n: &[u16], lobe: &mut [u64]) {
    let (one_in, one_mul) = (1u128 << p.f_in, 1u128 << p.f_mul);
    for ((l, &x), &n) in lobe.iter_mut().zip(x).zip(n) {
        *l = lobe1::<TR>(p, one_in, one_mul, x, n) as u64;
    }
}

#[inline(always)]
pub(crate) fn eval_loop<const NL: bool, const COEF: bool, const TR: bool, const VEC: bool>(
    p: &Pipeline,
    io: super::Io<u64, u64>,
) {
    let super::Io {
        x,
        n,
        nl,
        lobe,
        out,
    } = io;
    let (one_in, one_mul) = (1u128 << p.f_in, 1u128 << p.f_mul);
    let nlr = p.nl.map_or(p.mul, |s| s.rq);
    let (crq, table, sat, wrap) = match &p.coef {
        Some(c) => {
            let max = c.out.max_raw() as u128;
            let (sat, wrap) = match c.overflow {
                Overflow::Saturate => (max, u128::MAX),
                Overflow::Wrap => (u128::MAX, max),
            };
            (c.rq, &c.coef.table[..], sat, wrap)
        }
        None => (p.mul, &[][..], 0, 0),
    };
    for i in 0..x.len() {
        // VEC: the lobe is already in place (the vector loop ran first)
        let mut s = if VEC {
            lobe[i] as u128
        } else {
            lobe1::<TR>(p, one_in, one_mul, x[i], n[i])
        };
        lobe[i] = s as u64;
        if NL {
            s = nlr.apply(s * nl[i] as u128);
        }
        if COEF {
            let y = crq.apply(s * table[(n[i] - N_MIN) as usize]);
            s = y.min(sat) & wrap;
        }
        out[i] = s as u64;
    }
}

/// A squarer on 64-bit lanes for the vector wide path: the operand `a ≤ 1.0 ≤ 2^48` split
/// into 32-bit limbs `a1·2^32 + a0`, its exact square (< 2^97) formed from the three limb
/// products (each u32 × u32 → u64: `vpmuludq`) as a `(hi, lo)` pair, then `(p + c) >> s` on
/// the pair (no left shift: [`VecConsts::new`] checks). Half-even needs no tie term on a
/// square (it rounds every square's tie down, like half-down: see the narrow `Rq::square`).
#[derive(Debug, Clone, Copy)]
struct Sq128 {
    /// The rounding constant c, split at 64 bits.
    ch: u64,
    cl: u64,
    /// `s ≥ 64`: the result is `hi >> rh`; else `(lo >> rl) | ((hi << 1) << ll)`.
    big: bool,
    rh: u32,
    rl: u32,
    ll: u32,
}

impl Sq128 {
    fn new(r: &Requant) -> Option<Sq128> {
        if r.l != 0 || r.s >= 128 {
            return None;
        }
        Some(Sq128 {
            ch: (r.c >> 64) as u64,
            cl: r.c as u64,
            big: r.s >= 64,
            rh: r.s.saturating_sub(64),
            rl: r.s.min(63),
            ll: 63 - r.s.min(63),
        })
    }

    fn mode(&self) -> u8 {
        if self.ch | self.cl != 0 {
            RM_ADD
        } else {
            RM_TRUNC
        }
    }

    /// The rounded square of `a` (`a ≤ 2^48`); `RM` as for the narrow `Rq::apply` (a square
    /// has no tie term: any mode but [`RM_TRUNC`] adds the constant).
    #[inline(always)]
    fn square<const RM: u8>(&self, a: u64) -> u64 {
        let (a0, a1) = (a & 0xFFFF_FFFF, a >> 32);
        let p0 = a0 * a0;
        let mid = (a0 * a1) << 1;
        let mut lo = p0.wrapping_add(mid << 32);
        let mut hi = a1 * a1 + (mid >> 32) + (lo < p0) as u64;
        if RM != RM_TRUNC {
            let l1 = lo.wrapping_add(self.cl);
            hi += self.ch + (l1 < lo) as u64;
            lo = l1;
        }
        if self.big {
            hi >> self.rh
        } else {
            (lo >> self.rl) | ((hi << 1) << self.ll)
        }
    }
}

/// The lobe chain's constants for the vector wide path (every value ≤ 1.0 ≤ 2^48 in a u64
/// lane): the multiply on u64 (d·n < 2^59), the squares on limb pairs ([`Sq128`]). `None`
/// when some squarer is truncated or shifts left (those keep the scalar u128 loop).
#[derive(Debug, Clone, Copy)]
pub(crate) struct VecConsts {
    one_in: u64,
    one_mul: u64,
    mul: Rq,
    sq: [Sq128; 4],
    /// The same squares for the IFMA loop.
    sq52: [Sq52; 4],
}

impl VecConsts {
    pub(crate) fn new(p: &Pipeline) -> Option<VecConsts> {
        if truncates(p) || p.f_in > 48 || p.f_mul > 48 || p.sq.iter().any(|r| r.to > 48) {
            return None;
        }
        let mul = Rq::new(&p.mul, (1u128 << p.f_in) * N_MAX as u128)?;
        // every squarer is exact here: half-even rounds like half-down (no tie term)
        let exact = |r: &Requant| Sq128::new(&Requant { e: 0, ..*r });
        let mut sq = [exact(&p.sq[0])?; 4];
        for (q, r) in sq.iter_mut().zip(&p.sq) {
            *q = exact(r)?;
        }
        Some(VecConsts {
            one_in: 1u64 << p.f_in,
            one_mul: 1u64 << p.f_mul,
            mul,
            sq,
            sq52: p.sq.map(|r| Sq52::new(r.s, r.c)),
        })
    }

    /// Whether the multiply shifts left.
    pub(crate) fn left_shifts(&self) -> bool {
        self.mul.l != 0
    }

    /// The rounding terms any stage needs ([`RM_TRUNC`], [`RM_ADD`] or [`RM_TIE`](super::narrow::RM_TIE)).
    pub(crate) fn mode(&self) -> u8 {
        self.sq
            .iter()
            .map(Sq128::mode)
            .fold(self.mul.mode(), u8::max)
    }

    #[inline(always)]
    fn lobe<const LS: bool, const RM: u8>(&self, x: u64, n: u16) -> u64 {
        let d = self.one_in - x;
        let m = self.mul.apply::<LS, RM>(d * n as u64);
        let mut s = self.one_mul.saturating_sub(m);
        for q in &self.sq {
            s = q.square::<RM>(s);
        }
        s
    }
}

/// A square for the IFMA loop: `a² + c` (`a ≤ 2^48`, so `a < 2^52`) as `hi·2^52 + lo` with
/// `lo = lo52(a·a) + cl` and `hi = hi52(a·a) + ch` (`vpmadd52luq/huq`, the constant
/// `c = ch·2^52 + cl` in their accumulators), then `((hi << l1) + (lo >> r1)) >> r2`: for
/// s ≤ 52, `l1 = 52 − s, r1 = s, r2 = 0` (`hi·2^52` is a multiple of 2^s); else
/// `l1 = 0, r1 = 52, r2 = s − 52` (nested floor division). The result is at most the
/// output's 1.0 (+1 from the rounding), so nothing overflows.
#[derive(Debug, Clone, Copy)]
struct Sq52 {
    ch: u64,
    cl: u64,
    l1: u64,
    r1: u64,
    r2: u64,
}

impl Sq52 {
    fn new(s: u32, c: u128) -> Sq52 {
        let (l1, r1, r2) = if s <= 52 {
            (52 - s, s, 0)
        } else {
            (0, 52, s - 52)
        };
        Sq52 {
            ch: (c >> 52) as u64,
            cl: (c & ((1 << 52) - 1)) as u64,
            l1: l1 as u64,
            r1: r1 as u64,
            r2: r2 as u64,
        }
    }
}

/// The vector wide lobe on AVX-512 IFMA: 8 lanes of u64 per step, the multiply `d·n`
/// (< 2^58) from two 32-bit limb products, the squares from two 52-bit multiply-adds each
/// ([`Sq52`]); the tail of fewer than 8 samples on [`VecConsts::lobe`].
#[cfg(target_arch = "x86_64")]
pub(crate) mod ifma {
    use super::super::narrow::{RM_ADD, RM_TIE, RM_TRUNC};
    use super::VecConsts;
    use std::arch::x86_64::*;

    /// The lobe of every sample.
    ///
    /// # Safety
    /// The CPU must have AVX-512 F, BW, DQ, VL and IFMA ([`super::super::Isa::Avx512Ifma`]).
    pub(crate) unsafe fn lobe_loop(k: &VecConsts, x: &[u64], n: &[u16], lobe: &mut [u64]) {
        let big = k.sq52.iter().any(|q| q.r2 != 0);
        // SAFETY: the caller guarantees the features
        unsafe {
            match (k.left_shifts(), k.mode(), big) {
                (false, RM_TRUNC, false) => run::<false, RM_TRUNC, false>(k, x, n, lobe),
                (false, RM_ADD, false) => run::<false, RM_ADD, false>(k, x, n, lobe),
                (false, _, false) => run::<false, RM_TIE, false>(k, x, n, lobe),
                _ => run::<true, RM_TIE, true>(k, x, n, lobe),
            }
        }
    }

    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl,avx512ifma")]
    fn run<const LS: bool, const RM: u8, const BIG: bool>(
        k: &VecConsts,
        x: &[u64],
        n: &[u16],
        lobe: &mut [u64],
    ) {
        let len = lobe.len();
        let (x, n) = (&x[..len], &n[..len]);
        let b = |v: u64| _mm512_set1_epi64(v as i64);
        let (one_in, one_mul) = (b(k.one_in), b(k.one_mul));
        let r = k.mul;
        let (ml, ms, mc, mm, mk) = (b(r.l as u64), b(r.s as u64), b(r.c), b(r.m), b(r.k));
        let sq = k
            .sq52
            .map(|q| (b(q.ch), b(q.cl), b(q.l1), b(q.r1), b(q.r2)));
        let full = len / 8 * 8;
        for i in (0..full).step_by(8) {
            // SAFETY: i + 8 ≤ len for all three slices
            let (xv, nv) = unsafe {
                (
                    _mm512_loadu_si512(x.as_ptr().add(i).cast()),
                    _mm512_cvtepu16_epi64(_mm_loadu_si128(n.as_ptr().add(i).cast())),
                )
            };
            let d = _mm512_sub_epi64(one_in, xv);
            // d·n = d0·n + (d1·n) << 32 (d1 < 2^17, n < 2^11)
            let p = _mm512_add_epi64(
                _mm512_mul_epu32(d, nv),
                _mm512_slli_epi64::<32>(_mm512_mul_epu32(_mm512_srli_epi64::<32>(d), nv)),
            );
            let p = if LS { _mm512_sllv_epi64(p, ml) } else { p };
            let m = match RM {
                RM_TRUNC => _mm512_srlv_epi64(p, ms),
                RM_ADD => _mm512_srlv_epi64(_mm512_add_epi64(p, mc), ms),
                _ => {
                    let u = _mm512_add_epi64(p, mc);
                    let t = _mm512_testn_epi64_mask(u, mm);
                    let q = _mm512_srlv_epi64(u, ms);
                    _mm512_mask_and_epi64(q, t, q, mk)
                }
            };
            // saturating 1.0 − m
            let mut s = _mm512_sub_epi64(_mm512_max_epu64(one_mul, m), m);
            for &(ch, cl, l1, r1, r2) in &sq {
                let lo = _mm512_madd52lo_epu64(cl, s, s);
                let hi = _mm512_madd52hi_epu64(ch, s, s);
                let v = _mm512_add_epi64(_mm512_sllv_epi64(hi, l1), _mm512_srlv_epi64(lo, r1));
                s = if BIG { _mm512_srlv_epi64(v, r2) } else { v };
            }
            // SAFETY: i + 8 ≤ len
            unsafe { _mm512_storeu_si512(lobe.as_mut_ptr().add(i).cast(), s) };
        }
        for i in full..len {
            lobe[i] = match (LS, RM) {
                (false, RM_TRUNC) => k.lobe::<false, RM_TRUNC>(x[i], n[i]),
                (false, RM_ADD) => k.lobe::<false, RM_ADD>(x[i], n[i]),
                _ => k.lobe::<true, RM_TIE>(x[i], n[i]),
            };
        }
    }
}

/// The lobe of every sample on the vector wide path.
#[inline(always)]
pub(crate) fn vec_lobe_loop<const LS: bool, const RM: u8>(
    k: &VecConsts,
    x: &[u64],
    n: &[u16],
    lobe: &mut [u64],
) {
    let k = *k;
    let len = lobe.len();
    let (x, n) = (&x[..len], &n[..len]);
    for i in 0..len {
        lobe[i] = k.lobe::<LS, RM>(x[i], n[i]);
    }
}

/// One rounded product `rq(a·b)` on u64 limbs for the vector wide path's stages after the
/// lobe (N·L, coefficient): `a < 2^49` (a value ≤ 1.0 of at most 48 fraction bits), `b < 2^64`;
/// the exact product (< 2^113) as a `(hi, lo)` pair from four 32-bit limb products, then
/// `(p + c + bit_s(p)·e) >> s` on the pair, exactly `Requant::apply` (which [`MulRq::new`]
/// checks has no left shift).
#[derive(Debug, Clone, Copy, Default)]
struct MulRq {
    ch: u64,
    cl: u64,
    /// The tie term's factor (1 for half-even).
    e: u64,
    /// `s ≥ 64`.
    big: bool,
    /// `s` mod 64 (s < 128).
    s: u32,
}

impl MulRq {
    fn new(r: &Requant) -> Option<MulRq> {
        (r.l == 0 && r.s < 128 && r.e <= 1).then_some(MulRq {
            ch: (r.c >> 64) as u64,
            cl: r.c as u64,
            e: r.e as u64,
            big: r.s >= 64,
            s: r.s % 64,
        })
    }

    /// `rq(a·b)` as `(hi, lo)` (the result is `hi·2^64 + lo`).
    #[inline(always)]
    fn apply(&self, a: u64, b: u64) -> (u64, u64) {
        const M: u64 = 0xFFFF_FFFF;
        let (a0, a1, b0, b1) = (a & M, a >> 32, b & M, b >> 32);
        let (p01, p10) = (a0 * b1, a1 * b0);
        // a1 < 2^17: p10 and a1·b1 are below 2^49
        let mid = p01.wrapping_add(p10);
        let mc = (mid < p01) as u64;
        let p00 = a0 * b0;
        let lo = p00.wrapping_add(mid << 32);
        let hi = a1 * b1 + (mid >> 32) + (mc << 32) + (lo < p00) as u64;
        // the kept LSB (bit s of p) for the tie term
        let bit = if self.big {
            (hi >> self.s) & 1
        } else {
            (lo >> self.s) & 1
        };
        let add = self.cl.wrapping_add(bit * self.e);
        let ca = (add < self.cl) as u64;
        let lo2 = lo.wrapping_add(add);
        let hi = hi + self.ch + ca + (lo2 < lo) as u64;
        if self.big {
            (0, hi >> self.s)
        } else {
            // s = 0: (hi << 1) << 63 is 0 in u64, as it must be
            (hi >> self.s, (lo2 >> self.s) | ((hi << 1) << (63 - self.s)))
        }
    }
}

/// The stages after the lobe (N·L, coefficient) on u64 limbs for the vector wide path
/// ([`MulRq`]); `None` when a stage does not fit it (an N·L product wider than 48 fraction
/// bits, a coefficient of 64 bits or more, a left shift).
#[derive(Debug, Clone)]
pub(crate) struct PostConsts {
    nl: Option<MulRq>,
    coef: Option<MulRq>,
    /// The coefficient per n (index n − 16), raw.
    table: Vec<u64>,
    /// Saturate: the output's largest raw value (u64::MAX when it wraps).
    sat: u64,
    /// Wrap: the output's raw mask (u64::MAX when it saturates).
    wrap: u64,
    /// Whether the coefficient's product saturates (else it wraps).
    saturate: bool,
    /// A coefficient stage whose every coefficient is below 2^52 ([`PostConsts::coef_fits_52`]).
    fits52: bool,
}

impl PostConsts {
    pub(crate) fn new(p: &Pipeline) -> Option<PostConsts> {
        if p.lobe_format().frac > 48 {
            return None;
        }
        let nl = match &p.nl {
            Some(s) if s.frac > 48 || s.input_frac > 63 => return None,
            Some(s) => Some(MulRq::new(&s.rq)?),
            None => None,
        };
        let saturate = p
            .coef
            .as_ref()
            .is_some_and(|c| c.overflow == Overflow::Saturate);
        let (coef, table, sat, wrap) = match &p.coef {
            Some(c) => {
                let max = c.out.max_raw() as u128;
                if max > u64::MAX as u128 || c.coef.table.iter().any(|&v| v > u64::MAX as u128) {
                    return None;
                }
                let table = c.coef.table.iter().map(|&v| v as u64).collect();
                let (sat, wrap) = match c.overflow {
                    Overflow::Saturate => (max as u64, u64::MAX),
                    Overflow::Wrap => (u64::MAX, max as u64),
                };
                (Some(MulRq::new(&c.rq)?), table, sat, wrap)
            }
            None => (None, vec![], u64::MAX, u64::MAX),
        };
        let fits52 = coef.is_some() && table.iter().all(|&c| c < 1 << 52);
        Some(PostConsts {
            nl,
            coef,
            table,
            sat,
            wrap,
            saturate,
            fits52,
        })
    }

    /// Whether there is a coefficient stage and every coefficient is below 2^52, so that its
    /// product with a lobe (< 2^49) can run on IFMA's 52-bit multiplies.
    pub(crate) fn coef_fits_52(&self) -> bool {
        self.fits52
    }

    /// The output of one sample from its lobe (`nl` and `n` as the stages need them).
    #[inline(always)]
    fn out1<const NL: bool, const COEF: bool>(&self, lobe: u64, nl: u64, n: u16) -> u64 {
        let mut s = lobe;
        if NL {
            // N·L ≤ 1.0: the product's high part is 0
            s = self.nl.unwrap_or_default().apply(s, nl).1;
        }
        if COEF {
            let c = self.table[(n - N_MIN) as usize];
            let (hi, lo) = self.coef.unwrap_or_default().apply(s, c);
            // saturate: min(y, sat) on the pair; wrap: the low bits of y
            s = if self.saturate && hi != 0 {
                self.sat
            } else {
                lo.min(self.sat)
            } & self.wrap;
        }
        s
    }
}

/// The output of every sample whose lobe is already in `io.lobe` (the vector wide lobe ran
/// first), the stages after it on [`MulRq`]: the same values as [`eval_loop`].
#[inline(always)]
pub(crate) fn post_loop<const NL: bool, const COEF: bool>(k: &PostConsts, io: super::Io<u64, u64>) {
    let super::Io {
        n, nl, lobe, out, ..
    } = io;
    let len = out.len();
    let (lobe, n) = (&lobe[..len], &n[..len]);
    let nlv = if NL { &nl[..len] } else { &[][..] };
    for i in 0..len {
        out[i] = k.out1::<NL, COEF>(lobe[i], if NL { nlv[i] } else { 0 }, n[i]);
    }
}

/// [`post_loop`] on AVX-512: 8 lanes of u64 per step, the product from four 32-bit limb
/// products, the shift by any `s < 128` without a branch (variable shifts by 64 or more give
/// 0: `lo >> s | hi << (64 − s) | hi >> (s − 64)`, the counts as u64); the tail of fewer than
/// 8 samples on [`MulRq::apply`].
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    use super::{MulRq, PostConsts};
    use crate::datapath::{N_MAX, N_MIN};
    use std::arch::x86_64::*;

    /// The constants of one [`MulRq`] as vectors.
    #[derive(Clone, Copy)]
    struct V {
        ch: __m512i,
        cl: __m512i,
        e: __m512i,
        s: __m512i,
        s64: __m512i,
        l64: __m512i,
    }

    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
    fn consts(r: &MulRq) -> V {
        let s = r.s as u64 + if r.big { 64 } else { 0 };
        let b = |v: u64| _mm512_set1_epi64(v as i64);
        V {
            ch: b(r.ch),
            cl: b(r.cl),
            e: b(r.e),
            s: b(s),
            s64: b(s.wrapping_sub(64)),
            l64: b(64u64.wrapping_sub(s)),
        }
    }

    /// `rq(a·b)` per lane as `(hi, lo)` (`a < 2^49`, any `b`).
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
    fn apply(v: &V, a: __m512i, b: __m512i) -> (__m512i, __m512i) {
        let (a1, b1) = (_mm512_srli_epi64::<32>(a), _mm512_srli_epi64::<32>(b));
        let p00 = _mm512_mul_epu32(a, b);
        let p01 = _mm512_mul_epu32(a, b1);
        let p10 = _mm512_mul_epu32(a1, b);
        let p11 = _mm512_mul_epu32(a1, b1);
        let mid = _mm512_add_epi64(p01, p10);
        let mc = _mm512_cmplt_epu64_mask(mid, p01);
        let lo = _mm512_add_epi64(p00, _mm512_slli_epi64::<32>(mid));
        let cl = _mm512_cmplt_epu64_mask(lo, p00);
        let one = _mm512_set1_epi64(1);
        let mut hi = _mm512_add_epi64(p11, _mm512_srli_epi64::<32>(mid));
        hi = _mm512_mask_add_epi64(hi, mc, hi, _mm512_set1_epi64(1 << 32));
        hi = _mm512_mask_add_epi64(hi, cl, hi, one);
        round(v, hi, lo)
    }

    /// [`apply`] for `a < 2^49` and `b < 2^52` on IFMA: the product (< 2^101) from its two
    /// 52-bit halves, `lo = l | h << 52` and `hi = h >> 12`.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl,avx512ifma")]
    fn apply52(v: &V, a: __m512i, b: __m512i) -> (__m512i, __m512i) {
        let z = _mm512_setzero_si512();
        let l = _mm512_madd52lo_epu64(z, a, b);
        let h = _mm512_madd52hi_epu64(z, a, b);
        let lo = _mm512_or_si512(l, _mm512_slli_epi64::<52>(h));
        round(v, _mm512_srli_epi64::<12>(h), lo)
    }

    /// `(p + c + bit_s(p)·e) >> s` of the product `p = hi·2^64 + lo`, as `(hi, lo)`.
    #[inline]
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
    fn round(v: &V, hi: __m512i, lo: __m512i) -> (__m512i, __m512i) {
        let one = _mm512_set1_epi64(1);
        let mut hi = hi;
        // the kept LSB, bit s of (hi, lo)
        let bit = _mm512_and_si512(
            _mm512_or_si512(_mm512_srlv_epi64(lo, v.s), _mm512_srlv_epi64(hi, v.s64)),
            one,
        );
        let add = _mm512_add_epi64(v.cl, _mm512_mullo_epi64(bit, v.e));
        let ca = _mm512_cmplt_epu64_mask(add, v.cl);
        let lo2 = _mm512_add_epi64(lo, add);
        let cb = _mm512_cmplt_epu64_mask(lo2, lo);
        hi = _mm512_add_epi64(hi, v.ch);
        hi = _mm512_mask_add_epi64(hi, ca, hi, one);
        hi = _mm512_mask_add_epi64(hi, cb, hi, one);
        let rlo = _mm512_or_si512(
            _mm512_or_si512(_mm512_srlv_epi64(lo2, v.s), _mm512_sllv_epi64(hi, v.l64)),
            _mm512_srlv_epi64(hi, v.s64),
        );
        (_mm512_srlv_epi64(hi, v.s), rlo)
    }

    /// The output of every sample whose lobe is in `io.lobe`.
    ///
    /// # Safety
    /// The CPU must have AVX-512 F, BW, DQ and VL.
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl")]
    pub(crate) unsafe fn post_loop<const NL: bool, const COEF: bool>(
        k: &PostConsts,
        io: super::super::Io<u64, u64>,
    ) {
        // SAFETY: the caller guarantees the features
        unsafe { body::<NL, COEF, false>(k, io) }
    }

    /// [`post_loop`] with the coefficient product on IFMA ([`apply52`]), for a coefficient
    /// table below 2^52 ([`PostConsts::coef_fits_52`]).
    ///
    /// # Safety
    /// The CPU must have AVX-512 F, BW, DQ, VL and IFMA, and the table must fit.
    #[target_feature(enable = "avx2,avx512f,avx512bw,avx512dq,avx512vl,avx512ifma")]
    pub(crate) unsafe fn post_loop52<const NL: bool, const COEF: bool>(
        k: &PostConsts,
        io: super::super::Io<u64, u64>,
    ) {
        debug_assert!(k.coef_fits_52());
        // SAFETY: the caller guarantees the features
        unsafe { body::<NL, COEF, true>(k, io) }
    }

    /// The loop of [`post_loop`] and [`post_loop52`] (inlined into each).
    ///
    /// # Safety
    /// As [`post_loop`]; with `C52` as [`post_loop52`].
    #[inline(always)]
    unsafe fn body<const NL: bool, const COEF: bool, const C52: bool>(
        k: &PostConsts,
        io: super::super::Io<u64, u64>,
    ) {
        let super::super::Io {
            n, nl, lobe, out, ..
        } = io;
        let len = out.len();
        let (lobe, n) = (&lobe[..len], &n[..len]);
        let nlv = if NL { &nl[..len] } else { &[][..] };
        let (nlr, crq) = (k.nl.unwrap_or_default(), k.coef.unwrap_or_default());
        let (vn, vc) = (consts(&nlr), consts(&crq));
        let (sat, wrap) = (
            _mm512_set1_epi64(k.sat as i64),
            _mm512_set1_epi64(k.wrap as i64),
        );
        let n0 = _mm512_set1_epi64(N_MIN as i64);
        // the gathers below index the table by n − N_MIN unchecked (min and max in one
        // branch-free pass, which vectorizes)
        let (mut lo_n, mut hi_n) = (u16::MAX, 0);
        for &v in n {
            lo_n = lo_n.min(v);
            hi_n = hi_n.max(v);
        }
        assert!(
            !COEF || len == 0 || (N_MIN <= lo_n && hi_n <= N_MAX),
            "n outside 16..=1024"
        );
        // one n for every sample (a sweep's row): the coefficient broadcast, not gathered
        let one_n = (COEF && len > 0 && lo_n == hi_n)
            .then(|| _mm512_set1_epi64(k.table[(lo_n - N_MIN) as usize] as i64));
        let full = len / 8 * 8;
        for i in (0..full).step_by(8) {
            // SAFETY: i + 8 ≤ len for every slice read and written
            unsafe {
                let mut s = _mm512_loadu_si512(lobe.as_ptr().add(i).cast());
                if NL {
                    let w = _mm512_loadu_si512(nlv.as_ptr().add(i).cast());
                    s = apply(&vn, s, w).1;
                }
                if COEF {
                    let c = match one_n {
                        Some(c) => c,
                        None => {
                            let nv =
                                _mm512_cvtepu16_epi64(_mm_loadu_si128(n.as_ptr().add(i).cast()));
                            let idx = _mm512_sub_epi64(nv, n0);
                            // n in N_MIN..=N_MAX: idx indexes the table
                            _mm512_i64gather_epi64::<8>(idx, k.table.as_ptr().cast())
                        }
                    };
                    let (hi, lo) = if C52 {
                        apply52(&vc, s, c)
                    } else {
                        apply(&vc, s, c)
                    };
                    let mut y = _mm512_min_epu64(lo, sat);
                    if k.saturate {
                        let over = _mm512_test_epi64_mask(hi, hi);
                        y = _mm512_mask_mov_epi64(y, over, sat);
                    }
                    s = _mm512_and_si512(y, wrap);
                }
                _mm512_storeu_si512(out.as_mut_ptr().add(i).cast(), s);
            }
        }
        for i in full..len {
            out[i] = k.out1::<NL, COEF>(lobe[i], if NL { nlv[i] } else { 0 }, n[i]);
        }
    }
}
