//! Tests of the f64 reference: closed forms, clamps, cancellation-free helpers, reciprocity.

use glint::reference::*;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

const NS: [f64; 5] = [16.0, 17.0, 100.0, 1023.0, 1024.0];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Classical closed forms of the cos^n integrals, written out independently of `classical_coef`.
fn cos_n_closed_form(model: Model, n: f64) -> f64 {
    let t = (-n / 2.0).exp2();
    match model {
        Model::Phong | Model::BlinnPhongNdf => 1.0 / (n + 1.0),
        Model::PhongModified | Model::BlinnPhongHeightfield => 1.0 / (n + 2.0),
        // ∫0^{π/2} cos^n(θ/2) sin θ dθ = 4/(n+2) · (1 − 2^{−(n+2)/2}).
        Model::BlinnPhong => 4.0 / (n + 2.0) * (1.0 - (-(n + 2.0) / 2.0).exp2()),
        // ... · cos θ: 4(n + 2^{−n/2}) / ((n+2)(n+4)).
        Model::BlinnPhongModified => 4.0 * (n + t) / ((n + 2.0) * (n + 4.0)),
    }
}

#[test]
fn cos_n_integrals_match_closed_forms() {
    for model in Model::ALL {
        for n in NS {
            let i = lobe_integral(model, n, LobeKind::CosN);
            let want = cos_n_closed_form(model, n);
            assert!(rel(i, want) < 1e-10, "{model} n={n}: {i} vs {want}");
            // And the classical coefficient is exactly its reciprocal over 2π.
            let c = classical_coef(model, n);
            assert!(rel(c * 2.0 * PI * i, 1.0) < 1e-10, "{model} n={n}: coef");
        }
    }
}

/// Exact ∫_{x_lo}^{1} max(0, 1 − (n/16)(1 − x))^16 · p(x) dx for a polynomial p (coefficients
/// in powers of x), by expanding in u = 1 − (n/16)(1 − x): x = β + αu with α = 16/n, β = 1 − α.
fn cs16_poly_integral(n: f64, p: &[f64], x_lo: f64) -> f64 {
    let alpha = 16.0 / n;
    let beta = 1.0 - alpha;
    // q(u) = p(β + αu) as coefficients in u.
    let mut q = vec![0.0; p.len()];
    for (j, &pj) in p.iter().enumerate() {
        // (β + αu)^j = Σ_k C(j,k) β^{j−k} α^k u^k
        let mut binom = 1.0;
        for (k, qk) in q.iter_mut().enumerate().take(j + 1) {
            *qk += pj * binom * beta.powi((j - k) as i32) * alpha.powi(k as i32);
            binom = binom * (j - k) as f64 / (k + 1) as f64;
        }
    }
    let u_lo = (1.0 - (1.0 - x_lo) / alpha).max(0.0);
    // ∫_{u_lo}^1 u^16 q(u) α du
    q.iter()
        .enumerate()
        .map(|(k, &qk)| {
            let e = (k + 17) as i32;
            qk * (1.0 - u_lo.powi(e)) / e as f64
        })
        .sum::<f64>()
        * alpha
}

#[test]
fn cs16_exact_integrals_match_polynomial_integrals() {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for n in NS.into_iter().chain([20.0, 54.0, 55.0, 333.3]) {
        for model in Model::ALL {
            // In x = cos θ (or cos(θ/2) for the Blinn RDF models, where sin θ dθ = −4x dx and
            // cos θ = 2x² − 1, x from 1/√2 to 1).
            let want = match model {
                Model::Phong | Model::BlinnPhongNdf => cs16_poly_integral(n, &[1.0], 0.0),
                Model::PhongModified | Model::BlinnPhongHeightfield => {
                    cs16_poly_integral(n, &[0.0, 1.0], 0.0)
                }
                Model::BlinnPhong => 4.0 * cs16_poly_integral(n, &[0.0, 1.0], s),
                Model::BlinnPhongModified => 4.0 * cs16_poly_integral(n, &[0.0, -1.0, 0.0, 2.0], s),
            };
            let i = lobe_integral(model, n, LobeKind::Cs16(Clamp::Exact));
            assert!(rel(i, want) < 1e-10, "{model} n={n}: {i} vs {want}");
        }
        // The simplest case by hand: Phong, 16/(17n).
        let i = lobe_integral(Model::Phong, n, LobeKind::Cs16(Clamp::Exact));
        assert!(rel(i, 16.0 / (17.0 * n)) < 1e-10);
    }
}

#[test]
fn paper_clamp_integral_is_a_tiny_perturbation() {
    // Between the two critical angles |base| ≤ 1/8 (base at 6/√n → 1 − 36/32), so the paper
    // clamp adds or removes at most ≈ (1/8)^16 ≈ 3.6e-15 of integrand over a sliver.
    for model in Model::ALL {
        for n in NS {
            let e = lobe_integral(model, n, LobeKind::Cs16(Clamp::Exact));
            let p = lobe_integral(model, n, LobeKind::Cs16(Clamp::Paper));
            assert!(rel(p, e) < 1e-12, "{model} n={n}: {p} vs {e}");
        }
    }
}

#[test]
fn exact_coef_normalizes() {
    for model in Model::ALL {
        for n in NS {
            let i = lobe_integral(model, n, LobeKind::Cs16(Clamp::Exact));
            assert!(rel(exact_coef(model, n) * 2.0 * PI * i, 1.0) < 1e-14);
        }
    }
}

#[test]
fn one_minus_cos_large_and_tiny() {
    for k in 0..=100 {
        let t = 0.3 + (FRAC_PI_2 - 0.3) * k as f64 / 100.0;
        // 1 − cos θ ≥ 0.04 here, so the naive form loses at most a few ulps of 1.
        assert!((one_minus_cos(t) - (1.0 - t.cos())).abs() < 1e-15, "θ={t}");
    }
    for e in 6..=150 {
        let t = 10f64.powi(-e);
        // 1 − cos θ = θ²/2 (1 − θ²/12 + …).
        assert!(
            rel(one_minus_cos(t), t * t / 2.0) < 1e-15 + t * t / 10.0,
            "θ={t}"
        );
    }
    assert_eq!(one_minus_cos(0.0), 0.0);
}

#[test]
fn cs16_at_n16_is_cos16_and_zero_past_clamp() {
    for k in 0..=50 {
        let x = k as f64 / 50.0;
        assert!((cs16(x, 16.0) - x.powi(16)).abs() < 1e-15);
    }
    for n in NS {
        let tc = critical_angle(n, Clamp::Exact);
        assert_eq!(cs16_theta(tc * 1.000001, n, Clamp::Exact), 0.0);
        assert!(cs16_theta(tc * 0.9, n, Clamp::Exact) > 0.0);
        assert_eq!(cs16_theta(6.0 / n.sqrt(), n, Clamp::Paper), 0.0);
    }
    // The paper clamp lets the rebounding 16th power through past the exact angle.
    let n = 1024.0;
    let t = 0.5 * (critical_angle(n, Clamp::Exact) + critical_angle(n, Clamp::Paper));
    let base = 1.0 - n / 16.0 * (1.0 - t.cos());
    assert!(base < 0.0);
    assert!(rel(cs16_theta(t, n, Clamp::Paper), base.powi(16)) < 1e-9);
}

fn unit(x: f64, y: f64, z: f64) -> Option<[f64; 3]> {
    let l = (x * x + y * y + z * z).sqrt();
    (l > 1e-3).then(|| [x / l, y / l, z / l])
}

fn arb_unit() -> impl Strategy<Value = [f64; 3]> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_filter_map("tiny", |(x, y, z)| unit(x, y, z))
}

fn arb_kind() -> impl Strategy<Value = LobeKind> {
    prop_oneof![
        Just(LobeKind::CosN),
        Just(LobeKind::Cs16(Clamp::Exact)),
        Just(LobeKind::Cs16(Clamp::Paper)),
    ]
}

fn arb_model() -> impl Strategy<Value = Model> {
    (0..6usize).prop_map(|i| Model::ALL[i])
}

/// Helmholtz reciprocity tolerance: 1e-12 relative + 1e-300 absolute.
///
/// The implementation forms the lobe cosine by formulas symmetric in L and V (R·V as
/// 2(N·L)(N·V) − L·V, H from L + V), so the swap is expected to be bit-exact. The tolerance
/// is what an implementation that rounds differently for the two orders (e.g. building R
/// explicitly) would need: a cosine error of a few ulps (≈ 4e-16) is amplified by the lobe to a
/// relative error ≈ n·δc/c ≤ 1024 · 4e-16 / 0.5 ≈ 1e-12 wherever cos^n is above 1e-300
/// (c ≥ 0.5 at n = 1024); below 1e-300 values are compared absolutely (subnormals).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-300
}

/// V near the mirror direction of L, at an angle that keeps the lobe non-negligible.
fn near_mirror(l: [f64; 3], nrm: [f64; 3], d: [f64; 3], eps: f64) -> Option<[f64; 3]> {
    let nl = l[0] * nrm[0] + l[1] * nrm[1] + l[2] * nrm[2];
    let r = [
        2.0 * nl * nrm[0] - l[0],
        2.0 * nl * nrm[1] - l[1],
        2.0 * nl * nrm[2] - l[2],
    ];
    unit(r[0] + eps * d[0], r[1] + eps * d[1], r[2] + eps * d[2])
}

proptest! {
    #[test]
    fn helmholtz_reciprocity_random(
        model in arb_model(), kind in arb_kind(), n in 16.0..=1024.0f64,
        l in arb_unit(), v in arb_unit(), nrm in arb_unit(),
        flip_l in any::<bool>(), flip_v in any::<bool>(),
    ) {
        let nl: f64 = (0..3).map(|i| l[i] * nrm[i]).sum();
        let nv: f64 = (0..3).map(|i| v[i] * nrm[i]).sum();
        // Put L and V in the upper hemisphere unless asked not to.
        let l = if (nl < 0.0) != flip_l { l.map(|x| -x) } else { l };
        let v = if (nv < 0.0) != flip_v { v.map(|x| -x) } else { v };
        let coef = exact_coef(model, 64.0);
        let a = brdf(model, coef, n, kind, l, v, nrm);
        let b = brdf(model, coef, n, kind, v, l, nrm);
        prop_assert!(close(a, b), "{model} {kind:?} n={n}: {a} vs {b}");
        prop_assert!(a >= 0.0);
    }

    #[test]
    fn helmholtz_reciprocity_in_the_lobe(
        model in arb_model(), kind in arb_kind(), n in 16.0..=1024.0f64,
        l in arb_unit(), d in arb_unit(), nrm in arb_unit(), t in 0.0..6.0f64,
    ) {
        let nl: f64 = (0..3).map(|i| l[i] * nrm[i]).sum();
        let l = if nl < 0.0 { l.map(|x| -x) } else { l };
        if let Some(v) = near_mirror(l, nrm, d, t / n.sqrt()) {
            let a = brdf(model, 1.0, n, kind, l, v, nrm);
            let b = brdf(model, 1.0, n, kind, v, l, nrm);
            prop_assert!(close(a, b), "{model} {kind:?} n={n}: {a} vs {b}");
        }
    }

    #[test]
    fn cs16_cosine_domain_matches_angle_domain(theta in 0.0..=FRAC_PI_2, n in 16.0..=1024.0f64) {
        // cos θ carries an absolute error ≤ 1.1e-16; the base multiplies it by n/16 ≤ 64 and
        // the 16th power by ≤ 16: |error| ≤ 16 · 64 · 1.1e-16 ≈ 1.2e-13.
        let a = cs16(theta.cos(), n);
        let b = cs16_theta(theta, n, Clamp::Exact);
        prop_assert!((a - b).abs() < 2e-13, "θ={theta} n={n}: {a} vs {b}");
        prop_assert!((0.0..=1.0).contains(&b));
    }

    #[test]
    fn lobes_decrease_with_angle(t1 in 0.0..=FRAC_PI_2, t2 in 0.0..=FRAC_PI_2, n in 16.0..=1024.0f64) {
        let (lo, hi) = if t1 <= t2 { (t1, t2) } else { (t2, t1) };
        prop_assert!(cs16_theta(lo, n, Clamp::Exact) >= cs16_theta(hi, n, Clamp::Exact));
        prop_assert!(cos_n(lo.cos(), n) >= cos_n(hi.cos(), n));
    }
}
