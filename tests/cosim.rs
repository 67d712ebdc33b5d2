//! Co-simulation: golden vectors from `glint vectors` through the hand-written RTL in
//! `hdl_ref/` under Icarus Verilog (100 000 vectors per config) and Verilator (1 000 000 per
//! config and pipelining setting) — q8, q12, q16, q24, `vectors/mixed` and
//! `vectors/truncated` (all four squarers truncated, with each kind of compensation) — with the testbench parameters taken from the manifest plus
//! one of the pipelining settings below; and the truncated-squarer self-test
//! (`hdl_ref/tb_tsquare.v`). Skipped with an install hint when a simulator is missing, unless
//! the environment variable `CI` is set (then a missing simulator is a failure).

use std::path::{Path, PathBuf};
use std::process::Command;

const ICARUS_COUNT: u64 = 100_000;
const VERILATOR_COUNT: u64 = 1_000_000;

/// Pipelining settings added to the manifest's parameters (hdl_ref/README.md): the defaults
/// (the manifest alone), a register after every adder level and after the partial products
/// with the coefficient from a ROM, behavioural products with uneven stage counts, more
/// stages than adder levels (the surplus delays the block outputs), and the ECP5 DSP path
/// (`glint hw --pipe dsp`: MULT18X18D instantiated, simulated with the model
/// hdl_ref/sim_mult18x18d.v). Verilator runs every setting for every config; Icarus, being
/// slower, one setting per config (rotating over the configs, so each setting is simulated by
/// both).
const SETTINGS: [(&str, &[&str]); 5] = [
    ("default", &[]),
    (
        "full",
        &[
            "PIPE_MUL=6",
            "PIPE_SQ=4",
            "PIPE_NL=3",
            "PIPE_COEF=6",
            "COEF_IMPL=1",
        ],
    ),
    (
        "behavioural",
        &[
            "ARITH=0",
            "PIPE_MUL=2",
            "PIPE_SQ=3",
            "PIPE_NL=1",
            "PIPE_COEF=2",
        ],
    ),
    (
        "deep",
        &["PIPE_MUL=8", "PIPE_SQ=6", "PIPE_NL=4", "PIPE_COEF=8"],
    ),
    (
        "dsp",
        &[
            "ARITH=2",
            "PIPE_MUL=4",
            "PIPE_SQ=3",
            "PIPE_NL=4",
            "PIPE_COEF=4",
        ],
    ),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// True when both simulators run; otherwise skip (or fail under CI).
fn simulators_present() -> bool {
    let ok = |cmd: &str, arg: &str| {
        Command::new(cmd)
            .arg(arg)
            .output()
            .is_ok_and(|o| o.status.success() || !o.stdout.is_empty() || !o.stderr.is_empty())
    };
    let missing: Vec<&str> = [("iverilog", "-V"), ("verilator", "--version")]
        .into_iter()
        .filter(|(c, a)| !ok(c, a))
        .map(|(c, _)| c)
        .collect();
    if missing.is_empty() {
        return true;
    }
    let msg = format!(
        "co-simulation needs {} (install with: apt-get install iverilog verilator)",
        missing.join(" and ")
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this is a failure");
    }
    eprintln!("SKIPPED: {msg}");
    false
}

fn glint_vectors(config: &str, count: u64, seed: u64, out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["vectors", "--config", config, "--count"])
        .arg(count.to_string())
        .args(["--seed", &seed.to_string(), "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "glint vectors {config}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The only JSON manifest in `dir`: its path and parsed value.
fn manifest(dir: &Path) -> (PathBuf, serde_json::Value) {
    let p = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .expect("a manifest");
    let v = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    (p, v)
}

/// `NAME=VALUE` testbench parameters from the manifest's `rtl.params` (the ROM file resolved
/// against the manifest's directory).
fn params(dir: &Path, m: &serde_json::Value) -> Vec<String> {
    m["rtl"]["params"]
        .as_object()
        .expect("rtl.params")
        .iter()
        .map(|(k, v)| {
            let v = v.as_str().expect("string parameter");
            if k == "COEF_ROM" {
                format!("{k}={}", dir.join(v).display())
            } else {
                format!("{k}={v}")
            }
        })
        .collect()
}

/// Run a testbench script; returns (exit success, passed, failed, output).
fn run_tb(
    script: &str,
    vectors: &Path,
    count: u64,
    params: &[String],
    seed: u64,
) -> (bool, u64, u64, String) {
    let o = Command::new(root().join("hdl_ref").join(script))
        .arg(vectors)
        .arg(count.to_string())
        .args(params)
        .arg(format!("+seed={seed}"))
        .env("CS16_VERILATOR_JOBS", "1")
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = text
        .lines()
        .rev()
        .find_map(|l| {
            let (p, f) = l.split_once(" passed, ")?;
            Some((
                p.trim().parse().ok()?,
                f.strip_suffix(" failed")?.parse().ok()?,
            ))
        })
        .unwrap_or_else(|| panic!("{script}: no summary line in:\n{text}"));
    (o.status.success(), summary.0, summary.1, text)
}

fn tail(s: &str) -> String {
    let l: Vec<&str> = s.lines().collect();
    l[l.len().saturating_sub(15)..].join("\n")
}

fn cosim_one(index: usize, config: &str, tmp: &Path) -> Vec<String> {
    let mut log = Vec::new();
    for (script, count, seed) in [
        ("run_iverilog.sh", ICARUS_COUNT, 11),
        ("run_verilator.sh", VERILATOR_COUNT, 12),
    ] {
        let dir = tmp.join(script);
        glint_vectors(config, count, seed, &dir);
        let (mpath, m) = manifest(&dir);
        assert_eq!(m["count"].as_u64(), Some(count));
        let data = dir.join(m["data"]["file"].as_str().unwrap());
        let settings: Vec<_> = if script == "run_iverilog.sh" {
            vec![SETTINGS[index % SETTINGS.len()]]
        } else {
            SETTINGS.to_vec()
        };
        for (name, extra) in settings {
            let mut p = params(&dir, &m);
            p.extend(extra.iter().map(|s| s.to_string()));
            let t = std::time::Instant::now();
            let (ok, passed, failed, text) = run_tb(script, &data, count, &p, seed);
            assert!(
                ok && passed == count && failed == 0,
                "{config} ({}) under {script}, setting {name}: {passed} passed, {failed} failed of {count}\n{}",
                mpath.display(),
                tail(&text)
            );
            log.push(format!(
                "{config}: {script} [{name}] {passed} passed, 0 failed in {:.1} s",
                t.elapsed().as_secs_f64()
            ));
        }
    }
    log
}

#[test]
fn six_configs_match_the_rtl_under_icarus_and_verilator() {
    if !simulators_present() {
        return;
    }
    let mixed = root().join("vectors/mixed.config.json");
    let truncated = root().join("vectors/truncated.config.json");
    let configs = [
        "q8".to_string(),
        "q12".into(),
        "q16".into(),
        "q24".into(),
        mixed.display().to_string(),
        truncated.display().to_string(),
    ];
    let tmp = tempfile::tempdir().unwrap();
    // Two workers share the configs (the machine is assumed to have about two cores).
    let next = std::sync::atomic::AtomicUsize::new(0);
    let logs = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(c) = configs.get(i) else { break };
                let l = cosim_one(i, c, &tmp.path().join(i.to_string()));
                logs.lock().unwrap().extend(l);
            });
        }
    });
    let logs = logs.into_inner().unwrap();
    for l in &logs {
        eprintln!("{l}");
    }
    assert_eq!(logs.len(), (1 + SETTINGS.len()) * configs.len());
}

#[test]
fn truncated_squarers_match_the_definition() {
    if !simulators_present() {
        return;
    }
    let o = Command::new(root().join("hdl_ref").join("run_tsquare.sh"))
        .arg("verilator")
        .env("CS16_VERILATOR_JOBS", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    let summary = text
        .lines()
        .rev()
        .find(|l| l.ends_with(" failed"))
        .unwrap_or("")
        .to_string();
    assert!(
        o.status.success() && summary.ends_with(" passed, 0 failed") && !summary.starts_with("0 "),
        "tb_tsquare under Verilator: {summary}\n{}",
        tail(&text)
    );
    eprintln!("tb_tsquare: {summary}");
}

#[test]
fn empty_short_and_x_filled_vector_files_fail_the_testbench() {
    if !simulators_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("set");
    glint_vectors("q12", 3000, 1, &dir);
    let (_, m) = manifest(&dir);
    let p = params(&dir, &m);
    let full = std::fs::read_to_string(dir.join("q12.hex")).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let empty = tmp.path().join("empty.hex");
    std::fs::write(&empty, "").unwrap();
    let short = tmp.path().join("short.hex");
    std::fs::write(&short, lines[..2999].join("\n") + "\n").unwrap();
    let xfill = tmp.path().join("x.hex");
    let mut xl: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    xl[1500] = "x".repeat(xl[1500].len());
    std::fs::write(&xfill, xl.join("\n") + "\n").unwrap();
    // the complete file passes, so the failures below are caused by the files
    let (ok, passed, _, text) = run_tb("run_iverilog.sh", &dir.join("q12.hex"), 3000, &p, 1);
    assert!(ok && passed == 3000, "{}", tail(&text));
    for script in ["run_iverilog.sh", "run_verilator.sh"] {
        for f in [&empty, &short, &xfill] {
            let (ok, passed, failed, text) = run_tb(script, f, 3000, &p, 1);
            assert!(
                !ok && failed >= 1 && passed < 3000,
                "{script} {} should fail:\n{}",
                f.display(),
                tail(&text)
            );
        }
    }
    // Icarus names the X vector by its number from 1 (line 1501 of the file)
    let (_, _, _, text) = run_tb("run_iverilog.sh", &xfill, 3000, &p, 1);
    assert!(
        text.contains("ERROR: vector 1501 not loaded"),
        "{}",
        tail(&text)
    );
    // one changed digit of `out` on line 1234: the testbench and glint verify both name
    // vector 1234
    let mut fl: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let last = fl[1233].pop().unwrap();
    fl[1233].push(if last == '0' { '1' } else { '0' });
    let flipped = tmp.path().join("flip.hex");
    std::fs::write(&flipped, fl.join("\n") + "\n").unwrap();
    let (ok, passed, failed, text) = run_tb("run_iverilog.sh", &flipped, 3000, &p, 1);
    assert!(!ok && (passed, failed) == (2999, 1), "{}", tail(&text));
    assert!(
        text.contains("MISMATCH: vector 1234: x="),
        "{}",
        tail(&text)
    );
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["verify", "--golden"])
        .arg(dir.join("q12.json"))
        .arg("--dut")
        .arg(&flipped)
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{so}");
    assert!(so.lines().any(|l| l.starts_with("vector 1234: x=")), "{so}");
}

/// The DSP setting simulated above is `glint hw --pipe dsp` (the design whose figures
/// BENCHMARKS.md gives).
#[test]
fn the_dsp_setting_is_glints_dsp_pipelining() {
    let mut want: Vec<String> = glint::hw::Pipelining::DSP
        .params()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    let mut got: Vec<String> = SETTINGS
        .iter()
        .find(|(n, _)| *n == "dsp")
        .expect("a dsp setting")
        .1
        .iter()
        .map(|s| s.to_string())
        .collect();
    want.sort();
    got.sort();
    assert_eq!(got, want);
    assert!(got.contains(&"ARITH=2".to_string()));
}
