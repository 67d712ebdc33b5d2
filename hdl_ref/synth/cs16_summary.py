#!/usr/bin/env python3
"""cs16_summary.py -- summary.json of one cs16_synth.sh run, from the tool logs it kept.

Figures and the log lines they come from (see hdl_ref/README.md, "Synthesis"):
  stat.txt (Yosys `stat` of the top, flattened): lines "<spaces>CELLTYPE<spaces>COUNT";
      lut4 = SB_LUT4 / LUT4 (ECP5: TRELLIS_SLICE not yet packed, LUT4 cells), carry = SB_CARRY /
      CCU2C, dff = every SB_DFF* / TRELLIS_FF cell, dsp = MULT18X18D, bram = SB_RAM40_4K / DP16KD;
      generic: "Estimated number of transistors: N" (stat -tech cmos) and the $_..._ cells.
  nextpnr.log: "Info: Device utilisation:" block, lines "<CELLTYPE>: <used>/ <total> <pct>%"
      (ICESTORM_LC / TRELLIS_COMB = logic cells); the LAST line matching
      "Max frequency for clock '<name>': <F> MHz" is the post-route Fmax.
"""
import argparse
import json
import re
import sys
from pathlib import Path


def fail(msg):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(1)


def stat_cells(text):
    """Cell counts of the last `stat` block (the top module after flattening)."""
    blocks = text.split("Number of cells:")
    if len(blocks) < 2:
        fail("stat.txt has no 'Number of cells:' line")
    last = blocks[-1]
    cells = {}
    for line in last.splitlines()[1:]:
        m = re.match(r"^\s+(\S+)\s+(\d+)\s*$", line)
        if m:
            cells[m.group(1)] = int(m.group(2))
        elif line.strip() == "" and cells:
            break
    return cells


def latency(p):
    g = lambda k, d: int(p.get(k, d), 0)
    return (1 + g("PIPE_MUL", "1") + 4 * g("PIPE_SQ", "1")
            + (g("PIPE_NL", "1") if g("HAS_NL", "0") else 0)
            + (g("PIPE_COEF", "1") if g("HAS_COEF", "0") else 0))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--target", required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--freq", type=float, required=True)
    ap.add_argument("--yosys-version", default="")
    ap.add_argument("--pnr-version", default="")
    ap.add_argument("--pnr-rc", type=int, default=0)
    ap.add_argument("--yosys-seconds", type=float, default=0.0)
    ap.add_argument("--pnr-seconds", type=float, default=0.0)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args()
    d = Path(a.dir)
    params = dict(s.split("=", 1) for s in a.params)
    stat = (d / "stat.txt").read_text()
    cells = stat_cells(stat)
    s = {
        "target": a.target,
        "params": params,
        "latency_cycles": latency(params),
        "tools": {"yosys": a.yosys_version},
        "seconds": {"yosys": round(a.yosys_seconds, 1)},
    }
    count = lambda *names: sum(cells.get(n, 0) for n in names)
    if a.target == "generic":
        m = re.search(r"Estimated number of transistors:\s+(\d+)", stat)
        if not m:
            fail("stat.txt has no 'Estimated number of transistors:' line")
        tr = int(m.group(1))
        s.update({
            "transistors": tr,
            "nand2_equivalents": round(tr / 4),
            "dff": sum(v for k, v in cells.items() if k.startswith("$_DFF") or k.startswith("$_SDFF")),
            "cells": cells,
        })
    else:
        ice = a.target == "ice40-hx8k"
        s.update({
            "lut4": count("SB_LUT4") if ice else count("LUT4"),
            "carry": count("SB_CARRY") if ice else count("CCU2C"),
            "dff": sum(v for k, v in cells.items()
                       if (k.startswith("SB_DFF") if ice else k == "TRELLIS_FF")),
            "dsp": 0 if ice else count("MULT18X18D"),
            "bram": count("SB_RAM40_4K") if ice else count("DP16KD"),
            "seed": a.seed,
            "freq_target_mhz": a.freq,
        })
        s["tools"]["nextpnr"] = a.pnr_version
        s["seconds"]["nextpnr"] = round(a.pnr_seconds, 1)
        log = (d / "nextpnr.log").read_text() if (d / "nextpnr.log").exists() else ""
        lc_name = "ICESTORM_LC" if ice else "TRELLIS_COMB"
        util = {}
        for m in re.finditer(r"^Info:\s+(\w+):\s+(\d+)/\s*(\d+)\s+(\d+)%", log, re.M):
            util[m.group(1)] = {"used": int(m.group(2)), "total": int(m.group(3)),
                                "percent": int(m.group(4))}
        if lc_name not in util:
            fail(f"nextpnr.log has no '{lc_name}: used/ total pct%' utilisation line")
        s["utilisation"] = util
        s["logic_cells"] = util[lc_name]["used"]
        s["logic_cells_percent"] = util[lc_name]["percent"]
        over = any(u["used"] > u["total"] for u in util.values())
        fm = re.findall(r"Max frequency for clock '[^']*': ([0-9.]+) MHz", log)
        if a.pnr_rc != 0 and not over:
            fail(f"nextpnr failed (exit {a.pnr_rc}), see {d / 'nextpnr.log'}")
        s["fits"] = not over and a.pnr_rc == 0
        if s["fits"]:
            if not fm:
                fail("nextpnr.log has no 'Max frequency for clock' line")
            s["fmax_mhz"] = float(fm[-1])
        else:
            s["fmax_mhz"] = None
    (d / "summary.json").write_text(json.dumps(s, indent=2) + "\n")
    print(json.dumps(s, indent=2))


if __name__ == "__main__":
    main()
