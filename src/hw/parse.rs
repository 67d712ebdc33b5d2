//! Parsers of the tools' logs. Each returns `Err(what is missing or malformed)`; the caller
//! names the tool, its version and the log file.

use std::collections::BTreeMap;

/// The cell counts of Yosys's last `stat` of the top module (`cell type → count`), and the
/// CMOS transistor estimate when the log has one (`stat -tech cmos`).
///
/// ```
/// let log = "\
/// 11.48. Printing statistics.
///
/// === cs16_pipeline ===
///
///    Number of wires:                575
///    Number of cells:               1268
///      SB_CARRY                      104
///      SB_DFF                         75
///      SB_LUT4                      1089
///
/// 11.49. Executing CHECK pass (checking for obvious problems).
/// ";
/// let s = glint::hw::parse::yosys_stat(log, "cs16_pipeline").unwrap();
/// assert_eq!(s.cells["SB_LUT4"], 1089);
/// assert_eq!(s.cells.values().sum::<u64>(), 1268);
/// assert_eq!(s.transistors, None);
/// assert!(glint::hw::parse::yosys_stat("no stat here", "cs16_pipeline").is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct YosysStat {
    /// Cell type → count (the types as Yosys names them, e.g. `SB_LUT4`, `$_NAND_`).
    pub cells: BTreeMap<String, u64>,
    /// `Number of cells:` (the sum of `cells`; checked).
    pub total: u64,
    /// `Estimated number of transistors:` (only with `stat -tech cmos`).
    pub transistors: Option<u64>,
}

/// Parse the last statistics block of module `top` in a Yosys log.
pub fn yosys_stat(log: &str, top: &str) -> Result<YosysStat, String> {
    let header = format!("=== {top} ===");
    let start = log
        .rfind(&header)
        .ok_or_else(|| format!("no statistics block '{header}' (a `stat` of the top module)"))?;
    let mut cells = BTreeMap::new();
    let mut total = None;
    let mut transistors = None;
    let mut in_cells = false;
    for line in log[start + header.len()..].lines() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(rest) = t.strip_prefix("Number of cells:") {
            total = Some(number(rest.trim(), line)?);
            in_cells = true;
            continue;
        }
        if let Some(rest) = t.strip_prefix("Estimated number of transistors:") {
            let v = rest.trim().trim_end_matches('+');
            transistors = Some(number(v, line)?);
            break;
        }
        if t.starts_with("Number of ") {
            continue;
        }
        // After "Number of cells:", the lines "<type> <count>" up to the first other line.
        let mut it = t.split_whitespace();
        match (in_cells, it.next(), it.next(), it.next()) {
            (true, Some(name), Some(count), None) => {
                cells.insert(name.to_string(), number(count, line)?);
            }
            _ => break,
        }
    }
    let total = total.ok_or("no 'Number of cells:' line in the statistics block")?;
    let sum: u64 = cells.values().sum();
    if sum != total {
        return Err(format!(
            "the statistics block lists {sum} cells by type but 'Number of cells: {total}'"
        ));
    }
    Ok(YosysStat {
        cells,
        total,
        transistors,
    })
}

fn number(s: &str, line: &str) -> Result<u64, String> {
    s.parse()
        .map_err(|_| format!("cannot read a count in '{}'", line.trim()))
}

/// One resource of nextpnr's `Device utilisation:` block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Utilisation {
    /// Used.
    pub used: u64,
    /// Available on the device.
    pub total: u64,
}

/// nextpnr's `Device utilisation:` block: resource → (used, available). The first block
/// (nextpnr prints it once, after packing).
///
/// ```
/// let log = "Info: Device utilisation:\n\
///            Info: \t         ICESTORM_LC:  8230/ 7680   107%\n\
///            Info: \t        ICESTORM_RAM:     0/   32     0%\n\
///            \n\
///            Info: Placed 0 cells based on constraints.\n";
/// let u = glint::hw::parse::utilisation(log).unwrap();
/// assert_eq!((u["ICESTORM_LC"].used, u["ICESTORM_LC"].total), (8230, 7680));
/// assert_eq!(u.len(), 2);
/// ```
pub fn utilisation(log: &str) -> Result<BTreeMap<String, Utilisation>, String> {
    let start = log
        .find("Device utilisation:")
        .ok_or("no 'Device utilisation:' block")?;
    let mut m = BTreeMap::new();
    for line in log[start..].lines().skip(1) {
        let t = line.trim_start_matches("Info:").trim();
        let Some((name, rest)) = t.split_once(':') else {
            break;
        };
        let Some((used, rest)) = rest.split_once('/') else {
            break;
        };
        let total = rest.split_whitespace().next().unwrap_or("");
        let (Ok(used), Ok(total)) = (used.trim().parse(), total.parse()) else {
            return Err(format!(
                "cannot read the utilisation line '{}'",
                line.trim()
            ));
        };
        m.insert(name.trim().to_string(), Utilisation { used, total });
    }
    if m.is_empty() {
        return Err("an empty 'Device utilisation:' block".into());
    }
    Ok(m)
}

/// The post-route Fmax (MHz): the last `Max frequency for clock '…': F MHz` line of a
/// nextpnr log (nextpnr prints an estimate after placement and the final figure after
/// routing). With several clocks, the slowest of the final report.
///
/// ```
/// let log = "Info: Max frequency for clock 'clk': 53.05 MHz (FAIL at 100.00 MHz)\n\
///            Info: Routing..\n\
///            Warning: Max frequency for clock 'clk': 56.32 MHz (FAIL at 100.00 MHz)\n";
/// assert_eq!(glint::hw::parse::fmax_mhz(log).unwrap(), 56.32);
/// assert!(glint::hw::parse::fmax_mhz("Info: Routing..\n").is_err());
/// ```
pub fn fmax_mhz(log: &str) -> Result<f64, String> {
    const KEY: &str = "Max frequency for clock";
    // The final report is the trailing run of such lines (after the last one, nextpnr
    // only prints delays, the slack histogram and its summary).
    let mut final_block = Vec::new();
    for l in log.lines().rev() {
        if l.contains(KEY) {
            final_block.push(l);
        } else if !final_block.is_empty() && !l.trim().is_empty() {
            break;
        }
    }
    if final_block.is_empty() {
        return Err(format!("no '{KEY}' line (the post-route timing report)"));
    }
    let mut best = f64::INFINITY;
    for l in final_block {
        let v = mhz_of(l).ok_or_else(|| format!("cannot read the frequency in '{}'", l.trim()))?;
        best = best.min(v);
    }
    Ok(best)
}

fn mhz_of(line: &str) -> Option<f64> {
    let after = &line[line.find("':")? + 2..];
    let mut words = after.split_whitespace();
    let (num, unit) = (words.next()?, words.next()?);
    let v: f64 = num.parse().ok()?;
    (unit == "MHz" && v.is_finite() && v > 0.0).then_some(v)
}

/// Whether a failed nextpnr run failed because the design does not fit the device: a
/// resource used beyond 100 % or a placer that ran out of sites.
///
/// ```
/// let log = "ERROR: Unable to place cell 'x_LC', no BELs remaining to implement cell type 'ICESTORM_LC'\n";
/// assert!(glint::hw::parse::does_not_fit(log));
/// assert!(!glint::hw::parse::does_not_fit("ERROR: Failed to open JSON file\n"));
/// ```
pub fn does_not_fit(log: &str) -> bool {
    let over = utilisation(log)
        .map(|u| u.values().any(|r| r.used > r.total))
        .unwrap_or(false);
    let lower = log.to_ascii_lowercase();
    over || lower.contains("no bels remaining")
        || lower.contains("unable to place cell")
        || lower.contains("failed to place")
}

/// The last `ERROR:` line of a log (for error messages), if any.
pub fn last_error(log: &str) -> Option<&str> {
    log.lines()
        .rev()
        .find(|l| l.contains("ERROR:"))
        .map(|l| l.trim())
}

/// The latency (cycles) from the RTL's own documentation: the `LATENCY = …` line of the top
/// module's header comment, a sum of products whose factors are integers or parameter names
/// (`1 + PIPE_MUL + 4*PIPE_SQ + HAS_NL*PIPE_NL`), evaluated with `params` and, for a parameter
/// not given, its default from the module's own `parameter [integer] NAME = V` declaration.
///
/// ```
/// use std::collections::BTreeMap;
/// let rtl = "// LATENCY = 1 + PIPE_MUL + 4*PIPE_SQ + HAS_COEF*PIPE_COEF clock cycles from\n\
///            module m #(parameter integer PIPE_MUL = 1, parameter integer PIPE_SQ = 1,\n\
///            parameter integer PIPE_COEF = 1, parameter integer HAS_COEF = 0);\n";
/// let p: BTreeMap<String, String> =
///     [("HAS_COEF", "1"), ("PIPE_SQ", "4")].iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
/// assert_eq!(glint::hw::parse::latency(rtl, &p).unwrap(), 1 + 1 + 16 + 1);
/// assert!(glint::hw::parse::latency("// no such line\n", &p).is_err());
/// ```
pub fn latency(rtl: &str, params: &BTreeMap<String, String>) -> Result<u32, String> {
    let line = rtl
        .lines()
        .map(str::trim)
        .find_map(|l| {
            l.strip_prefix("//")
                .map(str::trim)?
                .strip_prefix("LATENCY =")
        })
        .ok_or("no '// LATENCY = …' line in the top module's header comment")?;
    // the expression: factors joined by `+` / `*`; it ends at the first factor not followed
    // by an operator (the prose after it)
    let mut expr = String::new();
    let mut rest = line.trim_start();
    loop {
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        if end == 0 {
            return Err(format!(
                "cannot read the latency expression '{}'",
                line.trim()
            ));
        }
        expr.push_str(&rest[..end]);
        rest = rest[end..].trim_start();
        match rest.chars().next() {
            Some(op @ ('+' | '*')) => {
                expr.push(op);
                rest = rest[1..].trim_start();
            }
            _ => break,
        }
    }
    let value = |name: &str| -> Result<u64, String> {
        if name.bytes().all(|b| b.is_ascii_digit()) {
            return name.parse().map_err(|_| format!("latency term '{name}'"));
        }
        params
            .get(name)
            .cloned()
            .or_else(|| parameter_default(rtl, name))
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| format!("latency term '{name}' is not a numeric parameter"))
    };
    let mut sum = 0u64;
    for term in expr.split('+') {
        let mut prod = 1u64;
        for factor in term.split('*') {
            if factor.is_empty() {
                return Err(format!(
                    "cannot read the latency expression '{}'",
                    line.trim()
                ));
            }
            prod = prod.saturating_mul(value(factor)?);
        }
        sum = sum.saturating_add(prod);
    }
    u32::try_from(sum).map_err(|_| format!("latency {sum} is out of range"))
}

/// The default of `parameter [integer] NAME = V` in Verilog source text (the integer `V`).
fn parameter_default(rtl: &str, name: &str) -> Option<String> {
    rtl.split("parameter").skip(1).find_map(|decl| {
        let decl = decl.trim_start();
        let decl = decl.strip_prefix("integer").unwrap_or(decl).trim_start();
        let rest = decl.strip_prefix(name)?;
        let rest = rest.trim_start().strip_prefix('=')?.trim_start();
        let v: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
        (!v.is_empty()).then_some(v)
    })
}
