//! The wide path: any width up to 48 fraction bits, on `u128` (1.0 = 2^48 and its square do
//! not fit `u64`). Scalar, but with the stages fixed per call (no per-sample config branch).

use crate::datapath::{stage, Pipeline, N_MIN};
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
pub(crate) fn eval_loop<const NL: bool, const COEF: bool, const TR: bool>(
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
        let mut s = lobe1::<TR>(p, one_in, one_mul, x[i], n[i]);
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
