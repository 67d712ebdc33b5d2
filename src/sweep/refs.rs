//! The sweep's f64 references per input code: cs_16 is `kernel::stats::cs16_f64`
//! (four squarings, the same expression in the vector row reduction and in every scalar
//! path), cos^n is [`cos_n_at`] at a restart and [`CosPow`] over consecutive n.
//!
//! # Error of the incremental cos^n
//!
//! [`CosPow`] computes `c(n₀) = exp(n₀ ⊗ ln x)` and then `c(n + 1) = c(n) ⊗ x`, k = n − n₀
//! times (k < [`super::N_GROUP`] in an exhaustive chunk). With u = 2^−53 and libm's `ln`,
//! `exp` and `pow` each within 1 ulp (relative error < 2u for normal results):
//!
//! - `ln x` carries a factor (1 + δ₁), |δ₁| < 2u, the product by n₀ one more (1 + δ₂),
//!   |δ₂| ≤ u, so the argument of `exp` is `n₀·ln x·(1 + η)` with |η| ≤ 3u + 2u²: an
//!   absolute error of at most 3.01·Y·u with Y = n₀·|ln x|, which `exp` turns into a
//!   relative one of at most e^(3.01·Y·u) − 1;
//! - `exp` rounds once more (< 2u), and each of the k multiplies by x once (≤ u);
//! - `reference::cos_n` (`powf`) is itself within 2u of x^n.
//!
//! Hence, while every value is normal, `|c(n) − cos_n(x, n)| ≤ (3.01·Y + k + 4.1)·u·cos_n(x, n)`
//! (the 0.1 covers the second-order terms, below 10⁻¹⁰ of the bound for Y ≤ 746). A normal
//! x^n ≥ 2^−1022 needs Y ≤ n·|ln x| ≤ 1022·ln 2 < 708.5, so the relative error is below
//! (3.01·708.5 + 63 + 4.1)·u < 2200·u ≈ 2.5·10⁻¹³. In the subnormal range each operation
//! adds at most one 2^−1074 in absolute terms instead (the earlier errors are only multiplied
//! by x ≤ 1), so the bound there gains `(k + 3)·2^−1074`. `tests/sweep.rs` checks this bound
//! over every code of several widths and every n, and the brute-force comparisons of the
//! sweep's cos^n statistics use it as their tolerance.

/// The sweep's f64 cos^n at one exponent: `exp(n·ln x)` for x > 0, 0 for x = 0.
///
/// ```
/// use glint::sweep::cos_n_at;
/// assert_eq!(cos_n_at(0.0, 16), 0.0);
/// assert_eq!(cos_n_at(1.0, 1024), 1.0);
/// assert!((cos_n_at(0.5, 16) / 0.5f64.powi(16) - 1.0).abs() < 1e-14);
/// ```
#[inline]
pub fn cos_n_at(x: f64, n: u16) -> f64 {
    if x > 0.0 {
        (n as f64 * x.ln()).exp()
    } else {
        0.0
    }
}

/// The sweep's f64 cos^n of a row of cosines over consecutive n: [`cos_n_at`] at the first
/// n, then one multiply by x per next n (its error bound is derived in `src/sweep/refs.rs`).
///
/// ```
/// use glint::sweep::CosPow;
/// let mut c = CosPow::new(vec![0.0, 0.5, 1.0], 16);
/// c.step();
/// assert_eq!(c.values()[0], 0.0);
/// assert!((c.values()[1] / 0.5f64.powi(17) - 1.0).abs() < 1e-14);
/// assert_eq!(c.values()[2], 1.0);
/// ```
#[derive(Debug, Clone)]
pub struct CosPow {
    x: Vec<f64>,
    c: Vec<f64>,
}

impl CosPow {
    /// Start at exponent `n0` for the cosines `x` (each in [0, 1]).
    pub fn new(x: Vec<f64>, n0: u16) -> CosPow {
        let c = x.iter().map(|&x| cos_n_at(x, n0)).collect();
        CosPow { x, c }
    }

    /// Start again at exponent `n0` for the cosines `x`, reusing the buffers.
    pub(super) fn restart(&mut self, x: impl Iterator<Item = f64>, n0: u16) {
        self.x.clear();
        self.x.extend(x);
        self.c.clear();
        self.c.extend(self.x.iter().map(|&x| cos_n_at(x, n0)));
    }

    /// cos^n of each cosine at the current n.
    pub fn values(&self) -> &[f64] {
        &self.c
    }

    /// Advance to the next n.
    pub fn step(&mut self) {
        self.step_from(0);
    }

    /// Advance to the next n the cosines from index `i` on (the values before it are not
    /// used again: they are left as they were).
    pub fn step_from(&mut self, i: usize) {
        let i = i.min(self.c.len());
        for (c, &x) in self.c[i..].iter_mut().zip(&self.x[i..]) {
            *c *= x;
        }
    }
}
