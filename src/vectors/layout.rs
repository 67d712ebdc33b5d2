//! The fields of a vector line, their bit positions, and the three text formats.

use crate::datapath::{Pipeline, StageKind};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// What a field of a vector line holds. Manifests and csv/jsonl keys spell it as `x`, `n`,
/// `nl`, `lobe`, `out` or `tap_<stage>` (`tap_sub`, …, `tap_coef`).
///
/// ```
/// use glint::{datapath::StageKind, vectors::FieldKind};
/// assert_eq!(FieldKind::Tap(StageKind::Sq4).to_string(), "tap_sq4");
/// assert_eq!("nl".parse::<FieldKind>().unwrap(), FieldKind::Nl);
/// assert!("tap_sq5".parse::<FieldKind>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldKind {
    /// The input code x.
    X,
    /// The exponent n (11 bits).
    N,
    /// The N·L input code (modified models only).
    Nl,
    /// The lobe (sq4).
    Lobe,
    /// The output (the last stage).
    Out,
    /// One stage's output (`--taps`).
    Tap(StageKind),
}

impl FieldKind {
    /// The fields that are inputs of the datapath.
    pub fn is_input(self) -> bool {
        matches!(self, FieldKind::X | FieldKind::N | FieldKind::Nl)
    }

    /// Every field kind.
    fn all() -> impl Iterator<Item = FieldKind> {
        use FieldKind::*;
        [X, N, Nl, Lobe, Out]
            .into_iter()
            .chain(StageKind::ALL.into_iter().map(Tap))
    }
}

impl fmt::Display for FieldKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FieldKind::X => f.write_str("x"),
            FieldKind::N => f.write_str("n"),
            FieldKind::Nl => f.write_str("nl"),
            FieldKind::Lobe => f.write_str("lobe"),
            FieldKind::Out => f.write_str("out"),
            FieldKind::Tap(k) => write!(f, "tap_{}", k.name()),
        }
    }
}

impl FromStr for FieldKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<FieldKind, String> {
        FieldKind::all()
            .find(|k| k.to_string() == s)
            .ok_or_else(|| {
                format!("unknown vector field '{s}' (allowed: x, n, nl, lobe, out, tap_<stage>)")
            })
    }
}

serde_as_text!(FieldKind);

/// One field of a vector: what it holds, the bit position of its LSB in the packed line, and
/// its width in bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Field {
    /// What the field holds (serialized as `name`).
    #[serde(rename = "name")]
    pub kind: FieldKind,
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
/// fields do not change. Every layout has `x`, `n`, `lobe` and `out` (see
/// [`Layout::from_fields`]).
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, vectors::{FieldKind, Layout}};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// let l = Layout::new(&p, false);
/// let names: Vec<_> = l.fields().iter().map(|f| f.kind.to_string()).collect();
/// assert_eq!(names, ["x", "n", "lobe", "out"]);
/// // out = UQ8.16 (24 bits), lobe = UQ1.16, n = 11 bits, x = UQ1.16
/// assert_eq!(l.lobe().lsb, 24);
/// assert_eq!(l.field(FieldKind::Nl), None);
/// assert_eq!(l.width(), 17 + 11 + 17 + 24);
/// assert_eq!(l.hex_digits(), 18);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    fields: Vec<Field>,
    width: u32,
}

impl Layout {
    /// The layout of a pipeline's vectors, with or without every stage's tap.
    pub fn new(p: &Pipeline, taps: bool) -> Layout {
        // LSB first: out, lobe, nl, n, x, then the taps from the last stage up.
        let mut lsb_first = vec![
            (FieldKind::Out, p.out_format().width()),
            (FieldKind::Lobe, p.lobe_format().width()),
        ];
        if let Some(s) = &p.nl {
            lsb_first.push((FieldKind::Nl, s.input_frac + 1));
        }
        lsb_first.push((FieldKind::N, 11));
        lsb_first.push((FieldKind::X, p.f_in + 1));
        if taps {
            for s in p.stages().iter().rev() {
                lsb_first.push((FieldKind::Tap(s.kind), s.format.width()));
            }
        }
        let mut lsb = 0;
        let mut fields = Vec::new();
        for (kind, width) in lsb_first {
            fields.push(Field { kind, lsb, width });
            lsb += width;
        }
        fields.reverse();
        Layout { fields, width: lsb }
    }

    /// A layout from a field list (a manifest's), checked: every field 1..=64 bits wide, none
    /// twice, packed MSB first down to bit 0 without gaps, and `x`, `n`, `lobe` and `out`
    /// present. The error says what is wrong.
    pub fn from_fields(fields: Vec<Field>) -> std::result::Result<Layout, String> {
        let mut lsb = 0u32;
        for (i, f) in fields.iter().enumerate().rev() {
            if !(1..=64).contains(&f.width) {
                return Err(format!(
                    "field {} is {} bits wide (allowed 1..=64)",
                    f.kind, f.width
                ));
            }
            if f.lsb != lsb {
                return Err(format!(
                    "field {} starts at bit {}, expected {lsb} (fields are packed MSB first down to bit 0)",
                    f.kind, f.lsb
                ));
            }
            if fields[..i].iter().any(|g| g.kind == f.kind) {
                return Err(format!("field {} is listed twice", f.kind));
            }
            lsb += f.width;
        }
        for k in [FieldKind::X, FieldKind::N, FieldKind::Lobe, FieldKind::Out] {
            if !fields.iter().any(|f| f.kind == k) {
                return Err(format!("there is no field {k}"));
            }
        }
        Ok(Layout { fields, width: lsb })
    }

    /// The fields, MSB first.
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The packed width in bits (the sum of the field widths).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The field of a kind, if the layout has it.
    pub fn field(&self, kind: FieldKind) -> Option<Field> {
        self.fields.iter().find(|f| f.kind == kind).copied()
    }

    /// A field every layout has (`x`, `n`, `lobe`, `out`: checked when it was made).
    fn required(&self, kind: FieldKind) -> Field {
        self.field(kind)
            .expect("Layout::new and Layout::from_fields give x, n, lobe and out")
    }

    /// The `x` field.
    pub fn x(&self) -> Field {
        self.required(FieldKind::X)
    }

    /// The `n` field.
    pub fn n(&self) -> Field {
        self.required(FieldKind::N)
    }

    /// The `lobe` field.
    pub fn lobe(&self) -> Field {
        self.required(FieldKind::Lobe)
    }

    /// The `out` field.
    pub fn out(&self) -> Field {
        self.required(FieldKind::Out)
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
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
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
