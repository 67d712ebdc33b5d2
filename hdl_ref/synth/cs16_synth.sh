#!/usr/bin/env bash
# cs16_synth.sh TARGET OUTDIR [NAME=VALUE ...] [--seed N] [--freq MHZ]
#
# Synthesizes (and for FPGA targets places and routes) cs16_pipeline with the given
# parameters through `glint hw --param ...`: the flow (Yosys script, nextpnr command line,
# the cells counted, the log parsing) has one source, glint's src/hw/flow.rs, and this
# script only passes the parameters on. Writes into OUTDIR:
#   hw.json, hw.md                          the figures (see docs/hw.md for every field)
#   logs/cs16-TARGET/yosys.log, nextpnr.log the tools' logs
# TARGET: ice40-hx8k, ecp5-25k or generic (docs/hw.md, "glint hw").
# NAME=VALUE: cs16_pipeline parameters as plain decimals (the manifest's rtl.params pass
# unchanged; the testbench-only *_LSB and VEC_W are ignored; COEF_ROM is read from the path
# given, relative to the current directory). --seed (default 1) and --freq (the clock target,
# default iCE40 100 MHz, ECP5 150 MHz) go to nextpnr. No cache: every call runs the tools.
# The glint binary: $GLINT, else `glint` on PATH, else the crate's target/release/glint.
# Exit status: glint's: 0 when every tool ran (a design that does not fit is still 0, with
# "fits": false), 2 on bad arguments or when a tool failed (one line on stderr).
set -u
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

usage() {
    echo "usage: $(basename "$0") ice40-hx8k|ecp5-25k|generic OUTDIR [NAME=VALUE ...] [--seed N] [--freq MHZ]" >&2
    exit 2
}
[ $# -ge 2 ] || usage
TARGET="$1"; OUT="$2"; shift 2
ARGS=(hw --target "$TARGET" --name cs16 --no-cache --out "$OUT")
NPARAM=0
while [ $# -gt 0 ]; do
    case "$1" in
        --seed|--freq)
            [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; }
            ARGS+=("$1" "$2"); shift 2 ;;
        [A-Za-z_]*=*) ARGS+=(--param "$1"); NPARAM=$((NPARAM + 1)); shift ;;
        *) echo "error: unexpected argument '$1'" >&2; usage ;;
    esac
done
# glint needs at least one parameter to know it is not a config family (HAS_NL=0 is the
# RTL's own default, so the design is the same)
[ "$NPARAM" -gt 0 ] || ARGS+=(--param HAS_NL=0)

if [ -n "${GLINT:-}" ]; then
    :
elif command -v glint >/dev/null 2>&1; then
    GLINT=glint
else
    GLINT="$HERE/../../target/release/glint"
fi
exec "$GLINT" "${ARGS[@]}"
