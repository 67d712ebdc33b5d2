//! The family runner: prepares each config's run (parameters, Yosys script, cache key), runs
//! them in parallel (or fetches them from the cache) and collects the figures.

use super::cache::{cache_get, cache_put, tempdir_in};
use super::tools::{run_tool, tool_error, tool_version, tools_installed};
use super::{flow, parse, HwResult, Options, Pipelining, Target};
use crate::datapath::{Config, Pipeline};
use crate::vectors::{coef_rom, rtl_params, sha256_hex, Layout};
use crate::{Error, Result};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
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

pub(super) const LOGS: [&str; 2] = ["yosys.log", "nextpnr.log"];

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
