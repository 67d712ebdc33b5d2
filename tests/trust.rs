//! Regression tests of glint as a CI gate: hand-edited, damaged or hostile manifests, golden
//! and DUT files must never give a false pass, a panic or a read outside the set's directory.
//!
//! Every case runs the binary; `GLINT_BIN=PATH` runs them against another build (an older
//! release fails them).

use sha2::{Digest, Sha256};
mod common;
use common::{bin, cmd, root};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn glint(args: &[&str]) -> Output {
    cmd().args(args).output().expect("run glint")
}

fn sha(b: &[u8]) -> String {
    Sha256::digest(b)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A fresh q16 set of 3000 vectors in `dir/g`: (manifest path, manifest, golden lines).
fn set(dir: &Path) -> (PathBuf, serde_json::Value, Vec<String>) {
    let out = dir.join("g");
    let o = glint(&[
        "vectors",
        "--config",
        "q16",
        "--count",
        "3000",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    let mp = out.join("q16.json");
    let m = serde_json::from_str(&std::fs::read_to_string(&mp).unwrap()).unwrap();
    let lines = std::fs::read_to_string(out.join("q16.hex"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    (mp, m, lines)
}

/// The manifest's content hash, computed independently of glint: the manifest without
/// `manifest_sha256` as compact JSON with sorted keys (serde_json's default map is sorted).
fn reseal(m: &mut serde_json::Value) {
    let o = m.as_object_mut().unwrap();
    o.remove("manifest_sha256");
    let s = sha(serde_json::to_string(&*o).unwrap().as_bytes());
    o.insert("manifest_sha256".into(), s.into());
}

/// Flip the lowest bit of a hex line (the LSB of `out`).
fn flip_lsb(l: &str) -> String {
    let mut c: Vec<char> = l.chars().collect();
    let d = c.last().unwrap().to_digit(16).unwrap() ^ 1;
    *c.last_mut().unwrap() = std::char::from_digit(d, 16).unwrap();
    c.into_iter().collect()
}

/// Exit 2, exactly one line on stderr, no panic; the line contains `want`.
fn refused(o: &Output, want: &str, case: &str) {
    let se = String::from_utf8_lossy(&o.stderr);
    let so = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{case}: {so}{se}");
    assert_eq!(se.lines().count(), 1, "{case}: {se}");
    assert!(!se.contains("panicked"), "{case}: {se}");
    assert!(se.contains(want), "{case}: want '{want}' in: {se}");
}

fn write_json(p: &Path, v: &serde_json::Value) {
    std::fs::write(p, serde_json::to_string_pretty(v).unwrap()).unwrap();
}

fn verify(m: &Path, dut: &Path) -> Output {
    glint(&[
        "verify",
        "--golden",
        m.to_str().unwrap(),
        "--dut",
        dut.to_str().unwrap(),
    ])
}

/// Class 1: moving or resizing `out` in the manifest (resealed, so only the layout check
/// can catch it) must not turn a DUT with a wrong `out` bit into a pass.
#[test]
fn verify_refuses_fields_that_disagree_with_the_config() {
    let t = tempfile::tempdir().unwrap();
    let (mp, m, lines) = set(t.path());
    let mut dut = lines.clone();
    dut[100] = flip_lsb(&dut[100]);
    let dp = t.path().join("dut.hex");
    std::fs::write(&dp, dut.join("\n") + "\n").unwrap();
    // the honest manifest reports the wrong bit
    let o = verify(&mp, &dp);
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    let out_at = m["fields"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f["name"] == "out")
        .unwrap();
    let x_lsb = m["fields"][0]["lsb"].clone();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(&str, Edit)> = vec![
        (
            "lsb 1000",
            Box::new(move |m| m["fields"][out_at]["lsb"] = 1000.into()),
        ),
        (
            "lsb on x",
            Box::new(move |m| m["fields"][out_at]["lsb"] = x_lsb.clone()),
        ),
        (
            "width 0",
            Box::new(move |m| m["fields"][out_at]["width"] = 0.into()),
        ),
        (
            "width 128",
            Box::new(move |m| m["fields"][out_at]["width"] = 128.into()),
        ),
    ];
    for (case, edit) in &edits {
        let mut bad = m.clone();
        edit(&mut bad);
        reseal(&mut bad);
        write_json(&mp, &bad);
        refused(&verify(&mp, &dp), "field out", case);
        // not resealed: the hash catches it too
        edit(&mut bad);
        bad["manifest_sha256"] = m["manifest_sha256"].clone();
        write_json(&mp, &bad);
        let o = verify(&mp, &dp);
        assert_eq!(o.status.code(), Some(2), "{case} unsealed: {o:?}");
    }
}

/// Class 1: any edit of the manifest (here the seed, which changes nothing verify reads) is
/// detected by its hash.
#[test]
fn an_edited_manifest_is_detected_by_its_hash() {
    let t = tempfile::tempdir().unwrap();
    let (mp, mut m, lines) = set(t.path());
    let dp = t.path().join("dut.hex");
    std::fs::write(&dp, lines.join("\n") + "\n").unwrap();
    assert_eq!(verify(&mp, &dp).status.code(), Some(0));
    m["seed"] = 8.into();
    write_json(&mp, &m);
    refused(&verify(&mp, &dp), "manifest_sha256", "seed");
    let o = glint(&["check", mp.parent().unwrap().to_str().unwrap()]);
    refused(&o, "manifest_sha256", "check seed");
}

/// Class 2: input files that made verify or check panic (exit 101).
#[test]
fn damaged_sets_are_errors_not_panics() {
    let t = tempfile::tempdir().unwrap();
    let (mp, m, lines) = set(t.path());
    let dir = mp.parent().unwrap().to_path_buf();
    let dp = t.path().join("dut.hex");
    std::fs::write(&dp, lines.join("\n") + "\n").unwrap();
    let without = |name: &str| {
        let mut b = m.clone();
        let f: Vec<_> = b["fields"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|f| f["name"] != name)
            .cloned()
            .collect();
        b["fields"] = f.into();
        b
    };
    let mut zero = m.clone();
    zero["count"] = 0.into();
    let mut huge = m.clone();
    huge["fields"][0]["width"] = 1_000_000_000u64.into();
    for (case, mut bad, want) in [
        ("no out", without("out"), "field out"),
        ("no lobe", without("lobe"), "field lobe"),
        ("count 0", zero, "count"),
        ("width 1e9", huge, "field x"),
    ] {
        reseal(&mut bad);
        write_json(&mp, &bad);
        if case == "count 0" {
            std::fs::write(&dp, "").unwrap();
            std::fs::write(dir.join("q16.hex"), "").unwrap();
        }
        refused(&verify(&mp, &dp), want, case);
        refused(&glint(&["check", dir.to_str().unwrap()]), want, case);
    }
    // golden data with a non-hex digit, its SHA-256 updated
    let (mp, mut m, mut lines) = set(&t.path().join("h"));
    lines[5].replace_range(0..1, "g");
    let data = lines.join("\n") + "\n";
    std::fs::write(mp.parent().unwrap().join("q16.hex"), &data).unwrap();
    m["data"]["sha256"] = sha(data.as_bytes()).into();
    reseal(&mut m);
    write_json(&mp, &m);
    std::fs::write(&dp, data.replace('g', "0")).unwrap();
    refused(&verify(&mp, &dp), "line 6", "non-hex golden");
}

/// Class 4: file names in a manifest are plain names inside its directory; `check` never
/// reads (and prints) another file.
#[test]
fn manifest_file_names_cannot_leave_the_directory() {
    let t = tempfile::tempdir().unwrap();
    let (mp, m, lines) = set(t.path());
    let dir = mp.parent().unwrap().to_path_buf();
    let dp = t.path().join("dut.hex");
    std::fs::write(&dp, lines.join("\n") + "\n").unwrap();
    for name in ["../../../../../../etc/passwd", "/etc/passwd", "/dev/zero"] {
        let mut bad = m.clone();
        bad["data"]["file"] = name.into();
        reseal(&mut bad);
        write_json(&mp, &bad);
        let o = glint(&["check", dir.to_str().unwrap()]);
        assert!(
            !String::from_utf8_lossy(&o.stdout).contains("root:"),
            "{name}"
        );
        refused(&o, "data.file", name);
        refused(&verify(&mp, &dp), "data.file", name);
    }
    // a device or a directory in place of the data file itself
    write_json(&mp, &m);
    let hex = dir.join("q16.hex");
    std::fs::remove_file(&hex).unwrap();
    std::fs::create_dir(&hex).unwrap();
    refused(&verify(&mp, &dp), "not a regular file", "directory");
    refused(&verify(&mp, Path::new("/dev/zero")), "", "dev/zero DUT");
}

/// Class 3: a closed stdout ends glint quietly with status 0 (as ripgrep does), a full
/// stdout is one line on stderr and status 2, a full stderr does not panic.
#[test]
fn closed_or_full_output_is_not_a_panic() {
    use std::process::Stdio;
    let t = tempfile::tempdir().unwrap();
    let (mp, _, lines) = set(t.path());
    let dp = t.path().join("dut.hex");
    let dut: Vec<String> = lines.iter().map(|l| flip_lsb(l)).collect();
    std::fs::write(&dp, dut.join("\n") + "\n").unwrap();
    let cmds: Vec<Vec<String>> = vec![
        vec![
            "eval".into(),
            "--n".into(),
            "64".into(),
            "--x".into(),
            "0.99".into(),
        ],
        vec![
            "verify".into(),
            "--golden".into(),
            mp.display().to_string(),
            "--dut".into(),
            dp.display().to_string(),
        ],
        vec!["check".into(), mp.parent().unwrap().display().to_string()],
    ];
    for args in &cmds {
        // a closed pipe
        let mut c = cmd()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(c.stdout.take());
        let o = c.wait_with_output().unwrap();
        let se = String::from_utf8_lossy(&o.stderr);
        assert!(!se.contains("panicked"), "{args:?}: {se}");
        assert_ne!(o.status.code(), Some(101), "{args:?}: {se}");
        // a full disk on stdout
        let o = cmd()
            .args(args)
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        refused(
            &o,
            "cannot write to stdout",
            &format!("{args:?} > /dev/full"),
        );
    }
    // an error message into a full stderr
    let o = cmd()
        .args(["eval", "--n", "5"])
        .stderr(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{o:?}");
}

/// glint with `args` under a 4 GB address-space limit and a 60 s deadline (an old build
/// that allocates by a claimed count aborts or is killed instead of exhausting the machine).
fn bounded(args: &[&str]) -> Output {
    let mut cmd = format!(
        "ulimit -v 4000000; exec timeout -s KILL 60 '{}'",
        bin().display()
    );
    for a in args {
        cmd += &format!(" '{a}'");
    }
    Command::new("sh").args(["-c", &cmd]).output().unwrap()
}

fn merge_bounded(dirs: &[&Path], out: &Path) -> Output {
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
    args.extend(["--out", out.to_str().unwrap()]);
    bounded(&args)
}

/// Damaged sweep states: short or long arrays, absurd chunk counts and sample counts, an
/// inverted n range, counts that overflow when added — one line, exit 2, nothing written.
#[test]
fn merge_refuses_malformed_states() {
    let t = tempfile::tempdir().unwrap();
    let shard = |k: u32| {
        let d = t.path().join(format!("s{k}"));
        let o = glint(&[
            "sweep",
            "--config",
            "q8",
            "--widths",
            "8..=9",
            "--shard",
            &format!("{k}/2"),
            "--out",
            d.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{o:?}");
        d
    };
    let (s0, s1) = (shard(0), shard(1));
    let read = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("sweep-state.json")).unwrap()).unwrap()
    };
    // the two shards merge
    let out = t.path().join("ok");
    let o = merge_bounded(&[&s0, &s1], &out);
    assert!(o.status.success(), "{o:?}");
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "short albedo_sum",
            |s| {
                let a = &mut s["configs"][0]["acc"]["albedo_sum"];
                a.as_array_mut().unwrap().truncate(5);
            },
            "albedo_sum has 5 entries",
        ),
        (
            "long albedo_sum",
            |s| {
                let a = s["configs"][0]["acc"]["albedo_sum"]
                    .as_array()
                    .unwrap()
                    .clone();
                s["configs"][0]["acc"]["albedo_sum"]
                    .as_array_mut()
                    .unwrap()
                    .extend(a);
            },
            "albedo_sum has 2018 entries",
        ),
        (
            "total_chunks 2^32-1",
            |s| s["configs"][0]["total_chunks"] = 4294967295u32.into(),
            "total_chunks 4294967295",
        ),
        (
            "a chunk of another shard",
            |s| {
                let c = s["configs"][1]["acc"]["chunks"].as_array_mut().unwrap();
                c.push(serde_json::json!([15, 16]));
            },
            "chunks are not chunks",
        ),
        (
            "overlapping chunk ranges",
            |s| s["configs"][0]["acc"]["chunks"] = serde_json::json!([[0, 8], [4, 9]]),
            "overlap or precede",
        ),
        (
            "count beyond u64 when added",
            |s| {
                let st = &mut s["configs"][0]["acc"]["lobe_cs16"];
                st["count"] = u64::MAX.into();
                st["faithful"] = u64::MAX.into();
                st["exact"] = u64::MAX.into();
            },
            "overflow",
        ),
        (
            "exact above count",
            |s| s["configs"][0]["acc"]["out_cs16"]["exact"] = (1u64 << 60).into(),
            "do not hold",
        ),
        (
            "argmax at an n outside the sweep",
            |s| s["configs"][0]["acc"]["lobe_cs16"]["argmax"]["n"] = 1.into(),
            "is no input of the sweep",
        ),
        (
            "argmax beyond the last code",
            |s| s["configs"][0]["acc"]["out_cs16"]["argmax"]["x"] = (1u64 << 40).into(),
            "is no input of the sweep",
        ),
        (
            "n range inverted",
            |s| {
                s["spec"]["n_lo"] = 500.into();
                s["spec"]["n_hi"] = 20.into();
            },
            "n range 500..=20",
        ),
        (
            "2^63 samples",
            |s| {
                s["spec"]["mode"] =
                    serde_json::json!({"kind": "sampled", "samples": 1u64 << 63, "seed": 1});
                for c in s["configs"].as_array_mut().unwrap() {
                    c["mode"] =
                        serde_json::json!({"kind": "sampled", "samples": 1u64 << 63, "seed": 1});
                }
            },
            "samples",
        ),
        (
            "shard count 0",
            |s| s["shard"] = serde_json::json!({"k": 0, "of": 0}),
            "shard 0 of 0",
        ),
    ];
    for (i, (case, edit, want)) in cases.iter().enumerate() {
        // the edit goes into both shards (so that they still agree with each other)
        let dirs: Vec<PathBuf> = [&s0, &s1]
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let mut s = read(d);
                if k == 0 || case.contains("range") || case.contains("samples") {
                    edit(&mut s);
                }
                let nd = t.path().join(format!("c{i}-{k}"));
                std::fs::create_dir_all(&nd).unwrap();
                write_json(&nd.join("sweep-state.json"), &s);
                nd
            })
            .collect();
        let out = t.path().join(format!("out{i}"));
        let o = merge_bounded(&[&dirs[0], &dirs[1]], &out);
        refused(&o, want, case);
        assert!(!out.exists(), "{case}: wrote {}", out.display());
    }
}

/// Counts, ranges and input files are bounded before anything is allocated for them.
#[test]
fn inputs_are_bounded_before_allocation() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    let big = t.path().join("big.json");
    std::fs::write(&big, vec![b' '; (16 << 20) + 1]).unwrap();
    let big = big.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "sweep",
                "--config",
                "q8",
                "--samples",
                "1099511627777",
                "--out",
                o,
            ],
            "--samples 1099511627777",
        ),
        (
            vec![
                "sweep",
                "--config",
                "q8",
                "--widths",
                "8..=4000000000",
                "--out",
                o,
            ],
            "width out of range",
        ),
        (
            vec!["sweep", "--config", "/dev/zero", "--out", o],
            "not a regular file",
        ),
        (
            vec!["sweep", "--config", big, "--out", o],
            "larger than the limit",
        ),
        (
            vec!["render", "/dev/zero", "--out", o],
            "not a regular file",
        ),
        (vec!["render", big, "--out", o], "larger than the limit"),
        (
            vec!["vectors", "--config", "/dev/zero", "--out", o],
            "not a regular file",
        ),
    ];
    for (args, want) in &cases {
        let r = bounded(args);
        refused(&r, want, &format!("{args:?}"));
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
}

/// A scene value whose products could overflow or underflow to inf/NaN is refused at parse
/// time, naming its JSON path; a scene's config is a preset or a plain name beside it.
#[test]
fn scene_values_that_could_overflow_are_refused_with_their_path() {
    let t = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("examples/scenes/four.json")).unwrap();
    let base: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(Edit, &str)> = vec![
        (
            |s| s["lights"][0]["direction"] = serde_json::json!([1e-320, 0, 0]),
            "lights[0]: direction",
        ),
        (
            |s| s["materials"][0]["ks"] = serde_json::json!([1e308, 1, 1]),
            "materials[0].ks",
        ),
        (
            |s| s["materials"][2]["kd"] = serde_json::json!([1, 1e300, 1]),
            "materials[2].kd",
        ),
        (
            |s| s["lights"][1]["intensity"] = serde_json::json!([1e308, 1e308, 1e308]),
            "lights[1]: intensity",
        ),
        (|s| s["exposure"] = serde_json::json!(1e308), "exposure"),
        (|s| s["exposure"] = serde_json::json!(1e-320), "exposure"),
        (
            |s| s["camera"]["position"] = serde_json::json!([0, 0.3, 1e300]),
            "camera.position",
        ),
        (
            |s| s["camera"]["up"] = serde_json::json!([0, 1e-200, 0]),
            "camera.up",
        ),
        (
            |s| s["objects"][1]["radius"] = serde_json::json!(1e300),
            "objects[1]: radius",
        ),
        (
            |s| s["objects"][3]["center"] = serde_json::json!([1e200, 0, 0]),
            "objects[3]: center",
        ),
        (
            |s| s["config"] = "../../etc/passwd".into(),
            "plain file name",
        ),
        (
            |s| s["materials"][1]["config"] = "/etc/passwd".into(),
            "plain file name",
        ),
    ];
    for (i, (edit, want)) in cases.iter().enumerate() {
        let mut s = base.clone();
        edit(&mut s);
        let p = t.path().join(format!("s{i}.json"));
        write_json(&p, &s);
        let out = t.path().join(format!("out{i}"));
        let o = glint(&[
            "render",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        refused(&o, want, &format!("case {i} ({want})"));
        assert!(!out.exists(), "case {i}: wrote {}", out.display());
    }
}
