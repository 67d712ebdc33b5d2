//! `glint verify`: compare a testbench's results file with a golden set.

use super::hex::hex_field;
use super::layout::{Field, FieldKind, VecFormat};
use super::{sha256_hex, Manifest};
use crate::error::{Error, Result};
use std::path::Path;
use std::str::FromStr;

/// How many mismatch lines a report keeps.
pub const MAX_LISTED: usize = 20;

/// Which fields a DUT results file holds per line (packed MSB first like the golden file).
///
/// ```
/// use glint::vectors::DutFields;
/// assert_eq!("lobe,out".parse::<DutFields>().unwrap(), DutFields::LobeOut);
/// assert!("x".parse::<DutFields>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DutFields {
    /// Decided from the number of hex digits of the first line.
    #[default]
    Auto,
    /// The golden layout (every field, compared in full).
    All,
    /// `[lobe][out]`, `out` at bit 0.
    LobeOut,
    /// `[out]` only.
    Out,
}

impl FromStr for DutFields {
    type Err = Error;
    fn from_str(s: &str) -> Result<DutFields> {
        match s {
            "auto" => Ok(DutFields::Auto),
            "all" => Ok(DutFields::All),
            "lobe,out" | "lobe-out" => Ok(DutFields::LobeOut),
            "out" => Ok(DutFields::Out),
            _ => Err(Error::Invalid(format!(
                "unknown --fields '{s}' (allowed: auto, all, lobe,out, out)"
            ))),
        }
    }
}

/// The outcome of a verification.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VerifyReport {
    /// Vectors compared.
    pub vectors: u64,
    /// Vectors that differ.
    pub mismatches: u64,
    /// The first [`MAX_LISTED`] mismatches as `line: inputs => dut expected`.
    pub listed: Vec<String>,
    /// The DUT layout used.
    pub fields: DutFields,
}

/// Non-empty, non-comment lines with their 1-based line numbers (`//` comments stripped).
fn vector_lines(text: &[u8]) -> Vec<(usize, &[u8])> {
    let mut v = Vec::new();
    for (i, line) in text.split(|&b| b == b'\n').enumerate() {
        let line = match line.windows(2).position(|w| w == b"//") {
            Some(k) => &line[..k],
            None => line,
        };
        let line = line.trim_ascii();
        if !line.is_empty() {
            v.push((i + 1, line));
        }
    }
    v
}

fn read(path: &Path, what: &str) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::Invalid(format!("{what} {}: {e}", path.display())))
}

fn show(f: &Field, v: u64) -> String {
    if f.kind == FieldKind::N {
        format!("n={v}")
    } else {
        format!("{}=0x{:0w$x}", f.kind, v, w = f.width.div_ceil(4) as usize)
    }
}

/// Compare the DUT results file `dut` with the golden set of the manifest `golden`.
///
/// Errors (exit status 2): an unreadable manifest or file, a golden file whose SHA-256 is not
/// the manifest's, a DUT file with fewer (truncated) or more vectors than the set, lines of
/// the wrong width or with characters other than hex digits (an `x`/`z` digit in a DUT line
/// is a mismatch, not an error).
pub fn verify(golden: &Path, dut: &Path, fields: DutFields) -> Result<VerifyReport> {
    let m = Manifest::load(golden)?;
    if m.format != VecFormat::Readmemh {
        return Err(Error::Invalid(format!(
            "{}: verify needs a readmemh golden set, this one is {}",
            golden.display(),
            m.format
        )));
    }
    let gpath = golden.parent().unwrap_or(Path::new(".")).join(&m.data.file);
    let gbytes = read(&gpath, "golden file")?;
    let gsha = sha256_hex(&gbytes);
    if gsha != m.data.sha256 {
        return Err(Error::Invalid(format!(
            "golden file {}: SHA-256 {gsha} is not the manifest's {} (the golden set is damaged; regenerate it)",
            gpath.display(),
            m.data.sha256
        )));
    }
    let glines = vector_lines(&gbytes);
    let digits = m.hex_digits as usize;
    if glines.len() as u64 != m.count || glines.iter().any(|(_, l)| l.len() != digits) {
        return Err(Error::Invalid(format!(
            "golden file {}: not {} lines of {digits} hex digits",
            gpath.display(),
            m.count
        )));
    }
    let layout = m
        .layout()
        .map_err(|e| Error::Invalid(format!("{}: {e}", golden.display())))?;
    let (out, lobe) = (layout.out(), layout.lobe());
    let dbytes = read(dut, "DUT file")?;
    let dlines = vector_lines(&dbytes);
    if (dlines.len() as u64) < m.count {
        return Err(Error::Invalid(format!(
            "DUT file {}: {} vectors, the golden set has {} (truncated?)",
            dut.display(),
            dlines.len(),
            m.count
        )));
    }
    if dlines.len() as u64 > m.count {
        return Err(Error::Invalid(format!(
            "DUT file {}: {} vectors, more than the golden set's {} (line {} is the first extra one)",
            dut.display(),
            dlines.len(),
            m.count,
            dlines[m.count as usize].0
        )));
    }
    let d_all = digits;
    let d_lo = (lobe.width + out.width).div_ceil(4) as usize;
    let d_o = out.width.div_ceil(4) as usize;
    let fields = match fields {
        DutFields::Auto => {
            let w = dlines[0].1.len();
            if w == d_all {
                DutFields::All
            } else if w == d_lo {
                DutFields::LobeOut
            } else if w == d_o {
                DutFields::Out
            } else {
                return Err(Error::Invalid(format!(
                    "DUT file {} line {}: {w} hex digits; expected {d_all} (all fields), {d_lo} (lobe out) or {d_o} (out)",
                    dut.display(),
                    dlines[0].0
                )));
            }
        }
        f => f,
    };
    // (field as in the golden layout, its LSB in the DUT line)
    let cmp: Vec<(Field, u32)> = match fields {
        DutFields::All => layout.fields().iter().map(|f| (*f, f.lsb)).collect(),
        DutFields::LobeOut => vec![(lobe, out.width), (out, 0)],
        _ => vec![(out, 0)],
    };
    let want = match fields {
        DutFields::All => d_all,
        DutFields::LobeOut => d_lo,
        _ => d_o,
    };
    let inputs: Vec<&Field> = layout
        .fields()
        .iter()
        .filter(|f| f.kind.is_input())
        .collect();
    let mut report = VerifyReport {
        vectors: m.count,
        mismatches: 0,
        listed: Vec::new(),
        fields,
    };
    for ((ln, d), (_, g)) in dlines.iter().zip(&glines) {
        if d.len() != want {
            return Err(Error::Invalid(format!(
                "DUT file {} line {ln}: {} hex digits, expected {want}",
                dut.display(),
                d.len()
            )));
        }
        if let Some(c) = d
            .iter()
            .find(|c| !c.is_ascii_hexdigit() && !b"xXzZ".contains(c))
        {
            return Err(Error::Invalid(format!(
                "DUT file {} line {ln}: '{}' is not a hex digit",
                dut.display(),
                *c as char
            )));
        }
        let mut got = Vec::new();
        let mut exp = Vec::new();
        for (f, dlsb) in &cmp {
            let e = hex_field(g, f.lsb, f.width).unwrap();
            match hex_field(d, *dlsb, f.width) {
                Some(v) if v == e => {}
                Some(v) => {
                    got.push(show(f, v));
                    exp.push(show(f, e));
                }
                None => {
                    got.push(format!("{}=X", f.kind));
                    exp.push(show(f, e));
                }
            }
        }
        if got.is_empty() {
            continue;
        }
        report.mismatches += 1;
        if report.listed.len() < MAX_LISTED {
            let ins: Vec<String> = inputs
                .iter()
                .map(|f| show(f, hex_field(g, f.lsb, f.width).unwrap()))
                .collect();
            report.listed.push(format!(
                "{ln}: {} => {} expected {}",
                ins.join(" "),
                got.join(" "),
                exp.join(" ")
            ));
        }
    }
    Ok(report)
}
