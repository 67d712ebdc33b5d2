//! The lobes themselves: `cos^n` and `cs_16`, in the cosine and in the angle domain.

use super::Clamp;

/// `cos^n` for a cosine `c`, with negative cosines clamped to 0.
///
/// ```
/// use glint::reference::cos_n;
/// assert_eq!(cos_n(1.0, 100.0), 1.0);
/// assert_eq!(cos_n(-0.5, 16.0), 0.0);
/// assert!((cos_n(0.5, 16.0) - 0.5f64.powi(16)).abs() < 1e-20);
/// ```
pub fn cos_n(c: f64, n: f64) -> f64 {
    c.max(0.0).powf(n)
}

/// `cos^n θ` from an angle θ in [0, π/2]: [`cos_n`]`(cos θ, n)` computed as
/// `exp(n·ln(1 − (1 − cos θ)))` with [`one_minus_cos`] and `ln_1p`, because `powf(cos θ, n)`
/// would amplify the absolute rounding of cos θ near 1 by n (≈ 10⁻¹³ relative noise at
/// n = 1024).
///
/// ```
/// use glint::reference::{cos_n, cos_n_theta};
/// let (t, n) = (0.05f64, 400.0);
/// assert!((cos_n_theta(t, n) / cos_n(t.cos(), n) - 1.0).abs() < 1e-12);
/// assert_eq!(cos_n_theta(0.0, 1024.0), 1.0);
/// ```
pub fn cos_n_theta(theta: f64, n: f64) -> f64 {
    (n * (-one_minus_cos(theta)).ln_1p()).exp()
}

/// `cs_16(x, n) = max(0, 1 − (n/16)(1 − x))^16` for a cosine `x` (the exact clamp, in the
/// cosine domain: exactly what the datapath computes).
///
/// The 16th power is taken by four squarings, as in hardware.
///
/// ```
/// use glint::reference::cs16;
/// assert_eq!(cs16(1.0, 512.0), 1.0);
/// // n = 16: the base is x itself, so cs_16 is x^16.
/// assert!((cs16(0.7, 16.0) - 0.7f64.powi(16)).abs() < 1e-16);
/// // Past the critical cosine 1 − 16/n the lobe is 0, not a rebounding 16th power.
/// assert_eq!(cs16(1.0 - 32.0 / 256.0, 256.0), 0.0);
/// ```
pub fn cs16(x: f64, n: f64) -> f64 {
    pow16_clamped(1.0 - (n / 16.0) * (1.0 - x))
}

/// `1 − cos θ` without cancellation: `2·sin²(θ/2)`.
///
/// ```
/// use glint::reference::one_minus_cos;
/// assert!((one_minus_cos(std::f64::consts::FRAC_PI_2) - 1.0).abs() < 1e-15);
/// // For tiny angles `1.0 - theta.cos()` is 0, this is θ²/2.
/// let t = 1e-9;
/// assert_eq!(1.0 - f64::cos(t), 0.0);
/// assert!((one_minus_cos(t) / (t * t / 2.0) - 1.0).abs() < 1e-15);
/// ```
pub fn one_minus_cos(theta: f64) -> f64 {
    let s = (0.5 * theta).sin();
    2.0 * s * s
}

/// The angle at which `clamp` zeroes `cs_16` for exponent `n`: `arccos(1 − 16/n)` for
/// [`Clamp::Exact`] (π when `1 − 16/n ≤ −1`, i.e. the base never reaches 0), `6/√n` for
/// [`Clamp::Paper`].
///
/// ```
/// use glint::reference::{critical_angle, Clamp};
/// assert!((critical_angle(16.0, Clamp::Exact) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// assert_eq!(critical_angle(1024.0, Clamp::Paper), 6.0 / 32.0);
/// // The paper's 6/√n is a little wider than the exact angle ≈ √(32/n) for large n.
/// assert!(critical_angle(1024.0, Clamp::Paper) > critical_angle(1024.0, Clamp::Exact));
/// ```
pub fn critical_angle(n: f64, clamp: Clamp) -> f64 {
    match clamp {
        Clamp::Exact => {
            let c = 1.0 - 16.0 / n;
            if c <= -1.0 {
                std::f64::consts::PI
            } else {
                c.acos()
            }
        }
        Clamp::Paper => 6.0 / n.sqrt(),
    }
}

/// `cs_16` from an angle θ in [0, π/2], with the given clamp.
///
/// The base `1 − (n/16)(1 − cos θ)` is formed from [`one_minus_cos`], so it keeps full
/// relative precision for tiny θ. With [`Clamp::Exact`] the lobe is 0 where the base is ≤ 0
/// (θ ≥ arccos(1 − 16/n)). With [`Clamp::Paper`] the lobe is 0 for θ ≥ 6/√n and `base^16`
/// otherwise, *including* the sliver between the exact critical angle and 6/√n where the
/// base is negative and its 16th power grows again (faithful to the paper; the rebound is
/// at most ≈ 0.125^16 ≈ 4·10⁻¹⁵).
///
/// ```
/// use glint::reference::{cs16, cs16_theta, Clamp};
/// let (t, n) = (0.05, 400.0);
/// assert!((cs16_theta(t, n, Clamp::Exact) - cs16(t.cos(), n)).abs() < 1e-14);
/// // Between the exact angle (≈ 0.2829) and 6/√n = 0.3 the paper's clamp lets base^16 through.
/// assert_eq!(cs16_theta(0.29, n, Clamp::Exact), 0.0);
/// assert!(cs16_theta(0.29, n, Clamp::Paper) > 0.0);
/// assert_eq!(cs16_theta(0.3, n, Clamp::Paper), 0.0);
/// ```
pub fn cs16_theta(theta: f64, n: f64, clamp: Clamp) -> f64 {
    let base = 1.0 - (n / 16.0) * one_minus_cos(theta);
    match clamp {
        Clamp::Exact => pow16_clamped(base),
        Clamp::Paper => {
            if theta >= critical_angle(n, Clamp::Paper) {
                0.0
            } else {
                pow16(base)
            }
        }
    }
}

/// `base^16` by four squarings, as in hardware (no clamp): the one definition, also used by
/// the sweep's vectorized row statistics (`kernel::stats`), hence `inline(always)`.
///
/// ```
/// use glint::reference::pow16;
/// assert_eq!(pow16(0.5), 0.5f64.powi(16));
/// assert_eq!(pow16(-1.0), 1.0);
/// ```
#[inline(always)]
pub fn pow16(base: f64) -> f64 {
    let b2 = base * base;
    let b4 = b2 * b2;
    let b8 = b4 * b4;
    b8 * b8
}

/// `max(0, base)^16` by four squarings.
fn pow16_clamped(base: f64) -> f64 {
    if base <= 0.0 {
        0.0
    } else {
        pow16(base)
    }
}
