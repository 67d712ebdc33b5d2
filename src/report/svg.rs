//! Hand-written SVG line and scatter charts (no plotting dependency).

use super::html::esc;
use super::{ConfigReport, Report};
use crate::datapath::Pipeline;
use crate::kernel::Kernel;
use crate::reference::cs16;
use std::fmt::Write as _;

const W: f64 = 720.0;
const H: f64 = 440.0;
const L: f64 = 80.0;
const R: f64 = 170.0;
const T: f64 = 40.0;
const B: f64 = 60.0;
const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];

struct Series {
    name: String,
    pts: Vec<(f64, f64)>,
    line: bool,
    /// One label per point (drawn beside it), or empty.
    labels: Vec<String>,
    /// Dash pattern of the line (`None`: solid).
    dash: Option<&'static str>,
}

impl Series {
    fn new(name: impl Into<String>, pts: Vec<(f64, f64)>, line: bool) -> Series {
        Series {
            name: name.into(),
            pts,
            line,
            labels: vec![],
            dash: None,
        }
    }
}

/// A round step for about `target` intervals over `span`: 1, 2 or 5 × 10^k.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(1e-300);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&m| m >= norm - 1e-9)
        .unwrap_or(10.0);
    m * mag
}

/// The multiples of `step` in [lo, hi].
fn ticks_in(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label: as many decimals as the step needs, a typographic minus.
fn tick_label(v: f64, step: f64) -> String {
    let dec = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{:.*}", dec, if v.abs() < step * 1e-6 { 0.0 } else { v });
    s.replace('-', "−")
}

/// A point a chart can place: finite, and positive on a log axis.
fn plottable(p: &(f64, f64), log_y: bool) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0)
}

/// The data ranges of a chart and the mapping to pixels (the y range in log10 on a log axis).
struct Frame {
    log_y: bool,
    /// Explicit x ticks (e.g. the data's widths); empty: six even steps.
    x_ticks: Vec<f64>,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Frame {
    /// The range of every plottable point (whole decades on a log axis; never empty).
    fn new(series: &[Series], log_y: bool) -> Frame {
        let mut f = Frame {
            log_y,
            x_ticks: vec![],
            x0: f64::MAX,
            x1: f64::MIN,
            y0: f64::MAX,
            y1: f64::MIN,
        };
        let pts = series
            .iter()
            .flat_map(|s| s.pts.iter())
            .filter(|p| plottable(p, log_y));
        for &(x, y) in pts {
            f.x0 = f.x0.min(x);
            f.x1 = f.x1.max(x);
            f.y0 = f.y0.min(f.ty(y));
            f.y1 = f.y1.max(f.ty(y));
        }
        if f.x0 > f.x1 {
            (f.x0, f.x1, f.y0, f.y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if log_y {
            f.y0 = f.y0.floor();
            f.y1 = f.y1.ceil();
        } else if f.y1 > f.y0 {
            // whole steps at both ends, so the ticks are round values and the frame ends on one
            let step = nice_step(f.y1 - f.y0, 5.0);
            f.y0 = (f.y0 / step - 1e-9).floor() * step;
            f.y1 = (f.y1 / step + 1e-9).ceil() * step;
        }
        if f.x1 - f.x0 < 1e-300 {
            f.x1 = f.x0 + 1.0;
        }
        if f.y1 - f.y0 < 1e-300 {
            f.y1 = f.y0 + 1.0;
        }
        f
    }

    /// A data y on the axis scale.
    fn ty(&self, v: f64) -> f64 {
        if self.log_y {
            v.max(1e-300).log10()
        } else {
            v
        }
    }

    fn px(&self, x: f64) -> f64 {
        L + (x - self.x0) / (self.x1 - self.x0) * (W - L - R)
    }

    fn py(&self, y: f64) -> f64 {
        H - B - (self.ty(y) - self.y0) / (self.y1 - self.y0) * (H - T - B)
    }

    /// The y grid lines and labels (decades on a log axis, else round steps) and, on a linear
    /// axis that spans 0, the zero line.
    fn write_y_ticks(&self, s: &mut String) {
        let (y0, y1) = (self.y0, self.y1);
        let step = nice_step(y1 - y0, 5.0);
        let yt: Vec<f64> = if self.log_y {
            (y0 as i32..=y1 as i32).map(|e| e as f64).collect()
        } else {
            ticks_in(y0, y1, step)
        };
        for t in yt {
            let y = H - B - (t - y0) / (y1 - y0) * (H - T - B);
            let label = if self.log_y {
                format!("1e{}", t as i32)
            } else {
                tick_label(t, step)
            };
            let _ = writeln!(
                s,
                r##"<line x1="{L}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{label}</text>"##,
                W - R,
                L - 6.0,
                y + 4.0
            );
        }
        if !self.log_y && y0 <= 0.0 && 0.0 <= y1 {
            let y = self.py(0.0);
            let _ = writeln!(
                s,
                r##"<line class="zero" x1="{L}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#444" stroke-width="1.2"/>"##,
                W - R
            );
        }
    }

    /// The x grid lines and labels (the explicit ticks, else round steps inside the range).
    fn write_x_ticks(&self, s: &mut String) {
        let (x0, x1) = (self.x0, self.x1);
        let step = nice_step(x1 - x0, 6.0);
        let ticks: Vec<f64> = if self.x_ticks.is_empty() {
            ticks_in(x0, x1, step)
        } else {
            self.x_ticks.clone()
        };
        let explicit = !self.x_ticks.is_empty();
        for t in ticks {
            let x = self.px(t);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" x2="{x:.1}" y1="{T}" y2="{}" stroke="#eee"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##,
                H - B,
                H - B + 16.0,
                if explicit {
                    format!("{t}")
                } else {
                    tick_label(t, step)
                }
            );
        }
    }

    /// Series `i`: a polyline (when `line`), its points (scatter, or lines of ≤ 64 points) and
    /// its legend entry.
    fn write_series(&self, s: &mut String, i: usize, se: &Series) {
        let c = COLORS[i % COLORS.len()];
        let p: Vec<(f64, f64)> = se
            .pts
            .iter()
            .copied()
            .filter(|p| plottable(p, self.log_y))
            .collect();
        if se.line && p.len() > 1 {
            let d: Vec<String> = p
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", self.px(x), self.py(y)))
                .collect();
            let dash = se
                .dash
                .map_or(String::new(), |d| format!(r#" stroke-dasharray="{d}""#));
            let _ = writeln!(
                s,
                r#"<polyline fill="none" stroke="{c}" stroke-width="1.5"{dash} points="{}"/>"#,
                d.join(" ")
            );
        }
        if !se.line || p.len() <= 64 {
            for (k, &(x, y)) in p.iter().enumerate() {
                let (cx, cy) = (self.px(x), self.py(y));
                // a different marker per series, so overlapping series stay distinguishable
                let _ = match i % 3 {
                    0 => writeln!(
                        s,
                        r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="3.5" fill="{c}"/>"#
                    ),
                    1 => writeln!(
                        s,
                        r#"<rect x="{:.1}" y="{:.1}" width="7" height="7" fill="none" stroke="{c}" stroke-width="1.5"/>"#,
                        cx - 3.5,
                        cy - 3.5
                    ),
                    _ => writeln!(
                        s,
                        r#"<path d="M{:.1},{:.1} l4,7 h-8 z" fill="{c}"/>"#,
                        cx,
                        cy - 4.5
                    ),
                };
                if let Some(l) = se.labels.get(k) {
                    let _ = writeln!(
                        s,
                        r#"<text x="{:.1}" y="{:.1}" font-size="10" fill="{c}">{}</text>"#,
                        cx + 6.0,
                        cy - 5.0 + 11.0 * (k % 2) as f64,
                        esc(l)
                    );
                }
            }
        }
        let ly = T + 16.0 + 18.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="12" height="12" fill="{c}"/><text x="{}" y="{}">{}</text>"#,
            W - R + 10.0,
            ly - 10.0,
            W - R + 28.0,
            ly,
            esc(&se.name)
        );
    }
}

fn chart(title: &str, xl: &str, yl: &str, log_y: bool, series: &[Series]) -> String {
    chart_ticks(title, xl, yl, log_y, series, vec![])
}

fn chart_ticks(
    title: &str,
    xl: &str,
    yl: &str,
    log_y: bool,
    series: &[Series],
    x_ticks: Vec<f64>,
) -> String {
    let mut f = Frame::new(series, log_y);
    f.x_ticks = x_ticks;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
        W / 2.0,
        esc(title)
    );
    let _ = writeln!(
        s,
        r##"<rect x="{L}" y="{T}" width="{}" height="{}" fill="none" stroke="#333"/>"##,
        W - L - R,
        H - T - B
    );
    f.write_y_ticks(&mut s);
    f.write_x_ticks(&mut s);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        (L + W - R) / 2.0,
        H - 18.0,
        esc(xl)
    );
    let _ = writeln!(
        s,
        r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{}</text>"#,
        H / 2.0,
        H / 2.0,
        esc(yl)
    );
    for (i, se) in series.iter().enumerate() {
        f.write_series(&mut s, i, se);
    }
    s.push_str("</svg>\n");
    s
}

/// One plot: its file name, what it shows (report.md's plot list and the HTML caption) and
/// the SVG text.
pub(super) struct Plot {
    pub file: String,
    pub caption: String,
    pub svg: String,
}

impl Plot {
    fn new(file: &str, caption: impl Into<String>, svg: String) -> Plot {
        Plot {
            file: file.into(),
            caption: caption.into(),
            svg,
        }
    }
}

/// Every plot of the report: the width plot, the error over x (when the worst config has a
/// worst input), the simulation-cost plot and one plot per hardware cost that some config has.
pub(super) fn plots(r: &Report) -> Vec<Plot> {
    let mut out = vec![Plot::new(
        "max_error_vs_width.svg",
        "max lobe error vs width per rounding (log scale), measured (solid) and the analytic bound (dashed)",
        width_plot(r),
    )];
    if let Some((caption, svg)) = error_over_x_plot(r) {
        out.push(Plot::new("error_over_x.svg", caption, svg));
    }
    out.push(Plot::new(
        "accuracy_cost.svg",
        "max error against simulation cost (glint's own, not hardware), every point named, the Pareto front marked",
        cost_plot(r),
    ));
    out.extend(hw_plots(r));
    out
}

/// `f(config)` against width for the configs of one rounding, sorted by width.
fn by_width(r: &Report, rounding: &str, f: impl Fn(&ConfigReport) -> f64) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = r
        .configs
        .iter()
        .filter(|c| c.rounding == rounding)
        .map(|c| (c.width as f64, f(c)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// Plot 1: max error vs width per rounding, measured and bound (log).
fn width_plot(r: &Report) -> String {
    let mut rounds: Vec<String> = r.configs.iter().map(|c| c.rounding.clone()).collect();
    rounds.sort();
    rounds.dedup();
    let mut series: Vec<Series> = rounds
        .iter()
        .map(|rd| {
            Series::new(
                format!("{rd} (measured)"),
                by_width(r, rd, |c| c.vs_cs16.max_abs),
                true,
            )
        })
        .collect();
    series.extend(rounds.iter().map(|rd| Series {
        dash: Some("6 4"),
        ..Series::new(format!("{rd} (bound)"), by_width(r, rd, |c| c.bound), true)
    }));
    let mut widths: Vec<f64> = r.configs.iter().map(|c| c.width as f64).collect();
    widths.sort_by(f64::total_cmp);
    widths.dedup();
    chart_ticks(
        "Max |lobe − cs16| vs width",
        "width (fraction bits)",
        "max abs error (log)",
        true,
        &series,
        widths,
    )
}

/// Plot 2: the error over x at the worst n of the worst config (in LSBs of the lobe), when
/// that config has a worst input and builds: (caption, SVG).
fn error_over_x_plot(r: &Report) -> Option<(String, String)> {
    let c = r
        .configs
        .iter()
        .max_by(|a, b| a.vs_cs16.max_lsb.total_cmp(&b.vs_cs16.max_lsb))?;
    let (Some(w), Ok(p)) = (&c.vs_cs16.argmax, Pipeline::new(&c.config)) else {
        return None;
    };
    let n = w.n;
    let one = 1u64 << p.f_in;
    // below `lo` both the lobe (0 below its first non-zero code) and cs_16 (0 for
    // x ≤ 1 − 16/n) are 0: the error is exactly 0 there
    let first = p.first_lit(n);
    let edge = ((1.0 - 16.0 / n as f64) * one as f64).floor() as u64;
    let lo = first.saturating_sub(1).min(edge);
    let step = ((one - lo) / 2048).max(1);
    let xs: Vec<u64> = (lo..=one).step_by(step as usize).collect();
    let k = Kernel::new(&p);
    let nv = vec![n; xs.len()];
    let nl = vec![p.nl.as_ref().map_or(0, |s| 1u64 << s.input_frac); xs.len()];
    let (mut lobe, mut o) = (vec![0; xs.len()], vec![0; xs.len()]);
    k.eval(
        &xs,
        &nv,
        p.nl.is_some().then_some(&nl[..]),
        &mut lobe,
        &mut o,
    );
    let sc = (p.lobe_format().frac as f64).exp2();
    let pts = xs
        .iter()
        .zip(&lobe)
        .map(|(&x, &l)| {
            let xf = x as f64 / one as f64;
            (xf, l as f64 - cs16(xf, n as f64) * sc)
        })
        .collect();
    let caption = format!(
        "lobe error over x at the worst n of the worst config ({}, n = {n}); x runs from \
         {:.6} (code {lo:#x}) to 1 because below that both the lobe (0 below its first \
         non-zero code {first:#x}, x = {:.6}) and cs_16 (0 for x ≤ 1 − 16/n = {:.6}) are 0, so \
         the error is exactly 0 there",
        c.name,
        lo as f64 / one as f64,
        first as f64 / one as f64,
        1.0 - 16.0 / n as f64
    );
    Some((
        caption,
        chart(
            &format!("{}: lobe − cs16 over x at n = {n}", c.name),
            "x",
            "error (lobe LSBs)",
            false,
            &[Series::new(format!("n = {n}"), pts, true)],
        ),
    ))
}

/// The Pareto-optimal points (no other point is both cheaper and more accurate), by cost.
fn pareto(pts: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    idx.sort_by(|&a, &b| {
        pts[a]
            .0
            .total_cmp(&pts[b].0)
            .then(pts[a].1.total_cmp(&pts[b].1))
    });
    let mut front = vec![];
    let mut best = f64::INFINITY;
    for i in idx {
        if pts[i].1 < best {
            best = pts[i].1;
            front.push(i);
        }
    }
    front
}

/// A scatter of max lobe error against a cost, every point named, the Pareto front marked.
fn front_plot(title: &str, xl: &str, named: &[(String, f64, f64)]) -> String {
    let pts: Vec<(f64, f64)> = named.iter().map(|p| (p.1, p.2)).collect();
    let front = pareto(&pts);
    chart(
        title,
        xl,
        "max abs lobe error vs cs_16 (log)",
        true,
        &[
            Series {
                labels: named.iter().map(|p| p.0.clone()).collect(),
                ..Series::new("configs", pts.clone(), false)
            },
            Series {
                dash: Some("4 3"),
                ..Series::new(
                    "Pareto-optimal",
                    front.iter().map(|&i| pts[i]).collect(),
                    true,
                )
            },
        ],
    )
}

/// Plot 3: max error against glint's simulation cost (ns per sample), with the Pareto front.
fn cost_plot(r: &Report) -> String {
    let named: Vec<(String, f64, f64)> = r
        .configs
        .iter()
        .map(|c| (c.name.clone(), c.ns_per_sample, c.vs_cs16.max_abs))
        .collect();
    front_plot(
        "Accuracy vs simulation cost (glint's model, not hardware)",
        "simulation ns per sample (1 thread)",
        &named,
    )
}

/// The hardware plots: one per cost that some config has.
fn hw_plots(r: &Report) -> Vec<Plot> {
    type Cost = fn(&super::HwCost) -> Option<f64>;
    let axes: [(&str, &str, &str, Cost); 3] = [
        (
            "cost_ice40_lut4.svg",
            "Accuracy vs iCE40 HX8K LUT4",
            "iCE40 LUT4",
            |h| h.ice40_lut4.map(|v| v as f64),
        ),
        (
            "cost_ecp5_dsp_lut.svg",
            "Accuracy vs ECP5 DSP + LUT4",
            "ECP5 DSP + LUT4",
            |h| h.ecp5_dsp_lut().map(|v| v as f64),
        ),
        (
            "cost_ice40_latency.svg",
            "Accuracy vs iCE40 latency",
            "iCE40 latency (ns at Fmax)",
            |h| h.ice40_latency_ns,
        ),
    ];
    let mut out = vec![];
    for (file, title, xl, f) in axes {
        let named: Vec<(String, f64, f64)> = r
            .configs
            .iter()
            .filter_map(|c| Some((c.name.clone(), f(c.hw.as_ref()?)?, c.vs_cs16.max_abs)))
            .collect();
        if !named.is_empty() {
            let caption = format!(
                "max error against {xl}, every point named, the Pareto-optimal configs marked"
            );
            out.push(Plot::new(file, caption, front_plot(title, xl, &named)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The y tick labels (right-aligned texts) of a chart.
    fn y_labels(svg: &str) -> Vec<f64> {
        svg.split(r#"text-anchor="end">"#)
            .skip(1)
            .map(|t| t[..t.find('<').unwrap()].replace('−', "-").parse().unwrap())
            .collect()
    }

    #[test]
    fn linear_ticks_are_round_and_zero_has_a_line() {
        // an error curve from −0.903 to 12.007 over x in [0.9375, 1]
        let pts: Vec<(f64, f64)> = (0..=64)
            .map(|i| {
                let x = 0.9375 + i as f64 / 1024.0;
                (x, -0.903 + 12.91 * (i as f64 / 64.0).powi(3))
            })
            .collect();
        let svg = chart("t", "x", "y", false, &[Series::new("e", pts, true)]);
        let ys = y_labels(&svg);
        assert!(ys.len() >= 4, "{ys:?}");
        let step = ys[1] - ys[0];
        assert!(
            [1.0, 2.0, 5.0].iter().any(|m| (step - m).abs() < 1e-9),
            "{ys:?}"
        );
        for y in &ys {
            assert!((y / step - (y / step).round()).abs() < 1e-9, "{ys:?}");
        }
        assert!(ys[0] <= -0.903 && *ys.last().unwrap() >= 12.007, "{ys:?}");
        assert!(ys.contains(&0.0), "{ys:?}");
        assert!(svg.contains(r#"class="zero""#));
        // x labels: multiples of a round step, none like 0.949
        let xs: Vec<f64> = svg
            .split(r#"text-anchor="middle">"#)
            .skip(1)
            .filter_map(|t| t[..t.find('<').unwrap()].parse().ok())
            .collect();
        assert!(xs.len() >= 3, "{xs:?}");
        let xstep = xs[1] - xs[0];
        let k = xstep / 10f64.powf(xstep.log10().floor());
        assert!(
            [1.0, 2.0, 5.0].iter().any(|m| (k - m).abs() < 1e-6),
            "{xs:?}"
        );
        assert!(xs.iter().all(|x| (0.9375..=1.0).contains(x)), "{xs:?}");
    }

    #[test]
    fn no_zero_line_when_zero_is_outside_or_on_a_log_axis() {
        let pts = vec![(1.0, 3.0), (2.0, 7.0)];
        assert!(
            !chart("t", "x", "y", false, &[Series::new("e", pts.clone(), true)])
                .contains("class=\"zero\"")
        );
        assert!(
            !chart("t", "x", "y", true, &[Series::new("e", pts, true)]).contains("class=\"zero\"")
        );
    }
}
