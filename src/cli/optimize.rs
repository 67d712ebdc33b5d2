//! `glint optimize`: the cheapest lobe datapath within a target error, with its proof, the
//! error-vs-cost front and the uniform comparison (confirmed with `glint hw` when the tools
//! are installed).

use clap::Args;
use glint::hw::{self, Target};
use glint::optimize::frontier::{self, Frontier, Measured};
use glint::optimize::model::{model_features, with_model};
use glint::optimize::search::CostFn;
use glint::optimize::Features;
use glint::optimize::{
    cost_bits, input, output, parse_reference, search_targets, uniform_best, AreaModel, Cand,
    Field, Found, InputError, Objective, Outcome, Problem,
};
use glint::progress::Progress;
use glint::reference::Model;
use glint::sweep::{parse_n_range, parse_roundings};
use glint::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct OptimizeArgs {
    /// Input fraction bits: I (fixed with --input-error exclude; with nearest or trunc every
    /// width 4..=I is searched) or A..=B (nearest or trunc only).
    #[arg(long)]
    in_frac: String,
    /// How the input's own quantization counts: exclude (the error at the input code),
    /// nearest or trunc (the real cos θ anywhere in the interval that rounds or truncates to
    /// the code; the input width is then searched too).
    #[arg(long, default_value = "exclude")]
    input_error: String,
    /// Lobe fraction bits (the output, fixed).
    #[arg(long)]
    out_frac: u32,
    /// The target: max |error| ≤ E LSB of 2^-F (1 = faithful, 0.5 = correctly rounded).
    #[arg(long, allow_hyphen_values = true)]
    target_lsb: f64,
    /// The exponent range A..=B.
    #[arg(long, default_value = "16..=1024")]
    n: String,
    /// The rounding modes a stage may use (comma-separated).
    #[arg(long, default_value = "trunc,half-up")]
    rounding: String,
    /// Let the squarings truncate their partial products.
    #[arg(long)]
    allow_truncation: bool,
    /// Internal widths searched: F..=F+EXTRA.
    #[arg(long, default_value_t = glint::optimize::DEFAULT_EXTRA)]
    extra: u32,
    /// The reference: cs16 (the datapath's own error) or cos_n (adds cs_16's approximation
    /// error).
    #[arg(long, default_value = "cs16")]
    reference: String,
    /// The shading model of best.json (phong, phong-modified, blinn-phong, …): its
    /// coefficient multiply (and N·L multiply) follow the searched lobe and count in the
    /// cost; the target stays on the lobe. Default: the lobe alone, no coefficient stage.
    #[arg(long)]
    model: Option<String>,
    /// What to minimize: ice40-luts or ecp5 (area models fitted to `glint hw`), or bits.
    #[arg(long, default_value = "ice40-luts")]
    objective: String,
    /// Do not confirm the winner and the uniform config with `glint hw` (also: env
    /// GLINT_NO_HW=1).
    #[arg(long)]
    no_hw: bool,
    /// Output directory (best.json, proof.json, frontier.json/.md/.svg).
    #[arg(long)]
    out: PathBuf,
    /// No progress (a bar on a terminal, else a line every 10 s).
    #[arg(long)]
    quiet: bool,
}

/// The flag of a problem field.
fn flag_of(f: Field) -> &'static str {
    match f {
        Field::Target => "--target-lsb",
        Field::InFrac => "--in-frac",
        Field::OutFrac => "--out-frac",
        Field::Extra => "--extra",
        Field::N => "--n",
        Field::Roundings => "--rounding",
        Field::InputError => "--in-frac",
    }
}

fn problem(a: &OptimizeArgs) -> Result<Problem> {
    let (lo, hi) = parse_n_range(&a.n).map_err(super::flag("--n"))?;
    let input_error = InputError::parse(&a.input_error).map_err(super::flag("--input-error"))?;
    let (in_lo, in_hi) =
        input::in_fracs(&a.in_frac, input_error).map_err(super::flag("--in-frac"))?;
    let pr = Problem {
        in_frac: in_hi,
        in_frac_min: in_lo,
        input_error,
        out_frac: a.out_frac,
        target_lsb: a.target_lsb,
        n: lo..=hi,
        roundings: parse_roundings(&a.rounding).map_err(super::flag("--rounding"))?,
        allow_truncation: a.allow_truncation,
        extra: a.extra,
        reference: parse_reference(&a.reference).map_err(super::flag("--reference"))?,
    };
    pr.check()
        .map_err(|e| Error::Input(format!("{} {}", flag_of(e.field), e.msg)))?;
    Ok(pr)
}

/// The searches of the front's targets with one progress bar (the main target first).
fn run_search(pr: &Problem, cost: CostFn, quiet: bool) -> Result<Vec<Outcome>> {
    let mut bar: Option<Progress> = None;
    let targets = frontier::targets(pr.target_lsb);
    let out = search_targets(pr, cost, &targets, &mut |i, total| {
        bar.get_or_insert_with(|| {
            Progress::new("glint optimize", "configs (4 targets)", total as u64, quiet)
        })
        .set(i as u64);
    })?;
    if let Some(b) = &bar {
        b.finish();
    }
    Ok(out)
}

pub fn run(a: OptimizeArgs) -> Result<i32> {
    let pr = problem(&a)?;
    let obj = Objective::parse(&a.objective).map_err(super::flag("--objective"))?;
    let shading = a
        .model
        .as_deref()
        .map(|m| {
            m.parse::<Model>()
                .map_err(|e| Error::Input(format!("--model: {e}")))
        })
        .transpose()?;
    let model = obj.target().map(AreaModel::calibrated).transpose()?;
    let cost = |c: &Cand| {
        let extra = shading.map(|s| model_features(s, c.in_frac, c.fracs[4]));
        match &model {
            Some(m) => m.luts(c) + extra.map_or(0.0, |x| dot3(&m.coef, &x)),
            None => (cost_bits(c) as f64) + extra.map_or(0.0, |x| x.pp + x.adder + x.reg),
        }
    };
    let all = run_search(&pr, &cost, a.quiet)?;
    let main = &all[0];
    let Some(mut win) = main.winner.clone() else {
        return Ok(no_winner(&pr, main));
    };
    if let Some(s) = shading {
        win.config = with_model(&win.config, s);
    }
    let found: Vec<(f64, Found)> = frontier::targets(pr.target_lsb)
        .into_iter()
        .zip(&all)
        .filter_map(|(t, o)| Some((t, o.winner.clone()?)))
        .collect();
    // the uniform comparison has the winner's input format
    let at = Problem {
        in_frac: win.cand.in_frac,
        in_frac_min: win.cand.in_frac,
        ..pr.clone()
    };
    let t = std::time::Instant::now();
    let mut uniform = uniform_best(&at, &cost)?.winner;
    let uniform_s = t.elapsed().as_secs_f64();
    if let (Some(s), Some(u)) = (shading, uniform.as_mut()) {
        u.config = with_model(&u.config, s);
    }
    let mut front = Frontier::new(obj, pr.target_lsb, &found, uniform.as_ref());
    front.model = model.clone();
    if !a.no_hw && !std::env::var("GLINT_NO_HW").is_ok_and(|v| !v.is_empty() && v != "0") {
        front.measured = confirm(&a.out, obj, &win, uniform.as_ref());
    }
    output::write(&a.out, &pr, &win, &main.stats, &front)?;
    summary(&win, &front, main);
    outln!(
        "time (main target): {}; the uniform search {uniform_s:.2} s",
        main.stats.phases
    );
    Ok(0)
}

/// Exit 1: the target is impossible, or no config of the space meets it.
fn no_winner(pr: &Problem, o: &Outcome) -> i32 {
    if let Some(why) = &o.impossible {
        errln!("glint: {why}");
    } else if let Some(c) = &o.closest {
        errln!(
            "glint: no config within the searched widths meets {} LSB; the closest: {:.4} LSB at x code {:#x}, n {}: {}",
            pr.target_lsb,
            c.error.lsb,
            c.error.x,
            c.error.n,
            serde_json::to_string(&c.config).expect("serializable")
        );
    }
    1
}

/// The `glint hw` LUT4 of the winner and the uniform config on iCE40 (and ECP5 for the ecp5
/// objective), when the tools are installed; a failure is reported and leaves the figures
/// out.
fn confirm(out: &Path, obj: Objective, win: &Found, uniform: Option<&Found>) -> Vec<Measured> {
    let mut family = vec![win.config.clone()];
    family[0].name = "optimize-winner".into();
    if let Some(u) = uniform {
        let mut c = u.config.clone();
        c.name = "optimize-uniform".into();
        family.push(c);
    }
    let mut targets = vec![Target::Ice40Hx8k];
    if obj == Objective::Ecp5 {
        targets.push(Target::Ecp5_25k);
    }
    let targets: Vec<Target> = targets
        .into_iter()
        .filter(|t| hw::tools_installed(*t).is_ok())
        .collect();
    let opts = hw::Options::new(out.join("hw-logs"));
    let mut v = vec![];
    for (t, r) in targets
        .iter()
        .zip(hw::run_targets(&family, &targets, &opts))
    {
        match r {
            Ok(res) => {
                let Some(w) = res[0].lut4 else { continue };
                let u = res.get(1).and_then(|r| r.lut4);
                v.push(Measured {
                    target: t.name().to_string(),
                    winner_lut4: w,
                    uniform_lut4: u,
                    saving_pct: u.map(|u| 100.0 * (1.0 - w as f64 / u as f64)),
                });
            }
            Err(e) => errln!("glint: optimize: glint hw on {}: {e}", t.name()),
        }
    }
    v
}

fn summary(win: &Found, front: &Frontier, main: &Outcome) {
    let s = &main.stats;
    outln!(
        "best: UQ1.{} in, {} (cost {:.0}, {} bits), max error {:.4} LSB at x code {:#x}, n {} ({} of {} configs visited: {} screened, {} scanned, {} early exits, {} complete sweeps) -> {}",
        win.cand.in_frac,
        frontier::label(&win.cand),
        win.cost,
        win.bits,
        win.error.lsb,
        win.error.x,
        win.error.n,
        s.visited,
        s.space,
        s.screened,
        s.scanned,
        s.early_exits,
        s.full_sweeps,
        "best.json"
    );
    if let (Some(u), Some(p)) = (&front.uniform, front.saving_pct) {
        outln!(
            "uniform: {} (cost {:.0}): the winner saves {p:.1} %",
            u.label,
            u.cost
        );
    }
    for m in &front.measured {
        outln!(
            "glint hw {}: winner {} LUT4, uniform {} LUT4",
            m.target,
            m.winner_lut4,
            m.uniform_lut4.map_or("–".into(), |v| v.to_string())
        );
    }
}

/// The area model's LUT4 of a stage's bit counts (no constant).
fn dot3(coef: &[f64; 4], x: &Features) -> f64 {
    coef[0] * x.pp + coef[1] * x.adder + coef[2] * x.reg
}
