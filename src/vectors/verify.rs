//! `glint verify`: compare a testbench's results file with a golden set — reading and
//! checking both files, comparing line by line, reporting the mismatches.

use super::hex::hex_field;
use super::layout::{Field, FieldKind, Layout, VecFormat};
use super::Manifest;
use crate::error::{Error, Result};
use crate::io::read::{open_regular, Lines};
use sha2::{Digest, Sha256};
use std::io::Read;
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

/// The manifest of a readmemh golden set (checked against its config, see
/// [`Manifest::load`]), its layout, and its data file opened: a regular file of exactly
/// `count` lines of `hex_digits` digits (checked by its length before anything is read).
fn load_golden(golden: &Path) -> Result<(Manifest, Layout, PathBuf, std::fs::File)> {
    let m = Manifest::load(golden)?;
    let (_, layout) = m.derived().map_err(Error::Invalid)?;
    if m.format != VecFormat::Readmemh {
        return Err(Error::Invalid(format!(
            "{}: verify needs a readmemh golden set, this one is {}",
            golden.display(),
            m.format
        )));
    }
    let gpath = golden.parent().unwrap_or(Path::new(".")).join(&m.data.file);
    let (f, len) = open_regular(&gpath, "golden file")?;
    let want = m.count * (m.hex_digits as u64 + 1);
    if len != want {
        return Err(Error::Invalid(format!(
            "golden file {}: {len} bytes, not {} lines of {} hex digits ({want} bytes; the golden set is damaged, regenerate it)",
            gpath.display(),
            m.count,
            m.hex_digits
        )));
    }
    Ok((m, layout, gpath, f))
}

/// A reader that hashes what it reads.
struct Hashing<R> {
    r: R,
    h: Sha256,
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.r.read(buf)?;
        self.h.update(&buf[..n]);
        Ok(n)
    }
}

/// The next golden line: `hex_digits` lowercase or uppercase hex digits.
fn golden_line<'a, R: std::io::BufRead>(
    g: &'a mut Lines<R>,
    gpath: &Path,
    digits: usize,
) -> Result<&'a [u8]> {
    let bad = |ln: usize| {
        Error::Invalid(format!(
            "golden file {} line {ln}: not {digits} hex digits (the golden set is damaged; regenerate it)",
            gpath.display()
        ))
    };
    match g.next_raw()? {
        Some((ln, l)) if l.len() != digits || !l.iter().all(u8::is_ascii_hexdigit) => Err(bad(ln)),
        Some((_, l)) => Ok(l),
        None => Err(bad(0)),
    }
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
/// Both files are read line by line (memory independent of their size). The layout comes
/// from the manifest's config (a manifest whose fields, widths or names disagree with its
/// config, or whose `manifest_sha256` is not its content's hash, is refused), so a report
/// with 0 mismatches means every vector of the set was compared on every field it defines.
///
/// Errors (exit status 2): an unreadable or inconsistent manifest or file, a golden file
/// whose length or SHA-256 is not the manifest's, a DUT file with fewer (truncated) or more
/// vectors than the set, lines of the wrong width or with characters other than hex digits
/// (an `x`/`z` digit in a DUT line is a mismatch, not an error).
pub fn verify(golden: &Path, dut: &Path, fields: DutFields) -> Result<VerifyReport> {
    let (m, layout, gpath, gfile) = load_golden(golden)?;
    let mut g = Lines::new(
        Hashing {
            r: gfile,
            h: Sha256::new(),
        },
        format!("golden file {}", gpath.display()),
    );
    let (dfile, _) = open_regular(dut, "DUT file")?;
    let mut d = Lines::new(dfile, format!("DUT file {}", dut.display()));
    let digits = m.hex_digits as usize;
    let inputs: Vec<Field> = layout
        .fields()
        .iter()
        .filter(|f| f.kind.is_input())
        .copied()
        .collect();
    let mut dl: Option<DutLayout> = None;
    let mut mismatches = 0u64;
    let mut listed = Vec::new();
    for i in 0..m.count {
        let gl = golden_line(&mut g, &gpath, digits)?;
        let Some((ln, dline)) = d.next_vector()? else {
            return Err(Error::Invalid(format!(
                "DUT file {}: {i} vectors, the golden set has {} (truncated?)",
                dut.display(),
                m.count
            )));
        };
        if dl.is_none() {
            dl = Some(DutLayout::new(&layout, fields, dut, Some((ln, dline)))?);
        }
        let dlay = dl.as_ref().expect("set above");
        check_dut_line(dut, ln, dline, dlay.digits)?;
        let (got, exp) = compare_line(&dlay.compared, dline, gl);
        if got.is_empty() {
            continue;
        }
        mismatches += 1;
        if listed.len() < MAX_LISTED {
            listed.push(listing(ln, &inputs, gl, &got, &exp));
        }
    }
    if let Some((ln, _)) = d.next_vector()? {
        return Err(Error::Invalid(format!(
            "DUT file {}: more vectors than the golden set's {} (line {ln} is the first extra one)",
            dut.display(),
            m.count
        )));
    }
    if g.next_raw()?.is_some() {
        return Err(Error::Invalid(format!(
            "golden file {}: more than {} lines",
            gpath.display(),
            m.count
        )));
    }
    let gsha = super::manifest::sha_hex(g.into_inner().into_inner().h);
    if gsha != m.data.sha256 {
        return Err(Error::Invalid(format!(
            "golden file {}: SHA-256 {gsha} is not the manifest's {} (the golden set is damaged; regenerate it)",
            gpath.display(),
            m.data.sha256
        )));
    }
    let dl = match dl {
        Some(dl) => dl,
        None => DutLayout::new(&layout, fields, dut, None)?,
    };
    Ok(VerifyReport {
        vectors: m.count,
        mismatches,
        listed,
        fields: dl.fields,
    })
}
