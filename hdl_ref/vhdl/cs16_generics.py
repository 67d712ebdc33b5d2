#!/usr/bin/env python3
"""cs16_generics.py MANIFEST [COUNT] [NAME=VALUE ...]
   cs16_generics.py --dut MANIFEST [NAME=VALUE ...]

Prints the GHDL generics of tb_cs16 for a glint golden-vector set, one `-gNAME=VALUE` a line:

* every entry of the manifest's `rtl.params` (the pipeline's generics and the layout LSBs),
  with COEF_ROM resolved against the manifest's directory (made absolute);
* the layout from `fields` (X_W, N_W, NL_W, LOBE_W, OUT_W; NL_W=0 without an nl field) and
  `width` (VEC_W), checked against the LSBs in `rtl.params`;
* LATENCY (`rtl.latency`), VECTORS (the data file, absolute, its SHA-256 checked against the
  manifest's) and COUNT (the manifest's count unless given; at most that many).

NAME=VALUE arguments override or add generics after that (e.g. RND_SQ2=1, IDLE=0,
VECTORS=other.hex: a file other than the manifest's is neither hashed nor counted).
With --dut only the generics of cs16_pipeline are printed (rtl.params without the layout),
for synthesis; the vector file is not looked at.
Bad input: one line on stderr and exit status 2.
"""
import hashlib
import json
import os
import re
import sys

FIELDS = [("x", "X"), ("n", "N"), ("nl", "NL"), ("lobe", "LOBE"), ("out", "OUT")]


def fail(msg):
    print(f"cs16_generics: {msg}", file=sys.stderr)
    sys.exit(2)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        fail("usage: cs16_generics.py [--dut] MANIFEST [COUNT] [NAME=VALUE ...]")
    dut = argv[0] == "--dut"
    if dut:
        argv = argv[1:]
        if not argv:
            fail("usage: cs16_generics.py --dut MANIFEST [NAME=VALUE ...]")
    path, rest = argv[0], argv[1:]
    count = None
    if not dut and rest and re.fullmatch(r"[0-9]+", rest[0]):
        count = int(rest[0])
        rest = rest[1:]
    overrides = []
    for a in rest:
        m = re.fullmatch(r"([A-Za-z][A-Za-z0-9_]*)=(.*)", a)
        if not m:
            fail(f"argument '{a}' is neither COUNT (first, a number) nor NAME=VALUE")
        overrides.append((m.group(1).upper(), m.group(2)))

    try:
        with open(path, encoding="utf-8") as f:
            man = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"manifest {path}: {e}")
    base = os.path.dirname(os.path.abspath(path))

    def need(obj, key, where):
        if not isinstance(obj, dict) or key not in obj:
            fail(f"manifest {path}: no '{where}{key}'")
        return obj[key]

    if not dut and man.get("format") != "readmemh":
        fail(f"manifest {path}: format is {man.get('format')!r}, the testbench reads 'readmemh'")
    rtl = need(man, "rtl", "")
    params = need(rtl, "params", "rtl.")
    if not isinstance(params, dict):
        fail(f"manifest {path}: rtl.params is not an object")
    gen = {}
    for k, v in params.items():
        if not isinstance(v, (str, int)):
            fail(f"manifest {path}: rtl.params.{k} is not a string or number")
        gen[k.upper()] = str(v)
    if "COEF_ROM" in gen and gen.get("COEF_KIND") == "1":
        gen["COEF_ROM"] = os.path.join(base, gen["COEF_ROM"])

    if dut:
        for k in [k for k in gen if k.endswith("_LSB") or k == "VEC_W"]:
            del gen[k]
        emit(gen, overrides)
        return

    fields = {f["name"]: f for f in need(man, "fields", "")}
    for name, key in FIELDS:
        if name not in fields:
            if name == "nl":
                gen["NL_W"] = "0"
                continue
            fail(f"manifest {path}: no field '{name}'")
        lsb, width = str(fields[name]["lsb"]), str(fields[name]["width"])
        if gen.get(f"{key}_LSB", lsb) != lsb:
            fail(f"manifest {path}: field {name} has lsb {lsb}, rtl.params {key}_LSB is "
                 f"{gen[key + '_LSB']}")
        gen[f"{key}_LSB"] = lsb
        gen[f"{key}_W"] = width
    width = str(need(man, "width", ""))
    if gen.get("VEC_W", width) != width:
        fail(f"manifest {path}: width {width}, rtl.params VEC_W is {gen['VEC_W']}")
    gen["VEC_W"] = width
    gen["LATENCY"] = str(need(rtl, "latency", "rtl."))

    total = need(man, "count", "")
    data = need(man, "data", "")
    vectors = os.path.join(base, need(data, "file", "data."))
    own_file = not any(k == "VECTORS" for k, _ in overrides)
    if own_file:
        try:
            with open(vectors, "rb") as f:
                sha = hashlib.sha256(f.read()).hexdigest()
        except OSError as e:
            fail(f"vector file {vectors}: {e}")
        if sha != data.get("sha256"):
            fail(f"vector file {vectors}: SHA-256 {sha} is not the manifest's "
                 f"{data.get('sha256')} (the set is damaged or stale; regenerate it)")
        if count is not None and count > total:
            fail(f"COUNT {count} is more than the set's {total} vectors")
    if count is not None and count < 1:
        fail("COUNT must be at least 1")
    gen["VECTORS"] = vectors
    gen["COUNT"] = str(total if count is None else count)

    emit(gen, overrides)


def emit(gen, overrides):
    """Apply the NAME=VALUE overrides and print the generics."""
    for k, v in overrides:
        if k in ("VECTORS", "COEF_ROM"):
            v = os.path.abspath(v)
        gen[k] = v
    for k, v in gen.items():
        if "\n" in v:
            fail(f"generic {k}: a value may not contain a line break")
        print(f"-g{k}={v}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except (KeyError, TypeError, AttributeError) as e:
        fail(f"malformed manifest ({type(e).__name__}: {e})")
