//! `glint verify`: compare a testbench's results with a golden set — reading and checking
//! both files (readmemh hex, csv or jsonl, each format on either side), comparing vector by
//! vector (exactly, or within a tolerance in LSB), and reporting: the mismatches, per field
//! the histogram of differences, and the whole outcome as JSON or JUnit XML.

use super::layout::{FieldKind, Layout, VecFormat};
use super::read::{HexColumns, VecLines};
use super::{generate, Manifest};
use crate::error::{Error, Result};
use crate::io::read::{open_regular, Lines};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Read;
use std::path::Path;
use std::str::FromStr;

/// How many mismatch lines a report keeps (and how many per field).
pub const MAX_LISTED: usize = 20;

/// Which fields a hex DUT results file holds per line (packed MSB first like the golden
/// file). A csv or jsonl DUT file names its fields itself (a header, keys).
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

/// How to read and compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VerifyOptions {
    /// The fields of a hex DUT file (`Auto` for csv and jsonl, which name theirs).
    pub fields: DutFields,
    /// The DUT file's format; `None`: detected from its first line (`{` jsonl, hex digits
    /// hex, otherwise a csv header).
    pub dut_format: Option<VecFormat>,
    /// A result field (lobe, out, taps) matches when |DUT − golden| ≤ this many LSB; inputs
    /// the DUT echoes (x, n, nl) always match exactly. 0: exact.
    pub tolerance_lsb: u64,
}

/// The outcome for one compared field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldReport {
    /// The field (its manifest name).
    pub kind: FieldKind,
    /// Vectors where it is a mismatch (beyond the tolerance, unknown, or a differing input).
    pub mismatches: u64,
    /// Vectors where the DUT's value is unknown (`x`/`z`).
    pub unknown: u64,
    /// Vectors where it differs but within the tolerance.
    pub within_tolerance: u64,
    /// DUT − golden in LSB → vectors, for |difference| ≤ `VerifyReport::span` (result
    /// fields only; the known values).
    pub histogram: BTreeMap<i64, u64>,
    /// Vectors whose difference is below −span, and above +span.
    pub beyond: (u64, u64),
    /// The largest |DUT − golden| in LSB over the known values.
    pub max_abs_diff: u128,
    /// The first [`MAX_LISTED`] mismatches of this field, as listed.
    pub first: Vec<String>,
}

/// The outcome of a verification.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VerifyReport {
    /// The set's name (its config's).
    pub set: String,
    /// The golden data read (its file, or that it was regenerated from the manifest).
    pub golden: String,
    /// The DUT file read.
    pub dut: String,
    /// The formats of the golden data and of the DUT file.
    pub formats: (VecFormat, VecFormat),
    /// Vectors compared.
    pub vectors: u64,
    /// Vectors that differ on any field.
    pub mismatches: u64,
    /// The first [`MAX_LISTED`] mismatches as `vector V: inputs => dut expected golden`
    /// (V numbers the vectors from 1 in file order; the DUT's line when it is another).
    pub listed: Vec<String>,
    /// The tolerance applied, in LSB.
    pub tolerance_lsb: u64,
    /// The histograms' range: differences within ±span are counted one by one.
    pub span: u64,
    /// The compared fields, in the DUT's order.
    pub fields: Vec<FieldReport>,
}

// ---- the golden data ------------------------------------------------------------------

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

/// The data of a set regenerated from its manifest on another thread, read as a stream
/// (memory independent of the set's size).
struct Regenerated {
    rx: std::sync::mpsc::Receiver<Vec<u8>>,
    buf: Vec<u8>,
    pos: usize,
}

impl Read for Regenerated {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        while self.pos == self.buf.len() {
            match self.rx.recv() {
                Ok(b) => (self.buf, self.pos) = (b, 0),
                Err(_) => return Ok(0),
            }
        }
        let n = out.len().min(self.buf.len() - self.pos);
        out[..n].copy_from_slice(&self.buf[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

/// The manifest of a golden set (checked against its config, see [`Manifest::load`]), its
/// layout, a name for its data in messages, and its data: the data file (a regular file; a
/// readmemh file of exactly `count` lines of `hex_digits` digits, checked by its length), or,
/// for a streamed set (`data.file` is `-`), the data regenerated from the config.
fn load_golden(golden: &Path) -> Result<(Manifest, Layout, String, Box<dyn Read + Send>)> {
    let m = Manifest::load(golden)?;
    let (p, layout) = m.derived().map_err(Error::Invalid)?;
    if m.data.file == "-" {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(4);
        let spec = m.spec();
        std::thread::spawn(move || {
            generate(&p, &spec, |b| {
                tx.send(b.to_vec())
                    .map_err(|_| Error::Invalid("the comparison ended".into()))
            })
        });
        let what = format!("golden data (regenerated from {})", golden.display());
        let r = Regenerated {
            rx,
            buf: Vec::new(),
            pos: 0,
        };
        return Ok((m, layout, what, Box::new(r)));
    }
    let gpath = golden.parent().unwrap_or(Path::new(".")).join(&m.data.file);
    let (f, len) = open_regular(&gpath, "golden file")?;
    let want = m.count * (m.hex_digits as u64 + 1);
    if m.format == VecFormat::Readmemh && len != want {
        return Err(Error::Invalid(format!(
            "golden file {}: {len} bytes, not {} lines of {} hex digits ({want} bytes; the golden set is damaged, regenerate it)",
            gpath.display(),
            m.count,
            m.hex_digits
        )));
    }
    Ok((
        m,
        layout,
        format!("golden file {}", gpath.display()),
        Box::new(f),
    ))
}

/// The columns of a hex DUT line of `width` digits (line `ln`): (kind, lsb, width) each, and
/// the digits per line; `Auto` is decided by the width.
fn hex_columns(
    layout: &Layout,
    fields: DutFields,
    what: &str,
    ln: usize,
    width: usize,
) -> Result<HexColumns> {
    let (out, lobe) = (layout.out(), layout.lobe());
    let d_all = layout.hex_digits() as usize;
    let d_lo = (lobe.width + out.width).div_ceil(4) as usize;
    let d_o = out.width.div_ceil(4) as usize;
    let fields = match fields {
        DutFields::Auto => match width {
            w if w == d_all => DutFields::All,
            w if w == d_lo => DutFields::LobeOut,
            w if w == d_o => DutFields::Out,
            w => {
                return Err(Error::Invalid(format!(
                    "{what} line {ln}: {w} hex digits; expected {d_all} (all fields), {d_lo} (lobe, out) or {d_o} (out)"
                )))
            }
        },
        f => f,
    };
    Ok(match fields {
        DutFields::All => (
            layout
                .fields()
                .iter()
                .map(|f| (f.kind, f.lsb, f.width))
                .collect(),
            d_all,
        ),
        DutFields::LobeOut => (
            vec![
                (FieldKind::Lobe, out.width, lobe.width),
                (FieldKind::Out, 0, out.width),
            ],
            d_lo,
        ),
        _ => (vec![(FieldKind::Out, 0, out.width)], d_o),
    })
}

// ---- reporting --------------------------------------------------------------------------

/// A field's value as the report shows it: `n=300`, `out=0x01a2`, `out=X`.
fn show(kind: FieldKind, width: u32, v: Option<u64>) -> String {
    match v {
        None => format!("{kind}=X"),
        Some(v) if kind == FieldKind::N => format!("n={v}"),
        Some(v) => format!("{kind}=0x{v:0w$x}", w = width.div_ceil(4) as usize),
    }
}

/// Compare the DUT results file `dut` (`-`: standard input) with the golden set of the
/// manifest `golden`.
///
/// Both files are read line by line (memory independent of their size). The layout comes
/// from the manifest's config (a manifest whose fields, widths or names disagree with its
/// config, or whose `manifest_sha256` is not its content's hash, is refused), so a report
/// with 0 mismatches means every vector of the set was compared on every field the DUT
/// file gives. A streamed set's golden data (`glint vectors --out -`) is regenerated from its
/// config and checked against the manifest's SHA-256 like a file.
///
/// Errors (exit status 2): an unreadable or inconsistent manifest or file, golden data whose
/// length or SHA-256 is not the manifest's, a DUT file with fewer (truncated) or more
/// vectors than the set, a DUT header or key that is not a field of the set, lines of the
/// wrong width, values that are not integers (an `x`/`z` value in a DUT line is a mismatch,
/// not an error).
pub fn verify(golden: &Path, dut: &Path, opts: &VerifyOptions) -> Result<VerifyReport> {
    if dut == Path::new("-") {
        return verify_from(
            golden,
            "DUT (standard input)",
            std::io::stdin().lock(),
            opts,
        );
    }
    let (f, _) = open_regular(dut, "DUT file")?;
    verify_from(golden, &format!("DUT file {}", dut.display()), f, opts)
}

/// [`verify`] with the DUT results read from `dut`, named `what` in messages. The DUT's first
/// line is read before the manifest is opened.
pub fn verify_from(
    golden: &Path,
    what: &str,
    dut: impl Read,
    opts: &VerifyOptions,
) -> Result<VerifyReport> {
    let mut dlines = Lines::new(dut, what.to_string());
    let first = VecLines::peek(&mut dlines)?;
    let (m, layout, gwhat, gdata) = load_golden(golden)?;
    let hashing = Hashing {
        r: gdata,
        h: Sha256::new(),
    };
    let mut g = VecLines::golden(
        Lines::new(hashing, gwhat.clone()),
        gwhat.clone(),
        m.format,
        &layout,
    )?;
    let mut d = VecLines::dut(
        dlines,
        what.to_string(),
        first,
        opts.dut_format,
        &layout,
        |ln, w| hex_columns(&layout, opts.fields, what, ln, w),
    )?;
    if opts.fields != DutFields::Auto && d.format != VecFormat::Readmemh {
        return Err(Error::Invalid(format!(
            "{what}: fields {:?} are for a hex DUT file; this one is {} and names its fields ({})",
            opts.fields,
            d.format,
            names(&d.kinds)
        )));
    }
    let fields = layout.fields();
    let at: Vec<usize> = d
        .kinds
        .iter()
        .map(|k| {
            fields
                .iter()
                .position(|f| f.kind == *k)
                .expect("a layout field")
        })
        .collect();
    let inputs: Vec<usize> = (0..fields.len())
        .filter(|&i| fields[i].kind.is_input())
        .collect();
    let k = opts.tolerance_lsb as i128;
    let span = (2 * opts.tolerance_lsb).max(8);
    let mut reports: Vec<FieldReport> = d
        .kinds
        .iter()
        .map(|&kind| FieldReport {
            kind,
            mismatches: 0,
            unknown: 0,
            within_tolerance: 0,
            histogram: BTreeMap::new(),
            beyond: (0, 0),
            max_abs_diff: 0,
            first: Vec::new(),
        })
        .collect();
    let mut gv = vec![None; fields.len()];
    let mut dv = vec![None; d.kinds.len()];
    let mut bad = vec![false; d.kinds.len()];
    let mut mismatches = 0u64;
    let mut listed = Vec::new();
    for v in 1..=m.count {
        if g.next(&mut gv)?.is_none() {
            return Err(Error::Invalid(format!(
                "{gwhat}: {} vectors, the manifest says {} (the golden set is damaged; regenerate it)",
                v - 1,
                m.count
            )));
        }
        let Some(ln) = d.next(&mut dv)? else {
            return Err(Error::Invalid(format!(
                "{what}: {} vectors, the golden set has {} (truncated?)",
                v - 1,
                m.count
            )));
        };
        let mut any = false;
        for (j, r) in reports.iter_mut().enumerate() {
            let e = gv[at[j]].expect("golden values are known");
            bad[j] = match dv[j] {
                None => {
                    r.unknown += 1;
                    true
                }
                Some(got) if r.kind.is_input() => got != e,
                Some(got) => {
                    let diff = got as i128 - e as i128;
                    r.max_abs_diff = r.max_abs_diff.max(diff.unsigned_abs());
                    if diff < -(span as i128) {
                        r.beyond.0 += 1;
                    } else if diff > span as i128 {
                        r.beyond.1 += 1;
                    } else {
                        *r.histogram.entry(diff as i64).or_default() += 1;
                    }
                    if diff != 0 && diff.abs() <= k {
                        r.within_tolerance += 1;
                    }
                    diff.abs() > k
                }
            };
            any |= bad[j];
        }
        if !any {
            continue;
        }
        mismatches += 1;
        let line = listing(v, ln, &layout, &inputs, &gv, &at, &dv, &bad, k > 0);
        for (r, _) in reports.iter_mut().zip(&bad).filter(|(_, b)| **b) {
            r.mismatches += 1;
            if r.first.len() < MAX_LISTED {
                r.first.push(line.clone());
            }
        }
        if listed.len() < MAX_LISTED {
            listed.push(line);
        }
    }
    if let Some(ln) = d.next(&mut dv)? {
        return Err(Error::Invalid(format!(
            "{what}: more vectors than the golden set's {} (line {ln} is the first extra one)",
            m.count
        )));
    }
    if g.next(&mut gv)?.is_some() {
        return Err(Error::Invalid(format!(
            "{gwhat}: more than the manifest's {} vectors",
            m.count
        )));
    }
    let dformat = d.format;
    drop(d);
    let gsha = super::manifest::sha_hex(g.into_lines().into_inner().into_inner().h);
    if gsha != m.data.sha256 {
        return Err(Error::Invalid(format!(
            "{gwhat}: SHA-256 {gsha} is not the manifest's {} (the golden set is damaged; regenerate it)",
            m.data.sha256
        )));
    }
    Ok(VerifyReport {
        set: m.config.name.clone(),
        golden: gwhat,
        dut: what.to_string(),
        formats: (m.format, dformat),
        vectors: m.count,
        mismatches,
        listed,
        tolerance_lsb: opts.tolerance_lsb,
        span,
        fields: reports,
    })
}

/// The names of fields, `a, b, c`.
fn names(kinds: &[FieldKind]) -> String {
    kinds
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A listed mismatch: `vector V[ (DUT line L)]: inputs => dut expected golden`, the
/// differing fields only (with their difference in LSB when `diffs`).
#[allow(clippy::too_many_arguments)]
fn listing(
    v: u64,
    ln: usize,
    layout: &Layout,
    inputs: &[usize],
    gv: &[Option<u64>],
    at: &[usize],
    dv: &[Option<u64>],
    bad: &[bool],
    diffs: bool,
) -> String {
    let fields = layout.fields();
    let ins: Vec<String> = inputs
        .iter()
        .map(|&i| show(fields[i].kind, fields[i].width, gv[i]))
        .collect();
    let (mut got, mut exp) = (Vec::new(), Vec::new());
    for j in (0..at.len()).filter(|&j| bad[j]) {
        let f = fields[at[j]];
        let mut s = show(f.kind, f.width, dv[j]);
        if let (true, false, Some(d), Some(e)) = (diffs, f.kind.is_input(), dv[j], gv[at[j]]) {
            let _ = write!(s, " ({:+} LSB)", d as i128 - e as i128);
        }
        got.push(s);
        exp.push(show(f.kind, f.width, gv[at[j]]));
    }
    let line = if ln as u64 == v {
        String::new()
    } else {
        format!(" (DUT line {ln})")
    };
    format!(
        "vector {v}{line}: {} => {} expected {}",
        ins.join(" "),
        got.join(" "),
        exp.join(" ")
    )
}

impl VerifyReport {
    /// True when no vector differs.
    pub fn passed(&self) -> bool {
        self.mismatches == 0
    }

    /// The compared fields, `lobe, out`.
    pub fn field_names(&self) -> String {
        names(&self.fields.iter().map(|f| f.kind).collect::<Vec<_>>())
    }

    /// One line per result field: its differences in LSB (DUT − golden), e.g.
    /// `out: DUT − golden in LSB: -1: 3, 0: 15994, +1: 3` (then beyond ±span and unknowns).
    pub fn histogram_lines(&self) -> Vec<String> {
        self.fields
            .iter()
            .filter(|f| !f.kind.is_input())
            .map(|f| {
                let mut parts: Vec<String> = Vec::new();
                if f.beyond.0 > 0 {
                    parts.push(format!("< -{}: {}", self.span, f.beyond.0));
                }
                parts.extend(f.histogram.iter().map(|(d, c)| {
                    if *d > 0 {
                        format!("+{d}: {c}")
                    } else {
                        format!("{d}: {c}")
                    }
                }));
                if f.beyond.1 > 0 {
                    parts.push(format!("> +{}: {}", self.span, f.beyond.1));
                }
                if f.unknown > 0 {
                    parts.push(format!("X: {}", f.unknown));
                }
                format!(
                    "{}: DUT - golden in LSB: {} (max |difference| {})",
                    f.kind,
                    parts.join(", "),
                    f.max_abs_diff
                )
            })
            .collect()
    }

    /// The summary line: `N vectors, M mismatches; ...`.
    pub fn summary(&self) -> String {
        let tol = if self.tolerance_lsb == 0 {
            "exactly".to_string()
        } else {
            let within: u64 = self.fields.iter().map(|f| f.within_tolerance).sum();
            format!(
                "within ±{} LSB ({within} differing values accepted)",
                self.tolerance_lsb
            )
        };
        format!(
            "{} vectors, {} mismatches; compared {} {tol}; golden {}, DUT {}; vectors are numbered from 1 in file order",
            self.vectors,
            self.mismatches,
            self.field_names(),
            self.formats.0,
            self.formats.1
        )
    }

    /// The outcome as JSON: the set, files, formats, counts, tolerance and per field its
    /// mismatches, unknowns, accepted differences, histogram and first mismatches.
    pub fn to_json(&self) -> serde_json::Value {
        let fields: Vec<serde_json::Value> = self
            .fields
            .iter()
            .map(|f| {
                let hist: Vec<serde_json::Value> = f
                    .histogram
                    .iter()
                    .map(|(d, c)| serde_json::json!({"diff_lsb": d, "count": c}))
                    .collect();
                serde_json::json!({
                    "name": f.kind.to_string(),
                    "input": f.kind.is_input(),
                    "mismatches": f.mismatches,
                    "unknown": f.unknown,
                    "within_tolerance": f.within_tolerance,
                    "histogram": hist,
                    "below_span": f.beyond.0,
                    "above_span": f.beyond.1,
                    "max_abs_diff_lsb": f.max_abs_diff as u64,
                    "first_mismatches": f.first,
                })
            })
            .collect();
        serde_json::json!({
            "set": self.set,
            "golden": self.golden,
            "dut": self.dut,
            "golden_format": self.formats.0,
            "dut_format": self.formats.1,
            "vectors": self.vectors,
            "mismatches": self.mismatches,
            "passed": self.passed(),
            "tolerance_lsb": self.tolerance_lsb,
            "histogram_span_lsb": self.span,
            "numbering": "vectors from 1 in file order",
            "fields": fields,
            "first_mismatches": self.listed,
        })
    }

    /// The outcome as JUnit XML: one test suite for the set, one test case per compared
    /// field, failed when any vector differs on it, its failure listing the first
    /// mismatches.
    pub fn to_junit(&self) -> String {
        let failures = self.fields.iter().filter(|f| f.mismatches > 0).count();
        let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let suite = xml_escape(&format!("glint verify {}", self.set));
        let _ = writeln!(
            x,
            "<testsuites name=\"glint verify\" tests=\"{}\" failures=\"{failures}\" errors=\"0\">",
            self.fields.len()
        );
        let _ = writeln!(
            x,
            "  <testsuite name=\"{suite}\" tests=\"{}\" failures=\"{failures}\" errors=\"0\" skipped=\"0\">",
            self.fields.len()
        );
        x.push_str("    <properties>\n");
        for (k, v) in [
            ("golden", self.golden.clone()),
            ("dut", self.dut.clone()),
            ("vectors", self.vectors.to_string()),
            ("tolerance_lsb", self.tolerance_lsb.to_string()),
            ("numbering", "vectors from 1 in file order".to_string()),
        ] {
            let _ = writeln!(
                x,
                "      <property name=\"{k}\" value=\"{}\"/>",
                xml_escape(&v)
            );
        }
        x.push_str("    </properties>\n");
        let hist = self.histogram_lines();
        for f in &self.fields {
            let name = xml_escape(&format!("field {}", f.kind));
            let class = xml_escape(&format!("glint.verify.{}", self.set));
            let _ = write!(x, "    <testcase classname=\"{class}\" name=\"{name}\"");
            let h = hist
                .iter()
                .find(|l| l.starts_with(&format!("{}: ", f.kind)))
                .cloned()
                .unwrap_or_default();
            if f.mismatches == 0 {
                let _ = writeln!(
                    x,
                    ">\n      <system-out>{} vectors match{}</system-out>\n    </testcase>",
                    self.vectors,
                    if h.is_empty() {
                        String::new()
                    } else {
                        xml_escape(&format!("; {h}"))
                    }
                );
                continue;
            }
            let msg = format!(
                "{} of {} vectors differ on {} ({})",
                f.mismatches,
                self.vectors,
                f.kind,
                if self.tolerance_lsb == 0 {
                    "exact".to_string()
                } else {
                    format!("beyond {} LSB", self.tolerance_lsb)
                }
            );
            let mut body = f.first.join("\n");
            if f.mismatches as usize > f.first.len() {
                let _ = write!(
                    body,
                    "\n... and {} more",
                    f.mismatches as usize - f.first.len()
                );
            }
            if !h.is_empty() {
                let _ = write!(body, "\n{h}");
            }
            let _ = writeln!(
                x,
                ">\n      <failure type=\"mismatch\" message=\"{}\">{}</failure>\n    </testcase>",
                xml_escape(&msg),
                xml_escape(&body)
            );
        }
        x.push_str("  </testsuite>\n</testsuites>\n");
        x
    }
}

/// Text for an XML attribute or element.
fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => {}
            c => o.push(c),
        }
    }
    o
}
