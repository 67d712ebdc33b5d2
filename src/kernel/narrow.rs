//! The narrow path: every fraction width ≤ 31, so every value (≤ 1.0 = 2^31) is stored in a
//! `u32` and every product (u32 × u32) fits a `u64`. This is the shape that vectorizes on
//! AVX2 (`vpmuludq`) and AVX-512; the loops here are compiled once per ISA by
//! [`super::dispatch`].

use crate::datapath::{CoefForm, Pipeline, Requant, N_MAX};
use crate::format::Overflow;

/// A [`Requant`] on `u64`, its constants checked to fit. Truncation is `p' >> s` and the
/// other non-tie modes `(p' + c) >> s` (`p' = p << l`); half-even is rounded half up and
/// then, at an exact tie (the low `s` bits of `u = p' + c + 1` all zero), the odd result made
/// even: `(u >> s) & !1` — the contract's `(p' + c + ((p' >> s) & 1)) >> s` in four lane
/// operations (add, shift, mask test, masked and) instead of five with two shifts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rq {
    pub(super) l: u32,
    pub(super) s: u32,
    /// `c`, plus 1 for half-even (then `c + 1` = 2^(s−1)).
    pub(super) c: u64,
    /// 2^s − 1 for half-even (the bits that are all zero at a tie after adding `c`), else 0.
    pub(super) m: u64,
    /// `!1` for half-even (clear the LSB at a tie), else `!0`.
    pub(super) k: u64,
}

impl Rq {
    /// `r` on u64, if every product up to `pmax` stays below 2^64 after the shift and the
    /// rounding constant.
    pub(super) fn new(r: &Requant, pmax: u128) -> Option<Rq> {
        if r.l >= 64 || r.s >= 64 || pmax.leading_zeros() <= r.l {
            return None;
        }
        let top = (pmax << r.l) + r.c + r.e;
        let tie = r.e != 0;
        (top <= u64::MAX as u128).then_some(Rq {
            l: r.l,
            s: r.s,
            c: (r.c + r.e) as u64,
            m: if tie { (1u64 << r.s) - 1 } else { 0 },
            k: if tie { !1 } else { !0 },
        })
    }

    /// `r` applied to exact squares only (`p = a²`, up to `pmax`). A square never rounds
    /// half-even differently from half-down: a tie `a² = q·2^s + 2^(s−1)` needs
    /// `a = 2^((s−1)/2)·b` with `b` odd, and then `q = (b² − 1)/2`, a multiple of 4
    /// (`b² ≡ 1 mod 8`), is even — so half-even rounds every square's tie down, like
    /// half-down, and the tie term is dropped (`c` = 2^(s−1) − 1 is half-even's already).
    pub(super) fn square(r: &Requant, pmax: u128) -> Option<Rq> {
        Rq::new(&Requant { e: 0, ..*r }, pmax)
    }

    /// Apply. `LS`: whether any stage of the chain shifts left (else `l` is known to be 0);
    /// `RM`: which rounding terms the stage may have ([`RM_TRUNC`]: none, [`RM_ADD`]: only
    /// the constant, [`RM_TIE`] or [`RM_TSQ`]: also half-even's tie). Both are fixed per call.
    #[inline(always)]
    pub(super) fn apply<const LS: bool, const RM: u8>(self, p: u64) -> u64 {
        let p = if LS { p << self.l } else { p };
        match RM {
            RM_TRUNC => p >> self.s,
            RM_ADD => (p + self.c) >> self.s,
            _ => {
                let u = p + self.c;
                let r = u >> self.s;
                r & if u & self.m == 0 { self.k } else { !0 }
            }
        }
    }

    /// The rounding terms this requantization needs.
    pub(super) fn mode(&self) -> u8 {
        if self.k != !0 {
            RM_TIE
        } else if self.c != 0 {
            RM_ADD
        } else {
            RM_TRUNC
        }
    }
}

/// A lane type for loads and stores: values are valid codes, so narrowing is lossless.
pub(crate) trait Lane: Copy {
    fn lo32(self) -> u32;
    fn from64(v: u64) -> Self;
}

impl Lane for u32 {
    #[inline(always)]
    fn lo32(self) -> u32 {
        self
    }
    #[inline(always)]
    fn from64(v: u64) -> u32 {
        v as u32
    }
}

impl Lane for u64 {
    #[inline(always)]
    fn lo32(self) -> u32 {
        self as u32
    }
    #[inline(always)]
    fn from64(v: u64) -> u64 {
        v
    }
}

/// Rounding terms of a chain: none (every stage truncates or is exact).
pub(crate) const RM_TRUNC: u8 = 0;
/// Only the added constant (ceil, half-up, half-down somewhere).
pub(crate) const RM_ADD: u8 = 1;
/// The constant and the half-even tie bit.
pub(crate) const RM_TIE: u8 = 2;

/// Everything of [`RM_TIE`], and some squarer is truncated ([`Tq`]).
pub(crate) const RM_TSQ: u8 = 3;

/// A truncated squarer on u64: `a² − D_t(a) + c` before the rounding, row by row (row `j`:
/// the diagonal bit `diag[j]` and the pairs `(a & mask[j]) << (j + 1)`, both times `a_j`),
/// 1.0 kept exact.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tq {
    rows: u32,
    c: u64,
    one: u32,
    one_out: u32,
    diag: [u64; 32],
    mask: [u32; 32],
}

impl Tq {
    fn new(p: u32, f: u32, t: u32, c: u128) -> Tq {
        let rows = p.min(t);
        let (mut diag, mut mask) = ([0u64; 32], [0u32; 32]);
        for j in 0..rows {
            diag[j as usize] = if 2 * j < t { 1u64 << (2 * j) } else { 0 };
            mask[j as usize] = (1u32 << j.min(t - 1 - j)) - 1;
        }
        Tq {
            rows,
            c: c as u64,
            one: 1u32 << p,
            one_out: 1u32 << f,
            diag,
            mask,
        }
    }

    /// The value rounded in place of `a²` (`a < 1.0`).
    #[inline(always)]
    fn pre(&self, a: u32) -> u64 {
        let mut d = 0u64;
        for j in 0..self.rows as usize {
            let aj = ((a >> j) & 1) as u64;
            d += aj * (self.diag[j] + (((a & self.mask[j]) as u64) << (j + 1)));
        }
        a as u64 * a as u64 - d + self.c
    }
}

/// How the coefficient is formed in the narrow eval loop.
pub(crate) const COEF_NONE: u8 = 0;
/// `c(n) = a·n + b`.
pub(crate) const COEF_LINEAR: u8 = 1;
/// `c(n) = table[n]`.
pub(crate) const COEF_TABLE: u8 = 2;

/// The lobe chain's constants (sub, mul, clamp, sq1..sq4).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LobeConsts {
    one_in: u32,
    mul: Rq,
    one_mul: u64,
    sq: [Rq; 4],
    /// The truncated squarers (all `rows = 0, c = 0` when none is).
    tq: [Tq; 4],
    truncated: bool,
}

impl LobeConsts {
    /// The narrow lobe constants of `p`, if its lobe chain fits.
    pub(crate) fn new(p: &Pipeline) -> Option<LobeConsts> {
        let mut fracs = vec![p.f_in, p.f_mul];
        fracs.extend(p.sq.iter().map(|r| r.to));
        if fracs.iter().any(|&f| f > 31) {
            return None;
        }
        let mul = Rq::new(&p.mul, (1u128 << p.f_in) * N_MAX as u128)?;
        let mut prev = p.f_mul;
        let mut sq = [mul; 4];
        for (k, r) in p.sq.iter().enumerate() {
            let pmax = 1u128 << (2 * prev);
            sq[k] = if p.sqt[k].is_exact() {
                Rq::square(r, pmax)?
            } else {
                Rq::new(r, pmax)?
            };
            prev = r.to;
        }
        let mut prev = p.f_mul;
        let tq = std::array::from_fn(|k| {
            let (r, t) = (p.sq[k], p.sqt[k]);
            let q = Tq::new(prev, r.to, t.t, t.c);
            prev = r.to;
            q
        });
        Some(LobeConsts {
            one_in: 1u32 << p.f_in,
            mul,
            one_mul: 1u64 << p.f_mul,
            sq,
            tq,
            truncated: p.sqt.iter().any(|t| !t.is_exact()),
        })
    }

    /// Whether any stage of the chain shifts left (widens).
    pub(crate) fn left_shifts(&self) -> bool {
        self.mul.l != 0 || self.sq.iter().any(|r| r.l != 0)
    }

    /// The rounding terms any stage of the chain needs.
    pub(crate) fn mode(&self) -> u8 {
        if self.truncated {
            return RM_TSQ;
        }
        self.sq.iter().map(Rq::mode).fold(self.mul.mode(), u8::max)
    }

    /// One sample's lobe (sq4); `x ≤ 1.0`, `n` in 16..=1024.
    #[inline(always)]
    pub(crate) fn lobe<const LS: bool, const RM: u8>(&self, x: u32, n: u16) -> u32 {
        let d = self.one_in.wrapping_sub(x) as u64;
        let m = self.mul.apply::<LS, RM>(d * n as u64);
        let mut s = self.one_mul.saturating_sub(m) as u32;
        if RM == RM_TSQ {
            for (r, q) in self.sq.iter().zip(&self.tq) {
                let a = if s == q.one { 0 } else { s };
                let y = r.apply::<LS, RM>(q.pre(a)) as u32;
                s = if s == q.one { q.one_out } else { y };
            }
        } else if RM == RM_TRUNC {
            for r in self.sq {
                s = r.apply::<LS, RM_TRUNC>(s as u64 * s as u64) as u32;
            }
        } else {
            // exact squares have no tie term (`Rq::square`): at most the constant
            for r in self.sq {
                s = r.apply::<LS, RM_ADD>(s as u64 * s as u64) as u32;
            }
        }
        s
    }
}

/// The constants of the stages after the lobe (nl, coef), when they fit.
#[derive(Debug, Clone)]
pub(crate) struct EvalConsts {
    pub(crate) nl: Option<Rq>,
    pub(crate) coef: Option<CoefConsts>,
    /// The largest output value (to decide whether `u32` outputs are possible).
    pub(crate) out_max: u64,
}

#[derive(Debug, Clone)]
pub(crate) struct CoefConsts {
    pub(crate) form: u8,
    rq: Rq,
    a: u32,
    b: u32,
    /// c(n) indexed by n itself (entries outside 16..=1024 are 0); 2048 entries so that
    /// `n & 2047` is a provably in-bounds index.
    table: Box<[u32; 2048]>,
    sat_max: u64,
    wrap_mask: u64,
}

impl EvalConsts {
    pub(crate) fn new(p: &Pipeline) -> Option<EvalConsts> {
        let mut prev = p.sq[3].to;
        let nl = match &p.nl {
            None => None,
            Some(s) => {
                if s.input_frac > 31 || s.frac > 31 {
                    return None;
                }
                let r = Rq::new(&s.rq, 1u128 << (prev + s.input_frac))?;
                prev = s.frac;
                Some(r)
            }
        };
        let mut out_max = 1u64 << prev;
        let coef = match &p.coef {
            None => None,
            Some(c) => {
                let cmax = *c.coef.table.iter().max().unwrap();
                if cmax > u32::MAX as u128 {
                    return None;
                }
                let rq = Rq::new(&c.rq, (1u128 << prev) * cmax)?;
                let max = c.out.max_raw() as u64;
                out_max = max;
                let (form, a, b) = match c.coef.form {
                    CoefForm::Linear { a, b } if a <= u32::MAX as u128 && b <= u32::MAX as u128 => {
                        (COEF_LINEAR, a as u32, b as u32)
                    }
                    _ => (COEF_TABLE, 0, 0),
                };
                let mut table = Box::new([0u32; 2048]);
                for (i, &v) in c.coef.table.iter().enumerate() {
                    table[i + 16] = v as u32;
                }
                let (sat_max, wrap_mask) = match c.overflow {
                    Overflow::Saturate => (max, u64::MAX),
                    Overflow::Wrap => (u64::MAX, max),
                };
                Some(CoefConsts {
                    form,
                    rq,
                    a,
                    b,
                    table,
                    sat_max,
                    wrap_mask,
                })
            }
        };
        Some(EvalConsts { nl, coef, out_max })
    }
}

/// The lobe of every sample (the slices have equal length).
#[inline(always)]
pub(crate) fn lobe_loop<X: Lane, L: Lane, const LS: bool, const RM: u8>(
    k: &LobeConsts,
    x: &[X],
    n: &[u16],
    lobe: &mut [L],
) {
    let k = *k;
    for ((l, &x), &n) in lobe.iter_mut().zip(x).zip(n) {
        *l = L::from64(k.lobe::<LS, RM>(x.lo32(), n) as u64);
    }
}

/// Lobe and output of every sample; `NL` and `COEF` are the stages that exist, fixed per
/// call so that nothing per sample depends on the config.
#[inline(always)]
pub(crate) fn eval_loop<
    X: Lane,
    O: Lane,
    const NL: bool,
    const COEF: u8,
    const LS: bool,
    const RM: u8,
>(
    k: &LobeConsts,
    e: &EvalConsts,
    io: super::Io<X, O>,
) {
    let super::Io {
        x,
        n,
        nl,
        lobe,
        out,
    } = io;
    let k = *k;
    let nlr = e.nl.unwrap_or(k.mul);
    let (crq, a, b, sat, wrap, table) = match &e.coef {
        Some(c) => (c.rq, c.a, c.b, c.sat_max, c.wrap_mask, &*c.table),
        None => (k.mul, 0, 0, 0, 0, &[0u32; 2048]),
    };
    let len = x.len();
    let (x, n, lobe, out) = (&x[..len], &n[..len], &mut lobe[..len], &mut out[..len]);
    let nl = if NL { &nl[..len] } else { &nl[..0] };
    for i in 0..len {
        let l = k.lobe::<LS, RM>(x[i].lo32(), n[i]);
        lobe[i] = O::from64(l as u64);
        let mut s = l as u64;
        if NL {
            s = nlr.apply::<true, RM_TIE>(s * nl[i].lo32() as u64);
        }
        if COEF != COEF_NONE {
            let c = if COEF == COEF_LINEAR {
                a as u64 * n[i] as u64 + b as u64
            } else {
                table[n[i] as usize & 2047] as u64
            };
            let y = crq.apply::<true, RM_TIE>((s as u32 as u64) * (c as u32 as u64));
            s = y.min(sat) & wrap;
        }
        out[i] = O::from64(s);
    }
}
