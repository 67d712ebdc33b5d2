//! `--input-error`: the max error with the input's own quantization against a brute-force
//! recomputation written here (every code, both end points of its interval, f64 references
//! from `glint::reference`); the nonsense case (at the code a 1-bit input looks better, with
//! quantization it does not); the width search against a brute force over the space; the
//! floors; `--model` (bad values and impossible targets: the tables of `tests/optimize.rs`).

use glint::datapath::{Compensation, Config, Pipeline, StageSpec};
use glint::format::Round;
use glint::optimize::input::{input_floor, max_error_quantized, quant_bound_lsb};
use glint::optimize::{cost_bits, search, Cand, InputError, Problem, Reference};
use glint::reference::cs16;

mod common;

/// The real inputs of code k of UQ1.I under `mode`, written out here: (lowest, highest).
fn interval(mode: InputError, k: u64, f_in: u32) -> (f64, f64) {
    let (h, kf) = ((-(f_in as f64)).exp2(), k as f64);
    let clip = |v: f64| v.clamp(0.0, 1.0);
    match mode {
        InputError::Exclude => (kf * h, kf * h),
        InputError::Nearest => (clip((kf - 0.5) * h), clip((kf + 0.5) * h)),
        InputError::Trunc => (kf * h, clip((kf + 1.0) * h)),
    }
}

fn reference(r: Reference, x: f64, n: u16) -> f64 {
    match r {
        Reference::Cs16 => cs16(x, n as f64),
        Reference::CosN => x.powi(n as i32),
    }
}

/// Brute force: every code and n by `Pipeline::eval`, the error at both end points of the
/// code's interval; (max, code, n) of the first maximum in (n, code) order.
fn brute(
    c: &Config,
    n: std::ops::RangeInclusive<u16>,
    r: Reference,
    m: InputError,
) -> (f64, u64, u16) {
    let p = Pipeline::new(c).unwrap();
    let (fi, scale) = (p.f_in(), (p.sq()[3].to as f64).exp2());
    let mut worst = (-1.0, 0, 0);
    for nn in n {
        for k in 0..=1u64 << fi {
            let l = p.eval(k, nn, None).unwrap().lobe as f64;
            let (a, b) = interval(m, k, fi);
            let e = [a, b]
                .iter()
                .map(|&x| (l - reference(r, x, nn) * scale).abs())
                .fold(0.0, f64::max);
            if e > worst.0 + 1e-9 {
                worst = (e, k, nn);
            }
        }
    }
    worst
}

/// A lobe config: input I, mul and sq1..sq3 `w` bits, sq4 F, one rounding, sq2 truncated.
fn config(i: u32, w: u32, f: u32, r: Round, truncate: bool) -> Config {
    let mut c = Cand::uniform(i, f, w, r).config("t");
    if truncate {
        c.square[1] = StageSpec {
            truncate: Some(w / 2),
            compensation: Some(Compensation::Mean),
            ..StageSpec::new(w, r)
        };
    }
    c
}

#[test]
fn the_quantized_max_error_equals_a_brute_force_recomputation() {
    let mut checked = 0;
    for (i, w, f, r, t) in [
        (6, 8, 6, Round::HalfUp, false),
        (7, 9, 6, Round::Trunc, true),
        (5, 7, 7, Round::HalfEven, false),
        (8, 10, 6, Round::HalfUp, true),
    ] {
        let c = config(i, w, f, r, t);
        let p = Pipeline::new(&c).unwrap();
        for reference in [Reference::Cs16, Reference::CosN] {
            for mode in InputError::ALL {
                let ns = 16..=60;
                let q = max_error_quantized(&p, ns.clone(), reference, mode, None).unwrap();
                let (e, x, n) = brute(&c, ns.clone(), reference, mode);
                let what = format!("{c:?} {reference:?} {mode:?}");
                assert!((q.max_lsb - e).abs() < 1e-9, "{what}: {} vs {e}", q.max_lsb);
                assert_eq!((q.x, q.n), (x, n), "{what}: the first argmax");
                assert!(!q.stopped_early && (q.err_lsb.abs() - q.max_lsb).abs() < 1e-12);
                // the end point named is one of the code's
                let (lo, hi) = interval(mode, q.x, i);
                let at = q.at as f64 / ((i + 1) as f64).exp2();
                assert!(at == lo || at == hi, "{what}: {at} not in {lo}, {hi}");
                // the early exit stops at a sample over the threshold
                let s = max_error_quantized(&p, ns, reference, mode, Some(e / 2.0)).unwrap();
                assert!(s.stopped_early && s.max_lsb > e / 2.0 && s.max_lsb <= e + 1e-9);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 24);
}

/// The nonsense case: at the input code a 1-bit input looks better than a 16-bit
/// one; counting the input's quantization it is far worse.
#[test]
fn a_one_bit_input_looks_better_only_at_the_code() {
    let ns = 16..=64;
    let err = |i: u32, mode| {
        let p = Pipeline::new(&config(i, 20, 12, Round::HalfUp, false)).unwrap();
        max_error_quantized(&p, ns.clone(), Reference::Cs16, mode, None)
            .unwrap()
            .max_lsb
    };
    let (one, wide) = (err(1, InputError::Exclude), err(16, InputError::Exclude));
    assert!(
        one < 0.1 && one < wide,
        "exclude: 1 bit {one} vs 16 bits {wide}"
    );
    for mode in [InputError::Nearest, InputError::Trunc] {
        let (one, wide) = (err(1, mode), err(16, mode));
        assert!(
            one > 100.0 * wide && wide < 5.0,
            "{mode:?}: 1 bit {one} vs 16 bits {wide}"
        );
    }
}

/// The floor is a lower bound of every config's error at its width, and the analytic bound
/// plus the quantization bound an upper bound.
#[test]
fn the_floors_and_bounds_enclose_the_measured_errors() {
    let ns = 16..=40;
    for mode in [InputError::Nearest, InputError::Trunc] {
        for (i, w) in [(5, 8), (7, 9), (9, 11)] {
            let p = Pipeline::new(&config(i, w, 6, Round::HalfUp, false)).unwrap();
            let q = max_error_quantized(&p, ns.clone(), Reference::Cs16, mode, None).unwrap();
            let fl = input_floor(Reference::Cs16, mode, i, 6, ns.clone());
            let ub = p.lobe_error_bound() * 64.0 + quant_bound_lsb(Reference::Cs16, mode, i, 6, 40);
            assert!(
                fl.lsb > 0.0 && fl.lsb <= q.max_lsb,
                "{mode:?} {i}: floor {fl:?} vs {}",
                q.max_lsb
            );
            assert!(q.max_lsb <= ub, "{mode:?} {i}: {} > bound {ub}", q.max_lsb);
        }
    }
}

#[test]
fn the_width_search_equals_a_brute_force_over_the_space() {
    for (mode, target) in [(InputError::Nearest, 3.0), (InputError::Trunc, 3.0)] {
        let pr = Problem {
            n: 16..=18,
            extra: 2,
            in_frac_min: 4,
            input_error: mode,
            ..Problem::new(8, 4, target)
        };
        let best = common::space_by_bits(&pr)
            .into_iter()
            .find(|(_, c)| brute(c, pr.n.clone(), pr.reference, mode).0 <= target + 1e-9);
        let bits = |c: &Cand| cost_bits(c) as f64;
        let o = search(&pr, &bits, &mut |_, _| {}).unwrap();
        let (Some((cost, c)), Some(f)) = (best, o.winner) else {
            panic!("{mode:?}: no winner");
        };
        assert_eq!((f.bits, &f.config), (cost, &c), "{mode:?}");
        // the input width is searched: the winner is not the widest nor the narrowest
        assert!(
            f.cand.in_frac > 4 && f.cand.in_frac < 8,
            "{mode:?}: {:?}",
            f.cand
        );
        let (e, x, n) = brute(&f.config, pr.n.clone(), pr.reference, mode);
        assert!((f.error.lsb - e).abs() < 1e-9 && (f.error.x, f.error.n) == (x, n));
    }
}

/// `--model`: best.json carries the model's coefficient stage (and N·L multiply), the lobe's
/// error is unchanged (`glint sweep --exhaustive` of best.json confirms it), the fixed
/// stages count in the cost, and the other commands take the file as it is.
#[test]
fn a_model_s_best_json_is_usable_by_the_other_commands() {
    let dir = std::env::temp_dir().join(format!("glint-opt-model-{}", std::process::id()));
    let d = |s: &str| dir.join(s).to_str().unwrap().to_string();
    let base = [
        "optimize",
        "--out-frac",
        "5",
        "--target-lsb",
        "2",
        "--n",
        "16..=24",
        "--extra",
        "3",
        "--no-hw",
        "--quiet",
    ];
    let cost = |stdout: &str| -> f64 {
        let c = stdout.split("(cost ").nth(1).unwrap();
        c[..c.find(',').unwrap()].parse().unwrap()
    };
    let run = |extra: &[&str], out: &str| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        a.extend(["--out", out]);
        let (code, stdout, err) = common::glint(&a);
        assert_eq!(code, 0, "{extra:?}: {err}");
        stdout
    };
    let plain = run(&["--in-frac", "7"], &d("plain"));
    let lobe = run(
        &["--in-frac", "7", "--model", "phong-modified"],
        &d("model"),
    );
    assert!(cost(&lobe) > cost(&plain), "{plain} / {lobe}");
    let quant = run(
        &[
            "--in-frac",
            "5..=9",
            "--input-error",
            "trunc",
            "--model",
            "blinn-phong",
        ],
        &d("quant"),
    );
    assert!(quant.starts_with("best: UQ1."), "{quant}");
    for (sub, model, nl) in [
        ("model", "phong-modified", true),
        ("quant", "blinn-phong", false),
    ] {
        let best = d(&format!("{sub}/best.json"));
        let cfg: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&best).unwrap()).unwrap();
        assert_eq!(cfg["model"], model);
        assert!(
            cfg["coef_mul"].is_object() && cfg["nl"].is_object() == nl,
            "{cfg}"
        );
        let proof: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d(&format!("{sub}/proof.json"))).unwrap(),
        )
        .unwrap();
        // the error bound holds on the error's own terms (input quantization included), and
        // its parts add up to it
        let eb = &proof["error_bound"];
        let part = |k: &str| eb[k].as_f64().unwrap();
        let max = proof["max_error_lsb"].as_f64().unwrap();
        assert!(part("lsb") >= max, "{proof}");
        assert_eq!(
            part("lsb"),
            part("datapath_lsb") + part("input_quantization_lsb") + part("reference_lsb")
        );
        assert_eq!(part("datapath_lsb"), proof["bound_lsb"].as_f64().unwrap());
        assert_eq!(
            part("input_quantization_lsb") > 0.0,
            sub == "quant",
            "{proof}"
        );
        eprintln!(
            "{sub}: max {max}, bound at the code {}, error bound {}",
            part("datapath_lsb"),
            part("lsb")
        );
        let s = d(&format!("{sub}-sweep"));
        let (code, _, err) = common::glint(&[
            "sweep",
            "--config",
            &best,
            "--exhaustive",
            "--n",
            "16..=24",
            "--out",
            &s,
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        let rep: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{s}/report.json")).unwrap())
                .unwrap();
        let swept = rep["configs"][0]["vs_cs16"]["max_lsb"].as_f64().unwrap();
        if sub == "model" {
            // at the code, the sweep's lobe error is the optimizer's
            assert_eq!(swept, proof["max_error_lsb"].as_f64().unwrap());
        } else {
            // the quantized error is at least the error at the code
            assert!(swept <= proof["max_error_lsb"].as_f64().unwrap() && swept > 0.0);
            // the proof names the real input of the maximum, an end point of the code's
            // truncation interval [k·h, (k + 1)·h]
            let a = &proof["argmax"];
            let i = cfg["input"]["frac"].as_u64().unwrap() as i32;
            let (k, real) = (a["x_bits"].as_f64().unwrap(), a["x_real"].as_f64().unwrap());
            let h = 2f64.powi(-i);
            assert!(real == k * h || real == (k + 1.0) * h, "{a}");
            let e = a["err_lsb"].as_f64().unwrap().abs();
            assert!(
                (e - proof["max_error_lsb"].as_f64().unwrap()).abs() < 1e-12,
                "{proof}"
            );
        }
        let (code, _, err) = common::glint(&[
            "vectors",
            "--config",
            &best,
            "--count",
            "5000",
            "--out",
            &d(&format!("{sub}-vec")),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
