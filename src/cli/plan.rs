//! `glint plan`: size the shards of a sweep from this machine's measured throughput and write
//! what runs them on a batch engine (a Slurm array script or a Kubernetes Indexed Job
//! manifest), `merge.sh` and `plan.json`.

use super::sweep::STATE_FILE;
use clap::Args;
use glint::cluster::{self, Calibration, Engine, Plan, Sizing};
use glint::io::commit::FileSet;
use glint::sweep::State;
use glint::{Error, Result};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// How long the calibration runs chunks for, at least (unless the whole sweep takes less).
const CALIBRATION_BUDGET: Duration = Duration::from_millis(500);
/// The shard that holds no chunk of any config: `glint sweep` with it checks the sweep's
/// arguments and writes the sweep's state (its configs and spec) without running anything.
const EMPTY_SHARD: &str = "0/4294967295";

#[derive(Args)]
pub struct PlanArgs {
    /// The number of shards.
    #[arg(
        long,
        required_unless_present = "shard_seconds",
        conflicts_with = "shard_seconds"
    )]
    shards: Option<u32>,
    /// Size the shards to about this many seconds each at the rate: N = ceil(samples / (rate·S)),
    /// at most the largest config's chunk count.
    #[arg(long, allow_hyphen_values = true)]
    shard_seconds: Option<f64>,
    /// The batch engine: slurm (an array script for sbatch) or k8s (an Indexed Job manifest).
    #[arg(long, value_parser = ["slurm", "k8s"])]
    engine: String,
    /// Directory of the plan (and, for slurm, of the shards' outputs and logs).
    #[arg(long)]
    out: PathBuf,
    /// Samples per second of one task instead of a calibration run on this machine.
    #[arg(long, allow_hyphen_values = true)]
    rate: Option<f64>,
    /// The container image of the k8s Job (default glint:VERSION).
    #[arg(long)]
    image: Option<String>,
    /// The sweep, after `--`: `glint sweep`'s arguments without --out, --shard, --quiet.
    #[arg(last = true, required = true, value_name = "SWEEP-ARGS")]
    sweep: Vec<String>,
}

/// The sweep's configs and spec, as `glint sweep SWEEP-ARGS` reads them: that command run on
/// the empty shard (so that every argument means what it means to the sweep, and errors are
/// the sweep's own).
fn sweep_state(glint: &Path, sweep: &[String], scratch: &Path) -> Result<State> {
    let o = Command::new(glint)
        .arg("sweep")
        .args(sweep)
        .args(["--shard", EMPTY_SHARD, "--quiet", "--out"])
        .arg(scratch)
        .output()
        .map_err(|e| Error::io(glint, e))?;
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        let line = err.lines().next().unwrap_or("failed").trim();
        let line = line.strip_prefix("glint: ").unwrap_or(line);
        return Err(Error::Input(format!("plan: the sweep's arguments: {line}")));
    }
    State::read(&scratch.join(STATE_FILE))
}

fn utf8(p: &Path) -> Result<&str> {
    p.to_str()
        .ok_or_else(|| Error::Input(format!("{}: not a UTF-8 path", p.display())))
}

/// The one-line summary on stderr: shards, their size and time, and the calibration.
fn summary(plan: &Plan, rate: f64, calibration: Option<&Calibration>) {
    match calibration {
        Some(c) => errln!(
            "glint plan: {} shards of about {} samples, {:.3} s each at {:.3e} samples/s \
             (calibrated: {} chunks, {} samples in all, in {:.2} s on {} threads)",
            plan.shards,
            plan.samples_per_shard,
            plan.est_seconds_per_shard,
            rate,
            c.chunks,
            c.samples,
            c.seconds,
            c.threads
        ),
        None => errln!(
            "glint plan: {} shards of about {} samples, {:.3} s each at {rate:.3e} samples/s",
            plan.shards,
            plan.samples_per_shard,
            plan.est_seconds_per_shard
        ),
    }
}

pub fn run(a: PlanArgs) -> Result<i32> {
    let engine = Engine::parse(&a.engine)?;
    for s in &a.sweep {
        let name = s.split('=').next().unwrap_or(s);
        if ["--out", "--shard", "--shard-count", "--quiet"].contains(&name) {
            return Err(Error::Input(format!(
                "plan: SWEEP-ARGS may not contain {name}: the plan adds it to every task"
            )));
        }
    }
    let sizing = match (a.shards, a.shard_seconds) {
        (Some(n), _) => Sizing::Shards(n),
        (None, Some(s)) => Sizing::Seconds(s),
        (None, None) => unreachable!("clap requires one"),
    };
    let glint = std::env::current_exe().map_err(|e| Error::io("glint", e))?;
    let scratch = std::env::temp_dir().join(format!("glint-plan-{}", std::process::id()));
    let state = sweep_state(&glint, &a.sweep, &scratch);
    let _ = std::fs::remove_dir_all(&scratch);
    let state = state?;
    let cfgs: Vec<_> = state.configs.iter().map(|c| c.config.clone()).collect();
    let (rate, calibration) = match a.rate {
        Some(r) => (r, None),
        None => {
            let c = cluster::calibrate(&cfgs, &state.spec, CALIBRATION_BUDGET)?;
            (c.rate(), Some(c))
        }
    };
    let plan = Plan::new(
        engine,
        &cfgs,
        &state.spec,
        sizing,
        rate,
        calibration,
        a.sweep.clone(),
    )?;

    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let dir = std::fs::canonicalize(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let d = utf8(&dir)?;
    let mut set = FileSet::begin(&dir)?;
    match engine {
        Engine::Slurm => {
            for sub in ["logs", "shards"] {
                let p = dir.join(sub);
                std::fs::create_dir_all(&p).map_err(|e| Error::io(&p, e))?;
            }
            let g = utf8(&glint)?;
            let script = cluster::slurm_script(&plan, g, d);
            set.add_with_mode("sweep-array.sh", script.as_bytes(), 0o755)?;
            let merge = cluster::merge_script(
                plan.shards,
                g,
                &format!("{d}/shards"),
                &format!("{d}/merged"),
            );
            set.add_with_mode("merge.sh", merge.as_bytes(), 0o755)?;
        }
        Engine::K8s => {
            let image = a
                .image
                .unwrap_or_else(|| format!("glint:{}", env!("CARGO_PKG_VERSION")));
            set.add(
                "sweep-job.yaml",
                cluster::k8s_manifest(&plan, &image).as_bytes(),
            )?;
            let out = cluster::K8S_OUT;
            let merge = cluster::merge_script(plan.shards, "glint", out, &format!("{out}/merged"));
            set.add_with_mode("merge.sh", merge.as_bytes(), 0o755)?;
        }
    }
    set.add("plan.json", plan.to_json().as_bytes())?;
    set.commit()?;
    summary(&plan, rate, calibration.as_ref());
    outln!("{}", dir.join("plan.json").display());
    Ok(0)
}
