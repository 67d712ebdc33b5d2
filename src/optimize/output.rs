//! The files of a search: `best.json`, `proof.json` and the front, staged as one
//! [`FileSet`] and committed at once.

use super::frontier::Frontier;
use super::search::{Found, SearchStats};
use super::Problem;
use crate::datapath::Config;
use crate::io::commit::FileSet;
use crate::Result;
use std::path::Path;

/// The winner's config as written to `best.json`: named for the problem.
pub fn best_config(pr: &Problem, f: &Found) -> Config {
    let mut cfg = f.config.clone();
    cfg.name = format!(
        "optimize-i{}-f{}-e{}",
        f.cand.in_frac, pr.out_frac, pr.target_lsb
    );
    cfg
}

/// A bound of a found point's measured error on the measurement's own terms: the analytic
/// bound at the codes against cs_16 ([`Found::bound_lsb`]), plus what the input's quantization
/// can add ([`super::input::quant_bound_lsb`], 0 with `exclude`) and, against cos^n, the
/// reference's distance from cs_16 over the problem's samples
/// ([`super::search::Floor::approx_term`], as the search's cut adds it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorBound {
    /// The sum of the parts: no error of the sweep can exceed it.
    pub lsb: f64,
    /// The analytic bound at the codes, against cs_16.
    pub datapath_lsb: f64,
    /// What the input's quantization adds.
    pub input_quantization_lsb: f64,
    /// Against cos^n, max |cos^n − cs_16| (0 against cs_16).
    pub reference_lsb: f64,
}

/// The [`ErrorBound`] of `f` under `pr` (its input width: `f.cand.in_frac`).
pub fn error_bound(pr: &Problem, f: &Found) -> ErrorBound {
    let i = f.cand.in_frac;
    let q =
        super::input::quant_bound_lsb(pr.reference, pr.input_error, i, pr.out_frac, *pr.n.end());
    let at = Problem {
        in_frac: i,
        in_frac_min: i,
        ..pr.clone()
    };
    let a = match pr.reference {
        super::Reference::CosN => super::search::reference_floor(&at).approx_term(),
        _ => 0.0,
    };
    ErrorBound {
        lsb: f.bound_lsb + q + a,
        datapath_lsb: f.bound_lsb,
        input_quantization_lsb: q,
        reference_lsb: a,
    }
}

/// `proof.json`: the winner's exhaustive sweep (samples, max error, its argmax and the
/// `glint eval` line that replays it, `best` the path of `best.json` as the line names it),
/// the analytic bound at the codes and the bound of the error on its own terms
/// ([`error_bound`]).
pub fn proof_json(pr: &Problem, f: &Found, stats: &SearchStats, best: &str) -> String {
    let (x, n) = (f.error.x, f.error.n);
    let mut argmax = serde_json::json!({"x_bits": x, "n": n});
    if pr.input_error != super::InputError::Exclude {
        // the real input of the maximum: an end point of the code's interval
        let end = super::input::worst_end(&f.config, pr.reference, pr.input_error, x, n);
        if let Ok((j, real, err)) = end {
            argmax["x_real"] = serde_json::json!(real);
            argmax["x_real_half_grid"] = serde_json::json!(j);
            argmax["err_lsb"] = serde_json::json!(err);
        }
    }
    let codes = (1u64 << f.cand.in_frac) + 1;
    let ns = (pr.n.end() - pr.n.start() + 1) as u64;
    let v = serde_json::json!({
        "config": best_config(pr, f),
        "reference": pr.reference.name(),
        "input_error": pr.input_error.name(),
        "target_lsb": pr.target_lsb,
        "n": [pr.n.start(), pr.n.end()],
        "samples": codes * ns,
        "exhaustive": f.error.complete,
        "max_error_lsb": f.error.lsb,
        "argmax": argmax,
        "replay": format!("glint eval --config {best} --n {n} --x-bits {x:#x} --exact"),
        "bound_lsb": f.bound_lsb,
        "error_bound": error_bound(pr, f),
        "cost": f.cost,
        "cost_bits": f.bits,
        "search": stats,
    });
    serde_json::to_string_pretty(&v).expect("serializable") + "\n"
}

/// Write best.json, proof.json, frontier.json, frontier.md and frontier.svg into `dir`, all
/// or nothing.
pub fn write(
    dir: &Path,
    pr: &Problem,
    win: &Found,
    stats: &SearchStats,
    front: &Frontier,
) -> Result<()> {
    let best = serde_json::to_string_pretty(&best_config(pr, win)).expect("serializable") + "\n";
    let best_path = dir.join("best.json");
    let proof = proof_json(pr, win, stats, &best_path.display().to_string());
    let mut set = FileSet::begin(dir)?;
    set.add("best.json", best.as_bytes())?;
    set.add("proof.json", proof.as_bytes())?;
    set.add("frontier.json", front.to_json().as_bytes())?;
    set.add("frontier.md", front.to_markdown(pr).as_bytes())?;
    set.add("frontier.svg", front.to_svg().as_bytes())?;
    set.commit()
}
