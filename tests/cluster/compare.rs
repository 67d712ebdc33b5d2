//! Shared by `tests/slurm.rs` and `tests/plan.rs` (included with `#[path]`): whether a merged
//! sweep is, bit for bit, the unsharded one.
#![allow(dead_code)]

use std::path::Path;

/// Fields that hold measured times, not results.
pub const TIMING_FIELDS: &[&str] = &["ns_per_sample", "elapsed_s", "seconds"];

pub fn json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `v` without its timing fields, at any depth; counts how many it removed.
pub fn without_timing(v: &mut serde_json::Value, removed: &mut usize) {
    match v {
        serde_json::Value::Object(m) => {
            for f in TIMING_FIELDS {
                *removed += usize::from(m.remove(*f).is_some());
            }
            m.values_mut().for_each(|v| without_timing(v, removed));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|v| without_timing(v, removed)),
        _ => {}
    }
}

/// Check that `merged` (a `glint merge` output) is what the unsharded sweep `whole` wrote.
pub fn assert_same_sweep(merged: &Path, whole: &Path) {
    // The state holds no timing: byte for byte.
    let (m, w) = (
        merged.join("sweep-state.json"),
        whole.join("sweep-state.json"),
    );
    assert!(
        std::fs::read(&m).unwrap() == std::fs::read(&w).unwrap(),
        "{} differs from {}",
        m.display(),
        w.display()
    );
    // The report: every field but the measured times, each number exactly.
    let (mut rm, mut rw) = (
        json(&merged.join("report.json")),
        json(&whole.join("report.json")),
    );
    let (mut nm, mut nw) = (0, 0);
    without_timing(&mut rm, &mut nm);
    without_timing(&mut rw, &mut nw);
    assert!(
        nw > 0,
        "no timing field found in the report: the list is stale"
    );
    assert_eq!(nm, nw);
    // As text, not as values: 0.0 == -0.0 as numbers.
    let text = |v: &serde_json::Value| serde_json::to_string(v).unwrap();
    assert!(
        text(&rm) == text(&rw),
        "merged report.json differs from the unsharded one"
    );
    // The plots without a time axis.
    for f in ["error_over_x.svg", "max_error_vs_width.svg"] {
        assert!(
            std::fs::read(merged.join(f)).unwrap() == std::fs::read(whole.join(f)).unwrap(),
            "{f} differs"
        );
    }
}
