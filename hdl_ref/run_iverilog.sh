#!/usr/bin/env bash
# run_iverilog.sh VECTORS COUNT [NAME=VALUE ...] [+seed=S] [+idle=PCT]
# Compiles the reference RTL + tb_cs16.v with Icarus Verilog (-g2005) for the given
# parameters and runs it. Prints the testbench output (summary line last); exits 0 only if
# all COUNT vectors passed. Scratch files go to a fresh directory under ${TMPDIR:-/tmp}.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/cs16_common.sh"
cs16_parse_args "$@"

work="$(mktemp -d "${TMPDIR:-/tmp}/cs16_iverilog.XXXXXX")" || exit 2
trap 'rm -rf "$work"' EXIT

pargs=(-Ptb_cs16.MAX_COUNT="$CS16_COUNT" -Ptb_cs16.COUNT="$CS16_COUNT")
for p in "${CS16_PARAMS[@]}"; do pargs+=("-Ptb_cs16.$p"); done

src=(); for s in "${CS16_SOURCES[@]}"; do src+=("$CS16_HDL/$s"); done
if ! iverilog -g2005 -Wall -I "$CS16_HDL" -s tb_cs16 -o "$work/tb.vvp" "${pargs[@]}" "${src[@]}" \
        >"$work/build.log" 2>&1; then
    cat "$work/build.log" >&2
    echo "0 passed, 1 failed"
    echo "error: iverilog compilation failed" >&2
    exit 1
fi
vvp -n "$work/tb.vvp" +vectors="$CS16_VECTORS" +count="$CS16_COUNT" "${CS16_PLUSARGS[@]}" \
    >"$work/run.log" 2>&1
rc=$?
cs16_report "$work/run.log" "$rc"
