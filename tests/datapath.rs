//! Properties of the built pipeline over presets and random configs.

use glint::datapath::{CoefSource, Config, Pipeline, PRESETS};
use glint::format::Round;
use glint::reference::{self, Model};
use proptest::prelude::*;

mod common;
use common::config;

fn nl_one(p: &Pipeline) -> Option<u64> {
    p.nl().map(|s| 1u64 << s.input_frac)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Every stage is monotone, so the output never increases when x decreases.
    #[test]
    fn monotone_in_x(cfg in config(12, false), n in 16u16..=1024, nl_frac in 0.0f64..=1.0) {
        let p = Pipeline::new(&cfg).unwrap();
        let nl = p.nl().map(|s| (nl_frac * (1u64 << s.input_frac) as f64) as u64);
        let mut prev = (0u128, 0u128);
        for x in 0..=(1u64 << p.f_in()) {
            let t = p.eval(x, n, nl).unwrap();
            prop_assert!(t.lobe >= prev.0 && t.out >= prev.1, "x={x:#x} n={n} {cfg:?}");
            prev = (t.lobe, t.out);
        }
    }

    /// x = 1 gives a lobe of exactly 1.0; m >= 1 gives exactly 0.
    #[test]
    fn one_and_zero_are_exact(cfg in config(48, false), n in 16u16..=1024, t in 0.0f64..=1.0) {
        let p = Pipeline::new(&cfg).unwrap();
        let one = 1u64 << p.f_in();
        prop_assert_eq!(p.eval(one, n, nl_one(&p)).unwrap().lobe, 1u128 << cfg.square[3].frac);
        // smallest d with n·d >= 16 exactly: d = ceil(16·2^F / n); any x at or below 1 − d
        let dmin = (16u128 << p.f_in()).div_ceil(n as u128);
        if dmin <= one as u128 {
            let x = ((one as u128 - dmin) as f64 * t) as u64;
            prop_assert_eq!(p.eval(x, n, nl_one(&p)).unwrap().lobe, 0);
        }
    }

    /// At n = 16 the base is x itself, and the lobe is x^16 within the analytic bound.
    #[test]
    fn n16_is_x_to_the_16th(cfg in config(48, false), xf in 0.0f64..=1.0) {
        let p = Pipeline::new(&cfg).unwrap();
        let x = (xf * (1u64 << p.f_in()) as f64) as u64;
        let t = p.eval(x, 16, nl_one(&p)).unwrap();
        let xv = x as f64 / (1u64 << p.f_in()) as f64;
        let lobe = p.lobe_format().to_f64(t.lobe as i128);
        let err = (lobe - xv.powi(16)).abs();
        prop_assert!(err <= p.lobe_error_bound() + 1e-15, "err {err} bound {}", p.lobe_error_bound());
    }

    /// Every lobe is within the analytic bound of f64 cs_16 at the same quantized input.
    #[test]
    fn lobe_within_bound(cfg in config(48, false), xf in 0.9f64..=1.0, n in 16u16..=1024) {
        let p = Pipeline::new(&cfg).unwrap();
        let x = (xf * (1u64 << p.f_in()) as f64) as u64;
        let t = p.eval(x, n, nl_one(&p)).unwrap();
        let xv = x as f64 / (1u64 << p.f_in()) as f64;
        let err = (p.lobe_format().to_f64(t.lobe as i128) - reference::cs16(xv, n as f64)).abs();
        prop_assert!(err <= p.lobe_error_bound() + 1e-13, "err {err} bound {}", p.lobe_error_bound());
    }
}

#[test]
fn presets_build_and_have_every_stage() {
    for name in PRESETS {
        let c = Config::preset(name).unwrap();
        let p = Pipeline::new(&c).unwrap();
        let names: Vec<_> = p.stages().iter().map(|s| s.kind.name()).collect();
        assert_eq!(
            names,
            ["sub", "mul", "clamp", "sq1", "sq2", "sq3", "sq4", "coef"]
        );
        let f: u32 = name[1..].parse().unwrap();
        assert!(p.stages().iter().all(|s| s.format.frac == f));
    }
}

#[test]
fn only_requested_stages_exist() {
    let mut c = Config::preset("q12").unwrap();
    c.model = Model::BlinnPhongModified;
    let p = Pipeline::new(&c).unwrap();
    assert!(p.nl().is_some() && p.coef().is_some());
    assert_eq!(p.stages().len(), 9);
    c.coef_mul = None;
    let p = Pipeline::new(&c).unwrap();
    assert!(p.coef().is_none());
    assert_eq!(p.stages().last().unwrap().kind.name(), "nl");
    // a tap per existing stage
    let t = p.eval(1000, 100, Some(4096)).unwrap();
    assert_eq!(t.taps.len(), 8);
}

#[test]
fn input_errors_are_one_line_and_name_the_input() {
    let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
    for (x, n, what) in [
        (257, 100, "x code"),
        (0, 15, "n = 15"),
        (0, 1025, "n = 1025"),
    ] {
        let e = p.eval(x, n, None).unwrap_err().to_string();
        assert!(
            e.contains(what) && e.contains("allowed") && !e.contains('\n'),
            "{e}"
        );
    }
    assert!(p.eval(0, 100, Some(1)).is_err());
}

#[test]
fn too_narrow_coefficient_is_refused() {
    let mut c = Config::preset("q16").unwrap();
    c.coef_mul.as_mut().unwrap().const_int = Some(4);
    let e = Pipeline::new(&c).unwrap_err().to_string();
    assert!(
        e.contains("const_int = 4") && e.contains("needs 8 integer bits"),
        "{e}"
    );
}

#[test]
fn config_json_roundtrips_and_rejects_unknown_keys() {
    let c = Config::preset("q16").unwrap();
    let text = serde_json::to_string_pretty(&c).unwrap();
    assert_eq!(Config::from_json(&text, "t").unwrap(), c);
    let bad = text.replacen("\"model\"", "\"modle\"", 1);
    let e = Config::from_json(&bad, "t.json").unwrap_err().to_string();
    assert!(
        e.contains("modle") && e.contains("line") && e.contains("column"),
        "{e}"
    );
    let bad = text.replacen("\"trunc\"", "\"nearest\"", 1);
    let e = Config::from_json(&bad, "t.json").unwrap_err().to_string();
    assert!(e.contains("nearest") && e.contains("half-even"), "{e}");
}

/// The exact product each rounding stage rounds, recomputed from the taps, and its dropped bits.
fn stage_product(
    p: &Pipeline,
    t: &glint::datapath::Trace,
    n: u16,
    nl: Option<u64>,
    k: usize,
) -> (u128, u32) {
    use glint::datapath::StageKind::*;
    let st = p.stages();
    let prev = if k > 0 { t.taps[k - 1].bits } else { 0 };
    let prev_frac = if k > 0 { st[k - 1].format.frac } else { 0 };
    match st[k].kind {
        Mul => (
            t.taps[0].bits * n as u128,
            p.f_in() + 4 - st[k].format.frac.min(p.f_in() + 4),
        ),
        Sq1 | Sq2 | Sq3 | Sq4 => (
            prev * prev,
            (2 * prev_frac).saturating_sub(st[k].format.frac),
        ),
        Nl => {
            let s = *p.nl().unwrap();
            (
                prev * nl.unwrap() as u128,
                (prev_frac + s.input_frac).saturating_sub(s.frac),
            )
        }
        Coef => {
            let c = p.coef().unwrap();
            (
                prev * c.coef.raw(n),
                (prev_frac + c.coef.format.frac).saturating_sub(c.out.frac),
            )
        }
        Sub | Clamp => (0, 0),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// Every case the tie constructor labels a tie is one (checked from the taps), and every
    /// stage whose dropped bits can meet a tie on the grid gets at least one.
    #[test]
    fn constructed_ties_are_ties(cfg in config(24, false)) {
        use glint::datapath::{HardClass, StageKind};
        let p = Pipeline::new(&cfg).unwrap();
        let hard = p.hard_cases();
        let stages = p.stages();
        for c in &hard {
            if let HardClass::Tie(kind) = c.class {
                let t = p.eval(c.x, c.n, c.nl).unwrap();
                let k = stages.iter().position(|s| s.kind == kind).unwrap();
                let (prod, s) = stage_product(&p, &t, c.n, c.nl, k);
                prop_assert!(s > 0 && prod & ((1u128 << s) - 1) == 1u128 << (s - 1),
                    "{kind:?} x={:#x} n={} not a tie", c.x, c.n);
            }
        }
        // mul ties exist whenever bits are dropped and n is odd (n = 17 is searched)
        if p.mul().s > 0 {
            prop_assert!(hard.iter().any(|c| c.class == HardClass::Tie(StageKind::Mul)));
        }
    }
}

#[test]
fn hard_cases_cover_corners_and_clamp_edges() {
    use glint::datapath::HardClass;
    for name in PRESETS {
        let p = Pipeline::new(&Config::preset(name).unwrap()).unwrap();
        let h = p.hard_cases();
        let one = 1u64 << p.f_in();
        for n in [16u16, 17, 1023, 1024] {
            for x in [0, 1, one - 1, one] {
                assert!(h
                    .iter()
                    .any(|c| c.x == x && c.n == n && c.class == HardClass::Corner));
            }
        }
        // clamp edges: for each n, one lit code whose predecessor is dark
        for c in h.iter().filter(|c| c.class == HardClass::ClampEdge) {
            let lobe_here = p.eval(c.x, c.n, None).unwrap().taps[2].bits;
            let other = if lobe_here > 0 { c.x - 1 } else { c.x + 1 };
            let lobe_other = p.eval(other, c.n, None).unwrap().taps[2].bits;
            assert!(
                (lobe_here > 0) != (lobe_other > 0),
                "{name} x={:#x} n={}",
                c.x,
                c.n
            );
        }
    }
}

#[test]
fn safe_coefficient_builds_at_every_width() {
    // wider than the exact grid sums: the constants come from the analytic bound
    // (tests/stability.rs checks their reflectance)
    for f in [17, 24, 48] {
        let c = Config::uniform("s", f, Round::Trunc, Model::Phong, CoefSource::Safe);
        let p = Pipeline::new(&c).unwrap();
        assert!(p.coef().unwrap().coef.raw(1024) > 0);
    }
}
