//! Co-simulation of the VHDL-2008 reference in `hdl_ref/vhdl/` under GHDL: golden vectors
//! from `glint vectors` (100 000 per config for q8, q12, q16, q24, `vectors/mixed`,
//! `vectors/truncated` and two
//! configs that reach wrap and the nl-only output; 20 000 for a 44..48-bit config) and the
//! committed `vectors/*.hex` sets, run with the testbench generics taken from each manifest
//! alone (`hdl_ref/vhdl/run_ghdl.sh`); broken DUTs and damaged sets that must fail; the
//! truncated squarer against an exact integer model of docs/datapath.md; the limb multiply
//! against fixed_pkg's `*`; GHDL synthesis of every config; and the `examples/vhdl` flow as
//! its README writes it. Skipped with an install hint when GHDL (or python3) is missing,
//! unless the environment variable `CI` is set.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Vectors per generated set of the five main configs.
const COUNT: u64 = 100_000;

/// blinn-phong (no nl), linear coefficient, every rounding mode, a 2-bit integer part that
/// wraps.
const WRAP_CONFIG: &str = r#"{"name": "wrap", "model": "blinn-phong", "coef": "paper",
 "input": {"frac": 12}, "mul": {"frac": 14, "round": "half-down"},
 "square": [{"frac": 11, "round": "ceil"}, {"frac": 13, "round": "trunc"},
            {"frac": 12, "round": "half-up"}, {"frac": 15, "round": "half-down"}],
 "coef_mul": {"int": 2, "frac": 10, "round": "half-up", "overflow": "wrap",
              "const_frac": 12, "const_int": 9}}"#;

/// phong-modified without a coefficient multiply: the output is the nl stage.
const NLONLY_CONFIG: &str = r#"{"name": "nlonly", "model": "phong-modified", "coef": "exact",
 "input": {"frac": 9}, "mul": {"frac": 7, "round": "half-up"},
 "square": [{"frac": 6, "round": "half-down"}, {"frac": 5, "round": "ceil"},
            {"frac": 8, "round": "half-even"}, {"frac": 6, "round": "half-up"}],
 "nl": {"input_frac": 7, "frac": 5, "round": "half-down"}}"#;

/// 44..48-bit words: 105-bit coefficient products, constants above 2^32.
const WIDE_CONFIG: &str = r#"{"name": "wide", "model": "blinn-phong-modified", "coef": "paper",
 "input": {"frac": 48}, "mul": {"frac": 47, "round": "half-even"},
 "square": [{"frac": 48, "round": "half-up"}, {"frac": 46, "round": "ceil"},
            {"frac": 48, "round": "half-down"}, {"frac": 45, "round": "trunc"}],
 "nl": {"input_frac": 44, "frac": 48, "round": "half-even"},
 "coef_mul": {"int": 4, "frac": 48, "round": "ceil", "overflow": "saturate",
              "const_frac": 48, "const_int": 8}}"#;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn vhdl_dir() -> PathBuf {
    root().join("hdl_ref").join("vhdl")
}

/// True when GHDL and python3 run; otherwise skip (or fail under CI).
fn ghdl_present() -> bool {
    let runs = |cmd: &str| {
        Command::new(cmd)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let missing: Vec<&str> = ["ghdl", "python3"]
        .into_iter()
        .filter(|c| !runs(c))
        .collect();
    if missing.is_empty() {
        return true;
    }
    let msg = format!(
        "VHDL co-simulation needs {} (install with: apt-get install ghdl python3)",
        missing.join(" and ")
    );
    if std::env::var_os("CI").is_some() {
        panic!("{msg}; CI is set, so this is a failure");
    }
    eprintln!("SKIPPED: {msg}");
    false
}

/// `glint vectors` for `config` into `dir`; returns the manifest `dir/NAME.json`.
fn vectors(config: &str, name: &str, count: u64, seed: u64, dir: &Path) -> PathBuf {
    let (code, _, err) = common::glint(&[
        "vectors",
        "--config",
        config,
        "--count",
        &count.to_string(),
        "--seed",
        &seed.to_string(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "glint vectors --config {config}: {err}");
    dir.join(format!("{name}.json"))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The outcome of one testbench run.
struct Run {
    /// Exit status of the script (0 only if every vector passed).
    code: i32,
    /// The summary line's counts; `None` if there was none.
    summary: Option<(u64, u64)>,
    /// stdout and stderr.
    text: String,
}

impl Run {
    fn passed_all(&self, count: u64) -> bool {
        self.code == 0 && self.summary == Some((count, 0))
    }

    fn tail(&self) -> String {
        let l: Vec<&str> = self.text.lines().collect();
        l[l.len().saturating_sub(25)..].join("\n")
    }
}

fn run(cmd: &mut Command) -> Run {
    let o = cmd.output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = String::from_utf8_lossy(&o.stdout)
        .lines()
        .rev()
        .find_map(|l| {
            let (p, f) = l.split_once(" passed, ")?;
            Some((p.parse().ok()?, f.strip_suffix(" failed")?.parse().ok()?))
        });
    Run {
        code: o.status.code().unwrap_or(-1),
        summary,
        text,
    }
}

/// `run_ghdl.sh MANIFEST ARGS...`
fn run_ghdl(manifest: &Path, args: &[&str]) -> Run {
    run(Command::new(vhdl_dir().join("run_ghdl.sh"))
        .arg(manifest)
        .args(args))
}

/// One generated set: generate, simulate, synthesize.
fn cosim_generated(config: &str, name: &str, count: u64, seed: u64, dir: &Path) -> String {
    let manifest = vectors(config, name, count, seed, dir);
    assert_eq!(json(&manifest)["count"].as_u64(), Some(count));
    let t = std::time::Instant::now();
    let r = run_ghdl(&manifest, &[]);
    assert!(
        r.passed_all(count),
        "{name} ({}): exit {}, summary {:?} of {count}\n{}",
        manifest.display(),
        r.code,
        r.summary,
        r.tail()
    );
    let secs = t.elapsed().as_secs_f64();
    // the same config through GHDL's synthesis
    let net = dir.join("net.v");
    let s = run(Command::new(vhdl_dir().join("synth_ghdl.sh"))
        .arg(&manifest)
        .arg(&net));
    assert_eq!(s.code, 0, "synth_ghdl.sh {name}:\n{}", s.tail());
    let netlist = std::fs::read_to_string(&net).unwrap();
    assert!(
        netlist.contains("module cs16_pipeline"),
        "{name}: no top module in the netlist"
    );
    format!(
        "{name}: {count} passed, 0 failed in {secs:.1} s ({:.0} vectors/s)",
        count as f64 / secs
    )
}

#[test]
fn generated_sets_match_the_vhdl_reference() {
    if !ghdl_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut jobs: Vec<(String, &str, u64)> = Vec::new();
    let mixed = root().join("vectors/mixed.config.json");
    let truncated = root().join("vectors/truncated.config.json");
    for (name, text) in [
        ("wrap", WRAP_CONFIG),
        ("nlonly", NLONLY_CONFIG),
        ("wide", WIDE_CONFIG),
    ] {
        let p = tmp.path().join(format!("{name}.config.json"));
        std::fs::write(&p, text).unwrap();
        let count = if name == "wide" { 20_000 } else { COUNT };
        jobs.push((p.display().to_string(), name, count));
    }
    // the most expensive first, so that the two workers finish together
    let mut main: Vec<(String, &str, u64)> = vec![
        (truncated.display().to_string(), "truncated", COUNT),
        ("q24".into(), "q24", COUNT),
        ("q16".into(), "q16", COUNT),
        ("q12".into(), "q12", COUNT),
        (mixed.display().to_string(), "mixed", COUNT),
        ("q8".into(), "q8", COUNT),
    ];
    main.append(&mut jobs);
    let jobs = main;
    let next = AtomicUsize::new(0);
    let logs = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some((config, name, count)) = jobs.get(i) else {
                    break;
                };
                let dir = tmp.path().join(name);
                let line = cosim_generated(config, name, *count, 31 + i as u64, &dir);
                logs.lock().unwrap().push(line);
            });
        }
    });
    let logs = logs.into_inner().unwrap();
    for l in &logs {
        eprintln!("{l}");
    }
    assert_eq!(logs.len(), jobs.len());
}

#[test]
fn committed_sets_match_the_vhdl_reference() {
    if !ghdl_present() {
        return;
    }
    let mut manifests: Vec<PathBuf> = std::fs::read_dir(root().join("vectors"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.ends_with(".json") && !n.ends_with(".config.json")
        })
        .collect();
    manifests.sort();
    assert!(manifests.len() >= 5, "committed sets: {manifests:?}");
    for m in &manifests {
        let count = json(m)["count"].as_u64().unwrap();
        let r = run_ghdl(m, &[]);
        assert!(
            r.passed_all(count),
            "{}: exit {}, summary {:?} of {count}\n{}",
            m.display(),
            r.code,
            r.summary,
            r.tail()
        );
    }
}

fn has_line(r: &Run, prefix: &str) -> bool {
    r.text.lines().any(|l| l.starts_with(prefix))
}

/// A wrong DUT must fail: asserts a failing exit status, a summary with failures and at
/// least one listed mismatch (`vector V` from tb_cs16, `line L` from the operand testbenches).
fn must_fail(what: &str, r: &Run) -> u64 {
    let failed = r.summary.map_or(0, |s| s.1);
    assert!(
        r.code != 0 && failed > 0 && (has_line(r, "vector ") || has_line(r, "line ")),
        "{what} should fail with listed mismatches:\n{}",
        r.tail()
    );
    failed
}

#[test]
fn broken_duts_fail_the_testbench() {
    if !ghdl_present() {
        return;
    }
    let vectors = root().join("vectors");
    // a wrong rounding mode in one squarer of an all-trunc config
    let r = run_ghdl(&vectors.join("q16.json"), &["4000", "RND_SQ2=4"]);
    must_fail("q16 with RND_SQ2=4 (half-even for trunc)", &r);
    // half-up for half-even at the output: only the coefficient ties tell them apart
    let r = run_ghdl(&vectors.join("mixed.json"), &["RND_OUT=2"]);
    let failed = must_fail("mixed with RND_OUT=2 (half-up for half-even)", &r);
    assert!(failed < 1000, "only ties differ, {failed} failed");
    // one ROM word 2^-6 too large (the entry of n = 16, which the corner cases use)
    let tmp = tempfile::tempdir().unwrap();
    let rom = std::fs::read_to_string(vectors.join("mixed.coef.hex")).unwrap();
    let mut words: Vec<String> = rom.lines().map(str::to_string).collect();
    let w = u64::from_str_radix(&words[0], 16).unwrap() + (1 << 8);
    words[0] = format!("{w:0width$x}", width = words[0].len());
    let bad_rom = tmp.path().join("bad.coef.hex");
    std::fs::write(&bad_rom, words.join("\n") + "\n").unwrap();
    let r = run_ghdl(
        &vectors.join("mixed.json"),
        &[&format!("COEF_ROM={}", bad_rom.display())],
    );
    must_fail("mixed with c(16) + 2^-6", &r);
    // saturate instead of wrap, and a linear constant off by one
    let cfg = tmp.path().join("wrap.config.json");
    std::fs::write(&cfg, WRAP_CONFIG).unwrap();
    let m = vectors_for(&cfg, "wrap", tmp.path());
    must_fail("wrap with OVF_OUT=0", &run_ghdl(&m, &["OVF_OUT=0"]));
    let b = json(&m)["rtl"]["params"]["COEF_B"]
        .as_str()
        .unwrap()
        .to_string();
    let b1 = format!("COEF_B={}", b.parse::<u64>().unwrap() + 1);
    must_fail("wrap with COEF_B + 1", &run_ghdl(&m, &[&b1]));
    // the unchanged set passes, so the failures above come from the changes
    assert!(run_ghdl(&m, &[]).passed_all(5000));
}

fn vectors_for(cfg: &Path, name: &str, tmp: &Path) -> PathBuf {
    vectors(cfg.to_str().unwrap(), name, 5000, 9, &tmp.join(name))
}

#[test]
fn damaged_vector_files_fail_with_their_line_numbers() {
    if !ghdl_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let m = root().join("vectors/q12.json");
    let golden = std::fs::read_to_string(root().join("vectors/q12.hex")).unwrap();
    let lines: Vec<&str> = golden.lines().collect();
    let write = |name: &str, text: String| {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        format!("VECTORS={}", p.display())
    };
    // the last digit of line 1234 (part of `out`) changed: exactly that vector fails, numbered
    // from 1 like glint verify numbers it
    let mut flipped: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let l = &mut flipped[1233];
    let last = l.pop().unwrap();
    l.push(if last == '0' { '1' } else { '0' });
    let f = write("flip.hex", flipped.join("\n") + "\n");
    let r = run_ghdl(&m, &["16000", &f]);
    assert_eq!(r.summary, Some((15999, 1)), "{}", r.tail());
    assert!(r.code != 0 && has_line(&r, "vector 1234: "), "{}", r.tail());
    // a comment line and a blank line in front move it to line 1236 (lines count from 1); it
    // is still vector 1234
    let f = write(
        "comment.hex",
        "// golden set\n\n".to_string() + &flipped.join("\n") + "\n",
    );
    let r = run_ghdl(&m, &["16000", &f]);
    assert_eq!(r.summary, Some((15999, 1)), "{}", r.tail());
    assert!(has_line(&r, "vector 1234 (line 1236): "), "{}", r.tail());
    // an x digit, a short file, an empty file, a missing file
    let mut xl: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    xl[1499] = "x".repeat(xl[1499].len());
    let cases = [
        (
            write("x.hex", xl.join("\n") + "\n"),
            "line 1500: character 'x'",
        ),
        (
            write("short.hex", lines[..2999].join("\n") + "\n"),
            "fewer than COUNT",
        ),
        (write("empty.hex", String::new()), "fewer than COUNT"),
        (
            format!("VECTORS={}", tmp.path().join("none.hex").display()),
            "cannot open",
        ),
    ];
    for (arg, msg) in &cases {
        let r = run_ghdl(&m, &["3000", arg]);
        let (passed, failed) = r.summary.unwrap_or((0, 0));
        assert!(
            r.code != 0 && passed < 3000 && passed + failed == 3000 && r.text.contains(msg),
            "{arg} should fail with '{msg}':\n{}",
            r.tail()
        );
    }
    // the manifest's own file damaged: refused before simulating (SHA-256)
    let dir = tmp.path().join("set");
    std::fs::create_dir(&dir).unwrap();
    std::fs::copy(&m, dir.join("q12.json")).unwrap();
    std::fs::write(dir.join("q12.hex"), flipped.join("\n") + "\n").unwrap();
    let r = run_ghdl(&dir.join("q12.json"), &[]);
    assert!(r.code == 2 && r.text.contains("SHA-256"), "{}", r.tail());
}

// ---- truncated squarers ---------------------------------------------------------------------

/// T_t(a) of docs/datapath.md: the folded square's bits of weight >= 2^t.
fn folded_kept(a: u128, p: u32, t: u32) -> u128 {
    let bit = |i: u32| (a >> i) & 1 == 1;
    let mut s = 0u128;
    for i in 0..p {
        if bit(i) && 2 * i >= t {
            s += 1 << (2 * i);
        }
        for j in i + 1..p {
            if bit(i) && bit(j) && i + j + 1 >= t {
                s += 1 << (i + j + 1);
            }
        }
    }
    s
}

/// round(v, from, to, mode) of docs/datapath.md (modes 0..4).
fn round(v: u128, from: u32, to: u32, mode: u32) -> u128 {
    if to >= from {
        return v << (to - from);
    }
    let s = from - to;
    let (q, r, h) = (v >> s, v & ((1 << s) - 1), 1u128 << (s - 1));
    let inc = match mode {
        0 => false,
        1 => r != 0,
        2 => r >= h,
        3 => r > h,
        _ => r > h || (r == h && q & 1 == 1),
    };
    q + inc as u128
}

/// The "mean" compensation of docs/datapath.md.
fn mean_comp(p: u32, t: u32) -> u128 {
    let mut e4 = 0u128;
    for i in 0..p {
        if 2 * i < t {
            e4 += 1 << (2 * i + 1);
        }
        for j in i + 1..p {
            if i + j + 1 < t {
                e4 += 1 << (i + j + 1);
            }
        }
    }
    ((1u128 << t) * ((e4 + (1 << (t + 1))) >> (t + 2))).min((1 << (p + 1)) - 1)
}

fn tsquare(a: u128, p: u32, f: u32, t: u32, c: u128, mode: u32) -> u128 {
    if a == 1 << p {
        1 << f
    } else {
        round(folded_kept(a, p, t) + c, 2 * p, f, mode)
    }
}

/// Operands: every code for small P, else corners and pseudo-random codes.
fn operands(p: u32) -> Vec<u128> {
    if p <= 12 {
        return (0..=1u128 << p).collect();
    }
    let mut v = vec![0, 1, 2, (1 << p) - 1, (1 << p) - 2, 1 << (p - 1), 1 << p];
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..1500 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        v.push(x as u128 & ((1 << p) - 1));
    }
    v
}

/// Analyzes every file of `rtl.f` and `tb.f` into `dir/work`; returns `ghdl -r` for it.
fn analyzed(dir: &Path) -> impl Fn(&str) -> Command {
    let work = dir.join("work");
    std::fs::create_dir(&work).unwrap();
    let mut sources = Vec::new();
    for list in ["rtl.f", "tb.f"] {
        for f in std::fs::read_to_string(vhdl_dir().join(list))
            .unwrap()
            .split_whitespace()
        {
            sources.push(vhdl_dir().join(f));
        }
    }
    let a = Command::new("ghdl")
        .args(["-a", "--std=08"])
        .arg(format!("--workdir={}", work.display()))
        .args(&sources)
        .output()
        .unwrap();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    move |unit| {
        let mut c = Command::new("ghdl");
        c.args(["-r", "--std=08"])
            .arg(format!("--workdir={}", work.display()))
            .arg(unit);
        c
    }
}

#[test]
fn the_limb_multiply_matches_fixed_pkg() {
    if !ghdl_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let ghdl_r = analyzed(tmp.path());
    let r = run(&mut ghdl_r("tb_cs16_mul"));
    let (passed, failed) = r.summary.expect("a summary");
    assert!(r.code == 0 && failed == 0 && passed > 5000, "{}", r.tail());
}

#[test]
fn truncated_squarers_match_an_integer_model() {
    if !ghdl_present() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let ghdl_r = analyzed(tmp.path());
    let sim = |p: u32, f: u32, t: u32, c: u128, mode: u32, file: &Path, count: usize| {
        run(ghdl_r("tb_cs16_square")
            .arg(format!("-gVECTORS={}", file.display()))
            .arg(format!("-gCOUNT={count}"))
            .arg(format!("-gF_PREV={p}"))
            .arg(format!("-gF={f}"))
            .arg(format!("-gTRUNC={t}"))
            .arg(format!("-gCOMP={c}"))
            .arg(format!("-gRND={mode}")))
    };
    // (P, F, t, C, mode, variants): t up to 2P - F, C from 0 to 2^(P+1) - 1, every mode.
    // With `variants`, the same vectors must fail for another C and for t - 3: chosen where
    // that changes results (C moves T_t + C by a good part of the result's LSB 2^(2P - F),
    // and t < 2P - F, since T_t is a multiple of 2^t).
    let max = |p: u32| (1u128 << (p + 1)) - 1;
    let mut cases = vec![];
    for mode in 0..5 {
        cases.push((10, 8, 12, mean_comp(10, 12), mode, false));
    }
    cases.extend([
        (10, 8, 5, 0, 4, true),
        (10, 8, 7, mean_comp(10, 7), 1, true),
        (10, 8, 0, max(10), 2, false),
        (10, 6, 14, max(10), 3, false),
        (9, 4, 14, mean_comp(9, 14), 4, false),
        (5, 12, 0, 0, 2, false),
        (24, 20, 28, mean_comp(24, 28), 4, false),
        (24, 20, 17, mean_comp(24, 17), 2, false),
        (48, 40, 56, max(48), 1, false),
        (48, 40, 37, mean_comp(48, 37), 3, false),
        (48, 47, 48, max(48), 2, true),
    ]);
    for (i, &(p, f, t, c, mode, variants)) in cases.iter().enumerate() {
        let ops = operands(p);
        let digits = (p + f + 2).div_ceil(4) as usize;
        let text: String = ops
            .iter()
            .map(|&a| {
                let word = (a << (f + 1)) | tsquare(a, p, f, t, c, mode);
                format!("{word:0digits$x}\n")
            })
            .collect();
        let file = tmp.path().join(format!("sq{i}.hex"));
        std::fs::write(&file, text).unwrap();
        let r = sim(p, f, t, c, mode, &file, ops.len());
        assert!(
            r.passed_all(ops.len() as u64),
            "P={p} F={f} t={t} C={c} mode={mode}:\n{}",
            r.tail()
        );
        if variants {
            let c2 = if c > max(p) / 2 { c / 2 } else { 2 * c + 1 };
            let r = sim(p, f, t, c2, mode, &file, ops.len());
            must_fail(&format!("P={p} t={t} with C={c2} for {c}"), &r);
            let r = sim(p, f, t - 3, c, mode, &file, ops.len());
            must_fail(&format!("P={p} with t - 3"), &r);
        }
    }
    // a truncation beyond 2P - F is refused at elaboration
    let file = tmp.path().join("sq0.hex");
    let r = sim(10, 8, 13, 0, 0, &file, 1025);
    assert!(r.code != 0 && r.text.contains("TRUNC=13"), "{}", r.tail());
}

// ---- the example flow -----------------------------------------------------------------------

#[test]
fn the_example_flow_runs_as_documented() {
    if !ghdl_present() {
        return;
    }
    let readme = std::fs::read_to_string(root().join("examples/vhdl/README.md")).unwrap();
    // the first ```sh block is the flow
    let start = readme.find("```sh\n").expect("a ```sh block") + 6;
    let block = &readme[start..start + readme[start..].find("```").unwrap()];
    // its HDL=... line points at the reference; here it is this checkout's
    let hdl_line = block
        .lines()
        .find(|l| l.starts_with("HDL="))
        .expect("an HDL= line");
    let script = block.replace(hdl_line, &format!("HDL='{}'", vhdl_dir().display()));
    let count: u64 = block
        .split_once("--count ")
        .and_then(|(_, r)| r.split_whitespace().next())
        .and_then(|c| c.parse().ok())
        .expect("a --count in the flow");
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_glint"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let tmp = tempfile::tempdir().unwrap();
    let r = run(Command::new("bash")
        .args(["-e", "-c", &script])
        .current_dir(tmp.path())
        .env("PATH", path));
    assert!(r.passed_all(count), "the example flow:\n{}", r.tail());
    // the documented last line
    let last = String::from_utf8_lossy(r.text.as_bytes())
        .lines()
        .rfind(|l| !l.is_empty())
        .map(str::to_string);
    assert_eq!(last.as_deref(), Some(&*format!("{count} passed, 0 failed")));
}
