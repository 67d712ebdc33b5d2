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

/// `proof.json`: the winner's exhaustive sweep (samples, max error, its argmax and the
/// `glint eval` line that replays it, `best` the path of `best.json` as the line names it).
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
