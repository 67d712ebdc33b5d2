//! `glint vectors`: write a golden vector set and its manifest.

use clap::Args;

use glint::datapath::Config;
use glint::vectors::{write_set, Spec, VecFormat};
use glint::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct VectorsArgs {
    /// A preset (q8, q12, q16, q24) or the path of a JSON config.
    #[arg(long)]
    config: String,
    /// Total number of vectors, hard cases included (at most 2^28).
    #[arg(
        long,
        default_value_t = 100_000,
        conflicts_with = "exhaustive",
        allow_hyphen_values = true
    )]
    count: u64,
    /// Every x code × every n (× every N·L code); refused above 2^28 vectors.
    #[arg(long)]
    exhaustive: bool,
    /// Seed of the random inputs.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    seed: u64,
    /// Add every stage's output (tap_sub … tap_coef) as a field above x.
    #[arg(long)]
    taps: bool,
    /// readmemh (NAME.hex), csv or jsonl.
    #[arg(long, default_value = "readmemh")]
    format: String,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: VectorsArgs) -> Result<i32> {
    let cfg = Config::load(&a.config)?;
    let spec = Spec {
        count: a.count,
        exhaustive: a.exhaustive,
        seed: a.seed,
        taps: a.taps,
        format: a.format.parse::<VecFormat>()?,
    };
    let m = write_set(&cfg, &spec, &a.out)?;
    let classes: Vec<String> = m
        .coverage
        .iter()
        .map(|c| format!("{} {}", c.class, c.count))
        .collect();
    outln!(
        "wrote {} ({} vectors, {} bits, sha256 {}) and {}.json",
        a.out.join(&m.data.file).display(),
        m.count,
        m.width,
        m.data.sha256,
        a.out.join(&m.config.name).display()
    );
    outln!("coverage: {}", classes.join(", "));
    Ok(0)
}
