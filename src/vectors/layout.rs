//! The fields of a vector line, their bit positions, and the three text formats.

use crate::datapath::Pipeline;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One field of a vector: its name, the bit position of its LSB in the packed line, and its
/// width in bits.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Field {
    /// `x`, `n`, `nl`, `lobe`, `out` or `tap_<stage>`.
    pub name: String,
    /// Bit position of the field's LSB in the packed line.
    pub lsb: u32,
    /// Width in bits (≤ 64).
    pub width: u32,
}

/// The fields of a vector line, MSB first, and the packed width.
///
/// Without taps the layout is the default of `hdl_ref/tb_cs16.v`:
/// `[x][n][nl (modified models only)][lobe][out]`, `out` at bit 0. With taps, one field per
/// stage (`tap_sub`, `tap_mul`, …) sits above `x`, so the positions of the five testbench
/// fields do not change.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, vectors::Layout};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let l = Layout::new(&p, false);
/// let names: Vec<_> = l.fields.iter().map(|f| f.name.as_str()).collect();
/// assert_eq!(names, ["x", "n", "lobe", "out"]);
/// // out = UQ8.16 (24 bits), lobe = UQ1.16, n = 11 bits, x = UQ1.16
/// assert_eq!(l.field("lobe").unwrap().lsb, 24);
/// assert_eq!(l.width, 17 + 11 + 17 + 24);
/// assert_eq!(l.hex_digits(), 18);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The fields, MSB first.
    pub fields: Vec<Field>,
    /// The packed width in bits (the sum of the field widths).
    pub width: u32,
}

impl Layout {
    /// The layout of a pipeline's vectors, with or without every stage's tap.
    pub fn new(p: &Pipeline, taps: bool) -> Layout {
        // LSB first: out, lobe, nl, n, x, then the taps from the last stage up.
        let mut lsb_first: Vec<(String, u32)> = vec![
            ("out".into(), p.out_format().width()),
            ("lobe".into(), p.lobe_format().width()),
        ];
        if let Some(s) = &p.nl {
            lsb_first.push(("nl".into(), s.input_frac + 1));
        }
        lsb_first.push(("n".into(), 11));
        lsb_first.push(("x".into(), p.f_in + 1));
        if taps {
            for s in p.stages().iter().rev() {
                lsb_first.push((format!("tap_{}", s.kind.name()), s.format.width()));
            }
        }
        let mut lsb = 0;
        let mut fields = Vec::new();
        for (name, width) in lsb_first {
            fields.push(Field { name, lsb, width });
            lsb += width;
        }
        fields.reverse();
        Layout { fields, width: lsb }
    }

    /// A field by name.
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Hex digits per line: ⌈width / 4⌉.
    pub fn hex_digits(&self) -> u32 {
        self.width.div_ceil(4)
    }
}

/// The text format of a vector file.
///
/// ```
/// use glint::vectors::VecFormat;
/// assert_eq!("readmemh".parse::<VecFormat>().unwrap(), VecFormat::Readmemh);
/// assert_eq!(VecFormat::Jsonl.extension(), "jsonl");
/// assert!("xml".parse::<VecFormat>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum VecFormat {
    /// One packed hex word per line, for `$readmemh` (file `NAME.hex`).
    #[default]
    Readmemh,
    /// A header line with the field names, then one line of decimal values per vector.
    Csv,
    /// One JSON object of decimal values per line.
    Jsonl,
}

impl VecFormat {
    /// The config/CLI name.
    pub fn name(self) -> &'static str {
        match self {
            VecFormat::Readmemh => "readmemh",
            VecFormat::Csv => "csv",
            VecFormat::Jsonl => "jsonl",
        }
    }

    /// The data file's extension.
    pub fn extension(self) -> &'static str {
        match self {
            VecFormat::Readmemh => "hex",
            VecFormat::Csv => "csv",
            VecFormat::Jsonl => "jsonl",
        }
    }
}

impl fmt::Display for VecFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for VecFormat {
    type Err = Error;
    fn from_str(s: &str) -> Result<VecFormat> {
        match s {
            "readmemh" | "hex" => Ok(VecFormat::Readmemh),
            "csv" => Ok(VecFormat::Csv),
            "jsonl" => Ok(VecFormat::Jsonl),
            _ => Err(Error::Invalid(format!(
                "unknown vector format '{s}' (allowed: readmemh, csv, jsonl)"
            ))),
        }
    }
}
