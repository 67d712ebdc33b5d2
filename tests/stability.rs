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
fn reflectance_bound(p: &Pipeline, n: u32) -> f64 {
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
