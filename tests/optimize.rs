//! `glint::optimize`: on small problems the winner equals a brute-force search written here
//! (the space in cost order, each config's error from a `Pipeline::eval` loop over every code
//! and n), and the pruned search equals the unpruned one; the proof's error is recomputed
//! independently; the cost is monotone as documented; bad problems are one-line errors with
//! exit 2, impossible targets and empty answers exit 1.

use glint::datapath::{Config, Pipeline};
use glint::format::Round;
use glint::hw::Target;
use glint::optimize::{
    candidates, cost_bits, search, search_unpruned, AreaModel, Cand, Found, Problem, Reference,
};
use glint::reference::cs16;

mod common;

/// The max error in LSB of a config over every code and every n, by `Pipeline::eval`, and
/// its first argmax in (n, x) order.
fn error_by_eval(c: &Config, n: std::ops::RangeInclusive<u16>, r: Reference) -> (f64, u64, u16) {
    let p = Pipeline::new(c).unwrap();
    let one = 1u64 << p.f_in();
    let scale = (p.sq()[3].to as f64).exp2();
    let mut worst = (-1.0, 0, 0);
    for nn in n {
        for x in 0..=one {
            let l = p.eval(x, nn, None).unwrap().lobe as f64;
            let xf = x as f64 / one as f64;
            let want = match r {
                Reference::Cs16 => cs16(xf, nn as f64),
                Reference::CosN => xf.powi(nn as i32),
            };
            let e = (l - want * scale).abs();
            if e > worst.0 {
                worst = (e, x, nn);
            }
        }
    }
    worst
}

/// A small problem: n 16..=20, internal widths F..=F+2, or F..=F+1 with truncation (five
/// truncations per squarer: one bit less keeps the brute force cheap).
fn problem(in_frac: u32, out_frac: u32, target: f64, trunc: bool) -> Problem {
    Problem {
        n: 16..=20,
        allow_truncation: trunc,
        extra: if trunc { 1 } else { 2 },
        ..Problem::new(in_frac, out_frac, target)
    }
}

fn bits(c: &Cand) -> f64 {
    cost_bits(c) as f64
}

fn run(pr: &Problem) -> Option<Found> {
    let o = search(pr, &bits, &mut |_, _| {}).unwrap();
    assert!(o.impossible.is_none(), "{pr:?}");
    o.winner
}

#[test]
fn the_winner_equals_a_brute_force_search() {
    for pr in [
        problem(6, 5, 2.0, false),
        problem(7, 6, 4.0, true),
        problem(6, 4, 1.0, false),
    ] {
        // brute force: the space in cost order (ties in the space's order), the first
        // config whose error by Pipeline::eval meets the target
        let best = common::space_by_bits(&pr)
            .into_iter()
            .find(|(_, c)| error_by_eval(c, pr.n.clone(), pr.reference).0 <= pr.target_lsb);
        match (best, run(&pr)) {
            (Some((cost, c)), Some(f)) => {
                assert_eq!(f.bits, cost, "{pr:?}");
                assert_eq!(f.config, c, "{pr:?}");
                // the truncation problem's winner truncates (the case is not vacuous)
                assert!(!pr.allow_truncation || f.cand.trunc.iter().any(|&t| t > 0));
                // the proof's error and argmax, recomputed
                let (e, x, n) = error_by_eval(&f.config, pr.n.clone(), pr.reference);
                assert!(f.error.complete);
                assert!((f.error.lsb - e).abs() < 1e-9, "{} vs {e}", f.error.lsb);
                assert_eq!((f.error.x, f.error.n), (x, n), "the first argmax");
            }
            (None, None) => {}
            (b, g) => panic!("brute force {b:?} vs search {g:?}"),
        }
    }
}

#[test]
fn pruning_never_changes_the_winner() {
    let ice40 = AreaModel::calibrated(Target::Ice40Hx8k).unwrap();
    let luts = |c: &Cand| ice40.luts(c);
    let mut cos = problem(7, 6, 4.0, true);
    cos.reference = Reference::CosN;
    type Cost<'a> = &'a (dyn Fn(&Cand) -> f64 + Sync);
    let both: [(&str, Cost); 2] = [("bits", &bits), ("ice40", &luts)];
    for (pr, costs) in [
        (problem(7, 6, 4.0, true), &both[..]),
        (problem(7, 6, 1.0, false), &both[..1]),
        (cos, &both[1..]),
    ] {
        for &(name, cost) in costs {
            let pruned = search(&pr, cost, &mut |_, _| {}).unwrap();
            let plain = search_unpruned(&pr, cost).unwrap();
            let key = |f: &Option<Found>| f.as_ref().map(|f| (f.cand, f.error));
            assert_eq!(key(&pruned.winner), key(&plain.winner), "{name} {pr:?}");
            assert!(pruned.stats.visited <= plain.stats.visited);
            // the proof's error bound holds against the winner's own reference
            if let Some(f) = &pruned.winner {
                let b = glint::optimize::output::error_bound(&pr, f);
                assert!(
                    b.lsb >= f.error.lsb,
                    "{name} {pr:?}: {b:?} vs {}",
                    f.error.lsb
                );
                assert_eq!(b.reference_lsb > 0.0, pr.reference == Reference::CosN);
            }
        }
    }
}

/// Every point of a small space against its neighbours: one stage wider (same truncations,
/// if still allowed) is never cheaper; `trunc` instead of another rounding, or one more
/// dropped column at a squarer that already adds a constant (t ≥ 1 or a rounding other than
/// `trunc`), is never dearer.
#[test]
fn the_cost_is_monotone() {
    let ice40 = AreaModel::calibrated(Target::Ice40Hx8k).unwrap();
    let ecp5 = AreaModel::calibrated(Target::Ecp5_25k).unwrap();
    let pr = problem(8, 6, 1.0, true);
    let costs: [&dyn Fn(&Cand) -> f64; 3] = [&bits, &|c| ice40.luts(c), &|c| ecp5.luts(c)];
    let valid = |c: &Cand| (0..4).all(|k| c.trunc[k] <= Cand::max_trunc(&c.fracs, k));
    let mut checked = 0;
    for c in candidates(&pr) {
        let mut nb = vec![];
        for k in 0..5 {
            let mut w = c;
            w.fracs[k] += 1;
            if valid(&w) {
                nb.push(w);
            }
            let mut t = c;
            t.rounds[k] = Round::Trunc;
            nb.push(t);
        }
        for k in 0..4 {
            let mut t = c;
            t.trunc[k] += 1;
            if valid(&t) && (c.trunc[k] > 0 || c.rounds[k + 1] != Round::Trunc) {
                nb.push(t);
            }
        }
        for cost in costs {
            let wider = |a: &Cand| a.fracs.iter().zip(c.fracs).any(|(x, y)| *x > y);
            for b in &nb {
                // b is wider (never cheaper) or more truncated / trunc (never dearer)
                if wider(b) {
                    assert!(cost(b) >= cost(&c) - 1e-9, "{c:?} -> {b:?}");
                } else {
                    assert!(cost(b) <= cost(&c) + 1e-9, "{c:?} -> {b:?}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 10_000, "{checked}");
}

#[test]
fn the_area_models_fit_their_calibration() {
    for t in [Target::Ice40Hx8k, Target::Ecp5_25k] {
        let m = AreaModel::calibrated(t).unwrap();
        assert!(m.points.len() >= 12, "{t:?}");
        assert!(m.coef[..3].iter().all(|&c| c >= 0.0), "{m:?}");
        let mean = m.points.iter().map(|p| p.1).sum::<f64>() / m.points.len() as f64;
        assert!(m.rms < 0.1 * mean, "{t:?}: rms {} of mean {mean}", m.rms);
    }
    // the fit recovers an exact linear law
    let f = |pp: f64, adder: f64, reg: f64| glint::optimize::Features { pp, adder, reg };
    let data: Vec<_> = [
        (100., 10., 50.),
        (200., 0., 60.),
        (150., 30., 40.),
        (120., 5., 90.),
        (90., 20., 20.),
    ]
    .iter()
    .enumerate()
    .map(|(i, &(a, b, c))| {
        (
            format!("p{i}"),
            f(a, b, c),
            1.5 * a + 0.5 * b + 2.0 * c + 7.0,
        )
    })
    .collect();
    let m = AreaModel::fit(Target::Ice40Hx8k, &data);
    for (got, want) in m.coef.iter().zip([1.5, 0.5, 2.0, 7.0]) {
        assert!((got - want).abs() < 1e-6, "{:?}", m.coef);
    }
}

#[test]
fn bad_problems_are_one_line_errors_exit_2() {
    let out = std::env::temp_dir().join(format!("glint-opt-bad-{}", std::process::id()));
    let o = out.to_str().unwrap();
    for (args, want) in [
        (vec!["--target-lsb", "0"], "--target-lsb 0 is not allowed"),
        (vec!["--target-lsb", "-1"], "--target-lsb -1 is not allowed"),
        (
            vec!["--target-lsb", "nan"],
            "--target-lsb NaN is not allowed",
        ),
        (
            vec!["--target-lsb", "1", "--n", "30..=20"],
            "--n: n range '30..=20'",
        ),
        (
            vec!["--target-lsb", "1", "--out-frac", "40"],
            "--out-frac 40 is out of range",
        ),
        (vec!["--target-lsb", "1", "--extra", "30"], "--extra 30"),
        (vec!["--target-lsb", "1", "--reference", "x"], "--reference"),
        (
            vec!["--target-lsb", "1", "--objective", "luts"],
            "--objective",
        ),
        (
            vec!["--target-lsb", "1", "--input-error", "round"],
            "--input-error: 'round' is not an input-error mode",
        ),
        (
            vec!["--target-lsb", "1", "--in-frac", "6..=8"],
            "--in-frac 6..=8 is searched only when",
        ),
        (
            vec![
                "--target-lsb",
                "1",
                "--in-frac",
                "8..=6",
                "--input-error",
                "trunc",
            ],
            "--in-frac 8..=6 is an empty range",
        ),
        (
            vec![
                "--target-lsb",
                "1",
                "--in-frac",
                "3..=8",
                "--input-error",
                "nearest",
            ],
            "--in-frac 3 is out of range",
        ),
        (
            vec![
                "--target-lsb",
                "1",
                "--in-frac",
                "8..9",
                "--input-error",
                "nearest",
            ],
            "--in-frac: '8..9' is not an input width",
        ),
        (
            vec!["--target-lsb", "1", "--model", "lambert"],
            "--model: unknown model 'lambert'",
        ),
    ] {
        let mut a = vec!["optimize", "--out", o];
        if !args.contains(&"--in-frac") {
            a.extend(["--in-frac", "8"]);
        }
        if !args.contains(&"--out-frac") {
            a.extend(["--out-frac", "6"]);
        }
        a.extend(args);
        let (code, _, err) = common::glint(&a);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(want) && err.trim().lines().count() == 1,
            "{want}: {err}"
        );
    }
    assert!(!out.exists(), "nothing written for a bad problem");
    // the library names its own concepts, not flags
    let e = Problem::new(8, 6, 0.0).check().unwrap_err().to_string();
    assert!(
        e.starts_with("the target error") && !e.contains("--"),
        "{e}"
    );
}

#[test]
fn impossible_targets_and_empty_answers_exit_1() {
    let out = std::env::temp_dir().join(format!("glint-opt-none-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let base = ["optimize", "--in-frac", "8", "--n", "16..=40", "--out", o];
    for (args, want) in [
        (
            vec!["--target-lsb", "0.3", "--out-frac", "6"],
            "impossible against cs16",
        ),
        (
            vec![
                "--target-lsb",
                "1",
                "--reference",
                "cos_n",
                "--out-frac",
                "8",
            ],
            "impossible against cos_n",
        ),
        (
            vec!["--target-lsb", "0.5", "--out-frac", "6", "--extra", "1"],
            "the closest",
        ),
        (
            // one code of an 8-bit input spans up to 40·2^-8 = 10 LSB of 2^-6 at n = 40
            vec!["--target-lsb", "1", "--out-frac", "6", "--input-error", "nearest"],
            "impossible with input error nearest at 8 input bits: the input's quantization alone costs at least",
        ),
    ] {
        let mut a = base.to_vec();
        a.extend(args);
        let (code, _, err) = common::glint(&a);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains(want) && err.trim().lines().count() == 1,
            "{want}: {err}"
        );
    }
    assert!(!out.exists(), "nothing written without a winner");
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
        "--allow-truncation",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("best:") && stdout.contains("uniform:"),
        "{stdout}"
    );
    let best = Config::load(out.join("best.json").to_str().unwrap()).unwrap();
    assert_eq!(best.input.frac, 8);
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(f)).unwrap()).unwrap()
    };
    let proof = read("proof.json");
    let (e, x, n) = error_by_eval(&best, 16..=40, Reference::Cs16);
    assert!(e <= 1.0);
    assert!((proof["max_error_lsb"].as_f64().unwrap() - e).abs() < 1e-9);
    assert_eq!(proof["argmax"]["x_bits"].as_u64().unwrap(), x);
    assert_eq!(proof["argmax"]["n"].as_u64().unwrap(), n as u64);
    assert_eq!(proof["samples"].as_u64().unwrap(), 257 * 25);
    // the replay line runs
    let replay = proof["replay"].as_str().unwrap();
    let args: Vec<&str> = replay.split_whitespace().skip(1).collect();
    let (code, text, err) = common::glint(&args);
    assert_eq!(code, 0, "{replay}: {err}");
    assert!(text.contains(&format!("n = {n}")), "{text}");
    // the front: the winner first-class, the uniform config and its saving
    let front = read("frontier.json");
    let pts = front["points"].as_array().unwrap();
    assert!(pts.iter().any(|p| p["target_lsb"] == 1.0));
    assert!(pts
        .windows(2)
        .all(|w| w[0]["cost"].as_f64() <= w[1]["cost"].as_f64()
            && w[0]["max_error_lsb"].as_f64() > w[1]["max_error_lsb"].as_f64()));
    let u = &front["uniform"];
    let ucfg: Config = serde_json::from_value(u["config"].clone()).unwrap();
    assert!(ucfg.square[..3]
        .iter()
        .all(|s| s.frac == ucfg.mul.frac && s.round == ucfg.mul.round));
    assert!(error_by_eval(&ucfg, 16..=40, Reference::Cs16).0 <= 1.0);
    let md = std::fs::read_to_string(out.join("frontier.md")).unwrap();
    assert!(md.contains("**winner**") && md.contains("uniform"), "{md}");
    assert!(std::fs::read_to_string(out.join("frontier.svg"))
        .unwrap()
        .starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&out);
}

/// The search's own paths — a point's lobe and bound without a pipeline, its packed code —
/// against the built `Pipeline` of its config.
#[test]
fn point_paths_equal_the_pipeline() {
    use glint::optimize::eval::{cand_bound_lsb, lobe_of, Compensations};
    let comp = Compensations::new();
    let mut pr = problem(9, 6, 1.0, true);
    pr.roundings = vec![Round::Trunc, Round::HalfEven, Round::Ceil];
    let mut checked = 0;
    for (i, c) in candidates(&pr).into_iter().enumerate().step_by(97) {
        assert_eq!(Cand::unpack(c.pack(), pr.out_frac), c);
        let p = Pipeline::new(&c.config("t")).unwrap();
        let b = p.lobe_error_bound() * 64.0;
        assert_eq!(cand_bound_lsb(&c, &comp), b, "{c:?}");
        for k in 0..16u64 {
            let x = (k * 37 + i as u64) % 513;
            let n = 16 + ((k * 131 + i as u64) % 1009) as u16;
            assert_eq!(
                lobe_of(&c, &comp, x, n),
                p.eval(x, n, None).unwrap().lobe,
                "{c:?}"
            );
        }
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}

/// The lit-code scan rejects a point only at a sample whose error, recomputed with
/// `Pipeline::eval`, is over the limit; at the point's own exhaustive max error it finds none.
#[test]
fn the_lit_scan_rejects_only_at_measured_errors() {
    use glint::optimize::eval::{lit_scan, Compensations};
    let comp = Compensations::new();
    let pr = problem(8, 6, 1.0, true);
    for c in candidates(&pr).into_iter().step_by(211).take(40) {
        let cfg = c.config("t");
        let (e, _, _) = error_by_eval(&cfg, pr.n.clone(), pr.reference);
        if e == 0.0 {
            continue;
        }
        assert_eq!(lit_scan(&c, &comp, pr.reference, pr.n.clone(), e), None);
        let p = Pipeline::new(&cfg).unwrap();
        let (got, x, n) = lit_scan(&c, &comp, pr.reference, pr.n.clone(), e / 2.0)
            .expect("a sample over half the max");
        let want = (p.eval(x, n, None).unwrap().lobe as f64
            - cs16(x as f64 / 256.0, n as f64) * 64.0)
            .abs();
        assert_eq!(got, want, "{c:?}");
        assert!(got > e / 2.0);
    }
}
