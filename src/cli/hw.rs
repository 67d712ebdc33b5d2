//! `glint hw`: synthesize (and place and route) the reference RTL for every config of a
//! family; hw.json, hw.md and the tools' logs into the output directory.

use clap::Args;
use glint::hw::{self, Options, Target};
use glint::{Error, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct HwArgs {
    #[command(flatten)]
    family: super::FamilyArgs,
    /// ice40-hx8k, ecp5-25k or generic (gate and transistor counts, no place and route).
    #[arg(long, default_value = "ice40-hx8k")]
    target: String,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// The RTL directory (default: $GLINT_RTL, else the crate's hdl_ref/).
    #[arg(long)]
    rtl: Option<PathBuf>,
    /// The cache directory (default: $GLINT_HW_CACHE, else ~/.cache/glint/hw).
    #[arg(long, conflicts_with = "no_cache")]
    cache: Option<PathBuf>,
    /// Do not read or write the cache.
    #[arg(long)]
    no_cache: bool,
    /// Pipelining of the reference RTL: min (one register per block, latency 6–8 cycles), fast,
    /// or stage counts MUL,SQ,NL,COEF.
    #[arg(long, default_value = "fast")]
    pipe: String,
    /// Output directory (hw.json, hw.md, logs/<config>-<target>/).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: HwArgs) -> Result<i32> {
    let t = Instant::now();
    let target = Target::parse(&a.target)?;
    let family = a.family.family("q16")?;
    let mut opts = Options::new(a.out.join("logs"));
    opts.pipe = hw::Pipelining::parse(&a.pipe)?;
    if let Some(j) = a.jobs {
        if j == 0 {
            return Err(Error::Input("--jobs must be at least 1".into()));
        }
        opts.jobs = j;
    }
    if let Some(r) = a.rtl {
        opts.rtl_dir = r;
    }
    if a.no_cache {
        opts.cache_dir = None;
    } else if let Some(c) = a.cache {
        opts.cache_dir = Some(c);
    }
    let results = hw::run_family(&family, target, &opts)?;
    hw::write_outputs(&a.out, target, &results)?;
    let cached = results.iter().filter(|r| r.cached).count();
    errln!(
        "glint hw: {} config(s) on {} in {:.1} s ({cached} from the cache)",
        results.len(),
        target.name(),
        t.elapsed().as_secs_f64()
    );
    outln!("{}", a.out.join("hw.md").display());
    Ok(0)
}
