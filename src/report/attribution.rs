//! Per-stage error attribution: replay the worst n with one rounding made exact and see how
//! much of the maximum error goes away.

use crate::datapath::{CoefSource, Config, Pipeline, StageKind};
use crate::kernel::Kernel;
use crate::reference::cs16;
use serde::{Serialize, Serializer};

/// Fraction bits that make a rounding exact for the attribution.
const EXACT_FRAC: u32 = 48;

/// What the attribution makes exact: the output rounding of one datapath stage, or the
/// rounding of the coefficient constants (part of the coef stage, reported on its own).
///
/// Serialized as its name (`"mul"` … `"coef"` as in [`StageKind::name`], `"coef-const"`).
///
/// ```
/// use glint::report::AttributionTarget;
/// let names: Vec<_> = AttributionTarget::ALL.iter().map(|t| t.name()).collect();
/// assert_eq!(names, ["mul", "sq1", "sq2", "sq3", "sq4", "nl", "coef", "coef-const"]);
/// let json = serde_json::to_string(&AttributionTarget::CoefConst).unwrap();
/// assert_eq!(json, r#""coef-const""#);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttributionTarget {
    /// The output rounding of a stage (only the rounding stages are attributed).
    Stage(StageKind),
    /// The coefficient constants' format (`const_frac` of `coef_mul`).
    CoefConst,
}

impl AttributionTarget {
    /// Every target, in the report's column order.
    pub const ALL: [AttributionTarget; 8] = [
        AttributionTarget::Stage(StageKind::Mul),
        AttributionTarget::Stage(StageKind::Sq1),
        AttributionTarget::Stage(StageKind::Sq2),
        AttributionTarget::Stage(StageKind::Sq3),
        AttributionTarget::Stage(StageKind::Sq4),
        AttributionTarget::Stage(StageKind::Nl),
        AttributionTarget::Stage(StageKind::Coef),
        AttributionTarget::CoefConst,
    ];

    /// The name in report.json and in report.md's column header.
    pub fn name(self) -> &'static str {
        match self {
            AttributionTarget::Stage(k) => k.name(),
            AttributionTarget::CoefConst => "coef-const",
        }
    }

    /// The config with this rounding exact ([`EXACT_FRAC`] fraction bits), or `None` when the
    /// config has no such rounding.
    fn exact_in(self, c: &Config) -> Option<Config> {
        let mut c = c.clone();
        match self {
            AttributionTarget::Stage(StageKind::Mul) => c.mul.frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Sq1) => c.square[0].frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Sq2) => c.square[1].frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Sq3) => c.square[2].frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Sq4) => c.square[3].frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Nl) => c.nl.as_mut()?.frac = EXACT_FRAC,
            AttributionTarget::Stage(StageKind::Coef) => c.coef_mul.as_mut()?.frac = EXACT_FRAC,
            AttributionTarget::CoefConst => c.coef_mul.as_mut()?.const_frac = Some(EXACT_FRAC),
            // no rounding of their own
            AttributionTarget::Stage(StageKind::Sub | StageKind::Clamp) => return None,
        }
        Some(c)
    }
}

impl Serialize for AttributionTarget {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// What making one stage exact (48 fraction bits) does to the worst n's maximum error.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Attribution {
    /// The rounding made exact.
    pub stage: AttributionTarget,
    /// max |lobe − cs_16| in lobe LSBs with this stage exact.
    pub lobe_max_lsb: f64,
    /// max |out − coef·cs_16| in output LSBs with this stage exact.
    pub out_max_lsb: f64,
    /// Share of the lobe's max error this stage's rounding accounts for: 1 − exact/baseline.
    pub lobe_share: f64,
    /// The same for the output.
    pub out_share: f64,
}

/// Per-stage attribution at the n of the lobe's worst error.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AttributionReport {
    /// The worst n, where the replay runs.
    pub n: u16,
    /// Codes replayed (all, or a stride plus a window around the worst x).
    pub codes: u64,
    /// The lobe's max error with every stage as configured, in LSBs.
    pub baseline_lobe_max_lsb: f64,
    /// The output's, in LSBs.
    pub baseline_out_max_lsb: f64,
    /// One row per rounding stage.
    pub stages: Vec<Attribution>,
}

impl AttributionReport {
    /// The row of `target`, if it was attributed.
    pub fn get(&self, target: AttributionTarget) -> Option<&Attribution> {
        self.stages.iter().find(|a| a.stage == target)
    }
}

/// Max |lobe − cs16| (in `lobe_frac` LSBs) and |out − coef·cs16| (in `out_frac` LSBs) at n.
fn replay_max(
    p: &Pipeline,
    coef: f64,
    n: u16,
    xs: &[u64],
    f_in: u32,
    lobe_frac: u32,
    out_frac: u32,
) -> (f64, f64) {
    let k = Kernel::new(p);
    let nv = vec![n; xs.len()];
    let nl = vec![p.nl.as_ref().map_or(0, |s| 1u64 << s.input_frac); xs.len()];
    let (mut lobe, mut out) = (vec![0; xs.len()], vec![0; xs.len()]);
    let shift = p.f_in - f_in;
    let x2: Vec<u64> = xs.iter().map(|&x| x << shift).collect();
    k.eval(
        &x2,
        &nv,
        p.nl.is_some().then_some(&nl[..]),
        &mut lobe,
        &mut out,
    );
    let (lf, of) = (p.lobe_format().frac, p.out_format().frac);
    let (mut ml, mut mo) = (0f64, 0f64);
    for i in 0..xs.len() {
        let r = cs16(xs[i] as f64 / (f_in as f64).exp2(), n as f64);
        let l = lobe[i] as f64 / (lf as f64).exp2();
        let o = out[i] as f64 / (of as f64).exp2();
        ml = ml.max(((l - r) * (lobe_frac as f64).exp2()).abs());
        mo = mo.max(((o - coef * r) * (out_frac as f64).exp2()).abs());
    }
    (ml, mo)
}

/// The codes replayed: every input code up to 2^16 of them, else a stride of 2^16 steps plus
/// ±512 codes around the worst x.
fn replay_codes(f_in: u32, worst_x: u64) -> Vec<u64> {
    let one = 1u64 << f_in;
    let mut xs: Vec<u64> = if one <= 1 << 16 {
        (0..=one).collect()
    } else {
        let step = one >> 16;
        let mut v: Vec<u64> = (0..=one).step_by(step as usize).collect();
        v.extend(worst_x.saturating_sub(512)..=(worst_x + 512).min(one));
        v.sort_unstable();
        v.dedup();
        v
    };
    xs.retain(|&x| x <= one);
    xs
}

/// The attribution of `p` at its worst input `(worst_n, worst_x)`.
pub(super) fn attribution(p: &Pipeline, worst_n: u16, worst_x: u64) -> Option<AttributionReport> {
    let cfg = p.config();
    let xs = replay_codes(p.f_in, worst_x);
    let coef = p.coef.as_ref().map_or(1.0, |_| {
        crate::datapath::coef_f64(cfg.coef, cfg.model, worst_n as f64)
    });
    let (lf, of) = (p.lobe_format().frac, p.out_format().frac);
    let (bl, bo) = replay_max(p, coef, worst_n, &xs, p.f_in, lf, of);
    let mut stages = vec![];
    for target in AttributionTarget::ALL {
        let Some(c) = target.exact_in(cfg) else {
            continue;
        };
        if target == AttributionTarget::CoefConst && cfg.coef == CoefSource::Safe {
            continue; // the safe constants are derived, not a rounding of a given constant
        }
        let Ok(q) = Pipeline::new(&c) else { continue };
        let (l, o) = replay_max(&q, coef, worst_n, &xs, p.f_in, lf, of);
        let share = |b: f64, v: f64| if b > 0.0 { 1.0 - v / b } else { 0.0 };
        stages.push(Attribution {
            stage: target,
            lobe_max_lsb: l,
            out_max_lsb: o,
            lobe_share: share(bl, l),
            out_share: share(bo, o),
        });
    }
    Some(AttributionReport {
        n: worst_n,
        codes: xs.len() as u64,
        baseline_lobe_max_lsb: bl,
        baseline_out_max_lsb: bo,
        stages,
    })
}
