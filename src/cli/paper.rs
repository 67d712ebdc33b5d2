//! `glint paper`: reproduce the paper's figures into paper.json and paper.md.

use clap::Args;
use glint::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct PaperArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "glint-report")]
    out: PathBuf,
}

pub fn run(a: PaperArgs) -> Result<i32> {
    glint::paper::write(&a.out)?;
    outln!("{}", a.out.join("paper.md").display());
    Ok(0)
}
