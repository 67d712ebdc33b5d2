//! `glint verify`: compare a testbench's results with a golden set.

use clap::Args;

use glint::vectors::{verify, DutFields};
use glint::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct VerifyArgs {
    /// The golden set's manifest, DIR/NAME.json.
    #[arg(long)]
    golden: PathBuf,
    /// The DUT results file: one hex line per vector, the golden layout or a subset.
    #[arg(long)]
    dut: PathBuf,
    /// Fields per DUT line: auto (by line width), all, lobe,out or out.
    #[arg(long, default_value = "auto")]
    fields: String,
}

pub fn run(a: VerifyArgs) -> Result<i32> {
    let fields: DutFields = a.fields.parse()?;
    if let Some(d) = a.golden.parent() {
        // an interrupted commit of the set is completed first (never read half of it)
        glint::io::commit::settle(if d.as_os_str().is_empty() {
            ".".as_ref()
        } else {
            d
        })?;
    }
    let r = verify(&a.golden, &a.dut, fields)?;
    for l in &r.listed {
        outln!("{l}");
    }
    if r.mismatches as usize > r.listed.len() {
        outln!("... and {} more", r.mismatches as usize - r.listed.len());
    }
    outln!(
        "{} vectors, {} mismatches ({:?} fields)",
        r.vectors,
        r.mismatches,
        r.fields
    );
    Ok(if r.mismatches == 0 { 0 } else { 1 })
}
