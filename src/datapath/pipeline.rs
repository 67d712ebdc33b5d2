//! The built pipeline: only the stages a config asks for, each with its formats and rounding
//! resolved once. Its evaluation is in `eval.rs`.

use super::coef::{self, Coefficient};
use super::config::Config;
use super::{Requant, SqTrunc, StageInfo, StageKind};
use crate::error::Result;
use crate::format::{Format, Overflow, Round};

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
    pub(super) config: Config,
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

/// One-line constructors.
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
}
