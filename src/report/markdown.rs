//! `report.md`: the table a hardware engineer reads first, then one section per detail.

use super::{AttributionTarget, ConfigReport, EnergyRow, Report, LOOSE_FACTOR};
use crate::datapath::{N_MAX, N_MIN};
use std::fmt::Write as _;

/// `0`, or three significant digits in exponent notation.
fn fmt_e(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.3e}")
    }
}

impl Report {
    /// The Markdown text: the table a hardware engineer reads first, then the details.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        self.write_summary(&mut s);
        self.write_vs_cos_n(&mut s);
        self.write_cs16_details(&mut s);
        self.write_output(&mut s);
        self.write_attribution(&mut s);
        self.write_energy(&mut s);
        let _ = writeln!(
            s,
            "\n## Plots\n\n- `max_error_vs_width.svg`: max lobe error vs width per rounding (log scale)\n\
             - `error_over_x.svg`: lobe error over x at the worst n of the worst config\n\
             - `accuracy_cost.svg`: max error against simulation cost, with the Pareto front\n"
        );
        s
    }

    /// Title, legend and the first table: one row per config, the lobe against cs_16.
    fn write_summary(&self, s: &mut String) {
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
            let _ = writeln!(s, "{}", summary_row(c));
        }
    }

    /// The lobe against cos^n, with the replay of the worst input.
    fn write_vs_cos_n(&self, s: &mut String) {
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
    }

    /// Bias, RMS, exactness and monotonicity of the lobe against cs_16.
    fn write_cs16_details(&self, s: &mut String) {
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
    }

    /// The output (coef · lobe) against both references.
    fn write_output(&self, s: &mut String) {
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
    }

    /// One column per [`AttributionTarget`]: the lobe / output share of the max error.
    fn write_attribution(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\n## Per-stage error attribution\n\nAt each config's worst n for the lobe (the n of the \
             headline max error), the max error over x with one \
             stage made exact (48 fraction bits); share = 1 − (max with that stage exact) / \
             (max as built): how much of the max error that stage's rounding accounts for.\n"
        );
        let names: Vec<&str> = AttributionTarget::ALL.iter().map(|t| t.name()).collect();
        let _ = writeln!(
            s,
            "| config | n | baseline lobe / out LSB | {} |",
            names.join(" | ")
        );
        let _ = writeln!(s, "|---|---|---|{}", "---|".repeat(names.len()));
        for c in &self.configs {
            let Some(a) = &c.attribution else { continue };
            let cells: Vec<String> = AttributionTarget::ALL
                .iter()
                .map(|&t| {
                    a.get(t).map_or("-".into(), |x| {
                        format!("{:.0}% / {:.0}%", 100.0 * x.lobe_share, 100.0 * x.out_share)
                    })
                })
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} / {:.3} | {} |",
                c.name,
                a.n,
                a.baseline_lobe_max_lsb,
                a.baseline_out_max_lsb,
                cells.join(" | ")
            );
        }
    }

    /// The energy table (only when `glint report` filled it).
    fn write_energy(&self, s: &mut String) {
        if self.energy.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "\n## Energy: paper, exact and safe coefficients\n\nMax / min over n = {N_MIN}..={N_MAX} of \
             the output's reflectance over the full input grid (N·L = 1). Above 1 (bold) the \
             quantized pipeline gains energy; `safe` never does.\n"
        );
        let _ = writeln!(
            s,
            "| width | rounding | model | paper max / min | exact max / min | safe max / min |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for e in &self.energy {
            let _ = writeln!(s, "{}", energy_row(e));
        }
    }
}

/// A row of the first table.
fn summary_row(c: &ConfigReport) -> String {
    format!(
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
    )
}

/// A row of the energy table: max (bold above 1) / min per coefficient source.
fn energy_row(e: &EnergyRow) -> String {
    let f = |v: [f64; 2]| {
        let m = if v[0] > 1.0 {
            format!("**{:.4}**", v[0])
        } else {
            format!("{:.4}", v[0])
        };
        format!("{m} / {:.4}", v[1])
    };
    format!(
        "| {} | {} | {} | {} | {} | {} |",
        e.width,
        e.rounding,
        e.model,
        f(e.paper),
        f(e.exact),
        f(e.safe)
    )
}
