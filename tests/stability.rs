//! Stability of the datapath at every width: the `safe` coefficient's energy guarantee at
//! wide inputs, and the stability matrix (widths × roundings × overflow modes × hard n × hard
//! inputs): declared widths, exact corners, the clamp, the analytic bound against the exact
//! error, monotonicity.

use glint::datapath::{rounding_error, CoefSource, Config, Pipeline, N_MAX, N_MIN};
use glint::format::Round;
use glint::reference::Model;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The energy weight of `model` at cosine x, written out here (the integrand of the
/// hemispherical integral in x; see `docs/datapath.md`).
fn weight(model: Model, x: f64) -> f64 {
    let blinn_cut = x < FRAC_1_SQRT_2 - 1e-12;
    match model {
        Model::Phong | Model::BlinnPhongNdf => 1.0,
        Model::PhongModified | Model::BlinnPhongHeightfield => x,
        Model::BlinnPhong if !blinn_cut => 4.0 * x,
        Model::BlinnPhongModified if !blinn_cut => (4.0 * x * (2.0 * x * x - 1.0)).max(0.0),
        _ => 0.0,
    }
}

/// Composite Simpson on [lo, 1] with `m` (even) intervals.
fn simpson(lo: f64, m: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (1.0 - lo) / m as f64;
    let mut s = f(lo) + f(1.0);
    for i in 1..m {
        s += f(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// An upper bound of the output's grid reflectance at n, computed here: the lobe is at most
/// cs_16 + E on its lit codes (E the analytic bound, plus the N·L rounding), the trapezoid
/// sum of the convex non-decreasing w·cs_16 exceeds its integral by at most h²/8·(w·cs_16)'(1)
/// (plus half a cell at the Blinn weight's jump), a sum of the non-decreasing w over the lit
/// codes is at most its integral plus h·w(1), and the coefficient rounding adds at most its
/// upward error per lit code. The integrals are by Simpson's rule (the closed forms are the
/// code under test's); the bound is enlarged by 1e-7 relative for the quadrature and the
/// weights' rounding.
fn reflectance_bound(p: &Pipeline, n: u16) -> f64 {
    let cfg = p.config();
    let f = p.f_in();
    let h = (-(f as f64)).exp2();
    let nf = n as f64;
    let cs16 = |x: f64| (1.0 - nf / 16.0 * (1.0 - x)).max(0.0).powi(16);
    let w = |x: f64| weight(cfg.model, x);
    let cut = match cfg.model {
        Model::BlinnPhong | Model::BlinnPhongModified => FRAC_1_SQRT_2 - 1e-12,
        _ => 0.0,
    };
    let lo = (1.0 - 16.0 / nf).max(cut);
    let ig = simpson(lo, 4000, |x| w(x) * cs16(x));
    let w1 = w(1.0);
    let dw1 = (w(1.0) - w(1.0 - 1e-6)) / 1e-6 * 1.001 + 1e-3;
    let jump = if cut > 0.0 {
        h / 2.0 * w(cut + 2.0 * h) * cs16(cut + 2.0 * h)
    } else {
        0.0
    };
    let tg = ig + h * h / 8.0 * (dw1 + w1 * nf) + jump;
    let e = p.lobe_error_bound() + p.nl().map_or(0.0, |st| rounding_error(&st.rq));
    let x_lit = p.first_lit(n) as f64 * h;
    let wl = simpson(x_lit.max(cut), 4000, w) + h * w1;
    let c = p.coef().unwrap();
    let ulp = (-(c.out.frac as f64)).exp2();
    let u_up = match (c.rq.s, c.round) {
        (0, _) | (_, Round::Trunc) => 0.0,
        (_, Round::Ceil) => ulp,
        _ => ulp / 2.0,
    };
    let coef = c.coef.value(n);
    2.0 * PI * (coef * (tg + e * wl) + u_up * wl) * (1.0 + 1e-7)
}

fn safe(f: u32, round: Round, model: Model) -> Pipeline {
    let c = Config::uniform(&format!("s{f}"), f, round, model, CoefSource::Safe);
    Pipeline::new(&c).unwrap_or_else(|e| panic!("safe at {f} bits: {e}"))
}

#[test]
fn safe_coefficient_at_wide_inputs() {
    let cases = [
        (24, Round::Trunc, Model::Phong),
        (24, Round::Ceil, Model::BlinnPhong),
        (24, Round::HalfEven, Model::PhongModified),
        (32, Round::HalfUp, Model::BlinnPhongModified),
        (32, Round::Ceil, Model::Phong),
        (32, Round::Trunc, Model::BlinnPhongHeightfield),
        (48, Round::HalfEven, Model::Phong),
        (48, Round::Ceil, Model::BlinnPhong),
        (48, Round::HalfDown, Model::BlinnPhongNdf),
    ];
    for (f, r, m) in cases {
        let p = safe(f, r, m);
        let mut best = 0.0f64;
        for n in N_MIN..=N_MAX {
            let b = reflectance_bound(&p, n);
            assert!(b <= 1.0, "{f} {r} {m}: reflectance bound {b} at n = {n}");
            best = best.max(b);
        }
        eprintln!("safe {f} {r} {m}: largest reflectance bound {best:.9}");
        // not vacuous: the bound comes close to 1 at the exponent the line touches
        assert!(best > 0.999, "{f} {r} {m}: safe reflectance only {best}");
        // and the coefficient is within 1 % of the exact normalization at the touching n
        let c = p.coef().unwrap();
        let ratio = (N_MIN..=N_MAX)
            .map(|n| c.coef.value(n) / glint::reference::exact_coef(m, n as f64))
            .fold(0.0, f64::max);
        assert!(ratio > 0.99 && ratio <= 1.0 + 1e-3, "{f} {r} {m}: {ratio}");
    }
}

#[test]
fn safe_coefficient_exact_grid_reflectance() {
    // the bound-derived constants (input > 16 bits) against the model's exact grid sums:
    // every n at 18 bits (2^18 codes × 1009 n fits the 2^30 rule), the narrow lobes at 24
    for (f, r, m, ns) in [
        (
            18,
            Round::Trunc,
            Model::Phong,
            (N_MIN..=N_MAX).collect::<Vec<_>>(),
        ),
        (
            18,
            Round::Ceil,
            Model::BlinnPhong,
            (N_MIN..=N_MAX).step_by(7).collect(),
        ),
        (
            24,
            Round::HalfEven,
            Model::Phong,
            vec![511, 777, 1000, 1023, 1024],
        ),
    ] {
        let p = safe(f, r, m);
        let mut best = 0.0f64;
        for &n in &ns {
            let a = p.albedo(n);
            assert!(a <= 1.0, "{f} {r} {m}: grid reflectance {a} at n = {n}");
            assert!(a <= reflectance_bound(&p, n), "{f} {r} {m} n = {n}");
            best = best.max(a);
        }
        eprintln!("safe {f} {r} {m}: largest grid reflectance {best:.9}");
        assert!(best > 0.99, "{f} {r} {m}: best grid reflectance {best}");
    }
}

// ---------------------------------------------------------------------------------------
// The stability matrix

use glint::datapath::{HardClass, StageKind, Trace};
use glint::exact::{exact_error, Dyadic, Sample, Stat};
use glint::format::Overflow;
use glint::rng::SplitMix64;

/// The widths of the matrix.
const WIDTHS: [u32; 11] = [4, 5, 8, 12, 16, 24, 31, 32, 40, 47, 48];
/// The exponents of the matrix.
const NS: [u16; 5] = [16, 17, 255, 1023, 1024];

/// Every stage F bits and `round`; the coefficient product into UQ5.F (so that it
/// overflows at large n: c(n) reaches 163) with 8-bit-integer constants.
fn matrix_config(f: u32, round: Round, overflow: Overflow) -> Config {
    let mut c = Config::uniform(
        &format!("m{f}-{}-{}", round.name(), overflow.name()),
        f,
        round,
        Model::Phong,
        CoefSource::Paper,
    );
    let cm = c.coef_mul.as_mut().unwrap();
    cm.int = 5;
    cm.const_int = Some(8);
    cm.overflow = overflow;
    c
}

/// The hard inputs of one pipeline at the matrix's exponents: x = 0, 1 LSB, 1 − 1 LSB, 1;
/// both codes of the datapath's clamp edge; both codes around the exact edge (where
/// m = n(1 − x)/16 crosses 1); and the constructed ties of every rounding stage.
fn hard_inputs(p: &Pipeline) -> Vec<(u64, u16, &'static str)> {
    let one = 1u64 << p.f_in();
    let mut v = Vec::new();
    for n in NS {
        for x in [0, 1, one - 1, one] {
            v.push((x, n, "corner"));
        }
        // exact edge: B = 16·2^F − n·(2^F − k) crosses 0 between ⌊k*⌋ and ⌈k*⌉
        let k_star = one as i128 - ((16 * one as i128) / n as i128);
        for k in [k_star - 1, k_star, k_star + 1] {
            if (0..=one as i128).contains(&k) {
                v.push((k as u64, n, "exact-edge"));
            }
        }
    }
    for c in p.hard_cases() {
        let n = c.n;
        if !NS.contains(&n) {
            continue;
        }
        let what = match c.class {
            HardClass::Corner => "corner",
            HardClass::ClampEdge => "clamp-edge",
            HardClass::Tie(_) => "tie",
        };
        v.push((c.x, n, what));
    }
    v
}

/// Every stage's value within its declared format, the UQ1 stages at most 1.0, and every
/// raw product (recomputed from the stage values) below 2^128.
fn check_widths(p: &Pipeline, t: &Trace, n: u16, what: &str) {
    let mut prev: Option<u128> = None;
    for tap in &t.taps {
        let f = tap.format;
        let max = (1u128 << (f.int + f.frac)) - 1;
        assert!(
            tap.bits <= max,
            "{what}: {:?} = {:#x} exceeds {f:?}",
            tap.kind,
            tap.bits
        );
        if f.int == 1 && tap.kind != StageKind::Sub {
            assert!(
                tap.bits <= 1u128 << f.frac,
                "{what}: {:?} above 1.0",
                tap.kind
            );
        }
        if tap.kind == StageKind::Sub {
            assert!(tap.bits <= 1u128 << f.frac, "{what}: d above 1.0");
        }
        let product = match (tap.kind, prev) {
            (StageKind::Mul, Some(d)) => d.checked_mul(n as u128),
            (StageKind::Sq1 | StageKind::Sq2 | StageKind::Sq3 | StageKind::Sq4, Some(s)) => {
                s.checked_mul(s)
            }
            (StageKind::Coef, Some(s)) => s.checked_mul(p.coef().unwrap().coef.raw(n)),
            _ => Some(0),
        };
        assert!(
            product.is_some(),
            "{what}: {:?} product overflows u128",
            tap.kind
        );
        prev = Some(tap.bits);
    }
}

/// The lobe's exact error against cs_16, in LSBs, within the analytic bound (exactly).
fn check_bound(p: &Pipeline, x: u64, n: u16, what: &str) {
    let e = exact_error(p, &Sample { x, n, nl: None }, Stat::ALL[0]).unwrap();
    let b = p.lobe_error_bound() * (p.lobe_format().frac as f64).exp2();
    let b = Dyadic::from_f64(b).unwrap();
    assert!(
        e.abs() <= b,
        "{what}: exact error {e} LSB above the bound {b}"
    );
}

/// Exact clamp: B ≤ 0 (m ≥ 1 exactly).
fn beyond_exact_clamp(x: u64, f: u32, n: u16) -> bool {
    let one = 1i128 << f;
    16 * one - n as i128 * (one - x as i128) <= 0
}

/// `round(p, s)` of `docs/datapath.md`'s table, written out here.
fn round_contract(p: u128, s: u32, mode: Round) -> u128 {
    if s == 0 {
        return p;
    }
    let (q, r, h) = (p >> s, p & ((1u128 << s) - 1), 1u128 << (s - 1));
    q + match mode {
        Round::Trunc => 0,
        Round::Ceil => (r != 0) as u128,
        Round::HalfUp => (r >= h) as u128,
        Round::HalfDown => (r > h) as u128,
        Round::HalfEven => (r > h || (r == h && q & 1 == 1)) as u128,
    }
}

fn lobe(p: &Pipeline, x: u64, n: u16) -> u128 {
    p.eval_raw(x, n, 0).0
}

#[test]
fn stability_matrix() {
    let mut checked = 0usize;
    let mut kinds = std::collections::BTreeMap::new();
    let mut rng = SplitMix64::new(0x57AB);
    for f in WIDTHS {
        let one = 1u64 << f;
        for round in Round::ALL {
            for ovf in [Overflow::Saturate, Overflow::Wrap] {
                let cfg = matrix_config(f, round, ovf);
                let p = Pipeline::new(&cfg).unwrap();
                let fl = p.lobe_format().frac;
                let mut inputs = hard_inputs(&p);
                // seeded samples: half within 2^12 codes of x = 1
                for i in 0..40 {
                    let x = if i % 2 == 0 {
                        one - rng.below(one.min(4096) + 1)
                    } else {
                        rng.below(one + 1)
                    };
                    inputs.push((x, NS[i % NS.len()], "sample"));
                }
                let mut saw_overflow = false;
                for (x, n, kind) in inputs {
                    let what = format!("{} x={x:#x} n={n} ({kind})", cfg.name);
                    let t = p.eval(x, n, None).unwrap();
                    check_widths(&p, &t, n, &what);
                    check_bound(&p, x, n, &what);
                    if x == one {
                        assert_eq!(t.lobe, 1u128 << fl, "{what}: lobe(1) ≠ 1");
                    }
                    let clamped = t.taps.iter().find(|t| t.kind == StageKind::Clamp).unwrap();
                    if beyond_exact_clamp(x, f, n) || clamped.bits == 0 {
                        assert_eq!((t.lobe, t.out), (0, 0), "{what}: lit beyond the clamp");
                    }
                    // monotone: non-decreasing in x, non-increasing in n
                    if x < one {
                        assert!(t.lobe <= lobe(&p, x + 1, n), "{what}: lobe falls in x");
                    }
                    if n < N_MAX {
                        assert!(lobe(&p, x, n + 1) <= t.lobe, "{what}: lobe grows in n");
                    }
                    // overflow: the product rounded by the contract's table, then saturated
                    // or wrapped into UQ5.F
                    let c = p.coef().unwrap();
                    let y = round_contract(t.lobe * c.coef.raw(n), c.rq.s, c.round);
                    let top = 1u128 << (5 + f);
                    saw_overflow |= y >= top;
                    let want = match ovf {
                        Overflow::Saturate => y.min(top - 1),
                        Overflow::Wrap => y % top,
                    };
                    assert_eq!(t.out, want, "{what}: output overflow");
                    *kinds.entry(kind).or_insert(0usize) += 1;
                    checked += 1;
                }
                assert!(saw_overflow, "{}: the output never overflowed", cfg.name);
            }
        }
    }
    eprintln!("stability matrix: {checked} inputs checked: {kinds:?}");
    assert!(
        kinds["tie"] > 1000 && kinds["clamp-edge"] > 1000,
        "{kinds:?}"
    );
}

/// Every x and every n at `f` bits, for every rounding: the lobe is non-decreasing in x,
/// non-increasing in n, 0 wherever the exact clamp is (B ≤ 0), and 1.0 at x = 1.
fn monotone_exhaustive(f: u32) -> usize {
    let one = 1u64 << f;
    let mut violations = 0;
    for round in Round::ALL {
        let p = Pipeline::new(&matrix_config(f, round, Overflow::Saturate)).unwrap();
        let mut prev_n: Vec<u128> = (0..=one).map(|x| lobe(&p, x, N_MIN)).collect();
        for n in N_MIN..=N_MAX {
            let mut prev_x = 0u128;
            for x in 0..=one {
                let v = if n == N_MIN {
                    prev_n[x as usize]
                } else {
                    lobe(&p, x, n)
                };
                violations += (v < prev_x) as usize + (v > prev_n[x as usize]) as usize;
                violations += (beyond_exact_clamp(x, f, n) && v != 0) as usize;
                prev_x = v;
                prev_n[x as usize] = v;
            }
            violations += (prev_x != 1u128 << p.lobe_format().frac) as usize;
        }
    }
    violations
}

#[test]
fn lobe_monotone_exhaustive_to_12_bits() {
    for f in [4, 5, 8, 12] {
        assert_eq!(monotone_exhaustive(f), 0, "{f} bits");
    }
}

#[test]
#[ignore = "330 M evaluations (15 s of CPU); run with --ignored"]
fn lobe_monotone_exhaustive_at_16_bits() {
    assert_eq!(monotone_exhaustive(16), 0);
}
