//! `glint check DIR`: regenerate committed vector sets and compare them bit for bit.

use clap::Args;

use glint::vectors::check_dir;
use glint::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct CheckArgs {
    /// Directory with vector sets and their manifests (e.g. vectors/).
    dir: PathBuf,
}

pub fn run(a: CheckArgs) -> Result<i32> {
    // an interrupted commit into the directory is completed first (never read half of it)
    glint::io::commit::settle(&a.dir)?;
    let r = check_dir(&a.dir)?;
    for (path, diffs) in &r.sets {
        if diffs.is_empty() {
            outln!("ok      {}", path.display());
        } else {
            outln!("DIFFERS {}", path.display());
            for d in diffs {
                outln!("  {d}");
            }
        }
    }
    let bad = r.sets.iter().filter(|s| !s.1.is_empty()).count();
    outln!("{} sets checked, {bad} differ", r.sets.len());
    Ok(if r.ok() { 0 } else { 1 })
}
