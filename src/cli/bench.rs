//! `glint bench`: what accuracy costs in time on this machine — the kernel's ns/sample and
//! G samples/s per fraction width × rounding, the ISA used, and the f64 baselines.

use clap::Args;
use glint::datapath::{Config, Pipeline, N_COUNT, N_MAX, N_MIN};
use glint::format::{Round, MAX_FRAC, MIN_FRAC};
use glint::kernel::{Isa, Kernel};
use glint::reference::{cs16, Model};
use glint::rng::SplitMix64;
use glint::{Error, Result};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Fraction widths to measure (comma-separated, each a valid fraction width).
    #[arg(long, value_delimiter = ',', default_values_t = [8u32, 12, 16, 20, 24, 28, 31, 32, 40, 48])]
    widths: Vec<u32>,
    /// Samples per batch (kept in cache; the batch is re-run until the time is measurable).
    #[arg(long, default_value_t = 1 << 16)]
    samples: usize,
    /// Force a code path (scalar, avx2, avx512) instead of the fastest available.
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

/// Seconds of one full-metric exhaustive sweep of the uniform `f`-bit config on `threads`.
fn full_sweep(f: u32, round: Round, threads: usize) -> Result<(f64, u64)> {
    use glint::sweep::{run_config, Mode, Shard, Spec};
    let cfg = Config::uniform(
        &format!("q{f}"),
        f,
        round,
        Model::Phong,
        glint::datapath::CoefSource::Paper,
    );
    let spec = Spec {
        mode: Some(Mode::Exhaustive),
        ..Spec::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("thread pool: {e}")))?;
    let t = Instant::now();
    let r = pool.install(|| run_config(&cfg, &spec, Shard::ALL, &|_| {}))?;
    Ok((t.elapsed().as_secs_f64(), r.acc.lobe_cs16.count))
}

/// Best-of-5 seconds per call of `f`, each round long enough (≥ 20 ms) to measure.
fn time<F: FnMut()>(mut f: F) -> f64 {
    f();
    let t = Instant::now();
    f();
    let one = t.elapsed().as_secs_f64().max(1e-7);
    let iters = ((0.02 / one).ceil() as usize).max(1);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..iters {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / iters as f64);
    }
    best
}

/// Random inputs: x codes on UQ1.`f`, n in 16..=1024.
fn inputs(f: u32, len: usize, seed: u64) -> (Vec<u64>, Vec<u16>) {
    let mut r = SplitMix64::new(seed);
    let x = (0..len).map(|_| r.below((1 << f) + 1)).collect();
    let n = (0..len)
        .map(|_| N_MIN + r.below(N_COUNT as u64) as u16)
        .collect();
    (x, n)
}

fn pipeline(f: u32, round: Round) -> Result<Pipeline> {
    let mut c = Config::uniform(&format!("q{f}"), f, round, Model::Phong, Default::default());
    c.coef_mul = None;
    Pipeline::new(&c)
}

/// ns per sample of the lobe kernel (u32 storage where the widths allow, else u64).
fn kernel_ns(k: &Kernel, x: &[u64], n: &[u16], threads: usize) -> f64 {
    let len = x.len();
    let chunk = len.div_ceil(threads);
    let secs = if k.lobe_is_narrow() {
        let x32: Vec<u32> = x.iter().map(|&v| v as u32).collect();
        let mut l = vec![0u32; len];
        time(|| {
            if threads == 1 {
                k.lobe_u32(&x32, n, &mut l);
            } else {
                l.par_chunks_mut(chunk)
                    .zip(x32.par_chunks(chunk).zip(n.par_chunks(chunk)))
                    .for_each(|(l, (x, n))| k.lobe_u32(x, n, l));
            }
            black_box(&mut l);
        })
    } else {
        let mut l = vec![0u64; len];
        time(|| {
            if threads == 1 {
                k.lobe(x, n, &mut l);
            } else {
                l.par_chunks_mut(chunk)
                    .zip(x.par_chunks(chunk).zip(n.par_chunks(chunk)))
                    .for_each(|(l, (x, n))| k.lobe(x, n, l));
            }
            black_box(&mut l);
        })
    };
    secs * 1e9 / len as f64
}

/// ns per sample of the f64 cs_16 formula and of `powf`, over the same inputs.
fn f64_ns(x: &[u64], n: &[u16]) -> (f64, f64) {
    let xf: Vec<f64> = x.iter().map(|&v| v as f64 / 65536.0).collect();
    let nf: Vec<f64> = n.iter().map(|&v| v as f64).collect();
    let mut out = vec![0f64; x.len()];
    let cs = time(|| {
        for ((o, &x), &n) in out.iter_mut().zip(&xf).zip(&nf) {
            *o = cs16(x, n);
        }
        black_box(&mut out);
    });
    let pw = time(|| {
        for ((o, &x), &n) in out.iter_mut().zip(&xf).zip(&nf) {
            *o = x.powf(n);
        }
        black_box(&mut out);
    });
    let per = 1e9 / x.len() as f64;
    (cs * per, pw * per)
}

/// The kernel-only exhaustive 16-bit sweep: every code × every n, reducing the max |error|
/// against f64 cs_16; returns (seconds, max error).
fn sweep16(k: &Kernel, threads: usize) -> (f64, f64) {
    let f = k.pipeline().f_in();
    let x: Vec<u32> = (0..=1u32 << f).collect();
    let xf: Vec<f64> = x.iter().map(|&v| v as f64 / (1u64 << f) as f64).collect();
    let scale = 1.0 / (1u64 << k.pipeline().sq()[3].to) as f64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let run = || {
        pool.install(|| {
            (N_MIN..=N_MAX)
                .into_par_iter()
                .map_init(
                    || (vec![0u16; x.len()], vec![0u32; x.len()]),
                    |(nv, l), n| {
                        nv.fill(n);
                        k.lobe_u32(&x, nv, l);
                        let nf = n as f64;
                        let mut e = 0f64;
                        for (&l, &xf) in l.iter().zip(&xf) {
                            e = e.max((l as f64 * scale - cs16(xf, nf)).abs());
                        }
                        e
                    },
                )
                .reduce(|| 0.0, f64::max)
        })
    };
    let e = run();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        black_box(run());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, e)
}

pub fn run(a: BenchArgs) -> Result<i32> {
    if let Some(&w) = a
        .widths
        .iter()
        .find(|w| !(MIN_FRAC..=MAX_FRAC).contains(*w))
    {
        return Err(Error::Input(format!(
            "--widths: {w} is out of range (allowed {MIN_FRAC}..={MAX_FRAC})"
        )));
    }
    if a.samples == 0 || a.samples > 1 << 26 {
        return Err(Error::Input(format!(
            "--samples {} is out of range (allowed 1..=67108864)",
            a.samples
        )));
    }
    let isa = match a.isa.as_deref() {
        None => Isa::detect(),
        Some(s) => {
            let isa = Isa::ALL
                .into_iter()
                .find(|i| i.name() == s)
                .ok_or_else(|| {
                    Error::Input(format!("--isa {s}: unknown (allowed scalar, avx2, avx512)"))
                })?;
            if !isa.is_available() {
                return Err(Error::Input(format!(
                    "--isa {s}: this CPU does not have it"
                )));
            }
            isa
        }
    };
    let threads = rayon::current_num_threads().min(2);
    outln!(
        "glint bench: isa {} (detected {}), {} samples per batch, random x and n in {N_MIN}..={N_MAX}, best of 5",
        isa.name(),
        Isa::detect().name(),
        a.samples
    );
    let (x16, n16) = inputs(16, a.samples, 1);
    let (cs, pw) = f64_ns(&x16, &n16);
    outln!(
        "f64 cs_16 formula: {cs:.3} ns/sample ({:.2} G/s); f64 powf: {pw:.3} ns/sample",
        1.0 / cs
    );
    outln!();
    outln!("| frac | round | path | ns/sample 1 thread | G samples/s | ns/sample {threads} threads | G samples/s |");
    outln!("|---:|---|---|---:|---:|---:|---:|");
    for &f in &a.widths {
        let (x, n) = inputs(f, a.samples, f as u64);
        for round in [Round::Trunc, Round::HalfEven] {
            let k = Kernel::with_isa(&pipeline(f, round)?, isa).unwrap();
            let t1 = kernel_ns(&k, &x, &n, 1);
            let t2 = kernel_ns(&k, &x, &n, threads);
            outln!(
                "| {f} | {} | {} | {t1:.3} | {:.2} | {t2:.3} | {:.2} |",
                round.name(),
                if k.lobe_is_narrow() { "u32" } else { "u128" },
                1.0 / t1,
                1.0 / t2
            );
        }
    }
    if a.scaling {
        let k = Kernel::with_isa(&pipeline(16, Round::Trunc)?, isa).unwrap();
        outln!();
        outln!("| samples | ns/sample (16 bits, trunc, 1 thread) |");
        outln!("|---:|---:|");
        for p in [10, 12, 14, 16, 18, 20, 22, 24] {
            let (x, n) = inputs(16, 1 << p, 7);
            outln!("| 2^{p} | {:.3} |", kernel_ns(&k, &x, &n, 1));
        }
    }
    if a.sweep {
        outln!();
        for round in [Round::Trunc, Round::HalfEven] {
            let k = Kernel::with_isa(&pipeline(16, round)?, isa).unwrap();
            for t in [1, 2] {
                let (s, e) = sweep16(&k, t);
                outln!(
                    "exhaustive 16-bit kernel-only sweep, {}: {t} thread(s) {:.1} ms (66.1 M samples, max |error| {e:.3e})",
                    round.name(),
                    s * 1e3
                );
            }
        }
    }
    if a.full_sweep {
        outln!();
        for round in [Round::Trunc, Round::HalfEven] {
            for t in [1, 2] {
                let best = (0..5)
                    .map(|_| full_sweep(16, round, t).map(|r| r.0))
                    .collect::<Result<Vec<_>>>()?
                    .into_iter()
                    .fold(f64::INFINITY, f64::min);
                outln!(
                    "exhaustive 16-bit full-metric sweep, {}: {t} thread(s) {:.1} ms (66.1 M samples, best of 5)",
                    round.name(),
                    best * 1e3
                );
            }
        }
        outln!();
        outln!("| width | samples | ms (2 threads, trunc, best of 3) | ns/sample |");
        outln!("|---:|---:|---:|---:|");
        for f in [8, 10, 12, 14, 16, 18, 20] {
            let mut best = (f64::INFINITY, 0);
            for _ in 0..3 {
                let r = full_sweep(f, Round::Trunc, 2)?;
                if r.0 < best.0 {
                    best = r;
                }
            }
            outln!(
                "| {f} | {} | {:.1} | {:.3} |",
                best.1,
                best.0 * 1e3,
                best.0 * 1e9 / best.1 as f64
            );
        }
    }
    if a.sweep24 {
        let (s, c) = full_sweep(24, Round::Trunc, 2)?;
        outln!(
            "exhaustive 24-bit full-metric sweep, trunc: 2 threads {s:.2} s ({c} samples, {:.3} ns/sample)",
            s * 1e9 / c as f64
        );
    }
    Ok(0)
}
