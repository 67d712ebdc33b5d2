//! The f64 references glint uses, and proven bounds on their error (derivation in
//! `docs/exactness.md`).

use super::check::{factor, measured, Class, Sample, Stat, Target};
use super::refs::{enclose, Reference};
use super::Dyadic;
use crate::datapath::Pipeline;
use crate::error::Result;
use serde::Serialize;

/// The unit roundoff of f64, 2^−53.
pub const U: f64 = 1.0 / (1u64 << 53) as f64;
/// The smallest positive subnormal f64, 2^−1074 (the absolute error floor of every operation
/// that underflows).
const TINY: f64 = f64::from_bits(1);
/// The error of libm's `ln`, `exp` and `pow` assumed by the bounds, in ulps of the result.
/// glibc documents no guarantee; its implementations since 2.28 state ≈ 0.52 ulp in their
/// sources, and its test suite only flags more than 9 ulp. One ulp is at most `2u` relative
/// for a normal result and 2^−1074 absolute for a subnormal one.
pub const LIBM_ULPS: f64 = 1.0;
/// The bounds are computed in f64 and then enlarged by this relative margin (which covers
/// the rounding of the bound's own few dozen operations many times over).
const MARGIN: f64 = 1.0 + 1.0 / (1u64 << 40) as f64;

/// An f64 expression for a reference, as glint evaluates it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum F64Form {
    /// `pow16(1 − (n/16)·(1 − x))`: `max(b, 0)` squared four times
    /// (`kernel::stats::cs16_f64`, also `reference::cs16`).
    Cs16,
    /// `exp(n₀·ln x)` with `n₀ = n − steps`, then `steps` multiplications by x: the
    /// exhaustive sweep's cos^n (`steps` = n minus the first n of its group of 64, so
    /// 0..=63); `steps = 0` is the sampled sweep's and the hard cases' `exp(n·ln x)`.
    CosNExpLn {
        /// Multiplications by x after the restart.
        steps: u16,
    },
    /// `powf(x, n)` (`reference::cos_n`, used by `glint eval`).
    CosNPowf,
}

impl F64Form {
    /// The reference this expression approximates.
    pub fn reference(self) -> Reference {
        match self {
            F64Form::Cs16 => Reference::Cs16,
            _ => Reference::CosN,
        }
    }

    /// The exhaustive sweep's form of `which` at exponent `n` whose group of 64 exponents
    /// starts at `n_first` (the sweep's `n_lo + 64·g`).
    pub fn sweep(which: Reference, n: u16, n_first: u16) -> F64Form {
        match which {
            Reference::Cs16 => F64Form::Cs16,
            Reference::CosN => F64Form::CosNExpLn { steps: n - n_first },
        }
    }
}

/// `x = k · 2^−F` in f64 as the sweep forms it (`k as f64 · (1/2^F)`, exact).
fn x_f64(k: u64, f_in: u32) -> f64 {
    k as f64 * (1.0 / (1u64 << f_in) as f64)
}

/// The f64 value of `form` at code `k` of UQ1.`f_in`, exponent `n`, operation for operation
/// as glint computes it (`kernel::stats::errors`, the sweep's cos^n, `reference::cos_n`).
///
/// ```
/// use glint::exact::{f64_ref, F64Form};
/// use glint::reference::{cos_n, cs16};
/// let (k, f, n) = (1000, 10, 77);
/// let x = k as f64 / 1024.0;
/// assert_eq!(f64_ref(F64Form::Cs16, k, f, n), cs16(x, 77.0));
/// assert_eq!(f64_ref(F64Form::CosNPowf, k, f, n), cos_n(x, 77.0));
/// assert_eq!(f64_ref(F64Form::CosNExpLn { steps: 0 }, k, f, n), (77.0 * x.ln()).exp());
/// ```
pub fn f64_ref(form: F64Form, k: u64, f_in: u32, n: u16) -> f64 {
    let x = x_f64(k, f_in);
    match form {
        // the clamped definition: past the clamp the f64 base is ≤ 0 and the value +0
        F64Form::Cs16 => crate::reference::cs16(x, n as f64),
        F64Form::CosNExpLn { steps } => {
            assert!(steps < n, "cos^n restart: steps {steps} ≥ n {n}");
            let n0 = (n - steps) as f64;
            let mut c = if x > 0.0 { (n0 * x.ln()).exp() } else { 0.0 };
            for _ in 0..steps {
                c *= x;
            }
            c
        }
        F64Form::CosNPowf => crate::reference::cos_n(x, n as f64),
    }
}

/// `(1 + u)^k − 1` rounded up.
fn gamma(k: u32) -> f64 {
    let k = k as f64;
    (k * U / (1.0 - k * U)) * MARGIN
}

/// The terms of the cos^n bound, rounded up: `A − 1` with `A = (1 + 2λu)(1 + u)^steps`, and
/// `η = (1 + 2λu)(1 + u) − 1` (the relative error of the computed `n₀·ln x`).
fn cos_terms(steps: u16) -> (f64, f64) {
    let l = 2.0 * LIBM_ULPS * U;
    let g = gamma(steps.into());
    let am1 = (l + g + l * g) * MARGIN;
    let eta = (l + U + l * U) * MARGIN;
    (am1, eta)
}

/// A proven bound on `|f64_ref(form, k, f_in, n) − exact|` at one code (absolute, in units
/// of 1.0). Much tighter than [`f64_ref_error_bound`] away from x = 1: it scales with the
/// reference's value.
///
/// ```
/// use glint::exact::{f64_ref, f64_ref_error_bound_at, reference, Dyadic, F64Form};
/// let (k, f, n) = ((1u64 << 48) - 777, 48, 1000);
/// for form in [F64Form::Cs16, F64Form::CosNExpLn { steps: 63 }, F64Form::CosNPowf] {
///     let exact = reference(form.reference(), k, f, n);
///     let got = Dyadic::from_f64(f64_ref(form, k, f, n)).unwrap();
///     let b = Dyadic::from_f64(f64_ref_error_bound_at(form, k, f, n)).unwrap();
///     assert!(got.sub(&exact).abs() <= b);
/// }
/// ```
pub fn f64_ref_error_bound_at(form: F64Form, k: u64, f_in: u32, n: u16) -> f64 {
    let (_, hi) = enclose(form.reference(), k, f_in, n);
    // an upper bound of the exact reference as f64
    let r = hi.to_f64() * (1.0 + 4.0 * U) + TINY;
    if k == 0 || hi.is_zero() {
        // cs_16 past the clamp (b ≤ 0 ⇒ the f64 base ≤ 0 ⇒ +0) and x = 0: exact
        return 0.0;
    }
    match form {
        F64Form::Cs16 => gamma(15) * r,
        F64Form::CosNExpLn { steps } => {
            let (am1, eta) = cos_terms(steps);
            let n0 = (n - steps) as f64;
            let x = x_f64(k, f_in);
            let l0 = n0 * -x.ln() * (1.0 + 4.0 * U) * MARGIN; // ≥ n₀·|ln x|
            let grow = (eta * l0).exp_m1() * MARGIN; // e^{η·L₀} − 1
                                                     // x^n·(A·e^{η·L₀} − 1) = x^n·((A − 1) + A·(e^{η·L₀} − 1))
            (r * (am1 + (1.0 + am1) * grow) + (LIBM_ULPS + steps as f64) * TINY) * MARGIN
        }
        F64Form::CosNPowf => (r * 2.0 * LIBM_ULPS * U + LIBM_ULPS * TINY) * MARGIN,
    }
}

/// A proven bound on `|f64 − exact|` of `form` over every input code of UQ1.`f_in` at
/// exponent `n` (absolute; multiply by `2^F_lobe` for lobe LSBs, see [`RefBound::lsb`]):
///
/// - `Cs16`: `γ₁₅ · cs_16(1 − 2^−F, n)` with `γ₁₅ = 15u/(1 − 15u)` (x = 1 is exact);
/// - `CosNExpLn { steps: j }`: `(A − 1) + A·η·n₀ / (e·(n − η·n₀))` with
///   `A = (1 + 2λu)(1 + u)^j`, `η = (1 + 2λu)(1 + u) − 1`, `n₀ = n − j`, `λ` =
///   [`LIBM_ULPS`];
/// - `CosNPowf`: `2λu`.
///
/// ```
/// use glint::exact::{f64_ref_error_bound, F64Form};
/// let b = f64_ref_error_bound(48, 16, F64Form::Cs16);
/// assert!(b.abs < 15.01 * 2f64.powi(-53));
/// assert!(b.lsb(48) < 0.47);
/// ```
pub fn f64_ref_error_bound(f_in: u32, n: u16, form: F64Form) -> RefBound {
    let abs = match form {
        F64Form::Cs16 => {
            let one = 1u64 << f_in;
            gamma(15) * (super::refs::cs16(one - 1, f_in, n).to_f64() * (1.0 + 4.0 * U))
        }
        F64Form::CosNExpLn { steps } => {
            assert!(steps < n, "cos^n restart: steps {steps} ≥ n {n}");
            let (am1, eta) = cos_terms(steps);
            let (n0, nf) = ((n - steps) as f64, n as f64);
            let t =
                (1.0 + am1) * eta * n0 / (std::f64::consts::E * (nf - eta * n0) * (1.0 - 4.0 * U));
            (am1 + t + (LIBM_ULPS + steps as f64) * TINY) * MARGIN
        }
        F64Form::CosNPowf => (2.0 * LIBM_ULPS * U + LIBM_ULPS * TINY) * MARGIN,
    };
    RefBound { abs, form, f_in, n }
}

/// A bound on an f64 reference's error over all codes of one width and exponent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RefBound {
    /// The bound in absolute terms.
    pub abs: f64,
    /// The expression.
    pub form: F64Form,
    /// The input width.
    pub f_in: u32,
    /// The exponent.
    pub n: u16,
}

impl RefBound {
    /// The bound in LSBs of a format with `frac` fraction bits.
    pub fn lsb(&self, frac: u32) -> f64 {
        self.abs * (frac as f64).exp2()
    }
}

/// A proven bound, in LSBs of `stat.target`, on `|e_f64 − e|` where `e_f64` is the error the
/// sweep computes in f64 with `form` (`raw − c·r̂·2^F`, `c` the f64 coefficient times the
/// f64 N·L, as in `kernel::stats::errors` and the sweep's hard cases) and `e` the exact error:
/// the reference's bound scaled through the coefficient products, plus the final
/// subtraction's rounding `u·|e_f64|`.
pub fn measured_error_bound(
    p: &Pipeline,
    s: &Sample,
    stat: Stat,
    form: F64Form,
    e_f64: f64,
) -> f64 {
    assert_eq!(
        form.reference(),
        stat.reference,
        "form and statistic differ"
    );
    let beta = f64_ref_error_bound_at(form, s.x, p.f_in, s.n);
    let (frac, c, k) = match stat.target {
        Target::Lobe => (p.lobe_format().frac, 1.0, 0),
        Target::Output => {
            let c = factor(p, s, Target::Output).to_f64() * (1.0 + 4.0 * U);
            // products that round: coef·N·L (a coefficient stage and N·L ≠ 1), and c·r̂
            // unless c is exactly 1.0
            let nl_one = |st: &crate::datapath::NlStage| 1u64 << st.input_frac;
            let nl_is_one =
                p.nl.as_ref()
                    .is_none_or(|st| s.nl.is_none_or(|v| v == nl_one(st)));
            let coef_nl_rounds = p.coef.is_some() && !nl_is_one;
            let c_is_one = p.coef.is_none() && nl_is_one;
            let k = coef_nl_rounds as u32 + (!c_is_one) as u32;
            (p.out_format().frac, c, k)
        }
    };
    let (_, hi) = enclose(stat.reference, s.x, p.f_in, s.n);
    let r = hi.to_f64() * (1.0 + 4.0 * U) + TINY;
    let g = gamma(k);
    let abs = c * (beta * (1.0 + g) + r * g) + if k > 0 { TINY } else { 0.0 };
    (abs * (frac as f64).exp2() + U * e_f64.abs()) * MARGIN
}

/// Which classifications of an f64 error could be wrong given a bound `beta` on its error:
/// `exact` when `| |e| − ½ | ≤ beta`, `faithful` when `| |e| − 1 | ≤ beta`.
///
/// ```
/// use glint::exact::uncertain;
/// let u = uncertain(0.4999, 0.001);
/// assert!(u.exact && !u.faithful);
/// ```
pub fn uncertain(e_f64: f64, beta: f64) -> Class {
    let a = e_f64.abs();
    Class {
        exact: (a - 0.5).abs() <= beta,
        faithful: (a - 1.0).abs() <= beta,
    }
}

/// Whether a sample whose f64 error is `e_f64 ± beta` could be the exact maximum of a set whose
/// f64 maximum is `max_f64 ± beta_max`: `|e| + beta ≥ max − beta_max`.
///
/// ```
/// assert!(glint::exact::may_reach_max(0.99, 0.01, 1.0, 0.0));
/// assert!(!glint::exact::may_reach_max(0.9, 0.01, 1.0, 0.05));
/// ```
pub fn may_reach_max(e_f64: f64, beta: f64, max_f64: f64, beta_max: f64) -> bool {
    e_f64.abs() + beta >= max_f64 - beta_max
}

/// One sample's f64-measured error rechecked exactly ([`recheck`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recheck {
    /// The sample.
    pub sample: Sample,
    /// The statistic.
    pub stat: Stat,
    /// The f64 expression the measurement used.
    pub form: F64Form,
    /// The f64-measured error (LSBs).
    pub measured: f64,
    /// The proven bound on `|measured − exact|` ([`measured_error_bound`]).
    pub bound: f64,
    /// The exact error (LSBs).
    #[serde(serialize_with = "ser_display")]
    pub exact: Dyadic,
    /// The exact error rounded to the nearest f64.
    pub exact_f64: f64,
    /// The f64 measurement's class.
    pub f64_class: Class,
    /// The exact class.
    pub exact_class: Class,
    /// Whether `|measured − exact| ≤ bound` (checked exactly).
    pub within_bound: bool,
}

impl Recheck {
    /// Whether the f64 measurement classified the sample right (exact and faithful).
    pub fn class_right(&self) -> bool {
        self.f64_class == self.exact_class
    }
}

pub(super) fn ser_display<S: serde::Serializer, T: std::fmt::Display>(
    v: &T,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// Recheck one sample exactly: evaluate it with the scalar model, compute the exact error of
/// `stat`, and compare it with the f64-measured error `measured` (computed with `form`).
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::exact::{f64_ref, recheck, F64Form, Sample, Stat};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let s = Sample { x: 65000, n: 200, nl: None };
/// let lobe = p.eval(s.x, s.n, None).unwrap().lobe as f64;
/// let e = lobe - f64_ref(F64Form::Cs16, s.x, 16, s.n) * 65536.0;
/// let r = recheck(&p, &s, Stat::ALL[0], F64Form::Cs16, e).unwrap();
/// assert!(r.within_bound && r.class_right());
/// ```
pub fn recheck(
    p: &Pipeline,
    s: &Sample,
    stat: Stat,
    form: F64Form,
    measured_err: f64,
) -> Result<Recheck> {
    let m = measured(p, s, stat.target)?;
    let exact = super::check::error_lsb(&m, stat.reference, s.x, p.f_in, s.n);
    let bound = measured_error_bound(p, s, stat, form, measured_err);
    let within_bound = match (Dyadic::from_f64(measured_err), Dyadic::from_f64(bound)) {
        (Some(a), Some(b)) => a.sub(&exact).abs() <= b,
        _ => false,
    };
    Ok(Recheck {
        sample: *s,
        stat,
        form,
        measured: measured_err,
        bound,
        exact_f64: exact.to_f64(),
        f64_class: Class::of_f64(measured_err),
        exact_class: Class::of(&exact),
        exact,
        within_bound,
    })
}
