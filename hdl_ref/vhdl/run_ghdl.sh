#!/usr/bin/env bash
# run_ghdl.sh MANIFEST [COUNT] [NAME=VALUE ...]
#
# Runs a glint golden-vector set through the VHDL reference (tb_cs16 + cs16_pipeline) under
# GHDL (VHDL-2008): the generics come from the manifest (cs16_generics.py), NAME=VALUE
# overrides them (e.g. IDLE=0, SEED=5, RND_SQ2=1). Prints the testbench output, summary line
# "P passed, F failed" last, and exits 0 only if GHDL exited cleanly and all COUNT vectors
# passed (1 on failure, 2 on usage errors). Scratch files go to a fresh directory under
# ${TMPDIR:-/tmp} (removed afterwards).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

if [ $# -lt 1 ] || [ "$1" = -h ] || [ "$1" = --help ]; then
    echo "usage: $(basename "$0") MANIFEST [COUNT] [NAME=VALUE ...]" >&2
    exit 2
fi
if ! command -v ghdl >/dev/null 2>&1; then
    echo "error: ghdl not found (install it with: apt-get install ghdl)" >&2
    exit 2
fi
gen="$(python3 "$here/cs16_generics.py" "$@")" || exit 2
mapfile -t generics <<<"$gen"
count=""
for g in "${generics[@]}"; do
    case "$g" in -gCOUNT=*) count="${g#-gCOUNT=}" ;; esac
done

work="$(mktemp -d "${TMPDIR:-/tmp}/cs16_ghdl.XXXXXX")" || exit 2
trap 'rm -rf "$work"' EXIT
src=()
for s in $(cat "$here/rtl.f" "$here/tb.f"); do src+=("$here/$s"); done
if ! ghdl -a --std=08 --workdir="$work" "${src[@]}" >"$work/build.log" 2>&1; then
    cat "$work/build.log" >&2
    echo "0 passed, $count failed"
    echo "error: ghdl analysis failed" >&2
    exit 1
fi
ghdl -r --std=08 --workdir="$work" tb_cs16 "${generics[@]}" >"$work/run.log" 2>&1
rc=$?

summary_re='^[0-9]+ passed, [0-9]+ failed$'
summary="$(grep -E "$summary_re" "$work/run.log" | tail -n 1)"
grep -v -E "$summary_re" "$work/run.log"
if [ -z "$summary" ]; then
    echo "0 passed, $count failed"
    echo "error: no summary line from the testbench (ghdl exit status $rc)" >&2
    exit 1
fi
echo "$summary"
if [ "$rc" -ne 0 ] || [ "$summary" != "$count passed, 0 failed" ]; then
    exit 1
fi
exit 0
