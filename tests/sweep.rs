//! Sweeps: measured ≤ bound, metrics against a brute-force recomputation, shards merged ==
//! unsharded, and the `safe` coefficient never gains energy.

use glint::datapath::{CoefSource, Config, Pipeline, StageSpec};
use glint::format::Round;
use glint::reference::Model;
use glint::sweep::{self, Mode, Shard, Spec};

fn lcg(s: &mut u64) -> u64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *s >> 33
}

fn spec(n_lo: u32, n_hi: u32, mode: Mode) -> Spec {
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
    c.mul = StageSpec {
        frac: mul,
        round: r(),
    };
    for (k, st) in c.square.iter_mut().enumerate() {
        *st = StageSpec {
            frac: sq[k],
            round: r(),
        };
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
            (random_config(&mut s, 9), spec(16, 1024, Mode::Exhaustive))
        } else {
            let c = random_config(&mut s, 20);
            let sp = spec(
                16,
                1024,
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
    let (n_lo, n_hi) = (16u32, 300u32);
    let r =
        sweep::run_config(&c, &spec(n_lo, n_hi, Mode::Exhaustive), Shard::ALL, &|_| {}).unwrap();
    let (mut max, mut arg, mut faithful, mut exact, mut count, mut sum, mut dec) =
        (0f64, (0u32, 0u64), 0u64, 0u64, 0u64, 0f64, 0u64);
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
    assert_eq!((am.n as u32, am.x), arg);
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
    (cfgs, spec(16, 1024, Mode::Exhaustive))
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
                16,
                1024,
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
        let a = serde_json::to_string(&glint::report::build(&merged, false).unwrap()).unwrap();
        let b = serde_json::to_string(&glint::report::build(&whole, false).unwrap()).unwrap();
        assert_eq!(a, b);
        // missing or duplicated shards are refused
        assert!(sweep::merge(&shards[..3]).is_err());
        let dup = vec![
            shards[0].clone(),
            shards[0].clone(),
            shards[2].clone(),
            shards[3].clone(),
        ];
        assert!(sweep::merge(&dup).is_err());
    }
}

#[test]
fn safe_coefficient_never_gains_energy() {
    let sp = spec(16, 1024, Mode::Exhaustive);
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
    for n in [16u32, 100, 1024] {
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

/// Every accumulator of an exhaustive sweep of `c` over `n_lo..=n_hi`, by a brute-force loop
/// over `Pipeline::eval` with the sweep's definitions (the same f64 cs_16 and cos^n, one
/// `Stats::add` per sample).
fn brute_force_acc(c: &Config, n_lo: u32, n_hi: u32) -> sweep::Acc {
    use glint::datapath::{coef_f64, energy_weight, N_MIN};
    use glint::sweep::{Acc, N_GROUP};
    let p = Pipeline::new(c).unwrap();
    let one = 1u64 << p.f_in;
    let nl = p.nl.as_ref().map(|s| 1u64 << s.input_frac);
    let (ls, os) = (
        (p.lobe_format().frac as f64).exp2(),
        (p.out_format().frac as f64).exp2(),
    );
    let mut want = Acc::default();
    let xs: Vec<f64> = (0..=one).map(|x| x as f64 / one as f64).collect();
    let mut cpow = vec![0f64; xs.len()];
    for n in n_lo..=n_hi {
        if (n - n_lo).is_multiple_of(N_GROUP) {
            for (c, &x) in cpow.iter_mut().zip(&xs) {
                *c = if x > 0.0 {
                    (n as f64 * x.ln()).exp()
                } else {
                    0.0
                };
            }
        }
        let coef = if p.coef.is_some() {
            coef_f64(c.coef, c.model, n as f64)
        } else {
            1.0
        };
        let mut prev: Option<(u128, u128)> = None;
        for x in 0..=one {
            let t = p.eval(x, n, nl).unwrap();
            let xf = xs[x as usize];
            let b = (1.0 - n as f64 / 16.0 * (1.0 - xf)).max(0.0);
            let mut s = b;
            for _ in 0..4 {
                s *= s;
            }
            let cs = s;
            let cn = cpow[x as usize];
            let (lf, of) = (t.lobe as f64, t.out as f64);
            let n16 = n as u16;
            want.lobe_cs16.add(lf - cs * ls, x, n16, nl);
            want.lobe_cos_n.add(lf - cn * ls, x, n16, nl);
            want.out_cs16.add(of - coef * cs * os, x, n16, nl);
            want.out_cos_n.add(of - coef * cn * os, x, n16, nl);
            let h = if x == 0 || x == one { 1 } else { 2 };
            want.albedo_sum[(n - N_MIN) as usize] +=
                t.out * energy_weight(c.model, x, p.f_in) as u128 * h;
            if let Some((pl, po)) = prev {
                want.lobe_decreases += (t.lobe < pl) as u64;
                want.out_decreases += (t.out < po) as u64;
            }
            prev = Some((t.lobe, t.out));
        }
        for cp in cpow.iter_mut().zip(&xs) {
            *cp.0 *= cp.1;
        }
    }
    want.pairs = (n_hi - n_lo + 1) as u64 * one;
    want
}

/// The fast exhaustive sweep (vectorized row statistics) against a brute-force loop over
/// `Pipeline::eval` with the same definitions, every accumulator compared exactly — including
/// a config whose output errors exceed the fast path's range (scalar fallback) and a modified
/// model (N·L stage).
#[test]
fn fast_sweep_statistics_equal_a_brute_force_loop_exactly() {
    let mut big = Config::uniform("big", 20, Round::HalfEven, Model::Phong, CoefSource::Paper);
    big.input.frac = 5;
    big.mul.frac = 6;
    let cfgs = [
        Config::uniform("b8", 8, Round::HalfEven, Model::Phong, CoefSource::Paper),
        Config::uniform(
            "t9",
            9,
            Round::Trunc,
            Model::PhongModified,
            CoefSource::Exact,
        ),
        big,
    ];
    let (n_lo, n_hi) = (16u32, 200u32);
    for c in &cfgs {
        let p = Pipeline::new(c).unwrap();
        let one = 1u64 << p.f_in;
        let r =
            sweep::run_config(c, &spec(n_lo, n_hi, Mode::Exhaustive), Shard::ALL, &|_| {}).unwrap();
        let want = brute_force_acc(c, n_lo, n_hi);
        let got = &r.acc;
        assert_eq!(got.lobe_cs16, want.lobe_cs16, "{}", c.name);
        assert_eq!(got.lobe_cos_n, want.lobe_cos_n, "{}", c.name);
        assert_eq!(got.out_cs16, want.out_cs16, "{}", c.name);
        assert_eq!(got.out_cos_n, want.out_cos_n, "{}", c.name);
        assert_eq!(got.albedo_sum, want.albedo_sum, "{}", c.name);
        assert_eq!(got.lobe_decreases, want.lobe_decreases, "{}", c.name);
        assert_eq!(got.out_decreases, want.out_decreases, "{}", c.name);
        assert_eq!(got.pairs, (n_hi - n_lo + 1) as u64 * one, "{}", c.name);
    }
}

/// The exhaustive sweep skips the codes below a cutoff per n (lobe and output 0, cs_16
/// exactly 0, cos^n below the sums' resolution) and adds them in bulk: against the brute-force
/// loop, every accumulator equal, for large n (most codes skipped), small n (cos^n not
/// negligible just below the lit range), low and high widths (6 to 24 bits), a coefficient
/// with a large output scale, and a modified model (N·L stage).
#[test]
fn skipped_unlit_codes_equal_a_brute_force_loop_exactly() {
    let mut big = Config::uniform("big", 20, Round::HalfEven, Model::Phong, CoefSource::Paper);
    big.input.frac = 5;
    big.mul.frac = 6;
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    let cases = [
        (
            u(6, Round::Trunc, Model::Phong, CoefSource::Paper),
            16,
            1024,
        ),
        (
            u(6, Round::HalfEven, Model::BlinnPhong, CoefSource::Exact),
            16,
            1024,
        ),
        (
            u(8, Round::HalfEven, Model::Phong, CoefSource::Paper),
            16,
            40,
        ),
        (
            u(10, Round::Ceil, Model::BlinnPhong, CoefSource::Exact),
            16,
            1024,
        ),
        (
            u(9, Round::Trunc, Model::PhongModified, CoefSource::Exact),
            16,
            1024,
        ),
        (big, 16, 1024),
        (
            u(12, Round::HalfUp, Model::Phong, CoefSource::Classical),
            30,
            1024,
        ),
        (
            u(16, Round::HalfEven, Model::Phong, CoefSource::Paper),
            960,
            1024,
        ),
        (u(16, Round::Trunc, Model::Phong, CoefSource::Paper), 16, 24),
        (
            u(24, Round::Trunc, Model::Phong, CoefSource::Paper),
            1024,
            1024,
        ),
        (
            u(24, Round::HalfEven, Model::Phong, CoefSource::Paper),
            100,
            100,
        ),
    ];
    for (c, n_lo, n_hi) in &cases {
        let (n_lo, n_hi) = (*n_lo, *n_hi);
        let name = format!("{:?} {n_lo}..={n_hi}", c);
        let got = sweep::run_config(c, &spec(n_lo, n_hi, Mode::Exhaustive), Shard::ALL, &|_| {})
            .unwrap()
            .acc;
        let mut want = brute_force_acc(c, n_lo, n_hi);
        want.chunks = got.chunks.clone();
        assert_eq!(got, want, "{name}");
        // sharded (chunk boundaries inside the skipped range) == unsharded
        let shards: Vec<_> = (0..3)
            .map(|k| {
                sweep::run(
                    std::slice::from_ref(c),
                    &spec(n_lo, n_hi, Mode::Exhaustive),
                    Shard { k, of: 3 },
                    &|_| {},
                )
                .unwrap()
            })
            .collect();
        assert_eq!(sweep::merge(&shards).unwrap().configs[0].acc, got, "{name}");
    }
}

/// Rows whose output errors exceed the narrow fast path's 2^17 LSB take the wide exact path
/// (fixed-point sums split into high and low parts) instead of the scalar fallback: against
/// the brute-force loop, every accumulator equal, for a large coefficient with few input
/// fraction bits (errors ≈ 2^20 LSB vs cs_16 and cos^n) and 24-bit configs vs cos^n at small
/// and large n; each run's own path counts show that its rows took the wide path.
#[test]
fn wide_error_rows_equal_a_brute_force_loop_exactly() {
    let mut big = Config::uniform("big", 20, Round::HalfEven, Model::Phong, CoefSource::Paper);
    big.input.frac = 5;
    big.mul.frac = 6;
    let mut big_t = Config::uniform(
        "big_t",
        22,
        Round::Trunc,
        Model::BlinnPhong,
        CoefSource::Exact,
    );
    big_t.input.frac = 6;
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    let cases = [
        (big, 16, 1024),
        (big_t, 16, 600),
        (
            u(24, Round::Trunc, Model::Phong, CoefSource::Paper),
            1000,
            1000,
        ),
        (
            u(24, Round::HalfEven, Model::PhongModified, CoefSource::Exact),
            300,
            300,
        ),
    ];
    for (c, n_lo, n_hi) in &cases {
        let (n_lo, n_hi) = (*n_lo, *n_hi);
        let name = format!("{:?} {n_lo}..={n_hi}", c);
        let r =
            sweep::run_config(c, &spec(n_lo, n_hi, Mode::Exhaustive), Shard::ALL, &|_| {}).unwrap();
        let mut want = brute_force_acc(c, n_lo, n_hi);
        want.chunks = r.acc.chunks.clone();
        assert_eq!(r.acc, want, "{name}");
        eprintln!(
            "{name}: {:?}, max |e| out vs cos^n {} LSB",
            r.paths, want.out_cos_n.max_lsb
        );
        assert!(r.paths.wide_rows > 0, "{name}: no row took the wide path");
    }
}
