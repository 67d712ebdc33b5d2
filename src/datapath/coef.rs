//! The quantized normalization coefficient c(n), n = 16..=1024.

use super::config::{CoefSource, Config};
use crate::error::{Error, Result};
use crate::format::{Format, Overflow};
use crate::reference::{self, Linear, Model};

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
        CoefSource::Exact => reference::exact_coef(model, n),
    }
}

fn linear_of(source: CoefSource, model: Model) -> Option<Linear> {
    match source {
        CoefSource::Paper => Some(reference::paper_linear(model)),
        CoefSource::Classical => reference::classical_linear(model),
        CoefSource::Exact => None,
    }
}

/// Build the quantized coefficient for a normalized config with a `coef_mul` stage.
pub(crate) fn build(cfg: &Config) -> Result<Coefficient> {
    let cm = cfg.coef_mul.expect("coef_mul present");
    let (int, frac) = (cm.const_int.unwrap(), cm.const_frac.unwrap());
    let round = cm.const_round.unwrap();
    let format = Format::unsigned(int, frac);
    let wide = Format::unsigned(100, frac);
    let q = |v: f64| -> u128 {
        wide.from_f64(v, round, Overflow::Saturate)
            .expect("finite coefficient") as u128
    };
    let (form, table): (CoefForm, Vec<u128>) = match linear_of(cfg.coef, cfg.model) {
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
