//! The wide path: any width up to 48 fraction bits (1.0 = 2^48 and its square do not fit
//! `u64`). The lobe chain runs on 64-bit lanes with exact squares from two 52-bit
//! multiply-adds on AVX-512 IFMA ([`ifma`]) or from 32-bit limbs elsewhere ([`VecConsts`],
//! vectorized like the narrow path); truncated or widening squarers and the
//! stages after the lobe (N·L, coefficient) run on scalar `u128`, with the stages fixed per
//! call (no per-sample config branch).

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
