//! `glint report`: the default sweep (q8, q12, q16, q20, q24 × trunc, half-even, Phong, paper
//! coefficients, all n), the energy table (paper / exact / safe) and `glint paper`, into one
//! directory.

use super::sweep::{Bar, STATE_FILE};
use clap::Args;
use glint::datapath::Config;
use glint::format::Round;
use glint::io::commit::FileSet;
use glint::sweep::{self, Shard, Spec};
use glint::Result;
use std::path::PathBuf;
use std::time::Instant;

/// The default family's widths.
pub const WIDTHS: [u32; 5] = [8, 12, 16, 20, 24];
/// The report sweeps exhaustively up to this many samples per config (the sweep's own rule,
/// codes × n ≤ 2³⁰: q8, q12, q16 and q20 = 1.06·10⁹ samples), and samples the wider ones
/// (2^24 stratified samples plus the hard cases; their energy is still exact over the lit
/// grid, see [`glint::sweep::EXACT_ENERGY_LIMIT`]).
pub const REPORT_EXHAUSTIVE_LIMIT: u64 = glint::sweep::EXHAUSTIVE_LIMIT;
/// The energy table's widths (its full-grid evaluation grows with 2^width).
pub const ENERGY_WIDTHS: [u32; 3] = [8, 12, 16];

#[derive(Args)]
pub struct ReportArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "glint-report")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Add the hardware columns and cost plots (`glint hw` on iCE40 and ECP5 for every
    /// config; cached on disk, but a cold run synthesizes every config: minutes).
    #[arg(long, conflicts_with = "no_hw")]
    hw: bool,
    /// Without the hardware columns (the default).
    #[arg(long)]
    no_hw: bool,
}

pub fn run(a: ReportArgs) -> Result<i32> {
    let t = Instant::now();
    let rounds = [Round::Trunc, Round::HalfEven];
    let base = Config::preset("q16").expect("preset");
    let mut cfgs = sweep::expand(&base, Some(&WIDTHS), Some(&rounds));
    for c in &mut cfgs {
        c.name = format!("q{}-{}", c.input.frac, c.mul.round.name());
    }
    let spec = Spec {
        exhaustive_limit: REPORT_EXHAUSTIVE_LIMIT,
        ..Spec::default()
    };
    let total = sweep::chunk_count(&cfgs, &spec, Shard::ALL)?;
    let bar = Bar::new(total, a.quiet);
    let state = sweep::run(&cfgs, &spec, Shard::ALL, &|k| bar.inc(k))?;
    bar.finish();
    let mut report = glint::report::build(&state, true)?;
    report.add_hw(!a.hw, &a.out.join("hw-logs"));
    report.energy = glint::report::energy_table(&ENERGY_WIDTHS, &rounds)?;
    report.elapsed_s = t.elapsed().as_secs_f64();
    let mut set = FileSet::begin(&a.out)?;
    glint::report::write(&mut set, &report)?;
    let json = serde_json::to_string(&state).expect("serializable");
    set.add(STATE_FILE, json.as_bytes())?;
    glint::paper::stage(&mut set)?;
    set.commit()?;
    outln!(
        "{} (and report.json, paper.md, paper.json, *.svg) in {:.1} s",
        a.out.join("report.md").display(),
        t.elapsed().as_secs_f64()
    );
    Ok(0)
}
