//! The sweep's statistics against brute-force loops (every sample recomputed here with
//! plain f64 arithmetic): the incremental cos^n, the fast rows, the skipped codes, the wide
//! and scalar row paths, and the rerun without skipping.

use super::*;

/// u = 2^−53, the unit roundoff.
const U: f64 = f64::EPSILON / 2.0;
/// 2^−1074, the smallest subnormal.
const TINY: f64 = f64::from_bits(1);

/// The bound derived in `src/sweep/refs.rs` on |sweep's cos^n − `reference::cos_n`| =
/// |c − r| for a restart with `y = n₀·|ln x|` followed by `k` multiplies:
/// `(3.01·y + k + 4.1)·u·r + (k + 3)·2^−1074`.
fn cos_n_bound(y: f64, k: u16, r: f64) -> f64 {
    (3.01 * y + k as f64 + 4.1) * U * r + (k as f64 + 3.0) * TINY
}

/// The same bound where the restart is not known: n₀ ≤ n, so `y ≤ n·|ln x|`, and
/// `k < N_GROUP` (a chunk's exponents). Inflated by 1% to cover the rounding of `r ± bound`
/// itself (at most u·r, while the bound is at least 4·u·r).
fn cos_n_tolerance(x: f64, n: u16, r: f64) -> f64 {
    let y = if x > 0.0 {
        n as f64 * x.ln().abs()
    } else {
        0.0
    };
    1.01 * cos_n_bound(y, sweep::N_GROUP - 1, r)
}

/// What a brute force can say of one statistic vs cos^n: the sweep's cos^n is known only to
/// within [`cos_n_tolerance`] of `reference::cos_n`, so each sample's error is known to lie in
/// an interval (every f64 operation of `lf − cn·2^F` and `of − (c·cn)·2^F` is monotone in cn),
/// and each field of `Stats` in the interval of the field's (monotone) definition over them.
#[derive(Debug, Default)]
struct CosBounds {
    count: u64,
    exact: [u64; 2],
    faithful: [u64; 2],
    sum: [i128; 2],
    sumsq: [u128; 2],
    max: [f64; 2],
}

impl CosBounds {
    /// One sample whose error lies in `[lo, hi]`.
    fn add(&mut self, (lo, hi): (f64, f64)) {
        let (amin, amax) = if lo <= 0.0 && 0.0 <= hi {
            (0.0, hi.max(-lo))
        } else {
            (lo.abs().min(hi.abs()), lo.abs().max(hi.abs()))
        };
        self.count += 1;
        self.exact[0] += (amax <= 0.5) as u64;
        self.exact[1] += (amin <= 0.5) as u64;
        self.faithful[0] += (amax < 1.0) as u64;
        self.faithful[1] += (amin < 1.0) as u64;
        self.sum[0] += (lo * sweep::SUM_SCALE) as i64 as i128;
        self.sum[1] += (hi * sweep::SUM_SCALE) as i64 as i128;
        self.sumsq[0] += (amin * amin * sweep::SQ_SCALE) as u128;
        self.sumsq[1] += (amax * amax * sweep::SQ_SCALE) as u128;
        self.max[0] = self.max[0].max(amin);
        self.max[1] = self.max[1].max(amax);
    }

    /// `s` is within the bounds, and its argmax's error within that sample's interval `at`.
    fn check(&self, s: &sweep::Stats, at: impl Fn(u64, u16) -> (f64, f64), what: &str) {
        fn within<T: PartialOrd + std::fmt::Debug>(v: T, b: [T; 2], f: &str, what: &str) {
            assert!(b[0] <= v && v <= b[1], "{what}: {f} {v:?} not in {b:?}");
        }
        assert_eq!(s.count, self.count, "{what}: count");
        within(s.exact, self.exact, "exact", what);
        within(s.faithful, self.faithful, "faithful", what);
        within(s.sum, self.sum, "sum", what);
        within(s.sumsq, self.sumsq, "sumsq", what);
        within(s.max_lsb, self.max, "max", what);
        let am = s.argmax.expect("a maximum");
        let (lo, hi) = at(am.x, am.n);
        within(am.err_lsb, [lo, hi], "error at the argmax", what);
        assert_eq!(am.err_lsb.abs(), s.max_lsb, "{what}: argmax error");
    }
}

/// A brute-force loop over `Pipeline::eval` with the references' own definitions:
/// `reference::cs16` (the sweep's f64 cs_16 operation for operation, so the cs_16
/// statistics must be equal bit for bit) and `reference::cos_n` (powf, independent of the
/// sweep's incremental cos^n: the cos^n statistics are checked within [`CosBounds`]).
struct Brute {
    p: Pipeline,
    cfg: Config,
    nl: Option<u64>,
    lobe_scale: f64,
    out_scale: f64,
}

/// One sample: lobe and output, the errors vs cs_16 (lobe, output) and the intervals of the
/// errors vs cos^n.
type Sample = (u128, u128, [f64; 2], [(f64, f64); 2]);

impl Brute {
    fn new(c: &Config) -> Brute {
        let p = Pipeline::new(c).unwrap();
        Brute {
            nl: p.nl().map(|s| 1u64 << s.input_frac),
            lobe_scale: (p.lobe_format().frac as f64).exp2(),
            out_scale: (p.out_format().frac as f64).exp2(),
            cfg: c.clone(),
            p,
        }
    }

    /// The unquantized coefficient c(n) (1 without a coefficient stage).
    fn coef(&self, n: u16) -> f64 {
        match self.p.coef() {
            Some(_) => coef_f64(self.cfg.coef, self.cfg.model, n as f64),
            None => 1.0,
        }
    }

    /// The sample (x, n) given `coef = self.coef(n)`.
    fn sample(&self, x: u64, n: u16, coef: f64) -> Sample {
        let t = self.p.eval(x, n, self.nl).unwrap();
        let xf = x as f64 / (1u64 << self.p.f_in()) as f64;
        let (ls, os) = (self.lobe_scale, self.out_scale);
        let (lf, of) = (t.lobe as f64, t.out as f64);
        let cs = reference::cs16(xf, n as f64);
        let r = reference::cos_n(xf, n as f64);
        let tol = cos_n_tolerance(xf, n, r);
        let (c_lo, c_hi) = ((r - tol).max(0.0), r + tol);
        let span = |e: &dyn Fn(f64) -> f64| {
            let (a, b) = (e(c_lo), e(c_hi));
            (a.min(b), a.max(b))
        };
        (
            t.lobe,
            t.out,
            [lf - cs * ls, of - coef * cs * os],
            [span(&|cn| lf - cn * ls), span(&|cn| of - coef * cn * os)],
        )
    }

    /// Every accumulator of an exhaustive sweep over `n_lo..=n_hi` (the cos^n statistics
    /// left empty) and the bounds of the two cos^n statistics.
    fn run(&self, n_lo: u16, n_hi: u16) -> (Acc, [CosBounds; 2]) {
        let one = 1u64 << self.p.f_in();
        let mut want = Acc::default();
        let mut cos = [CosBounds::default(), CosBounds::default()];
        for n in n_lo..=n_hi {
            let coef = self.coef(n);
            let mut prev: Option<(u128, u128)> = None;
            for x in 0..=one {
                let (lobe, out, e_cs, e_cos) = self.sample(x, n, coef);
                want.lobe_cs16.add(e_cs[0], x, n, self.nl);
                want.out_cs16.add(e_cs[1], x, n, self.nl);
                cos[0].add(e_cos[0]);
                cos[1].add(e_cos[1]);
                let h = if x == 0 || x == one { 1 } else { 2 };
                want.albedo_sum[(n - N_MIN) as usize] +=
                    out * energy_weight(self.cfg.model, x, self.p.f_in()) as u128 * h;
                if let Some((pl, po)) = prev {
                    want.lobe_decreases += (lobe < pl) as u64;
                    want.out_decreases += (out < po) as u64;
                }
                prev = Some((lobe, out));
            }
        }
        want.pairs = (n_hi - n_lo + 1) as u64 * one;
        (want, cos)
    }
}

/// The f64-measured parts of `got` equal the brute force's bit for bit; its maximum and
/// argument are the exact ones (`sweep` rechecks them): the exact error at the argmax, within
/// 1e-9 relative of the f64 maximum.
fn assert_stats_match(
    got: &sweep::Stats,
    want: &sweep::Stats,
    p: &Pipeline,
    stat: glint::exact::Stat,
    what: &str,
) {
    let strip = |s: &sweep::Stats| sweep::Stats {
        max_lsb: 0.0,
        argmax: None,
        ..s.clone()
    };
    assert_eq!(strip(got), strip(want), "{what}");
    let am = got.argmax.unwrap();
    let s = glint::exact::Sample {
        x: am.x,
        n: am.n,
        nl: am.nl,
    };
    let e = glint::exact::exact_error(p, &s, stat).unwrap().to_f64();
    assert_eq!((am.err_lsb, got.max_lsb), (e, e.abs()), "{what}: argmax");
    let tol = 1e-9 * want.max_lsb.max(1.0);
    assert!((got.max_lsb - want.max_lsb).abs() <= tol, "{what}: max");
}

/// `got` (an exhaustive sweep of `c` over `n_lo..=n_hi`) against the brute force: every
/// accumulator equal except the cos^n statistics, which must lie within their bounds.
fn assert_matches_brute_force(got: &Acc, c: &Config, n_lo: u16, n_hi: u16, name: &str) {
    let b = Brute::new(c);
    let (want, cos) = b.run(n_lo, n_hi);
    let st = glint::exact::Stat::ALL;
    let lobe_cs16 = format!("{name}: lobe vs cs_16");
    assert_stats_match(&got.lobe_cs16, &want.lobe_cs16, &b.p, st[0], &lobe_cs16);
    let out_cs16 = format!("{name}: output vs cs_16");
    assert_stats_match(&got.out_cs16, &want.out_cs16, &b.p, st[2], &out_cs16);
    assert_eq!(got.albedo_sum, want.albedo_sum, "{name}: energy sums");
    assert_eq!(
        got.lobe_decreases, want.lobe_decreases,
        "{name}: lobe decreases"
    );
    assert_eq!(
        got.out_decreases, want.out_decreases,
        "{name}: output decreases"
    );
    assert_eq!(got.pairs, want.pairs, "{name}: pairs");
    let lobe = format!("{name}: lobe vs cos^n");
    cos[0].check(
        &got.lobe_cos_n,
        |x, n| b.sample(x, n, b.coef(n)).3[0],
        &lobe,
    );
    let out = format!("{name}: output vs cos^n");
    cos[1].check(&got.out_cos_n, |x, n| b.sample(x, n, b.coef(n)).3[1], &out);
}

/// The sweep's incremental cos^n (`CosPow`: a restart at the first n of each chunk's group
/// of `N_GROUP` exponents, then one multiply by x per n) against `reference::cos_n` (powf)
/// for every code of several widths and every n, within the bound derived in
/// `src/sweep/refs.rs` (not fitted: the worst observed fraction of it is printed).
#[test]
fn incremental_cos_n_is_within_its_derived_bound_of_powf() {
    for (f, n_lo) in [(6, N_MIN), (10, N_MIN), (10, 47), (16, N_MIN)] {
        let one = 1u64 << f;
        let xs: Vec<f64> = (0..=one).map(|x| x as f64 / one as f64).collect();
        let ln: Vec<f64> = xs
            .iter()
            .map(|&x| if x > 0.0 { x.ln().abs() } else { 0.0 })
            .collect();
        let mut worst = 0f64;
        for n0 in (n_lo..=N_MAX).step_by(sweep::N_GROUP as usize) {
            let mut c = CosPow::new(xs.clone(), n0);
            for n in n0..(n0 + sweep::N_GROUP).min(N_MAX + 1) {
                for (i, &v) in c.values().iter().enumerate() {
                    let r = reference::cos_n(xs[i], n as f64);
                    let b = cos_n_bound(n0 as f64 * ln[i], n - n0, r);
                    let err = (v - r).abs();
                    assert!(
                        err <= b,
                        "{f} bits, x = {i}, n = {n} (from {n0}): {v:e} vs {r:e}, bound {b:e}"
                    );
                    worst = worst.max(err / b);
                }
                c.step();
            }
        }
        eprintln!("cos^n, {f} bits from n = {n_lo}: worst error {worst:.3} of the bound");
    }
}

/// An exhaustive sweep of `c` over `n_lo..=n_hi`, skipping as `plan` says.
fn exhaustive(c: &Config, n_lo: u16, n_hi: u16, plan: SkipPlan) -> sweep::ConfigRun {
    let sp = spec(n_lo, n_hi, Mode::Exhaustive);
    sweep::run_config_with(c, &sp, Shard::ALL, &|_| {}, plan).unwrap()
}

/// The fast exhaustive sweep (vectorized row statistics, narrow sums only) against the
/// brute-force loop over `Pipeline::eval`, for a plain and a modified model (N·L stage).
#[test]
fn fast_sweep_statistics_match_a_brute_force_loop() {
    let cfgs = [
        Config::uniform("b8", 8, Round::HalfEven, Model::Phong, CoefSource::Paper),
        Config::uniform(
            "t9",
            9,
            Round::Trunc,
            Model::PhongModified,
            CoefSource::Exact,
        ),
    ];
    for c in &cfgs {
        let r = exhaustive(c, N_MIN, 200, SkipPlan::Planned);
        assert_matches_brute_force(&r.acc, c, N_MIN, 200, &c.name);
        assert_eq!(
            (r.paths.wide_rows, r.paths.scalar_rows),
            (0, 0),
            "{}",
            c.name
        );
    }
}

/// The exhaustive sweep skips the codes below a cutoff per n (lobe and output 0, cs_16
/// exactly 0, cos^n below the sums' resolution) and adds them in bulk: against the brute-force
/// loop for large n (most codes skipped), small n (cos^n not negligible just below the lit
/// range), low and high widths (6 to 24 bits), a coefficient with a large output scale, and a
/// modified model (N·L stage); and sharded (chunk boundaries inside the skipped range) equal
/// to unsharded.
#[test]
fn skipped_unlit_codes_match_a_brute_force_loop() {
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    let big = coarse(u(20, Round::HalfEven, Model::Phong, CoefSource::Paper), 5);
    let cases = [
        (
            u(6, Round::Trunc, Model::Phong, CoefSource::Paper),
            N_MIN,
            N_MAX,
        ),
        (
            u(6, Round::HalfEven, Model::BlinnPhong, CoefSource::Exact),
            N_MIN,
            N_MAX,
        ),
        (
            u(8, Round::HalfEven, Model::Phong, CoefSource::Paper),
            N_MIN,
            40,
        ),
        (
            u(10, Round::Ceil, Model::BlinnPhong, CoefSource::Exact),
            N_MIN,
            N_MAX,
        ),
        (
            u(9, Round::Trunc, Model::PhongModified, CoefSource::Exact),
            N_MIN,
            N_MAX,
        ),
        (big, N_MIN, N_MAX),
        (
            u(12, Round::HalfUp, Model::Phong, CoefSource::Classical),
            30,
            N_MAX,
        ),
        (
            u(16, Round::HalfEven, Model::Phong, CoefSource::Paper),
            960,
            N_MAX,
        ),
        (
            u(16, Round::Trunc, Model::Phong, CoefSource::Paper),
            N_MIN,
            24,
        ),
        (
            u(24, Round::Trunc, Model::Phong, CoefSource::Paper),
            N_MAX,
            N_MAX,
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
        let got = exhaustive(c, n_lo, n_hi, SkipPlan::Planned).acc;
        assert_matches_brute_force(&got, c, n_lo, n_hi, &name);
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

/// Rows whose errors reach the narrow sums' 2^17 LSB take the wide exact path (fixed-point
/// sums split into high and low parts), rows whose errors reach the ISA's limit
/// (`sums_exact_below`: 2^39 LSB on AVX-512, else 2^33) the scalar per-sample definition:
/// against the brute-force loop, for a large coefficient with few input fraction bits
/// (errors ≈ 2^20 LSB vs cos^n and cs_16), 24-bit configs vs cos^n at small and large n, and
/// saturating 30- and 34-bit outputs from a 5-bit input (errors ≈ 2^37 and 2^41 LSB: the
/// first on AVX-512's wider sums, scalar elsewhere); each run's own path counts show which
/// path its rows took.
#[test]
fn wide_and_scalar_rows_match_a_brute_force_loop() {
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    let big = coarse(u(20, Round::HalfEven, Model::Phong, CoefSource::Paper), 5);
    let mut big_t = u(22, Round::Trunc, Model::BlinnPhong, CoefSource::Exact);
    big_t.input.frac = 6;
    // the output saturates at 2 where c(n)·cos^n reaches about 170
    let mut huge = coarse(u(30, Round::HalfEven, Model::Phong, CoefSource::Paper), 5);
    let cm = huge.coef_mul.as_mut().unwrap();
    (cm.int, cm.const_int) = (1, Some(8));
    let mut huger = coarse(u(34, Round::HalfEven, Model::Phong, CoefSource::Paper), 5);
    let cm = huger.coef_mul.as_mut().unwrap();
    (cm.int, cm.const_int) = (1, Some(8));
    let isa = glint::kernel::Kernel::new(&Pipeline::new(&huge).unwrap()).isa();
    let wider = glint::kernel::stats::sums_exact_below(isa) > 2f64.powi(37);
    let cases = [
        (big, N_MIN, N_MAX, false),
        (big_t, N_MIN, 600, false),
        (
            u(24, Round::Trunc, Model::Phong, CoefSource::Paper),
            1000,
            1000,
            false,
        ),
        (
            u(24, Round::HalfEven, Model::PhongModified, CoefSource::Exact),
            300,
            300,
            false,
        ),
        (huge, N_MIN, N_MAX, !wider),
        (huger, N_MIN, N_MAX, true),
    ];
    for (c, n_lo, n_hi, scalar) in &cases {
        let (n_lo, n_hi) = (*n_lo, *n_hi);
        let name = format!("{:?} {n_lo}..={n_hi}", c);
        let r = exhaustive(c, n_lo, n_hi, SkipPlan::Planned);
        assert_matches_brute_force(&r.acc, c, n_lo, n_hi, &name);
        eprintln!(
            "{} {n_lo}..={n_hi}: {:?}, max |e| output vs cos^n {} LSB",
            c.name, r.paths, r.acc.out_cos_n.max_lsb
        );
        assert!(r.paths.wide_rows > 0, "{name}: no row took the wide path");
        assert_eq!(r.paths.scalar_rows > 0, *scalar, "{name}: scalar rows");
    }
}

/// The skip plan's safety net: a run that skipped codes is redone without skipping when a
/// measured maximum could hide among them. A 4-bit config at n = 1024 needs it for real:
/// only x = 1 is lit, where the lobe is exact, so every error vs cs_16 is 0 and the maximum
/// ties at every code — the smallest (n, x), a skipped code, must win. Forced on configs
/// where skipping is exact, the rerun equals both the skipping run and a run that never
/// skips.
#[test]
fn rerun_without_skipping_equals_a_run_that_never_skips() {
    let c4 = Config::uniform("u4", 4, Round::Trunc, Model::Phong, CoefSource::Paper);
    let r = exhaustive(&c4, N_MAX, N_MAX, SkipPlan::Planned);
    assert!(
        r.paths.reran_unskipped,
        "the 4-bit sweep at n = {N_MAX} must rerun"
    );
    let never = exhaustive(&c4, N_MAX, N_MAX, SkipPlan::Never);
    assert!(!never.paths.reran_unskipped);
    assert_eq!(r.acc, never.acc);
    let am = r.acc.lobe_cs16.argmax.unwrap();
    assert_eq!((r.acc.lobe_cs16.max_lsb, am.n, am.x), (0.0, N_MAX, 0));
    assert_matches_brute_force(&r.acc, &c4, N_MAX, N_MAX, "u4");
    let u = |w, r, m, c| Config::uniform("u", w, r, m, c);
    for (c, n_lo) in [
        (
            u(8, Round::HalfEven, Model::Phong, CoefSource::Paper),
            N_MIN,
        ),
        (
            u(9, Round::Trunc, Model::PhongModified, CoefSource::Exact),
            N_MIN,
        ),
        (
            u(12, Round::HalfUp, Model::Phong, CoefSource::Classical),
            30,
        ),
    ] {
        let planned = exhaustive(&c, n_lo, N_MAX, SkipPlan::Planned);
        assert!(
            !planned.paths.reran_unskipped,
            "{c:?}: skipping is exact here"
        );
        let forced = exhaustive(&c, n_lo, N_MAX, SkipPlan::ForceRerun);
        assert!(forced.paths.reran_unskipped, "{c:?}");
        let never = exhaustive(&c, n_lo, N_MAX, SkipPlan::Never);
        assert_eq!(forced.acc, never.acc, "{c:?}");
        assert_eq!(planned.acc, never.acc, "{c:?}");
    }
}
