//! One sample explained: every stage's bits and value beside the f64 references, for
//! `glint eval`.

use super::{coef_f64, Pipeline};
use crate::error::{Error, Result};
use crate::format::{Overflow, Round};
use crate::reference;
use serde::Serialize;
use std::fmt::Write;

/// A value as raw bits (hex) and real number.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bits {
    /// Raw bits, `0x` hex, as many digits as the format is wide.
    pub bits: String,
    /// The real value.
    pub value: f64,
}

/// A tapped stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageOut {
    /// The stage name (`sub`, `mul`, ...).
    pub name: &'static str,
    /// Its output format (`UQ1.16`).
    pub format: String,
    /// Raw bits, `0x` hex.
    pub bits: String,
    /// The real value.
    pub value: f64,
}

/// The f64 references for the same (quantized) inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F64Refs {
    /// cs_16 of the quantized x (the lobe's reference).
    pub cs16: f64,
    /// cos^n of the quantized x.
    pub cos_n: f64,
    /// The output's reference: f64 coefficient · cs_16 · N·L (the stages that exist).
    pub out_cs16: f64,
    /// The same with cos^n.
    pub out_cos_n: f64,
}

/// One evaluated sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Explain {
    /// The config's name.
    pub config: String,
    /// The input code.
    pub x: Bits,
    /// The exponent.
    pub n: u16,
    /// The N·L code, for the modified models.
    pub nl: Option<Bits>,
    /// Every stage that exists, in order.
    pub stages: Vec<StageOut>,
    /// The lobe (sq4).
    pub lobe: Bits,
    /// The output (last stage).
    pub out: Bits,
    /// The f64 references.
    pub f64: F64Refs,
}

fn hex(bits: u128, width: u32) -> String {
    format!("0x{bits:0w$x}", w = width.div_ceil(4) as usize)
}

/// Put a real number in [0, 1] on a UQ1.`frac` grid (round to nearest, ties to even).
///
/// ```
/// assert_eq!(glint::datapath::quantize_unit(0.5, 8, "--x").unwrap(), 128);
/// assert!(glint::datapath::quantize_unit(1.5, 8, "--x").is_err());
/// ```
pub fn quantize_unit(v: f64, frac: u32, what: &str) -> Result<u64> {
    if !(0.0..=1.0).contains(&v) {
        return Err(Error::Input(format!(
            "{what} {v} is out of range (allowed 0 ..= 1)"
        )));
    }
    let f = crate::format::Format::unsigned(1, frac);
    Ok(f.from_f64(v, Round::HalfEven, Overflow::Saturate).unwrap() as u64)
}

impl Explain {
    /// Evaluate one sample (raw input codes) and gather the references.
    pub fn new(p: &Pipeline, x: u64, n: u16, nl: Option<u64>) -> Result<Explain> {
        let t = p.eval(x, n, nl)?;
        let cfg = p.config();
        let xin = p.input_format();
        let xv = xin.to_f64(x as i128);
        let nlv =
            p.nl.as_ref()
                .zip(nl)
                .map(|(s, v)| crate::format::to_f64(v as i128, s.input_frac));
        let (cs, cn) = (
            reference::cs16(xv, n as f64),
            reference::cos_n(xv, n as f64),
        );
        let mut scale = nlv.unwrap_or(1.0);
        if p.coef.is_some() {
            scale *= coef_f64(cfg.coef, cfg.model, n as f64);
        }
        let stages = t
            .taps
            .iter()
            .map(|tap| StageOut {
                name: tap.kind.name(),
                format: tap.format.to_string(),
                bits: hex(tap.bits, tap.format.width()),
                value: tap.value,
            })
            .collect();
        let lf = p.lobe_format();
        let of = p.out_format();
        Ok(Explain {
            config: cfg.name.clone(),
            x: Bits {
                bits: hex(x as u128, xin.width()),
                value: xv,
            },
            n,
            nl: nl.zip(nlv).map(|(b, v)| Bits {
                bits: hex(b as u128, p.nl.unwrap().input_frac + 1),
                value: v,
            }),
            stages,
            lobe: Bits {
                bits: hex(t.lobe, lf.width()),
                value: lf.to_f64(t.lobe as i128),
            },
            out: Bits {
                bits: hex(t.out, of.width()),
                value: of.to_f64(t.out as i128),
            },
            f64: F64Refs {
                cs16: cs,
                cos_n: cn,
                out_cs16: cs * scale,
                out_cos_n: cn * scale,
            },
        })
    }

    /// A table for people.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "config {}: x = {} ({}), n = {}{}",
            self.config,
            self.x.value,
            self.x.bits,
            self.n,
            self.nl
                .as_ref()
                .map(|b| format!(", nl = {} ({})", b.value, b.bits))
                .unwrap_or_default()
        );
        let _ = writeln!(s, "{:<6} {:<8} {:>16}  value", "stage", "format", "bits");
        for st in &self.stages {
            let _ = writeln!(
                s,
                "{:<6} {:<8} {:>16}  {:.12}",
                st.name, st.format, st.bits, st.value
            );
        }
        let _ = writeln!(
            s,
            "lobe {:.12}  f64 cs16 {:.12}  cos^n {:.12}",
            self.lobe.value, self.f64.cs16, self.f64.cos_n
        );
        let _ = writeln!(
            s,
            "out  {:.12}  f64 cs16 {:.12}  cos^n {:.12}",
            self.out.value, self.f64.out_cs16, self.f64.out_cos_n
        );
        s
    }
}
