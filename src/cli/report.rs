//! `glint report`: a family (by default [`glint::report::default_family`]: q8, q12, q16, q20,
//! q24 × trunc, half-even, Phong, paper coefficients, all n), the energy table (paper / exact
//! / safe) and `glint paper`, into one directory.

use super::sweep::STATE_FILE;
use clap::Args;
use glint::datapath::{N_MAX, N_MIN};
use glint::progress::Progress;
use glint::sweep::{self, Shard, Spec};
use glint::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct ReportArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "glint-report")]
    out: PathBuf,
    /// A preset or the path of a JSON config: a base of the family instead of the default
    /// family (repeat for several bases).
    #[arg(long)]
    config: Vec<String>,
    /// Uniform widths of the family (every stage's fraction bits): 8..=24, 8..24 or 8,12,16.
    #[arg(long)]
    widths: Option<String>,
    /// Rounding modes of the family (every rounding stage): e.g. trunc,half-even.
    #[arg(long)]
    rounding: Option<String>,
    /// Vary one config key over a range or list, e.g. 'square[3].frac=12..=16' or
    /// mul.round=trunc,half-even (repeat: the Cartesian product).
    #[arg(long)]
    vary: Vec<String>,
    /// Exponent range.
    #[arg(long, default_value_t = format!("{N_MIN}..={N_MAX}"))]
    n: String,
    /// No progress (a bar on a terminal, else a line every 10 s).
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
    let (n_lo, n_hi) = sweep::parse_n_range(&a.n).map_err(super::flag("--n"))?;
    let cfgs =
        if a.config.is_empty() && a.widths.is_none() && a.rounding.is_none() && a.vary.is_empty() {
            glint::report::default_family()
        } else {
            let bases = if a.config.is_empty() {
                vec!["q16".to_string()]
            } else {
                a.config.clone()
            };
            super::families(&bases, a.widths.as_deref(), a.rounding.as_deref(), &a.vary)?
        };
    let spec = Spec {
        n_lo,
        n_hi,
        ..Spec::default()
    };
    let total = sweep::chunk_count(&cfgs, &spec, Shard::ALL)?;
    let bar = Progress::new("glint report", "chunks", total, a.quiet);
    let state = sweep::run(&cfgs, &spec, Shard::ALL, &|k| bar.inc(k))?;
    bar.finish();
    let mut report = glint::report::build(&state, true)?;
    report.add_hw(!a.hw, &a.out.join("hw-logs"));
    let (widths, rounds) = glint::report::energy_axes(&cfgs);
    report.energy = glint::report::energy_table(&widths, &rounds)?;
    report.paper_markdown = Some(glint::paper::reproduce().to_markdown());
    report.elapsed_s = t.elapsed().as_secs_f64();
    let io = |e| Error::io(&a.out, e);
    glint::report::write(&a.out, &report).map_err(io)?;
    let json = serde_json::to_string(&state).expect("serializable");
    glint::report::write_atomic(&a.out.join(STATE_FILE), &json).map_err(io)?;
    glint::paper::write(&a.out).map_err(io)?;
    outln!(
        "{} (and report.md, report.json, paper.md, paper.json, *.svg) in {:.1} s",
        a.out.join("report.html").display(),
        t.elapsed().as_secs_f64()
    );
    Ok(0)
}
