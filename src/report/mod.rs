//! The word-width trade-off report: metrics derived from a sweep's [`State`], the analytic
//! bound beside the measured maximum, per-stage error attribution, simulation cost, energy,
//! and the files (`report.json`, `report.md`, SVG plots), each written atomically.

mod svg;

use crate::datapath::{albedo_of_sum, CoefSource, Config, Pipeline, N_MIN};
use crate::format::Round;
use crate::kernel::Kernel;
use crate::reference::{cs16, Model};
use crate::sweep::{Mode, State, Stats};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// A bound is reported as loose when it exceeds the measured maximum by more than this factor.
pub const LOOSE_FACTOR: f64 = 4.0;

/// The worst input, ready to replay.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Worst {
    /// The x code, `0x` hex.
    pub x_bits: String,
    /// The exponent.
    pub n: u16,
    /// The N·L code, for the modified models.
    pub nl_bits: Option<String>,
    /// The signed error there, in output LSBs.
    pub err_lsb: f64,
    /// `glint eval` arguments that replay it (with `--config` the config's JSON).
    pub replay: String,
}

/// Error metrics of one output against one reference.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Metrics {
    /// max |error| (absolute).
    pub max_abs: f64,
    /// max |error| in output LSBs.
    pub max_lsb: f64,
    /// Mean error (bias), absolute.
    pub mean: f64,
    /// RMS error, absolute.
    pub rms: f64,
    /// Mean error in LSBs.
    pub mean_lsb: f64,
    /// RMS error in LSBs.
    pub rms_lsb: f64,
    /// Fraction with |error| ≤ ½ LSB.
    pub exact_fraction: f64,
    /// Fraction with |error| < 1 LSB.
    pub faithful_fraction: f64,
    /// Where the largest |error| is.
    pub argmax: Option<Worst>,
}

impl Metrics {
    /// `frac`: fraction bits of the compared output; `nl_frac`: of the N·L input (for the
    /// replay line).
    fn new(s: &Stats, frac: u32, nl_frac: u32) -> Metrics {
        let lsb = (-(frac as f64)).exp2();
        let c = s.count.max(1) as f64;
        Metrics {
            max_abs: s.max_lsb * lsb,
            max_lsb: s.max_lsb,
            mean: s.mean_lsb() * lsb,
            rms: s.rms_lsb() * lsb,
            mean_lsb: s.mean_lsb(),
            rms_lsb: s.rms_lsb(),
            exact_fraction: s.exact as f64 / c,
            faithful_fraction: s.faithful as f64 / c,
            argmax: s.argmax.map(|a| Worst {
                x_bits: format!("{:#x}", a.x),
                n: a.n,
                nl_bits: a.nl.map(|v| format!("{v:#x}")),
                err_lsb: a.err_lsb,
                replay: format!(
                    "--n {} --x-bits {:#x}{}",
                    a.n,
                    a.x,
                    a.nl.map_or(String::new(), |v| format!(
                        " --nl {}",
                        v as f64 / 2f64.powi(nl_frac as i32)
                    ))
                ),
            }),
        }
    }
}

/// Both references.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Pair {
    /// Against coef_f64 · cs_16.
    pub vs_cs16: Metrics,
    /// Against coef_f64 · cos^n.
    pub vs_cos_n: Metrics,
}

/// What making one stage exact (48 fraction bits) does to the worst n's maximum error.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Attribution {
    /// The stage made exact.
    pub stage: String,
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
    pub n: u32,
    /// Codes replayed (all, or a stride plus a window around the worst x).
    pub codes: u64,
    /// The lobe's max error with every stage as configured, in LSBs.
    pub baseline_lobe_max_lsb: f64,
    /// The output's, in LSBs.
    pub baseline_out_max_lsb: f64,
    /// One row per rounding stage.
    pub stages: Vec<Attribution>,
}

/// Everything reported for one config.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConfigReport {
    /// The config's name.
    pub name: String,
    /// The normalized config.
    pub config: Config,
    /// Input fraction bits (the family's width).
    pub width: u32,
    /// The rounding of the rounding stages ("mixed" when they differ).
    pub rounding: String,
    /// Samples evaluated.
    pub samples: u64,
    /// Every input code × every n (else stratified sampling plus the hard cases).
    pub exhaustive: bool,
    /// The lobe (sq4) against f64 cs_16 at the same input.
    pub vs_cs16: Metrics,
    /// The lobe against f64 cos^n.
    pub vs_cos_n: Metrics,
    /// The output (coef stage) against coef_f64 · cs_16 and coef_f64 · cos^n, N·L = 1.
    pub output: Pair,
    /// Of the lobe vs cs_16.
    pub faithful_fraction: f64,
    /// Of the lobe vs cs_16: |error| ≤ ½ LSB.
    pub exact_fraction: f64,
    /// Adjacent code pairs at fixed n where the lobe decreases as x increases.
    pub monotonic_violations: u64,
    /// The same for the output.
    pub output_monotonic_violations: u64,
    /// Adjacent pairs checked.
    pub monotonic_pairs: u64,
    /// The analytic bound on |lobe − cs_16| (absolute).
    pub bound: f64,
    /// bound / measured max.
    pub bound_ratio: f64,
    /// bound > [`LOOSE_FACTOR`] × measured.
    pub bound_loose: bool,
    /// Measured max ≤ bound.
    pub bound_holds: bool,
    /// Single-thread simulation cost of `Kernel::eval` for this config.
    pub ns_per_sample: f64,
    /// Max over n of the grid reflectance of the output (None when there is no coef stage).
    pub max_albedo: Option<f64>,
    /// The n of the maximum.
    pub max_albedo_n: Option<u32>,
    /// Min over n of the reflectance.
    pub min_albedo: Option<f64>,
    /// How many n have reflectance above 1.
    pub albedo_over_1: u32,
    /// The reflectance of every n (index n − n_lo); estimated from the strata when sampled.
    pub albedo: Vec<f64>,
    /// Per-stage error attribution at the worst n.
    pub attribution: Option<AttributionReport>,
}

/// One row of the energy table: a width/rounding/model with three coefficient sources.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EnergyRow {
    /// Fraction bits at every stage.
    pub width: u32,
    /// Rounding at every stage.
    pub rounding: String,
    /// The lobe model.
    pub model: Model,
    /// Max and min over n of the reflectance, per source: paper, exact, safe.
    pub paper: [f64; 2],
    /// With the exact coefficient.
    pub exact: [f64; 2],
    /// With the safe coefficient.
    pub safe: [f64; 2],
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The crate version that wrote it.
    pub glint_version: String,
    /// The exponents swept (inclusive).
    pub n_range: [u32; 2],
    /// One entry per config of the family.
    pub configs: Vec<ConfigReport>,
    /// Paper, exact and safe coefficients side by side (only `glint report` fills it).
    pub energy: Vec<EnergyRow>,
    /// Wall time of the run in seconds (not part of the metrics).
    pub elapsed_s: f64,
}

fn rounding_label(c: &Config) -> String {
    let mut r: Vec<Round> = vec![c.mul.round];
    r.extend(c.square.iter().map(|s| s.round));
    if let Some(cm) = &c.coef_mul {
        r.push(cm.round);
    }
    if r.iter().all(|&x| x == r[0]) {
        r[0].name().into()
    } else {
        "mixed".into()
    }
}

/// Single-thread ns per sample of `Kernel::eval` (best of three runs over 2^16 samples).
pub fn ns_per_sample(p: &Pipeline) -> f64 {
    let k = Kernel::new(p);
    let len = 1 << 16;
    let one = 1u64 << p.f_in;
    let x: Vec<u64> = (0..len as u64)
        .map(|i| one - (i * 2654435761) % (one / 8 + 1))
        .collect();
    let n: Vec<u16> = (0..len).map(|i| (16 + (i * 7) % 1009) as u16).collect();
    let nl = vec![p.nl.as_ref().map_or(0, |s| 1u64 << s.input_frac); len];
    let (mut lobe, mut out) = (vec![0; len], vec![0; len]);
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        k.eval(
            &x,
            &n,
            p.nl.is_some().then_some(&nl[..]),
            &mut lobe,
            &mut out,
        );
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / len as f64);
        std::hint::black_box(&out);
    }
    best
}

/// The config with one stage exact (48 fraction bits), or `None` if the stage is absent.
fn with_exact(c: &Config, stage: &str) -> Option<Config> {
    let mut c = c.clone();
    match stage {
        "mul" => c.mul.frac = 48,
        "sq1" => c.square[0].frac = 48,
        "sq2" => c.square[1].frac = 48,
        "sq3" => c.square[2].frac = 48,
        "sq4" => c.square[3].frac = 48,
        "nl" => c.nl.as_mut()?.frac = 48,
        "coef" => c.coef_mul.as_mut()?.frac = 48,
        "coef-const" => c.coef_mul.as_mut()?.const_frac = Some(48),
        _ => return None,
    }
    Some(c)
}

/// Max |lobe − cs16| (in `lobe_frac` LSBs) and |out − coef·cs16| (in `out_frac` LSBs) at n.
fn replay_max(
    p: &Pipeline,
    coef: f64,
    n: u32,
    xs: &[u64],
    f_in: u32,
    lobe_frac: u32,
    out_frac: u32,
) -> (f64, f64) {
    let k = Kernel::new(p);
    let nv = vec![n as u16; xs.len()];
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

fn attribution(p: &Pipeline, worst_n: u32, worst_x: u64) -> Option<AttributionReport> {
    let cfg = p.config();
    let one = 1u64 << p.f_in;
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
    let coef = p.coef.as_ref().map_or(1.0, |_| {
        crate::datapath::coef_f64(cfg.coef, cfg.model, worst_n as f64)
    });
    let (lf, of) = (p.lobe_format().frac, p.out_format().frac);
    let (bl, bo) = replay_max(p, coef, worst_n, &xs, p.f_in, lf, of);
    let mut stages = vec![];
    for st in [
        "mul",
        "sq1",
        "sq2",
        "sq3",
        "sq4",
        "nl",
        "coef",
        "coef-const",
    ] {
        let Some(c) = with_exact(cfg, st) else {
            continue;
        };
        if st == "coef-const" && cfg.coef == CoefSource::Safe {
            continue; // the safe constants are derived, not a rounding of a given constant
        }
        let Ok(q) = Pipeline::new(&c) else { continue };
        let (l, o) = replay_max(&q, coef, worst_n, &xs, p.f_in, lf, of);
        let share = |b: f64, v: f64| if b > 0.0 { 1.0 - v / b } else { 0.0 };
        stages.push(Attribution {
            stage: st.into(),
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

/// Derive the report of a (merged) sweep state. `timing` measures `ns_per_sample` (set it to
/// false for reproducible output; the field is then 0).
pub fn build(state: &State, timing: bool) -> crate::Result<Report> {
    let mut configs = vec![];
    for run in &state.configs {
        let p = Pipeline::new(&run.config)?;
        let a = &run.acc;
        let (lf, of) = (p.lobe_format().frac, p.out_format().frac);
        let nlf = p.nl.as_ref().map_or(0, |s| s.input_frac);
        let vs_cs16 = Metrics::new(&a.lobe_cs16, lf, nlf);
        let bound = p.lobe_error_bound();
        let measured = vs_cs16.max_abs;
        let albedo: Vec<f64> = (state.spec.n_lo..=state.spec.n_hi)
            .map(|n| albedo_of_sum(&p, a.albedo_sum[(n - N_MIN) as usize]))
            .collect();
        let has_coef = p.coef.is_some();
        let (mut amax, mut amax_n, mut amin) = (f64::NEG_INFINITY, 0, f64::INFINITY);
        for (i, &v) in albedo.iter().enumerate() {
            if v > amax {
                amax = v;
                amax_n = state.spec.n_lo + i as u32;
            }
            amin = amin.min(v);
        }
        // attribute at the lobe's worst input: the lobe's max error is the report's headline
        let worst = a.lobe_cs16.argmax.or(a.out_cs16.argmax);
        configs.push(ConfigReport {
            name: run.config.name.clone(),
            config: run.config.clone(),
            width: run.config.input.frac,
            rounding: rounding_label(&run.config),
            samples: a.lobe_cs16.count,
            exhaustive: run.mode == Mode::Exhaustive,
            faithful_fraction: vs_cs16.faithful_fraction,
            exact_fraction: vs_cs16.exact_fraction,
            vs_cos_n: Metrics::new(&a.lobe_cos_n, lf, nlf),
            output: Pair {
                vs_cs16: Metrics::new(&a.out_cs16, of, nlf),
                vs_cos_n: Metrics::new(&a.out_cos_n, of, nlf),
            },
            vs_cs16,
            monotonic_violations: a.lobe_decreases,
            output_monotonic_violations: a.out_decreases,
            monotonic_pairs: a.pairs,
            bound,
            bound_ratio: if measured > 0.0 {
                bound / measured
            } else {
                f64::INFINITY
            },
            bound_loose: bound > LOOSE_FACTOR * measured,
            bound_holds: measured <= bound,
            ns_per_sample: if timing { ns_per_sample(&p) } else { 0.0 },
            max_albedo: has_coef.then_some(amax),
            max_albedo_n: has_coef.then_some(amax_n),
            min_albedo: has_coef.then_some(amin),
            albedo_over_1: if has_coef {
                albedo.iter().filter(|&&v| v > 1.0).count() as u32
            } else {
                0
            },
            albedo: if has_coef { albedo } else { vec![] },
            attribution: worst.and_then(|w| attribution(&p, w.n as u32, w.x)),
        });
    }
    Ok(Report {
        glint_version: env!("CARGO_PKG_VERSION").into(),
        n_range: [state.spec.n_lo, state.spec.n_hi],
        configs,
        energy: vec![],
        elapsed_s: 0.0,
    })
}

/// The energy table: for each `(width, rounding)` and model, the max and min over n of the
/// reflectance with the paper, exact and safe coefficients (evaluated over the lit codes of
/// the full input grid; practical up to about 16 bits).
pub fn energy_table(widths: &[u32], roundings: &[Round]) -> crate::Result<Vec<EnergyRow>> {
    use rayon::prelude::*;
    let mut jobs = vec![];
    for &w in widths {
        for &r in roundings {
            for m in Model::ALL {
                jobs.push((w, r, m));
            }
        }
    }
    jobs.par_iter()
        .map(|&(w, r, m)| {
            let range = |src: CoefSource| -> crate::Result<[f64; 2]> {
                let c = Config::uniform("e", w, r, m, src);
                let p = Pipeline::new(&c)?;
                let v: Vec<f64> = (N_MIN..=crate::datapath::N_MAX)
                    .map(|n| p.albedo(n))
                    .collect();
                Ok([
                    v.iter().cloned().fold(f64::MIN, f64::max),
                    v.iter().cloned().fold(f64::MAX, f64::min),
                ])
            };
            Ok(EnergyRow {
                width: w,
                rounding: r.name().into(),
                model: m,
                paper: range(CoefSource::Paper)?,
                exact: range(CoefSource::Exact)?,
                safe: range(CoefSource::Safe)?,
            })
        })
        .collect()
}

fn fmt_e(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.3e}")
    }
}

impl Report {
    /// The JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serializable")
    }

    /// The Markdown text: the table a hardware engineer reads first, then the details.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# glint word-width report\n");
        let _ = writeln!(
            s,
            "glint {}, n = {}..={}. Errors of the **lobe** (sq4) against f64 cs_16 at the same \
             quantized input; bound = analytic bound on that error (`loose` when > {LOOSE_FACTOR}× \
             the measured max); albedo = max over n of the output's hemispherical reflectance \
             (N·L = 1), **> 1 gains energy**.\n",
            self.glint_version, self.n_range[0], self.n_range[1]
        );
        let _ = writeln!(s, "| config | width | rounding | samples | max err | max LSB | faithful | bound | bound/max | ns/sample | max albedo |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
        for c in &self.configs {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {}{} | {} | {:.3} | {:.2}% | {} | {:.2}{}{} | {:.2} | {} |",
                c.name,
                c.width,
                c.rounding,
                c.samples,
                if c.exhaustive { " (all)" } else { " (sampled)" },
                fmt_e(c.vs_cs16.max_abs),
                c.vs_cs16.max_lsb,
                100.0 * c.faithful_fraction,
                fmt_e(c.bound),
                c.bound_ratio,
                if c.bound_loose { " loose" } else { "" },
                if c.bound_holds { "" } else { " **EXCEEDED**" },
                c.ns_per_sample,
                match c.max_albedo {
                    Some(a) if a > 1.0 => format!("**{a:.4}** (n={})", c.max_albedo_n.unwrap()),
                    Some(a) => format!("{a:.4}"),
                    None => "-".into(),
                }
            );
        }
        let _ = writeln!(
            s,
            "\n## Lobe against cos^n (quantization + approximation)\n"
        );
        let _ = writeln!(
            s,
            "| config | max err | mean | rms | worst (replay with `glint eval`) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for c in &self.configs {
            let m = &c.vs_cos_n;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                c.name,
                fmt_e(m.max_abs),
                fmt_e(m.mean),
                fmt_e(m.rms),
                m.argmax
                    .as_ref()
                    .map_or("-".into(), |a| format!("`{}`", a.replay))
            );
        }
        let _ = writeln!(s, "\n## Lobe against cs_16: details\n");
        let _ = writeln!(
            s,
            "| config | mean (bias) | rms | exact | monotonicity violations | worst |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for c in &self.configs {
            let m = &c.vs_cs16;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2}% | {} of {} pairs | {} |",
                c.name,
                fmt_e(m.mean),
                fmt_e(m.rms),
                100.0 * m.exact_fraction,
                c.monotonic_violations,
                c.monotonic_pairs,
                m.argmax.as_ref().map_or("-".into(), |a| format!(
                    "`{}` ({:+.3} LSB)",
                    a.replay, a.err_lsb
                ))
            );
        }
        let _ = writeln!(
            s,
            "\n## Output (coef · lobe, N·L = 1) against coef_f64 · cs_16 and coef_f64 · cos^n\n"
        );
        let _ = writeln!(s, "| config | max err vs cs_16 | max LSB | faithful | max err vs cos^n | monotonicity violations | min albedo |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for c in &self.configs {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {:.2}% | {} | {} | {} |",
                c.name,
                fmt_e(c.output.vs_cs16.max_abs),
                c.output.vs_cs16.max_lsb,
                100.0 * c.output.vs_cs16.faithful_fraction,
                fmt_e(c.output.vs_cos_n.max_abs),
                c.output_monotonic_violations,
                c.min_albedo.map_or("-".into(), |v| format!("{v:.4}"))
            );
        }
        let _ = writeln!(
            s,
            "\n## Per-stage error attribution\n\nAt each config's worst n for the lobe (the n of the \
             headline max error), the max error over x with one \
             stage made exact (48 fraction bits); share = 1 − (max with that stage exact) / \
             (max as built): how much of the max error that stage's rounding accounts for.\n"
        );
        let _ = writeln!(s, "| config | n | baseline lobe / out LSB | mul | sq1 | sq2 | sq3 | sq4 | nl | coef | coef-const |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
        for c in &self.configs {
            let Some(a) = &c.attribution else { continue };
            let cell = |st: &str| {
                a.stages
                    .iter()
                    .find(|x| x.stage == st)
                    .map_or("-".into(), |x| {
                        format!("{:.0}% / {:.0}%", 100.0 * x.lobe_share, 100.0 * x.out_share)
                    })
            };
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} / {:.3} | {} | {} | {} | {} | {} | {} | {} | {} |",
                c.name,
                a.n,
                a.baseline_lobe_max_lsb,
                a.baseline_out_max_lsb,
                cell("mul"),
                cell("sq1"),
                cell("sq2"),
                cell("sq3"),
                cell("sq4"),
                cell("nl"),
                cell("coef"),
                cell("coef-const")
            );
        }
        if !self.energy.is_empty() {
            let _ = writeln!(
                s,
                "\n## Energy: paper, exact and safe coefficients\n\nMax / min over n = 16..=1024 of \
                 the output's reflectance over the full input grid (N·L = 1). Above 1 (bold) the \
                 quantized pipeline gains energy; `safe` never does.\n"
            );
            let _ = writeln!(
                s,
                "| width | rounding | model | paper max / min | exact max / min | safe max / min |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|");
            let f = |v: [f64; 2]| {
                let m = if v[0] > 1.0 {
                    format!("**{:.4}**", v[0])
                } else {
                    format!("{:.4}", v[0])
                };
                format!("{m} / {:.4}", v[1])
            };
            for e in &self.energy {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} |",
                    e.width,
                    e.rounding,
                    e.model,
                    f(e.paper),
                    f(e.exact),
                    f(e.safe)
                );
            }
        }
        let _ = writeln!(
            s,
            "\n## Plots\n\n- `max_error_vs_width.svg`: max lobe error vs width per rounding (log scale)\n\
             - `error_over_x.svg`: lobe error over x at the worst n of the worst config\n\
             - `accuracy_cost.svg`: max error against simulation cost, with the Pareto front\n"
        );
        s
    }
}

/// Write `contents` to `path` atomically (a temporary name in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &str) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path)
}

/// Write `report.json`, `report.md` and the SVG plots into `dir` (created if missing).
pub fn write(dir: &Path, r: &Report) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_atomic(&dir.join("report.json"), &r.to_json())?;
    write_atomic(&dir.join("report.md"), &r.to_markdown())?;
    for (name, text) in svg::plots(r) {
        write_atomic(&dir.join(name), &text)?;
    }
    Ok(())
}
