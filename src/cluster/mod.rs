//! Running a sharded sweep on a batch engine: sizing the shards from this machine's measured
//! throughput, and the files that run them — a Slurm array script or a Kubernetes Indexed Job
//! manifest whose tasks run `glint sweep ... --shard auto`, and the `glint merge` command that
//! finishes the run. `glint plan` is the command line of this module.

use crate::datapath::Config;
use crate::error::{Error, Result};
use crate::sweep::{self, Mode, Shard, Spec};
use serde::Serialize;
use std::time::Duration;

/// A batch engine that `glint plan` writes for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engine {
    /// A Slurm job array (`sbatch`).
    Slurm,
    /// A Kubernetes Indexed Job (`kubectl apply`).
    K8s,
}

impl Engine {
    /// `slurm` or `k8s`.
    pub fn parse(s: &str) -> Result<Engine> {
        match s {
            "slurm" => Ok(Engine::Slurm),
            "k8s" => Ok(Engine::K8s),
            _ => Err(Error::Input(format!(
                "--engine '{s}' is not an engine (slurm, k8s)"
            ))),
        }
    }
}

/// How many grid samples the whole sweep evaluates: every code × every n of an exhaustive
/// config, about `samples` of a sampled one (its hard cases aside).
///
/// ```
/// use glint::{cluster, datapath::Config, sweep::Spec};
/// let spec = Spec { n_lo: 16, n_hi: 20, ..Spec::default() };
/// let q8 = Config::preset("q8").unwrap();
/// assert_eq!(cluster::total_samples(&[q8], &spec), 257 * 5);
/// ```
pub fn total_samples(cfgs: &[Config], spec: &Spec) -> u64 {
    cfgs.iter()
        .map(|c| match spec.mode_for(c.input.frac) {
            Mode::Exhaustive => {
                ((1u64 << c.input.frac) + 1).saturating_mul((spec.n_hi - spec.n_lo + 1) as u64)
            }
            Mode::Sampled { samples, .. } => samples,
        })
        .fold(0, u64::saturating_add)
}

/// A measured throughput: chunks of every config timed on all cores ([`sweep::time_chunks`]),
/// and what they predict for the whole sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Calibration {
    /// Grid samples of the chunks run (skipped codes included).
    pub samples: u64,
    /// Chunks run.
    pub chunks: u64,
    /// Wall time of running them.
    pub seconds: f64,
    /// Threads of the run (all cores).
    pub threads: usize,
    /// Grid samples of the whole sweep ([`total_samples`]).
    pub sweep_samples: u64,
    /// The whole sweep's estimated wall time on these threads: per config, the chunks'
    /// time × its chunk count / the chunks run.
    pub sweep_seconds: f64,
}

impl Calibration {
    /// Samples per second of the whole sweep: `sweep_samples / sweep_seconds`.
    pub fn rate(&self) -> f64 {
        self.sweep_samples as f64 / self.sweep_seconds
    }
}

/// Measure this machine's throughput on the sweep itself: per config, chunks spread evenly
/// over its whole chunk list ([`sweep::time_chunks`]: the sweep's own visiting order), 4 per
/// thread (at least 16) at first and 4× more each round while the config's share of `min` lasts (without overrunning
/// it twice) and chunks remain. The last round is timed twice and the faster timing counts:
/// the first pays its threads' buffer set-up, and either may catch a hiccup of the machine
/// that a long run averages out. The configs' estimates add up to the sweep's.
pub fn calibrate(cfgs: &[Config], spec: &Spec, min: Duration) -> Result<Calibration> {
    let share = min.as_secs_f64() / cfgs.len().max(1) as f64;
    let (mut samples, mut chunks, mut seconds, mut sweep_seconds) = (0, 0, 0.0, 0.0);
    for c in cfgs {
        let total = sweep::chunk_count(std::slice::from_ref(c), spec, Shard::ALL)?;
        // enough chunks to keep every thread busy from the first round
        let mut count = (4 * rayon::current_num_threads() as u64).max(16).min(total);
        let mut spent = 0.0;
        let t = loop {
            let t = sweep::time_chunks(c, spec, count)?;
            spent += t.seconds;
            // the next round takes about 4× this one: stop rather than overrun the share 2×
            if spent >= share || count >= total || spent + 4.0 * t.seconds > 2.0 * share {
                break t;
            }
            count = (count * 4).min(total);
        };
        let again = sweep::time_chunks(c, spec, count)?;
        let t = if again.seconds < t.seconds { again } else { t };
        samples += t.samples;
        chunks += t.chunks;
        seconds += t.seconds;
        sweep_seconds += t.sweep_seconds();
    }
    if samples == 0 || sweep_seconds.is_nan() || sweep_seconds <= 0.0 {
        return Err(Error::Invalid(
            "plan: the calibration run evaluated no samples; give --rate".into(),
        ));
    }
    Ok(Calibration {
        samples,
        chunks,
        seconds,
        threads: rayon::current_num_threads(),
        sweep_samples: total_samples(cfgs, spec),
        sweep_seconds,
    })
}

/// How the shard count is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sizing {
    /// Exactly this many shards.
    Shards(u32),
    /// Shards of about this many seconds each at the rate.
    Seconds(f64),
}

/// The sizing of a sharded sweep (written as `plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The engine.
    pub engine: Engine,
    /// Shard count N.
    pub shards: u32,
    /// Grid samples of the whole sweep ([`total_samples`]).
    pub total_samples: u64,
    /// About this many per shard (total / N, rounded up).
    pub samples_per_shard: u64,
    /// The largest chunk count of a config: more shards than this would leave shards empty.
    pub max_shards: u32,
    /// Samples per second assumed for one task.
    pub rate_samples_per_s: f64,
    /// The calibration run the rate comes from; `None` when `--rate` gave it.
    pub calibration: Option<Calibration>,
    /// Estimated wall time of one shard at the rate.
    pub est_seconds_per_shard: f64,
    /// Estimated wall time of the whole sweep on one such machine (all shards in turn).
    pub est_seconds_total: f64,
    /// The sweep's arguments (`glint sweep` without `--shard`, `--out`, `--quiet`).
    pub sweep_args: Vec<String>,
}

impl Plan {
    /// Size the shards of the sweep of `cfgs` at `rate` samples per second.
    pub fn new(
        engine: Engine,
        cfgs: &[Config],
        spec: &Spec,
        sizing: Sizing,
        rate: f64,
        calibration: Option<Calibration>,
        sweep_args: Vec<String>,
    ) -> Result<Plan> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::Input(format!(
                "--rate {rate} is not a positive number of samples per second"
            )));
        }
        let mut max_shards = 1u64;
        for c in cfgs {
            max_shards = max_shards.max(sweep::chunk_count(
                std::slice::from_ref(c),
                spec,
                Shard::ALL,
            )?);
        }
        let max_shards = max_shards.min(u32::MAX as u64) as u32;
        let total = total_samples(cfgs, spec);
        let shards = match sizing {
            Sizing::Shards(n) if n == 0 || n > max_shards => {
                return Err(Error::Input(format!(
                    "--shards {n}: this sweep splits into 1 to {max_shards} shards (its largest \
                     config has {max_shards} chunks)"
                )))
            }
            Sizing::Shards(n) => n,
            Sizing::Seconds(s) if !(s.is_finite() && s > 0.0) => {
                return Err(Error::Input(format!(
                    "--shard-seconds {s} is not a positive number of seconds"
                )))
            }
            Sizing::Seconds(s) => {
                let n = (total as f64 / (rate * s)).ceil();
                n.clamp(1.0, max_shards as f64) as u32
            }
        };
        let samples_per_shard = total.div_ceil(shards as u64);
        Ok(Plan {
            engine,
            shards,
            total_samples: total,
            samples_per_shard,
            max_shards,
            rate_samples_per_s: rate,
            calibration,
            est_seconds_per_shard: samples_per_shard as f64 / rate,
            est_seconds_total: total as f64 / rate,
            sweep_args,
        })
    }

    /// `plan.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serializable") + "\n"
    }
}

/// `s` as one word of a POSIX shell command line (single-quoted unless plainly safe).
///
/// ```
/// use glint::cluster::sh_word;
/// assert_eq!(sh_word("8..=12"), "8..=12");
/// assert_eq!(sh_word("my file"), "'my file'");
/// assert_eq!(sh_word("it's"), "'it'\\''s'");
/// ```
pub fn sh_word(s: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c);
    if !s.is_empty() && s.chars().all(safe) {
        s.into()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

fn sh_words(args: &[String]) -> String {
    args.iter()
        .map(|a| sh_word(a))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Slurm array script: task k of the `plan.shards` runs `glint sweep ... --shard auto`
/// into `dir/shards/shard<k>`, its log into `dir/logs/task<k>.out` (the log directory must
/// exist before `sbatch`: `glint plan` creates it). `glint` is the binary's path on the
/// cluster's nodes.
pub fn slurm_script(plan: &Plan, glint: &str, dir: &str) -> String {
    let threads = plan.calibration.map_or(1, |c| c.threads);
    // Three times the estimate, at least ten minutes.
    let minutes = ((plan.est_seconds_per_shard * 3.0 / 60.0).ceil() as u64).max(10);
    let d = sh_word(dir);
    format!(
        "#!/bin/bash\n\
         # glint sweep {args}\n\
         # in {n} shards, one per task of a Slurm job array. Submit with `sbatch` (the log\n\
         # directory exists already: slurmstepd opens the log before the script runs, and a\n\
         # task whose log cannot be opened fails without a word); when every task has ended,\n\
         # merge.sh writes the report of the whole sweep. Written by `glint plan`: about\n\
         # {per} samples per shard, {est:.1} s each at {rate:.4e} samples/s on {threads} CPUs.\n\
         #SBATCH --job-name=glint-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --output={dir}/logs/task%a.out\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --time={minutes}\n\
         set -euo pipefail\n\
         exec {glint} sweep {args} --shard auto --out {d}/shards/shard\"$SLURM_ARRAY_TASK_ID\" --quiet\n",
        args = sh_words(&plan.sweep_args),
        n = plan.shards,
        per = plan.samples_per_shard,
        est = plan.est_seconds_per_shard,
        rate = plan.rate_samples_per_s,
        last = plan.shards - 1,
        glint = sh_word(glint),
    )
}

/// The mount point of the shared volume in the Kubernetes Job's pods.
pub const K8S_OUT: &str = "/out";

/// The Kubernetes Indexed Job manifest: pod k of `plan.shards` runs `glint sweep ...
/// --shard auto` (index from `JOB_COMPLETION_INDEX`, count from `GLINT_SHARD_COUNT`) into
/// `/out/shard<k>` on the PersistentVolumeClaim `glint-sweep-out`.
pub fn k8s_manifest(plan: &Plan, image: &str) -> String {
    let q = |s: &str| serde_json::to_string(s).expect("serializable");
    let args: String = ["sweep"]
        .iter()
        .map(|s| s.to_string())
        .chain(plan.sweep_args.iter().cloned())
        .chain(
            [
                "--shard",
                "auto",
                "--out",
                &format!("{K8S_OUT}/shard$(JOB_COMPLETION_INDEX)"),
                "--quiet",
            ]
            .map(String::from),
        )
        .map(|a| format!("            - {}\n", q(&a)))
        .collect();
    let threads = plan.calibration.map_or(1, |c| c.threads);
    format!(
        "# glint sweep {sweep}\n\
         # in {n} shards, one per pod of a Kubernetes Indexed Job, into {K8S_OUT}/shard<k> on\n\
         # the volume claim glint-sweep-out; then merge.sh (where that volume is mounted).\n\
         # Written by `glint plan`: about {per} samples per shard, {est:.1} s each at\n\
         # {rate:.4e} samples/s on {threads} CPUs.\n\
         apiVersion: batch/v1\n\
         kind: Job\n\
         metadata:\n\
         \x20 name: glint-sweep\n\
         \x20 labels:\n\
         \x20   app.kubernetes.io/name: glint\n\
         spec:\n\
         \x20 completionMode: Indexed\n\
         \x20 completions: {n}\n\
         \x20 parallelism: {par}\n\
         \x20 backoffLimit: 2\n\
         \x20 ttlSecondsAfterFinished: 86400\n\
         \x20 template:\n\
         \x20   metadata:\n\
         \x20     labels:\n\
         \x20       app.kubernetes.io/name: glint\n\
         \x20   spec:\n\
         \x20     restartPolicy: Never\n\
         \x20     containers:\n\
         \x20       - name: sweep\n\
         \x20         image: {image}\n\
         \x20         command: [\"glint\"]\n\
         \x20         # $(JOB_COMPLETION_INDEX) is expanded by the kubelet from the container's\n\
         \x20         # environment, where the Job controller puts it.\n\
         \x20         args:\n\
         {args}\
         \x20         env:\n\
         \x20           # The number of shards, for --shard auto: the Job controller does not pass it.\n\
         \x20           - name: {count_var}\n\
         \x20             value: \"{n}\"\n\
         \x20         resources:\n\
         \x20           requests:\n\
         \x20             cpu: \"{threads}\"\n\
         \x20             memory: 256Mi\n\
         \x20         volumeMounts:\n\
         \x20           - name: out\n\
         \x20             mountPath: {K8S_OUT}\n\
         \x20     volumes:\n\
         \x20       - name: out\n\
         \x20         persistentVolumeClaim:\n\
         \x20           claimName: glint-sweep-out\n",
        sweep = sh_words(&plan.sweep_args),
        n = plan.shards,
        par = plan.shards.min(100_000),
        per = plan.samples_per_shard,
        est = plan.est_seconds_per_shard,
        rate = plan.rate_samples_per_s,
        image = q(image),
        count_var = crate::sweep::COUNT_VAR,
    )
}

/// `merge.sh [OUT]`: `glint merge` over the `shards` shard directories `shards_dir/shard<k>`
/// into OUT (default `default_out`).
pub fn merge_script(shards: u32, glint: &str, shards_dir: &str, default_out: &str) -> String {
    format!(
        "#!/bin/bash\n\
         # Merge the {shards} shards of the sweep into the report of the whole sweep (into $1,\n\
         # default {default_out}). Written by `glint plan`; glint merge refuses a set with\n\
         # missing or repeated shards.\n\
         set -euo pipefail\n\
         out=${{1:-}}\n\
         [ -n \"$out\" ] || out={o}\n\
         dirs=()\n\
         for ((k = 0; k < {shards}; k++)); do dirs+=({d}/shard\"$k\"); done\n\
         exec {glint} merge \"${{dirs[@]}}\" --out \"$out\"\n",
        d = sh_word(shards_dir),
        glint = sh_word(glint),
        o = sh_word(default_out),
    )
}
