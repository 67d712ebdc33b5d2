//! `glint verify`: compare a testbench's results file with a golden set — reading and
//! checking both files, comparing line by line, reporting the mismatches.

use super::hex::hex_field;
use super::layout::{Field, FieldKind, Layout, VecFormat};
use super::{sha256_hex, Manifest};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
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

// ---- reading and parsing -------------------------------------------------------------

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

/// The manifest of a readmemh golden set and its data file (read, its SHA-256 checked).
fn load_golden(golden: &Path) -> Result<(Manifest, PathBuf, Vec<u8>)> {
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
    Ok((m, gpath, gbytes))
}

/// The golden lines: exactly `count` lines of `hex_digits` digits each.
fn golden_lines<'a>(
    m: &Manifest,
    gpath: &Path,
    gbytes: &'a [u8],
) -> Result<Vec<(usize, &'a [u8])>> {
    let glines = vector_lines(gbytes);
    let digits = m.hex_digits as usize;
    if glines.len() as u64 != m.count || glines.iter().any(|(_, l)| l.len() != digits) {
        return Err(Error::Invalid(format!(
            "golden file {}: not {} lines of {digits} hex digits",
            gpath.display(),
            m.count
        )));
    }
    Ok(glines)
}

/// The DUT lines: exactly `count` of them.
fn dut_lines<'a>(dut: &Path, dbytes: &'a [u8], count: u64) -> Result<Vec<(usize, &'a [u8])>> {
    let dlines = vector_lines(dbytes);
    if (dlines.len() as u64) < count {
        return Err(Error::Invalid(format!(
            "DUT file {}: {} vectors, the golden set has {count} (truncated?)",
            dut.display(),
            dlines.len(),
        )));
    }
    if dlines.len() as u64 > count {
        return Err(Error::Invalid(format!(
            "DUT file {}: {} vectors, more than the golden set's {count} (line {} is the first extra one)",
            dut.display(),
            dlines.len(),
            dlines[count as usize].0
        )));
    }
    Ok(dlines)
}

/// A DUT line has `want` digits, each a hex digit or `x`/`z` (an unknown, compared as a
/// mismatch).
fn check_dut_line(dut: &Path, ln: usize, d: &[u8], want: usize) -> Result<()> {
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
    Ok(())
}

// ---- comparing --------------------------------------------------------------------------

/// What a DUT line holds and where: the fields compared (as in the golden layout) with
/// their LSB in the DUT line, and the digits per line.
struct DutLayout {
    fields: DutFields,
    compared: Vec<(Field, u32)>,
    digits: usize,
}

impl DutLayout {
    /// The DUT layout for `fields`; `Auto` is decided by the width of the first DUT line.
    fn new(
        layout: &Layout,
        fields: DutFields,
        dut: &Path,
        first: Option<(usize, &[u8])>,
    ) -> Result<Self> {
        let (out, lobe) = (layout.out(), layout.lobe());
        let d_all = layout.hex_digits() as usize;
        let d_lo = (lobe.width + out.width).div_ceil(4) as usize;
        let d_o = out.width.div_ceil(4) as usize;
        let fields = match (fields, first) {
            (DutFields::Auto, None) => {
                return Err(Error::Invalid(format!(
                    "DUT file {}: no vectors to decide --fields auto from (the golden set is empty)",
                    dut.display()
                )))
            }
            (DutFields::Auto, Some(first)) => match first.1.len() {
                w if w == d_all => DutFields::All,
                w if w == d_lo => DutFields::LobeOut,
                w if w == d_o => DutFields::Out,
                w => {
                    return Err(Error::Invalid(format!(
                        "DUT file {} line {}: {w} hex digits; expected {d_all} (all fields), {d_lo} (lobe out) or {d_o} (out)",
                        dut.display(),
                        first.0
                    )))
                }
            },
            (f, _) => f,
        };
        let (compared, digits) = match fields {
            DutFields::All => (layout.fields().iter().map(|f| (*f, f.lsb)).collect(), d_all),
            DutFields::LobeOut => (vec![(lobe, out.width), (out, 0)], d_lo),
            _ => (vec![(out, 0)], d_o),
        };
        Ok(DutLayout {
            fields,
            compared,
            digits,
        })
    }
}

/// The fields of one vector where the DUT differs from the golden line: (DUT, expected)
/// values as shown in the report; empty when they agree.
fn compare_line(compared: &[(Field, u32)], d: &[u8], g: &[u8]) -> (Vec<String>, Vec<String>) {
    let mut got = Vec::new();
    let mut exp = Vec::new();
    for (f, dlsb) in compared {
        let e = hex_field(g, f.lsb, f.width).expect("golden lines are hex");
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
    (got, exp)
}

// ---- reporting --------------------------------------------------------------------------

/// A field's value as the report shows it: `n=300`, `out=0x01a2`.
fn show(f: &Field, v: u64) -> String {
    if f.kind == FieldKind::N {
        format!("n={v}")
    } else {
        format!("{}=0x{:0w$x}", f.kind, v, w = f.width.div_ceil(4) as usize)
    }
}

/// A listed mismatch: `line: inputs => dut expected`.
fn listing(ln: usize, inputs: &[Field], g: &[u8], got: &[String], exp: &[String]) -> String {
    let ins: Vec<String> = inputs
        .iter()
        .map(|f| {
            show(
                f,
                hex_field(g, f.lsb, f.width).expect("golden lines are hex"),
            )
        })
        .collect();
    format!(
        "{ln}: {} => {} expected {}",
        ins.join(" "),
        got.join(" "),
        exp.join(" ")
    )
}

/// Compare the DUT results file `dut` with the golden set of the manifest `golden`.
///
/// Errors (exit status 2): an unreadable manifest or file, a golden file whose SHA-256 is not
/// the manifest's, a DUT file with fewer (truncated) or more vectors than the set, lines of
/// the wrong width or with characters other than hex digits (an `x`/`z` digit in a DUT line
/// is a mismatch, not an error).
pub fn verify(golden: &Path, dut: &Path, fields: DutFields) -> Result<VerifyReport> {
    let (m, gpath, gbytes) = load_golden(golden)?;
    let glines = golden_lines(&m, &gpath, &gbytes)?;
    let layout = m
        .layout()
        .map_err(|e| Error::Invalid(format!("{}: {e}", golden.display())))?;
    let dbytes = read(dut, "DUT file")?;
    let dlines = dut_lines(dut, &dbytes, m.count)?;
    let dl = DutLayout::new(&layout, fields, dut, dlines.first().copied())?;
    let inputs: Vec<Field> = layout
        .fields()
        .iter()
        .filter(|f| f.kind.is_input())
        .copied()
        .collect();
    let mut report = VerifyReport {
        vectors: m.count,
        mismatches: 0,
        listed: Vec::new(),
        fields: dl.fields,
    };
    for (&(ln, d), &(_, g)) in dlines.iter().zip(&glines) {
        check_dut_line(dut, ln, d, dl.digits)?;
        let (got, exp) = compare_line(&dl.compared, d, g);
        if got.is_empty() {
            continue;
        }
        report.mismatches += 1;
        if report.listed.len() < MAX_LISTED {
            report.listed.push(listing(ln, &inputs, g, &got, &exp));
        }
    }
    Ok(report)
}
