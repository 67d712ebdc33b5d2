//! f64 truth: `cos^n`, `cs_16` (exact and paper clamps), the six lobes of the paper,
//! their classical and paper normalization coefficients and the normalization integrals.
//!
//! Invariant: this module never sees a fixed-point type; it is the yardstick the
//! bit-accurate datapath is measured against.

mod model;

pub use model::Model;

/// Which clamp `cs_16` uses when it is evaluated from an angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clamp {
    /// θ_cr = arccos(1 − 16/n): the base `1 − (n/16)(1 − cos θ)` reaches 0 exactly there.
    Exact,
    /// The paper's cheaper θ_cr ≈ 6/√n.
    Paper,
}

/// `cos^n` for a cosine `c`, with negative cosines clamped to 0.
pub fn cos_n(c: f64, n: f64) -> f64 {
    let _ = (c, n);
    todo!()
}

/// `cs_16(x, n) = max(0, 1 − (n/16)(1 − x))^16` for a cosine `x` (the exact clamp, in the
/// cosine domain: exactly what the datapath computes).
pub fn cs16(x: f64, n: f64) -> f64 {
    let _ = (x, n);
    todo!()
}

/// `1 − cos θ` without cancellation: `2·sin²(θ/2)`.
pub fn one_minus_cos(theta: f64) -> f64 {
    let _ = theta;
    todo!()
}

/// `cs_16` from an angle θ in [0, π/2], with the given clamp.
pub fn cs16_theta(theta: f64, n: f64, clamp: Clamp) -> f64 {
    let _ = (theta, n, clamp);
    todo!()
}

/// A coefficient of the linear form `coef(n) = (a·n + b) / (scale·π)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    pub a: f64,
    pub b: f64,
    pub scale: f64,
}

impl Linear {
    /// `(a·n + b) / (scale·π)`.
    pub fn eval(&self, n: f64) -> f64 {
        (self.a * n + self.b) / (self.scale * std::f64::consts::PI)
    }
    /// The slope `a / (scale·π)`.
    pub fn slope(&self) -> f64 {
        self.a / (self.scale * std::f64::consts::PI)
    }
    /// The intercept `b / (scale·π)`.
    pub fn intercept(&self) -> f64 {
        self.b / (self.scale * std::f64::consts::PI)
    }
}

/// The paper's coefficient for the cs_16 lobe of `model`.
pub fn paper_linear(model: Model) -> Linear {
    let _ = model;
    todo!()
}

/// The classical coefficient for `cos^n`, when it is linear in n (Phong, modified Phong, NDF,
/// heightfield); `None` for the two Blinn-Phong RDF models.
pub fn classical_linear(model: Model) -> Option<Linear> {
    let _ = model;
    todo!()
}

/// The classical closed-form coefficient for `cos^n` of `model` at exponent n.
pub fn classical_coef(model: Model, n: f64) -> f64 {
    let _ = (model, n);
    todo!()
}

/// Which lobe a normalization integral integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LobeKind {
    CosN,
    Cs16(Clamp),
}

/// The polar integral Int(n) of `model`'s lobe (the azimuth gives the 2π):
/// `coef(n) · 2π · Int(n) = 1` defines the normalizing coefficient.
pub fn lobe_integral(model: Model, n: f64, kind: LobeKind) -> f64 {
    let _ = (model, n, kind);
    todo!()
}

/// `1 / (2π · Int(n))` for the cs_16 lobe with the exact clamp.
pub fn exact_coef(model: Model, n: f64) -> f64 {
    1.0 / (2.0 * std::f64::consts::PI * lobe_integral(model, n, LobeKind::Cs16(Clamp::Exact)))
}

/// The cosine the model's lobe is a power of: R·V for the Phong models (R the mirror of L about
/// N), N·H for the Blinn models (H the normalized halfway vector), clamped to [0, 1].
pub fn lobe_cosine(model: Model, l: [f64; 3], v: [f64; 3], n: [f64; 3]) -> f64 {
    let _ = (model, l, v, n);
    todo!()
}

/// The BRDF value `coef · lobe(lobe_cosine)` of `model` for unit vectors L, V, N (zero when L
/// or V is below the surface). The N·L factor of the rendering equation is not part of it.
pub fn brdf(
    model: Model,
    coef: f64,
    n: f64,
    kind: LobeKind,
    l: [f64; 3],
    v: [f64; 3],
    nrm: [f64; 3],
) -> f64 {
    let _ = (model, coef, n, kind, l, v, nrm);
    todo!()
}
