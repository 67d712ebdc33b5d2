"""cocotb test: drive hdl_ref's cs16_pipeline with a glint JSONL golden set and write the
DUT's results as JSONL (`{"lobe": ..., "out": ...}` per vector, in order) for `glint verify`.

Environment: GLINT_VECTORS (the set's NAME.jsonl), GLINT_RESULTS (the results file to write),
GLINT_IDLE (every how many cycles the input idles; 0: never). Unknown (X/Z) outputs are written
as "x", which glint verify counts as mismatches. The test itself does not compare: glint
verify does, against the manifest.
"""
import json
import os

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, RisingEdge


def value(sig):
    """The unsigned value of a signal, or "x" when any bit is X/Z."""
    try:
        return int(sig.value)
    except ValueError:
        return "x"


@cocotb.test()
async def run_vectors(dut):
    with open(os.environ["GLINT_VECTORS"]) as f:
        vectors = [json.loads(line) for line in f if line.strip()]
    idle = int(os.environ.get("GLINT_IDLE", "0"))
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    dut.rst.value = 1
    dut.in_valid.value = 0
    dut.x.value = 0
    dut.n.value = 16
    dut.nl.value = 0
    for _ in range(3):
        await RisingEdge(dut.clk)
    await FallingEdge(dut.clk)
    dut.rst.value = 0

    results = []
    sent = 0
    cycle = 0
    # inputs change and outputs are sampled at the falling edge, half a cycle away from the
    # rising edge that registers them
    while len(results) < len(vectors):
        if sent < len(vectors) and not (idle and cycle % idle == idle - 1):
            v = vectors[sent]
            dut.x.value = v["x"]
            dut.n.value = v["n"]
            dut.nl.value = v.get("nl", 0)
            dut.in_valid.value = 1
            sent += 1
        else:
            dut.in_valid.value = 0
        await FallingEdge(dut.clk)
        cycle += 1
        if value(dut.out_valid) == 1:
            results.append({"lobe": value(dut.lobe), "out": value(dut.out)})
        assert cycle < 4 * len(vectors) + 100, "the pipeline stopped answering"

    with open(os.environ["GLINT_RESULTS"], "w") as f:
        for r in results:
            f.write(json.dumps(r) + "\n")
