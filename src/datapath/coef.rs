//! The quantized normalization coefficient c(n), n = 16..=1024.

use super::config::{CoefSource, Config};
use super::Pipeline;
use crate::error::{Error, Result};
use crate::format::{Format, Overflow, Round};
use crate::reference::{self, Linear, Model};
use rayon::prelude::*;

/// The smallest exponent.
pub const N_MIN: u32 = 16;
/// The largest exponent.
pub const N_MAX: u32 = 1024;
/// How many exponents there are (the coefficient ROM's depth).
pub const N_COUNT: usize = (N_MAX - N_MIN + 1) as usize;

/// How c(n) is formed in hardware.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CoefForm {
    /// `c(n) = a·n + b` with constant raw integers (`const_frac` fraction bits).
    Linear {
        /// Raw slope.
        a: u128,
        /// Raw intercept.
        b: u128,
    },
    /// A ROM of [`N_COUNT`] raw values indexed by `n − 16`.
    Table,
}

/// The quantized coefficient of a config: its form and its value for every n.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Coefficient {
    /// Where the values come from.
    pub source: CoefSource,
    /// How hardware forms it.
    pub form: CoefForm,
    /// Raw c(n) for n = 16..=1024, `frac` fraction bits.
    pub table: Vec<u128>,
    /// The constant format: `int` integer bits, `frac` fraction bits.
    pub format: Format,
}

impl Coefficient {
    /// c(n) raw.
    pub fn raw(&self, n: u32) -> u128 {
        self.table[(n - N_MIN) as usize]
    }

    /// c(n) as a real number.
    pub fn value(&self, n: u32) -> f64 {
        self.format.to_f64(self.raw(n) as i128)
    }
}

/// The f64 coefficient of a source (before quantization).
///
/// ```
/// use glint::{datapath::{coef_f64, CoefSource}, reference::Model};
/// let c = coef_f64(CoefSource::Classical, Model::Phong, 16.0);
/// assert!((c - 17.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
/// ```
pub fn coef_f64(source: CoefSource, model: Model, n: f64) -> f64 {
    match source {
        CoefSource::Paper => reference::paper_linear(model).eval(n),
        CoefSource::Classical => reference::classical_coef(model, n),
        // `safe` is a lower approximation of the exact normalization: its f64 reference is that.
        CoefSource::Exact | CoefSource::Safe => reference::exact_coef(model, n),
    }
}

fn linear_of(source: CoefSource, model: Model) -> Option<Linear> {
    match source {
        CoefSource::Paper => Some(reference::paper_linear(model)),
        CoefSource::Classical => reference::classical_linear(model),
        CoefSource::Exact | CoefSource::Safe => None,
    }
}

/// Build the quantized coefficient for a normalized config with a `coef_mul` stage.
pub(crate) fn build(cfg: &Config) -> Result<Coefficient> {
    let cm = cfg.coef_mul.expect("coef_mul present");
    let (int, frac) = (cm.const_int.unwrap(), cm.const_frac.unwrap());
    let round = cm.const_round.unwrap();
    let format = Format::unsigned(int, frac);
    // wide enough for any coefficient (< 2^24), and within i128 for every frac ≤ 48
    let wide = Format::unsigned(24, frac);
    let q = |v: f64| -> u128 {
        wide.from_f64(v, round, Overflow::Saturate)
            .expect("finite coefficient") as u128
    };
    let safe = (cfg.coef == CoefSource::Safe).then(|| safe_constants(cfg, frac));
    let (form, table): (CoefForm, Vec<u128>) = match linear_of(cfg.coef, cfg.model) {
        _ if safe.is_some() => {
            let (a, b) = safe.unwrap()?;
            let t = (N_MIN..=N_MAX).map(|n| a * n as u128 + b).collect();
            (CoefForm::Linear { a, b }, t)
        }
        Some(lin) => {
            let (a, b) = (q(lin.slope()), q(lin.intercept()));
            let t = (N_MIN..=N_MAX).map(|n| a * n as u128 + b).collect();
            (CoefForm::Linear { a, b }, t)
        }
        None => {
            let t = (N_MIN..=N_MAX)
                .map(|n| q(coef_f64(cfg.coef, cfg.model, n as f64)))
                .collect();
            (CoefForm::Table, t)
        }
    };
    let max = *table.iter().max().unwrap();
    if max > format.max_raw() as u128 {
        let need = 128 - (max >> frac).leading_zeros();
        return Err(Error::config(
            &cfg.name,
            format!(
                "coef_mul.const_int = {int} is too small: {} coefficient of {} reaches {:.3}, which needs {need} integer bits",
                cfg.coef,
                cfg.model,
                max as f64 / (frac as f64).exp2()
            ),
        ));
    }
    Ok(Coefficient {
        source: cfg.coef,
        form,
        table,
        format,
    })
}

/// Fraction bits of [`energy_weight`].
pub const ENERGY_WEIGHT_FRAC: u32 = 32;

/// The measure of the hemispherical integral in the lobe's cosine x, for input code `x_raw`
/// (UQ1.`f_in`), as a raw value with [`ENERGY_WEIGHT_FRAC`] fraction bits.
///
/// With x = cos θ (Phong models, NDF, heightfield) `sin θ dθ = dx`, so the weight is 1, times
/// x = cos θ for the modified Phong and heightfield models. For the two Blinn-Phong RDF models
/// the lobe is in x = cos(θ/2), so cos θ = 2x² − 1 and `sin θ dθ = 4x dx` over
/// x ∈ [1/√2, 1]; the modified model adds the factor 2x² − 1. This is the integrand of
/// [`crate::reference::lobe_integral`] in the cosine domain, so `coef · 2π · Σ lobe·w·dx ≈ 1`.
///
/// ```
/// use glint::{datapath::energy_weight, reference::Model};
/// assert_eq!(energy_weight(Model::Phong, 3, 8), 1 << 32);
/// assert_eq!(energy_weight(Model::PhongModified, 128, 8), 1 << 31); // x = 0.5
/// assert_eq!(energy_weight(Model::BlinnPhong, 128, 8), 0); // below 1/√2
/// assert_eq!(energy_weight(Model::BlinnPhong, 256, 8), 4 << 32); // 4x at x = 1
/// ```
pub fn energy_weight(model: Model, x_raw: u64, f_in: u32) -> u64 {
    let x = x_raw as f64 / (f_in as f64).exp2();
    let w = match model {
        Model::Phong | Model::BlinnPhongNdf => 1.0,
        Model::PhongModified | Model::BlinnPhongHeightfield => x,
        Model::BlinnPhong | Model::BlinnPhongModified => {
            let c = 2.0 * x * x - 1.0;
            if c < 0.0 {
                0.0
            } else if model == Model::BlinnPhong {
                4.0 * x
            } else {
                4.0 * x * c
            }
        }
    };
    (w * (ENERGY_WEIGHT_FRAC as f64).exp2()).round() as u64
}

impl Pipeline {
    /// The first input code whose lobe is not 0 (the lobe is non-decreasing in x because
    /// every stage rounds monotonically, so every code below it has lobe 0 and output 0).
    pub fn first_lit(&self, n: u32) -> u64 {
        let one = 1u64 << self.f_in;
        let (mut lo, mut hi) = (0u64, one);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.eval_raw(mid, n, 0).0 > 0 {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        lo
    }

    /// The energy sums at exponent `n` over the input grid, N·L = 1.0: `(Σ h_k·w_k·out_k,
    /// Σ_{lit} h_k·w_k)` with `h_k` the half-cells of code k (1 at x = 0 and x = 1, else 2),
    /// `w_k` the raw [`energy_weight`] and `out_k` the raw output. Only the lit codes
    /// (from [`Pipeline::first_lit`]) are evaluated.
    pub fn energy_sums(&self, n: u32) -> (u128, u128) {
        let one = 1u64 << self.f_in;
        let nl = self.nl.as_ref().map_or(0, |s| 1u64 << s.input_frac);
        let model = self.config().model;
        let (mut s, mut lit) = (0u128, 0u128);
        for x in self.first_lit(n)..=one {
            let h = if x == 0 || x == one { 1 } else { 2 };
            let hw = h * energy_weight(model, x, self.f_in) as u128;
            s += hw * self.eval_raw(x, n, nl).1;
            lit += hw;
        }
        (s, lit)
    }

    /// The hemispherical reflectance at n of the bit-accurate output over the input grid
    /// (N·L = 1.0): `2π · Σ h_k/2 · 2^−F_in · w_k · out_k` (see [`Pipeline::energy_sums`]).
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline};
    /// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    /// let r = p.albedo(100);
    /// assert!(r > 0.95 && r < 1.1, "{r}");
    /// ```
    pub fn albedo(&self, n: u32) -> f64 {
        albedo_of_sum(self, self.energy_sums(n).0)
    }
}

/// Turn a raw energy sum (see [`Pipeline::energy_sums`]) into a reflectance.
pub fn albedo_of_sum(p: &Pipeline, sum: u128) -> f64 {
    let scale = -((p.f_in + 1 + ENERGY_WEIGHT_FRAC + p.out_format().frac) as f64);
    2.0 * std::f64::consts::PI * sum as f64 * scale.exp2()
}

/// The `safe` constants `(A_raw, B_raw)` with `frac` fraction bits.
///
/// Let `t_k` be the value entering the coefficient multiply (the lobe, or the N·L product
/// with N·L = 1.0) at code k, `L(n) = 2π Σ h_k/2·2^−F_in·w_k·t_k` its grid reflectance and
/// `U(n) = 2π·u↑·Σ_{lit} h_k/2·2^−F_in·w_k`, where `u↑` is the largest *upward* error of
/// the output rounding (0 for `trunc`, 1 LSB for `ceil`, ½ LSB for the nearest modes);
/// saturation only lowers outputs. Then the output's reflectance is at most
/// `c(n)·L(n) + U(n)`, which is ≤ 1 whenever `c(n) ≤ t(n) = (1 − U(n))/L(n)`.
/// The line `A·n + B` is the best of two candidates that stay below t(n) for every n (the
/// paper's line scaled down, and the least-squares line through t(n) shifted down), i.e.
/// the one whose smallest ratio to t(n) is largest; A and B are then rounded down, which
/// only lowers c(n). The result is exact for the grid, not an estimate: it is checked
/// against the bit-accurate outputs by the sweep tests.
/// The widest input for which the `safe` constants are derived (from every lit input code ×
/// every n: about 66·2^F evaluations of the scalar model).
pub const SAFE_MAX_INPUT_FRAC: u32 = 20;

fn safe_constants(cfg: &Config, frac: u32) -> Result<(u128, u128)> {
    if cfg.input.frac > SAFE_MAX_INPUT_FRAC {
        return Err(Error::config(
            &cfg.name,
            format!(
                "coef \"safe\" needs input.frac <= {SAFE_MAX_INPUT_FRAC} (its constants come from the exhaustive input grid; input.frac is {}); use \"exact\" or \"paper\"",
                cfg.input.frac
            ),
        ));
    }
    let mut lc = cfg.clone();
    lc.coef_mul = None;
    let lp = Pipeline::new(&lc)?;
    let cm = cfg.coef_mul.expect("coef_mul present");
    let pre_frac = lp.out_format().frac;
    let s = (pre_frac + frac).saturating_sub(cm.frac);
    let ulp = (-(cm.frac as f64)).exp2();
    let u_up = if s == 0 {
        0.0
    } else {
        match cm.round {
            Round::Trunc => 0.0,
            Round::Ceil => ulp,
            _ => ulp / 2.0,
        }
    };
    let cell = (-((lp.f_in + 1) as f64)).exp2() * (-(ENERGY_WEIGHT_FRAC as f64)).exp2();
    let pre_ulp = (-(pre_frac as f64)).exp2();
    let two_pi = 2.0 * std::f64::consts::PI;
    let target: Vec<f64> = (N_MIN..=N_MAX)
        .into_par_iter()
        .map(|n| {
            let (sum, lit) = lp.energy_sums(n);
            let l = two_pi * sum as f64 * cell * pre_ulp;
            let u = two_pi * u_up * lit as f64 * cell;
            (1.0 - u) / l * (1.0 - 1e-9)
        })
        .collect();
    let ns: Vec<f64> = (N_MIN..=N_MAX).map(|n| n as f64).collect();
    let paper = reference::paper_linear(cfg.model);
    // least squares through t(n)
    let m = ns.len() as f64;
    let (sx, sy) = (ns.iter().sum::<f64>(), target.iter().sum::<f64>());
    let sxx: f64 = ns.iter().map(|x| x * x).sum();
    let sxy: f64 = ns.iter().zip(&target).map(|(x, y)| x * y).sum();
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    let icpt = (sy - slope * sx) / m;
    let cands = [(paper.slope(), paper.intercept()), (slope, icpt)];
    let mut best = (0.0, 0.0, f64::NEG_INFINITY);
    for (a, b) in cands {
        let k = ns
            .iter()
            .zip(&target)
            .map(|(n, t)| t / (a * n + b))
            .fold(f64::INFINITY, f64::min);
        let (a, b) = (a * k, b * k);
        let worst = ns
            .iter()
            .zip(&target)
            .map(|(n, t)| (a * n + b) / t)
            .fold(f64::INFINITY, f64::min);
        if k.is_finite() && k > 0.0 && worst > best.2 {
            best = (a, b, worst);
        }
    }
    let q = |v: f64| (v.max(0.0) * (frac as f64).exp2()).floor() as u128;
    Ok((q(best.0), q(best.1)))
}
