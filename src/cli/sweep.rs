//! `glint sweep`: a family of configs over (x, n) into report.json, report.md, plots and the
//! mergeable `sweep-state.json`.

use super::flag;
use clap::Args;
use glint::datapath::{N_MAX, N_MIN};
use glint::io::commit::FileSet;
use glint::sweep::{self, Mode, Shard, Spec, State};
use glint::{Error, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The state file a sweep writes and `glint merge` reads.
pub const STATE_FILE: &str = "sweep-state.json";

#[derive(Args)]
pub struct SweepArgs {
    /// A preset (q8, q12, q16, q24) or the path of a JSON config: the family's base.
    #[arg(long, default_value = "q16")]
    config: String,
    /// Uniform widths of the family (every stage's fraction bits): 8..=24, 8..24 or 8,12,16.
    #[arg(long)]
    widths: Option<String>,
    /// Rounding modes of the family (every rounding stage): e.g. trunc,half-even.
    #[arg(long)]
    rounding: Option<String>,
    /// Exponent range (default: every n).
    #[arg(long, default_value_t = format!("{N_MIN}..={N_MAX}"))]
    n: String,
    /// Every input code × every n, whatever the size.
    #[arg(long, conflicts_with_all = ["samples", "seed"])]
    exhaustive: bool,
    /// Stratified sampling with about this many samples per config (plus the hard cases);
    /// 1..=2^40 (1099511627776).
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

/// A progress bar on stderr, shown only when stderr is a terminal, not `quiet`, and the run
/// has lasted a second.
pub struct Bar {
    bar: ProgressBar,
    start: Instant,
    enabled: bool,
    shown: std::sync::atomic::AtomicBool,
}

impl Bar {
    pub fn new(total: u64, quiet: bool) -> Bar {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} chunks, eta {eta}",
            )
            .expect("template")
            .progress_chars("=> "),
        );
        Bar {
            bar,
            start: Instant::now(),
            enabled: !quiet && std::io::stderr().is_terminal(),
            shown: false.into(),
        }
    }

    pub fn inc(&self, k: u64) {
        self.bar.inc(k);
        use std::sync::atomic::Ordering::Relaxed;
        if self.enabled && !self.shown.load(Relaxed) && self.start.elapsed().as_secs_f64() > 1.0 {
            self.shown.store(true, Relaxed);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Write a state, its report and plots into `dir` as one [`FileSet`]; `no_hw` skips the hardware columns (else
/// `glint hw` runs for the family, its logs under `dir/hw-logs`).
pub fn write_outputs(dir: &Path, state: &State, elapsed: f64, no_hw: bool) -> Result<()> {
    let mut report = glint::report::build(state, true)?;
    report.add_hw(no_hw, &dir.join("hw-logs"));
    report.elapsed_s = elapsed;
    let mut set = FileSet::begin(dir)?;
    glint::report::write(&mut set, &report)?;
    let json = serde_json::to_string(state).expect("serializable");
    set.add(STATE_FILE, json.as_bytes())?;
    set.commit()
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
        if !(1..=sweep::MAX_SAMPLES).contains(&samples) {
            return Err(Error::Input(format!(
                "--samples {samples}: out of range (allowed: 1..={} = 2^40)",
                sweep::MAX_SAMPLES
            )));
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
    let cfgs = super::family(&a.config, a.widths.as_deref(), a.rounding.as_deref())?;
    let total = sweep::chunk_count(&cfgs, &spec, shard)?; // builds every config: errors before writing
    let bar = Bar::new(total, a.quiet);
    let state = sweep::run(&cfgs, &spec, shard, &|k| bar.inc(k))?;
    bar.finish();
    // a shard's report is partial: the hardware columns come with `glint merge`
    let no_hw = !a.hw || shard != Shard::ALL;
    write_outputs(&a.out, &state, t.elapsed().as_secs_f64(), no_hw)?;
    outln!("{}", a.out.join("report.md").display());
    Ok(0)
}
