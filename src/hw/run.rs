//! The runner: prepares each design's run (parameters, Yosys script, cache key), runs them
//! for one or several targets in one pool of workers, the longest first (or fetches them from
//! the cache), and collects the figures (with several nextpnr seeds: the median Fmax).

use super::cache::{cache_get, cache_put, clear_logs, tempdir_in};
use super::tools::{run_tool, tool_error, tool_version, tools_installed};
use super::{flow, parse, HwResult, Options, Pipelining, Target};
use crate::datapath::{Config, Pipeline};
use crate::vectors::{coef_rom, rtl_params, sha256_hex, Layout};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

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
    seeds: Vec<u64>,
    freq: f64,
    weight: u64,
}

/// A design to synthesize: a name and the RTL parameters (and the coefficient ROM they read).
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The name of the run (a config's name).
    pub name: String,
    /// The top's parameters, as Verilog values (numbers, or the ROM's file name).
    pub params: BTreeMap<String, String>,
    /// The coefficient ROM (`COEF_ROM` is then its name in the run directory).
    pub rom: Option<Vec<u8>>,
    /// A rough measure of the run's tool time (to start the longest runs first).
    size: u64,
}

impl Design {
    /// A config's design: its DUT parameters ([`dut_params`]) and the pipelining `pipe`.
    pub fn of_config(cfg: &Config, pipe: Pipelining) -> Result<Design> {
        let p = Pipeline::new(cfg)?;
        let mut params = dut_params(&p);
        for (k, v) in pipe.params() {
            params.insert(k.to_string(), v.to_string());
        }
        // the design grows with the square of the datapath's widths
        let w = u64::from(cfg.input.frac)
            + u64::from(cfg.mul.frac)
            + cfg.square.iter().map(|s| u64::from(s.frac)).sum::<u64>();
        Ok(Design {
            name: cfg.name.clone(),
            params,
            rom: coef_rom(&p),
            size: w * w,
        })
    }

    /// A design from raw parameters `NAME=VALUE` (what `hdl_ref/synth/cs16_synth.sh` passes):
    /// the testbench-only `*_LSB` and `VEC_W` are dropped; `COEF_ROM=FILE` reads the file,
    /// which the run directory then holds under the ROM's name.
    pub fn from_params(name: &str, raw: &[String]) -> Result<Design> {
        let mut params = BTreeMap::new();
        let mut rom = None;
        for a in raw {
            let (k, v) = a
                .split_once('=')
                .ok_or_else(|| Error::Input(format!("design parameter '{a}' is not NAME=VALUE")))?;
            let ok = k.starts_with(|c: char| c.is_ascii_uppercase())
                && k.chars()
                    .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_');
            if !ok || v.is_empty() {
                return Err(Error::Input(format!(
                    "design parameter '{a}' is not NAME=VALUE (NAME in capitals, digits and _; a value)"
                )));
            }
            if k.ends_with("_LSB") || k == "VEC_W" {
                continue;
            }
            if k == "COEF_ROM" {
                let bytes = std::fs::read(v).map_err(|e| {
                    Error::Input(format!(
                        "design parameter COEF_ROM={v}: cannot read it: {e}"
                    ))
                })?;
                rom = Some(bytes);
                params.insert(k.to_string(), ROM_FILE.to_string());
            } else if v.bytes().all(|b| b.is_ascii_digit()) {
                params.insert(k.to_string(), v.to_string());
            } else {
                return Err(Error::Input(format!(
                    "design parameter {k}={v}: the value is not a plain decimal number"
                )));
            }
        }
        let width = |k: &str| {
            params
                .get(k)
                .and_then(|v| v.parse::<u64>().ok())
                .unwrap_or(16)
        };
        let w: u64 = ["F_IN", "F_MUL", "F_SQ1", "F_SQ2", "F_SQ3", "F_SQ4"]
            .iter()
            .map(|k| width(k))
            .sum();
        Ok(Design {
            name: name.to_string(),
            params,
            rom,
            size: w * w,
        })
    }
}

fn prepare(
    design: &Design,
    target: Target,
    sources: &[(String, Vec<u8>)],
    tools: &[(flow::Tool, PathBuf, String)],
    opts: &Options,
) -> Result<Job> {
    let params = design.params.clone();
    let dsp = super::model::ARITH_DSP.to_string();
    if target != Target::Ecp5_25k && params.get("ARITH") == Some(&dsp) {
        return Err(Error::Input(format!(
            "{}: ARITH={dsp} (--pipe …dsp) instantiates the ECP5 MULT18X18D multiplier, which \
             {} does not have (allowed: --target ecp5-25k, or ARITH 0 or 1)",
            design.name,
            target.name()
        )));
    }
    let rom = design.rom.clone();
    let seeds = flow::seeds(opts.first_seed, opts.seeds);
    let freq = opts
        .freq_mhz
        .unwrap_or_else(|| f64::from(flow::freq_mhz(target)));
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
    key.push_str(&flow::text(target, &script, freq, &seeds));
    for (t, _, v) in tools {
        key.push_str(&format!("tool {} {v}\n", t.command));
    }
    // nextpnr-ecp5 (WebAssembly) is the slower place and route
    let weight = design.size
        * match target {
            Target::Ecp5_25k => 3,
            Target::Ice40Hx8k | Target::Generic => 2,
        };
    Ok(Job {
        config: design.name.clone(),
        target,
        params,
        rom,
        script,
        latency,
        key: sha256_hex(key.as_bytes()),
        tools: tools.to_vec(),
        seeds,
        freq,
        weight,
    })
}

/// The median of a non-empty list (the mean of the middle two for an even length).
fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// nextpnr with one seed (the `i`-th of the run) on the netlist in `dir`: the utilisation
/// (from the first seed) and this seed's Fmax into `r`; a design that does not fit sets
/// `fits: false` and stops there.
fn place_and_route(
    job: &Job,
    i: usize,
    seed: u64,
    dir: &Path,
    logs: &Path,
    r: &mut HwResult,
) -> Result<()> {
    if r.fits == Some(false) {
        return Ok(());
    }
    let name = flow::pnr_log(i, seed);
    let args = flow::nextpnr_args(job.target, job.freq, seed, &name).expect("FPGA target");
    let pnr = &job.tools[1];
    let plog = logs.join(&name);
    let st = run_tool(pnr, &args, dir)?;
    let _ = std::fs::rename(dir.join(&name), &plog);
    let ptext = read_log(&plog)
        .map_err(|_| tool_error(pnr, &plog, &format!("wrote no log (exit {:?})", st.code())))?;
    let err = |e: String| tool_error(pnr, &plog, &e);
    let res = flow::lc_resource(job.target).expect("FPGA target");
    let util = parse::utilisation(&ptext).map_err(err)?;
    let lc = util
        .get(res)
        .ok_or_else(|| err(format!("no {res} line in 'Device utilisation:'")))?;
    if i == 0 {
        r.lc_used = Some(lc.used);
        r.lc_total = Some(lc.total);
        r.utilisation_pct = Some(100.0 * lc.used as f64 / lc.total as f64);
    }
    if st.success() {
        r.fits = Some(true);
        r.seeds.push(seed);
        r.fmax_mhz_seeds.push(parse::fmax_mhz(&ptext).map_err(err)?);
    } else if parse::does_not_fit(&ptext) {
        r.fits = Some(false);
        r.seeds.clear();
        r.fmax_mhz_seeds.clear();
    } else {
        let why = parse::last_error(&ptext)
            .unwrap_or("no ERROR line")
            .to_string();
        return Err(err(format!(
            "failed on {} with seed {seed} (exit {:?}): {why}",
            job.config,
            st.code()
        )));
    }
    Ok(())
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

/// The Yosys log of a run (the nextpnr logs are [`flow::pnr_log`]).
pub(super) const YOSYS_LOG: &str = "yosys.log";

/// Run (or fetch from the cache) every config of `family` on `target`.
///
/// Errors (a tool that is missing, fails, or prints what glint cannot parse) name the tool,
/// its version and the log file. A design that nextpnr cannot place is not an error: its
/// result has `fits: Some(false)` and no Fmax.
pub fn run_family(family: &[Config], target: Target, opts: &Options) -> Result<Vec<HwResult>> {
    run_targets(family, &[target], opts)
        .pop()
        .expect("one target")
}

/// The designs of a family with the pipelining of `opts`.
fn designs(family: &[Config], opts: &Options) -> Result<Vec<Design>> {
    family
        .iter()
        .map(|c| Design::of_config(c, opts.pipe))
        .collect()
}

/// The RTL sources: file name → contents.
type Sources = Vec<(String, Vec<u8>)>;

/// The prepared runs of one target (and the RTL they read).
fn prepare_target(
    designs: &[Design],
    target: Target,
    opts: &Options,
) -> Result<(Vec<Job>, Sources)> {
    tools_installed(target)?;
    let tools = flow::tools(target)
        .iter()
        .map(|t| tool_version(t).map(|(p, v)| (*t, p, v)))
        .collect::<Result<Vec<_>>>()?;
    let sources = rtl_sources(&opts.rtl_dir)?;
    let jobs = designs
        .iter()
        .map(|d| prepare(d, target, &sources, &tools, opts))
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
    Ok((jobs, sources))
}

/// [`run_family`] for several targets at once: every run of every target shares one set of
/// [`Options::jobs`] workers, the longest runs (widest configs, slower place and route) first,
/// so that no long run starts last while the other workers idle. One result per target, in
/// the order of `targets`: its figures, or the error that stopped it (a missing tool stops
/// only its target).
pub fn run_targets(
    family: &[Config],
    targets: &[Target],
    opts: &Options,
) -> Vec<Result<Vec<HwResult>>> {
    match designs(family, opts) {
        Ok(d) => run_designs(&d, targets, opts),
        Err(e) => targets
            .iter()
            .map(|_| Err(Error::Invalid(e.to_string())))
            .collect(),
    }
}

/// [`run_targets`] for designs given by their parameters (see [`Design`]).
pub fn run_designs(
    designs: &[Design],
    targets: &[Target],
    opts: &Options,
) -> Vec<Result<Vec<HwResult>>> {
    run_designs_with(designs, targets, opts, &|| {})
}

/// [`run_designs`], calling `on_run` (from the worker threads) each time a run has finished
/// (from the tools or the cache, with figures or an error): for a progress display.
pub fn run_designs_with(
    designs: &[Design],
    targets: &[Target],
    opts: &Options,
    on_run: &(dyn Fn() + Sync),
) -> Vec<Result<Vec<HwResult>>> {
    let prepared: Vec<_> = targets
        .iter()
        .map(|&t| prepare_target(designs, t, opts))
        .collect();
    // (weight, target index, job index), heaviest first
    let mut order: Vec<(u64, usize, usize)> = vec![];
    for (ti, p) in prepared.iter().enumerate() {
        if let Ok((jobs, _)) = p {
            order.extend(jobs.iter().enumerate().map(|(ji, j)| (j.weight, ti, ji)));
        }
    }
    order.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done: Mutex<BTreeMap<(usize, usize), Result<HwResult>>> = Mutex::new(BTreeMap::new());
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1).min(order.len()) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(_, ti, ji)) = order.get(i) else {
                    break;
                };
                let Ok((jobs, sources)) = &prepared[ti] else {
                    unreachable!("only prepared targets are queued")
                };
                let r = run_job(&jobs[ji], sources, opts);
                done.lock().expect("results").insert((ti, ji), r);
                on_run();
            });
        }
    });
    let mut done = done.into_inner().expect("results");
    prepared
        .into_iter()
        .enumerate()
        .map(|(ti, p)| {
            let (jobs, _) = p?;
            (0..jobs.len())
                .map(|ji| done.remove(&(ti, ji)).expect("every job ran"))
                .collect()
        })
        .collect()
}

fn run_job(job: &Job, sources: &[(String, Vec<u8>)], opts: &Options) -> Result<HwResult> {
    let logs = opts.logs_dir.join(dir_name(&job.config, job.target));
    std::fs::create_dir_all(&logs).map_err(|e| Error::io(&logs, e))?;
    clear_logs(&logs);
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

pub(super) fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}

fn read_log(path: &Path) -> Result<String> {
    std::fs::read(path)
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .map_err(|e| Error::io(path, e))
}

/// One run in the scratch directory `dir`: Yosys and the figures of its `stat`, then, for an
/// FPGA target, nextpnr and its utilisation and Fmax. Longer than ~80 lines on purpose: it is
/// the flow's one sequence, each step reading the log of the step before, and reads in order.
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
    let ylog = logs.join(YOSYS_LOG);
    let st = run_tool(
        yosys,
        &[
            "-q".into(),
            "-l".into(),
            YOSYS_LOG.into(),
            "-s".into(),
            flow::SCRIPT.into(),
        ],
        dir,
    )?;
    let _ = std::fs::rename(dir.join(YOSYS_LOG), &ylog);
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
        seeds: vec![],
        fmax_mhz_seeds: vec![],
        clock_mhz: None,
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
    if flow::nextpnr_args(job.target, job.freq, flow::SEED, "").is_some() {
        r.clock_mhz = Some(job.freq);
        for (i, &seed) in job.seeds.iter().enumerate() {
            place_and_route(job, i, seed, dir, logs, &mut r)?;
        }
        if r.fits == Some(true) {
            let f = median(&r.fmax_mhz_seeds);
            r.fmax_mhz = Some(f);
            r.latency_ns = Some(job.latency as f64 * 1e3 / f);
            r.throughput_sps = Some(f * 1e6);
        }
    }
    r.tool_s = t.elapsed().as_secs_f64();
    Ok(r)
}
