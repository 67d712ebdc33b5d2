//! Reproduction of the paper's figures from the f64 reference alone (no fixed-point code).
//!
//! For each of the six models: the paper's coefficient, recomputed least-squares fits of the
//! same linear form `(a·n + b)/(scale·π)` to the exact coefficient `1/(2π·Int_cs16(n))`, the
//! residual of the paper's coefficient over n = 16..=1024 and whether it matches the paper's
//! claimed maximum. Then the extrema of `Δ(θ, n) = cos^n θ − cs_16(θ, n)` for both clamps, a few
//! further checkable statements of the paper, and a verdict for each.
//!
//! ```no_run
//! let report = glint::paper::reproduce();
//! println!("{}", report.to_markdown());
//! glint::paper::write(std::path::Path::new("out")).unwrap();
//! ```

use crate::reference::{self as r, Clamp, LobeKind, Model};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write as _;
use std::path::Path;

/// Smallest exponent of the paper's range.
pub const N_MIN: u32 = 16;
/// Largest exponent of the paper's range.
pub const N_MAX: u32 = 1024;
/// The paper's claimed maximum of Δ(θ, n).
pub const CLAIM_DELTA_MAX: f64 = 1.7e-2;
/// The paper's claimed minimum of Δ(θ, n).
pub const CLAIM_DELTA_MIN: f64 = -9.7e-3;
/// A residual claim is reproduced when the measured max |res| is at most this factor times the
/// claim (so a claim that holds as a bound also counts).
pub const RES_FACTOR: f64 = 1.5;
/// A Δ extremum is reproduced when it is within this relative distance of the claim (the
/// paper prints two significant digits).
pub const DELTA_REL_TOL: f64 = 0.1;

/// The paper's claimed maximum residual of its coefficient for `model` ("as Phong" and "as
/// modified Phong" resolved).
///
/// ```
/// use glint::paper::paper_claim_max_res;
/// use glint::reference::Model;
/// assert_eq!(paper_claim_max_res(Model::BlinnPhongNdf), paper_claim_max_res(Model::Phong));
/// ```
pub fn paper_claim_max_res(model: Model) -> f64 {
    match model {
        Model::Phong | Model::BlinnPhongNdf => 4.7e-4,
        Model::PhongModified | Model::BlinnPhongHeightfield => 1.3e-3,
        Model::BlinnPhong => 1.5e-3,
        Model::BlinnPhongModified => 9.5e-3,
    }
}

/// A coefficient `(a·n + b)/(scale·π)`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Coef {
    /// Slope numerator.
    pub a: f64,
    /// Intercept numerator.
    pub b: f64,
    /// Denominator `scale·π`.
    pub scale: f64,
}

/// Slope and intercept numerators of a fit (the scale is the paper's for the model).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Ab {
    /// Slope numerator.
    pub a: f64,
    /// Intercept numerator.
    pub b: f64,
}

/// Extrema of a residual over n = 16..=1024.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Range {
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// n of the largest value.
    pub argmax_n: u32,
    /// n of the smallest value.
    pub argmin_n: u32,
}

impl Range {
    /// `max(|max|, |min|)`.
    pub fn max_abs(&self) -> f64 {
        self.max.abs().max(self.min.abs())
    }
}

/// One least-squares (or minimax) fit of the linear form to the exact coefficient.
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    /// What the fit minimizes.
    pub objective: String,
    /// Slope numerator.
    pub a: f64,
    /// Intercept numerator.
    pub b: f64,
    /// Residual `fit(n)·2π·Int(n) − 1` (exact clamp).
    pub res: Range,
    /// `Σ res(n)²` over the range.
    pub sum_sq_res: f64,
    /// `Σ (fit(n) − coef(n))²` over the range (coef in units of 1/(scale·π)).
    pub sum_sq_coef_err: f64,
}

/// The report for one model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelReport {
    /// The model.
    pub model: Model,
    /// The paper's coefficient.
    pub paper: Coef,
    /// The recomputed fit that is compared with the paper (`recomputed_objective`).
    pub recomputed: Ab,
    /// What `recomputed` minimizes.
    pub recomputed_objective: String,
    /// All fits computed (ordinary LS on coef, LS on the relative residual, minimax).
    pub fits: Vec<Fit>,
    /// Residual of the paper's coefficient against cs_16 with the exact clamp (primary).
    pub paper_coef_res: Range,
    /// Residual of the paper's coefficient against cs_16 with the paper's 6/√n clamp.
    pub paper_coef_res_paper_clamp: Range,
    /// `Σ res(n)²` of the paper's coefficient (exact clamp).
    pub paper_sum_sq_res: f64,
    /// `Σ (paper(n) − coef(n))²` (coef in units of 1/(scale·π)).
    pub paper_sum_sq_coef_err: f64,
    /// The paper's claimed maximum residual.
    pub paper_claim_max_res: f64,
    /// Measured max |res| of the paper's coefficient (exact clamp).
    pub measured_max_abs_res: f64,
    /// `measured_max_abs_res ≤ RES_FACTOR · paper_claim_max_res`.
    pub reproduced: bool,
    /// Diagnosis.
    pub note: String,
}

/// Where an extremum of Δ lies.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct At {
    /// The angle θ (rad).
    pub theta: f64,
    /// The exponent n.
    pub n: u32,
}

/// Extrema of Δ(θ, n) over θ ∈ [0, π/2], n = 16..=1024.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DeltaRange {
    /// max Δ.
    pub max: f64,
    /// min Δ.
    pub min: f64,
    /// Where max Δ is attained.
    pub argmax: At,
    /// Where min Δ is attained.
    pub argmin: At,
}

/// Δ for both clamps, with the paper's claims.
#[derive(Debug, Clone, Serialize)]
pub struct DeltaReport {
    /// With θ_cr = arccos(1 − 16/n).
    pub exact_clamp: DeltaRange,
    /// With θ_cr = 6/√n.
    pub paper_clamp: DeltaRange,
    /// The paper's max Δ.
    pub claim_max: f64,
    /// The paper's min Δ.
    pub claim_min: f64,
    /// sup over θ, n of |cs_16(paper clamp) − cs_16(exact clamp)|.
    pub clamp_perturbation_max: f64,
}

/// One statement of the paper and its check.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// What is claimed.
    pub figure: String,
    /// The paper's value.
    pub claimed: f64,
    /// The measured value.
    pub measured: f64,
    /// Verdict.
    pub reproduced: bool,
    /// Why, and the likely cause of a mismatch.
    pub note: String,
}

/// Everything [`reproduce`] computes.
#[derive(Debug, Clone, Serialize)]
pub struct PaperReport {
    /// Exponent range `[16, 1024]`.
    pub n_range: [u32; 2],
    /// The verdict rules.
    pub rules: Vec<String>,
    /// One entry per model, in the paper's order.
    pub models: Vec<ModelReport>,
    /// The Δ(θ, n) extrema.
    pub delta: DeltaReport,
    /// Every checked statement.
    pub claims: Vec<Claim>,
}

fn ns() -> impl Iterator<Item = u32> {
    N_MIN..=N_MAX
}

fn range_of(vals: &[f64]) -> Range {
    let mut r = Range {
        max: f64::NEG_INFINITY,
        min: f64::INFINITY,
        argmax_n: N_MIN,
        argmin_n: N_MIN,
    };
    for (n, &v) in ns().zip(vals) {
        if v > r.max {
            r.max = v;
            r.argmax_n = n;
        }
        if v < r.min {
            r.min = v;
            r.argmin_n = n;
        }
    }
    r
}

/// Per-model data: `y[n] = coef_exact(n)·scale·π` (so the fit is `a·n + b ≈ y`).
struct Data {
    scale: f64,
    y: Vec<f64>,
    int_exact: Vec<f64>,
    int_paper: Vec<f64>,
}

impl Data {
    fn new(model: Model) -> Data {
        let scale = r::paper_linear(model).scale;
        let ints: Vec<(f64, f64)> = (N_MIN..=N_MAX)
            .into_par_iter()
            .map(|n| {
                let n = n as f64;
                (
                    r::lobe_integral(model, n, LobeKind::Cs16(Clamp::Exact)),
                    r::lobe_integral(model, n, LobeKind::Cs16(Clamp::Paper)),
                )
            })
            .collect();
        let int_exact: Vec<f64> = ints.iter().map(|p| p.0).collect();
        let int_paper: Vec<f64> = ints.iter().map(|p| p.1).collect();
        let y = int_exact
            .iter()
            .map(|&i| scale * PI / (2.0 * PI * i))
            .collect();
        Data {
            scale,
            y,
            int_exact,
            int_paper,
        }
    }

    fn res(&self, a: f64, b: f64, ints: &[f64]) -> Vec<f64> {
        let lin = r::Linear {
            a,
            b,
            scale: self.scale,
        };
        ns().zip(ints)
            .map(|(n, &i)| lin.eval(n as f64) * 2.0 * PI * i - 1.0)
            .collect()
    }

    fn fit(&self, objective: &str, a: f64, b: f64) -> Fit {
        let res = self.res(a, b, &self.int_exact);
        Fit {
            objective: objective.to_string(),
            a,
            b,
            res: range_of(&res),
            sum_sq_res: res.iter().map(|x| x * x).sum(),
            sum_sq_coef_err: self.sum_sq_coef_err(a, b),
        }
    }

    fn sum_sq_coef_err(&self, a: f64, b: f64) -> f64 {
        ns().zip(&self.y)
            .map(|(n, &y)| (a * n as f64 + b - y).powi(2))
            .sum()
    }

    /// Least squares of `a·u + b·v ≈ t`; returns (a, b). Modified Gram–Schmidt on the two
    /// columns (stable, unlike the normal equations, whose conditioning is squared).
    fn lsq2(rows: impl Iterator<Item = (f64, f64, f64)>) -> (f64, f64) {
        let (u, (v, t)): (Vec<f64>, (Vec<f64>, Vec<f64>)) =
            rows.map(|(u, v, t)| (u, (v, t))).unzip();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
        let r11 = dot(&u, &u).sqrt();
        let q1: Vec<f64> = u.iter().map(|x| x / r11).collect();
        let r12 = dot(&q1, &v);
        let v2: Vec<f64> = v.iter().zip(&q1).map(|(x, q)| x - r12 * q).collect();
        let r22 = dot(&v2, &v2).sqrt();
        let q2: Vec<f64> = v2.iter().map(|x| x / r22).collect();
        let c1 = dot(&q1, &t);
        let t2: Vec<f64> = t.iter().zip(&q1).map(|(x, q)| x - c1 * q).collect();
        let c2 = dot(&q2, &t2);
        let b = c2 / r22;
        ((c1 - r12 * b) / r11, b)
    }

    /// Ordinary least squares on the coefficient: min Σ (a·n + b − y_n)².
    fn ols(&self) -> (f64, f64) {
        // Centre n for conditioning: y ≈ a·(n − n̄) + b'.
        let nbar = ns().map(|n| n as f64).sum::<f64>() / self.y.len() as f64;
        let (a, b1) = Self::lsq2(ns().zip(&self.y).map(|(n, &y)| (n as f64 - nbar, 1.0, y)));
        (a, b1 - a * nbar)
    }

    /// Least squares on the relative residual: min Σ ((a·n + b)/y_n − 1)² = Σ res(n)².
    fn relative(&self) -> (f64, f64) {
        Self::lsq2(
            ns().zip(&self.y)
                .map(|(n, &y)| (n as f64 / y, 1.0 / y, 1.0)),
        )
    }

    /// Minimax on the relative residual: min max |res(n)|. With b = a·β, the best a for a
    /// given β is 2/(max u + min u), u_n = (n + β)/y_n, leaving max |res| = (M − m)/(M + m);
    /// β is found by a grid search and golden-section refinement.
    fn minimax(&self) -> (f64, f64) {
        let eval = |beta: f64| {
            let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
            for (n, &y) in ns().zip(&self.y) {
                let u = (n as f64 + beta) / y;
                hi = hi.max(u);
                lo = lo.min(u);
            }
            ((hi - lo) / (hi + lo), 2.0 / (hi + lo))
        };
        let (lo, hi, steps) = (-10.0, 20.0, 600);
        let h = (hi - lo) / steps as f64;
        let best = (0..=steps)
            .map(|k| lo + h * k as f64)
            .min_by(|&x, &y| eval(x).0.total_cmp(&eval(y).0))
            .unwrap_or(0.0);
        let beta = golden_min(|b| eval(b).0, best - h, best + h, 1e-12);
        let a = eval(beta).1;
        (a, a * beta)
    }
}

/// Golden-section minimum of a unimodal `f` on [a, b].
fn golden_min<F: Fn(f64) -> f64>(f: F, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

fn e3(x: f64) -> String {
    format!("{x:.3e}")
}

fn model_report(model: Model) -> ModelReport {
    let d = Data::new(model);
    let p = r::paper_linear(model);
    let (oa, ob) = d.ols();
    let (ra, rb) = d.relative();
    let (ma, mb) = d.minimax();
    let fits = vec![
        d.fit("ordinary least squares on coef(n)", oa, ob),
        d.fit("least squares on the relative residual res(n)", ra, rb),
        d.fit("minimax of |res(n)|", ma, mb),
    ];
    let res = d.res(p.a, p.b, &d.int_exact);
    let paper_coef_res = range_of(&res);
    let paper_coef_res_paper_clamp = range_of(&d.res(p.a, p.b, &d.int_paper));
    let claim = paper_claim_max_res(model);
    let measured = paper_coef_res.max_abs();
    let reproduced = measured <= RES_FACTOR * claim;

    // Diagnosis.
    let mut note = String::new();
    let closest = fits
        .iter()
        .min_by(|x, y| {
            let dx = (x.res.max_abs() / claim).ln().abs();
            let dy = (y.res.max_abs() / claim).ln().abs();
            dx.total_cmp(&dy)
        })
        .expect("three fits");
    let _ = write!(
        note,
        "Printed coefficient: res ∈ [{}, {}] (max |res| {} at n = {}) vs claimed {}. ",
        e3(paper_coef_res.min),
        e3(paper_coef_res.max),
        e3(measured),
        if paper_coef_res.max.abs() >= paper_coef_res.min.abs() {
            paper_coef_res.argmax_n
        } else {
            paper_coef_res.argmin_n
        },
        e3(claim)
    );
    let _ = write!(
        note,
        "Fits to the exact coefficient (a, b; max |res|): OLS ({:.5}, {:.4}; {}), relative LS \
         ({:.5}, {:.4}; {}), minimax ({:.5}, {:.4}; {}){}. ",
        oa,
        ob,
        e3(fits[0].res.max_abs()),
        ra,
        rb,
        e3(fits[1].res.max_abs()),
        ma,
        mb,
        e3(fits[2].res.max_abs()),
        if !matches!(model, Model::Phong | Model::BlinnPhongNdf) {
            format!(
                "; the fit whose max |res| is closest to the claim is '{}' ({})",
                closest.objective,
                e3(closest.res.max_abs())
            )
        } else {
            String::new()
        },
    );
    match model {
        Model::Phong | Model::BlinnPhongNdf => {
            // Int = 16/(17n) exactly, so coef = 1.0625·n/(2π).
            let _ = write!(
                note,
                "Analytically Int(n) = 16/(17n) with the exact clamp, so coef = 1.0625·n/(2π) \
                 exactly; 1.063 is 1.0625 rounded half-up to 3 decimals and gives the constant \
                 residual 1.063/1.0625 − 1 = {}.",
                e3(1.063 / 1.0625 - 1.0)
            );
        }
        Model::PhongModified | Model::BlinnPhongHeightfield => {
            let _ = write!(
                note,
                "The printed form a·(n+1) forces b = a; the exact coefficient wants b ≈ {:.3} \
                 (relative LS), so the printed constant's residual peaks at small n. The claimed \
                 figure matches the residual of the unconstrained relative-LS fit ({}), so the \
                 paper most likely quoted the residual of its fit and then printed it rounded to \
                 the simpler form 1.063·(n+1).",
                rb,
                e3(fits[1].res.max_abs())
            );
        }
        Model::BlinnPhong => {
            let alt = range_of(&d.res(1.063, p.b, &d.int_exact));
            let _ = write!(
                note,
                "For n ≥ 55 Int(n) is exactly 4× the modified-Phong integral (the whole lobe lies \
                 inside θ/2 ≤ π/4), so the slope should be ≈ 1.0625 like every other model; the \
                 printed 1.068 overshoots by {:.2}% at large n. With a = 1.063 (same b) max |res| \
                 would be {}. Likely a misprint or extraction damage of the slope; the claim {} is \
                 not met by the printed constants, and only a minimax fit ({}) gets below it.",
                (p.a / oa - 1.0) * 100.0,
                e3(alt.max_abs()),
                e3(claim),
                e3(fits[2].res.max_abs())
            );
        }
        Model::BlinnPhongModified => {
            let meets: Vec<&str> = fits
                .iter()
                .filter(|f| f.res.max_abs() <= claim)
                .map(|f| f.objective.as_str())
                .collect();
            let _ = write!(
                note,
                "The printed coefficient is {:.1}% to {:.1}% off everywhere (negative: it \
                 under-normalizes, so the lobe reflects more than it receives). The intercept 4.8 \
                 matches the OLS fit's b = {:.2}, the slope 1.027 does not (OLS a = {:.4}): the \
                 slope is most likely a misprint or extraction damage. Fits meeting the claim: \
                 {}. The exact coefficient is not linear in n below n ≈ 55, where the lobe is cut \
                 at θ/2 = π/4, which is what keeps the least-squares fits' residual large at small \
                 n.",
                paper_coef_res.min * 100.0,
                paper_coef_res.max * 100.0,
                ob,
                oa,
                if meets.is_empty() {
                    "none".to_string()
                } else {
                    meets.join(", ")
                }
            );
        }
    }

    ModelReport {
        model,
        paper: Coef {
            a: p.a,
            b: p.b,
            scale: p.scale,
        },
        recomputed: Ab { a: ra, b: rb },
        recomputed_objective: fits[1].objective.clone(),
        paper_sum_sq_res: res.iter().map(|x| x * x).sum(),
        paper_sum_sq_coef_err: d.sum_sq_coef_err(p.a, p.b),
        fits,
        paper_coef_res,
        paper_coef_res_paper_clamp,
        paper_claim_max_res: claim,
        measured_max_abs_res: measured,
        reproduced,
        note,
    }
}

/// Δ(θ, n) = cos^n θ − cs_16(θ, n) with the given clamp; cos^n from `ln_1p` for precision.
pub fn delta(theta: f64, n: f64, clamp: Clamp) -> f64 {
    (n * (-r::one_minus_cos(theta)).ln_1p()).exp() - r::cs16_theta(theta, n, clamp)
}

/// Grid points per n for the Δ search (over [0, min(π/2, 12/√n)], beyond which both lobes are
/// below e^(−72)).
const DELTA_GRID: usize = 1200;

/// (max, θ_max, min, θ_min) of Δ(·, n) by a dense grid and golden-section refinement.
fn delta_extrema(n: u32, clamp: Clamp) -> (f64, f64, f64, f64) {
    let nf = n as f64;
    let end = (12.0 / nf.sqrt()).min(FRAC_PI_2);
    let h = end / DELTA_GRID as f64;
    let vals: Vec<f64> = (0..=DELTA_GRID)
        .map(|j| delta(h * j as f64, nf, clamp))
        .collect();
    let (mut jmax, mut jmin) = (0, 0);
    for (j, &v) in vals.iter().enumerate() {
        if v > vals[jmax] {
            jmax = j;
        }
        if v < vals[jmin] {
            jmin = j;
        }
    }
    let refine = |j: usize, sign: f64| {
        let a = h * j.saturating_sub(1) as f64;
        let b = (h * (j + 1) as f64).min(end);
        let t = golden_min(|t| -sign * delta(t, nf, clamp), a, b, 1e-13);
        let (vt, vj) = (delta(t, nf, clamp), vals[j]);
        if sign * vt >= sign * vj {
            (vt, t)
        } else {
            (vj, h * j as f64)
        }
    };
    let (mx, tmx) = refine(jmax, 1.0);
    let (mn, tmn) = refine(jmin, -1.0);
    (mx, tmx, mn, tmn)
}

fn delta_range(clamp: Clamp) -> DeltaRange {
    let per_n: Vec<(u32, (f64, f64, f64, f64))> = (N_MIN..=N_MAX)
        .into_par_iter()
        .map(|n| (n, delta_extrema(n, clamp)))
        .collect();
    let mut out = DeltaRange {
        max: f64::NEG_INFINITY,
        min: f64::INFINITY,
        argmax: At {
            theta: 0.0,
            n: N_MIN,
        },
        argmin: At {
            theta: 0.0,
            n: N_MIN,
        },
    };
    for (n, (mx, tmx, mn, tmn)) in per_n {
        if mx > out.max {
            out.max = mx;
            out.argmax = At { theta: tmx, n };
        }
        if mn < out.min {
            out.min = mn;
            out.argmin = At { theta: tmn, n };
        }
    }
    out
}

/// sup over θ of |cs_16(paper) − cs_16(exact)| for exponent n: the two differ only between the
/// two critical angles, where the difference is |base|^16 and largest at θ = 6/√n.
fn clamp_perturbation(n: f64) -> f64 {
    let base = 1.0 - n / 16.0 * r::one_minus_cos(6.0 / n.sqrt());
    base.powi(16)
}

fn delta_claim(figure: &str, claimed: f64, exact: f64, paper: f64, at: At) -> Claim {
    let sign_note = if claimed < 0.0 && exact > -1e-12 {
        " A negative minimum is impossible for this Δ: by Bernoulli's inequality \
         1 − k(1 − c) ≤ c^k for k = n/16 ≥ 1 and c ∈ [0, 1], so cs_16 ≤ cos^n everywhere (the \
         measured minimum is rounding noise). The paper's −9.7e-3 must refer to another \
         quantity (e.g. normalized lobes or a matched exponent), which the text does not \
         identify; not reproduced."
    } else {
        ""
    };
    let rel = |m: f64| (m - claimed).abs() / claimed.abs();
    let ok = rel(exact) <= DELTA_REL_TOL || rel(paper) <= DELTA_REL_TOL;
    let two_digits = |m: f64| format!("{m:.1e}") == format!("{claimed:.1e}");
    Claim {
        figure: figure.to_string(),
        claimed,
        measured: exact,
        reproduced: ok,
        note: format!(
            "exact clamp {} (θ = {:.4} rad, n = {}), paper clamp {}; relative distance to the claim \
             {:.1}% / {:.1}%; {} to the printed two digits. The clamps differ by at most \
             (1/8)^16 ≈ 4e-15, so the clamp choice cannot explain any difference.{}",
            e3(exact),
            at.theta,
            at.n,
            e3(paper),
            rel(exact) * 100.0,
            rel(paper) * 100.0,
            if two_digits(exact) {
                "equal"
            } else {
                "not equal"
            },
            sign_note
        ),
    }
}

/// Compute everything. Runs in well under a second in a release build.
pub fn reproduce() -> PaperReport {
    let models: Vec<ModelReport> = Model::ALL.iter().map(|&m| model_report(m)).collect();
    let (exact_clamp, paper_clamp) =
        rayon::join(|| delta_range(Clamp::Exact), || delta_range(Clamp::Paper));
    let (pert, pert_n) = ns()
        .map(|n| (clamp_perturbation(n as f64), n))
        .fold((0.0, N_MIN), |acc, x| if x.0 > acc.0 { x } else { acc });
    let delta = DeltaReport {
        exact_clamp,
        paper_clamp,
        claim_max: CLAIM_DELTA_MAX,
        claim_min: CLAIM_DELTA_MIN,
        clamp_perturbation_max: pert,
    };

    let mut claims = vec![
        delta_claim(
            "max Δ(θ, n) = cos^n θ − cs_16(θ, n), θ ∈ [0, π/2], n = 16..1024",
            CLAIM_DELTA_MAX,
            exact_clamp.max,
            paper_clamp.max,
            exact_clamp.argmax,
        ),
        delta_claim(
            "min Δ(θ, n), θ ∈ [0, π/2], n = 16..1024",
            CLAIM_DELTA_MIN,
            exact_clamp.min,
            paper_clamp.min,
            exact_clamp.argmin,
        ),
    ];
    let max_abs_delta = exact_clamp.max.abs().max(exact_clamp.min.abs());
    let ratio = pert / max_abs_delta;
    let int_pert = models
        .iter()
        .map(|m| {
            (m.paper_coef_res_paper_clamp.max - m.paper_coef_res.max)
                .abs()
                .max((m.paper_coef_res_paper_clamp.min - m.paper_coef_res.min).abs())
        })
        .fold(0.0, f64::max);
    claims.push(Claim {
        figure: "the 6/√n clamp perturbs cs_16 by an order of magnitude less than the \
                 approximation error (ratio ≤ 0.1)"
            .to_string(),
        claimed: 0.1,
        measured: ratio,
        reproduced: ratio <= 0.1,
        note: format!(
            "sup |cs_16(paper clamp) − cs_16(exact clamp)| = {} (at n = {pert_n}, θ → 6/√n: the \
             base there is ≈ 1 − 36/32 < 0 and its 16th power rebounds to ≈ (1/8)^16), vs max |Δ| \
             = {}: ratio {}. The residual extrema change by at most {} between the clamps. Holds, \
             by far more than an order of magnitude.",
            e3(pert),
            e3(max_abs_delta),
            e3(ratio),
            e3(int_pert)
        ),
    });
    for m in &models {
        claims.push(Claim {
            figure: format!(
                "max res of the paper's coefficient ({}·n + {})/({}π), {}",
                m.paper.a, m.paper.b, m.paper.scale, m.model
            ),
            claimed: m.paper_claim_max_res,
            measured: m.measured_max_abs_res,
            reproduced: m.reproduced,
            note: m.note.clone(),
        });
    }
    for (model, lo, hi) in [
        (Model::BlinnPhong, 2.0, 4.0),
        (Model::BlinnPhongModified, 6.0, 8.0),
    ] {
        let v: Vec<f64> = ns()
            .map(|n| 8.0 * PI * r::classical_coef(model, n as f64) - n as f64)
            .collect();
        let rg = range_of(&v);
        claims.push(Claim {
            figure: format!(
                "classical coefficient of {model} lies between (n+{lo})/(8π) and (n+{hi})/(8π)"
            ),
            claimed: hi,
            measured: rg.max,
            // 1e-9: 8π·coef − n is formed in floating point (≈ 1e-13 rounding at n = 1024).
            reproduced: rg.min >= lo - 1e-9 && rg.max <= hi + 1e-9,
            note: format!(
                "8π·coef(n) − n ranges over [{:.6}, {:.6}] for n = 16..1024 (closed form).",
                rg.min, rg.max
            ),
        });
    }

    PaperReport {
        n_range: [N_MIN, N_MAX],
        rules: vec![
            format!(
                "Residual res(n) = coef(n)·2π·Int(n) − 1 over integer n = 16..=1024, Int with the \
                 exact clamp (primary; the paper clamp is reported too). A residual claim is \
                 reproduced when the measured max |res| ≤ {RES_FACTOR} × the claim (a claim \
                 that holds as an upper bound counts)."
            ),
            "`recomputed` is the least-squares fit of (a·n + b)/(scale·π) that minimizes \
             Σ res(n)² (the paper's own quality measure); the ordinary least-squares fit on \
             coef(n) and the minimax fit of |res(n)| are listed too."
                .to_string(),
            format!(
                "Δ extrema: dense grid of {DELTA_GRID} points over θ ∈ [0, min(π/2, 12/√n)] for \
                 every integer n, refined by golden section around the grid extremes. A Δ claim is \
                 reproduced when the measured value is within {:.0}% of it (with either clamp).",
                DELTA_REL_TOL * 100.0
            ),
        ],
        models,
        delta,
        claims,
    }
}

impl PaperReport {
    /// A human-readable rendering of the report.
    pub fn to_markdown(&self) -> String {
        let yn = |b: bool| if b { "yes" } else { "**no**" };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Reproduction of the paper's figures\n\nf64 reference only, n = {}..={}.\n",
            self.n_range[0], self.n_range[1]
        );
        let _ = writeln!(s, "## Rules\n");
        for r in &self.rules {
            let _ = writeln!(s, "- {r}");
        }
        let _ = writeln!(s, "\n## Normalization coefficients\n");
        let _ = writeln!(
            s,
            "| model | paper (a, b, scale) | recomputed (a, b) | paper res, exact clamp [min, max] \
             | paper res, 6/√n clamp [min, max] | claimed max res | measured max abs res | reproduced |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for m in &self.models {
            let _ = writeln!(
                s,
                "| {} | ({}, {}, {}) | ({:.5}, {:.4}) | [{}, {}] | [{}, {}] | {} | {} | {} |",
                m.model,
                m.paper.a,
                m.paper.b,
                m.paper.scale,
                m.recomputed.a,
                m.recomputed.b,
                e3(m.paper_coef_res.min),
                e3(m.paper_coef_res.max),
                e3(m.paper_coef_res_paper_clamp.min),
                e3(m.paper_coef_res_paper_clamp.max),
                e3(m.paper_claim_max_res),
                e3(m.measured_max_abs_res),
                yn(m.reproduced)
            );
        }
        let _ = writeln!(s, "\n### All fits (exact clamp)\n");
        let _ = writeln!(
            s,
            "| model | objective | a | b | res min | res max | Σ res² |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for m in &self.models {
            for f in &m.fits {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.6} | {:.5} | {} | {} | {} |",
                    m.model,
                    f.objective,
                    f.a,
                    f.b,
                    e3(f.res.min),
                    e3(f.res.max),
                    e3(f.sum_sq_res)
                );
            }
            let _ = writeln!(
                s,
                "| {} | paper's printed constants | {} | {} | {} | {} | {} |",
                m.model,
                m.paper.a,
                m.paper.b,
                e3(m.paper_coef_res.min),
                e3(m.paper_coef_res.max),
                e3(m.paper_sum_sq_res)
            );
        }
        let d = &self.delta;
        let _ = writeln!(s, "\n## Δ(θ, n) = cos^n θ − cs_16(θ, n)\n");
        let _ = writeln!(s, "| clamp | max Δ (θ, n) | min Δ (θ, n) |");
        let _ = writeln!(s, "|---|---|---|");
        for (name, r) in [
            ("exact arccos(1 − 16/n)", &d.exact_clamp),
            ("paper 6/√n", &d.paper_clamp),
        ] {
            let _ = writeln!(
                s,
                "| {name} | {} ({:.4}, {}) | {} ({:.4}, {}) |",
                e3(r.max),
                r.argmax.theta,
                r.argmax.n,
                e3(r.min),
                r.argmin.theta,
                r.argmin.n
            );
        }
        let _ = writeln!(
            s,
            "| paper's claim | {} | {} |\n\nsup |cs_16(paper clamp) − cs_16(exact clamp)| = {}.",
            e3(d.claim_max),
            e3(d.claim_min),
            e3(d.clamp_perturbation_max)
        );
        let _ = writeln!(s, "\n## Claims\n");
        let _ = writeln!(s, "| figure | claimed | measured | reproduced |");
        let _ = writeln!(s, "|---|---|---|---|");
        for c in &self.claims {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                c.figure,
                e3(c.claimed),
                e3(c.measured),
                yn(c.reproduced)
            );
        }
        let _ = writeln!(s, "\n## Notes\n");
        for c in &self.claims {
            let _ = writeln!(s, "- **{}**: {}", c.figure, c.note);
        }
        s
    }
}

fn write_atomic(path: &Path, contents: &str) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}

/// Compute the report and write `paper.json` and `paper.md` into `dir` (created if missing),
/// each atomically (`NAME.tmp`, then rename).
pub fn write(dir: &Path) -> std::io::Result<()> {
    let report = reproduce();
    std::fs::create_dir_all(dir)?;
    let json = serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("paper.json"), &json)?;
    write_atomic(&dir.join("paper.md"), &report.to_markdown())
}
