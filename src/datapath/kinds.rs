//! The stages of a pipeline and what one evaluation reports of them.

use crate::format::{Format, Round};
use serde::Serialize;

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

    /// The four squarings, in order (one per entry of [`Pipeline::sq`](super::Pipeline::sq)).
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
