//! `glint merge`: combine shard outputs into the report a single run gives.

use super::sweep::{write_outputs, STATE_FILE};
use clap::Args;
use glint::sweep::{self, State};
use glint::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct MergeArgs {
    /// The shard output directories (each written by `glint sweep --shard K/N`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory of the merged report.
    #[arg(long)]
    out: PathBuf,
    /// Skip the hardware columns (`glint hw` on iCE40 and ECP5, cached).
    #[arg(long)]
    no_hw: bool,
}

pub fn run(a: MergeArgs) -> Result<i32> {
    let t = Instant::now();
    let mut states = vec![];
    for d in &a.dirs {
        let p = d.join(STATE_FILE);
        let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
        let s: State = serde_json::from_str(&text)
            .map_err(|e| Error::Invalid(format!("{}: not a sweep state: {e}", p.display())))?;
        states.push(s);
    }
    let merged = sweep::merge(&states)?;
    write_outputs(&a.out, &merged, t.elapsed().as_secs_f64(), a.no_hw)?;
    println!("{}", a.out.join("report.md").display());
    Ok(0)
}
