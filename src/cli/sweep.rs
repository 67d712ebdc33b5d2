//! `glint sweep`: a family of configs over (x, n) into report.json, report.md, plots and the
//! mergeable `sweep-state.json`.

use super::flag;
use clap::Args;
use glint::datapath::{N_MAX, N_MIN};
use glint::progress::Progress;
use glint::sweep::{self, Mode, Shard, Spec, State};
use glint::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The state file a sweep writes and `glint merge` reads.
pub const STATE_FILE: &str = "sweep-state.json";

#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    family: super::FamilyArgs,
    /// Exponent range (default: every n).
    #[arg(long, default_value_t = format!("{N_MIN}..={N_MAX}"))]
    n: String,
    /// Every input code × every n, whatever the size.
    #[arg(long, conflicts_with_all = ["samples", "seed"])]
    exhaustive: bool,
    /// Stratified sampling with about this many samples per config (plus the hard cases).
    #[arg(long)]
    samples: Option<u64>,
    /// Seed of the sampling.
    #[arg(long)]
    seed: Option<u64>,
    /// Run shard K of N (0-based), e.g. 2/4, or `auto`: the index and count of this task of a
    /// Slurm job array or Kubernetes Indexed Job; combine the outputs with `glint merge`.
    #[arg(long)]
    shard: Option<String>,
    /// The shard count for `--shard auto` where the engine does not give it (a Kubernetes
    /// Indexed Job); takes the place of env GLINT_SHARD_COUNT.
    #[arg(long, requires = "shard")]
    shard_count: Option<u32>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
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

/// Write a state, its report and plots into `dir`; `no_hw` skips the hardware columns (else
/// `glint hw` runs for the family, its logs under `dir/hw-logs`).
pub fn write_outputs(dir: &Path, state: &State, elapsed: f64, no_hw: bool) -> Result<()> {
    let mut report = glint::report::build(state, true)?;
    report.add_hw(no_hw, &dir.join("hw-logs"));
    report.elapsed_s = elapsed;
    glint::report::write(dir, &report).map_err(|e| Error::io(dir, e))?;
    let json = serde_json::to_string(state).expect("serializable");
    glint::report::write_atomic(&dir.join(STATE_FILE), &json).map_err(|e| Error::io(dir, e))
}

pub fn run(a: SweepArgs) -> Result<i32> {
    let t = Instant::now();
    let (n_lo, n_hi) = sweep::parse_n_range(&a.n).map_err(flag("--n"))?;
    let shard = a
        .shard
        .as_deref()
        .map(|s| Shard::from_arg(s, a.shard_count))
        .transpose()?
        .unwrap_or(Shard::ALL);
    let mode = if a.exhaustive {
        Some(Mode::Exhaustive)
    } else if a.samples.is_some() || a.seed.is_some() {
        let samples = a.samples.unwrap_or(sweep::DEFAULT_SAMPLES);
        if samples == 0 {
            return Err(Error::Input("--samples must be at least 1".into()));
        }
        Some(Mode::Sampled {
            samples,
            seed: a.seed.unwrap_or(sweep::DEFAULT_SEED),
        })
    } else {
        None
    };
    let spec = Spec {
        n_lo,
        n_hi,
        mode,
        ..Spec::default()
    };
    let cfgs = a.family.family("q16")?;
    let total = sweep::chunk_count(&cfgs, &spec, shard)?; // builds every config: errors before writing
    let bar = Progress::new("glint sweep", "chunks", total, a.quiet);
    let state = sweep::run(&cfgs, &spec, shard, &|k| bar.inc(k))?;
    bar.finish();
    // a shard's report is partial: the hardware columns come with `glint merge`
    let no_hw = !a.hw || shard != Shard::ALL;
    write_outputs(&a.out, &state, t.elapsed().as_secs_f64(), no_hw)?;
    outln!("{}", a.out.join("report.md").display());
    Ok(0)
}
