//! The datapath config (JSON), its presets, and loading with one-line errors.

use crate::error::{Error, Result};
use crate::format::{Overflow, Round, MAX_FRAC, MIN_FRAC};
use crate::reference::Model;
use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use std::str::FromStr;

/// The widest integer part of the coefficient and its product.
pub const MAX_COEF_INT: u32 = 16;

/// Where the normalization coefficient coef(n) comes from.
///
/// ```
/// use glint::datapath::CoefSource;
/// assert_eq!("exact".parse::<CoefSource>().unwrap(), CoefSource::Exact);
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum CoefSource {
    /// The paper's linear forms `(a·n + b)/(S·π)`.
    #[default]
    Paper,
    /// The closed forms for `cos^n` (linear for Phong, modified Phong, NDF, heightfield).
    Classical,
    /// `1 / (2π·Int(n))` of the cs_16 lobe, integrated in f64 per n (a per-n table).
    Exact,
    /// Energy-safe linear constants: chosen from the bit-accurate lobe of this very config so
    /// that the quantized pipeline's reflectance never exceeds 1 for any n, then rounded down
    /// (see [`crate::datapath::Coefficient`] and `coef.rs`).
    Safe,
}

impl CoefSource {
    /// All sources.
    pub const ALL: [CoefSource; 4] = [
        CoefSource::Paper,
        CoefSource::Classical,
        CoefSource::Exact,
        CoefSource::Safe,
    ];

    /// The config name.
    ///
    /// ```
    /// assert_eq!(glint::datapath::CoefSource::Paper.name(), "paper");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            CoefSource::Paper => "paper",
            CoefSource::Classical => "classical",
            CoefSource::Exact => "exact",
            CoefSource::Safe => "safe",
        }
    }
}

impl fmt::Display for CoefSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CoefSource {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        CoefSource::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = CoefSource::ALL.iter().map(|c| c.name()).collect();
                format!(
                    "unknown coefficient source '{s}' (allowed: {})",
                    names.join(", ")
                )
            })
    }
}

/// A width read from JSON and checked against its range inside deserialization, so that the
/// error carries the line and column.
fn ranged<'de, D: Deserializer<'de>>(
    d: D,
    lo: u32,
    hi: u32,
    what: &str,
) -> std::result::Result<u32, D::Error> {
    let v = u32::deserialize(d)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "{what} {v} is out of range (allowed {lo}..={hi})"
        )))
    }
}

fn frac<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    ranged(d, MIN_FRAC, MAX_FRAC, "fraction width")
}

fn opt_frac<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<u32>, D::Error> {
    frac(d).map(Some)
}

fn int_bits<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    ranged(d, 1, MAX_COEF_INT, "integer width")
}

fn opt_int_bits<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<u32>, D::Error> {
    int_bits(d).map(Some)
}

/// The input x: unsigned UQ1.`frac`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Fraction bits of x.
    #[serde(deserialize_with = "frac")]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub frac: u32,
}

/// A rounding stage: its output fraction bits and rounding mode; a squaring stage may also
/// truncate its partial-product matrix (`truncate`, `compensation`, see "Truncated squarers"
/// in `docs/datapath.md`). Absent keys stay absent when the config is written back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// Output fraction bits.
    #[serde(deserialize_with = "frac")]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub frac: u32,
    /// Rounding (default `trunc`).
    #[serde(default)]
    pub round: Round,
    /// Squarings only: the lowest columns of the folded square dropped (default 0).
    #[serde(
        default,
        deserialize_with = "opt_truncate",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(range(min = 0, max = MAX_TRUNCATE))]
    pub truncate: Option<u32>,
    /// Squarings only: the compensation added before the rounding (default `mean`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compensation: Option<Compensation>,
}

impl StageSpec {
    /// An exact (untruncated) stage.
    ///
    /// ```
    /// let s = glint::datapath::StageSpec::new(12, glint::format::Round::HalfUp);
    /// assert_eq!((s.frac, s.truncate, s.compensation), (12, None, None));
    /// ```
    pub fn new(frac: u32, round: Round) -> StageSpec {
        StageSpec {
            frac,
            round,
            truncate: None,
            compensation: None,
        }
    }

    /// The number of truncated columns (0 when not given).
    pub fn truncate(&self) -> u32 {
        self.truncate.unwrap_or(0)
    }
}

/// The largest truncation any squaring can have (`2·48 − 4`; the real limit `2P − F` is
/// checked against the stage's formats when the config is loaded).
pub const MAX_TRUNCATE: u32 = 2 * MAX_FRAC - MIN_FRAC;

fn opt_truncate<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<u32>, D::Error> {
    ranged(d, 0, MAX_TRUNCATE, "truncation").map(Some)
}

/// The compensation constant of a truncated squarer: an integer (raw, in units of 2^−2P),
/// `"none"` (0) or `"mean"` (the expected value of the dropped bits, see `docs/datapath.md`).
///
/// ```
/// use glint::datapath::Compensation;
/// let c: Compensation = serde_json::from_str("\"mean\"").unwrap();
/// assert_eq!(c, Compensation::Mean);
/// assert_eq!(serde_json::from_str::<Compensation>("12").unwrap(), Compensation::Const(12));
/// assert_eq!(serde_json::to_string(&Compensation::None).unwrap(), "\"none\"");
/// assert!(serde_json::from_str::<Compensation>("\"avg\"").is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Compensation {
    /// C = 0.
    None,
    /// The rounded expectation of the dropped bits.
    Mean,
    /// A given raw constant.
    Const(u128),
}

impl Compensation {
    /// The config name (`none`, `mean` or the decimal constant).
    pub fn name(&self) -> String {
        match self {
            Compensation::None => "none".into(),
            Compensation::Mean => "mean".into(),
            Compensation::Const(c) => c.to_string(),
        }
    }
}

impl schemars::JsonSchema for Compensation {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Compensation".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "The compensation constant of a truncated squarer: a raw integer (units of 2^-2P), \"none\" (0) or \"mean\".",
            "oneOf": [
                {"type": "string", "enum": ["none", "mean"]},
                {"type": "integer", "minimum": 0}
            ]
        })
    }
}

impl Serialize for Compensation {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Compensation::Const(c) => s.serialize_u128(*c),
            other => s.serialize_str(&other.name()),
        }
    }
}

impl<'de> Deserialize<'de> for Compensation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Compensation;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a compensation: \"none\", \"mean\" or a non-negative integer")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                Ok(Compensation::Const(v as u128))
            }
            fn visit_u128<E: serde::de::Error>(
                self,
                v: u128,
            ) -> std::result::Result<Self::Value, E> {
                Ok(Compensation::Const(v))
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<Self::Value, E> {
                match v {
                    "none" => Ok(Compensation::None),
                    "mean" => Ok(Compensation::Mean),
                    _ => Err(E::custom(format!(
                        "unknown compensation '{v}' (allowed: none, mean, or an integer)"
                    ))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The N·L multiply of the "modified" models: the N·L input's fraction bits, and the product's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NlSpec {
    /// Fraction bits of the N·L input.
    #[serde(deserialize_with = "frac")]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub input_frac: u32,
    /// Fraction bits of the product.
    #[serde(deserialize_with = "frac")]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub frac: u32,
    /// Rounding of the product (default `trunc`).
    #[serde(default)]
    pub round: Round,
}

/// The coefficient multiply: output format UQ`int`.`frac`, its rounding and overflow, and the
/// format of the coefficient constants (`const_int`.`const_frac`, default the output's) with
/// the rounding used to quantize them (default `half-even`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoefMulSpec {
    /// Integer bits of the output.
    #[serde(deserialize_with = "int_bits")]
    #[schemars(range(min = 1, max = MAX_COEF_INT))]
    pub int: u32,
    /// Fraction bits of the output.
    #[serde(deserialize_with = "frac")]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub frac: u32,
    /// Rounding of the product (default `trunc`).
    #[serde(default)]
    pub round: Round,
    /// Overflow of the product (default `saturate`).
    #[serde(default)]
    pub overflow: Overflow,
    /// Fraction bits of the coefficient constants (default `frac`).
    #[serde(
        default,
        deserialize_with = "opt_frac",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(range(min = MIN_FRAC, max = MAX_FRAC))]
    pub const_frac: Option<u32>,
    /// Integer bits of the coefficient constants (default `int`).
    #[serde(
        default,
        deserialize_with = "opt_int_bits",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(range(min = 1, max = MAX_COEF_INT))]
    pub const_int: Option<u32>,
    /// Rounding of the constants (default `half-even`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub const_round: Option<Round>,
}

/// A datapath config, as read from JSON.
///
/// ```
/// use glint::datapath::Config;
/// let c = Config::from_json(r#"{"name": "t", "model": "phong",
///     "input": {"frac": 12}, "mul": {"frac": 12},
///     "square": [{"frac": 12}, {"frac": 12}, {"frac": 12}, {"frac": 12, "round": "half-even"}]}"#,
///     "inline").unwrap();
/// assert_eq!(c.square[3].frac, 12);
/// assert!(c.coef_mul.is_none());
/// let err = Config::from_json(r#"{"name": "t", "model": "phong", "input": {"frac": 99}}"#, "inline")
///     .unwrap_err().to_string();
/// assert!(err.contains("out of range (allowed 4..=48)") && err.contains("line 1"), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// A name for reports and vector files.
    pub name: String,
    /// The lobe model.
    pub model: Model,
    /// The coefficient source (default `paper`).
    #[serde(default)]
    pub coef: CoefSource,
    /// The input x.
    pub input: InputSpec,
    /// The n·d/16 multiply.
    pub mul: StageSpec,
    /// The four squarings.
    pub square: [StageSpec; 4],
    /// The N·L multiply (modified models; default: sq4's format).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nl: Option<NlSpec>,
    /// The coefficient multiply; absent means no coefficient stage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coef_mul: Option<CoefMulSpec>,
}

/// Parse JSON into `T`, naming the field an error is about (`square[2].frac: …`) beside
/// serde_json's line and column.
///
/// ```
/// let e = glint::datapath::parse_json::<glint::datapath::Config>(
///     r#"{"name": "t", "model": "phong", "input": {"frac": 3}}"#).unwrap_err();
/// assert!(e.starts_with("input.frac: ") && e.contains("line 1 column"), "{e}");
/// ```
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> std::result::Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let v: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        if path == "." {
            e.into_inner().to_string()
        } else {
            format!("{path}: {}", e.into_inner())
        }
    })?;
    de.end().map_err(|e| e.to_string())?;
    Ok(v)
}

/// " at line L column C" of the `nth` key `"key"` of `text` (0-based), or "" if not found.
fn locate(text: &str, key: &str, nth: usize) -> String {
    let pat = format!("\"{key}\"");
    let hit = text
        .match_indices(&pat)
        .filter(|(i, _)| text[i + pat.len()..].trim_start().starts_with(':'));
    match hit.map(|(i, _)| i).nth(nth) {
        Some(i) => {
            let before = &text[..i];
            let line = before.matches('\n').count() + 1;
            let col = i - before.rfind('\n').map_or(0, |j| j + 1) + 1;
            format!(" at line {line} column {col}")
        }
        None => String::new(),
    }
}

/// The names of the built-in presets.
pub const PRESETS: [&str; 4] = ["q8", "q12", "q16", "q24"];
/// The narrowest `qN` preset.
pub const PRESET_MIN_FRAC: u32 = 4;
/// The widest `qN` preset.
pub const PRESET_MAX_FRAC: u32 = 48;

impl Config {
    /// A config with `frac` fraction bits and the same rounding at every stage, the given model
    /// and coefficient source, and a coefficient multiply into UQ8.`frac` (saturating).
    ///
    /// ```
    /// use glint::{datapath::{Config, CoefSource}, format::Round, reference::Model};
    /// let c = Config::uniform("u10", 10, Round::HalfEven, Model::BlinnPhong, CoefSource::Paper);
    /// assert!(c.square.iter().all(|s| s.frac == 10 && s.round == Round::HalfEven));
    /// ```
    pub fn uniform(name: &str, frac: u32, round: Round, model: Model, coef: CoefSource) -> Config {
        let st = StageSpec::new(frac, round);
        Config {
            name: name.to_string(),
            model,
            coef,
            input: InputSpec { frac },
            mul: st,
            square: [st; 4],
            nl: model.uses_nl().then_some(NlSpec {
                input_frac: frac,
                frac,
                round,
            }),
            coef_mul: Some(CoefMulSpec {
                int: 8,
                frac,
                round,
                overflow: Overflow::Saturate,
                const_frac: None,
                const_int: None,
                const_round: None,
            }),
        }
    }

    /// A built-in preset: `qN` (N = 4..=48 fraction bits everywhere, `trunc`, Phong, paper
    /// coefficients) and `qN-ROUNDING` (the same with every rounding stage in that mode, e.g.
    /// `q20-half-even`). Every uniform config a report names is one of these, so its replay
    /// lines run as printed. The name is kept as given.
    ///
    /// ```
    /// use glint::{datapath::Config, format::Round};
    /// let q = Config::preset("q16").unwrap();
    /// assert_eq!(q.input.frac, 16);
    /// let h = Config::preset("q20-half-even").unwrap();
    /// assert!(h.square.iter().all(|s| s.frac == 20 && s.round == Round::HalfEven));
    /// assert_eq!(Config::preset("q17-trunc").unwrap().square, Config::preset("q17").unwrap().square);
    /// assert!(Config::preset("q3").is_none() && Config::preset("q49").is_none());
    /// assert!(Config::preset("q16-nearest").is_none() && Config::preset("q016").is_none());
    /// ```
    pub fn preset(name: &str) -> Option<Config> {
        let rest = name.strip_prefix('q')?;
        let (digits, round) = match rest.split_once('-') {
            Some((d, r)) => (d, Round::ALL.into_iter().find(|x| x.name() == r)?),
            None => (rest, Round::Trunc),
        };
        if digits.is_empty()
            || digits.starts_with('0')
            || !digits.bytes().all(|b| b.is_ascii_digit())
        {
            return None;
        }
        let frac: u32 = digits.parse().ok()?;
        if !(PRESET_MIN_FRAC..=PRESET_MAX_FRAC).contains(&frac) {
            return None;
        }
        Some(Config::uniform(
            name,
            frac,
            round,
            Model::Phong,
            CoefSource::Paper,
        ))
    }

    /// Parse a config from JSON text; `origin` names it in errors (a path or "inline").
    /// Unknown keys, bad names and out-of-range widths are errors with line and column.
    pub fn from_json(text: &str, origin: &str) -> Result<Config> {
        let c = parse_json::<Config>(text).map_err(|e| Error::config(origin, e))?;
        c.check(origin, text)?;
        Ok(c)
    }

    /// A preset name, or the path of a JSON config file.
    ///
    /// ```
    /// assert_eq!(glint::datapath::Config::load("q8").unwrap().name, "q8");
    /// let e = glint::datapath::Config::load("no/such.json").unwrap_err().to_string();
    /// assert!(e.contains("no/such.json"), "{e}");
    /// ```
    pub fn load(spec: &str) -> Result<Config> {
        if let Some(c) = Config::preset(spec) {
            return Ok(c);
        }
        let path = std::path::Path::new(spec);
        if let Err(e) = std::fs::metadata(path) {
            return Err(Error::Invalid(format!(
                "config '{spec}': not a preset ({}, any qN with N = {PRESET_MIN_FRAC}..={PRESET_MAX_FRAC}, qN-ROUNDING) and not a readable file: {e}",
                PRESETS.join(", ")
            )));
        }
        let text = crate::io::read::read_text(path, "config", crate::io::read::MAX_TEXT_FILE)?;
        Config::from_json(&text, spec)
    }

    /// Checks across fields that serde cannot express; `text` is the JSON the config was read
    /// from, to give the line and column of an offending key.
    fn check(&self, origin: &str, text: &str) -> Result<()> {
        if self.mul.truncate.is_some() || self.mul.compensation.is_some() {
            let key = if self.mul.truncate.is_some() {
                "truncate"
            } else {
                "compensation"
            };
            return Err(Error::config(
                origin,
                format!(
                    "mul.{key}: only the squarings can be truncated{}",
                    locate(text, key, 0)
                ),
            ));
        }
        let (mut nth_t, mut nth_c) = (0, 0);
        let mut p = self.mul.frac;
        for (k, s) in self.square.iter().enumerate() {
            let t = s.truncate();
            let tmax = (2 * p).saturating_sub(s.frac);
            if t > tmax {
                return Err(Error::config(
                    origin,
                    format!(
                        "square[{k}].truncate: {t} is out of range (allowed 0..={tmax}: 2·{p} − {}, only bits the rounding drops){}",
                        s.frac,
                        locate(text, "truncate", nth_t)
                    ),
                ));
            }
            if let Some(Compensation::Const(c)) = s.compensation {
                let cmax = (1u128 << (p + 1)) - 1;
                if c > cmax {
                    return Err(Error::config(
                        origin,
                        format!(
                            "square[{k}].compensation: {c} is out of range (allowed 0..={cmax} = 2^({p}+1) − 1, \"none\" or \"mean\"){}",
                            locate(text, "compensation", nth_c)
                        ),
                    ));
                }
            }
            nth_t += s.truncate.is_some() as usize;
            nth_c += s.compensation.is_some() as usize;
            p = s.frac;
        }
        if self.nl.is_some() && !self.model.uses_nl() {
            return Err(Error::config(
                origin,
                format!(
                    "\"nl\" is given but model {} has no N·L multiply (only phong-modified and blinn-phong-modified do)",
                    self.model
                ),
            ));
        }
        Ok(())
    }

    /// The config with every default made explicit (the N·L stage of a modified model, the
    /// coefficient constant format): what manifests and reports carry.
    ///
    /// ```
    /// use glint::datapath::Config;
    /// let mut c = Config::preset("q12").unwrap();
    /// c.model = glint::reference::Model::PhongModified;
    /// let n = c.normalized();
    /// assert_eq!(n.nl.unwrap().input_frac, 12);
    /// assert_eq!(n.coef_mul.unwrap().const_frac, Some(12));
    /// ```
    pub fn normalized(&self) -> Config {
        let mut c = self.clone();
        if c.model.uses_nl() && c.nl.is_none() {
            let s4 = c.square[3];
            c.nl = Some(NlSpec {
                input_frac: s4.frac,
                frac: s4.frac,
                round: s4.round,
            });
        }
        if let Some(cm) = c.coef_mul.as_mut() {
            cm.const_frac.get_or_insert(cm.frac);
            cm.const_int.get_or_insert(cm.int);
            cm.const_round.get_or_insert(Round::HalfEven);
        }
        c
    }
}
