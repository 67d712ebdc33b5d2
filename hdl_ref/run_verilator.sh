#!/usr/bin/env bash
# run_verilator.sh VECTORS COUNT [NAME=VALUE ...] [+seed=S] [+idle=PCT]
# Builds the reference RTL + tb_cs16.v with Verilator (>= 5, --binary, -Wall, warnings are
# errors) for the given parameters and runs it. Prints the testbench output (summary line
# last); exits 0 only if all COUNT vectors passed.
#
# Builds are cached: ${CS16_BUILD_DIR:-${TMPDIR:-/tmp}/cs16_verilator}/<hash>, the hash
# covering the sources, the parameters and the vector-memory depth (max(COUNT, lines of the
# vector file) rounded up to a power of two, at least 1024), so re-running a configuration with another vector file or
# count does not rebuild. CS16_VERILATOR_JOBS sets the C++ build parallelism (default: nproc).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/cs16_common.sh"
cs16_parse_args "$@"

# Vector-memory depth: Verilator aborts if $readmemh meets more words than the array holds,
# so the depth covers the whole file (a file may hold more vectors than COUNT), rounded up
# to a power of two (>= 1024) so that builds are shared.
need="$CS16_COUNT"
if [ -f "$CS16_VECTORS" ]; then
    lines="$(wc -l < "$CS16_VECTORS")"; lines=$((lines + 1))
    [ "$lines" -gt "$need" ] && need="$lines"
fi
depth=1024
while [ "$depth" -lt "$need" ]; do depth=$((depth * 2)); done

gargs=(-GMAX_COUNT="$depth" -GCOUNT="$CS16_COUNT")
for p in "${CS16_PARAMS[@]}"; do gargs+=("-G$p"); done

src=(); for s in "${CS16_SOURCES[@]}"; do src+=("$CS16_HDL/$s"); done
root="${CS16_BUILD_DIR:-${TMPDIR:-/tmp}/cs16_verilator}"
mkdir -p "$root" || exit 2
key="$( { verilator --version; printf '%s\n' "${gargs[@]}"; cat "${src[@]}" "$CS16_HDL/cs16_func.vh"; } | sha1sum | cut -c1-16)"
bin="$root/$key/Vtb_cs16"

if [ ! -x "$bin" ]; then
    tmp="$(mktemp -d "$root/build.XXXXXX")" || exit 2
    if ! verilator --binary -Wall -I"$CS16_HDL" --top-module tb_cs16 \
            -j "${CS16_VERILATOR_JOBS:-$(nproc)}" -CFLAGS -O1 \
            --Mdir "$tmp/obj" -o Vtb_cs16 "${gargs[@]}" "${src[@]}" >"$tmp/build.log" 2>&1; then
        cat "$tmp/build.log" >&2
        rm -rf "$tmp"
        echo "0 passed, 1 failed"
        echo "error: verilator build failed" >&2
        exit 1
    fi
    mkdir -p "$tmp/out" && mv "$tmp/obj/Vtb_cs16" "$tmp/out/Vtb_cs16" && rm -rf "$tmp/obj"
    # publish atomically; if a concurrent run won the race, use its build
    mv -T "$tmp/out" "$root/$key" 2>/dev/null || true
    rm -rf "$tmp"
fi

log="$(mktemp "${TMPDIR:-/tmp}/cs16_verilator_run.XXXXXX")" || exit 2
trap 'rm -f "$log"' EXIT
"$bin" +vectors="$CS16_VECTORS" +count="$CS16_COUNT" "${CS16_PLUSARGS[@]}" >"$log" 2>&1
rc=$?
cs16_report "$log" "$rc"
