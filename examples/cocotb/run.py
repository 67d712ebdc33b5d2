#!/usr/bin/env python3
"""run.py MANIFEST RESULTS [--broken] [--build-dir DIR]

Builds hdl_ref's cs16_pipeline with Icarus through cocotb's runner, with the parameters of a
glint JSONL golden set (its manifest's rtl.dut; COEF_ROM resolved against the manifest's
directory), runs test_cs16.py over the set's vectors and writes the DUT's results to RESULTS
(JSONL). Check them with:  glint verify --golden MANIFEST --dut RESULTS

--broken builds a wrong DUT (the last squaring rounds half-up instead of the set's rounding,
or truncates if the set rounds half-up), so glint verify must find mismatches.
"""
import argparse
import json
import sys
from pathlib import Path

from cocotb_tools.runner import get_results, get_runner

HERE = Path(__file__).resolve().parent
HDL = HERE.parent.parent / "hdl_ref"
RTL = ["cs16_fit.v", "cs16_delay.v", "cs16_tree.v", "cs16_rpost.v", "cs16_square.v",
       "cs16_mulrnd.v", "cs16_cgen.v", "cs16_pipeline.v"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("manifest", type=Path)
    ap.add_argument("results", type=Path)
    ap.add_argument("--broken", action="store_true")
    ap.add_argument("--build-dir", type=Path, default=None)
    a = ap.parse_args()
    man = json.loads(a.manifest.read_text())
    if man["format"] != "jsonl":
        sys.exit(f"run.py: {a.manifest} is a {man['format']} set; generate it with --format jsonl")
    base = a.manifest.resolve().parent
    params = {}
    for k, v in man["rtl"]["dut"].items():
        if k == "COEF_ROM":
            v = f'"{base / v}"'
        elif isinstance(v, str) or k.startswith("COMP_SQ") or k in ("COEF_A", "COEF_B"):
            v = f"128'd{v}"
        params[k] = v
    if a.broken:
        params["RND_SQ4"] = 0 if params["RND_SQ4"] == 2 else 2
    build = (a.build_dir or (a.results.resolve().parent / "sim_build")).resolve()
    runner = get_runner("icarus")
    runner.build(
        sources=[HDL / f for f in RTL],
        includes=[HDL],
        hdl_toplevel="cs16_pipeline",
        parameters=params,
        build_dir=build,
        always=True,
    )
    xml = runner.test(
        hdl_toplevel="cs16_pipeline",
        test_module="test_cs16",
        test_dir=HERE,
        build_dir=build,
        # cocotb writes results.xml into test_dir by default: keep it in the build directory
        results_xml=str(build / "results.xml"),
        extra_env={
            "GLINT_VECTORS": str(base / man["data"]["file"]),
            "GLINT_RESULTS": str(a.results.resolve()),
            "GLINT_IDLE": "7",
        },
    )
    tests, failed = get_results(xml)
    if tests < 1 or failed:
        sys.exit(f"run.py: {failed} of {tests} cocotb tests failed")


if __name__ == "__main__":
    main()
