//! Argument parsing and exit codes. Every subcommand is a call into the library; errors are
//! printed as one line on stderr with exit status 2 (1 is reserved for "checked and found
//! different", e.g. `verify` and `check`).
//!
//! One file per subcommand: its `clap` arguments and a `run` that calls the library.
//!
//! Output goes through `outln!`, `out!` and `errln!`, never `println!`/`eprintln!` (which panic
//! when the stream is closed or full): like ripgrep, a closed stdout (`| head -1`, EPIPE)
//! ends glint quietly with status 0; any other write error on stdout (`> /dev/full`) is one
//! line on stderr and status 2; a failing stderr is ignored (the status still says it).

/// Write a line to stdout through [`out_text`].
macro_rules! outln {
    () => {
        $crate::cli::out_text(format_args!(""), true)
    };
    ($($t:tt)*) => {
        $crate::cli::out_text(format_args!($($t)*), true)
    };
}

/// Write text (no newline added) to stdout through [`out_text`].
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cli::out_text(format_args!($($t)*), false)
    };
}

/// Write a line to stderr, ignoring a closed or full stderr.
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

mod bench;
mod check;
mod eval;
mod hw;
mod merge;
mod optimize;
mod paper;
mod plan;
mod render;
mod report;
mod sweep;
mod vectors;
mod verify;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "glint",
    version,
    about = "Bit-accurate cs_16 specular datapath: model, sweeps, golden vectors, RTL"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Evaluate one sample: every stage's bits and value, and the f64 references.
    Eval(eval::EvalArgs),
    /// Reproduce the paper's coefficients, residuals and error figures (paper.json, paper.md).
    Paper(paper::PaperArgs),
    /// Render a JSON scene three ways (f64 cos^n, f64 cs_16, the pipeline) with an error map.
    Render(render::RenderArgs),
    /// Time the batch kernel per fraction width and rounding on this machine.
    Bench(bench::BenchArgs),
    /// Sweep a family of configs over (x, n): metrics, bounds, energy (report.json, report.md, SVG).
    Sweep(sweep::SweepArgs),
    /// The main job: the default sweep, the energy table and the paper into ./glint-report/.
    Report(report::ReportArgs),
    /// Merge shard outputs of `glint sweep --shard K/N` into one report.
    Merge(merge::MergeArgs),
    /// Size a sweep's shards from this machine's throughput; write a Slurm array script or a
    /// Kubernetes Indexed Job, merge.sh and plan.json (`glint plan ... -- SWEEP-ARGS`).
    Plan(plan::PlanArgs),
    /// Write golden vectors (hex/csv/jsonl) and their manifest for a config.
    Vectors(vectors::VectorsArgs),
    /// Compare a testbench's results file with a golden set (exit 1 on any mismatch).
    Verify(verify::VerifyArgs),
    /// Regenerate committed vector sets from their manifests and compare (exit 1 if any differ).
    Check(check::CheckArgs),
    /// Synthesize and place and route the RTL per config: LUTs, Fmax, latency (hw.json, hw.md).
    Hw(hw::HwArgs),
    /// The cheapest lobe datapath within a target error, proven exhaustively (best.json, proof.json).
    Optimize(optimize::OptimizeArgs),
}

/// Write text (and a newline if `newline`) to stdout and flush it; on a closed pipe exit 0,
/// on any other error print one line on stderr and exit 2.
pub fn out_text(args: std::fmt::Arguments, newline: bool) {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    let r = o
        .write_fmt(args)
        .and_then(|_| o.write_all(if newline { b"\n" } else { b"" }))
        .and_then(|_| o.flush());
    if let Err(e) = r {
        drop(o);
        stdout_failed(e);
    }
}

/// End glint after a failed write to stdout (see the module docs).
fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    errln!("glint: cannot write to stdout: {e}");
    std::process::exit(2);
}

/// A family's flags, as `glint sweep`, `glint report` and `glint hw` take them.
#[derive(clap::Args)]
pub(crate) struct FamilyArgs {
    /// A preset (q8, q12, q16, q24, qN, qN-ROUNDING) or the path of a JSON config: a base of
    /// the family (repeat for several bases; `glint sweep`: q16 when none is given, `glint
    /// report`: its default family when no family flag is given).
    #[arg(long)]
    config: Vec<String>,
    /// Uniform widths of the family (every stage's fraction bits): 8..=24, 8..24 or 8,12,16.
    #[arg(long)]
    widths: Option<String>,
    /// Rounding modes of the family (every rounding stage): e.g. trunc,half-even.
    #[arg(long)]
    rounding: Option<String>,
    /// Vary one config key over a range or list, e.g. 'square[3].frac=12..=16' or
    /// mul.round=trunc,half-even (repeat: the Cartesian product).
    #[arg(long)]
    vary: Vec<String>,
}

impl FamilyArgs {
    /// No family flag was given.
    pub(crate) fn is_empty(&self) -> bool {
        self.config.is_empty()
            && self.widths.is_none()
            && self.rounding.is_none()
            && self.vary.is_empty()
    }

    /// The family ([`families`]); `default_base` when no `--config` is given.
    pub(crate) fn family(&self, default_base: &str) -> glint::Result<Vec<glint::datapath::Config>> {
        let bases = if self.config.is_empty() {
            vec![default_base.to_string()]
        } else {
            self.config.clone()
        };
        families(
            &bases,
            self.widths.as_deref(),
            self.rounding.as_deref(),
            &self.vary,
        )
    }
}

/// The family of several `--config` bases, each expanded over `--widths` and `--rounding`
/// ([`glint::sweep::expand_bases`]: names must differ), then over every `--vary` axis
/// ([`glint::sweep::vary`]), errors naming the flag.
pub(crate) fn families(
    configs: &[String],
    widths: Option<&str>,
    rounding: Option<&str>,
    vary: &[String],
) -> glint::Result<Vec<glint::datapath::Config>> {
    use glint::sweep;
    let bases = configs
        .iter()
        .map(|c| glint::datapath::Config::load(c))
        .collect::<glint::Result<Vec<_>>>()?;
    let widths = widths
        .map(sweep::parse_widths)
        .transpose()
        .map_err(flag("--widths"))?;
    let rounds = rounding
        .map(sweep::parse_roundings)
        .transpose()
        .map_err(flag("--rounding"))?;
    let axes = vary
        .iter()
        .map(|v| sweep::Vary::parse(v))
        .collect::<glint::Result<Vec<_>>>()
        .map_err(flag("--vary"))?;
    let family = sweep::expand_bases(&bases, widths.as_deref(), rounds.as_deref())
        .map_err(flag("--config"))?;
    if axes.is_empty() {
        return Ok(family);
    }
    sweep::vary(&family, &axes).map_err(flag("--vary"))
}

/// A library error about one input, prefixed with the command-line flag that gave it.
pub(crate) fn flag(name: &'static str) -> impl Fn(glint::Error) -> glint::Error {
    move |e| match e {
        glint::Error::Input(m) => glint::Error::Input(format!("{name}: {m}")),
        e => e,
    }
}

/// `--hw` / `--no-hw`, as `glint report`, `sweep` and `merge` take them.
#[derive(clap::Args)]
pub(crate) struct HwFlags {
    /// The hardware columns and cost plots (`glint hw` on iCE40 and ECP5 for every config,
    /// cached, synthesized while the sweep runs) even when GLINT_NO_HW is set; they are the
    /// default.
    #[arg(long, conflicts_with = "no_hw")]
    hw: bool,
    /// Without the hardware columns (also: env GLINT_NO_HW=1).
    #[arg(long)]
    no_hw: bool,
}

impl HwFlags {
    /// Whether to add the hardware columns: yes by default; `--no-hw` or the environment
    /// variable `GLINT_NO_HW` (any value but empty or `0`) skips them; `--hw` asks for them
    /// whatever `GLINT_NO_HW` says.
    pub(crate) fn wanted(&self) -> bool {
        if self.no_hw {
            return false;
        }
        self.hw || !std::env::var("GLINT_NO_HW").is_ok_and(|v| !v.is_empty() && v != "0")
    }
}

/// The hardware figures of `family` (`glint hw` on iCE40 and ECP5, cached) computed in a
/// background thread while `work` runs (the sweep), when `wanted`; `None` otherwise.
pub(crate) fn with_hw_figures<T>(
    family: &[glint::datapath::Config],
    logs_dir: &std::path::Path,
    wanted: bool,
    work: impl FnOnce() -> glint::Result<T>,
) -> glint::Result<(T, Option<glint::report::HwFigures>)> {
    std::thread::scope(|s| {
        let hw = wanted.then(|| s.spawn(|| glint::report::hw_figures(family, logs_dir)));
        let r = work();
        let figures = hw.map(|h| h.join().expect("the hardware thread does not panic"));
        Ok((r?, figures))
    })
}

/// Run the command line; returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind::*;
            if matches!(
                e.kind(),
                DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == DisplayHelpOnMissingArgumentOrSubcommand {
                    2
                } else {
                    0
                };
            }
            // One line: clap's first paragraph (the message and, for missing arguments,
            // their names), without its tips and usage block.
            let text = e.render().to_string();
            let para: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let line = para.join(" ");
            let line = line.trim_start_matches("error: ");
            errln!(
                "glint: {}",
                if line.is_empty() {
                    "invalid arguments"
                } else {
                    line
                }
            );
            return 2;
        }
    };
    let r = match cli.cmd {
        Cmd::Eval(a) => eval::run(a),
        Cmd::Paper(a) => paper::run(a),
        Cmd::Render(a) => render::run(a),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Sweep(a) => sweep::run(a),
        Cmd::Report(a) => report::run(a),
        Cmd::Merge(a) => merge::run(a),
        Cmd::Plan(a) => plan::run(a),
        Cmd::Vectors(a) => vectors::run(a),
        Cmd::Verify(a) => verify::run(a),
        Cmd::Check(a) => check::run(a),
        Cmd::Hw(a) => hw::run(a),
        Cmd::Optimize(a) => optimize::run(a),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            errln!("glint: {e}");
            2
        }
    }
}
