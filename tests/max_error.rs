//! The lean max-error-only sweep (`sweep::max_error`) against the full exhaustive sweep:
//! the same maximum and argmax bit for bit, for every statistic, on several configs and
//! roundings and on every ISA this CPU has (an ISA it lacks is reported as `SKIPPED`); the
//! early exit; and `glint sweep --max-error-only`.

use glint::datapath::{CoefSource, Config, Pipeline, N_MAX, N_MIN};
use glint::exact::Stat;
use glint::format::Round;
use glint::kernel::Isa;
use glint::reference::Model;
use glint::sweep::{self, max_error_on, Mode, Shard, SkipPlan, Spec};
use std::io::Write;

mod common;
use common::coarse;

fn full(c: &Config, n_lo: u16, n_hi: u16) -> sweep::ConfigRun {
    let spec = Spec {
        n_lo,
        n_hi,
        mode: Some(Mode::Exhaustive),
        ..Spec::default()
    };
    sweep::run_config_with(c, &spec, Shard::ALL, &|_| {}, SkipPlan::Planned).unwrap()
}

fn isas() -> Vec<Isa> {
    let (have, lack): (Vec<Isa>, Vec<Isa>) = Isa::ALL.into_iter().partition(|i| i.is_available());
    for i in lack {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: max_error: ISA {} is not available on this CPU",
            i.name()
        );
    }
    have
}

#[test]
fn max_and_argmax_equal_the_full_sweep_on_every_isa() {
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    let cases = [
        (
            u(8, Round::HalfEven, Model::Phong, CoefSource::Paper),
            N_MIN,
            N_MAX,
        ),
        (
            u(10, Round::Trunc, Model::BlinnPhong, CoefSource::Exact),
            N_MIN,
            N_MAX,
        ),
        (
            u(9, Round::Ceil, Model::PhongModified, CoefSource::Exact),
            N_MIN,
            300,
        ),
        (
            u(12, Round::HalfUp, Model::Phong, CoefSource::Classical),
            30,
            N_MAX,
        ),
        (
            u(14, Round::HalfDown, Model::BlinnPhong, CoefSource::Paper),
            500,
            700,
        ),
        (Config::preset("q16").unwrap(), 900, N_MAX),
        (
            coarse(u(16, Round::HalfEven, Model::Phong, CoefSource::Paper), 5),
            N_MIN,
            200,
        ),
        // few codes at large n: nearly everything skipped, and a maximum near 0 (a rerun)
        (
            u(6, Round::Trunc, Model::Phong, CoefSource::Paper),
            1000,
            N_MAX,
        ),
    ];
    let isas = isas();
    for (c, n_lo, n_hi) in &cases {
        let want = full(c, *n_lo, *n_hi);
        let a = &want.acc;
        let stats = [&a.lobe_cs16, &a.lobe_cos_n, &a.out_cs16, &a.out_cos_n];
        let p = Pipeline::new(c).unwrap();
        for &isa in &isas {
            for (st, stat) in stats.iter().zip(Stat::ALL) {
                let m = max_error_on(&p, *n_lo..=*n_hi, stat, None, isa).unwrap();
                let ctx = format!("{c:?} {n_lo}..={n_hi} {} {}", stat.name(), isa.name());
                assert_eq!(m.max_lsb.to_bits(), st.max_lsb.to_bits(), "{ctx}");
                assert_eq!(m.argmax, st.argmax, "{ctx}");
                assert_eq!(m.exact_checked, want.exact_checked.max_argmax, "{ctx}");
                assert!(!m.stopped_early, "{ctx}");
                let codes = (1u64 << c.input.frac) + 1;
                assert_eq!(m.samples, codes * (n_hi - n_lo + 1) as u64, "{ctx}");
            }
        }
    }
}

#[test]
fn early_exit_stops_only_above_the_threshold() {
    let c = Config::uniform("e", 11, Round::HalfEven, Model::Phong, CoefSource::Paper);
    let p = Pipeline::new(&c).unwrap();
    for stat in Stat::ALL {
        let all = sweep::max_error(&p, N_MIN..=N_MAX, stat, None).unwrap();
        assert!(all.exact_checked && all.max_lsb > 0.0, "{}", stat.name());
        // at or above the maximum: no sample exceeds it, the result is the full one
        let at = sweep::max_error(&p, N_MIN..=N_MAX, stat, Some(all.max_lsb)).unwrap();
        assert!(!at.stopped_early, "{}", stat.name());
        assert_eq!((at.max_lsb, at.argmax), (all.max_lsb, all.argmax));
        assert_eq!(at.exceeds(all.max_lsb), Some(false));
        // below it: stops at a sample whose exact error is above the threshold
        let e = all.max_lsb * 0.5;
        let s = sweep::max_error(&p, N_MIN..=N_MAX, stat, Some(e)).unwrap();
        assert_eq!(s.exceeds(e), Some(true), "{}", stat.name());
        let w = s.argmax.unwrap();
        let exact = glint::exact::exact_error(
            &p,
            &glint::exact::Sample {
                x: w.x,
                n: w.n,
                nl: w.nl,
            },
            stat,
        )
        .unwrap();
        assert_eq!(exact.to_f64(), w.err_lsb, "{}", stat.name());
        assert!(w.err_lsb.abs() > e && w.err_lsb.abs() <= all.max_lsb);
    }
}

#[test]
fn bad_ranges_and_thresholds_are_input_errors() {
    let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
    for ((lo, hi), e) in [
        ((15, 20), None),
        ((20, 19), None),
        ((16, 1025), None),
        ((16, 20), Some(-1.0)),
        ((16, 20), Some(f64::NAN)),
    ] {
        let r = lo..=hi;
        let err = sweep::max_error(&p, r.clone(), Stat::ALL[0], e).unwrap_err();
        assert!(matches!(err, glint::Error::Input(_)), "{r:?} {e:?}: {err}");
    }
}

#[test]
fn cli_max_error_only_writes_the_exact_maximum() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let (code, stdout, stderr) = common::glint(&[
        "sweep",
        "--config",
        "q12",
        "--n",
        "16..=200",
        "--max-error-only",
        "--stat",
        "out_cos_n",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("max-error.json")).unwrap()).unwrap();
    let r = &doc["configs"][0]["result"];
    let want = full(&Config::preset("q12").unwrap(), 16, 200);
    assert_eq!(r["max_lsb"].as_f64().unwrap(), want.acc.out_cos_n.max_lsb);
    let am = want.acc.out_cos_n.argmax.unwrap();
    assert_eq!(r["argmax"]["x"].as_u64().unwrap(), am.x);
    assert_eq!(r["argmax"]["n"].as_u64().unwrap(), am.n as u64);
    assert!(stdout.contains("out_cos_n max |error|"), "{stdout}");
    // a bad statistic: one line, exit 2, nothing written
    let bad = dir.path().join("b");
    let (code, _, stderr) = common::glint(&[
        "sweep",
        "--config",
        "q8",
        "--max-error-only",
        "--stat",
        "lobe",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--stat") && stderr.contains("allowed"),
        "{stderr}"
    );
    assert!(!bad.exists());
    // a negative threshold reaches glint's own check (not the argument parser's)
    let (code, _, stderr) = common::glint(&[
        "sweep",
        "--config",
        "q8",
        "--max-error-only",
        "--stop-above",
        "-1",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--stop-above") && stderr.contains("allowed"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!bad.exists());
    // beyond the automatic exhaustive limit without --exhaustive
    let (code, _, stderr) = common::glint(&[
        "sweep",
        "--config",
        "q24",
        "--max-error-only",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--exhaustive"), "{stderr}");
}
