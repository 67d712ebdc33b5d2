//! A sharded sweep on a real Slurm cluster: a single-node cluster (munged, slurmctld, slurmd)
//! is started in a temporary directory, an 8-task job array runs one `glint sweep --shard k/8`
//! per task, and `glint merge` over the shard outputs must give, bit for bit, what the
//! unsharded sweep gives (timing fields aside).
//!
//! Needs root and the Debian packages `slurm-wlm` and `munge`; without them the test prints
//! one `SKIPPED: ...` line and passes, unless `CI` is set, where it fails instead. The
//! cluster's scripts and templates are in `tests/cluster/` (their comments list the pitfalls
//! of running Slurm this way). Every wait is bounded: 120 s for the cluster to come up, 300 s
//! for the array; a run takes a few seconds.

mod common;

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
/// Fields that hold measured times, not results.
const TIMING_FIELDS: &[&str] = &["ns_per_sample", "elapsed_s", "seconds"];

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
/// has them, and sbatch would take them as options, the daemons as their configuration.
fn clean_command(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new(program);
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

/// The hand-written array script: `tests/cluster/sweep-array.sh.in` filled in.
fn write_array_script(path: &Path, out: &Path) {
    let text = std::fs::read_to_string(cluster_dir().join("sweep-array.sh.in")).unwrap();
    let text = text
        .replace("@GLINT@", GLINT)
        .replace("@SWEEP_ARGS@", &SWEEP.join(" "))
        .replace("@SHARDS@", &SHARDS.to_string())
        .replace("@LAST@", &(SHARDS - 1).to_string())
        .replace("@OUT@", out.to_str().unwrap());
    assert!(!text.contains('@'), "unfilled template variable in {text}");
    std::fs::write(path, text).unwrap();
}

/// Submit `script` (an array job of `tasks` tasks whose task k writes its shard into
/// `out/shard{k}` and its log into `out/logs/`), wait for it and check that every task
/// succeeded. Returns the shard directories, in task order.
fn run_array(cluster: &Cluster, script: &Path, out: &Path, tasks: usize) -> Vec<PathBuf> {
    std::fs::create_dir_all(out.join("logs")).unwrap();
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
    (0..tasks).map(|k| out.join(format!("shard{k}"))).collect()
}

fn json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `v` without its timing fields, at any depth; counts how many it removed.
fn without_timing(v: &mut serde_json::Value, removed: &mut usize) {
    match v {
        serde_json::Value::Object(m) => {
            for f in TIMING_FIELDS {
                *removed += usize::from(m.remove(*f).is_some());
            }
            m.values_mut().for_each(|v| without_timing(v, removed));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|v| without_timing(v, removed)),
        _ => {}
    }
}

fn glint_ok(args: &[&str]) {
    let (code, out, err) = common::glint(args);
    assert_eq!(code, 0, "glint {args:?}:\n{out}{err}");
}

/// Check that `merged` (a `glint merge` output) is what the unsharded sweep `whole` wrote.
fn assert_same_sweep(merged: &Path, whole: &Path) {
    // The state holds no timing: byte for byte.
    let (m, w) = (
        merged.join("sweep-state.json"),
        whole.join("sweep-state.json"),
    );
    assert!(
        std::fs::read(&m).unwrap() == std::fs::read(&w).unwrap(),
        "{} differs from {}",
        m.display(),
        w.display()
    );
    // The report: every field but the measured times, each number exactly.
    let (mut rm, mut rw) = (
        json(&merged.join("report.json")),
        json(&whole.join("report.json")),
    );
    let (mut nm, mut nw) = (0, 0);
    without_timing(&mut rm, &mut nm);
    without_timing(&mut rw, &mut nw);
    assert!(
        nw > 0,
        "no timing field found in the report: the list is stale"
    );
    assert_eq!(nm, nw);
    // As text, not as values: 0.0 == -0.0 as numbers.
    let text = |v: &serde_json::Value| serde_json::to_string(v).unwrap();
    assert!(
        text(&rm) == text(&rw),
        "merged report.json differs from the unsharded one"
    );
    // The plots without a time axis.
    for f in ["error_over_x.svg", "max_error_vs_width.svg"] {
        assert!(
            std::fs::read(merged.join(f)).unwrap() == std::fs::read(whole.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn sharded_sweep_on_a_slurm_array_merges_to_the_unsharded_run() {
    if !skip_unless_available() {
        return;
    }
    let t0 = Instant::now();
    let work = tempfile::tempdir().unwrap();
    let work = work.path();
    let out = work.join("array");

    let cluster = Cluster::start();
    let t_up = t0.elapsed();
    let script = work.join("sweep-array.sh");
    write_array_script(&script, &out);
    let shards = run_array(&cluster, &script, &out, SHARDS);
    let t_array = t0.elapsed() - t_up;
    drop(cluster);

    // Each task saw the array variables that `--shard auto` reads, and wrote its own shard.
    for (k, dir) in shards.iter().enumerate() {
        let env = std::fs::read_to_string(out.join(format!("logs/task{k}.env"))).unwrap();
        let want = format!(
            "SLURM_ARRAY_TASK_ID={k}\nSLURM_ARRAY_TASK_COUNT={SHARDS}\nSLURM_ARRAY_TASK_MIN=0\n\
             SLURM_ARRAY_TASK_MAX={}\nSLURM_ARRAY_TASK_STEP=1\n",
            SHARDS - 1
        );
        assert_eq!(env, want, "task {k}");
        let state = json(&dir.join("sweep-state.json"));
        assert_eq!(
            state["shard"],
            serde_json::json!({"k": k, "of": SHARDS}),
            "{}",
            dir.display()
        );
    }

    let merged = work.join("merged");
    let mut merge = vec!["merge"];
    merge.extend(shards.iter().map(|d| d.to_str().unwrap()));
    // the hardware columns (synthesis) are not what this test compares
    merge.extend(["--out", merged.to_str().unwrap(), "--no-hw"]);
    glint_ok(&merge);

    let whole = work.join("whole");
    let mut sweep = vec!["sweep"];
    sweep.extend(SWEEP);
    sweep.extend(["--out", whole.to_str().unwrap(), "--quiet", "--no-hw"]);
    glint_ok(&sweep);

    assert_same_sweep(&merged, &whole);
    eprintln!(
        "slurm: cluster up in {:.1} s, {SHARDS}-task array in {:.1} s, all {:.1} s",
        t_up.as_secs_f64(),
        t_array.as_secs_f64(),
        t0.elapsed().as_secs_f64()
    );
}
