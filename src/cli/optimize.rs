//! `glint optimize`: the cheapest lobe datapath within a target error, with its proof.

use clap::Args;
use glint::datapath::Pipeline;
use glint::io::commit::FileSet;
use glint::optimize::{search, Problem};
use glint::progress::Progress;
use glint::sweep::{parse_n_range, parse_roundings};
use glint::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct OptimizeArgs {
    /// Input fraction bits (fixed).
    #[arg(long)]
    in_frac: u32,
    /// Lobe fraction bits (the output, fixed).
    #[arg(long)]
    out_frac: u32,
    /// The target: max |error| ≤ E LSB of 2^-F (1 = faithful).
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
    #[arg(long, default_value_t = 3)]
    extra: u32,
    /// Output directory (best.json, proof.json).
    #[arg(long)]
    out: PathBuf,
    /// No progress (a bar on a terminal, else a line every 10 s).
    #[arg(long)]
    quiet: bool,
}

pub fn run(a: OptimizeArgs) -> Result<i32> {
    let (lo, hi) = parse_n_range(&a.n).map_err(super::flag("--n"))?;
    let pr = Problem {
        in_frac: a.in_frac,
        out_frac: a.out_frac,
        target_lsb: a.target_lsb,
        n: lo..=hi,
        roundings: parse_roundings(&a.rounding).map_err(super::flag("--rounding"))?,
        allow_truncation: a.allow_truncation,
        extra: a.extra,
    };
    pr.check()?;
    // the search stops at the first config that meets the target: the ETA is for the worst case
    let mut bar: Option<Progress> = None;
    let res = search(&pr, |i, total| {
        bar.get_or_insert_with(|| {
            Progress::new("glint optimize", "configs by cost", total as u64, a.quiet)
        })
        .set(i as u64);
    })?;
    if let Some(b) = &bar {
        b.finish();
    }
    let (ok, f) = match res {
        Ok(f) => (true, f),
        Err(f) => (false, f),
    };
    let (err, x, n) = f.error;
    if !ok {
        errln!(
            "glint: no config meets {} LSB; the closest: {} LSB at x code {x}, n {n}: {}",
            a.target_lsb,
            err,
            serde_json::to_string(&f.config).unwrap()
        );
        return Ok(1);
    }
    let mut cfg = f.config.clone();
    cfg.name = format!("optimize-i{}-f{}-e{}", a.in_frac, a.out_frac, a.target_lsb);
    let best = serde_json::to_string_pretty(&cfg).unwrap() + "\n";
    let p = Pipeline::new(&cfg)?;
    let best_path = a.out.join("best.json");
    let proof = serde_json::json!({
        "config": cfg,
        "cost_bits": f.cost,
        "target_lsb": a.target_lsb,
        "n": [lo, hi],
        "samples": ((1u64 << p.f_in()) + 1) * (hi - lo + 1) as u64,
        "max_error_lsb": err,
        "argmax": {"x_bits": x, "n": n},
        "replay": format!("glint eval --config {} --n {n} --x-bits {x}", best_path.display()),
        "swept": f.swept,
    });
    let mut set = FileSet::begin(&a.out)?;
    set.add("best.json", best.as_bytes())?;
    set.add(
        "proof.json",
        (serde_json::to_string_pretty(&proof).unwrap() + "\n").as_bytes(),
    )?;
    set.commit()?;
    outln!(
        "best: {} bits, max error {err:.4} LSB at x code {x}, n {n} ({} configs swept) -> {}",
        f.cost,
        f.swept,
        best_path.display()
    );
    Ok(0)
}
