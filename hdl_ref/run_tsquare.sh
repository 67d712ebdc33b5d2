#!/usr/bin/env bash
# run_tsquare.sh iverilog|verilator
# Builds and runs tb_tsquare.v (cs16_square against docs/datapath.md's definition of the
# truncated squarer, every operand of two sizes; see the file's header). Prints the
# testbench output, summary line last; exits 0 only if it reads "<n> passed, 0 failed".
# Scratch files go to a fresh directory under ${TMPDIR:-/tmp}.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/cs16_common.sh"
sim="${1:-}"
case "$sim" in iverilog|verilator) ;; *) echo "usage: $(basename "$0") iverilog|verilator" >&2; exit 2;; esac
work="$(mktemp -d "${TMPDIR:-/tmp}/cs16_tsquare.XXXXXX")" || exit 2
trap 'rm -rf "$work"' EXIT
src=("$CS16_HDL/tb_tsquare.v")
for s in cs16_fit.v cs16_delay.v cs16_tree.v cs16_rpost.v cs16_square.v; do src+=("$CS16_HDL/$s"); done
if [ "$sim" = iverilog ]; then
    iverilog -g2005 -Wall -I "$CS16_HDL" -s tb_tsquare -o "$work/tb.vvp" "${src[@]}" >"$work/build.log" 2>&1 \
        && run=(vvp -n "$work/tb.vvp")
else
    verilator --binary -Wall -I"$CS16_HDL" --top-module tb_tsquare -j "${CS16_VERILATOR_JOBS:-$(nproc)}" \
        -CFLAGS -O1 --Mdir "$work/obj" -o Vtb "${src[@]}" >"$work/build.log" 2>&1 \
        && run=("$work/obj/Vtb")
fi
if [ -z "${run+x}" ]; then
    cat "$work/build.log" >&2
    echo "0 passed, 1 failed"
    echo "error: $sim build failed" >&2
    exit 1
fi
"${run[@]}" >"$work/run.log" 2>&1
rc=$?
summary="$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$work/run.log" | tail -n 1)"
grep -v -E '^[0-9]+ passed, [0-9]+ failed$' "$work/run.log"
[ -n "$summary" ] || { echo "0 passed, 1 failed"; echo "error: no summary line (exit $rc)" >&2; exit 1; }
echo "$summary"
[ "$rc" -eq 0 ] && [[ "$summary" =~ ^[1-9][0-9]*\ passed,\ 0\ failed$ ]]
