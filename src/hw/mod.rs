//! Hardware cost of a config: the reference RTL (`hdl_ref/`) elaborated with the config's
//! parameters, synthesized with Yosys and placed and routed with nextpnr (iCE40 HX8K, ECP5
//! 25K) or mapped onto plain gates (generic). Per config: LUT4 / carry / DFF / DSP / BRAM
//! counts, utilisation, whether it fits, post-route Fmax, latency and throughput — or, for the
//! generic target, a gate and CMOS transistor count.
//!
//! Runs are parallel (bounded by [`Options::jobs`]) and cached on disk, keyed by a SHA-256 of
//! the RTL sources, the parameters, the target, the flow ([`flow`]) and the tools' versions: a
//! second run of the same family invokes no synthesis or place and route.
//!
//! The flow itself (Yosys script, nextpnr arguments, seed) is in [`flow`]; the log parsers,
//! usable without the tools, are in [`parse`]:
//!
//! ```
//! let log = "Info: Max frequency for clock 'clk': 36.10 MHz (PASS at 12.00 MHz)\n";
//! assert_eq!(glint::hw::parse::fmax_mhz(log).unwrap(), 36.10);
//! // Whether the tools of a target are installed (a PATH lookup, no process started):
//! match glint::hw::tools_installed(glint::hw::Target::Ice40Hx8k) {
//!     Ok(()) => {}
//!     Err(e) => assert!(e.to_string().contains("install")),
//! }
//! ```

pub mod flow;
pub mod parse;

use crate::datapath::{Config, Pipeline};
use crate::vectors::{coef_rom, rtl_params, sha256_hex, Layout};
use crate::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// A synthesis target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Target {
    /// Lattice iCE40 HX8K (CT256), Yosys `synth_ice40` + nextpnr-ice40.
    #[serde(rename = "ice40-hx8k")]
    Ice40Hx8k,
    /// Lattice ECP5 LFE5U-25F (CABGA256), Yosys `synth_ecp5` + nextpnr-ecp5.
    #[serde(rename = "ecp5-25k")]
    Ecp5_25k,
    /// Technology-neutral two-input gates and D flip-flops, no place and route.
    #[serde(rename = "generic")]
    Generic,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 3] = [Target::Ice40Hx8k, Target::Ecp5_25k, Target::Generic];

    /// The name used on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Target::Ice40Hx8k => "ice40-hx8k",
            Target::Ecp5_25k => "ecp5-25k",
            Target::Generic => "generic",
        }
    }

    /// Parse a target name.
    ///
    /// ```
    /// use glint::hw::Target;
    /// assert_eq!(Target::parse("ecp5-25k").unwrap(), Target::Ecp5_25k);
    /// assert!(Target::parse("xc7").unwrap_err().to_string().contains("ice40-hx8k"));
    /// ```
    pub fn parse(s: &str) -> Result<Target> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| {
                Error::Input(format!(
                    "--target: unknown target '{s}' (allowed: ice40-hx8k, ecp5-25k, generic)"
                ))
            })
    }
}

/// How to run a family.
#[derive(Debug, Clone)]
pub struct Options {
    /// The RTL directory (holding `cs16_*.v`).
    pub rtl_dir: PathBuf,
    /// The cache directory; `None` disables the cache.
    pub cache_dir: Option<PathBuf>,
    /// Runs at once (at least 1).
    pub jobs: usize,
    /// Where each run's logs are kept: `<logs_dir>/<config>-<target>/{yosys,nextpnr}.log`.
    pub logs_dir: PathBuf,
    /// The RTL's pipelining (register stages per block).
    pub pipe: Pipelining,
}

/// The reference RTL's pipelining: register stages per block (`PIPE_MUL`, `PIPE_SQ` per
/// squaring, `PIPE_NL`, `PIPE_COEF`; see `hdl_ref/README.md`). Each stage adds one cycle of
/// latency; the RTL's latency is `1 + mul + 4·sq + HAS_NL·nl + HAS_COEF·coef`.
///
/// ```
/// use glint::hw::Pipelining;
/// assert_eq!(Pipelining::parse("min").unwrap(), Pipelining::MIN);
/// assert_eq!(Pipelining::parse("2,3,1,2").unwrap().to_string(), "mul 2, sq 3, nl 1, coef 2");
/// assert!(Pipelining::parse("0,1,1,1").is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pipelining {
    /// Stages of the n·d/16 multiply.
    pub mul: u32,
    /// Stages of each squaring.
    pub sq: u32,
    /// Stages of the N·L multiply.
    pub nl: u32,
    /// Stages of the coefficient multiply.
    pub coef: u32,
}

impl Pipelining {
    /// One register per block: the RTL's defaults, the shortest latency (`6 + HAS_NL +
    /// HAS_COEF` cycles), the lowest clock.
    pub const MIN: Pipelining = Pipelining {
        mul: 1,
        sq: 1,
        nl: 1,
        coef: 1,
    };
    /// The setting `glint hw` uses by default: deep enough that q16 passes 100 MHz on the
    /// iCE40 HX8K and 150 MHz on the ECP5 (measured figures in BENCHMARKS.md).
    pub const FAST: Pipelining = Pipelining {
        mul: 6,
        sq: 4,
        nl: 6,
        coef: 6,
    };

    /// `min`, `fast`, or four stage counts `MUL,SQ,NL,COEF` (each 1..=16).
    pub fn parse(s: &str) -> Result<Pipelining> {
        match s {
            "min" => return Ok(Pipelining::MIN),
            "fast" => return Ok(Pipelining::FAST),
            _ => {}
        }
        let bad = || {
            Error::Input(format!(
                "pipelining '{s}' is not min, fast or four stage counts MUL,SQ,NL,COEF (each 1..=16)"
            ))
        };
        let v: Vec<u32> = s
            .split(',')
            .map(|t| {
                t.trim()
                    .parse::<u32>()
                    .ok()
                    .filter(|v| (1..=16).contains(v))
            })
            .collect::<Option<Vec<u32>>>()
            .ok_or_else(bad)?;
        match v[..] {
            [mul, sq, nl, coef] => Ok(Pipelining { mul, sq, nl, coef }),
            _ => Err(bad()),
        }
    }

    /// The RTL parameters.
    pub fn params(&self) -> [(&'static str, u32); 4] {
        [
            ("PIPE_MUL", self.mul),
            ("PIPE_SQ", self.sq),
            ("PIPE_NL", self.nl),
            ("PIPE_COEF", self.coef),
        ]
    }

    /// The setting held in a run's parameters (the RTL's default 1 where one is absent).
    pub fn of_params(p: &BTreeMap<String, String>) -> Pipelining {
        let get = |k: &str| p.get(k).and_then(|v| v.parse().ok()).unwrap_or(1);
        Pipelining {
            mul: get("PIPE_MUL"),
            sq: get("PIPE_SQ"),
            nl: get("PIPE_NL"),
            coef: get("PIPE_COEF"),
        }
    }
}

impl std::fmt::Display for Pipelining {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "mul {}, sq {}, nl {}, coef {}",
            self.mul, self.sq, self.nl, self.coef
        )
    }
}

impl Options {
    /// The defaults: the RTL from `$GLINT_RTL` or the crate's `hdl_ref/`, the cache from
    /// `$GLINT_HW_CACHE` or `~/.cache/glint/hw`, one job per core, logs under `logs_dir`.
    pub fn new(logs_dir: impl Into<PathBuf>) -> Options {
        Options {
            rtl_dir: default_rtl_dir(),
            cache_dir: default_cache_dir(),
            jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
            logs_dir: logs_dir.into(),
            pipe: Pipelining::FAST,
        }
    }
}

/// `$GLINT_RTL`, else the crate's `hdl_ref/` (as built).
pub fn default_rtl_dir() -> PathBuf {
    match std::env::var_os("GLINT_RTL") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("hdl_ref"),
    }
}

/// `$GLINT_HW_CACHE`, else `$XDG_CACHE_HOME/glint/hw`, else `~/.cache/glint/hw` (`None`
/// without a home directory).
pub fn default_cache_dir() -> Option<PathBuf> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("GLINT_HW_CACHE")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("glint/hw")))
        .or_else(|| var("HOME").map(|d| d.join(".cache/glint/hw")))
}

/// The figures of one config on one target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HwResult {
    /// The config's name.
    pub config: String,
    /// The target.
    pub target: Target,
    /// The DUT parameters the RTL was elaborated with.
    pub params: BTreeMap<String, String>,
    /// Every cell type of the synthesized netlist and its count (Yosys `stat`).
    pub cells: BTreeMap<String, u64>,
    /// Four-input LUTs (FPGA targets).
    pub lut4: Option<u64>,
    /// Carry cells (iCE40 `SB_CARRY`, ECP5 `CCU2C`).
    pub carry: Option<u64>,
    /// Flip-flops.
    pub dff: Option<u64>,
    /// Hard multipliers (ECP5 `MULT18X18D`; the HX8K has none).
    pub dsp: Option<u64>,
    /// Block RAMs.
    pub bram: Option<u64>,
    /// Logic cells used by the placer (iCE40 `ICESTORM_LC`, ECP5 `TRELLIS_COMB`).
    pub lc_used: Option<u64>,
    /// Logic cells of the device.
    pub lc_total: Option<u64>,
    /// `100 · lc_used / lc_total`.
    pub utilisation_pct: Option<f64>,
    /// Whether nextpnr placed and routed it (`None` for the generic target).
    pub fits: Option<bool>,
    /// Post-route Fmax in MHz (when it fits).
    pub fmax_mhz: Option<f64>,
    /// Latency in clock cycles (from the RTL's documentation, see [`parse::latency`]).
    pub latency_cycles: u32,
    /// Latency in ns at Fmax.
    pub latency_ns: Option<f64>,
    /// Samples per second at Fmax (one per cycle).
    pub throughput_sps: Option<f64>,
    /// Generic target: two-input gates and 2:1 muxes (every cell but the flip-flops).
    pub gates: Option<u64>,
    /// Generic target: Yosys's CMOS transistor estimate (`stat -tech cmos`).
    pub transistors: Option<u64>,
    /// Generic target: transistors / 4 (a CMOS NAND2 has four).
    pub nand2_eq: Option<f64>,
    /// Tool → version string.
    pub tools: BTreeMap<String, String>,
    /// Tool time of the run that produced the figures (s).
    pub tool_s: f64,
    /// The cache key (SHA-256, hex).
    pub key: String,
    /// Whether the figures came from the cache (no tool ran).
    pub cached: bool,
}

/// The install hint of a tool.
fn missing(tool: &flow::Tool) -> Error {
    Error::Invalid(format!(
        "{} not found on PATH (install: {})",
        tool.command, tool.install
    ))
}

/// A command on `PATH`, resolved to its file.
fn which(command: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(command))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// Whether the tools of `target` are installed: a `PATH` lookup (no process is started).
/// The error names the first missing tool and how to install it.
pub fn tools_installed(target: Target) -> Result<()> {
    for t in flow::tools(target) {
        if which(t.command).is_none() {
            return Err(missing(t));
        }
    }
    Ok(())
}

/// The install hint of the tools of `target` (e.g. for a report that skips the columns).
pub fn install_hint(target: Target) -> String {
    flow::tools(target)
        .iter()
        .map(|t| t.install)
        .collect::<Vec<_>>()
        .join("; ")
}

/// A tool's version string (its first line of `--version` output), queried once per
/// process and path.
fn tool_version(tool: &flow::Tool) -> Result<(PathBuf, String)> {
    static CACHE: OnceLock<Mutex<HashMap<PathBuf, String>>> = OnceLock::new();
    let path = which(tool.command).ok_or_else(|| missing(tool))?;
    let cache = CACHE.get_or_init(Default::default);
    if let Some(v) = cache.lock().expect("version cache").get(&path) {
        return Ok((path, v.clone()));
    }
    let o = Command::new(&path)
        .arg(tool.version_arg)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Error::Invalid(format!("{}: cannot run it: {e}", path.display())))?;
    let text =
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    let v = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string();
    if !o.status.success() || v.is_empty() {
        return Err(Error::Invalid(format!(
            "{} {}: no version (exit {:?})",
            path.display(),
            tool.version_arg,
            o.status.code()
        )));
    }
    cache
        .lock()
        .expect("version cache")
        .insert(path.clone(), v.clone());
    Ok((path, v))
}

/// The RTL sources of the top: every `cs16_*.v` and `cs16_*.vh` (included headers) of the
/// directory (sorted), name → contents.
fn rtl_sources(dir: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let rd = std::fs::read_dir(dir).map_err(|e| {
        Error::Invalid(format!(
            "RTL directory {}: {e} (set it with --rtl DIR or GLINT_RTL)",
            dir.display()
        ))
    })?;
    let mut v = Vec::new();
    for e in rd {
        let e = e.map_err(|e| Error::io(dir, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("cs16_") && (name.ends_with(".v") || name.ends_with(".vh")) {
            let bytes = std::fs::read(e.path()).map_err(|er| Error::io(e.path(), er))?;
            v.push((name, bytes));
        }
    }
    v.sort();
    let top = format!("{}.v", flow::TOP);
    if !v.iter().any(|(n, _)| *n == top) {
        return Err(Error::Invalid(format!(
            "RTL directory {}: no {top} (set it with --rtl DIR or GLINT_RTL)",
            dir.display()
        )));
    }
    Ok(v)
}

/// The DUT parameters of a config: `rtl_params` without the testbench's vector layout keys.
pub fn dut_params(p: &Pipeline) -> BTreeMap<String, String> {
    let rom = coef_rom(p).map(|_| ROM_FILE);
    rtl_params(p, &Layout::new(p, false), rom)
        .into_iter()
        .filter(|(k, _)| !k.ends_with("_LSB") && k != "VEC_W")
        .collect()
}

/// The coefficient ROM's file name in the run directory.
const ROM_FILE: &str = "coef_rom.hex";

/// One prepared run: everything that goes into the key.
struct Job {
    config: String,
    target: Target,
    params: BTreeMap<String, String>,
    rom: Option<Vec<u8>>,
    script: String,
    latency: u32,
    key: String,
    tools: Vec<(flow::Tool, PathBuf, String)>,
}

fn prepare(
    cfg: &Config,
    target: Target,
    sources: &[(String, Vec<u8>)],
    tools: &[(flow::Tool, PathBuf, String)],
    pipe: Pipelining,
) -> Result<Job> {
    let p = Pipeline::new(cfg)?;
    let mut params = dut_params(&p);
    for (k, v) in pipe.params() {
        params.insert(k.to_string(), v.to_string());
    }
    let rom = coef_rom(&p);
    // headers are copied beside the sources and included by them, not read on their own
    let names: Vec<String> = sources
        .iter()
        .map(|(n, _)| n.clone())
        .filter(|n| n.ends_with(".v"))
        .collect();
    let script = flow::yosys_script(target, &names, &params);
    let top = format!("{}.v", flow::TOP);
    let top_text = sources
        .iter()
        .find(|(n, _)| *n == top)
        .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
        .unwrap_or_default();
    let latency =
        parse::latency(&top_text, &params).map_err(|e| Error::Invalid(format!("{top}: {e}")))?;
    let mut key = String::from("glint hw cache v1\n");
    for (n, b) in sources {
        key.push_str(&format!("source {n} {}\n", sha256_hex(b)));
    }
    for (k, v) in &params {
        key.push_str(&format!("param {k}={v}\n"));
    }
    if let Some(r) = &rom {
        key.push_str(&format!("rom {}\n", sha256_hex(r)));
    }
    key.push_str(&flow::text(target, &script));
    for (t, _, v) in tools {
        key.push_str(&format!("tool {} {v}\n", t.command));
    }
    Ok(Job {
        config: cfg.name.clone(),
        target,
        params,
        rom,
        script,
        latency,
        key: sha256_hex(key.as_bytes()),
        tools: tools.to_vec(),
    })
}

/// A config name as a directory name (anything but letters, digits, `-_.+` becomes `_`).
fn dir_name(config: &str, target: Target) -> String {
    let c: String = config
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '+') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{c}-{}", target.name())
}

const LOGS: [&str; 2] = ["yosys.log", "nextpnr.log"];

/// Run (or fetch from the cache) every config of `family` on `target`.
///
/// Errors (a tool that is missing, fails, or prints what glint cannot parse) name the tool,
/// its version and the log file. A design that nextpnr cannot place is not an error: its
/// result has `fits: Some(false)` and no Fmax.
pub fn run_family(family: &[Config], target: Target, opts: &Options) -> Result<Vec<HwResult>> {
    tools_installed(target)?;
    let tools = flow::tools(target)
        .iter()
        .map(|t| tool_version(t).map(|(p, v)| (*t, p, v)))
        .collect::<Result<Vec<_>>>()?;
    let sources = rtl_sources(&opts.rtl_dir)?;
    let jobs = family
        .iter()
        .map(|c| prepare(c, target, &sources, &tools, opts.pipe))
        .collect::<Result<Vec<_>>>()?;
    let mut seen = std::collections::HashSet::new();
    for j in &jobs {
        if !seen.insert(dir_name(&j.config, target)) {
            return Err(Error::Invalid(format!(
                "two configs of the family are named '{}'",
                j.config
            )));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| Error::Invalid(format!("cannot start {} worker threads: {e}", opts.jobs)))?;
    pool.install(|| {
        jobs.par_iter()
            .map(|j| run_job(j, &sources, opts))
            .collect()
    })
}

fn run_job(job: &Job, sources: &[(String, Vec<u8>)], opts: &Options) -> Result<HwResult> {
    let logs = opts.logs_dir.join(dir_name(&job.config, job.target));
    std::fs::create_dir_all(&logs).map_err(|e| Error::io(&logs, e))?;
    for l in LOGS {
        let _ = std::fs::remove_file(logs.join(l));
    }
    if let Some(cache) = &opts.cache_dir {
        if let Some(mut r) = cache_get(&cache.join(&job.key), &logs)? {
            // The same design may have been stored under another config's name.
            r.config = job.config.clone();
            return Ok(r);
        }
    }
    let t = Instant::now();
    let scratch = tempdir_in(&logs)?;
    let res = synthesize(job, sources, &scratch, &logs, t);
    let _ = std::fs::remove_dir_all(&scratch);
    let r = res?;
    if let Some(cache) = &opts.cache_dir {
        cache_put(cache, &job.key, &r, &logs)?;
    }
    Ok(r)
}

/// A fresh scratch directory inside `parent`.
fn tempdir_in(parent: &Path) -> Result<PathBuf> {
    for i in 0..1000u32 {
        let d = parent.join(format!("run.{}.{i}", std::process::id()));
        match std::fs::create_dir(&d) {
            Ok(()) => return Ok(d),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(Error::io(&d, e)),
        }
    }
    Err(Error::Invalid(format!(
        "{}: cannot create a scratch directory",
        parent.display()
    )))
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}

fn read_log(path: &Path) -> Result<String> {
    std::fs::read(path)
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .map_err(|e| Error::io(path, e))
}

/// Run a tool in `dir`, its output into `log` (the tool writes its own log with `-l`).
fn run_tool(
    tool: &(flow::Tool, PathBuf, String),
    args: &[String],
    dir: &Path,
) -> Result<std::process::ExitStatus> {
    Command::new(&tool.1)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map_err(|e| {
            Error::Invalid(format!(
                "{} ({}): cannot run it: {e}",
                tool.0.command, tool.2
            ))
        })
}

fn tool_error(tool: &(flow::Tool, PathBuf, String), log: &Path, what: &str) -> Error {
    Error::Invalid(format!(
        "{} ({}): {what} (log: {})",
        tool.0.command,
        tool.2,
        log.display()
    ))
}

fn synthesize(
    job: &Job,
    sources: &[(String, Vec<u8>)],
    dir: &Path,
    logs: &Path,
    t: Instant,
) -> Result<HwResult> {
    for (n, b) in sources {
        write(&dir.join(n), b)?;
    }
    if let Some(r) = &job.rom {
        write(&dir.join(ROM_FILE), r)?;
    }
    write(&dir.join(flow::SCRIPT), job.script.as_bytes())?;
    let yosys = &job.tools[0];
    let ylog = logs.join(LOGS[0]);
    let st = run_tool(
        yosys,
        &[
            "-q".into(),
            "-l".into(),
            LOGS[0].into(),
            "-s".into(),
            flow::SCRIPT.into(),
        ],
        dir,
    )?;
    let _ = std::fs::rename(dir.join(LOGS[0]), &ylog);
    let ytext = read_log(&ylog).unwrap_or_default();
    if !st.success() {
        let why = parse::last_error(&ytext)
            .unwrap_or("no ERROR line")
            .to_string();
        return Err(tool_error(
            yosys,
            &ylog,
            &format!("failed on {} (exit {:?}): {why}", job.config, st.code()),
        ));
    }
    let stat = parse::yosys_stat(&ytext, flow::TOP).map_err(|e| tool_error(yosys, &ylog, &e))?;
    let mut r = HwResult {
        config: job.config.clone(),
        target: job.target,
        params: job.params.clone(),
        cells: stat.cells.clone(),
        lut4: None,
        carry: None,
        dff: None,
        dsp: None,
        bram: None,
        lc_used: None,
        lc_total: None,
        utilisation_pct: None,
        fits: None,
        fmax_mhz: None,
        latency_cycles: job.latency,
        latency_ns: None,
        throughput_sps: None,
        gates: None,
        transistors: None,
        nand2_eq: None,
        tools: job
            .tools
            .iter()
            .map(|(t, _, v)| (t.command.to_string(), v.clone()))
            .collect(),
        tool_s: 0.0,
        key: job.key.clone(),
        cached: false,
    };
    let count = |prefixes: &[&str]| -> u64 {
        stat.cells
            .iter()
            .filter(|(n, _)| prefixes.iter().any(|p| n.starts_with(p)))
            .map(|(_, c)| c)
            .sum()
    };
    if let Some(cc) = flow::cell_classes(job.target) {
        r.lut4 = Some(count(cc.lut4));
        r.carry = Some(count(cc.carry));
        r.dff = Some(count(cc.dff));
        r.dsp = Some(count(cc.dsp));
        r.bram = Some(count(cc.bram));
    } else {
        let tr = stat.transistors.ok_or_else(|| {
            tool_error(yosys, &ylog, "no 'Estimated number of transistors:' line")
        })?;
        let ff = count(&["$_DFF", "$_SDFF", "$_DLATCH"]);
        r.dff = Some(ff);
        r.gates = Some(stat.total - ff);
        r.transistors = Some(tr);
        r.nand2_eq = Some(tr as f64 / flow::TRANSISTORS_PER_NAND2);
    }
    if let Some(args) = flow::nextpnr_args(job.target) {
        let pnr = &job.tools[1];
        let plog = logs.join(LOGS[1]);
        let st = run_tool(pnr, &args, dir)?;
        let _ = std::fs::rename(dir.join(LOGS[1]), &plog);
        let ptext = read_log(&plog)
            .map_err(|_| tool_error(pnr, &plog, &format!("wrote no log (exit {:?})", st.code())))?;
        let err = |e: String| tool_error(pnr, &plog, &e);
        let res = flow::lc_resource(job.target).expect("FPGA target");
        let util = parse::utilisation(&ptext).map_err(err)?;
        let lc = util
            .get(res)
            .ok_or_else(|| err(format!("no {res} line in 'Device utilisation:'")))?;
        r.lc_used = Some(lc.used);
        r.lc_total = Some(lc.total);
        r.utilisation_pct = Some(100.0 * lc.used as f64 / lc.total as f64);
        if st.success() {
            let f = parse::fmax_mhz(&ptext).map_err(err)?;
            r.fits = Some(true);
            r.fmax_mhz = Some(f);
            r.latency_ns = Some(job.latency as f64 * 1e3 / f);
            r.throughput_sps = Some(f * 1e6);
        } else if parse::does_not_fit(&ptext) {
            r.fits = Some(false);
        } else {
            let why = parse::last_error(&ptext)
                .unwrap_or("no ERROR line")
                .to_string();
            return Err(err(format!(
                "failed on {} (exit {:?}): {why}",
                job.config,
                st.code()
            )));
        }
    }
    r.tool_s = t.elapsed().as_secs_f64();
    Ok(r)
}

/// A cached result, its logs copied into `logs`; `None` if absent or unreadable.
fn cache_get(entry: &Path, logs: &Path) -> Result<Option<HwResult>> {
    let Ok(text) = std::fs::read_to_string(entry.join("result.json")) else {
        return Ok(None);
    };
    let Ok(mut r) = serde_json::from_str::<HwResult>(&text) else {
        return Ok(None);
    };
    for l in LOGS {
        let from = entry.join(l);
        if from.exists() {
            let to = logs.join(l);
            std::fs::copy(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
    }
    r.cached = true;
    Ok(Some(r))
}

/// Store a result and its logs under `cache/key`, atomically (a scratch directory renamed).
fn cache_put(cache: &Path, key: &str, r: &HwResult, logs: &Path) -> Result<()> {
    std::fs::create_dir_all(cache).map_err(|e| Error::io(cache, e))?;
    let tmp = tempdir_in(cache)?;
    let fill = || -> Result<()> {
        let json = serde_json::to_string_pretty(r).expect("serializable");
        write(&tmp.join("result.json"), json.as_bytes())?;
        for l in LOGS {
            let from = logs.join(l);
            if from.exists() {
                let to = tmp.join(l);
                std::fs::copy(&from, &to).map_err(|e| Error::io(&to, e))?;
            }
        }
        Ok(())
    };
    let res = fill().and_then(|()| {
        let dest = cache.join(key);
        match std::fs::rename(&tmp, &dest) {
            Ok(()) => Ok(()),
            // Another process stored the same key first: keep theirs.
            Err(_) if dest.join("result.json").exists() => Ok(()),
            Err(e) => Err(Error::io(&dest, e)),
        }
    });
    let _ = std::fs::remove_dir_all(&tmp);
    res
}

/// `hw.json`: the target, and every result.
pub fn to_json(target: Target, results: &[HwResult]) -> String {
    #[derive(Serialize)]
    struct Doc<'a> {
        target: Target,
        results: &'a [HwResult],
    }
    serde_json::to_string_pretty(&Doc { target, results }).expect("serializable") + "\n"
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or_else(|| "–".to_string(), |v| v.to_string())
}

/// A Markdown table: a header (a leading `>` right-aligns the column) and rows.
fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let cells = |v: Vec<&str>| format!("| {} |\n", v.join(" | "));
    let mut s = cells(header.iter().map(|h| h.trim_start_matches('>')).collect());
    let align = |h: &&str| if h.starts_with('>') { "---:" } else { "---" };
    s.push_str(&format!(
        "|{}|\n",
        header.iter().map(align).collect::<Vec<_>>().join("|")
    ));
    for r in rows {
        s.push_str(&cells(r.iter().map(String::as_str).collect()));
    }
    s
}

/// `hw.md`: one table row per config.
pub fn to_markdown(target: Target, results: &[HwResult]) -> String {
    let mut s = format!("# Hardware cost on {}\n\n", target.name());
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    if target == Target::Generic {
        s.push_str(
            "Yosys `synth -flatten -noabc`, flip-flops legalized to plain D flip-flops, logic \
             mapped by ABC onto two-input gates and 2:1 muxes; transistors from \
             `stat -tech cmos`; NAND2-eq = transistors / 4.\n\n",
        );
        let rows: Vec<Vec<String>> = results
            .iter()
            .map(|r| {
                vec![
                    r.config.clone(),
                    opt(r.gates),
                    opt(r.dff),
                    opt(r.transistors),
                    opt(r.nand2_eq.map(|v| format!("{v:.0}"))),
                    r.latency_cycles.to_string(),
                    yes_no(r.cached),
                ]
            })
            .collect();
        let h = [
            "config",
            ">gates",
            ">DFF",
            ">transistors",
            ">NAND2-eq",
            ">latency (cycles)",
            "cached",
        ];
        s.push_str(&table(&h, &rows));
    } else {
        s.push_str(&format!(
            "Yosys + nextpnr, seed {}, clock target {} MHz; Fmax post-route; throughput one \
             sample per cycle; pipelining {}.\n\n",
            flow::SEED,
            flow::freq_mhz(target),
            results.first().map_or_else(
                || "-".to_string(),
                |r| Pipelining::of_params(&r.params).to_string()
            )
        ));
        let rows: Vec<Vec<String>> = results
            .iter()
            .map(|r| {
                vec![
                    r.config.clone(),
                    opt(r.lut4),
                    opt(r.carry),
                    opt(r.dff),
                    opt(r.dsp),
                    opt(r.bram),
                    match (r.lc_used, r.lc_total) {
                        (Some(u), Some(t)) => format!("{u}/{t}"),
                        _ => "–".into(),
                    },
                    opt(r.utilisation_pct.map(|v| format!("{v:.1} %"))),
                    match r.fits {
                        Some(true) => "yes".into(),
                        Some(false) => "**no**".into(),
                        None => "–".into(),
                    },
                    opt(r.fmax_mhz.map(|v| format!("{v:.2}"))),
                    r.latency_cycles.to_string(),
                    opt(r.latency_ns.map(|v| format!("{v:.1}"))),
                    opt(r.throughput_sps.map(|v| format!("{:.2}", v / 1e6))),
                    yes_no(r.cached),
                ]
            })
            .collect();
        let h = [
            "config",
            ">LUT4",
            ">carry",
            ">DFF",
            ">DSP",
            ">BRAM",
            ">LCs",
            ">util.",
            "fits",
            ">Fmax (MHz)",
            ">latency (cycles)",
            ">latency (ns)",
            ">Msamples/s",
            "cached",
        ];
        s.push_str(&table(&h, &rows));
    }
    if let Some(r) = results.first() {
        s.push_str("\nTools: ");
        let t: Vec<String> = r.tools.values().cloned().collect();
        s.push_str(&t.join("; "));
        s.push('\n');
    }
    s
}

/// Write `hw.json` and `hw.md` into `dir` (created if missing), each atomically.
pub fn write_outputs(dir: &Path, target: Target, results: &[HwResult]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for (name, text) in [
        ("hw.json", to_json(target, results)),
        ("hw.md", to_markdown(target, results)),
    ] {
        let p = dir.join(name);
        crate::report::write_atomic(&p, &text).map_err(|e| Error::io(&p, e))?;
    }
    Ok(())
}
