//! The `--params` files of a vector set drive the reference RTL: `rtl.dut` names exactly the
//! parameters `cs16_pipeline` declares (Verilog and VHDL), `rtl.tb` is the set's layout, the
//! cocotb module holds the same values, and each tool's file (Icarus flags, the Verilog
//! header, the VHDL generic map, the Verilator flag file) elaborates the RTL with them.
//!
//! The expected values come from the RTL sources and the manifest, never from glint's own
//! parameter writer.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> PathBuf {
    std::env::var_os("GLINT_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_glint")))
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn p(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The Verilog sources of `cs16_pipeline` (without the testbench).
const RTL_SRC: [&str; 8] = [
    "cs16_fit.v",
    "cs16_delay.v",
    "cs16_tree.v",
    "cs16_rpost.v",
    "cs16_square.v",
    "cs16_mulrnd.v",
    "cs16_cgen.v",
    "cs16_pipeline.v",
];

/// Whether `tool` runs; without it the test is skipped (a failure when `CI` is set).
fn have(tool: &str) -> bool {
    let ok = Command::new(tool)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok();
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "{tool} is missing and CI is set"
        );
        eprintln!("skipped: {tool} is not installed");
    }
    ok
}

/// The parameter names a module or entity declares, read from the RTL source.
fn declared(src: &str, pattern: &str) -> Vec<String> {
    src.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l.strip_prefix(pattern)?;
            let name: String = rest
                .trim_start()
                .trim_start_matches("integer ")
                .trim_start_matches("[127:0] ")
                .trim_start()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            (!name.is_empty()).then_some(name)
        })
        .collect()
}

/// `rtl.dut` holds exactly parameters that cs16_pipeline declares in Verilog and VHDL
/// (integers, but the ROM's path), `rtl.params` spells the same values, `rtl.tb` the layout.
fn check_manifest_rtl(m: &Value, hdl: &Path) {
    let rtl = &m["rtl"];
    let vdecl = declared(
        &std::fs::read_to_string(hdl.join("cs16_pipeline.v")).unwrap(),
        "parameter",
    );
    let hdecl: Vec<String> = std::fs::read_to_string(hdl.join("vhdl/cs16_pipeline.vhd"))
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().split_once(':').map(|(n, _)| n.trim().to_string()))
        .collect();
    let dut = rtl["dut"].as_object().unwrap();
    assert!(dut.len() >= 20, "{dut:?}");
    for (k, v) in dut {
        assert!(
            vdecl.contains(k) && hdecl.contains(k),
            "{k} is not a cs16_pipeline parameter"
        );
        assert_eq!(v.is_u64(), k != "COEF_ROM", "{k} = {v}");
        assert_eq!(
            rtl["params"][k].as_str().unwrap(),
            v.as_str().map_or(v.to_string(), String::from)
        );
    }
    assert_eq!(dut["COEF_ROM"], "mixed.coef.hex");
    assert!(rtl["coef_rom_note"]
        .as_str()
        .unwrap()
        .contains("relative to the manifest's directory"));
    for f in m["fields"].as_array().unwrap() {
        let key = f["name"].as_str().unwrap().to_uppercase();
        assert_eq!(rtl["tb"][format!("{key}_LSB")], f["lsb"], "{key}");
        assert_eq!(rtl["tb"][format!("{key}_W")], f["width"], "{key}");
    }
    assert_eq!(rtl["tb"]["VEC_W"], m["width"]);
}

/// The Python module for cocotb holds the manifest's values; PARAMETERS are what cocotb's
/// runner passes as -Ptop.K=V (Verilog literals).
fn check_cocotb_module(s: &Path, rtl: &Value) {
    let py = format!(
        "import json, runpy; d = runpy.run_path('{}'); print(json.dumps([d['DUT'], d['TB_PARAMETERS'], d['LAYOUT'], d['LATENCY'], d['PARAMETERS']]))",
        s.join("mixed.params.py").display()
    );
    let o = Command::new("python3")
        .arg("-c")
        .arg(&py)
        .output()
        .expect("python3");
    assert!(o.status.success(), "{:?}", text(&o));
    let got: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(got[0], rtl["dut"]);
    assert_eq!(got[2], rtl["tb"]);
    assert_eq!(got[3], rtl["latency"]);
    assert_eq!(got[4]["COEF_ROM"], "\"mixed.coef.hex\"");
    assert_eq!(got[4]["F_IN"], rtl["dut"]["F_IN"]);
    for (k, v) in rtl["params"].as_object().unwrap() {
        let g = &got[1][k];
        assert_eq!(
            g.as_str().map_or(g.to_string(), String::from),
            v.as_str().unwrap(),
            "{k}"
        );
    }
}

/// Build `files` with Icarus in `dir` (Verilog-2005, `-I hdl`, top module `top`, then the
/// `flags`) and run the result with `plusargs`: the simulation's stdout.
fn icarus(
    dir: &Path,
    hdl: &Path,
    top: &str,
    flags: &[&str],
    files: &[PathBuf],
    plusargs: &[&str],
) -> String {
    let vvp = format!("{top}.vvp");
    let o = Command::new("iverilog")
        .args(["-g2005", "-I", p(hdl), "-s", top, "-o", &vvp])
        .args(flags)
        .args(files)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    let o = Command::new("vvp")
        .args(["-n", &vvp])
        .args(plusargs)
        .current_dir(dir)
        .output()
        .unwrap();
    text(&o).0
}

/// tb_cs16 with the Icarus flag file runs the set (from its directory: COEF_ROM resolves).
fn icarus_runs_the_set(s: &Path, hdl: &Path, srcs: &[PathBuf]) {
    let args = std::fs::read_to_string(s.join("mixed.iverilog.args")).unwrap();
    let mut flags = vec!["-Ptb_cs16.MAX_COUNT=3000", "-Ptb_cs16.COUNT=3000"];
    flags.extend(args.lines());
    let files: Vec<PathBuf> = srcs
        .iter()
        .cloned()
        .chain([hdl.join("tb_cs16.v")])
        .collect();
    let so = icarus(
        s,
        hdl,
        "tb_cs16",
        &flags,
        &files,
        &["+vectors=mixed.hex", "+count=3000"],
    );
    assert!(so.lines().any(|l| l == "3000 passed, 0 failed"), "{so}");
}

/// The Verilog header instantiates cs16_pipeline with the set's values.
fn verilog_header_sets_the_parameters(s: &Path, hdl: &Path, srcs: &[PathBuf], m: &Value) {
    std::fs::write(
        s.join("wrap.v"),
        "`include \"mixed.params.vh\"\nmodule wrap;\n  cs16_pipeline #(`CS16_PARAMS) dut ();\n  initial $display(\"%0d %0d %0d %0d %0s %0d\", dut.F_IN, dut.C_FRAC, dut.COEF_KIND, dut.HAS_NL, dut.COEF_ROM, `CS16_TB_VEC_W);\nendmodule\n",
    )
    .unwrap();
    let files: Vec<PathBuf> = [PathBuf::from("wrap.v")]
        .into_iter()
        .chain(srcs.iter().cloned())
        .collect();
    let so = icarus(s, hdl, "wrap", &["-I", p(s)], &files, &[]);
    let dut = &m["rtl"]["dut"];
    let want = format!(
        "{} {} {} {} mixed.coef.hex {}",
        dut["F_IN"], dut["C_FRAC"], dut["COEF_KIND"], dut["HAS_NL"], m["width"]
    );
    assert!(so.lines().any(|l| l == want), "{so} / {want}");
}

/// The VHDL generic map elaborates cs16_pipeline (GHDL runs it, the ROM read from the set's
/// directory).
fn vhdl_generic_map_elaborates(s: &Path, hdl: &Path) {
    let gm = std::fs::read_to_string(s.join("mixed.generics.vhd")).unwrap();
    let w = format!(
        "library ieee;\nuse ieee.std_logic_1164.all;\nentity wrap is\nend entity;\narchitecture a of wrap is\nbegin\n  dut : entity work.cs16_pipeline\n{gm}\n    port map (clk => '0', rst => '1', in_valid => '0', x => (others => '0'),\n              n => (others => '0'), nl => (others => '0'), out_valid => open,\n              lobe => open, result => open);\nend architecture;\n"
    );
    std::fs::write(s.join("wrap.vhd"), w).unwrap();
    let vsrc: Vec<PathBuf> = std::fs::read_to_string(hdl.join("vhdl/rtl.f"))
        .unwrap()
        .lines()
        .map(|l| hdl.join("vhdl").join(l.trim()))
        .collect();
    let o = Command::new("ghdl")
        .args(["-a", "--std=08"])
        .args(&vsrc)
        .arg("wrap.vhd")
        .current_dir(s)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    let o = Command::new("ghdl")
        .args(["-r", "--std=08", "wrap", "--stop-time=20ns"])
        .current_dir(s)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
}

/// Verilator reads its flag file (lint of tb_cs16 with those parameters).
fn verilator_reads_its_flag_file(s: &Path, hdl: &Path, srcs: &[PathBuf]) {
    let o = Command::new("verilator")
        .args([
            "--lint-only",
            "-Wno-fatal",
            "-Wno-lint",
            "-Wno-style",
            "--timing",
        ])
        .arg(format!("-I{}", hdl.display()))
        .args(["-f", "mixed.verilator.f", "--top-module", "tb_cs16"])
        .args(srcs)
        .arg(hdl.join("tb_cs16.v"))
        .current_dir(s)
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
}

#[test]
fn parameter_files_drive_the_reference_rtl() {
    let t = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let hdl = root.join("hdl_ref");
    let s = t.path().join("s");
    let mixed = root.join("vectors/mixed.config.json");
    let o = Command::new(bin())
        .args([
            "vectors",
            "--config",
            p(&mixed),
            "--count",
            "3000",
            "--params",
        ])
        .args(["--out", p(&s)])
        .output()
        .expect("run glint");
    assert!(o.status.success(), "{:?}", text(&o));
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(s.join("mixed.json")).unwrap()).unwrap();
    check_manifest_rtl(&m, &hdl);
    check_cocotb_module(&s, &m["rtl"]);
    if !have("iverilog") {
        return;
    }
    let srcs: Vec<PathBuf> = RTL_SRC.iter().map(|f| hdl.join(f)).collect();
    icarus_runs_the_set(&s, &hdl, &srcs);
    verilog_header_sets_the_parameters(&s, &hdl, &srcs, &m);
    if have("ghdl") {
        vhdl_generic_map_elaborates(&s, &hdl);
    }
    if have("verilator") {
        verilator_reads_its_flag_file(&s, &hdl, &srcs);
    }
}
