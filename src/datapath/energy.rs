//! The grid reflectance (energy) of a built pipeline: the measure of the hemispherical
//! integral per input code, the first lit code, and the exact integer energy sums over the
//! input grid. [`Pipeline::first_lit`], [`Pipeline::energy_sums`] and [`Pipeline::albedo`]
//! call these.

use super::Pipeline;
use crate::bisect::first_true;
use crate::reference::Model;

/// Fraction bits of [`energy_weight`].
pub const ENERGY_WEIGHT_FRAC: u32 = 32;

/// The measure of the hemispherical integral in the lobe's cosine x, for input code `x_raw`
/// (UQ1.`f_in`), as a raw value with [`ENERGY_WEIGHT_FRAC`] fraction bits.
///
/// With x = cos θ (Phong models, NDF, heightfield) `sin θ dθ = dx`, so the weight is 1, times
/// x = cos θ for the modified Phong and heightfield models. For the two Blinn-Phong RDF models
/// the lobe is in x = cos(θ/2), so cos θ = 2x² − 1 and `sin θ dθ = 4x dx` over
/// x ∈ [1/√2, 1]; the modified model adds the factor 2x² − 1. This is the integrand of
/// [`crate::reference::lobe_integral`] in the cosine domain, so `coef · 2π · Σ lobe·w·dx ≈ 1`.
///
/// ```
/// use glint::{datapath::energy_weight, reference::Model};
/// assert_eq!(energy_weight(Model::Phong, 3, 8), 1 << 32);
/// assert_eq!(energy_weight(Model::PhongModified, 128, 8), 1 << 31); // x = 0.5
/// assert_eq!(energy_weight(Model::BlinnPhong, 128, 8), 0); // below 1/√2
/// assert_eq!(energy_weight(Model::BlinnPhong, 256, 8), 4 << 32); // 4x at x = 1
/// ```
pub fn energy_weight(model: Model, x_raw: u64, f_in: u32) -> u64 {
    let x = x_raw as f64 / (f_in as f64).exp2();
    let w = match model {
        Model::Phong | Model::BlinnPhongNdf => 1.0,
        Model::PhongModified | Model::BlinnPhongHeightfield => x,
        Model::BlinnPhong | Model::BlinnPhongModified => {
            let c = 2.0 * x * x - 1.0;
            if c < 0.0 {
                0.0
            } else if model == Model::BlinnPhong {
                4.0 * x
            } else {
                4.0 * x * c
            }
        }
    };
    (w * (ENERGY_WEIGHT_FRAC as f64).exp2()).round() as u64
}

/// See [`Pipeline::first_lit`]: a bisection over x for the first code whose lobe is not 0.
pub(super) fn first_lit(p: &Pipeline, n: u16) -> u64 {
    let one = 1u64 << p.f_in;
    first_true(0, one, |x| p.eval_raw(x, n, 0).0 > 0)
}

/// See [`Pipeline::energy_sums`]: the lit codes from [`first_lit`] up, N·L = 1.0.
pub(super) fn energy_sums(p: &Pipeline, n: u16) -> (u128, u128) {
    let one = 1u64 << p.f_in;
    let nl = p.nl.as_ref().map_or(0, |s| 1u64 << s.input_frac);
    let model = p.config().model;
    let (mut s, mut lit) = (0u128, 0u128);
    for x in first_lit(p, n)..=one {
        let h = if x == 0 || x == one { 1 } else { 2 };
        let hw = h * energy_weight(model, x, p.f_in) as u128;
        s += hw * p.eval_raw(x, n, nl).1;
        lit += hw;
    }
    (s, lit)
}

/// Turn a raw energy sum (see [`Pipeline::energy_sums`]) into a reflectance.
pub fn albedo_of_sum(p: &Pipeline, sum: u128) -> f64 {
    let scale = -((p.f_in + 1 + ENERGY_WEIGHT_FRAC + p.out_format().frac) as f64);
    2.0 * std::f64::consts::PI * sum as f64 * scale.exp2()
}
