//! Truncated squarers (`docs/datapath.md`, "Truncated squarers"): the model's `tsquare` equals
//! an exact-integer definition written here bit by bit from the doc's formula (exhaustively for
//! small P, by proptest for large P); `Pipeline::eval` chains it; every kernel entry point on
//! every ISA is bit-identical to `Pipeline::eval` on truncated configs; the analytic bound stays
//! above the exhaustively measured error; the config keys parse, range-check and round-trip.

use glint::datapath::{stage, Compensation, Config, Pipeline, StageSpec};
use glint::format::Round;
use glint::kernel::{Isa, Kernel};
use glint::reference::cs16;
use proptest::prelude::*;

mod common;

/// Round the non-negative `v` with `from` fraction bits to `to` (written from the contract's
/// rounding definitions, not the crate's).
fn round_def(v: u128, from: u32, to: u32, mode: Round) -> u128 {
    if to >= from {
        return v << (to - from);
    }
    let s = from - to;
    let (q, r, half) = (v >> s, v & ((1u128 << s) - 1), 1u128 << (s - 1));
    q + match mode {
        Round::Trunc => 0,
        Round::Ceil => (r > 0) as u128,
        Round::HalfUp => (r >= half) as u128,
        Round::HalfDown => (r > half) as u128,
        Round::HalfEven => (r > half || (r == half && q & 1 == 1)) as u128,
    }
}

/// `T_t(a)`: every bit of the folded matrix of weight ≥ 2^t, one at a time.
fn t_def(a: u128, p: u32, t: u32) -> u128 {
    let bit = |i: u32| (a >> i) & 1;
    let mut v = 0u128;
    for i in 0..p {
        if 2 * i >= t {
            v += bit(i) << (2 * i);
        }
        for j in i + 1..p {
            if i + j + 1 >= t {
                v += (bit(i) & bit(j)) << (i + j + 1);
            }
        }
    }
    v
}

/// The `"mean"` compensation from the doc's formula.
fn mean_def(p: u32, t: u32) -> u128 {
    let mut e4 = 0u128;
    for i in 0..p {
        if 2 * i < t {
            e4 += 1u128 << (2 * i + 1);
        }
        for j in i + 1..p {
            if i + j + 1 < t {
                e4 += 1u128 << (i + j + 1);
            }
        }
    }
    let c = (1u128 << t) * ((e4 + (1u128 << (t + 1))) / (1u128 << (t + 2)));
    c.min((1u128 << (p + 1)) - 1)
}

/// `tsquare` from the doc.
fn tsquare_def(a: u128, p: u32, f: u32, t: u32, c: u128, mode: Round) -> u128 {
    if a == 1u128 << p {
        1u128 << f
    } else {
        round_def(t_def(a, p, t) + c, 2 * p, f, mode)
    }
}

#[test]
fn t_zero_is_the_square_and_every_bit_counts() {
    for p in 1..=10u32 {
        for a in 0..=(1u128 << p) - 1 {
            assert_eq!(t_def(a, p, 0), a * a, "the fold is the square");
        }
    }
}

#[test]
fn tsquare_equals_the_definition_exhaustively_for_small_p() {
    let mut checked = 0u64;
    for p in 4..=8u32 {
        for f in 4..=2 * p {
            for t in 0..=2 * p - f {
                let mean = mean_def(p, t);
                assert_eq!(stage::mean_compensation(p, t), mean, "p {p} t {t}");
                let cmax = (1u128 << (p + 1)) - 1;
                for c in [0, mean, 1, cmax, cmax / 3] {
                    for mode in Round::ALL {
                        for a in 0..=1u128 << p {
                            let want = tsquare_def(a, p, f, t, c, mode);
                            let got = stage::tsquare(a, p, f, t, c, mode);
                            assert_eq!(got, want, "a {a} p {p} f {f} t {t} c {c} {mode:?}");
                            assert!(got <= 1u128 << f, "never above 1.0");
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 800_000, "{checked}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn tsquare_equals_the_definition_for_large_p(
        p in 20u32..=48, fsel in 0u32..1000, tsel in 0u32..1000, a in any::<u64>(),
        csel in 0u32..4, craw in any::<u64>(), mode in common::round(),
    ) {
        let f = 4 + fsel % (p.min(48) - 3);
        let t = tsel % (2 * p - f + 1);
        let a = (a as u128) % ((1u128 << p) + 1);
        let cmax = (1u128 << (p + 1)) - 1;
        let c = match csel {
            0 => 0,
            1 => mean_def(p, t),
            2 => cmax,
            _ => craw as u128 % (cmax + 1),
        };
        prop_assert_eq!(stage::mean_compensation(p, t), mean_def(p, t));
        prop_assert_eq!(stage::tsquare(a, p, f, t, c, mode), tsquare_def(a, p, f, t, c, mode));
    }
}

/// A config with truncated squarers: sq1..sq4 truncated by `t[k]` (capped at the stage's
/// limit) with compensation `comp[k]`.
fn truncated(mut c: Config, t: [u32; 4], comp: [Compensation; 4]) -> Config {
    let mut p = c.mul.frac;
    for (k, s) in c.square.iter_mut().enumerate() {
        let tmax = (2 * p).saturating_sub(s.frac);
        s.truncate = Some(t[k] % (tmax + 1));
        s.compensation = Some(match comp[k] {
            Compensation::Const(v) => Compensation::Const(v % (1u128 << (p + 1))),
            other => other,
        });
        p = s.frac;
    }
    c
}

fn compensation() -> impl Strategy<Value = Compensation> {
    prop_oneof![
        Just(Compensation::None),
        Just(Compensation::Mean),
        any::<u64>().prop_map(|v| Compensation::Const(v as u128)),
    ]
}

/// The lobe chain from the definitions: sub, mul, clamp and four `tsquare_def`.
fn lobe_def(c: &Config, x: u64, n: u32) -> u128 {
    let f_in = c.input.frac;
    let d = (1u128 << f_in) - x as u128;
    let m = round_def(d * n as u128, f_in + 4, c.mul.frac, c.mul.round);
    let one = 1u128 << c.mul.frac;
    let mut s = one.saturating_sub(m);
    let mut p = c.mul.frac;
    for sq in &c.square {
        let t = sq.truncate();
        let cc = match sq.compensation.unwrap_or(Compensation::Mean) {
            Compensation::None => 0,
            Compensation::Mean => mean_def(p, t),
            Compensation::Const(v) => v,
        };
        s = tsquare_def(s, p, sq.frac, t, cc, sq.round);
        p = sq.frac;
    }
    s
}

#[test]
fn pipeline_eval_chains_the_definition_exhaustively() {
    let base = Config::preset("q8").unwrap();
    for (t, comp) in [
        ([4, 6, 8, 8], Compensation::Mean),
        ([8, 8, 8, 8], Compensation::None),
        ([2, 5, 7, 3], Compensation::Const(77)),
    ] {
        for round in Round::ALL {
            let mut c = base.clone();
            c.mul.round = round;
            for s in c.square.iter_mut() {
                s.round = round;
            }
            let c = truncated(c, t, [comp; 4]);
            let p = Pipeline::new(&c).unwrap();
            for n in [16, 17, 100, 511, 1024] {
                for x in 0..=256u64 {
                    assert_eq!(
                        p.eval(x, n, None).unwrap().lobe,
                        lobe_def(&c, x, n.into()),
                        "{c:?}"
                    );
                }
            }
        }
    }
}

/// Every kernel entry point on every available ISA equals `Pipeline::eval`.
fn kernels_match(c: &Config, seed: u64) -> std::result::Result<(), TestCaseError> {
    let p = Pipeline::new(c).unwrap();
    let one = 1u64 << p.f_in();
    let nl_one = p.nl().map_or(1, |s| 1u64 << s.input_frac);
    let mut s = seed | 1;
    let mut rnd = |m: u64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s % m
    };
    let len = 300;
    let mut x: Vec<u64> = (0..len).map(|_| rnd(one + 1)).collect();
    x[..4].copy_from_slice(&[0, 1, one - 1, one]);
    let n: Vec<u16> = (0..len).map(|_| 16 + rnd(1009) as u16).collect();
    let nl: Vec<u64> = (0..len).map(|_| rnd(nl_one + 1)).collect();
    let nlo = p.nl().map(|_| nl.as_slice());
    let want: Vec<(u128, u128)> = (0..len)
        .map(|i| {
            let t = p.eval(x[i], n[i], nlo.map(|v| v[i])).unwrap();
            (t.lobe, t.out)
        })
        .collect();
    for isa in [Isa::Scalar, Isa::Avx2, Isa::Avx512] {
        let Some(k) = Kernel::with_isa(&p, isa) else {
            continue;
        };
        let mut lobe = vec![0u64; len];
        k.lobe(&x, &n, &mut lobe);
        let mut out = vec![0u64; len];
        let mut lobe2 = vec![0u64; len];
        k.eval(&x, &n, nlo, &mut lobe2, &mut out);
        for i in 0..len {
            prop_assert_eq!(lobe[i] as u128, want[i].0, "lobe {:?} i {}", isa, i);
            prop_assert_eq!(
                (lobe2[i] as u128, out[i] as u128),
                want[i],
                "eval {:?}",
                isa
            );
        }
        let x32: Vec<u32> = x.iter().map(|&v| v as u32).collect();
        let nl32: Vec<u32> = nl.iter().map(|&v| v as u32).collect();
        if k.lobe_is_narrow() {
            let mut l32 = vec![0u32; len];
            k.lobe_u32(&x32, &n, &mut l32);
            for i in 0..len {
                prop_assert_eq!(l32[i] as u128, want[i].0, "lobe_u32 {:?}", isa);
            }
        }
        if k.eval_fits_u32() {
            let (mut l32, mut o32) = (vec![0u32; len], vec![0u32; len]);
            let nl32o = p.nl().map(|_| nl32.as_slice());
            k.eval_u32(&x32, &n, nl32o, &mut l32, &mut o32);
            for i in 0..len {
                prop_assert_eq!(
                    (l32[i] as u128, o32[i] as u128),
                    want[i],
                    "eval_u32 {:?}",
                    isa
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn narrow_kernels_equal_eval_on_truncated_configs(
        c in common::config(31, true), t in [0u32..64, 0u32..64, 0u32..64, 0u32..64],
        comp in [compensation(), compensation(), compensation(), compensation()],
        seed in any::<u64>(),
    ) {
        kernels_match(&truncated(c, t, comp), seed)?;
    }

    #[test]
    fn wide_kernels_equal_eval_on_truncated_configs(
        c in common::config(48, true), t in [0u32..96, 0u32..96, 0u32..96, 0u32..96],
        comp in [compensation(), compensation(), compensation(), compensation()],
        seed in any::<u64>(),
    ) {
        kernels_match(&truncated(c, t, comp), seed)?;
    }
}

#[test]
fn the_bound_covers_the_exhaustive_error_of_truncated_configs() {
    type Case = (u32, [u32; 4], [u32; 4], Compensation, Round);
    let cases: [Case; 5] = [
        (
            12,
            [12; 4],
            [10, 10, 10, 10],
            Compensation::Mean,
            Round::HalfEven,
        ),
        (
            12,
            [14, 13, 12, 12],
            [12, 12, 12, 12],
            Compensation::None,
            Round::Trunc,
        ),
        (
            10,
            [12, 12, 11, 10],
            [14, 13, 12, 10],
            Compensation::Mean,
            Round::HalfUp,
        ),
        (12, [12; 4], [12; 4], Compensation::Const(0), Round::Ceil),
        (
            12,
            [16, 14, 12, 12],
            [16, 16, 16, 16],
            Compensation::Mean,
            Round::Trunc,
        ),
    ];
    for (f_in, fr, t, comp, round) in cases {
        let mut c = Config::uniform(
            "t",
            f_in,
            round,
            glint::reference::Model::Phong,
            Default::default(),
        );
        c.coef_mul = None;
        c.mul = StageSpec::new(fr[0], round);
        for k in 0..4 {
            c.square[k] = StageSpec::new(fr[k.min(3)], round);
        }
        let c = truncated(c, t, [comp; 4]);
        let p = Pipeline::new(&c).unwrap();
        let bound = p.lobe_error_bound();
        let k = Kernel::new(&p);
        let one = 1u64 << f_in;
        let x: Vec<u64> = (0..=one).collect();
        let scale = (-(p.sq()[3].to as f64)).exp2();
        let mut worst = 0f64;
        for n in 16..=1024u32 {
            let nv = vec![n as u16; x.len()];
            let mut lobe = vec![0u64; x.len()];
            k.lobe(&x, &nv, &mut lobe);
            for (i, &l) in lobe.iter().enumerate() {
                let e = (l as f64 * scale - cs16(i as f64 / one as f64, n as f64)).abs();
                worst = worst.max(e);
            }
        }
        assert!(p.sqt().iter().any(|t| t.t > 0), "{c:?}");
        assert!(
            worst <= bound * (1.0 + 1e-12) + 1e-15,
            "{c:?}: measured {worst} > bound {bound}"
        );
        assert!(worst > 0.0);
    }
}

#[test]
fn config_keys_parse_check_and_round_trip() {
    let text = r#"{"name": "t", "model": "phong", "input": {"frac": 16}, "mul": {"frac": 16},
  "square": [{"frac": 14, "round": "trunc", "truncate": 6, "compensation": "mean"},
             {"frac": 14, "truncate": 10, "compensation": 5}, {"frac": 14},
             {"frac": 12, "round": "half-even", "compensation": "none"}]}"#;
    let c = Config::from_json(text, "inline").unwrap();
    assert_eq!(c.square[0].truncate, Some(6));
    assert_eq!(c.square[1].compensation, Some(Compensation::Const(5)));
    assert_eq!(c.square[2].truncate, None);
    let json = serde_json::to_string(&c).unwrap();
    assert_eq!(Config::from_json(&json, "again").unwrap(), c);
    // configs without the keys serialize without them
    let q = Config::preset("q16").unwrap();
    let s = serde_json::to_string(&q).unwrap();
    assert!(
        !s.contains("truncate") && !s.contains("compensation"),
        "{s}"
    );
    let p = Pipeline::new(&c).unwrap();
    assert_eq!(
        (p.sqt()[0].t, p.sqt()[0].c),
        (6, stage::mean_compensation(16, 6))
    );
    assert_eq!((p.sqt()[1].t, p.sqt()[1].c), (10, 5));
    assert!(p.sqt()[2].is_exact() && p.sqt()[3].is_exact());

    let bad = |text: &str, want: &str| {
        let e = Config::from_json(text, "inline").unwrap_err().to_string();
        assert!(
            e.contains(want) && e.contains("line ") && !e.contains('\n'),
            "{e}"
        );
    };
    let head = r#"{"name": "t", "model": "phong", "input": {"frac": 16}, "mul": {"frac": 16},
"square": [{"frac": 14}, {"frac": 14}, "#;
    // 2·14 − 14 = 14 columns at most at sq3
    bad(
        &format!("{head}{{\"frac\": 14, \"truncate\": 15}}, {{\"frac\": 12}}]}}"),
        "square[2].truncate: 15 is out of range (allowed 0..=14",
    );
    bad(
        &format!("{head}{{\"frac\": 14, \"compensation\": 32768}}, {{\"frac\": 12}}]}}"),
        "square[2].compensation: 32768 is out of range (allowed 0..=32767",
    );
    bad(
        &format!("{head}{{\"frac\": 14, \"compensation\": \"avg\"}}, {{\"frac\": 12}}]}}"),
        "unknown compensation 'avg'",
    );
    bad(
        &format!("{head}{{\"frac\": 14, \"truncate\": 200}}, {{\"frac\": 12}}]}}"),
        "truncation 200 is out of range",
    );
    bad(
        r#"{"name": "t", "model": "phong", "input": {"frac": 16},
"mul": {"frac": 16, "truncate": 2}, "square": [{"frac": 14}, {"frac": 14}, {"frac": 14}, {"frac": 12}]}"#,
        "mul.truncate: only the squarings",
    );
    // the line and column point at the key
    let e = Config::from_json(
        &format!("{head}\n{{\"frac\": 14, \"truncate\": 15}}, {{\"frac\": 12}}]}}"),
        "inline",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("at line 3 column 14"), "{e}");
}

#[test]
fn manifest_params_carry_the_truncation_only_when_used() {
    let plain = Pipeline::new(&Config::preset("q12").unwrap()).unwrap();
    let layout = glint::vectors::Layout::new(&plain, false);
    let m = glint::vectors::rtl_params(&plain, &layout, None);
    assert!(!m
        .keys()
        .any(|k| k.starts_with("TRUNC_") || k.starts_with("COMP_")));
    let c = truncated(
        Config::preset("q12").unwrap(),
        [6, 0, 4, 2],
        [
            Compensation::Mean,
            Compensation::None,
            Compensation::Const(9),
            Compensation::None,
        ],
    );
    let p = Pipeline::new(&c).unwrap();
    let layout = glint::vectors::Layout::new(&p, false);
    let m = glint::vectors::rtl_params(&p, &layout, None);
    assert_eq!(m["TRUNC_SQ1"], "6");
    assert_eq!(m["COMP_SQ1"], mean_def(12, 6).to_string());
    assert_eq!(m["TRUNC_SQ2"], "0");
    assert_eq!(m["COMP_SQ2"], "0");
    assert_eq!(
        (m["TRUNC_SQ3"].as_str(), m["COMP_SQ3"].as_str()),
        ("4", "9")
    );
}
