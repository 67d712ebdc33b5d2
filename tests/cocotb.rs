//! `examples/cocotb/`: a cocotb test drives the reference RTL (Icarus, through cocotb's
//! runner) with a JSONL golden set and writes the DUT's results, which `glint verify` checks;
//! the same test on a broken DUT must fail. Skipped with a message when cocotb or iverilog
//! is missing, unless the environment variable `CI` is set (then a failure).

mod common;

use common::glint;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `glint verify` of a results file: (exit status, stdout and stderr).
fn verify(manifest: &Path, results: &Path) -> (i32, String) {
    let (code, so, se) = glint(&[
        "verify",
        "--golden",
        manifest.to_str().unwrap(),
        "--dut",
        results.to_str().unwrap(),
    ]);
    (code, so + &se)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// True when python3 with cocotb 2 and iverilog are there; otherwise skip (fail under CI).
fn tools() -> bool {
    let cocotb = Command::new("python3")
        .args([
            "-c",
            "import cocotb, cocotb_tools.runner; assert int(cocotb.__version__.split('.')[0]) >= 2",
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    let iverilog = Command::new("iverilog").arg("-V").output().is_ok();
    if cocotb && iverilog {
        return true;
    }
    let msg = format!("cocotb 2 (pip install cocotb): {cocotb}, iverilog: {iverilog}");
    assert!(
        std::env::var_os("CI").is_none(),
        "{msg}; CI is set, so this is a failure"
    );
    eprintln!("skipped: {msg}");
    false
}

/// Run examples/cocotb/run.py on a manifest; the results file.
fn run(manifest: &Path, results: &Path, extra: &[&str]) -> Output {
    Command::new("python3")
        .arg(root().join("examples/cocotb/run.py"))
        .arg(manifest)
        .arg(results)
        .args(extra)
        .output()
        .expect("python3")
}

#[test]
fn cocotb_results_pass_glint_verify_and_a_broken_dut_fails() {
    if !tools() {
        return;
    }
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("set");
    let (code, so, se) = glint(&[
        "vectors",
        "--config",
        "q8",
        "--count",
        "8000",
        "--seed",
        "11",
        "--format",
        "jsonl",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{so}{se}");
    let m = dir.join("q8.jsonl.json");
    let good = t.path().join("good.jsonl");
    let o = run(
        &m,
        &good,
        &["--build-dir", t.path().join("b1").to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", text(&o));
    let (code, s) = verify(&m, &good);
    assert_eq!(code, 0, "{s}");
    assert!(
        s.contains("8000 vectors, 0 mismatches; compared lobe, out"),
        "{s}"
    );

    let bad = t.path().join("bad.jsonl");
    let o = run(
        &m,
        &bad,
        &[
            "--broken",
            "--build-dir",
            t.path().join("b2").to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let (code, s) = verify(&m, &bad);
    assert_eq!(code, 1, "{s}");
    assert!(s.lines().any(|l| l.starts_with("vector ")), "{s}");
}
