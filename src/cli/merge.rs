//! `glint merge`: combine shard outputs into the report a single run gives.

use super::sweep::{write_outputs, HW_LOGS, STATE_FILE};
use clap::Args;
use glint::sweep::{Merger, Shard, State};
use glint::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct MergeArgs {
    /// The shard output directories (each written by `glint sweep --shard K/N`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory of the merged report.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    hw: super::HwFlags,
}

pub fn run(a: MergeArgs) -> Result<i32> {
    let t = Instant::now();
    // One state at a time: memory is the merged state and one shard's, whatever the count.
    let mut shards = vec![];
    let mut seen = std::collections::HashSet::new();
    let mut merger = Merger::new();
    for d in &a.dirs {
        // an interrupted commit into the shard's directory is completed first
        glint::io::commit::settle(d)?;
        let s = State::read(&d.join(STATE_FILE))?;
        // a repeated shard, or one of another split, is named by `check_shard_set` below
        // rather than merged (its chunks would overlap)
        let fits = shards.first().is_none_or(|f: &Shard| f.of == s.shard.of);
        let new = seen.insert(s.shard.k);
        shards.push(s.shard);
        if fits && new {
            merger.add(s)?;
        }
    }
    check_shard_set(&shards)?;
    let merged = merger.finish()?;
    let figures = a.hw.wanted().then(|| {
        let family: Vec<_> = merged.configs.iter().map(|c| c.config.clone()).collect();
        glint::report::hw_figures(&family, &a.out.join(HW_LOGS))
    });
    write_outputs(&a.out, &merged, t.elapsed().as_secs_f64(), figures.as_ref())?;
    outln!("{}", a.out.join("report.md").display());
    Ok(0)
}

/// Refuse shard states that are not every shard of one split exactly once, naming the
/// repeated and missing indices (`sweep::merge` would only count chunks). Takes time and
/// memory in the number of states given, whatever count they claim.
fn check_shard_set(shards: &[Shard]) -> Result<()> {
    /// Name at most this many missing indices.
    const SHOWN: usize = 10;
    let Some(of) = shards.first().map(|s| s.of) else {
        return Ok(());
    };
    if let Some(o) = shards.iter().find(|s| s.of != of) {
        return Err(Error::Invalid(format!(
            "merge: shards of different splits given (shard {} of {of} and shard {} of {})",
            shards[0].k, o.k, o.of
        )));
    }
    if let Some(s) = shards.iter().find(|s| s.k >= s.of) {
        return Err(Error::Invalid(format!(
            "merge: shard {} of {} is no shard (the index must be below the count)",
            s.k, s.of
        )));
    }
    let mut seen = std::collections::BTreeMap::<u32, u32>::new();
    for s in shards {
        *seen.entry(s.k).or_default() += 1;
    }
    let repeated: Vec<(u32, u32)> = seen
        .iter()
        .filter(|(_, &n)| n > 1)
        .map(|(&k, &n)| (k, n))
        .collect();
    match repeated[..] {
        [] => {}
        [(k, 2)] => {
            return Err(Error::Invalid(format!(
                "merge: shard {k} of {of} given twice"
            )))
        }
        [(k, n)] => {
            return Err(Error::Invalid(format!(
                "merge: shard {k} of {of} given {n} times"
            )))
        }
        _ => {
            let ks: Vec<String> = repeated.iter().map(|(k, _)| k.to_string()).collect();
            return Err(Error::Invalid(format!(
                "merge: shards {} of {of} given more than once",
                ks.join(", ")
            )));
        }
    }
    let absent = of as u64 - seen.len() as u64;
    if absent == 0 {
        return Ok(());
    }
    // The first few gaps between the indices present.
    let mut missing = vec![];
    let mut next = 0u64;
    for k in seen.keys().map(|&k| k as u64).chain([of as u64]) {
        missing.extend((next..k).take(SHOWN - missing.len()));
        next = k + 1;
        if missing.len() == SHOWN {
            break;
        }
    }
    let mut list: Vec<String> = missing.iter().map(u64::to_string).collect();
    if absent > SHOWN as u64 {
        list.push(format!("... ({absent} in all)"));
    }
    Err(Error::Invalid(format!(
        "merge: missing shard{} {} of {of}",
        if absent == 1 { "" } else { "s" },
        list.join(", ")
    )))
}
