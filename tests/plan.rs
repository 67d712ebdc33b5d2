//! `glint plan` and the shard-set checks of `glint merge`, without a batch engine: the Slurm
//! array script that `glint plan` writes is run task by task with the variables `sbatch`
//! gives each task, its `merge.sh` finishes the run, and the result must be the unsharded
//! sweep bit for bit. `--shard auto` reads the engines' variables; `glint merge` names
//! missing and repeated shards. (`tests/slurm.rs` submits the same script to a real Slurm
//! cluster, `tests/k8s.rs` validates the Kubernetes manifest against the Job schema.)

#[path = "cluster/compare.rs"]
mod compare;

use compare::{assert_same_sweep, json};
use std::path::{Path, PathBuf};
use std::process::Command;

const GLINT: &str = env!("CARGO_BIN_EXE_glint");
/// A small exhaustive sweep: widths 8..=10 over n in 16..=1024 (16 chunks per config).
const SWEEP: &[&str] = &["--config", "q8", "--widths", "8..=10"];
/// A small sampled sweep of more than 64 chunks per config (one per n and more).
const SAMPLED: &[&str] = &["--config", "q8", "--widths", "8..=9", "--samples", "100000"];

/// The grid samples of [`SWEEP`], counted here: every code of every width × every n.
fn sweep_samples() -> u64 {
    (8..=10).map(|w| ((1u64 << w) + 1) * (1024 - 16 + 1)).sum()
}

/// A command without the batch engines' variables of the environment the test runs in, and
/// with `GLINT_NO_HW` (the merges and sweeps here do not synthesize).
fn clean(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new(program);
    c.env("GLINT_NO_HW", "1");
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("SLURM_") || k == "JOB_COMPLETION_INDEX" || k == "GLINT_SHARD_COUNT" {
            c.env_remove(&*k);
        }
    }
    c
}

/// Run `cmd`: (exit status, stdout, stderr).
fn output(cmd: &mut Command) -> (i32, String, String) {
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `glint ARGS` with these extra variables.
fn glint_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    output(clean(GLINT).args(args).envs(env.iter().copied()))
}

fn glint_ok(args: &[&str]) -> String {
    let (code, out, err) = glint_env(args, &[]);
    assert_eq!(code, 0, "glint {args:?}:\n{out}{err}");
    out
}

/// `glint plan PLAN_ARGS --out DIR -- SWEEP`.
fn plan(dir: &Path, plan_args: &[&str]) -> (i32, String, String) {
    let mut a = vec!["plan"];
    a.extend(plan_args);
    a.extend(["--out", dir.to_str().unwrap(), "--"]);
    a.extend(SWEEP);
    glint_env(&a, &[])
}

fn plan_ok(dir: &Path, plan_args: &[&str]) -> serde_json::Value {
    let (code, out, err) = plan(dir, plan_args);
    assert_eq!(code, 0, "glint plan {plan_args:?}:\n{out}{err}");
    json(&dir.join("plan.json"))
}

/// The unsharded sweep into `dir`.
fn whole(sweep: &[&str], dir: &Path) {
    let mut a = vec!["sweep"];
    a.extend(sweep);
    a.extend(["--out", dir.to_str().unwrap(), "--quiet"]);
    glint_ok(&a);
}

/// Shards `0..of` of the sweep, each with `--shard k/of`, into `dir/shard<k>`.
fn shards(sweep: &[&str], dir: &Path, of: u32) -> Vec<PathBuf> {
    (0..of)
        .map(|k| {
            let d = dir.join(format!("shard{k}"));
            let shard = format!("{k}/{of}");
            let mut a = vec!["sweep"];
            a.extend(sweep);
            a.extend(["--shard", &shard, "--out", d.to_str().unwrap(), "--quiet"]);
            glint_ok(&a);
            d
        })
        .collect()
}

fn merge(dirs: &[PathBuf], out: &Path) -> (i32, String, String) {
    let mut a = vec!["merge".to_string()];
    a.extend(dirs.iter().map(|d| d.to_str().unwrap().to_string()));
    a.extend(["--out".into(), out.to_str().unwrap().into()]);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    glint_env(&a, &[])
}

#[test]
fn slurm_plan_run_task_by_task_merges_to_the_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("plan");
    let p = plan_ok(
        &dir,
        &["--shards", "8", "--engine", "slurm", "--rate", "1e6"],
    );
    assert_eq!(p["shards"], 8);
    assert_eq!(p["total_samples"], sweep_samples());
    assert_eq!(p["samples_per_shard"], sweep_samples().div_ceil(8));
    assert_eq!(p["calibration"], serde_json::Value::Null, "--rate given");
    let est = p["est_seconds_per_shard"].as_f64().unwrap();
    assert_eq!(est, sweep_samples().div_ceil(8) as f64 / 1e6);
    // The log directory exists before submission; the script is an 8-task array.
    assert!(dir.join("logs").is_dir() && dir.join("shards").is_dir());
    let script = std::fs::read_to_string(dir.join("sweep-array.sh")).unwrap();
    for want in [
        "#!/bin/bash\n",
        "\n#SBATCH --array=0-7\n",
        &format!("\n#SBATCH --output={}/logs/task%a.out\n", dir.display()),
        " sweep --config q8 --widths 8..=10 --shard auto --out ",
        "/shards/shard\"$SLURM_ARRAY_TASK_ID\" --quiet\n",
    ] {
        assert!(script.contains(want), "no {want:?} in\n{script}");
    }
    // No temporary file left.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["logs", "merge.sh", "plan.json", "shards", "sweep-array.sh"]
    );

    // Each task as sbatch --array=0-7 starts it.
    for k in 0..8 {
        let id = k.to_string();
        let env = [
            ("SLURM_ARRAY_TASK_ID", id.as_str()),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        let (code, out, err) = output(clean("bash").arg(dir.join("sweep-array.sh")).envs(env));
        assert_eq!(code, 0, "task {k}:\n{out}{err}");
        let state = json(&dir.join(format!("shards/shard{k}/sweep-state.json")));
        assert_eq!(state["shard"], serde_json::json!({"k": k, "of": 8}));
    }
    let (code, out, err) = output(clean("bash").arg(dir.join("merge.sh")));
    assert_eq!(code, 0, "merge.sh:\n{out}{err}");
    let w = tmp.path().join("whole");
    whole(SWEEP, &w);
    assert_same_sweep(&dir.join("merged"), &w);
}

#[test]
fn shard_seconds_sizes_the_shards_by_the_rate() {
    let tmp = tempfile::tempdir().unwrap();
    let total = sweep_samples() as f64;
    let max = plan_ok(
        &tmp.path().join("max"),
        &["--shards", "1", "--engine", "k8s", "--rate", "1"],
    )["max_shards"]
        .as_u64()
        .unwrap();
    assert!(max >= 8, "{max}");
    // rate 1000/s, shards of S seconds: ceil(total / (1000 S)).
    for (i, s) in ["10", "4.5", "2", "1000000", "0.000001"].iter().enumerate() {
        let p = plan_ok(
            &tmp.path().join(format!("s{i}")),
            &["--shard-seconds", s, "--engine", "slurm", "--rate", "1000"],
        );
        let want = ((total / (1000.0 * s.parse::<f64>().unwrap())).ceil() as u64).clamp(1, max);
        assert_eq!(p["shards"], want, "--shard-seconds {s}");
        let script =
            std::fs::read_to_string(tmp.path().join(format!("s{i}/sweep-array.sh"))).unwrap();
        assert!(script.contains(&format!("#SBATCH --array=0-{}\n", want - 1)));
    }
    // As many shards as chunks is allowed, one more is not.
    let n = max.to_string();
    plan_ok(
        &tmp.path().join("n"),
        &["--shards", &n, "--engine", "slurm", "--rate", "1"],
    );
    let n1 = (max + 1).to_string();
    let (code, _, err) = plan(
        &tmp.path().join("n1"),
        &["--shards", &n1, "--engine", "slurm"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(&format!("1 to {max} shards")), "{err}");
}

#[test]
fn calibration_measures_this_machine() {
    let tmp = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    let p = plan_ok(tmp.path(), &["--shards", "4", "--engine", "slurm"]);
    let wall = t.elapsed().as_secs_f64();
    let c = &p["calibration"];
    let (samples, seconds) = (
        c["samples"].as_u64().unwrap(),
        c["seconds"].as_f64().unwrap(),
    );
    assert!(
        samples > 0 && seconds > 0.0 && c["chunks"].as_u64().unwrap() > 0,
        "{c}"
    );
    assert!(
        seconds < wall,
        "calibration {seconds} s within the command's {wall} s"
    );
    let rate = p["rate_samples_per_s"].as_f64().unwrap();
    let (all, est) = (
        c["sweep_samples"].as_u64().unwrap(),
        c["sweep_seconds"].as_f64().unwrap(),
    );
    assert_eq!(rate, all as f64 / est);
    assert_eq!(all, p["total_samples"].as_u64().unwrap());
    // chunks of the sweep's own: the estimate covers at least the time they took
    assert!(samples <= all && est >= seconds, "{c}");
    eprintln!("plan: calibration {samples} samples in {seconds:.3} s, glint plan {wall:.2} s");
}

#[test]
fn k8s_plan_writes_an_indexed_job_and_its_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    plan_ok(
        dir,
        &[
            "--shards",
            "6",
            "--engine",
            "k8s",
            "--rate",
            "1e6",
            "--image",
            "reg/glint:1",
        ],
    );
    let m = std::fs::read_to_string(dir.join("sweep-job.yaml")).unwrap();
    for want in [
        "\napiVersion: batch/v1\nkind: Job\n",
        "\n  completionMode: Indexed\n  completions: 6\n  parallelism: 6\n",
        "image: \"reg/glint:1\"\n",
        "- \"--shard\"\n            - \"auto\"\n            - \"--out\"\n            - \"/out/shard$(JOB_COMPLETION_INDEX)\"\n",
        "- name: GLINT_SHARD_COUNT\n              value: \"6\"\n",
    ] {
        assert!(m.contains(want), "no {want:?} in\n{m}");
    }
    let merge = std::fs::read_to_string(dir.join("merge.sh")).unwrap();
    assert!(
        merge.contains("k < 6;") && merge.contains("/out/shard"),
        "{merge}"
    );
}

#[test]
fn bad_plans_are_one_line_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &[&str], &str)] = &[
        (&["--shards", "4"], &["--out", "x"], "may not contain --out"),
        (
            &["--shards", "4"],
            &["--shard=1/4"],
            "may not contain --shard",
        ),
        (
            &["--shards", "4"],
            &["--widths", "2..=8"],
            "the sweep's arguments",
        ),
        (&["--shards", "0"], &[], "1 to"),
        (&["--shards", "4", "--rate", "0"], &[], "--rate 0"),
        (&["--shards", "4", "--rate", "-3"], &[], "--rate -3"),
        (
            &["--shard-seconds", "-1", "--rate", "5"],
            &[],
            "--shard-seconds -1",
        ),
        (
            &["--shard-seconds=-1", "--rate", "5"],
            &[],
            "--shard-seconds -1",
        ),
        (
            &["--shard-seconds", "nan", "--rate", "5"],
            &[],
            "--shard-seconds NaN",
        ),
    ];
    for (i, (args, extra, want)) in cases.iter().enumerate() {
        let dir = tmp.path().join(format!("bad{i}"));
        let mut a = vec!["plan", "--engine", "slurm"];
        a.extend(*args);
        a.extend(["--out", dir.to_str().unwrap(), "--"]);
        a.extend(["--config", "q8", "--n", "16..=20"]);
        a.extend(*extra);
        let (code, out, err) = glint_env(&a, &[]);
        assert_eq!((code, out.as_str()), (2, ""), "{a:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{a:?}: {err}");
        assert!(err.contains(want), "{a:?}: {err:?} lacks {want:?}");
        assert!(!dir.exists(), "{a:?} wrote {}", dir.display());
    }
    // clap's own: no engine, an unknown one, no SWEEP-ARGS, both sizings.
    for a in [
        vec![
            "plan", "--shards", "2", "--out", "y", "--", "--config", "q8",
        ],
        vec![
            "plan", "--shards", "2", "--engine", "pbs", "--out", "y", "--", "--config", "q8",
        ],
        vec!["plan", "--shards", "2", "--engine", "k8s", "--out", "y"],
        vec![
            "plan",
            "--shards",
            "2",
            "--shard-seconds",
            "3",
            "--engine",
            "k8s",
            "--out",
            "y",
            "--",
            "--n",
            "16..=20",
        ],
    ] {
        let (code, _, err) = glint_env(&a, &[]);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{a:?}: {err}");
    }
}

#[test]
fn shard_auto_reads_the_engines_variables() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str], env: &[(&str, &str)]| {
        let d = tmp.path().join(name);
        let mut a = vec!["sweep", "--config", "q8", "--n", "16..=20", "--quiet"];
        a.extend(["--out", d.to_str().unwrap(), "--shard", "auto"]);
        a.extend(extra);
        let r = glint_env(&a, env);
        (r, d)
    };
    let shard = |d: &Path| json(&d.join("sweep-state.json"))["shard"].clone();
    let ((code, _, err), d) = run(
        "k8s",
        &[],
        &[("JOB_COMPLETION_INDEX", "2"), ("GLINT_SHARD_COUNT", "3")],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(shard(&d), serde_json::json!({"k": 2, "of": 3}));
    let ((code, _, err), d) = run(
        "k8s-count",
        &["--shard-count", "5"],
        &[("JOB_COMPLETION_INDEX", "4")],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(shard(&d), serde_json::json!({"k": 4, "of": 5}));
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "9"),
        ("SLURM_ARRAY_TASK_MIN", "3"),
        ("SLURM_ARRAY_TASK_MAX", "9"),
        ("SLURM_ARRAY_TASK_STEP", "3"),
    ];
    let ((code, _, err), d) = run("slurm", &[], &slurm);
    assert_eq!(code, 0, "{err}");
    assert_eq!(shard(&d), serde_json::json!({"k": 2, "of": 3}));
    for (name, extra, env, want) in [
        ("none", &[][..], &[][..], "neither SLURM_ARRAY_TASK_ID"),
        (
            "nocount",
            &[],
            &[("JOB_COMPLETION_INDEX", "0")][..],
            "set GLINT_SHARD_COUNT",
        ),
        (
            "past",
            &["--shard-count", "2"][..],
            &[("JOB_COMPLETION_INDEX", "2")][..],
            "not below the shard count 2",
        ),
        (
            "nan",
            &[],
            &[("JOB_COMPLETION_INDEX", "one"), ("GLINT_SHARD_COUNT", "2")][..],
            "JOB_COMPLETION_INDEX=\"one\"",
        ),
        (
            "contra",
            &["--shard-count", "4"][..],
            &slurm[..],
            "has 3 tasks",
        ),
    ] {
        let ((code, out, err), d) = run(name, extra, env);
        assert_eq!((code, out.as_str()), (2, ""), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.contains(want), "{name}: {err:?} lacks {want:?}");
        assert!(!d.exists(), "{name}");
    }
}

#[test]
fn merge_names_missing_and_repeated_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let dirs = shards(SWEEP, tmp.path(), 8);
    let pick = |ks: &[usize]| ks.iter().map(|&k| dirs[k].clone()).collect::<Vec<_>>();
    let cases: &[(&[usize], &str)] = &[
        (&[0, 1, 2, 4, 5, 6], "merge: missing shards 3, 7 of 8"),
        (&[0, 1, 2, 3, 4, 5, 6], "merge: missing shard 7 of 8"),
        (
            &[0, 1, 2, 2, 3, 4, 5, 6, 7],
            "merge: shard 2 of 8 given twice",
        ),
        (
            &[0, 1, 2, 2, 2, 3, 4, 5, 6, 7],
            "merge: shard 2 of 8 given 3 times",
        ),
        (
            &[0, 0, 1, 2, 3, 4, 4, 5, 6],
            "merge: shards 0, 4 of 8 given more than once",
        ),
    ];
    for (i, (ks, want)) in cases.iter().enumerate() {
        let out = tmp.path().join(format!("m{i}"));
        let (code, stdout, err) = merge(&pick(ks), &out);
        assert_eq!((code, stdout.as_str()), (2, ""), "{ks:?}: {err}");
        assert_eq!(err.trim_end(), format!("glint: {want}"), "{ks:?}");
        assert!(!out.exists(), "{ks:?}");
    }
    // Shards of two different splits.
    let other = shards(SWEEP, &tmp.path().join("of2"), 2);
    let mut mixed = pick(&[0, 1, 2, 3]);
    mixed.extend(other);
    let (code, _, err) = merge(&mixed, &tmp.path().join("mixed"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("shards of different splits"), "{err}");
}

#[test]
fn sixty_four_shards_merge_to_the_unsharded_run_and_merging_is_idempotent() {
    let tmp = tempfile::tempdir().unwrap();
    let dirs = shards(SAMPLED, &tmp.path().join("shards"), 64);
    let w = tmp.path().join("whole");
    whole(SAMPLED, &w);
    let (m1, m2) = (tmp.path().join("m1"), tmp.path().join("m2"));
    for m in [&m1, &m2] {
        let (code, _, err) = merge(&dirs, m);
        assert_eq!(code, 0, "{err}");
    }
    assert_same_sweep(&m1, &w);
    // The same set merged twice: the same files, each byte for byte but for measured times
    // (the top-level files; `configs/` holds the family's non-preset configs).
    let files = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.file_type().unwrap().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(files(&m1), files(&m2));
    // The state and the plots without a time axis byte for byte; the report but for the
    // times measured as it is written (elapsed_s, ns_per_sample: also in report.md, the
    // accuracy-cost plot and report.html, which holds both, which are therefore not compared).
    for f in files(&m1) {
        let (a, b) = (
            std::fs::read(m1.join(&f)).unwrap(),
            std::fs::read(m2.join(&f)).unwrap(),
        );
        match f.as_str() {
            "report.json" => {
                let (mut x, mut y) = (json(&m1.join(&f)), json(&m2.join(&f)));
                let (mut nx, mut ny) = (0, 0);
                compare::without_timing(&mut x, &mut nx);
                compare::without_timing(&mut y, &mut ny);
                assert!(nx > 0 && nx == ny);
                assert_eq!(x.to_string(), y.to_string(), "{f}");
            }
            "report.md" | "accuracy_cost.svg" | "report.html" => {}
            _ => assert!(a == b, "{f} differs between two merges of the same shards"),
        }
    }
    assert!(files(&m1).contains(&"sweep-state.json".to_string()));
}
