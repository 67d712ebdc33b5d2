//! A sharded sweep on a real Slurm cluster: a single-node cluster (munged, slurmctld, slurmd)
//! is started in a temporary directory, `glint plan ... --shards 8 --engine slurm` writes the
//! array script, `sbatch` runs it (each task a `glint sweep ... --shard auto`, the shard taken
//! from the array variables Slurm sets), the `merge.sh` that the plan wrote runs
//! `glint merge`, and the result must be, bit for bit, what the unsharded sweep gives (timing
//! fields aside).
//!
//! Needs root and the Debian packages `slurm-wlm` and `munge`; without them the test prints
//! one `SKIPPED: ...` line and passes, unless `CI` is set, where it fails instead. The
//! cluster's scripts and templates are in `tests/cluster/` (their comments list the pitfalls
//! of running Slurm this way). Every wait is bounded: 120 s for the cluster to come up, 300 s
//! for the array; a run takes a few seconds.

#[path = "cluster/compare.rs"]
mod compare;

use compare::{assert_same_sweep, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const GLINT: &str = env!("CARGO_BIN_EXE_glint");
/// The sweep that is sharded (without `--shard`, `--out`, `--quiet`).
const SWEEP: &[&str] = &["--config", "q12", "--widths", "8..=12"];
const SHARDS: usize = 8;
const UP_TIMEOUT: Duration = Duration::from_secs(120);
const ARRAY_TIMEOUT: Duration = Duration::from_secs(300);

fn cluster_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cluster")
}

/// Why this machine cannot run the cluster, if it cannot.
fn missing_requirements() -> Option<String> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let euid = status
        .lines()
        .find_map(|l| l.strip_prefix("Uid:"))
        .and_then(|l| l.split_whitespace().nth(1));
    if euid != Some("0") {
        return Some("the Slurm test needs root (it starts munged, slurmctld, slurmd)".into());
    }
    let path = std::env::var("PATH").unwrap_or_default() + ":/usr/sbin:/sbin";
    let missing: Vec<_> = [
        "munged",
        "mungekey",
        "munge",
        "slurmctld",
        "slurmd",
        "sbatch",
        "sinfo",
        "scontrol",
    ]
    .into_iter()
    .filter(|c| !path.split(':').any(|d| Path::new(d).join(c).is_file()))
    .collect();
    (!missing.is_empty()).then(|| {
        format!(
            "{} not installed (Debian packages slurm-wlm, munge)",
            missing.join(", ")
        )
    })
}

/// Skip (one line on stderr) when the machine lacks what the test needs; fail under CI.
fn skip_unless_available() -> bool {
    match missing_requirements() {
        None => true,
        Some(why) if std::env::var_os("CI").is_some() => {
            panic!("CI is set, so not skipping: {why}")
        }
        Some(why) => {
            eprintln!("SKIPPED: {why}");
            false
        }
    }
}

fn run(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"))
}

fn stdout_of(cmd: &mut Command) -> String {
    let o = run(cmd);
    assert!(
        o.status.success(),
        "{cmd:?} failed ({}):\n{}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A running single-node cluster; dropping it stops every process it started and removes
/// its directory, also when the test panics.
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    /// Start the cluster (`tests/cluster/slurm-up.sh`) and wait until its node is idle.
    fn start() -> Cluster {
        let dir = tempfile::Builder::new()
            .prefix("glint-slurm-")
            .tempdir()
            .expect("temporary directory")
            .keep(); // removed by slurm-down.sh, after the daemons are gone
        let cluster = Cluster { dir }; // from here on, Drop tears down whatever started
        let (ctld, slurmd) = (free_port(), free_port());
        let o = run(clean_command(cluster_dir().join("slurm-up.sh"))
            .arg(&cluster.dir)
            .arg(ctld.to_string())
            .arg(slurmd.to_string())
            .arg(std::process::id().to_string()) // the watchdog's: tear down if we die
            .env("UP_TIMEOUT", UP_TIMEOUT.as_secs().to_string()));
        assert!(
            o.status.success(),
            "the Slurm cluster did not come up:\n{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        eprint!("{}", String::from_utf8_lossy(&o.stdout));
        cluster
    }

    /// A command talking to this cluster (by its SLURM_CONF).
    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = clean_command(program);
        c.env("SLURM_CONF", self.dir.join("etc/slurm.conf"));
        c
    }

    /// Submit a batch script (its own `#SBATCH` lines say what it needs) from `workdir`.
    fn submit(&self, script: &Path, workdir: &Path) -> String {
        let out = stdout_of(
            self.command("sbatch")
                .arg("--parsable")
                .arg(script)
                .current_dir(workdir),
        );
        // --parsable prints "JOBID" or "JOBID;CLUSTER".
        out.trim().split(';').next().unwrap().to_string()
    }

    /// Wait for every task of array job `job` to end; its tasks' (state, exit code) by index.
    /// Polls `scontrol show job` (there is no accounting database, hence no sacct; finished
    /// jobs stay visible for MinJobAge) five times a second, for at most `timeout`. Not
    /// `sbatch --wait`: it has no time limit, and it checks seldom (it returned after 10 s
    /// for an array that had ended after 3 s).
    fn wait_array(&self, job: &str, tasks: usize, timeout: Duration) -> BTreeMap<usize, Task> {
        const ENDED: &[&str] = &[
            "COMPLETED",
            "FAILED",
            "CANCELLED",
            "TIMEOUT",
            "NODE_FAIL",
            "OUT_OF_MEMORY",
            "BOOT_FAIL",
            "DEADLINE",
            "PREEMPTED",
        ];
        let t0 = Instant::now();
        loop {
            let o = run(self.command("scontrol").args(["show", "job", "-o", job]));
            let last = String::from_utf8_lossy(&o.stdout).into_owned()
                + &*String::from_utf8_lossy(&o.stderr);
            if o.status.success() {
                let records: Vec<BTreeMap<&str, &str>> = last
                    .lines()
                    .filter(|l| !l.trim().is_empty())
                    .map(|l| {
                        l.split_whitespace()
                            .filter_map(|kv| kv.split_once('='))
                            .collect()
                    })
                    .collect();
                let ended = records
                    .iter()
                    .all(|r| r.get("JobState").is_some_and(|s| ENDED.contains(s)));
                let by_task: BTreeMap<usize, Task> = records
                    .iter()
                    .filter_map(|r| {
                        Some((
                            r.get("ArrayTaskId")?.parse().ok()?,
                            Task {
                                state: r.get("JobState")?.to_string(),
                                exit: r.get("ExitCode")?.to_string(),
                            },
                        ))
                    })
                    .collect();
                if ended && by_task.len() == tasks {
                    return by_task;
                }
            }
            assert!(
                t0.elapsed() < timeout,
                "job {job} not finished after {timeout:?}; last `scontrol show job`:\n{last}"
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if std::thread::panicking() {
            for log in ["munged", "slurmctld", "slurmd"] {
                let p = self.dir.join(format!("log/{log}.log"));
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                let tail: Vec<_> = text.lines().rev().take(15).collect();
                eprintln!("--- last lines of {}:", p.display());
                tail.iter().rev().for_each(|l| eprintln!("{l}"));
            }
        }
        let down = Command::new(cluster_dir().join("slurm-down.sh"))
            .arg(&self.dir)
            .status();
        if !matches!(down, Ok(s) if s.success()) {
            eprintln!("slurm-down.sh {} failed: {down:?}", self.dir.display());
        }
    }
}

#[derive(Debug, PartialEq)]
struct Task {
    state: String,
    exit: String,
}

/// A command without the caller's SLURM_*/SBATCH_* variables: a test run inside a Slurm job
/// has them, and sbatch would take them as options, the daemons as their configuration. With
/// `GLINT_NO_HW` (passed on to the jobs: the sweeps and the merge do not synthesize).
fn clean_command(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new(program);
    c.env("GLINT_NO_HW", "1");
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("SLURM_") || k.starts_with("SBATCH_") {
            c.env_remove(&*k);
        }
    }
    c
}

/// A TCP port nothing listens on now (on any address, as slurmctld/slurmd bind).
fn free_port() -> u16 {
    std::net::TcpListener::bind("0.0.0.0:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// Submit `script` (an array job of `tasks` tasks whose task k writes its shard into
/// `out/shards/shard{k}` and its log into `out/logs/`, a directory that must exist already),
/// wait for it and check that every task succeeded. Returns the shard directories, in task
/// order.
fn run_array(cluster: &Cluster, script: &Path, out: &Path, tasks: usize) -> Vec<PathBuf> {
    assert!(out.join("logs").is_dir(), "no log directory before sbatch");
    let job = cluster.submit(script, out);
    let result = cluster.wait_array(&job, tasks, ARRAY_TIMEOUT);
    let logs = || {
        let mut s = String::new();
        for k in 0..tasks {
            let p = out.join(format!("logs/task{k}.out"));
            s += &format!(
                "--- {}:\n{}",
                p.display(),
                std::fs::read_to_string(&p).unwrap_or_default()
            );
        }
        s
    };
    for (k, t) in &result {
        assert_eq!(
            (t.state.as_str(), t.exit.as_str()),
            ("COMPLETED", "0:0"),
            "task {k} of job {job}: {t:?}\n{}",
            logs()
        );
    }
    (0..tasks)
        .map(|k| out.join(format!("shards/shard{k}")))
        .collect()
}

/// Run glint (outside any Slurm job's variables); its stdout.
fn glint_ok(args: &[&str]) -> String {
    stdout_of(clean_command(GLINT).args(args))
}

#[test]
fn planned_sweep_on_a_slurm_array_merges_to_the_unsharded_run() {
    if !skip_unless_available() {
        return;
    }
    let t0 = Instant::now();
    let work = tempfile::tempdir().unwrap();
    let work = work.path();
    let out = work.join("plan");

    // The plan: its calibration run measures this machine.
    let shards = SHARDS.to_string();
    let mut plan = vec!["plan", "--shards", &shards, "--engine", "slurm"];
    plan.extend(["--out", out.to_str().unwrap(), "--"]);
    plan.extend(SWEEP);
    glint_ok(&plan);
    let t_plan = t0.elapsed();
    let p = json(&out.join("plan.json"));
    assert_eq!(p["shards"], SHARDS);
    let script = out.join("sweep-array.sh");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(
        text.contains(&format!("\n#SBATCH --array=0-{}\n", SHARDS - 1))
            && text.contains("--shard auto"),
        "{text}"
    );

    let cluster = Cluster::start();
    let t_up = t0.elapsed() - t_plan;
    let dirs = run_array(&cluster, &script, &out, SHARDS);
    let t_array = t0.elapsed() - t_plan - t_up;
    drop(cluster);

    // Each task found its shard in the array variables (--shard auto).
    for (k, dir) in dirs.iter().enumerate() {
        let state = json(&dir.join("sweep-state.json"));
        assert_eq!(
            state["shard"],
            serde_json::json!({"k": k, "of": SHARDS}),
            "{}",
            dir.display()
        );
    }

    // The plan's merge command.
    stdout_of(clean_command("bash").arg(out.join("merge.sh")));

    let whole = work.join("whole");
    let mut sweep = vec!["sweep"];
    sweep.extend(SWEEP);
    sweep.extend(["--out", whole.to_str().unwrap(), "--quiet", "--no-hw"]);
    glint_ok(&sweep);

    assert_same_sweep(&out.join("merged"), &whole);
    let cal = &p["calibration"];
    eprintln!(
        "slurm: plan {:.2} s (calibration {} samples in {:.2} s), cluster up in {:.1} s, \
         {SHARDS}-task array in {:.1} s, all {:.1} s",
        t_plan.as_secs_f64(),
        cal["samples"],
        cal["seconds"].as_f64().unwrap_or(f64::NAN),
        t_up.as_secs_f64(),
        t_array.as_secs_f64(),
        t0.elapsed().as_secs_f64()
    );
}
