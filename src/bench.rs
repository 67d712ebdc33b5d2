//! `glint bench`'s measurements: what accuracy costs in time on this machine — the kernel's
//! ns/sample and G samples/s per fraction width × rounding, the ISA used, the f64 baselines,
//! and optionally the sweeps' times. The figures go out as Markdown lines; nothing here is
//! asserted by a test (they are measurements, see `BENCHMARKS.md`).

use crate::datapath::{Config, Pipeline, N_COUNT, N_MAX, N_MIN};
use crate::format::{Round, MAX_FRAC, MIN_FRAC};
use crate::kernel::{Isa, Kernel};
use crate::reference::{cs16, Model};
use crate::rng::SplitMix64;
use crate::{Error, Result};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// The fraction widths measured by default.
pub const DEFAULT_WIDTHS: [u32; 10] = [8, 12, 16, 20, 24, 28, 31, 32, 40, 48];

/// The largest batch (samples per kernel call).
pub const MAX_SAMPLES: usize = 1 << 26;

/// What to measure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    /// Fraction widths of the kernel table, each in [`MIN_FRAC`]..=[`MAX_FRAC`].
    pub widths: Vec<u32>,
    /// Samples per batch, 1..=[`MAX_SAMPLES`] (the batch is re-run until measurable).
    pub samples: usize,
    /// The code path of the kernels.
    pub isa: Isa,
    /// Also the kernel-only exhaustive 16-bit sweep on 1 and 2 threads.
    pub sweep: bool,
    /// Also time against sample count (16-bit, trunc, 1 thread).
    pub scaling: bool,
    /// Also the full-metric exhaustive 16-bit sweep on 1 and 2 threads and its time against
    /// sample count (exhaustive widths 8..=20, 2 threads).
    pub full_sweep: bool,
    /// Also the full-metric exhaustive 24-bit sweep over all n on 2 threads.
    pub sweep24: bool,
}

impl Options {
    /// The default table (every default width, 2^16 samples) on `isa`, no sweeps.
    pub fn new(isa: Isa) -> Options {
        Options {
            widths: DEFAULT_WIDTHS.to_vec(),
            samples: 1 << 16,
            isa,
            sweep: false,
            scaling: false,
            full_sweep: false,
            sweep24: false,
        }
    }

    /// Check the widths, the sample count and the ISA.
    ///
    /// ```
    /// use glint::{bench::Options, kernel::Isa};
    /// let mut o = Options::new(Isa::Scalar);
    /// assert!(o.check().is_ok());
    /// o.widths.push(60);
    /// assert!(o.check().unwrap_err().to_string().contains("width 60 is out of range"));
    /// o.widths.pop();
    /// o.samples = 0;
    /// assert!(o.check().unwrap_err().to_string().contains("sample count 0"));
    /// ```
    pub fn check(&self) -> Result<()> {
        self.check_widths()?;
        self.check_samples()?;
        self.check_isa()
    }

    /// The ISA is one this CPU has.
    pub fn check_isa(&self) -> Result<()> {
        if !self.isa.is_available() {
            return Err(Error::Input(format!(
                "ISA {}: this CPU does not have it",
                self.isa.name()
            )));
        }
        Ok(())
    }

    /// Every width in [`MIN_FRAC`]..=[`MAX_FRAC`].
    pub fn check_widths(&self) -> Result<()> {
        match self
            .widths
            .iter()
            .find(|w| !(MIN_FRAC..=MAX_FRAC).contains(*w))
        {
            Some(w) => Err(Error::Input(format!(
                "width {w} is out of range (allowed {MIN_FRAC}..={MAX_FRAC})"
            ))),
            None => Ok(()),
        }
    }

    /// The sample count in 1..=[`MAX_SAMPLES`].
    pub fn check_samples(&self) -> Result<()> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(Error::Input(format!(
                "sample count {} is out of range (allowed 1..={MAX_SAMPLES})",
                self.samples
            )));
        }
        Ok(())
    }
}

/// Run the measurements of `o` (checked first), handing each output line to `line`.
pub fn run(o: &Options, line: &mut dyn FnMut(&str)) -> Result<()> {
    o.check()?;
    kernel_table(o, line)?;
    if o.scaling {
        scaling(o.isa, line)?;
    }
    if o.sweep {
        sweeps16(o.isa, line)?;
    }
    if o.full_sweep {
        full_sweeps(line)?;
    }
    if o.sweep24 {
        let (s, c) = full_sweep(24, Round::Trunc, 2)?;
        line(&format!(
            "exhaustive 24-bit full-metric sweep, trunc: 2 threads {s:.2} s ({c} samples, {:.3} ns/sample)",
            s * 1e9 / c as f64
        ));
    }
    Ok(())
}

/// The header, the f64 baselines and the kernel's table (width × rounding, 1 and 2 threads),
/// with the ratios the goals are stated in: half-even ÷ trunc at the same width, and a wide
/// width ÷ the widest narrow width measured (31 when given), same rounding — all from one
/// run, every kernel timed in turn round after round (best of 41, each about 1 ms: short
/// windows are the ones a busy machine leaves uninterrupted) so that a load change
/// moves them together.
fn kernel_table(o: &Options, line: &mut dyn FnMut(&str)) -> Result<()> {
    let threads = rayon::current_num_threads().min(2);
    line(&format!(
        "glint bench: isa {} (detected {}), {} samples per batch (per thread), random x and n in {N_MIN}..={N_MAX}, best of 41 interleaved rounds",
        o.isa.name(),
        Isa::detect().name(),
        o.samples
    ));
    let (x16, n16) = inputs(16, o.samples, 1);
    let (cs, pw) = f64_ns(&x16, &n16);
    line(&format!(
        "f64 cs_16 formula: {cs:.3} ns/sample ({:.2} G/s); f64 powf: {pw:.3} ns/sample",
        1.0 / cs
    ));
    let mut rows = vec![];
    for &f in &o.widths {
        let (x, n) = inputs(f, o.samples, f as u64);
        for round in [Round::Trunc, Round::HalfEven] {
            rows.push((f, round, Batch::new(kernel(f, round, o.isa)?, &x, &n)));
        }
    }
    let mut best = vec![[f64::INFINITY; 2]; rows.len()];
    let pool1 = pool(1)?;
    let pool2 = pool(threads)?;
    for _ in 0..41 {
        for (b, (_, _, r)) in best.iter_mut().zip(&rows) {
            b[0] = b[0].min(r.ns(&pool1, 1));
            b[1] = b[1].min(r.ns(&pool2, threads));
        }
    }
    // the reference of the wide/narrow ratio: the widest narrow width measured
    let narrow_ref = rows
        .iter()
        .filter(|r| r.2.k.lobe_is_narrow())
        .map(|r| r.0)
        .max();
    let ns1 = |f: u32, round: Round| {
        rows.iter()
            .zip(&best)
            .find(|(r, _)| r.0 == f && r.1 == round)
            .map(|(_, b)| b[0])
    };
    line("");
    line(&format!(
        "| frac | round | path | ns/sample 1 thread | G samples/s | ns/sample {threads} threads | G samples/s | half-even ÷ trunc | ÷ narrow ({}) |",
        narrow_ref.map_or("none".into(), |f| format!("{f} bits"))
    ));
    line("|---:|---|---|---:|---:|---:|---:|---:|---:|");
    let mut summary = vec![];
    for ((f, round, r), b) in rows.iter().zip(&best) {
        let k = &r.k;
        let he = match round {
            Round::HalfEven => ns1(*f, Round::Trunc).map(|t| b[0] / t),
            _ => None,
        };
        let wide = match narrow_ref {
            Some(nf) if !k.lobe_is_narrow() => ns1(nf, *round).map(|t| b[0] / t),
            _ => None,
        };
        let x = |v: Option<f64>| v.map_or("".into(), |v| format!("{v:.2}×"));
        if let Some(v) = he {
            summary.push(format!("half-even ÷ trunc {f} bits {v:.2}×"));
        }
        if let Some(v) = wide {
            summary.push(format!("{f} bits {} ÷ narrow {v:.2}×", round.name()));
        }
        line(&format!(
            "| {f} | {} | {} | {:.3} | {:.2} | {:.3} | {:.2} | {} | {} |",
            round.name(),
            if k.lobe_is_narrow() {
                "u32"
            } else if k.lobe_is_wide_vector() && k.isa() == Isa::Avx512Ifma {
                "u64 IFMA52"
            } else if k.lobe_is_wide_vector() {
                "u64 limbs"
            } else {
                "u128"
            },
            b[0],
            1.0 / b[0],
            b[1],
            1.0 / b[1],
            x(he),
            x(wide)
        ));
    }
    if !summary.is_empty() {
        line("");
        line(&format!(
            "ratios (1 thread, this run): {}",
            summary.join("; ")
        ));
    }
    Ok(())
}

/// One kernel's batch with its inputs and outputs (u32 storage where the widths allow, else
/// u64), one output buffer per thread.
struct Batch {
    k: Kernel,
    x: Vec<u64>,
    x32: Vec<u32>,
    n: Vec<u16>,
}

impl Batch {
    fn new(k: Kernel, x: &[u64], n: &[u16]) -> Batch {
        Batch {
            x32: x.iter().map(|&v| v as u32).collect(),
            k,
            x: x.to_vec(),
            n: n.to_vec(),
        }
    }

    /// ns per sample of `threads` threads each running the whole batch repeatedly (about
    /// 1 ms of work per thread): the throughput of the machine, not of one small batch
    /// split (whose halves are too short for the threads to pay).
    fn ns(&self, pool: &rayon::ThreadPool, threads: usize) -> f64 {
        let len = self.x.len();
        let reps = (1_000_000 / len.max(1)).clamp(1, 1000);
        let t = Instant::now();
        pool.install(|| {
            (0..threads).into_par_iter().for_each(|_| {
                if self.k.lobe_is_narrow() {
                    let mut l = vec![0u32; len];
                    for _ in 0..reps {
                        self.k.lobe_u32(&self.x32, &self.n, &mut l);
                        black_box(&mut l);
                    }
                } else {
                    let mut l = vec![0u64; len];
                    for _ in 0..reps {
                        self.k.lobe(&self.x, &self.n, &mut l);
                        black_box(&mut l);
                    }
                }
            })
        });
        t.elapsed().as_secs_f64() * 1e9 / (len * reps * threads) as f64
    }
}

/// ns/sample against the batch size (16 bits, trunc, 1 thread).
fn scaling(isa: Isa, line: &mut dyn FnMut(&str)) -> Result<()> {
    let k = kernel(16, Round::Trunc, isa)?;
    line("");
    line("| samples | ns/sample (16 bits, trunc, 1 thread) |");
    line("|---:|---:|");
    for p in [10, 12, 14, 16, 18, 20, 22, 24] {
        let (x, n) = inputs(16, 1 << p, 7);
        line(&format!("| 2^{p} | {:.3} |", kernel_ns(&k, &x, &n, 1)));
    }
    Ok(())
}

/// The kernel-only exhaustive 16-bit sweep per rounding on 1 and 2 threads.
fn sweeps16(isa: Isa, line: &mut dyn FnMut(&str)) -> Result<()> {
    line("");
    for round in [Round::Trunc, Round::HalfEven] {
        let k = kernel(16, round, isa)?;
        for t in [1, 2] {
            let (s, e) = sweep16(&k, t)?;
            line(&format!(
                "exhaustive 16-bit kernel-only sweep, {}: {t} thread(s) {:.1} ms (66.1 M samples, max |error| {e:.3e})",
                round.name(),
                s * 1e3
            ));
        }
    }
    Ok(())
}

/// The full-metric exhaustive 16-bit sweep per rounding on 1 and 2 threads, and its time
/// against sample count (widths 8..=20, 2 threads).
fn full_sweeps(line: &mut dyn FnMut(&str)) -> Result<()> {
    line("");
    for round in [Round::Trunc, Round::HalfEven] {
        for t in [1, 2] {
            let best = (0..5)
                .map(|_| full_sweep(16, round, t).map(|r| r.0))
                .collect::<Result<Vec<_>>>()?
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            line(&format!(
                "exhaustive 16-bit full-metric sweep, {}: {t} thread(s) {:.1} ms (66.1 M samples, best of 5)",
                round.name(),
                best * 1e3
            ));
        }
    }
    line("");
    line("| width | samples | ms (2 threads, trunc, best of 3) | ns/sample |");
    line("|---:|---:|---:|---:|");
    for f in [8, 10, 12, 14, 16, 18, 20] {
        let mut best = (f64::INFINITY, 0);
        for _ in 0..3 {
            let r = full_sweep(f, Round::Trunc, 2)?;
            if r.0 < best.0 {
                best = r;
            }
        }
        line(&format!(
            "| {f} | {} | {:.1} | {:.3} |",
            best.1,
            best.0 * 1e3,
            best.0 * 1e9 / best.1 as f64
        ));
    }
    Ok(())
}

/// A thread pool of `threads` workers.
fn pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("thread pool: {e}")))
}

/// The lobe kernel of the uniform `f`-bit config on `isa`.
fn kernel(f: u32, round: Round, isa: Isa) -> Result<Kernel> {
    let p = pipeline(f, round)?;
    let o = Options::new(isa);
    o.check_isa()?;
    Ok(Kernel::with_isa(&p, isa).expect("checked available"))
}

/// Seconds of one full-metric exhaustive sweep of the uniform `f`-bit config on `threads`.
fn full_sweep(f: u32, round: Round, threads: usize) -> Result<(f64, u64)> {
    use crate::sweep::{run_config, Mode, Shard, Spec};
    let cfg = Config::uniform(
        &format!("q{f}"),
        f,
        round,
        Model::Phong,
        crate::datapath::CoefSource::Paper,
    );
    let spec = Spec {
        mode: Some(Mode::Exhaustive),
        ..Spec::default()
    };
    let pool = pool(threads)?;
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
fn sweep16(k: &Kernel, threads: usize) -> Result<(f64, f64)> {
    let f = k.pipeline().f_in();
    let x: Vec<u32> = (0..=1u32 << f).collect();
    let xf: Vec<f64> = x.iter().map(|&v| v as f64 / (1u64 << f) as f64).collect();
    let scale = 1.0 / (1u64 << k.pipeline().sq()[3].to) as f64;
    let pool = pool(threads)?;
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
    Ok((best, e))
}
