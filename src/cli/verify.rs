//! `glint verify`: compare a testbench's results with a golden set.

use clap::Args;

use glint::vectors::{verify, DutFields, VecFormat, VerifyOptions};
use glint::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct VerifyArgs {
    /// The golden set's manifest (DIR/NAME.json, NAME.csv.json or NAME.jsonl.json).
    #[arg(long)]
    golden: PathBuf,
    /// The DUT results file (`-`: standard input): hex lines (the golden layout or a subset),
    /// csv with a header naming the fields, or jsonl objects keyed by field name.
    #[arg(long)]
    dut: PathBuf,
    /// The DUT file's format: auto (from its first line), hex, csv or jsonl.
    #[arg(long, default_value = "auto")]
    dut_format: String,
    /// Fields per hex DUT line: auto (by line width), all, lobe,out or out.
    #[arg(long, default_value = "auto")]
    fields: String,
    /// Accept result fields within K LSB of the golden value (inputs stay exact); 0: exact.
    #[arg(long, default_value_t = 0, value_name = "K")]
    tolerance_lsb: u64,
    /// Write the outcome as JUnit XML (one test case per compared field).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Write the outcome as JSON (`-`: standard output; the text report then goes to stderr).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

fn write_file(path: &Path, text: &str, flag: &str) -> Result<()> {
    glint::io::commit::write_one(path, text.as_bytes())
        .map_err(|e| Error::Invalid(format!("--{flag} {}: {e}", path.display())))
}

pub fn run(a: VerifyArgs) -> Result<i32> {
    let fields: DutFields = a.fields.parse()?;
    let dut_format = match a.dut_format.as_str() {
        "auto" => None,
        f => Some(f.parse::<VecFormat>().map_err(|e| {
            Error::Invalid(format!("--dut-format: {e}").replace("readmemh, csv", "auto, hex, csv"))
        })?),
    };
    let opts = VerifyOptions {
        fields,
        dut_format,
        tolerance_lsb: a.tolerance_lsb,
    };
    if let Some(d) = a.golden.parent() {
        // an interrupted commit of the set is completed first (never read half of it)
        glint::io::commit::settle(if d.as_os_str().is_empty() {
            ".".as_ref()
        } else {
            d
        })?;
    }
    let r = verify(&a.golden, &a.dut, &opts)?;
    let json_stdout = a.json.as_deref() == Some(Path::new("-"));
    let say = |s: &str| {
        if json_stdout {
            errln!("{s}");
        } else {
            outln!("{s}");
        }
    };
    for l in &r.listed {
        say(l);
    }
    if r.mismatches as usize > r.listed.len() {
        say(&format!(
            "... and {} more",
            r.mismatches as usize - r.listed.len()
        ));
    }
    if r.tolerance_lsb > 0 || !r.passed() {
        for h in r.histogram_lines() {
            say(&h);
        }
    }
    say(&r.summary());
    if let Some(j) = &a.junit {
        write_file(j, &r.to_junit(), "junit")?;
    }
    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&r.to_json()).expect("json") + "\n";
        if json_stdout {
            out!("{text}");
        } else {
            write_file(j, &text, "json")?;
        }
    }
    Ok(if r.passed() { 0 } else { 1 })
}
