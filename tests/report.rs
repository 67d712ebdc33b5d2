//! The report's replay lines run as printed and reproduce the worst errors they claim; the
//! headline table carries effective bits and the recommendation.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `glint sweep ARGS --out d`, which must succeed.
fn sweep(d: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .env("GLINT_NO_HW", "1")
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Run a printed `glint …` command line in `dir`: its JSON output (`--json` appended).
fn run_line(dir: &Path, line: &str) -> serde_json::Value {
    let mut words = line.split_whitespace();
    assert_eq!(words.next(), Some("glint"), "{line}");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .env("GLINT_NO_HW", "1")
        .args(words)
        .arg("--json")
        .current_dir(dir)
        .output()
        .expect("run glint");
    assert!(
        o.status.success(),
        "{line}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Run every replay line of the report in `d` and check it reproduces the worst error it
/// claims; the number of lines checked.
fn check_replays(d: &Path) -> usize {
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(d.join("report.md")).unwrap();
    let mut checked = 0;
    for c in r["configs"].as_array().unwrap() {
        let lobe_frac = c["config"]["square"][3]["frac"].as_u64().unwrap() as i32;
        let out_frac = c["config"]["coef_mul"]["frac"].as_u64().unwrap() as i32;
        for (key, field, value, frac) in [
            ("vs_cs16", "cs16", "lobe", lobe_frac),
            ("vs_cos_n", "cos_n", "lobe", lobe_frac),
        ]
        .into_iter()
        .chain([
            ("out_cs16", "out_cs16", "out", out_frac),
            ("out_cos_n", "out_cos_n", "out", out_frac),
        ]) {
            let m = match key {
                "out_cs16" => &c["output"]["vs_cs16"],
                "out_cos_n" => &c["output"]["vs_cos_n"],
                k => &c[k],
            };
            let w = &m["argmax"];
            let line = w["replay"].as_str().unwrap();
            assert!(
                md.contains(line) || key.starts_with("out"),
                "{line} not in report.md"
            );
            let e = run_line(d, line);
            let got = e[value]["value"].as_f64().unwrap() - e["f64"][field].as_f64().unwrap();
            let got_lsb = got * 2f64.powi(frac);
            let claimed = w["err_lsb"].as_f64().unwrap();
            assert!(
                (got_lsb - claimed).abs() <= 1e-6 * claimed.abs().max(1.0),
                "{line}: replay gives {got_lsb} LSB, the report claims {claimed}"
            );
            assert!(
                (got_lsb.abs() - m["max_lsb"].as_f64().unwrap()).abs()
                    <= 1e-6 * got_lsb.abs().max(1.0),
                "{line}: |error| is not the max"
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn every_replay_line_runs_and_reproduces_its_worst_error() {
    let d = tmp("replay");
    // q8-w8-trunc is not a preset (configs/…json), the q8 family's half-even neither; the
    // --config q8-half-even family is named by presets only for its base.
    sweep(
        &d,
        &[
            "--config",
            "q8",
            "--widths",
            "8,10",
            "--rounding",
            "trunc,half-even",
            "--n",
            "16..=96",
            "--quiet",
            "--no-hw",
        ],
    );
    assert_eq!(check_replays(&d), 16);
    // non-preset family members have their config beside the report
    assert!(d.join("configs/q8-w8-trunc.json").exists());
}

#[test]
fn qn_presets_replay_and_headline_has_effective_bits_and_recommendation() {
    let d = tmp("presets");
    sweep(
        &d,
        &[
            "--config",
            "q10-half-even",
            "--n",
            "16..=64",
            "--quiet",
            "--no-hw",
        ],
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let c = &r["configs"][0];
    let line = c["vs_cs16"]["argmax"]["replay"].as_str().unwrap();
    assert!(
        line.starts_with("glint eval --config q10-half-even "),
        "{line}"
    );
    assert!(!d.join("configs").exists());
    let max = c["vs_cs16"]["max_abs"].as_f64().unwrap();
    let eb = c["effective_bits_cs16"].as_f64().unwrap();
    assert!((eb + max.log2()).abs() < 1e-9, "{eb} vs {max}");
    let eb_cos = c["effective_bits_cos_n"].as_f64().unwrap();
    assert!((eb_cos + c["vs_cos_n"]["max_abs"].as_f64().unwrap().log2()).abs() < 1e-9);
    // against cos^n the cs_16 approximation limits every width to well under 8 bits
    assert!(eb_cos < 8.0, "{eb_cos}");
    let recs = r["recommendations"].as_array().unwrap();
    assert_eq!(recs.len(), 6);
    for rec in recs {
        let bits = rec["bits"].as_u64().unwrap() as i32;
        let meets = max < 2f64.powi(-bits);
        if rec["reference"] == "cs_16" {
            assert_eq!(rec["config"].is_string(), meets, "{rec}");
        } else {
            assert!(rec["config"].is_null(), "{rec}");
        }
    }
    let md = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(md.contains("eff. bits vs cs_16") && md.contains("## Recommendation"));
    assert!(md.contains("hardware columns skipped (--no-hw"), "{md}");
}

#[test]
fn a_varied_family_of_two_bases_replays_and_shows_what_varied() {
    let d = tmp("vary");
    sweep(
        &d,
        &[
            "--config",
            "q8",
            "--config",
            "q10-half-even",
            "--vary",
            "square[3].frac=8..=9",
            "--vary",
            "mul.round=trunc,half-up",
            "--n",
            "16..=64",
            "--quiet",
        ],
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let cfgs = r["configs"].as_array().unwrap();
    assert_eq!(cfgs.len(), 8);
    // the product, first axis slowest, each member carrying the values it was given
    let mut seen = vec![];
    for c in cfgs {
        let frac = c["config"]["square"][3]["frac"].as_u64().unwrap();
        let round = c["config"]["mul"]["round"].as_str().unwrap().to_string();
        assert_eq!(c["varied"]["square[3].frac"], frac.to_string(), "{c}");
        assert_eq!(c["varied"]["mul.round"], round.as_str(), "{c}");
        let name = c["name"].as_str().unwrap();
        assert!(
            name.ends_with(&format!("-square3.frac={frac}-mul.round={round}")),
            "{name}"
        );
        assert!(d.join(format!("configs/{name}.json")).exists(), "{name}");
        seen.push((c["config"]["input"]["frac"].as_u64().unwrap(), frac, round));
    }
    let expected: Vec<(u64, u64, String)> = [8, 10]
        .iter()
        .flat_map(|&w| {
            [8, 9]
                .into_iter()
                .flat_map(move |f| ["trunc", "half-up"].map(|r| (w, f, r.to_string())))
        })
        .collect();
    assert_eq!(seen, expected);
    let keys: Vec<&str> = r["varied_keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["key"].as_str().unwrap())
        .collect();
    // the bases differ in width and in the squarings' and coefficient's rounding too
    assert_eq!(
        keys,
        [
            "input.frac",
            "mul.round",
            "square[0].round",
            "square[3].frac"
        ]
    );
    let md = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(md.contains("| varied |"), "no varied column");
    assert!(
        md.contains("| mul.round=half-up, square[0].round=trunc, square[3].frac=9 |"),
        "{md}"
    );
    assert_eq!(check_replays(&d), 32);
}

#[test]
fn bad_vary_is_one_line_naming_the_key_and_what_is_allowed() {
    for (arg, says) in [
        ("sqare[3].frac=12", "'sqare' is not a key of the config (its keys: coef, coef_mul, input, model, mul, name, square)"),
        ("square[4].frac=12", "'square' has 4 entries: the index is 0..=3"),
        ("square[3].frac=16..=12", "not a range of whole numbers A..=B or A..B with A ≤ B"),
        ("square[3].frac=12,12", "12 is given twice"),
        ("square[3].frac", "expected KEY=VALUES"),
        ("square[3].frac=49", "square[3].frac: fraction width 49 is out of range (allowed 4..=48)"),
        ("mul.round=trunc,nearest", "mul.round: unknown variant `nearest`, expected one of"),
        ("mul.frac.bits=3", "'mul.frac' is not an object"),
        ("square[3].bits=3", "square[3].bits: unknown field `bits`, expected one of `frac`"),
        ("input.frac=4..=5000", "4997 values (a family has at most 4096 configs)"),
    ] {
        let d = tmp("badvary");
        let o = Command::new(env!("CARGO_BIN_EXE_glint"))
            .env("GLINT_NO_HW", "1")
            .args(["sweep", "--config", "q16", "--vary", arg, "--quiet", "--out"])
            .arg(&d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{arg}: {err}");
        assert_eq!(err.lines().count(), 1, "{arg}: {err}");
        assert!(err.contains(says), "{arg}: {err}");
        assert!(!d.exists(), "{arg}: an output was written");
    }
}
