//! Tests of the paper reproduction: structure plus properties that a wrong computation breaks.

use glint::paper::{self, PaperReport};
use glint::reference::{self as r, Clamp, Model};
use std::sync::OnceLock;

fn report() -> &'static PaperReport {
    static R: OnceLock<PaperReport> = OnceLock::new();
    R.get_or_init(paper::reproduce)
}

/// Residual of (a·n + b)/(scale·π) at n, computed here from the reference directly.
fn res_at(model: Model, a: f64, b: f64, n: f64) -> f64 {
    let scale = r::paper_linear(model).scale;
    r::Linear { a, b, scale }.eval(n) / r::exact_coef(model, n) - 1.0
}

#[test]
fn structure_and_json_keys() {
    let rep = report();
    let models: Vec<Model> = rep.models.iter().map(|m| m.model).collect();
    assert_eq!(models, Model::ALL.to_vec());
    let v = serde_json::to_value(rep).unwrap();
    for m in v["models"].as_array().unwrap() {
        for key in [
            "model",
            "paper",
            "recomputed",
            "paper_coef_res",
            "paper_claim_max_res",
        ] {
            assert!(!m[key].is_null(), "missing {key}");
        }
        assert!(m["reproduced"].is_boolean());
        assert!(m["paper"]["scale"].is_number() && m["recomputed"]["b"].is_number());
        assert!(m["paper_coef_res"]["max"].is_number() && m["paper_coef_res"]["min"].is_number());
    }
    for c in ["exact_clamp", "paper_clamp"] {
        assert!(v["delta"][c]["max"].is_number() && v["delta"][c]["min"].is_number());
    }
    for c in v["claims"].as_array().unwrap() {
        for key in ["figure", "claimed", "measured", "reproduced", "note"] {
            assert!(!c[key].is_null(), "claim missing {key}");
        }
    }
    // One claim per model plus the Δ claims.
    assert!(rep.claims.len() >= 6 + 2);
    let md = rep.to_markdown();
    for m in Model::ALL {
        assert!(md.contains(m.name()));
    }
}

#[test]
fn paper_coefficients_and_claims_are_the_papers() {
    for m in &report().models {
        let p = r::paper_linear(m.model);
        assert_eq!((m.paper.a, m.paper.b, m.paper.scale), (p.a, p.b, p.scale));
        assert_eq!(m.paper_claim_max_res, paper::paper_claim_max_res(m.model));
    }
}

#[test]
fn residual_range_contains_independent_spot_checks() {
    for m in &report().models {
        assert!(m.paper_coef_res.min <= m.paper_coef_res.max);
        for n in [16.0, 17.0, 54.0, 55.0, 100.0, 777.0, 1024.0] {
            let x = res_at(m.model, m.paper.a, m.paper.b, n);
            assert!(
                x <= m.paper_coef_res.max + 1e-12 && x >= m.paper_coef_res.min - 1e-12,
                "{}: res({n}) = {x} outside [{}, {}]",
                m.model,
                m.paper_coef_res.min,
                m.paper_coef_res.max
            );
        }
        // The extrema are attained where reported.
        let at = res_at(
            m.model,
            m.paper.a,
            m.paper.b,
            m.paper_coef_res.argmax_n as f64,
        );
        assert!((at - m.paper_coef_res.max).abs() < 1e-12);
        // The verdict follows the stated rule.
        let measured = m.paper_coef_res.max.abs().max(m.paper_coef_res.min.abs());
        assert_eq!(
            m.reproduced,
            measured <= paper::RES_FACTOR * m.paper_claim_max_res
        );
    }
}

#[test]
fn fits_are_optimal_for_their_objectives() {
    for m in &report().models {
        let by = |s: &str| m.fits.iter().find(|f| f.objective.contains(s)).unwrap();
        let (ols, rel, mm) = (by("ordinary"), by("relative"), by("minimax"));
        // Each fit is at least as good as the paper's constants and the other fits on its own
        // objective. Slack: 1e-9 relative, plus 1e-20 absolute for the sums of squares — each
        // residual carries ≈ 1e-13 of quadrature/rounding noise, so 1009 of them sum to ≲ 1e-23,
        // which matters only for the Phong fits that are exact up to that noise. The coefficient
        // errors are in units of a (coef up to ≈ 1100), hence 1e-14 absolute there.
        let slack = 1.0 + 1e-9;
        assert!(ols.sum_sq_coef_err <= m.paper_sum_sq_coef_err * slack + 1e-14);
        assert!(ols.sum_sq_coef_err <= rel.sum_sq_coef_err * slack + 1e-14);
        assert!(rel.sum_sq_res <= m.paper_sum_sq_res * slack + 1e-20);
        assert!(rel.sum_sq_res <= ols.sum_sq_res * slack + 1e-20);
        assert!(mm.res.max_abs() <= m.measured_max_abs_res * slack + 1e-12);
        assert!(mm.res.max_abs() <= rel.res.max_abs() * slack + 1e-12);
        assert!(mm.res.max_abs() <= ols.res.max_abs() * slack + 1e-12);
        assert_eq!((m.recomputed.a, m.recomputed.b), (rel.a, rel.b));
        // The same comparison on a subsample, with residuals computed here independently.
        let ss = |a: f64, b: f64| -> f64 {
            (16..=1024)
                .step_by(8)
                .map(|n| res_at(m.model, a, b, n as f64).powi(2))
                .sum()
        };
        assert!(ss(rel.a, rel.b) <= ss(m.paper.a, m.paper.b) * slack + 1e-20);
    }
}

#[test]
fn phong_fit_is_the_analytic_17_over_16() {
    // Int(n) = 16/(17n) for the exact clamp, so coef = (17/16)·n/(2π) exactly.
    for model in [Model::Phong, Model::BlinnPhongNdf] {
        let m = report().models.iter().find(|m| m.model == model).unwrap();
        assert!((m.recomputed.a - 17.0 / 16.0).abs() < 1e-9);
        assert!(m.recomputed.b.abs() < 1e-7);
        let want = 1.063 / (17.0 / 16.0) - 1.0;
        assert!((m.paper_coef_res.max - want).abs() < 1e-12);
        assert!((m.paper_coef_res.min - want).abs() < 1e-12);
    }
}

#[test]
fn delta_extrema_bound_independent_samples() {
    let d = &report().delta;
    // cs_16 ≤ cos^n (Bernoulli), so Δ ≥ 0 up to rounding, and its maximum is positive.
    assert!(d.exact_clamp.min > -1e-12 && d.exact_clamp.max > 0.0);
    // The clamps differ by at most (1/8)^16 < 1e-14.
    assert!((d.exact_clamp.max - d.paper_clamp.max).abs() < 1e-14);
    assert!((d.exact_clamp.min - d.paper_clamp.min).abs() < 1e-14);
    // Every independently sampled Δ lies within the reported extrema.
    let mut seed = 0x2545F4914F6CDD1Du64;
    for _ in 0..20000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let n = 16 + (seed % 1009) as u32;
        let theta = (seed >> 20) as f64 / (1u64 << 44) as f64 * std::f64::consts::FRAC_PI_2;
        for (clamp, rg) in [
            (Clamp::Exact, &d.exact_clamp),
            (Clamp::Paper, &d.paper_clamp),
        ] {
            let x = r::cos_n(theta.cos(), n as f64) - r::cs16_theta(theta, n as f64, clamp);
            // powf(cos θ, n) carries ≈ n·1e-16 relative error: 1e-12 slack.
            assert!(
                x <= rg.max + 1e-12 && x >= rg.min - 1e-12,
                "θ={theta} n={n}: {x}"
            );
        }
    }
    // The maximum is attained where reported.
    let at = d.exact_clamp.argmax;
    let x = paper::delta(at.theta, at.n as f64, Clamp::Exact);
    assert_eq!(x, d.exact_clamp.max);
    // And it is near the large-n limit max over t of e^{−t²/2} − (1 − t²/32)^16 (from below).
    let lim = (0..100000)
        .map(|j| {
            let t = j as f64 * 1e-4;
            (-t * t / 2.0).exp() - (1.0 - t * t / 32.0).max(0.0).powi(16)
        })
        .fold(0.0, f64::max);
    assert!(d.exact_clamp.max <= lim + 1e-6 && d.exact_clamp.max > 0.95 * lim);
}

#[test]
fn write_produces_both_files() {
    let dir = std::env::temp_dir().join(format!("glint-paper-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    paper::write(&dir).unwrap();
    let json = std::fs::read_to_string(dir.join("paper.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["models"].as_array().unwrap().len(), 6);
    let md = std::fs::read_to_string(dir.join("paper.md")).unwrap();
    assert!(md.starts_with("# "));
    assert!(!dir.join("paper.json.tmp").exists() && !dir.join("paper.md.tmp").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
