//! `glint sweep`: a family of configs over (x, n) into report.json, report.md, plots and the
//! mergeable `sweep-state.json`.

use super::flag;
use clap::Args;
use glint::datapath::{N_MAX, N_MIN};
use glint::io::commit::FileSet;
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
    /// Only the maximum |error| of one statistic and its argmax, made exact, over every code
    /// × every n (needs --exhaustive beyond 2^30 samples), into max-error.json.
    #[arg(long, conflicts_with_all = ["samples", "seed", "shard"])]
    max_error_only: bool,
    /// The statistic of --max-error-only: lobe_cs16 (default), lobe_cos_n, out_cs16 or
    /// out_cos_n.
    #[arg(long, requires = "max_error_only")]
    stat: Option<String>,
    /// With --max-error-only: stop as soon as some sample's exact |error| exceeds this many
    /// LSBs.
    #[arg(long, requires = "max_error_only", allow_hyphen_values = true)]
    stop_above: Option<f64>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// No progress (a bar on a terminal, else a line every 10 s).
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    hw: super::HwFlags,
}

/// The directory of the `glint hw` logs inside an output directory.
pub const HW_LOGS: &str = "hw-logs";

/// Write a state, its report and plots into `dir` as one [`FileSet`], with the hardware figures `hw` beside the
/// error (`None`: skipped).
pub fn write_outputs(
    dir: &Path,
    state: &State,
    elapsed: f64,
    hw: Option<&glint::report::HwFigures>,
) -> Result<()> {
    let mut report = glint::report::build(state, true)?;
    glint::report::finish_hw(&mut report, hw);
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
    let cfgs = a.family.family("q16")?;
    if a.max_error_only {
        return max_error_only(&a, &cfgs, &spec, t);
    }
    let total = sweep::work_total(&cfgs, &spec, shard)?; // builds every config: errors before writing
    let bar = Progress::new("glint sweep", "samples", total, a.quiet);
    // a shard's report is partial: the hardware columns come with `glint merge`
    let hw = a.hw.wanted() && shard == Shard::ALL;
    let (state, figures) = super::with_hw_figures(&cfgs, &a.out.join(HW_LOGS), hw, || {
        let s = sweep::run(&cfgs, &spec, shard, &|k| bar.inc(k));
        bar.finish();
        s
    })?;
    write_outputs(&a.out, &state, t.elapsed().as_secs_f64(), figures.as_ref())?;
    outln!("{}", a.out.join("report.md").display());
    Ok(0)
}

/// The file `--max-error-only` writes.
pub const MAX_ERROR_FILE: &str = "max-error.json";

/// `glint sweep --max-error-only`: one [`sweep::MaxError`] per config into max-error.json,
/// a line per config on stdout.
fn max_error_only(
    a: &SweepArgs,
    cfgs: &[glint::datapath::Config],
    spec: &Spec,
    t: Instant,
) -> Result<i32> {
    let stat =
        sweep::stat_by_name(a.stat.as_deref().unwrap_or("lobe_cs16")).map_err(flag("--stat"))?;
    let mut pipes = vec![];
    for c in cfgs {
        let p = glint::datapath::Pipeline::new(c)?;
        if spec.mode_for(p.f_in()) != Mode::Exhaustive {
            return Err(Error::Input(format!(
                "--max-error-only: config '{}' has {} samples per n range beyond the automatic \
                 exhaustive limit; add --exhaustive",
                c.name,
                (1u64 << p.f_in()) + 1
            )));
        }
        pipes.push(p);
    }
    let mut results = vec![];
    for (c, p) in cfgs.iter().zip(&pipes) {
        let m = sweep::max_error(p, spec.n_lo..=spec.n_hi, stat, a.stop_above)
            .map_err(flag("--stop-above"))?;
        let at = m
            .argmax
            .map_or("-".to_string(), |am| format!("x={:#x} n={}", am.x, am.n));
        outln!(
            "{}: {} max |error| {} LSB at {at}{}{}",
            c.name,
            stat.name(),
            m.max_lsb,
            if m.exact_checked {
                " (exact)"
            } else {
                " (f64)"
            },
            if m.stopped_early {
                ", stopped early"
            } else {
                ""
            }
        );
        results.push(serde_json::json!({ "config": c.name, "result": m }));
    }
    let doc = serde_json::json!({
        "glint_version": env!("CARGO_PKG_VERSION"),
        "n_lo": spec.n_lo,
        "n_hi": spec.n_hi,
        "configs": results,
        "elapsed_s": t.elapsed().as_secs_f64(),
    });
    let mut set = FileSet::begin(&a.out)?;
    set.add(
        MAX_ERROR_FILE,
        serde_json::to_string_pretty(&doc)
            .expect("serializable")
            .as_bytes(),
    )?;
    set.commit()?;
    Ok(0)
}
