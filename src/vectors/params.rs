//! Parameter files beside a set (`glint vectors --params`): the manifest's `rtl` as a
//! Verilog header, Icarus and Verilator command-line flag files, a VHDL generic map and a
//! Python module for cocotb's runner.

use super::Manifest;
use serde_json::Value;
use std::fmt::Write as _;

/// The `cs16_pipeline` parameters declared `[127:0]` (passed as 128-bit literals).
fn is_wide(k: &str) -> bool {
    matches!(k, "COEF_A" | "COEF_B") || k.starts_with("COMP_SQ")
}

/// A parameter value as Verilog text: `"file"`, `128'd5`, `8`.
fn verilog(k: &str, v: &str, text: bool) -> String {
    if text {
        format!("\"{v}\"")
    } else if is_wide(k) {
        format!("128'd{v}")
    } else {
        v.to_string()
    }
}

/// A `dut` value as (text, is a string parameter).
fn value(v: &Value) -> (String, bool) {
    match v {
        Value::String(s) => (s.clone(), s.parse::<u128>().is_err()),
        other => (other.to_string(), false),
    }
}

/// Whether a `tb_cs16` parameter of `rtl.params` is a string (only `COEF_ROM`).
fn is_text(k: &str) -> bool {
    k == "COEF_ROM"
}

/// The parameter files of a set: (file name, content), named `NAME.params.vh`,
/// `NAME.iverilog.args`, `NAME.verilator.f`, `NAME.generics.vhd`, `NAME.params.py`.
///
/// ```
/// use glint::{datapath::{Config, Pipeline}, vectors::{generate, param_files, Spec}};
/// let p = Pipeline::new(&Config::preset("q8").unwrap()).unwrap();
/// let m = generate(&p, &Spec { count: 3000, ..Spec::default() }, |_| Ok(())).unwrap();
/// let files = param_files(&m);
/// let vh = &files.iter().find(|f| f.0 == "q8.params.vh").unwrap().1;
/// assert!(vh.contains(".F_IN(8)") && vh.contains("`define CS16_TB_VEC_W 45"));
/// ```
pub fn param_files(m: &Manifest) -> Vec<(String, String)> {
    let name = &m.config.name;
    let rtl = &m.rtl;
    let head = |c: &str| {
        format!(
            "{c} The reference RTL's parameters of the glint vector set {name} (from its manifest's rtl;\n{c} written by glint vectors --params).\n"
        )
    };
    let note = |c: &str| {
        rtl.coef_rom_note
            .as_ref()
            .map_or(String::new(), |n| format!("{c} {n}\n"))
    };

    let mut vh = head("//") + &note("//");
    vh += "// cs16_pipeline #(`CS16_PARAMS) dut (...); the testbench layout as `CS16_TB_<KEY>.\n";
    let dut: Vec<String> = rtl
        .dut
        .iter()
        .map(|(k, v)| {
            let (t, text) = value(v);
            format!(".{k}({})", verilog(k, &t, text))
        })
        .collect();
    let _ = writeln!(vh, "`define CS16_PARAMS {}", dut.join(", "));
    for (k, v) in &rtl.tb {
        let _ = writeln!(vh, "`define CS16_TB_{k} {v}");
    }
    let _ = writeln!(vh, "`define CS16_LATENCY {}", rtl.latency);

    let mut iv = String::new();
    let mut vl = String::new();
    for (k, v) in &rtl.params {
        let lit = verilog(k, v, is_text(k));
        let _ = writeln!(iv, "-Ptb_cs16.{k}={lit}");
        // Verilator's -f reader drops bare quotes: a string keeps them escaped
        let _ = writeln!(vl, "-G{k}={}", lit.replace('"', "\\\""));
    }

    let mut vhd = head("--") + &note("--");
    vhd += "-- dut : entity work.cs16_pipeline\n";
    let gm: Vec<String> = rtl
        .dut
        .iter()
        .map(|(k, v)| {
            let (t, text) = value(v);
            // the VHDL reference takes the 128-bit constants as decimal strings
            if text || is_wide(k) {
                format!("        {k} => \"{t}\"")
            } else {
                format!("        {k} => {t}")
            }
        })
        .collect();
    let _ = writeln!(vhd, "    generic map (\n{}\n    )", gm.join(",\n"));

    let mut py = head("#") + &note("#");
    py += "# cocotb_tools.runner: runner.build(..., hdl_toplevel=\"cs16_pipeline\", parameters=PARAMETERS)\n";
    py += "# (Verilog literals: strings quoted, 128-bit values sized); DUT: the same values typed (rtl.dut);\n";
    py += "# TB_PARAMETERS: tb_cs16's (rtl.params); LAYOUT: the vector layout; LATENCY: the pipeline's cycles.\n";
    let dict = |items: Vec<(String, String)>| {
        let body: Vec<String> = items
            .into_iter()
            .map(|(k, v)| format!("    \"{k}\": {v},"))
            .collect();
        format!("{{\n{}\n}}\n", body.join("\n"))
    };
    let pyv = |t: String, text: bool| if text { format!("\"{t}\"") } else { t };
    let _ = write!(
        py,
        "DUT = {}",
        dict(
            rtl.dut
                .iter()
                .map(|(k, v)| {
                    let (t, text) = value(v);
                    (k.clone(), pyv(t, text))
                })
                .collect()
        )
    );
    // the runner passes str(value) as -Ptop.K=value: strings and 128-bit values as literals
    let _ = write!(
        py,
        "PARAMETERS = {}",
        dict(
            rtl.dut
                .iter()
                .map(|(k, v)| {
                    let (t, text) = value(v);
                    let lit = if text || is_wide(k) {
                        format!("'{}'", verilog(k, &t, text))
                    } else {
                        t
                    };
                    (k.clone(), lit)
                })
                .collect()
        )
    );
    let _ = write!(
        py,
        "TB_PARAMETERS = {}",
        dict(
            rtl.params
                .iter()
                .map(|(k, v)| (k.clone(), pyv(v.clone(), is_text(k))))
                .collect()
        )
    );
    let _ = write!(
        py,
        "LAYOUT = {}",
        dict(
            rtl.tb
                .iter()
                .map(|(k, v)| (k.clone(), v.to_string()))
                .collect()
        )
    );
    let _ = writeln!(py, "LATENCY = {}", rtl.latency);

    vec![
        (format!("{name}.params.vh"), vh),
        (format!("{name}.iverilog.args"), iv),
        (format!("{name}.verilator.f"), vl),
        (format!("{name}.generics.vhd"), vhd),
        (format!("{name}.params.py"), py),
    ]
}
