//! The exact error of a datapath output, its classification, and the fast check.

use super::refs::{enclose, reference, Fp};
use super::{Dyadic, Reference};
use crate::datapath::{coef_f64, Pipeline};
use crate::error::{Error, Result};
use num_bigint::BigInt;
use serde::Serialize;

/// Which datapath value an error is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    /// The lobe (sq4), in LSBs of the lobe format; its reference is the bare reference.
    Lobe,
    /// The output (last stage), in LSBs of the output format; its reference is
    /// `coef_f64(n) · N·L · reference` (the factors the pipeline has).
    Output,
}

/// One of the four error statistics of a sweep (`sweep::Acc`'s fields, in order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct Stat {
    /// The datapath value.
    pub target: Target,
    /// The reference.
    pub reference: Reference,
}

impl Stat {
    /// lobe vs cs_16, lobe vs cos^n, output vs c·cs_16, output vs c·cos^n.
    pub const ALL: [Stat; 4] = [
        Stat {
            target: Target::Lobe,
            reference: Reference::Cs16,
        },
        Stat {
            target: Target::Lobe,
            reference: Reference::CosN,
        },
        Stat {
            target: Target::Output,
            reference: Reference::Cs16,
        },
        Stat {
            target: Target::Output,
            reference: Reference::CosN,
        },
    ];

    /// `lobe_cs16`, `lobe_cos_n`, `out_cs16`, `out_cos_n` (the sweep's field names).
    pub fn name(self) -> &'static str {
        match (self.target, self.reference) {
            (Target::Lobe, Reference::Cs16) => "lobe_cs16",
            (Target::Lobe, Reference::CosN) => "lobe_cos_n",
            (Target::Output, Reference::Cs16) => "out_cs16",
            (Target::Output, Reference::CosN) => "out_cos_n",
        }
    }
}

/// One input sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub struct Sample {
    /// The x code (UQ1.F_in).
    pub x: u64,
    /// The exponent.
    pub n: u16,
    /// The N·L code, for the modified models (`None`: N·L = 1.0 when the pipeline has the
    /// multiply, as in the sweep's exhaustive and stratified samples).
    pub nl: Option<u64>,
}

/// How an error is classified (the sweep's definitions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Default)]
pub struct Class {
    /// |e| ≤ ½ LSB: the value is the reference rounded to nearest.
    pub exact: bool,
    /// |e| < 1 LSB.
    pub faithful: bool,
}

impl Class {
    /// The class of an f64 error (as `sweep::Stats::add` counts it).
    pub fn of_f64(e: f64) -> Class {
        let a = e.abs();
        Class {
            exact: a <= 0.5,
            faithful: a < 1.0,
        }
    }

    /// The class of an exact error.
    pub fn of(e: &Dyadic) -> Class {
        let a = e.abs();
        Class {
            exact: a <= Dyadic::new(1.into(), -1),
            faithful: a < Dyadic::int(1),
        }
    }
}

/// What the datapath value of `target` is measured in, for a pipeline and a sample: the raw
/// value, its fraction bits and the exact factor `c` of the reference (`coef_f64(n)` exactly
/// as the f64 it is, times the N·L value, for the output; 1 for the lobe).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Measured {
    /// The raw datapath value.
    pub raw: u128,
    /// Its fraction bits.
    pub frac: u32,
    /// The reference's exact factor.
    pub factor: Dyadic,
}

/// The N·L value of a sample as an exact fraction, if the pipeline has the multiply.
fn nl_factor(p: &Pipeline, s: &Sample) -> Option<Dyadic> {
    p.nl.as_ref()
        .map(|st| Dyadic::fixed(s.nl.unwrap_or(1u64 << st.input_frac) as u128, st.input_frac))
}

/// The output reference's exact factor `coef_f64(n) · N·L` (1 for the lobe).
///
/// ```
/// use glint::datapath::{coef_f64, Config, Pipeline};
/// use glint::exact::{factor, Dyadic, Sample, Target};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let cfg = p.config();
/// let s = Sample { x: 1000, n: 64, nl: None };
/// assert_eq!(factor(&p, &s, Target::Lobe), Dyadic::int(1));
/// let c = coef_f64(cfg.coef, cfg.model, 64.0);
/// assert_eq!(factor(&p, &s, Target::Output), Dyadic::from_f64(c).unwrap());
/// ```
pub fn factor(p: &Pipeline, s: &Sample, target: Target) -> Dyadic {
    match target {
        Target::Lobe => Dyadic::int(1),
        Target::Output => {
            let cfg = p.config();
            let mut f = match &p.coef {
                Some(_) => Dyadic::from_f64(coef_f64(cfg.coef, cfg.model, s.n as f64))
                    .expect("finite coefficient"),
                None => Dyadic::int(1),
            };
            if let Some(nl) = nl_factor(p, s) {
                f = f.mul(&nl);
            }
            f
        }
    }
}

/// Evaluate the sample with the scalar model and return what `target` is measured in.
pub fn measured(p: &Pipeline, s: &Sample, target: Target) -> Result<Measured> {
    let nl =
        p.nl.as_ref()
            .map(|st| s.nl.unwrap_or(1u64 << st.input_frac));
    let t = p.eval(s.x, s.n, nl)?;
    Ok(match target {
        Target::Lobe => Measured {
            raw: t.lobe,
            frac: p.lobe_format().frac,
            factor: factor(p, s, target),
        },
        Target::Output => Measured {
            raw: t.out,
            frac: p.out_format().frac,
            factor: factor(p, s, target),
        },
    })
}

/// The exact error `raw − factor · reference · 2^frac` in LSBs.
///
/// ```
/// use glint::exact::{error_lsb, cos_n, Measured, Reference, Dyadic};
/// // a lobe of 0x8000 at 16 bits against x = 0.5 at F = 1, n = 1: error 0
/// let m = Measured { raw: 0x8000, frac: 16, factor: Dyadic::int(1) };
/// assert!(error_lsb(&m, Reference::CosN, 1, 1, 1).is_zero());
/// ```
pub fn error_lsb(m: &Measured, which: Reference, x: u64, f_in: u32, n: u16) -> Dyadic {
    let r = reference(which, x, f_in, n)
        .mul(&m.factor)
        .shl(m.frac as i64);
    Dyadic::new(BigInt::from(m.raw), 0).sub(&r)
}

/// The exact error of one statistic of a sample, in LSBs (evaluates the sample).
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::exact::{exact_error, Sample, Stat};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// // x = 1: the lobe is exactly 1.0, like both references
/// let e = exact_error(&p, &Sample { x: 1 << 16, n: 300, nl: None }, Stat::ALL[0]).unwrap();
/// assert!(e.is_zero());
/// ```
pub fn exact_error(p: &Pipeline, s: &Sample, stat: Stat) -> Result<Dyadic> {
    let m = measured(p, s, stat.target)?;
    Ok(error_lsb(&m, stat.reference, s.x, p.f_in, s.n))
}

/// The result of [`check`]: the error's exact class and its correctly rounded f64 value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checked {
    /// The exact class.
    pub class: Class,
    /// The exact error rounded to the nearest f64 (ties to even).
    pub err: f64,
    /// Whether the big-integer path was needed (the 128-bit enclosure did not decide).
    pub slow: bool,
}

/// A measured value prepared for [`check`]: the raw value, its fraction bits and the
/// reference factor as a 128-bit mantissa (every factor here has at most 102 significant
/// bits: a 53-bit coefficient times a ≤ 49-bit N·L code).
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    m: Measured,
    factor: Fp,
}

impl Prepared {
    /// Prepare a measured value. Fails if the factor does not fit a 128-bit mantissa.
    pub fn new(m: Measured) -> Result<Prepared> {
        let num = m.factor.numerator();
        let factor = if m.factor.is_zero() {
            Fp::ZERO
        } else {
            let v: u128 = num.try_into().map_err(|_| {
                Error::Input(format!(
                    "reference factor {} has more than 128 significant bits",
                    m.factor
                ))
            })?;
            Fp::new(v, m.factor.exponent())
        };
        Ok(Prepared { m, factor })
    }

    /// The measured value.
    pub fn measured(&self) -> &Measured {
        &self.m
    }
}

/// The exact class and correctly rounded value of the error of a prepared measurement:
/// first from 128-bit enclosures of the reference, and only when they do not decide (the
/// error within about 2^−60 LSB of ±½ or ±1, or too close to 0 to round it) from the
/// exact [`error_lsb`].
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::exact::{check, exact_error, measured, Class, Prepared, Sample, Stat, Target};
/// let p = Pipeline::new(&Config::preset("q24").unwrap()).unwrap();
/// let s = Sample { x: (1 << 24) - 12345, n: 1024, nl: None };
/// let m = Prepared::new(measured(&p, &s, Target::Lobe).unwrap()).unwrap();
/// let c = check(&m, glint::exact::Reference::CosN, s.x, p.f_in(), s.n);
/// let e = exact_error(&p, &s, Stat::ALL[1]).unwrap();
/// assert_eq!(c.class, Class::of(&e));
/// assert_eq!(c.err, e.to_f64());
/// ```
pub fn check(m: &Prepared, which: Reference, x: u64, f_in: u32, n: u16) -> Checked {
    if let Some(c) = check_fast(m, which, x, f_in, n) {
        return c;
    }
    let e = error_lsb(&m.m, which, x, f_in, n);
    Checked {
        class: Class::of(&e),
        err: e.to_f64(),
        slow: true,
    }
}

/// The enclosure path of [`check`]; `None` when it does not decide.
#[inline]
fn check_fast(m: &Prepared, which: Reference, x: u64, f_in: u32, n: u16) -> Option<Checked> {
    let (lo, hi) = enclose(which, x, f_in, n);
    let f = m.m.frac as i64;
    let (lo, hi) = (
        lo.mul(m.factor, false).shl(f),
        hi.mul(m.factor, true).shl(f),
    );
    // guard bits: every fixed-point value below 2^126
    let raw_bits = 128 - m.m.raw.leading_zeros() as i64;
    let ref_bits = if hi.is_zero() { 0 } else { hi.ilog2() + 1 };
    let g = (125 - raw_bits.max(ref_bits)).min(64);
    if g < 16 {
        return None;
    }
    let g = g as u32;
    let l = (m.m.raw << g) as i128;
    let e_lo = l - hi.to_fixed(g, true)? as i128;
    let e_hi = l - lo.to_fixed(g, false)? as i128;
    let half = 1i128 << (g - 1);
    let one = 1i128 << g;
    let exact = if -half <= e_lo && e_hi <= half {
        true
    } else if e_hi < -half || e_lo > half {
        false
    } else {
        return None;
    };
    let faithful = if -one < e_lo && e_hi < one {
        true
    } else if e_hi <= -one || e_lo >= one {
        false
    } else {
        return None;
    };
    // rounding is monotone: if both ends round to one f64, so does the error
    let err = if m.m.raw == 0 {
        // e = −reference: round the enclosure's ends as floats (tiny values keep their digits)
        let (a, b) = (lo.to_f64(), hi.to_f64());
        if a != b {
            return None;
        }
        if hi.is_zero() {
            0.0 // the reference is exactly 0
        } else {
            -a // −0.0 when −reference underflows, as the exact value rounds
        }
    } else {
        let (a, b) = (e_lo as f64, e_hi as f64);
        if a != b {
            return None;
        }
        a * f64::from_bits(((1023 - g as i64) as u64) << 52)
    };
    Some(Checked {
        class: Class { exact, faithful },
        err,
        slow: false,
    })
}
