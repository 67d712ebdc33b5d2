//! Normalization coefficients: the paper's linear fits and the classical closed forms.

use super::{Linear, Model};
use std::f64::consts::PI;

/// The paper's coefficient for the cs_16 lobe of `model`.
///
/// | model | coef(n) |
/// |---|---|
/// | Phong, Blinn-Phong NDF | 1.063·n/(2π) |
/// | Phong modified, Blinn-Phong heightfield | 1.063·(n+1)/(2π) |
/// | Blinn-Phong | (1.068·n + 0.96)/(8π) |
/// | Blinn-Phong modified | (1.027·n + 4.8)/(8π) |
///
/// ```
/// use glint::reference::{paper_linear, Linear, Model};
/// assert_eq!(paper_linear(Model::Phong), Linear { a: 1.063, b: 0.0, scale: 2.0 });
/// let c = paper_linear(Model::BlinnPhongModified).eval(100.0);
/// assert!((c - (1.027 * 100.0 + 4.8) / (8.0 * std::f64::consts::PI)).abs() < 1e-12);
/// ```
pub fn paper_linear(model: Model) -> Linear {
    let (a, b, scale) = match model {
        Model::Phong | Model::BlinnPhongNdf => (1.063, 0.0, 2.0),
        Model::PhongModified | Model::BlinnPhongHeightfield => (1.063, 1.063, 2.0),
        Model::BlinnPhong => (1.068, 0.96, 8.0),
        Model::BlinnPhongModified => (1.027, 4.8, 8.0),
    };
    Linear { a, b, scale }
}

/// The classical coefficient for `cos^n`, when it is linear in n (Phong, modified Phong, NDF,
/// heightfield); `None` for the two Blinn-Phong RDF models.
///
/// ```
/// use glint::reference::{classical_linear, Linear, Model};
/// assert_eq!(classical_linear(Model::Phong), Some(Linear { a: 1.0, b: 1.0, scale: 2.0 }));
/// assert_eq!(
///     classical_linear(Model::BlinnPhongHeightfield),
///     Some(Linear { a: 1.0, b: 2.0, scale: 2.0 })
/// );
/// assert_eq!(classical_linear(Model::BlinnPhong), None);
/// ```
pub fn classical_linear(model: Model) -> Option<Linear> {
    match model {
        Model::Phong | Model::BlinnPhongNdf => Some(Linear {
            a: 1.0,
            b: 1.0,
            scale: 2.0,
        }),
        Model::PhongModified | Model::BlinnPhongHeightfield => Some(Linear {
            a: 1.0,
            b: 2.0,
            scale: 2.0,
        }),
        Model::BlinnPhong | Model::BlinnPhongModified => None,
    }
}

/// The classical closed-form coefficient for `cos^n` of `model` at exponent n.
///
/// | model | coef(n) |
/// |---|---|
/// | Phong, NDF | (n+1)/(2π) |
/// | Phong modified, heightfield | (n+2)/(2π) |
/// | Blinn-Phong | (n+2)/(4π(2 − 2^(−n/2))) |
/// | Blinn-Phong modified | (n+2)(n+4)/(8π(2^(−n/2) + n)) |
///
/// ```
/// use glint::reference::{classical_coef, Model};
/// use std::f64::consts::PI;
/// assert!((classical_coef(Model::Phong, 16.0) - 17.0 / (2.0 * PI)).abs() < 1e-14);
/// // The Blinn-Phong coefficient lies between (n+2)/(8π) and (n+4)/(8π).
/// let c = classical_coef(Model::BlinnPhong, 20.0);
/// assert!(c > 22.0 / (8.0 * PI) && c < 24.0 / (8.0 * PI));
/// ```
pub fn classical_coef(model: Model, n: f64) -> f64 {
    if let Some(lin) = classical_linear(model) {
        return lin.eval(n);
    }
    let t = (-n / 2.0).exp2();
    match model {
        Model::BlinnPhong => (n + 2.0) / (4.0 * PI * (2.0 - t)),
        Model::BlinnPhongModified => (n + 2.0) * (n + 4.0) / (8.0 * PI * (t + n)),
        _ => unreachable!("linear models handled above"),
    }
}
