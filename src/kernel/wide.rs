//! The wide path: any width up to 48 fraction bits (1.0 = 2^48 and its square do not fit
//! `u64`). The lobe chain runs on 64-bit lanes with exact 128-bit squares from 32-bit limbs
//! ([`VecConsts`], vectorized like the narrow path); truncated or widening squarers and the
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
