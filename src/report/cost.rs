//! Hardware cost beside the error: `glint::hw` figures (iCE40 HX8K and ECP5 25K) per config,
//! and the recommendation (the cheapest config of the family that meets each target).

use super::{ConfigReport, Report};
use crate::datapath::Config;
use crate::hw::{self, HwResult, Options, Target};
use serde::Serialize;
use std::path::Path;

/// The targets the report costs configs on.
pub const TARGETS: [Target; 2] = [Target::Ice40Hx8k, Target::Ecp5_25k];

/// The hardware figures of one config (from `glint::hw`; `None` where the target did not run
/// or the design did not fit).
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct HwCost {
    /// iCE40 HX8K: four-input LUTs.
    pub ice40_lut4: Option<u64>,
    /// iCE40 HX8K: post-route Fmax (MHz).
    pub ice40_fmax_mhz: Option<f64>,
    /// iCE40 HX8K: latency at Fmax (ns).
    pub ice40_latency_ns: Option<f64>,
    /// iCE40 HX8K: whether it was placed and routed.
    pub ice40_fits: Option<bool>,
    /// ECP5 25K: hard multipliers (MULT18X18D).
    pub ecp5_dsp: Option<u64>,
    /// ECP5 25K: four-input LUTs.
    pub ecp5_lut4: Option<u64>,
    /// ECP5 25K: latency at Fmax (ns).
    pub ecp5_latency_ns: Option<f64>,
}

impl HwCost {
    /// ECP5 DSP + LUT4 (the cost axis of the ECP5 plot).
    pub fn ecp5_dsp_lut(&self) -> Option<u64> {
        Some(self.ecp5_dsp? + self.ecp5_lut4?)
    }
}

/// The hardware figures of a family on [`TARGETS`]: per target its results, or why there are
/// none (tools missing, a run that failed).
#[derive(Debug, Clone)]
pub struct Figures {
    per_target: Vec<(Target, std::result::Result<Vec<HwResult>, String>)>,
}

/// Run `glint::hw` (cached; every run of both targets in one pool of one worker per core, the
/// longest first) for every config of `family` on [`TARGETS`], logs under `logs_dir`. Needs no
/// report, so it can run while the sweep does.
pub fn compute(family: &[Config], logs_dir: &Path) -> Figures {
    let opts = Options::new(logs_dir);
    let per_target = TARGETS
        .into_iter()
        .zip(hw::run_targets(family, &TARGETS, &opts))
        .map(|(t, r)| (t, r.map_err(|e| e.to_string())))
        .collect();
    Figures { per_target }
}

/// Put `figures` beside each config's error (matched by name) and recompute the
/// recommendation; `None` (`--no-hw`) notes that the columns were skipped. A target without
/// figures leaves its columns empty and a note saying why, with the install command.
pub fn finish(r: &mut Report, figures: Option<&Figures>) {
    match figures {
        None => r.hw_notes.push(
            "hardware columns skipped (--no-hw or GLINT_NO_HW; without it glint hw runs on \
             iCE40 and ECP5 for every config, cached)"
                .into(),
        ),
        Some(f) => {
            for c in &mut r.configs {
                c.hw = Some(HwCost::default());
            }
            for (target, res) in &f.per_target {
                match res {
                    Ok(results) => {
                        for c in &mut r.configs {
                            if let Some(h) = results.iter().find(|h| h.config == c.name) {
                                fill(c.hw.as_mut().expect("set above"), *target, h);
                            }
                        }
                        if let Some(h) = results.first() {
                            r.hw_notes.push(format!(
                                "{}: Yosys + nextpnr, placer seed {}, pipelining {} (see docs/hw.md)",
                                target.name(),
                                h.seeds.first().copied().unwrap_or(hw::flow::SEED),
                                hw::Pipelining::of_params(&h.params)
                            ));
                        }
                    }
                    Err(e) => r.hw_notes.push(format!(
                        "{}: no figures ({e}); install: {}",
                        target.name(),
                        hw::install_hint(*target)
                    )),
                }
            }
        }
    }
    r.recommendations = recommend(r);
}

/// [`compute`] for the configs of `r`, then [`finish`].
pub fn attach(r: &mut Report, logs_dir: &Path) {
    let family: Vec<_> = r.configs.iter().map(|c| c.config.clone()).collect();
    let f = compute(&family, logs_dir);
    finish(r, Some(&f));
}

fn fill(c: &mut HwCost, target: Target, h: &HwResult) {
    match target {
        Target::Ice40Hx8k => {
            c.ice40_lut4 = h.lut4;
            c.ice40_fmax_mhz = h.fmax_mhz;
            c.ice40_latency_ns = h.latency_ns;
            c.ice40_fits = h.fits;
        }
        Target::Ecp5_25k => {
            c.ecp5_dsp = h.dsp;
            c.ecp5_lut4 = h.lut4;
            c.ecp5_latency_ns = h.latency_ns;
        }
        Target::Generic => {}
    }
}

/// A target of the recommendation: faithful to `bits` output bits against a reference.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Recommendation {
    /// The reference: "cs_16" or "cos^n".
    pub reference: String,
    /// Output bits: max |lobe error| < 2^-bits.
    pub bits: u32,
    /// The cheapest config of the family that meets it.
    pub config: Option<String>,
    /// What "cheapest" was measured by: "iCE40 LUT4" or "total bits".
    pub cost_by: String,
    /// The cost of the chosen config in that measure.
    pub cost: Option<f64>,
    /// The sentence printed in report.md.
    pub sentence: String,
}

/// The default targets' bits.
pub const TARGET_BITS: [u32; 3] = [8, 10, 12];

/// Total fraction bits of a config's rounding stages (the cost when there are no hw figures).
fn total_bits(c: &ConfigReport) -> f64 {
    let k = &c.config;
    (k.input.frac
        + k.mul.frac
        + k.square.iter().map(|s| s.frac).sum::<u32>()
        + k.coef_mul.as_ref().map_or(0, |m| m.frac)) as f64
}

/// For each reference and each of [`TARGET_BITS`], the cheapest config (by iCE40 LUT4 when
/// every config has it, else by total bits) whose lobe max |error| is below 2^-bits.
pub fn recommend(r: &Report) -> Vec<Recommendation> {
    let by_lut = !r.configs.is_empty()
        && r.configs
            .iter()
            .all(|c| c.hw.as_ref().is_some_and(|h| h.ice40_lut4.is_some()));
    let cost = |c: &ConfigReport| -> f64 {
        if by_lut {
            c.hw.as_ref().and_then(|h| h.ice40_lut4).unwrap_or(u64::MAX) as f64
        } else {
            total_bits(c)
        }
    };
    let cost_by = if by_lut { "iCE40 LUT4" } else { "total bits" };
    let mut out = vec![];
    for reference in ["cs_16", "cos^n"] {
        let err = |c: &ConfigReport| {
            if reference == "cs_16" {
                c.vs_cs16.max_abs
            } else {
                c.vs_cos_n.max_abs
            }
        };
        let best_err = r.configs.iter().map(err).fold(f64::INFINITY, f64::min);
        for bits in TARGET_BITS {
            let limit = (-(bits as f64)).exp2();
            let pick = r
                .configs
                .iter()
                .filter(|c| err(c) < limit)
                .min_by(|a, b| cost(a).total_cmp(&cost(b)).then(a.name.cmp(&b.name)));
            let sentence = match pick {
                Some(c) => format!(
                    "Faithful to {bits} bits against {reference} (max |error| {:.3e} < 2^-{bits}): \
                     **{}**, the cheapest that meets it by {cost_by} ({}){}.",
                    err(c),
                    c.name,
                    cost(c),
                    if c.exhaustive { "" } else { ", error sampled†" }
                ),
                None => format!(
                    "Faithful to {bits} bits against {reference}: **no config of the family** \
                     meets it; the smallest max |error| is {best_err:.3e} ({:.2} effective bits){}.",
                    -best_err.log2(),
                    if reference == "cos^n" {
                        " — against cos^n the cs_16 approximation error itself dominates, \
                         so no width improves on it"
                    } else {
                        " — a wider config than the family's widest is needed"
                    }
                ),
            };
            out.push(Recommendation {
                reference: reference.into(),
                bits,
                config: pick.map(|c| c.name.clone()),
                cost_by: cost_by.into(),
                cost: pick.map(cost),
                sentence,
            });
        }
    }
    out
}
