//! `glint hw`: synthesize (and place and route) the reference RTL for every config of a
//! family; hw.json, hw.md and the tools' logs into the output directory.

use clap::Args;
use glint::hw::{self, Options, Target};
use glint::progress::Progress;
use glint::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct HwArgs {
    #[command(flatten)]
    family: super::FamilyArgs,
    /// ice40-hx8k, ecp5-25k or generic (gate and transistor counts, no place and route).
    #[arg(long, default_value = "ice40-hx8k")]
    target: String,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// The RTL directory (default: $GLINT_RTL, else the crate's hdl_ref/).
    #[arg(long)]
    rtl: Option<PathBuf>,
    /// The cache directory (default: $GLINT_HW_CACHE, else ~/.cache/glint/hw).
    #[arg(long, conflicts_with = "no_cache")]
    cache: Option<PathBuf>,
    /// Do not read or write the cache.
    #[arg(long)]
    no_cache: bool,
    /// Pipelining of the reference RTL: min (one register per block, latency 6–8 cycles), fast,
    /// dsp (4,3,4,4 on the ECP5 MULT18X18D with their own registers, ARITH=2, ecp5-25k only), or
    /// stage counts MUL,SQ,NL,COEF[,dsp] (default: fast; with --param, the RTL's own defaults or
    /// the PIPE_* parameters given).
    #[arg(long)]
    pipe: Option<String>,
    /// One design given by its RTL parameters instead of a config family (repeatable,
    /// NAME=VALUE as in a vector manifest's rtl.params; what hdl_ref/synth/cs16_synth.sh
    /// passes).
    #[arg(long, conflicts_with_all = ["config", "widths", "rounding", "vary"])]
    param: Vec<String>,
    /// The run's name with --param (default: cs16).
    #[arg(long, requires = "param")]
    name: Option<String>,
    /// The first nextpnr placer seed (default 1).
    #[arg(long)]
    seed: Option<u64>,
    /// The clock target handed to nextpnr, MHz (default: iCE40 100, ECP5 150).
    #[arg(long, allow_hyphen_values = true)]
    freq: Option<f64>,
    /// nextpnr placer seeds per config (1 ..= K, one netlist): Fmax is their median, each
    /// seed's Fmax is listed too (for benchmarks; the report uses one seed).
    #[arg(long, default_value_t = 1)]
    seeds: u32,
    /// Output directory (hw.json, hw.md, logs/<config>-<target>/).
    #[arg(long)]
    out: PathBuf,
    /// No progress on stderr (by default: a bar on a terminal, else a line every 10 s).
    #[arg(long)]
    quiet: bool,
}

pub fn run(a: HwArgs) -> Result<i32> {
    let t = Instant::now();
    let target = Target::parse(&a.target)?;
    let mut opts = Options::new(a.out.join("logs"));
    let pipe = a.pipe.as_deref().map(hw::Pipelining::parse).transpose()?;
    let design = if a.param.is_empty() {
        let family = a.family.family("q16")?;
        opts.pipe = pipe.unwrap_or(hw::Pipelining::FAST);
        family
            .iter()
            .map(|c| hw::Design::of_config(c, opts.pipe))
            .collect::<Result<Vec<_>>>()?
    } else {
        let mut d = hw::Design::from_params(a.name.as_deref().unwrap_or("cs16"), &a.param)
            .map_err(|e| Error::Input(format!("--param: {e}")))?;
        if let Some(p) = pipe {
            for (k, v) in p.params() {
                d.params.insert(k.to_string(), v.to_string());
            }
        }
        vec![d]
    };
    if let Some(f) = a.freq {
        if !(f.is_finite() && f > 0.0 && f <= 2000.0) {
            return Err(Error::Input(format!(
                "--freq: {f} is not a clock target in MHz (0 < f <= 2000)"
            )));
        }
        opts.freq_mhz = Some(f);
    }
    if let Some(s) = a.seed {
        opts.first_seed = s;
    }
    if let Some(j) = a.jobs {
        if j == 0 {
            return Err(Error::Input("--jobs must be at least 1".into()));
        }
        opts.jobs = j;
    }
    if !(1..=64).contains(&a.seeds) {
        return Err(Error::Input(format!(
            "--seeds: {} is not a seed count 1..=64",
            a.seeds
        )));
    }
    opts.seeds = a.seeds;
    if let Some(r) = a.rtl {
        opts.rtl_dir = r;
    }
    if a.no_cache {
        opts.cache_dir = None;
    } else if let Some(c) = a.cache {
        opts.cache_dir = Some(c);
    }
    let results = with_progress(design.len(), a.quiet, |on_run| {
        hw::run_designs_with(&design, &[target], &opts, on_run)
    });
    let results = results.into_iter().next().expect("one target")?;
    hw::write_outputs(&a.out, target, &results)?;
    let cached = results.iter().filter(|r| r.cached).count();
    errln!(
        "glint hw: {} config(s) on {} in {:.1} s ({cached} from the cache)",
        results.len(),
        target.name(),
        t.elapsed().as_secs_f64()
    );
    outln!("{}", a.out.join("hw.md").display());
    Ok(0)
}

/// Run `f` with a progress display of `total` runs on stderr (`glint::progress`: a bar on a
/// terminal, a line every 10 s elsewhere, nothing with `quiet`), which `f` advances through
/// the callback it is given. Runs last seconds to minutes, so a ticker redraws the display
/// (elapsed time, ETA) once a second between them.
fn with_progress<T>(total: usize, quiet: bool, f: impl FnOnce(&(dyn Fn() + Sync)) -> T) -> T {
    let bar = Progress::new("glint hw", "runs", total as u64, quiet);
    let over = std::sync::atomic::AtomicBool::new(false);
    let out = std::thread::scope(|s| {
        let ticker = s.spawn(|| {
            while !over.load(std::sync::atomic::Ordering::Relaxed) {
                std::thread::park_timeout(std::time::Duration::from_secs(1));
                bar.inc(0);
            }
        });
        let out = f(&|| bar.inc(1));
        over.store(true, std::sync::atomic::Ordering::Relaxed);
        ticker.thread().unpark();
        out
    });
    bar.finish();
    out
}
