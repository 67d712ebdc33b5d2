//! `glint bench`: what accuracy costs in time on this machine (the measurements are
//! `glint::bench`; this maps the flags onto its options).

use super::flag;
use clap::Args;
use glint::bench::{self, Options, DEFAULT_WIDTHS};
use glint::kernel::Isa;
use glint::Result;

#[derive(Args)]
pub struct BenchArgs {
    /// Fraction widths to measure (comma-separated, each a valid fraction width).
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_WIDTHS)]
    widths: Vec<u32>,
    /// Samples per batch (kept in cache; the batch is re-run until the time is measurable;
    /// on 2 threads each thread runs its own batch).
    #[arg(long, default_value_t = 1 << 16)]
    samples: usize,
    /// Force a code path (scalar, avx2, avx512, avx512ifma) instead of the fastest available.
    #[arg(long)]
    isa: Option<String>,
    /// Also time the kernel-only exhaustive 16-bit sweep (65 537 codes × 1 009 n, max error)
    /// on 1 and 2 threads.
    #[arg(long)]
    sweep: bool,
    /// Also measure time against sample count (16-bit, trunc, 1 thread).
    #[arg(long)]
    scaling: bool,
    /// Also time the full-metric sweep (`glint::sweep::run_config`, every statistic of the
    /// report) of the exhaustive 16-bit config on 1 and 2 threads, and its time against
    /// sample count (exhaustive widths 8..=20, 2 threads).
    #[arg(long)]
    full_sweep: bool,
    /// Also time the full-metric exhaustive 24-bit sweep over all n (1.7·10¹⁰ samples, some
    /// seconds) on 2 threads.
    #[arg(long)]
    sweep24: bool,
}

pub fn run(a: BenchArgs) -> Result<i32> {
    let isa = match a.isa.as_deref() {
        None => Isa::detect(),
        Some(s) => Isa::parse(s).map_err(flag("--isa"))?,
    };
    let o = Options {
        widths: a.widths,
        samples: a.samples,
        isa,
        sweep: a.sweep,
        scaling: a.scaling,
        full_sweep: a.full_sweep,
        sweep24: a.sweep24,
    };
    o.check_widths().map_err(flag("--widths"))?;
    o.check_samples().map_err(flag("--samples"))?;
    o.check_isa().map_err(flag("--isa"))?;
    bench::run(&o, &mut |l| outln!("{l}"))?;
    Ok(0)
}
