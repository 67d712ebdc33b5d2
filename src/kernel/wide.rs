//! The wide path: any width up to 48 fraction bits, on `u128` (1.0 = 2^48 and its square do
//! not fit `u64`). Scalar, but with the stages fixed per call (no per-sample config branch).

use crate::datapath::{Pipeline, N_MIN};
use crate::format::Overflow;

/// One sample's lobe on u128.
#[inline(always)]
fn lobe1(p: &Pipeline, one_in: u128, one_mul: u128, x: u64, n: u16) -> u128 {
    let d = one_in - x as u128;
    let m = p.mul.apply(d * n as u128);
    let mut s = one_mul.saturating_sub(m);
    for r in &p.sq {
        s = r.apply(s * s);
    }
    s
}

#[inline(always)]
pub(crate) fn lobe_loop(p: &Pipeline, x: &[u64], n: &[u16], lobe: &mut [u64]) {
    let (one_in, one_mul) = (1u128 << p.f_in, 1u128 << p.f_mul);
    for ((l, &x), &n) in lobe.iter_mut().zip(x).zip(n) {
        *l = lobe1(p, one_in, one_mul, x, n) as u64;
    }
}

#[inline(always)]
pub(crate) fn eval_loop<const NL: bool, const COEF: bool>(
    p: &Pipeline,
    x: &[u64],
    n: &[u16],
    nl: &[u64],
    lobe: &mut [u64],
    out: &mut [u64],
) {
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
        let mut s = lobe1(p, one_in, one_mul, x[i], n[i]);
        lobe[i] = s as u64;
        if NL {
            s = nlr.apply(s * nl[i] as u128);
        }
        if COEF {
            let y = crq.apply(s * table[(n[i] as u32 - N_MIN) as usize]);
            s = y.min(sat) & wrap;
        }
        out[i] = s as u64;
    }
}
