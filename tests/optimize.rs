//! `glint::optimize`: the winner on small problems equals a brute-force search written here
//! (every config of the space, its error from a `Pipeline::eval` loop); the proof's error is
//! recomputed independently; bad problems are one-line errors with exit 2.

use glint::datapath::{Config, Pipeline};
use glint::format::Round;
use glint::optimize::{cost_bits, search, space, Problem};
use glint::reference::cs16;

mod common;

/// The max error in LSB of a config over every code and every n, by `Pipeline::eval`.
fn error_by_eval(c: &Config, n: std::ops::RangeInclusive<u16>) -> f64 {
    let p = Pipeline::new(c).unwrap();
    let one = 1u64 << p.f_in();
    let scale = (p.sq()[3].to as f64).exp2();
    let mut worst = 0f64;
    for nn in n {
        for x in 0..=one {
            let l = p.eval(x, nn, None).unwrap().lobe as f64;
            worst = worst.max((l - cs16(x as f64 / one as f64, nn as f64) * scale).abs());
        }
    }
    worst
}

fn problem(in_frac: u32, out_frac: u32, target: f64, trunc: bool) -> Problem {
    Problem {
        in_frac,
        out_frac,
        target_lsb: target,
        n: 16..=24,
        roundings: vec![Round::Trunc, Round::HalfUp],
        allow_truncation: trunc,
        extra: 2,
    }
}

#[test]
fn the_winner_equals_a_brute_force_search() {
    for pr in [
        problem(6, 5, 1.0, false),
        problem(7, 6, 1.0, true),
        problem(6, 4, 0.75, false),
    ] {
        // brute force: the cheapest config meeting the target, first in the space's order
        let mut best: Option<(u64, Config)> = None;
        for c in space(&pr) {
            let cost = cost_bits(&c);
            if best.as_ref().is_some_and(|(b, _)| *b <= cost) {
                continue;
            }
            if error_by_eval(&c, pr.n.clone()) <= pr.target_lsb {
                best = Some((cost, c));
            }
        }
        let got = search(&pr, |_, _| {}).unwrap();
        match (best, got) {
            (Some((cost, c)), Ok(f)) => {
                assert_eq!(f.cost, cost, "{pr:?}");
                assert_eq!(f.config, c, "{pr:?}");
                // the proof's error, recomputed
                let e = error_by_eval(&f.config, pr.n.clone());
                assert!((f.error.0 - e).abs() < 1e-9, "{} vs {e}", f.error.0);
                let p = Pipeline::new(&f.config).unwrap();
                let one = 1u64 << p.f_in();
                let (x, n) = (f.error.1, f.error.2);
                let l = p.eval(x, n, None).unwrap().lobe as f64;
                let at = (l - cs16(x as f64 / one as f64, n as f64)
                    * 2f64.powi(pr.out_frac as i32))
                .abs();
                assert!((at - e).abs() < 1e-9, "argmax replays to the max");
            }
            (None, Err(_)) => {}
            (b, g) => panic!("brute force {b:?} vs search {g:?}"),
        }
    }
}

#[test]
fn bad_problems_are_one_line_errors_exit_2() {
    let out = std::env::temp_dir().join("glint-opt-bad");
    let o = out.to_str().unwrap();
    for (args, want) in [
        (vec!["--target-lsb", "0"], "--target-lsb 0 is not allowed"),
        (vec!["--target-lsb", "-1"], "--target-lsb -1 is not allowed"),
        (vec!["--target-lsb", "1", "--n", "30..=20"], "--n"),
    ] {
        let mut a = vec!["optimize", "--in-frac", "8", "--out-frac", "6", "--out", o];
        a.extend(args);
        let (code, _, err) = common::glint(&a);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(want) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
    let (code, _, err) = common::glint(&[
        "optimize",
        "--in-frac",
        "8",
        "--out-frac",
        "40",
        "--target-lsb",
        "1",
        "--out",
        o,
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--out-frac 40 is out of range"), "{err}");
    assert!(!out.exists(), "nothing written for a bad problem");
}

#[test]
fn cli_writes_a_best_config_that_sweeps_within_the_target() {
    let out = std::env::temp_dir().join(format!("glint-opt-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let (code, stdout, err) = common::glint(&[
        "optimize",
        "--in-frac",
        "8",
        "--out-frac",
        "6",
        "--target-lsb",
        "1",
        "--n",
        "16..=40",
        "--extra",
        "5",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("best:"), "{stdout}");
    let best = Config::load(out.join("best.json").to_str().unwrap()).unwrap();
    let proof: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("proof.json")).unwrap()).unwrap();
    let e = error_by_eval(&best, 16..=40);
    assert!(e <= 1.0);
    assert!((proof["max_error_lsb"].as_f64().unwrap() - e).abs() < 1e-9);
    assert_eq!(proof["samples"].as_u64().unwrap(), 257 * 25);
    let _ = std::fs::remove_dir_all(&out);
}
