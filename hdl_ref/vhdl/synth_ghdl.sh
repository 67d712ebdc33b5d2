#!/usr/bin/env bash
# synth_ghdl.sh MANIFEST OUT.v [NAME=VALUE ...]
#
# Synthesizes cs16_pipeline for a glint manifest's config with GHDL's synthesis
# (ghdl --synth, VHDL-2008) and writes the netlist as Verilog to OUT.v, for yosys or any other
# Verilog flow, e.g.  yosys -p "read_verilog OUT.v; synth -top cs16_pipeline; stat".
# The netlist's simulation-only assertion checks ($fatal) are removed. Exit status 0 on
# success, 1 if GHDL fails, 2 on usage errors.
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ $# -lt 2 ]; then
    echo "usage: $(basename "$0") MANIFEST OUT.v [NAME=VALUE ...]" >&2
    exit 2
fi
manifest="$1"; out="$2"; shift 2
if ! command -v ghdl >/dev/null 2>&1; then
    echo "error: ghdl not found (install it with: apt-get install ghdl)" >&2
    exit 2
fi
gen="$(python3 "$here/cs16_generics.py" --dut "$manifest" "$@")" || exit 2
mapfile -t generics <<<"$gen"

work="$(mktemp -d "${TMPDIR:-/tmp}/cs16_synth.XXXXXX")" || exit 2
trap 'rm -rf "$work"' EXIT
src=()
for s in $(cat "$here/rtl.f"); do src+=("$here/$s"); done
if ! ghdl -a --std=08 --workdir="$work" "${src[@]}" >"$work/log" 2>&1 ||
   ! ghdl --synth --std=08 --workdir="$work" "${generics[@]}" --out=verilog cs16_pipeline \
        >"$work/net.v" 2>>"$work/log"; then
    cat "$work/log" >&2
    echo "error: ghdl synthesis failed" >&2
    exit 1
fi
python3 - "$work/net.v" "$work/out.v" <<'PY' || exit 1
import re, sys
text = open(sys.argv[1]).read()
text = re.sub(r"\n\s*always @\*\n\s*if \([^\n]*\)\n\s*\$fatal\([^\n]*\);", "", text)
if "$fatal" in text:
    sys.exit("error: an assertion check of an unexpected form is left in the netlist")
open(sys.argv[2], "w").write(text)
PY
mv "$work/out.v" "$out"
