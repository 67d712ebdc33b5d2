//! Evaluation of a built pipeline: the input checks, the plain scalar model (one sample,
//! with taps) and the figures computed over the input grid.

use super::hard::{self, HardCase};
use super::{bound, energy, stage, Pipeline, StageKind, Tap, Trace};
use crate::error::{Error, Result};
use crate::format::Format;

/// The f64 entry point.
impl Pipeline {
    /// Evaluate one sample given as reals: `x` (and N·L) rounded to the nearest input code,
    /// ties to even, as `glint eval --x` does, then [`Pipeline::eval`].
    ///
    /// ```
    /// let p = glint::datapath::Pipeline::preset("q16").unwrap();
    /// let t = p.eval_f64(0.99, 128, None).unwrap();
    /// assert_eq!(t, p.eval(64881, 128, None).unwrap()); // 0.99·2^16 = 64880.64
    /// assert!(p.eval_f64(1.5, 128, None).is_err());
    /// ```
    pub fn eval_f64(&self, x: f64, n: u16, nl: Option<f64>) -> Result<Trace> {
        let xq = super::quantize_unit(x, self.f_in, "x")?;
        let nlq = self.nl_code(nl)?;
        self.eval(xq, n, nlq)
    }

    /// The N·L input code of a real N·L in [0, 1] (nearest, ties to even), checked by
    /// [`Pipeline::check_nl`]: given exactly when the pipeline has the N·L multiply.
    pub fn nl_code(&self, nl: Option<f64>) -> Result<Option<u64>> {
        let code = match (nl, &self.nl) {
            (Some(v), Some(s)) => Some(super::quantize_unit(v, s.input_frac, "N·L")?),
            // a placeholder code: check_nl refuses an N·L for a model without the multiply
            (Some(_), None) => Some(0),
            (None, _) => None,
        };
        self.check_nl(code)?;
        Ok(code)
    }
}

/// The checks, the scalar model and the figures over the input grid.
impl Pipeline {
    /// Check one sample's inputs: x ≤ 1.0, n in [`N_MIN`](super::N_MIN)..=[`N_MAX`](super::N_MAX), N·L given (≤ 1.0)
    /// exactly when the pipeline has the N·L multiply ([`Pipeline::check_x`],
    /// [`Pipeline::check_n`], [`Pipeline::check_nl`] in turn).
    pub fn check_inputs(&self, x: u64, n: u16, nl: Option<u64>) -> Result<()> {
        self.check_x(x)?;
        self.check_n(n)?;
        self.check_nl(nl)
    }

    /// Check an x code: at most 1.0 in UQ1.F_in.
    pub fn check_x(&self, x: u64) -> Result<()> {
        let one = 1u64 << self.f_in;
        if x > one {
            return Err(Error::Input(format!(
                "x code {x:#x} is out of range (allowed 0..={one:#x}, i.e. x in [0, 1] as UQ1.{})",
                self.f_in
            )));
        }
        Ok(())
    }

    /// Check an exponent: n in [`N_MIN`](super::N_MIN)..=[`N_MAX`](super::N_MAX).
    pub fn check_n(&self, n: u16) -> Result<()> {
        super::exponent(n.into()).map(|_| ())
    }

    /// Check an N·L code: given (≤ 1.0) exactly when the pipeline has the N·L multiply.
    pub fn check_nl(&self, nl: Option<u64>) -> Result<()> {
        match (&self.nl, nl) {
            (Some(s), Some(v)) if v > 1u64 << s.input_frac => Err(Error::Input(format!(
                "nl code {v:#x} is out of range (allowed 0..={:#x}, i.e. N·L in [0, 1] as UQ1.{})",
                1u64 << s.input_frac,
                s.input_frac
            ))),
            (Some(_), None) => Err(Error::Input(format!(
                "model {} needs N·L (nl) as an input",
                self.config.model
            ))),
            (None, Some(_)) => Err(Error::Input(format!(
                "model {} has no N·L multiply; nl is only for phong-modified and blinn-phong-modified",
                self.config.model
            ))),
            _ => Ok(()),
        }
    }

    /// Evaluate one sample with every stage tapped: the plain scalar model, written with the
    /// functions of [`super::stage`].
    pub fn eval(&self, x: u64, n: u16, nl: Option<u64>) -> Result<Trace> {
        self.check_inputs(x, n, nl)?;
        let mut taps = Vec::with_capacity(9);
        let (lobe, out) = self.run(x, n, nl.unwrap_or(0), |kind, bits, format| {
            taps.push(Tap {
                kind,
                bits,
                format,
                value: format.to_f64(bits as i128),
            })
        });
        Ok(Trace { taps, lobe, out })
    }

    /// [`Pipeline::eval`] without the checks and taps: (lobe, out) of one sample whose inputs
    /// are known to be valid (`nl` is ignored when there is no N·L multiply). The same code
    /// as `eval`, for callers that evaluate many samples without the kernel.
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline};
    /// let mut c = Config::preset("q8").unwrap();
    /// c.coef_mul = None;
    /// let p = Pipeline::new(&c).unwrap();
    /// // x = 255/256, n = 16: d = 1, m = 16·1/16 = 1 LSB, b = 255; trunc squarings
    /// // 255² >> 8 = 254, 254² >> 8 = 252, 252² >> 8 = 248, 248² >> 8 = 240
    /// assert_eq!(p.eval_raw(255, 16, 0), (240, 240));
    /// let t = p.eval(255, 16, None).unwrap();
    /// assert_eq!((t.lobe, t.out), (240, 240));
    /// ```
    pub fn eval_raw(&self, x: u64, n: u16, nl: u64) -> (u128, u128) {
        self.run(x, n, nl, |_, _, _| {})
    }

    /// The stages in order, each output handed to `tap`; returns (lobe, out).
    #[inline]
    fn run(
        &self,
        x: u64,
        n: u16,
        nl: u64,
        mut tap: impl FnMut(StageKind, u128, Format),
    ) -> (u128, u128) {
        let d = stage::sub(x as u128, self.f_in);
        tap(StageKind::Sub, d, Format::unsigned(1, self.f_in));
        let m = stage::mul(d, n, self.f_in, self.f_mul, self.mul.round);
        tap(StageKind::Mul, m, Format::unsigned(7, self.f_mul));
        let mut s = stage::clamp(m, self.f_mul);
        tap(StageKind::Clamp, s, Format::unsigned(1, self.f_mul));
        let mut f = self.f_mul;
        for ((k, r), t) in StageKind::SQUARES.into_iter().zip(self.sq).zip(self.sqt) {
            s = stage::tsquare(s, f, r.to, t.t, t.c, r.round);
            f = r.to;
            tap(k, s, Format::unsigned(1, f));
        }
        let lobe = s;
        if let Some(st) = &self.nl {
            s = stage::mul_round(s, f, nl as u128, st.input_frac, st.frac, st.round);
            f = st.frac;
            tap(StageKind::Nl, s, Format::unsigned(1, f));
        }
        if let Some(c) = &self.coef {
            s = stage::coef_mul(
                s,
                f,
                c.coef.raw(n),
                c.coef.format.frac,
                c.out,
                c.round,
                c.overflow,
            );
            tap(StageKind::Coef, s, c.out);
        }
        (lobe, s)
    }

    /// The first input code whose lobe is not 0 (the lobe is non-decreasing in x because
    /// every stage rounds monotonically, so every code below it has lobe 0 and output 0).
    pub fn first_lit(&self, n: u16) -> u64 {
        energy::first_lit(self, n)
    }

    /// The energy sums at exponent `n` over the input grid, N·L = 1.0: `(Σ h_k·w_k·out_k,
    /// Σ_{lit} h_k·w_k)` with `h_k` the half-cells of code k (1 at x = 0 and x = 1, else 2),
    /// `w_k` the raw [`energy_weight`](super::energy_weight) and `out_k` the raw output.
    /// Only the lit codes (from [`Pipeline::first_lit`]) are evaluated.
    pub fn energy_sums(&self, n: u16) -> (u128, u128) {
        energy::energy_sums(self, n)
    }

    /// The hemispherical reflectance at n of the bit-accurate output over the input grid
    /// (N·L = 1.0): `2π · Σ h_k/2 · 2^−F_in · w_k · out_k` (see [`Pipeline::energy_sums`]).
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline};
    /// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    /// let r = p.albedo(100);
    /// assert!(r > 0.95 && r < 1.1, "{r}");
    /// ```
    pub fn albedo(&self, n: u16) -> f64 {
        energy::albedo_of_sum(self, self.energy_sums(n).0)
    }

    /// The analytic bound of the lobe's error (derivation in `bound.rs`):
    /// `|lobe − cs_16(x_q, n)| ≤ bound` for every input.
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline};
    /// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    /// // trunc everywhere: 16 + 8 + 4 + 2 + 1 LSBs of 2^-16
    /// assert_eq!(p.lobe_error_bound(), 31.0 / 65536.0);
    /// ```
    pub fn lobe_error_bound(&self) -> f64 {
        bound::lobe_error_bound(self)
    }

    /// The hard cases of this pipeline (deduplicated, in a fixed order; see `hard.rs`).
    ///
    /// ```
    /// use glint::datapath::{Config, HardClass, Pipeline};
    /// let p = Pipeline::new(&Config::preset("q12").unwrap()).unwrap();
    /// let h = p.hard_cases();
    /// assert!(h.iter().any(|c| c.x == 4096 && c.n == 1024));
    /// // every n has its two clamp-edge codes
    /// assert_eq!(h.iter().filter(|c| c.class == HardClass::ClampEdge).count(), 2 * 1009);
    /// ```
    pub fn hard_cases(&self) -> Vec<HardCase> {
        hard::hard_cases(self)
    }
}
