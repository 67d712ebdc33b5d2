//! `glint vectors`, `glint verify` and `glint check` through the binary, and the hex line
//! writer at every width. Expected values come
//! from the definitions in docs/datapath.md written out here with plain integers, from the
//! `sha2` crate, or from the file itself (round trips), never from the code under test.

use glint::vectors::hex::{write_hex_lines, Column};
use proptest::prelude::*;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn glint(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .output()
        .unwrap()
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn gen(config: &str, extra: &[&str], out: &Path) -> serde_json::Value {
    let mut a = vec![
        "vectors",
        "--config",
        config,
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    let o = glint(&a);
    assert!(o.status.success(), "{:?}", text(&o));
    let name = Path::new(config)
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap()
        .trim_end_matches(".config");
    // each format's set has its own manifest: NAME.json (hex), NAME.csv.json, NAME.jsonl.json
    let ext = match extra.iter().position(|a| *a == "--format") {
        Some(k) if extra[k + 1] != "readmemh" => format!(".{}", extra[k + 1]),
        _ => String::new(),
    };
    let m = std::fs::read_to_string(out.join(format!("{name}{ext}.json"))).unwrap();
    serde_json::from_str(&m).unwrap()
}

fn sha(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A field of a packed hex line, by arbitrary-precision arithmetic on the digits.
fn field(line: &str, m: &serde_json::Value, name: &str) -> u128 {
    let f = m["fields"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == name)
        .unwrap_or_else(|| panic!("no field {name}"));
    let (lsb, w) = (f["lsb"].as_u64().unwrap(), f["width"].as_u64().unwrap());
    let mut bits = Vec::new(); // LSB first
    for c in line.chars().rev() {
        let d = c.to_digit(16).unwrap();
        for k in 0..4 {
            bits.push((d >> k) & 1);
        }
    }
    (0..w).fold(0u128, |v, k| v | ((bits[(lsb + k) as usize] as u128) << k))
}

// Over 80 lines, for a reason: one generated set checked clause by clause against docs/datapath.md.
#[test]
fn q16_vectors_follow_the_contract() {
    let t = tempfile::tempdir().unwrap();
    let m = gen("q16", &["--count", "30000", "--seed", "9"], t.path());
    let data = std::fs::read(t.path().join("q16.hex")).unwrap();
    assert_eq!(m["data"]["sha256"], sha(&data));
    assert_eq!(m["data"]["file"], "q16.hex");
    assert_eq!(m["count"], 30000);
    assert_eq!(m["seed"], 9);
    assert_eq!(m["format"], "readmemh");
    assert_eq!(m["config"]["input"]["frac"], 16);
    let cov: u64 = m["coverage"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["count"].as_u64().unwrap())
        .sum();
    assert_eq!(cov, 30000);
    let classes: Vec<&str> = m["coverage"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["class"].as_str().unwrap())
        .collect();
    assert_eq!(classes[0], "corner");
    assert!(classes.contains(&"clamp-edge") && classes.contains(&"random-lit"));
    let text = String::from_utf8(data).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 30000);
    // x: UQ1.16, n: 11, lobe: UQ1.16, out: UQ8.16 = 69 bits = 18 hex digits
    assert_eq!(m["hex_digits"], 18);
    let (a, b) = (
        m["rtl"]["params"]["COEF_A"]
            .as_str()
            .unwrap()
            .parse::<u128>()
            .unwrap(),
        m["rtl"]["params"]["COEF_B"]
            .as_str()
            .unwrap()
            .parse::<u128>()
            .unwrap(),
    );
    // the random vectors come last
    let random: u64 = m["coverage"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["class"].as_str().unwrap().starts_with("random-"))
        .map(|c| c["count"].as_u64().unwrap())
        .sum();
    let first_random = lines.len() - random as usize;
    let mut lit = 0;
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l.len(), 18, "{l}");
        let (x, n) = (field(l, &m, "x"), field(l, &m, "n"));
        assert!(x <= 1 << 16 && (16..=1024).contains(&n), "{l}");
        // docs/datapath.md with F = 16 everywhere and trunc: d = 1 − x, m = n·d / 16,
        // b = 1 − m or 0, four squarings, then c(n) = A·n + B, saturate to UQ8.16.
        let d = (1u128 << 16) - x;
        let mm = (n * d) >> 4;
        let mut s = (1u128 << 16).saturating_sub(mm); // 0 when m >= 1
        for _ in 0..4 {
            s = (s * s) >> 16;
        }
        assert_eq!(field(l, &m, "lobe"), s, "lobe of {l}");
        let y = ((s * (a * n + b)) >> 16).min((1 << 24) - 1);
        assert_eq!(field(l, &m, "out"), y, "out of {l}");
        lit += (s > 0 && i >= first_random) as usize;
    }
    // the random part is biased towards the lit part of the lobe (7 in 8 drawn from it; a
    // few of those round to 0)
    assert!(
        lit as u64 > random * 3 / 4,
        "only {lit} of {random} random vectors are lit"
    );
    // nothing else was written (no temporary files)
    let mut names: Vec<_> = std::fs::read_dir(t.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["q16.hex", "q16.json"]);
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let t = tempfile::tempdir().unwrap();
    let a = gen(
        "q12",
        &["--count", "70000", "--seed", "5"],
        &t.path().join("a"),
    );
    let b = gen(
        "q12",
        &["--count", "70000", "--seed", "5"],
        &t.path().join("b"),
    );
    let c = gen(
        "q12",
        &["--count", "70000", "--seed", "6"],
        &t.path().join("c"),
    );
    assert_eq!(a["data"]["sha256"], b["data"]["sha256"]);
    assert_ne!(a["data"]["sha256"], c["data"]["sha256"]);
    let fa = std::fs::read(t.path().join("a/q12.hex")).unwrap();
    let fc = std::fs::read(t.path().join("c/q12.hex")).unwrap();
    // the hard cases (the same for both seeds) lead; the random parts differ
    let hard: u64 = a["coverage"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| !c["class"].as_str().unwrap().starts_with("random"))
        .map(|c| c["count"].as_u64().unwrap())
        .sum();
    let la: Vec<&[u8]> = fa.split(|&b| b == b'\n').collect();
    let lc: Vec<&[u8]> = fc.split(|&b| b == b'\n').collect();
    assert_eq!(la[..hard as usize], lc[..hard as usize]);
    let same = (hard as usize..70000).filter(|&i| la[i] == lc[i]).count();
    assert!(same < 7000, "{same} random vectors coincide");
}

#[test]
fn csv_and_jsonl_carry_the_hex_vectors() {
    let t = tempfile::tempdir().unwrap();
    let mixed = root().join("vectors/mixed.config.json");
    let mixed = mixed.to_str().unwrap();
    let args = ["--count", "5000", "--taps"];
    let mh = gen(mixed, &args, &t.path().join("h"));
    let mut a = args.to_vec();
    a.extend(["--format", "csv"]);
    gen(mixed, &a, &t.path().join("c"));
    a.pop();
    a.push("jsonl");
    gen(mixed, &a, &t.path().join("j"));
    let hex = std::fs::read_to_string(t.path().join("h/mixed.hex")).unwrap();
    let csv = std::fs::read_to_string(t.path().join("c/mixed.csv")).unwrap();
    let jsonl = std::fs::read_to_string(t.path().join("j/mixed.jsonl")).unwrap();
    let names: Vec<String> = mh["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap().to_string())
        .collect();
    for n in [
        "x", "n", "nl", "lobe", "out", "tap_sub", "tap_sq4", "tap_nl", "tap_coef",
    ] {
        assert!(names.iter().any(|m| m == n), "{n} missing from {names:?}");
    }
    let mut cl = csv.lines();
    assert_eq!(cl.next().unwrap(), names.join(","));
    let (hl, jl): (Vec<&str>, Vec<&str>) = (hex.lines().collect(), jsonl.lines().collect());
    assert_eq!((hl.len(), jl.len()), (5000, 5000));
    for ((h, c), j) in hl.iter().zip(cl).zip(&jl) {
        let j: serde_json::Value = serde_json::from_str(j).unwrap();
        let c: Vec<u128> = c.split(',').map(|v| v.parse().unwrap()).collect();
        for (k, n) in names.iter().enumerate() {
            let v = field(h, &mh, n);
            assert_eq!(c[k], v, "{n} in {h}");
            assert_eq!(j[n].as_u64().unwrap() as u128, v, "{n} in {h}");
        }
        // the taps end in lobe and out
        assert_eq!(field(h, &mh, "tap_sq4"), field(h, &mh, "lobe"));
        assert_eq!(field(h, &mh, "tap_coef"), field(h, &mh, "out"));
    }
    // a table coefficient ships its ROM: 1009 entries, hash in the manifest
    let rom = std::fs::read(t.path().join("h/mixed.coef.hex")).unwrap();
    assert_eq!(rom.iter().filter(|&&b| b == b'\n').count(), 1009);
    assert_eq!(mh["coef_rom"]["sha256"], sha(&rom));
    assert_eq!(mh["rtl"]["params"]["COEF_ROM"], "mixed.coef.hex");
}

#[test]
fn exhaustive_q8_is_every_x_and_n_once() {
    let t = tempfile::tempdir().unwrap();
    let m = gen("q8", &["--exhaustive"], t.path());
    assert_eq!(m["count"], 257 * 1009);
    assert_eq!(m["coverage"][0]["class"], "exhaustive");
    let text = std::fs::read_to_string(t.path().join("q8.hex")).unwrap();
    let mut seen = std::collections::HashSet::new();
    for l in text.lines() {
        assert!(seen.insert((field(l, &m, "x"), field(l, &m, "n"))));
    }
    assert_eq!(seen.len(), 257 * 1009);
}

#[test]
fn bad_input_is_one_line_exit_2_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    for args in [
        vec!["vectors", "--config", "q8", "--count", "10", "--out", o],
        vec!["vectors", "--config", "q24", "--exhaustive", "--out", o],
        vec!["vectors", "--config", "q8", "--format", "xml", "--out", o],
        vec!["vectors", "--config", "nope.json", "--out", o],
        vec!["vectors", "--config", "q8", "--count", "-3", "--out", o],
    ] {
        let r = glint(&args);
        let (so, se) = text(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {so} {se}");
        assert_eq!(se.lines().count(), 1, "{args:?}: {se}");
        assert!(
            se.starts_with("glint: ") && !se.contains("panicked"),
            "{se}"
        );
        let left = std::fs::read_dir(&out).map(|d| d.count()).unwrap_or(0);
        assert_eq!(left, 0, "{args:?} left files behind");
    }
    let r = glint(&["vectors", "--config", "q24", "--exhaustive", "--out", o]);
    assert!(text(&r).1.contains("2^28"));
}

/// A golden set and a DUT file that is a copy of it.
fn golden_and_dut(t: &Path, count: &str) -> (PathBuf, Vec<String>) {
    let m = gen("q12", &["--count", count], &t.join("g"));
    let data = std::fs::read_to_string(t.join("g/q12.hex")).unwrap();
    assert_eq!(m["data"]["sha256"], sha(data.as_bytes()));
    (
        t.join("g/q12.json"),
        data.lines().map(String::from).collect(),
    )
}

fn verify(golden: &Path, dut_lines: &[String], t: &Path, extra: &[&str]) -> (i32, String, String) {
    let dut = t.join("dut.hex");
    std::fs::write(&dut, dut_lines.join("\n") + "\n").unwrap();
    let mut a = vec![
        "verify",
        "--golden",
        golden.to_str().unwrap(),
        "--dut",
        dut.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    let o = glint(&a);
    let (so, se) = text(&o);
    (o.status.code().unwrap(), so, se)
}

/// Flip bit `bit` (0 = LSB) of a hex line.
fn flip(line: &str, bit: usize) -> String {
    let mut c: Vec<char> = line.chars().collect();
    let k = c.len() - 1 - bit / 4;
    let d = c[k].to_digit(16).unwrap() ^ (1 << (bit % 4));
    c[k] = std::char::from_digit(d, 16).unwrap();
    c.into_iter().collect()
}

#[test]
fn verify_finds_one_flipped_bit_in_a_million_vectors() {
    let t = tempfile::tempdir().unwrap();
    let (golden, mut lines) = golden_and_dut(t.path(), "1000000");
    let (code, so, _) = verify(&golden, &lines, t.path(), &[]);
    assert_eq!(code, 0, "{so}");
    assert!(so.contains("1000000 vectors, 0 mismatches"), "{so}");
    // bit 3 of out on line 765 432 (1-based)
    lines[765_431] = flip(&lines[765_431], 3);
    let (code, so, _) = verify(&golden, &lines, t.path(), &[]);
    assert_eq!(code, 1, "{so}");
    let listed: Vec<&str> = so.lines().filter(|l| l.contains(" => ")).collect();
    assert_eq!(listed.len(), 1, "{so}");
    assert!(
        listed[0].starts_with("vector 765432: x=0x"),
        "{}",
        listed[0]
    );
    assert!(listed[0].contains(" expected out=0x"), "{}", listed[0]);
    assert!(so.contains("1 mismatches"), "{so}");
}

#[test]
fn verify_subsets_truncation_and_many_mismatches() {
    let t = tempfile::tempdir().unwrap();
    let (golden, lines) = golden_and_dut(t.path(), "5000");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    // out only: UQ8.12 = 20 bits = 5 digits, the low digits of every line
    let out: Vec<String> = lines.iter().map(|l| l[l.len() - 5..].to_string()).collect();
    assert_eq!(
        u128::from_str_radix(&out[4000], 16).unwrap(),
        field(&lines[4000], &m, "out")
    );
    assert_eq!(verify(&golden, &out, t.path(), &[]).0, 0);
    let mut bad = out.clone();
    bad[9] = flip(&bad[9], 0);
    let (code, so, _) = verify(&golden, &bad, t.path(), &["--fields", "out"]);
    assert_eq!(code, 1);
    assert!(so.lines().any(|l| l.starts_with("vector 10: x=")), "{so}");
    // an X from the DUT is a mismatch
    let mut x = out.clone();
    x[20] = "xxxxx".into();
    let (code, so, _) = verify(&golden, &x, t.path(), &[]);
    assert_eq!(code, 1);
    assert!(so.contains("vector 21: ") && so.contains("out=X"), "{so}");
    // truncated
    let (code, _, se) = verify(&golden, &lines[..4999], t.path(), &[]);
    assert_eq!(code, 2);
    assert!(se.contains("4999 vectors") && se.contains("5000"), "{se}");
    // empty
    let (code, _, se) = verify(&golden, &[], t.path(), &[]);
    assert_eq!(code, 2, "{se}");
    // garbage
    let mut g = lines.clone();
    g[3] = "g".repeat(g[3].len());
    let (code, _, se) = verify(&golden, &g, t.path(), &[]);
    assert_eq!((code, se.lines().count()), (2, 1), "{se}");
    assert!(se.contains("line 4"), "{se}");
    // 50 mismatches: 20 listed and the rest counted
    let mut many = lines.clone();
    for l in many.iter_mut().skip(100).take(50) {
        *l = flip(l, 1);
    }
    let (code, so, _) = verify(&golden, &many, t.path(), &[]);
    assert_eq!(code, 1);
    assert_eq!(
        so.lines().filter(|l| l.contains(" => ")).count(),
        20,
        "{so}"
    );
    assert!(
        so.contains("... and 30 more") && so.contains("50 mismatches"),
        "{so}"
    );
    // a missing DUT file
    let o = glint(&[
        "verify",
        "--golden",
        golden.to_str().unwrap(),
        "--dut",
        "/no/such",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

#[test]
fn committed_sets_regenerate_bit_for_bit() {
    let dir = root().join("vectors");
    let o = glint(&["check", dir.to_str().unwrap()]);
    let (so, se) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{so}{se}");
    for set in ["q8", "q12", "q16", "q24", "mixed", "truncated"] {
        assert!(
            so.contains(&format!(
                "ok      {}",
                dir.join(format!("{set}.json")).display()
            )),
            "{so}"
        );
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{set}.json"))).unwrap(),
        )
        .unwrap();
        let data = std::fs::read(dir.join(m["data"]["file"].as_str().unwrap())).unwrap();
        assert_eq!(m["data"]["sha256"], sha(&data), "{set}");
    }
    let total: u64 = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(total <= 2 << 20, "vectors/ holds {total} bytes");
}

#[test]
fn check_fails_on_a_tampered_copy() {
    let t = tempfile::tempdir().unwrap();
    // one changed bit in a data file
    let a = t.path().join("a");
    copy_dir(&root().join("vectors"), &a);
    let p = a.join("q16.hex");
    let text16 = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = text16.lines().map(String::from).collect();
    lines[12344] = flip(&lines[12344], 0);
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let o = glint(&["check", a.to_str().unwrap()]);
    let (so, _) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{so}");
    assert!(
        so.contains("DIFFERS") && so.contains("q16.hex line 12345"),
        "{so}"
    );
    assert!(so.contains("ok      ") && so.contains("1 differ"), "{so}");
    // a changed ROM entry
    let b = t.path().join("b");
    copy_dir(&root().join("vectors"), &b);
    let rom = std::fs::read_to_string(b.join("mixed.coef.hex")).unwrap();
    let mut r: Vec<String> = rom.lines().map(String::from).collect();
    r[500] = flip(&r[500], 2);
    std::fs::write(b.join("mixed.coef.hex"), r.join("\n") + "\n").unwrap();
    let o = glint(&["check", b.to_str().unwrap()]);
    let (so, _) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{so}");
    assert!(so.contains("mixed.coef.hex line 501"), "{so}");
    // a changed manifest (the seed): its content no longer has the hash it carries, so the
    // set is refused (exit 2) rather than compared
    let c = t.path().join("c");
    copy_dir(&root().join("vectors"), &c);
    let mj = std::fs::read_to_string(c.join("q8.json")).unwrap();
    std::fs::write(
        c.join("q8.json"),
        mj.replace("\"seed\": 2024", "\"seed\": 2025"),
    )
    .unwrap();
    let o = glint(&["check", c.to_str().unwrap()]);
    let (so, se) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{so}{se}");
    assert!(
        se.contains("q8.json") && se.contains("manifest_sha256"),
        "{se}"
    );
}

#[test]
fn verify_refuses_a_manifest_without_a_usable_field_list() {
    let t = tempfile::tempdir().unwrap();
    let (golden, lines) = golden_and_dut(t.path(), "3000");
    let text = std::fs::read_to_string(&golden).unwrap();
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fields = m["fields"].as_array().unwrap();
    let without = |name: &str| {
        let mut m = m.clone();
        m["fields"] = fields
            .iter()
            .filter(|f| f["name"] != name)
            .cloned()
            .collect();
        m
    };
    let mut renamed = m.clone();
    renamed["fields"][0]["name"] = "why".into();
    let cases = [
        (without("out"), "field out is missing"),
        (without("x"), "field x is missing"),
        (renamed, "unknown vector field 'why'"),
    ];
    for (i, (bad, want)) in cases.iter().enumerate() {
        let path = t.path().join(format!("g/bad{i}.json"));
        std::fs::write(&path, serde_json::to_string(bad).unwrap()).unwrap();
        let (code, so, se) = verify(&path, &lines, t.path(), &[]);
        assert_eq!(code, 2, "case {i}: {so}{se}");
        assert_eq!(se.lines().count(), 1, "case {i}: {se}");
        assert!(
            se.contains(want) && !se.contains("panicked"),
            "case {i}: {se}"
        );
    }
}

/// The expected line: the values' bits MSB first (LSB of the last value at the end), left
/// padded with zero bits to whole digits, as hex digits.
fn packed_hex(values: &[(u64, u32)]) -> String {
    let mut bits: Vec<u8> = Vec::new(); // MSB first
    for &(v, w) in values {
        bits.extend((0..w).rev().map(|k| ((v >> k) & 1) as u8));
    }
    while !bits.len().is_multiple_of(4) {
        bits.insert(0, 0);
    }
    bits.chunks(4)
        .map(|c| {
            let d = c.iter().fold(0u32, |a, &b| 2 * a + b as u32);
            std::char::from_digit(d, 16).unwrap()
        })
        .collect()
}

proptest! {
    /// Lines of any total width (the u64, u128 and digit-stream paths) are the columns'
    /// bits packed MSB first, zero-padded to whole lowercase hex digits; values are masked
    /// to their width.
    #[test]
    fn hex_lines_of_any_width(
        widths in prop::collection::vec(1u32..=64, 1..8),
        rows in 0usize..20,
        seed in any::<u64>(),
    ) {
        let mut s = seed | 1;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let cols: Vec<Vec<u64>> = widths.iter().map(|_| (0..rows).map(|_| next()).collect()).collect();
        let c: Vec<Column> = cols.iter().zip(&widths).map(|(v, &w)| Column::new(v, w)).collect();
        let mut buf = b"head\n".to_vec();
        write_hex_lines(&c, &mut buf);
        let mut want = String::from("head\n");
        for i in 0..rows {
            let vals: Vec<(u64, u32)> = cols.iter().zip(&widths).map(|(v, &w)| (v[i], w)).collect();
            want += &packed_hex(&vals);
            want.push('\n');
        }
        prop_assert_eq!(String::from_utf8(buf).unwrap(), want);
    }
}
