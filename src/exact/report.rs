//! One sample's exact errors, for `glint eval --exact`.

use super::bound::{f64_ref, measured_error_bound, ser_display, F64Form};
use super::check::{error_lsb, measured, Class, Sample, Stat, Target};
use super::refs::{reference, Reference};
use super::Dyadic;
use crate::datapath::Pipeline;
use crate::error::Result;
use serde::Serialize;
use std::fmt;

/// Significant digits of the decimal renderings.
pub const DIGITS: u32 = 30;

/// One exact error and how the f64 measurement of it fares.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExactError {
    /// The exact error in LSBs.
    #[serde(serialize_with = "ser_display")]
    pub lsb: Dyadic,
    /// The same, [`DIGITS`] significant digits, correctly rounded.
    pub decimal: String,
    /// The exact class.
    pub class: Class,
    /// The error measured in f64 as `glint eval` and the sweep's hard cases form it
    /// (`raw − c·r̂·2^F` with `r̂` from `reference::cs16` or `reference::cos_n`).
    pub f64_measured: f64,
    /// The proven bound on `|f64_measured − exact|` (LSBs).
    pub f64_bound: f64,
    /// Whether the f64 measurement has the exact class.
    pub f64_class_right: bool,
}

/// The errors of one datapath value against both references.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValueErrors {
    /// The raw value.
    pub raw: u128,
    /// Its fraction bits.
    pub frac: u32,
    /// The exact factor of its references (`coef_f64(n)·N·L` for the output, 1 for the lobe).
    #[serde(serialize_with = "ser_display")]
    pub factor: Dyadic,
    /// Against cs_16.
    pub cs16: ExactError,
    /// Against cos^n.
    pub cos_n: ExactError,
}

/// The exact errors of one sample: lobe and output against cs_16 and cos^n.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampleExact {
    /// The config's name.
    pub config: String,
    /// The input fraction bits.
    pub f_in: u32,
    /// The sample.
    pub sample: Sample,
    /// Exact cs_16 at the sample, [`DIGITS`] significant digits.
    pub cs16: String,
    /// Exact cos^n at the sample, [`DIGITS`] significant digits.
    pub cos_n: String,
    /// The lobe (sq4).
    pub lobe: ValueErrors,
    /// The output (last stage).
    pub out: ValueErrors,
}

fn value_errors(p: &Pipeline, s: &Sample, target: Target) -> Result<ValueErrors> {
    let m = measured(p, s, target)?;
    // the f64 factor as eval and the hard cases form it: coef · N·L in f64
    let c = factor_f64(p, s, target);
    let scale = (m.frac as f64).exp2();
    let one = |which: Reference, form: F64Form| {
        let lsb = error_lsb(&m, which, s.x, p.f_in, s.n);
        let r = f64_ref(form, s.x, p.f_in, s.n);
        let measured_err = m.raw as f64 - c * r * scale;
        let stat = Stat {
            target,
            reference: which,
        };
        let bound = measured_error_bound(p, s, stat, form, measured_err);
        let class = Class::of(&lsb);
        ExactError {
            decimal: lsb.to_sci(DIGITS),
            class,
            f64_measured: measured_err,
            f64_bound: bound,
            f64_class_right: Class::of_f64(measured_err) == class,
            lsb,
        }
    };
    Ok(ValueErrors {
        raw: m.raw,
        frac: m.frac,
        cs16: one(Reference::Cs16, F64Form::Cs16),
        cos_n: one(Reference::CosN, F64Form::CosNPowf),
        factor: m.factor,
    })
}

/// `coef_f64(n) · N·L` as the f64 product glint's references use (1.0 for the lobe).
fn factor_f64(p: &Pipeline, s: &Sample, target: Target) -> f64 {
    if target == Target::Lobe {
        return 1.0;
    }
    let cfg = p.config();
    let coef = match &p.coef {
        Some(_) => crate::datapath::coef_f64(cfg.coef, cfg.model, s.n as f64),
        None => 1.0,
    };
    let nl = p.nl.as_ref().map_or(1.0, |st| {
        s.nl.map_or(1.0, |v| v as f64 / (st.input_frac as f64).exp2())
    });
    coef * nl
}

/// The exact errors of one sample (raw input codes; `nl` as for [`Pipeline::eval`], `None`
/// meaning N·L = 1.0 for the modified models). Fails with a one-line error on out-of-range
/// inputs.
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// use glint::exact::sample_exact;
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let r = sample_exact(&p, 65000, 128, None).unwrap();
/// // the exact error's decimal and its f64 measurement agree to far below an LSB
/// let d: f64 = r.lobe.cs16.decimal.parse().unwrap();
/// assert!((d - r.lobe.cs16.f64_measured).abs() < 1e-9);
/// assert!(r.lobe.cs16.f64_class_right);
/// let text = r.to_string();
/// assert!(text.contains("lobe") && text.contains("cos^n"));
/// assert!(sample_exact(&p, 1 << 20, 128, None).is_err());
/// ```
pub fn sample_exact(p: &Pipeline, x: u64, n: u16, nl: Option<u64>) -> Result<SampleExact> {
    let nl_eval = p.nl.as_ref().map(|st| nl.unwrap_or(1u64 << st.input_frac));
    p.check_inputs(x, n, nl_eval)?;
    let s = Sample { x, n, nl };
    Ok(SampleExact {
        config: p.config().name.clone(),
        f_in: p.f_in,
        sample: s,
        cs16: reference(Reference::Cs16, x, p.f_in, n).to_sci(DIGITS),
        cos_n: reference(Reference::CosN, x, p.f_in, n).to_sci(DIGITS),
        lobe: value_errors(p, &s, Target::Lobe)?,
        out: value_errors(p, &s, Target::Output)?,
    })
}

/// A fraction short enough for one line, or its size.
fn short_fraction(d: &Dyadic) -> String {
    let s = d.to_string();
    if s.len() <= 48 {
        return s;
    }
    let digits = d.numerator().magnitude().to_string().len();
    let den = (-d.exponent()).max(0);
    format!("({digits}-digit odd numerator)/2^{den}")
}

fn class_str(c: Class) -> &'static str {
    match (c.exact, c.faithful) {
        (true, _) => "exact",
        (false, true) => "faithful",
        _ => "not faithful",
    }
}

/// One screen: the exact references, then per value and reference the exact error (decimal
/// and fraction), its class, and the f64 measurement with its bound.
impl fmt::Display for SampleExact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sample;
        writeln!(
            f,
            "config {}: x code {:#x} (UQ1.{}), n = {}{}",
            self.config,
            s.x,
            self.f_in,
            s.n,
            s.nl.map(|v| format!(", nl code {v:#x}"))
                .unwrap_or_default()
        )?;
        writeln!(f, "exact cs_16 = {}", self.cs16)?;
        writeln!(f, "exact cos^n = {}", self.cos_n)?;
        for (name, v) in [("lobe", &self.lobe), ("out", &self.out)] {
            writeln!(
                f,
                "{name}: raw {:#x} (frac {}), reference factor {}",
                v.raw,
                v.frac,
                short_fraction(&v.factor)
            )?;
            for (rname, e) in [("cs16", &v.cs16), ("cos^n", &v.cos_n)] {
                writeln!(
                    f,
                    "  vs {rname:<6} error {} LSB = {} ({})",
                    e.decimal,
                    short_fraction(&e.lsb),
                    class_str(e.class)
                )?;
                writeln!(
                    f,
                    "            f64 {:+.6e} LSB, bound ±{:.3e} LSB, class {}",
                    e.f64_measured,
                    e.f64_bound,
                    if e.f64_class_right { "right" } else { "WRONG" }
                )?;
            }
        }
        Ok(())
    }
}
