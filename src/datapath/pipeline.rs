//! The built pipeline: only the stages a config asks for, each with its formats and rounding
//! resolved once, evaluated one sample at a time with taps or over slices.

use super::coef::{self, Coefficient, N_MAX, N_MIN};
use super::config::{Compensation, Config};
use super::hard::{self, HardCase};
use super::{bound, energy, stage};
use crate::error::{Error, Result};
use crate::format::{Format, Overflow, Round};
use serde::Serialize;

/// A rounding right shift with its constants resolved once, so that applying it is
/// branch-free: `((p << l) + c + (((p << l) >> s) & 1)·e) >> s` (see `docs/datapath.md`).
///
/// ```
/// use glint::{datapath::Requant, format::{requantize, Round}};
/// for round in Round::ALL {
///     let r = Requant::new(8, 3, round);
///     for p in 0..1024u128 {
///         assert_eq!(r.apply(p), requantize(p as i128, 8, 3, round) as u128);
///     }
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Requant {
    /// Fraction bits of the exact input.
    pub from: u32,
    /// Fraction bits of the output.
    pub to: u32,
    /// The rounding mode.
    pub round: Round,
    /// Left shift (when `to > from`).
    pub l: u32,
    /// Right shift (when `to < from`).
    pub s: u32,
    /// The added constant.
    pub c: u128,
    /// 1 for half-even (add the kept LSB), else 0.
    pub e: u128,
}

impl Requant {
    /// The requantization from `from` to `to` fraction bits with `round`.
    pub fn new(from: u32, to: u32, round: Round) -> Requant {
        let (l, s) = if to >= from {
            (to - from, 0)
        } else {
            (0, from - to)
        };
        let h = if s == 0 { 0 } else { 1u128 << (s - 1) };
        let (c, e) = if s == 0 {
            (0, 0)
        } else {
            match round {
                Round::Trunc => (0, 0),
                Round::Ceil => ((1u128 << s) - 1, 0),
                Round::HalfUp => (h, 0),
                Round::HalfDown => (h - 1, 0),
                Round::HalfEven => (h - 1, 1),
            }
        };
        Requant {
            from,
            to,
            round,
            l,
            s,
            c,
            e,
        }
    }

    /// Apply to a raw value.
    #[inline(always)]
    pub fn apply(&self, p: u128) -> u128 {
        let p = p << self.l;
        (p + self.c + ((p >> self.s) & 1) * self.e) >> self.s
    }
}

/// A squaring's truncation, resolved: `t` columns dropped, the compensation `c` (raw, in
/// units of 2^−2P) added before the rounding. `t = 0, c = 0` is the exact square.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SqTrunc {
    /// Dropped columns.
    pub t: u32,
    /// The resolved compensation constant.
    pub c: u128,
}

impl SqTrunc {
    /// The truncation of a squaring stage `s` whose operand has `p` fraction bits.
    pub fn new(s: &super::StageSpec, p: u32) -> SqTrunc {
        let t = s.truncate();
        let comp = s.compensation.unwrap_or(if t > 0 {
            Compensation::Mean
        } else {
            Compensation::None
        });
        let c = match comp {
            Compensation::None => 0,
            Compensation::Mean => stage::mean_compensation(p, t),
            Compensation::Const(c) => c,
        };
        SqTrunc { t, c }
    }

    /// Whether this is the exact square.
    pub fn is_exact(&self) -> bool {
        self.t == 0 && self.c == 0
    }
}

/// A pipeline stage, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StageKind {
    /// d = 1 − x.
    Sub,
    /// m = n·d/16.
    Mul,
    /// b = max(0, 1 − m).
    Clamp,
    /// b².
    Sq1,
    /// b⁴.
    Sq2,
    /// b⁸.
    Sq3,
    /// b¹⁶, the lobe.
    Sq4,
    /// lobe · N·L.
    Nl,
    /// · c(n).
    Coef,
}

impl StageKind {
    /// Every stage, in pipeline order.
    pub const ALL: [StageKind; 9] = [
        StageKind::Sub,
        StageKind::Mul,
        StageKind::Clamp,
        StageKind::Sq1,
        StageKind::Sq2,
        StageKind::Sq3,
        StageKind::Sq4,
        StageKind::Nl,
        StageKind::Coef,
    ];

    /// The four squarings, in order (one per entry of [`Pipeline::sq`]).
    pub const SQUARES: [StageKind; 4] = [
        StageKind::Sq1,
        StageKind::Sq2,
        StageKind::Sq3,
        StageKind::Sq4,
    ];

    /// The tap name.
    ///
    /// ```
    /// assert_eq!(glint::datapath::StageKind::Sq4.name(), "sq4");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            StageKind::Sub => "sub",
            StageKind::Mul => "mul",
            StageKind::Clamp => "clamp",
            StageKind::Sq1 => "sq1",
            StageKind::Sq2 => "sq2",
            StageKind::Sq3 => "sq3",
            StageKind::Sq4 => "sq4",
            StageKind::Nl => "nl",
            StageKind::Coef => "coef",
        }
    }
}

/// One stage's output format, as the built pipeline has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StageInfo {
    /// Which stage.
    pub kind: StageKind,
    /// The output format (unsigned).
    pub format: Format,
    /// The rounding used to produce it (`None` for the exact stages `sub` and `clamp`).
    pub round: Option<Round>,
}

/// One stage's output for one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tap {
    /// Which stage.
    pub kind: StageKind,
    /// Raw bits.
    pub bits: u128,
    /// The stage's output format.
    pub format: Format,
    /// `bits / 2^frac`.
    pub value: f64,
}

/// A one-sample evaluation: every stage's tap, the lobe (sq4) and the output (last stage).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trace {
    /// One tap per existing stage, in order.
    pub taps: Vec<Tap>,
    /// The lobe (sq4) raw.
    pub lobe: u128,
    /// The output (last stage) raw.
    pub out: u128,
}

/// The N·L multiply, resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NlStage {
    /// Fraction bits of the N·L input (UQ1.input_frac).
    pub input_frac: u32,
    /// Fraction bits of the product.
    pub frac: u32,
    /// Its rounding.
    pub round: Round,
    /// The resolved requantization of lobe·nl.
    pub rq: Requant,
}

/// The coefficient multiply, resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoefStage {
    /// The quantized coefficient c(n).
    pub coef: Coefficient,
    /// Fraction bits of the stage's input (sq4 or nl).
    pub pre_frac: u32,
    /// The output format UQ(int).(frac).
    pub out: Format,
    /// The product's rounding.
    pub round: Round,
    /// The product's overflow handling.
    pub overflow: Overflow,
    /// The resolved requantization of pre·c(n).
    pub rq: Requant,
}

/// A datapath built from a [`Config`]: only the stages it asks for.
///
/// ```
/// use glint::datapath::{Config, Pipeline};
/// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
/// // x = 1.0 gives a lobe of exactly 1.0
/// let t = p.eval(1 << 16, 128, None).unwrap();
/// assert_eq!(t.lobe, 1 << 16);
/// // m >= 1 gives exactly 0: n = 1024, x = 1 − 1/64 → m = 1
/// assert_eq!(p.eval((1 << 16) - (1 << 10), 1024, None).unwrap().lobe, 0);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pipeline {
    config: Config,
    /// Fraction bits of x (UQ1.f_in).
    pub(crate) f_in: u32,
    /// The `mul` stage: n·d from `f_in + 4` to `f_mul` fraction bits.
    pub(crate) mul: Requant,
    /// Fraction bits of m and of the clamp output.
    pub(crate) f_mul: u32,
    /// The four squarings.
    pub(crate) sq: [Requant; 4],
    /// The four squarings' truncations (all exact unless the config truncates).
    pub(crate) sqt: [SqTrunc; 4],
    /// The N·L multiply, for the modified models.
    pub(crate) nl: Option<NlStage>,
    /// The coefficient multiply, when the config has `coef_mul`.
    pub(crate) coef: Option<CoefStage>,
}

/// The validated stages, read-only.
impl Pipeline {
    /// Fraction bits of x (UQ1.f_in).
    pub fn f_in(&self) -> u32 {
        self.f_in
    }

    /// The `mul` stage: n·d from `f_in + 4` to `f_mul` fraction bits.
    pub fn mul(&self) -> Requant {
        self.mul
    }

    /// Fraction bits of m and of the clamp output.
    pub fn f_mul(&self) -> u32 {
        self.f_mul
    }

    /// The four squarings.
    pub fn sq(&self) -> [Requant; 4] {
        self.sq
    }

    /// The four squarings' truncations (all exact unless the config truncates).
    pub fn sqt(&self) -> [SqTrunc; 4] {
        self.sqt
    }

    /// The N·L multiply, for the modified models.
    pub fn nl(&self) -> Option<&NlStage> {
        self.nl.as_ref()
    }

    /// The coefficient multiply, when the config has `coef_mul`.
    pub fn coef(&self) -> Option<&CoefStage> {
        self.coef.as_ref()
    }
}

/// One-line constructors and the f64 entry point.
impl Pipeline {
    /// The pipeline of a preset (q8, q12, q16, q24) or of a JSON config file
    /// ([`Config::load`]).
    ///
    /// ```
    /// let p = glint::datapath::Pipeline::preset("q16").unwrap();
    /// assert_eq!(p.f_in(), 16);
    /// assert!(glint::datapath::Pipeline::preset("q49").is_err());
    /// ```
    pub fn preset(name: &str) -> Result<Pipeline> {
        Pipeline::new(&Config::load(name)?)
    }

    /// The pipeline of a JSON config ([`Config::from_json`], named "inline" in errors).
    ///
    /// ```
    /// let text = std::fs::read_to_string("vectors/mixed.config.json").unwrap();
    /// let p = glint::datapath::Pipeline::from_json(&text).unwrap();
    /// assert_eq!((p.f_in(), p.nl().unwrap().input_frac), (10, 9));
    /// assert!(glint::datapath::Pipeline::from_json("{").is_err());
    /// ```
    pub fn from_json(text: &str) -> Result<Pipeline> {
        Pipeline::new(&Config::from_json(text, "inline")?)
    }

    /// Evaluate one sample given as reals: `x` (and N·L) rounded to the nearest input code,
    /// ties to even, as `glint eval --x` does, then [`Pipeline::eval`].
    ///
    /// ```
    /// let p = glint::datapath::Pipeline::preset("q16").unwrap();
    /// let t = p.eval_f64(0.99, 128, None).unwrap();
    /// assert_eq!(t, p.eval(64881, 128, None).unwrap()); // 0.99·2^16 = 64880.64
    /// assert!(p.eval_f64(1.5, 128, None).is_err());
    /// ```
    pub fn eval_f64(&self, x: f64, n: u32, nl: Option<f64>) -> Result<Trace> {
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

impl Pipeline {
    /// Build a pipeline. Fails with a one-line error naming the field if the config cannot
    /// be built (e.g. a coefficient that does not fit its format).
    ///
    /// The lobe chain (every stage before the coefficient multiply) is built first, on its
    /// own: the `safe` coefficient is derived from its outputs, and the coefficient stage
    /// completes the pipeline.
    pub fn new(config: &Config) -> Result<Pipeline> {
        let cfg = config.normalized();
        let chain = Pipeline::lobe_chain(&cfg);
        let coef = match cfg.coef_mul {
            None => None,
            Some(cm) => {
                let coef = coef::build(&chain, &cfg)?;
                let pre_frac = chain.out_format().frac;
                Some(CoefStage {
                    pre_frac,
                    out: Format::unsigned(cm.int, cm.frac),
                    round: cm.round,
                    overflow: cm.overflow,
                    rq: Requant::new(pre_frac + coef.format.frac, cm.frac, cm.round),
                    coef,
                })
            }
        };
        Ok(Pipeline {
            config: cfg,
            coef,
            ..chain
        })
    }

    /// The lobe chain of a normalized config: `sub` … `sq4` and the N·L multiply, without
    /// the coefficient multiply (the pipeline of the same config without `coef_mul`).
    fn lobe_chain(cfg: &Config) -> Pipeline {
        let f_in = cfg.input.frac;
        let f_mul = cfg.mul.frac;
        let mul = Requant::new(f_in + 4, f_mul, cfg.mul.round);
        let mut prev = f_mul;
        let sqt = cfg.square.map(|s| {
            let t = SqTrunc::new(&s, prev);
            prev = s.frac;
            t
        });
        prev = f_mul;
        let sq = cfg.square.map(|s| {
            let r = Requant::new(2 * prev, s.frac, s.round);
            prev = s.frac;
            r
        });
        let nl = cfg.nl.map(|s| NlStage {
            input_frac: s.input_frac,
            frac: s.frac,
            round: s.round,
            rq: Requant::new(prev + s.input_frac, s.frac, s.round),
        });
        Pipeline {
            config: Config {
                coef_mul: None,
                ..cfg.clone()
            },
            f_in,
            mul,
            f_mul,
            sq,
            sqt,
            nl,
            coef: None,
        }
    }

    /// The normalized config this pipeline was built from.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The input format of x: UQ1.F_in.
    pub fn input_format(&self) -> Format {
        Format::unsigned(1, self.f_in)
    }

    /// The format of the lobe (sq4): UQ1.F_4.
    pub fn lobe_format(&self) -> Format {
        Format::unsigned(1, self.sq[3].to)
    }

    /// The format of the output (the last stage).
    pub fn out_format(&self) -> Format {
        self.stages().last().unwrap().format
    }

    /// The stages that exist, in order, with their output formats.
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline};
    /// let mut c = Config::preset("q8").unwrap();
    /// c.coef_mul = None;
    /// let names: Vec<_> = Pipeline::new(&c).unwrap().stages().iter().map(|s| s.kind.name()).collect();
    /// assert_eq!(names, ["sub", "mul", "clamp", "sq1", "sq2", "sq3", "sq4"]);
    /// ```
    pub fn stages(&self) -> Vec<StageInfo> {
        use StageKind::*;
        let mut v = vec![
            StageInfo {
                kind: Sub,
                format: Format::unsigned(1, self.f_in),
                round: None,
            },
            StageInfo {
                kind: Mul,
                format: Format::unsigned(7, self.f_mul),
                round: Some(self.mul.round),
            },
            StageInfo {
                kind: Clamp,
                format: Format::unsigned(1, self.f_mul),
                round: None,
            },
        ];
        for (k, r) in StageKind::SQUARES.into_iter().zip(self.sq) {
            v.push(StageInfo {
                kind: k,
                format: Format::unsigned(1, r.to),
                round: Some(r.round),
            });
        }
        if let Some(s) = &self.nl {
            v.push(StageInfo {
                kind: Nl,
                format: Format::unsigned(1, s.frac),
                round: Some(s.round),
            });
        }
        if let Some(c) = &self.coef {
            v.push(StageInfo {
                kind: Coef,
                format: c.out,
                round: Some(c.round),
            });
        }
        v
    }

    /// The stage before `kind` in this pipeline (the input of `kind`), or `None` for `sub`
    /// and for a stage the pipeline does not have.
    pub(crate) fn stage_before(&self, kind: StageKind) -> Option<StageInfo> {
        let stages = self.stages();
        let k = stages.iter().position(|s| s.kind == kind)?;
        k.checked_sub(1).map(|i| stages[i])
    }

    /// The resolved rounding of stage `kind`: `None` for the exact stages `sub` and `clamp`
    /// and for a stage the pipeline does not have.
    ///
    /// ```
    /// use glint::datapath::{Config, Pipeline, StageKind};
    /// let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
    /// // sq2 squares a UQ1.16 value (32 fraction bits) back to 16: it drops 16 bits
    /// assert_eq!(p.requant(StageKind::Sq2).unwrap().s, 16);
    /// assert!(p.requant(StageKind::Clamp).is_none() && p.requant(StageKind::Nl).is_none());
    /// ```
    pub fn requant(&self, kind: StageKind) -> Option<Requant> {
        match kind {
            StageKind::Sub | StageKind::Clamp => None,
            StageKind::Mul => Some(self.mul),
            StageKind::Sq1 => Some(self.sq[0]),
            StageKind::Sq2 => Some(self.sq[1]),
            StageKind::Sq3 => Some(self.sq[2]),
            StageKind::Sq4 => Some(self.sq[3]),
            StageKind::Nl => self.nl.map(|s| s.rq),
            StageKind::Coef => self.coef.as_ref().map(|c| c.rq),
        }
    }

    /// Check one sample's inputs: x ≤ 1.0, n in [`N_MIN`]..=[`N_MAX`], N·L given (≤ 1.0)
    /// exactly when the pipeline has the N·L multiply ([`Pipeline::check_x`],
    /// [`Pipeline::check_n`], [`Pipeline::check_nl`] in turn).
    pub fn check_inputs(&self, x: u64, n: u32, nl: Option<u64>) -> Result<()> {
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

    /// Check an exponent: n in [`N_MIN`]..=[`N_MAX`].
    pub fn check_n(&self, n: u32) -> Result<()> {
        if !(N_MIN..=N_MAX).contains(&n) {
            return Err(Error::Input(format!(
                "n = {n} is out of range (allowed {N_MIN}..={N_MAX})"
            )));
        }
        Ok(())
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
    pub fn eval(&self, x: u64, n: u32, nl: Option<u64>) -> Result<Trace> {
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
    pub fn eval_raw(&self, x: u64, n: u32, nl: u64) -> (u128, u128) {
        self.run(x, n, nl, |_, _, _| {})
    }

    /// The stages in order, each output handed to `tap`; returns (lobe, out).
    #[inline]
    fn run(
        &self,
        x: u64,
        n: u32,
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
    pub fn first_lit(&self, n: u32) -> u64 {
        energy::first_lit(self, n)
    }

    /// The energy sums at exponent `n` over the input grid, N·L = 1.0: `(Σ h_k·w_k·out_k,
    /// Σ_{lit} h_k·w_k)` with `h_k` the half-cells of code k (1 at x = 0 and x = 1, else 2),
    /// `w_k` the raw [`energy_weight`](super::energy_weight) and `out_k` the raw output.
    /// Only the lit codes (from [`Pipeline::first_lit`]) are evaluated.
    pub fn energy_sums(&self, n: u32) -> (u128, u128) {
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
    pub fn albedo(&self, n: u32) -> f64 {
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
