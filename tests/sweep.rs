//! Sweeps: measured ≤ bound, metrics against a brute-force recomputation, shards merged ==
//! unsharded, and the `safe` coefficient never gains energy.

use glint::datapath::{coef_f64, energy_weight, CoefSource, Config, Pipeline, StageSpec};
use glint::datapath::{N_MAX, N_MIN};
use glint::format::Round;
use glint::reference::{self, Model};
use glint::sweep::{self, Acc, CosPow, Mode, Shard, SkipPlan, Spec};

mod common;
use common::coarse;

fn lcg(s: &mut u64) -> u64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *s >> 33
}

fn spec(n_lo: u16, n_hi: u16, mode: Mode) -> Spec {
    Spec {
        n_lo,
        n_hi,
        mode: Some(mode),
        ..Spec::default()
    }
}

/// A config with independently chosen widths and roundings per stage.
fn random_config(s: &mut u64, max_w: u64) -> Config {
    let mut w = || 4 + (lcg(s) % (max_w - 3)) as u32;
    let f_in = w();
    let mul = w();
    let sq: Vec<u32> = (0..4).map(|_| w()).collect();
    let mut c = Config::uniform("r", f_in, Round::Trunc, Model::Phong, CoefSource::Paper);
    let mut r = || Round::ALL[(lcg(s) % 5) as usize];
    c.mul = StageSpec::new(mul, r());
    for (k, st) in c.square.iter_mut().enumerate() {
        *st = StageSpec::new(sq[k], r());
    }
    c.coef_mul = None;
    c
}

#[test]
fn measured_max_is_within_the_bound_for_many_configs() {
    let mut s = 7u64;
    let mut checked = 0;
    for i in 0..60 {
        let (c, sp) = if i < 45 {
            (
                random_config(&mut s, 9),
                spec(N_MIN, N_MAX, Mode::Exhaustive),
            )
        } else {
            let c = random_config(&mut s, 20);
            let sp = spec(
                N_MIN,
                N_MAX,
                Mode::Sampled {
                    samples: 20_000,
                    seed: i,
                },
            );
            (c, sp)
        };
        let p = Pipeline::new(&c).unwrap();
        let r = sweep::run_config(&c, &sp, Shard::ALL, &|_| {}).unwrap();
        let measured = r.acc.lobe_cs16.max_lsb / (p.lobe_format().frac as f64).exp2();
        let bound = p.lobe_error_bound();
        assert!(
            measured <= bound * (1.0 + 1e-12),
            "{:?}: measured {measured} > bound {bound}",
            c
        );
        // the bound is not vacuous: it is within 64× of what is measured
        assert!(
            bound <= 64.0 * measured.max(1e-300),
            "{c:?}: {bound} vs {measured}"
        );
        checked += 1;
    }
    assert_eq!(checked, 60);
}

#[test]
fn metrics_match_a_brute_force_recomputation() {
    let c = Config::uniform("b", 8, Round::HalfEven, Model::Phong, CoefSource::Paper);
    let p = Pipeline::new(&c).unwrap();
    let (n_lo, n_hi) = (16u16, 300u16);
    let r =
        sweep::run_config(&c, &spec(n_lo, n_hi, Mode::Exhaustive), Shard::ALL, &|_| {}).unwrap();
    let (mut max, mut arg, mut faithful, mut exact, mut count, mut sum, mut dec) =
        (0f64, (0u16, 0u64), 0u64, 0u64, 0u64, 0f64, 0u64);
    let mut out_max = 0f64;
    for n in n_lo..=n_hi {
        let mut prev = None;
        for x in 0..=256u64 {
            let t = p.eval(x, n, None).unwrap();
            let xf = x as f64 / 256.0;
            let cs = (1.0 - n as f64 / 16.0 * (1.0 - xf)).max(0.0).powi(16);
            let e = t.lobe as f64 - cs * 256.0;
            if e.abs() > max {
                max = e.abs();
                arg = (n, x);
            }
            faithful += (e.abs() < 1.0) as u64;
            exact += (e.abs() <= 0.5) as u64;
            count += 1;
            sum += e;
            if let Some(pv) = prev {
                dec += (t.lobe < pv) as u64;
            }
            prev = Some(t.lobe);
            // output: paper coefficient (a·n)/(2π) with a = 1.063
            let coef = 1.063 * n as f64 / (2.0 * std::f64::consts::PI);
            out_max = out_max.max((t.out as f64 - coef * cs * 256.0).abs());
        }
    }
    let a = &r.acc;
    assert_eq!(a.lobe_cs16.count, count);
    assert!(
        (a.lobe_cs16.max_lsb - max).abs() < 1e-9,
        "{} vs {max}",
        a.lobe_cs16.max_lsb
    );
    let am = a.lobe_cs16.argmax.unwrap();
    assert_eq!((am.n, am.x), arg);
    assert_eq!(a.lobe_cs16.faithful, faithful);
    assert_eq!(a.lobe_cs16.exact, exact);
    assert!((a.lobe_cs16.mean_lsb() - sum / count as f64).abs() < 1e-6);
    assert_eq!(a.lobe_decreases, dec);
    assert!((a.out_cs16.max_lsb - out_max).abs() < 1e-6 * out_max.max(1.0));
    // cos^n: the lobe vs x^n
    let mut cmax = 0f64;
    for n in n_lo..=n_hi {
        for x in 0..=256u64 {
            let l = p.eval(x, n, None).unwrap().lobe as f64;
            cmax = cmax.max((l - (x as f64 / 256.0).powi(n as i32) * 256.0).abs());
        }
    }
    assert!(
        (a.lobe_cos_n.max_lsb - cmax).abs() < 1e-6,
        "{} vs {cmax}",
        a.lobe_cos_n.max_lsb
    );
}

fn family() -> (Vec<Config>, Spec) {
    let mut cfgs = sweep::expand(
        &Config::preset("q8").unwrap(),
        Some(&[8, 10]),
        Some(&[Round::Trunc, Round::HalfEven]),
    );
    let mut m = Config::uniform(
        "mod",
        9,
        Round::HalfUp,
        Model::PhongModified,
        CoefSource::Exact,
    );
    m.square[2].frac = 11;
    cfgs.push(m);
    (cfgs, spec(N_MIN, N_MAX, Mode::Exhaustive))
}

#[test]
fn four_shards_merged_equal_the_unsharded_sweep() {
    for (cfgs, sp) in [
        family(),
        (
            vec![Config::uniform(
                "s",
                18,
                Round::HalfEven,
                Model::BlinnPhong,
                CoefSource::Paper,
            )],
            spec(
                N_MIN,
                N_MAX,
                Mode::Sampled {
                    samples: 30_000,
                    seed: 9,
                },
            ),
        ),
    ] {
        let whole = sweep::run(&cfgs, &sp, Shard::ALL, &|_| {}).unwrap();
        let shards: Vec<_> = (0..4)
            .map(|k| sweep::run(&cfgs, &sp, Shard { k, of: 4 }, &|_| {}).unwrap())
            .collect();
        // a partial shard really is partial
        assert!(shards[1].configs[0].acc.lobe_cs16.count < whole.configs[0].acc.lobe_cs16.count);
        let merged = sweep::merge(&shards).unwrap();
        assert_eq!(merged, whole);
        for (m, w) in merged.configs.iter().zip(&whole.configs) {
            assert_eq!(m.exact_checked, w.exact_checked, "{}", m.config.name);
        }
        let a = serde_json::to_string(&glint::report::build(&merged, false).unwrap()).unwrap();
        let b = serde_json::to_string(&glint::report::build(&whole, false).unwrap()).unwrap();
        assert_eq!(a, b);
        // each shard's chunks are one range, and so are the merged ones
        let total = whole.configs[0].total_chunks;
        for (k, s) in shards.iter().enumerate() {
            let r = Shard { k: k as u32, of: 4 }.range(total as usize);
            assert!(s.configs[0].acc.chunks.is(r.start as u32..r.end as u32));
        }
        assert!(merged.configs[0].acc.chunks.is(0..total));
        // missing or duplicated shards are refused, naming the chunks
        let q = |k: u32| (k * total / 4, (k + 1) * total / 4);
        let err = sweep::merge(&[&shards[..1], &shards[2..]].concat())
            .unwrap_err()
            .to_string();
        let (a, b) = q(1);
        assert!(
            err.contains(&format!("chunks {a}..{b} are missing")),
            "{err}"
        );
        assert!(sweep::merge(&shards[..3]).is_err());
        let dup = vec![
            shards[0].clone(),
            shards[0].clone(),
            shards[2].clone(),
            shards[3].clone(),
        ];
        let err = sweep::merge(&dup).unwrap_err().to_string();
        let (a, b) = q(0);
        assert!(
            err.contains(&format!("shard 0 of 4 repeats chunks {a}..{b}")),
            "{err}"
        );
        // a state written when chunks were listed one by one reads as the same state
        let mut old = serde_json::to_value(&merged).unwrap();
        for c in old["configs"].as_array_mut().unwrap() {
            let n = c["total_chunks"].as_u64().unwrap();
            c["acc"]["chunks"] = (0..n).collect::<Vec<u64>>().into();
        }
        let back: sweep::State = serde_json::from_value(old).unwrap();
        assert_eq!(back, merged);
    }
}

/// A shard whose codes are all skipped (unlit at every n) does not redo its range without
/// skipping: it leaves its maxima open (uncertain, not certified on its own), and the merge
/// settles them, bit-identical to the unsharded run.
#[test]
fn shards_of_skipped_codes_leave_their_maxima_open_for_the_merge() {
    for name in ["q16", "q16-half-even"] {
        let cfgs = vec![Config::preset(name).unwrap()];
        let sp = spec(1000, N_MAX, Mode::Exhaustive);
        let whole = sweep::run(&cfgs, &sp, Shard::ALL, &|_| {}).unwrap();
        assert!(whole.configs[0].exact_checked.max_argmax, "{name}");
        let shards: Vec<_> = (0..16)
            .map(|k| sweep::run(&cfgs, &sp, Shard { k, of: 16 }, &|_| {}).unwrap())
            .collect();
        let first = &shards[0].configs[0];
        assert!(!first.paths.reran_unskipped, "{name}");
        assert!(!first.exact_checked.max_argmax, "{name}");
        assert!(
            first.exact_checked.uncertain.iter().all(|&u| u > 0.0),
            "{name}: {:?}",
            first.exact_checked.uncertain
        );
        assert_eq!(first.acc.lobe_cs16.max_lsb, 0.0, "{name}");
        assert!(shards.iter().all(|s| !s.configs[0].paths.reran_unskipped));
        let merged = sweep::merge(&shards).unwrap();
        assert_eq!(merged, whole, "{name}");
        // the merge settled the open maxima (`==` on a run ignores exact_checked)
        let (m, w) = (
            &merged.configs[0].exact_checked,
            &whole.configs[0].exact_checked,
        );
        assert_eq!(m, w, "{name}");
        assert!(m.max_argmax && m.uncertain == [0.0; 4], "{name}: {m:?}");
    }
}

#[test]
fn safe_coefficient_never_gains_energy() {
    let sp = spec(N_MIN, N_MAX, Mode::Exhaustive);
    for (w, r, m) in [
        (8, Round::HalfEven, Model::Phong),
        (10, Round::Ceil, Model::BlinnPhong),
        (11, Round::Trunc, Model::PhongModified),
        (12, Round::HalfUp, Model::BlinnPhongModified),
        (12, Round::HalfEven, Model::BlinnPhongHeightfield),
    ] {
        let c = Config::uniform("safe", w, r, m, CoefSource::Safe);
        let st = sweep::run(std::slice::from_ref(&c), &sp, Shard::ALL, &|_| {}).unwrap();
        let rep = glint::report::build(&st, false).unwrap();
        let cr = &rep.configs[0];
        let max = cr.max_albedo.unwrap();
        assert!(max <= 1.0, "{w} {r} {m}: safe albedo {max}");
        assert_eq!(cr.albedo_over_1, 0);
        assert_eq!(cr.albedo.len(), 1009);
        // and close to 1 where the format allows (the exponent with the best fit)
        assert!(max > 0.9, "{w} {r} {m}: safe albedo only {max}");
        // the paper's coefficient does gain energy at these widths for Phong (sanity check
        // that the albedo measure can exceed 1)
        if m == Model::Phong {
            let pc = Config::uniform("p", w, r, m, CoefSource::Paper);
            let st = sweep::run(&[pc], &sp, Shard::ALL, &|_| {}).unwrap();
            let pr = glint::report::build(&st, false).unwrap();
            assert!(pr.configs[0].max_albedo.unwrap() > 1.0);
        }
    }
}

#[test]
fn albedo_of_the_exact_coefficient_is_near_one_at_16_bits() {
    // independent of the sweep: integrate the quantized output over the grid here
    let c = Config::uniform("e", 16, Round::HalfEven, Model::Phong, CoefSource::Exact);
    let p = Pipeline::new(&c).unwrap();
    for n in [N_MIN, 100, N_MAX] {
        let mut s = 0.0;
        for x in 0..=65536u64 {
            let cell = if x == 0 || x == 65536 { 0.5 } else { 1.0 } / 65536.0;
            s += p.eval(x, n, None).unwrap().out as f64 / 65536.0 * cell;
        }
        let r = 2.0 * std::f64::consts::PI * s;
        assert!((r - p.albedo(n)).abs() < 1e-9, "{r} vs {}", p.albedo(n));
        assert!((r - 1.0).abs() < 0.01, "n = {n}: {r}");
    }
}

#[path = "sweep/brute.rs"]
mod brute;

/// `sweep::time_chunks` runs the first chunks of the sweep's own visiting order: asked for
/// every chunk it runs each exactly once (all the grid's samples), and asked for fewer it runs
/// that many, spread over the list.
#[test]
fn time_chunks_runs_the_sweeps_own_chunks() {
    let cfg = Config::preset("q16").unwrap();
    let spec = Spec {
        n_lo: 16,
        n_hi: 300,
        mode: Some(Mode::Exhaustive),
        ..Spec::default()
    };
    let total = sweep::chunk_count(std::slice::from_ref(&cfg), &spec, Shard::ALL).unwrap();
    let all = sweep::time_chunks(&cfg, &spec, total).unwrap();
    assert_eq!((all.chunks, all.total), (total, total));
    assert_eq!(all.samples, ((1u64 << 16) + 1) * 285);
    let some = sweep::time_chunks(&cfg, &spec, total / 2).unwrap();
    assert_eq!(some.chunks, total / 2);
    assert!(
        some.samples < all.samples && some.samples * 3 > all.samples,
        "{some:?}"
    );
    assert_eq!(
        sweep::time_chunks(&cfg, &spec, 10 * total).unwrap().chunks,
        total
    );
}
