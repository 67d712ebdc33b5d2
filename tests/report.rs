//! The report's replay lines run as printed and reproduce the worst errors they claim; the
//! headline table carries effective bits and the recommendation.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Run a printed `glint …` command line in `dir`: its JSON output (`--json` appended).
fn run_line(dir: &Path, line: &str) -> serde_json::Value {
    let mut words = line.split_whitespace();
    assert_eq!(words.next(), Some("glint"), "{line}");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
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

#[test]
fn every_replay_line_runs_and_reproduces_its_worst_error() {
    let d = tmp("replay");
    // q8-w8-trunc is not a preset (configs/…json), the q8 family's half-even neither; the
    // --config q8-half-even family is named by presets only for its base.
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args([
            "sweep",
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
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
            let e = run_line(&d, line);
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
    assert_eq!(checked, 16);
    // non-preset family members have their config beside the report
    assert!(d.join("configs/q8-w8-trunc.json").exists());
}

#[test]
fn qn_presets_replay_and_headline_has_effective_bits_and_recommendation() {
    let d = tmp("presets");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args([
            "sweep",
            "--config",
            "q10-half-even",
            "--n",
            "16..=64",
            "--quiet",
            "--no-hw",
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
