#!/usr/bin/env bash
# A sharded sweep on a local single-node Slurm cluster, checked against the unsharded run.
#
#   scripts/slurm-local.sh [--shards N] [--whole DIR] OUT -- SWEEP-ARGS...
#
# Starts the cluster of tests/cluster/slurm-up.sh (munged, slurmctld, slurmd, every file in a
# fresh directory), writes the plan with `glint plan --shards N --engine slurm --out OUT/plan
# -- SWEEP-ARGS`, submits its array script, waits for every task, runs the plan's merge.sh
# (into OUT/plan/merged), tears the cluster down, runs the unsharded sweep into OUT/whole (or
# takes an earlier one given by --whole DIR) and compares: sweep-state.json byte for byte,
# report.json without its timing fields (ns_per_sample, elapsed_s, seconds) as text. Prints
# the times of each step; exit 0 only when the merge is the unsharded run bit for bit.
#
# Needs root, slurm-wlm, munge and jq. GLINT (default target/release/glint) is the binary the
# tasks run. OUT must not exist. The sweeps do not synthesize (GLINT_NO_HW=1). The array
# waits without a time limit (ARRAY_TIMEOUT seconds to set one); the cluster comes down on
# any exit, also on ^C. Example (the tests' cluster, a 32-bit slice):
#
#   scripts/slurm-local.sh --shards 16 /tmp/q32 -- --config q32 --exhaustive --n 1000..=1024
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
cluster_scripts=$root/tests/cluster
glint=${GLINT:-$root/target/release/glint}
shards=16
whole=
usage() {
  echo "usage: slurm-local.sh [--shards N] [--whole DIR] OUT -- SWEEP-ARGS..." >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case $1 in
  --shards) shards=${2:?}; shift 2 ;;
  --whole) whole=${2:?}; shift 2 ;;
  --) usage ;;
  -*) usage ;;
  *) break ;;
  esac
done
[ $# -ge 2 ] && [ "$2" = -- ] || usage
out=$1
shift 2
[ $# -gt 0 ] || usage
[ -e "$out" ] && { echo "slurm-local: $out exists (give a new directory)" >&2; exit 2; }
[ -x "$glint" ] || { echo "slurm-local: no glint binary at $glint (cargo build --release, or set GLINT)" >&2; exit 2; }
command -v jq >/dev/null || { echo "slurm-local: jq is needed for the comparison" >&2; exit 2; }
export GLINT_NO_HW=1 PATH="$PATH:/usr/sbin:/sbin"
# a run inside a Slurm job would hand its own variables to sbatch and the daemons
for v in $(env | sed -n 's/^\(SLURM_[^=]*\|SBATCH_[^=]*\)=.*/\1/p'); do unset "$v"; done

mkdir -p "$out"
out=$(cd "$out" && pwd)
t0=$SECONDS
step() { echo "slurm-local: $* ($((SECONDS - t0)) s)"; }

"$glint" plan --shards "$shards" --engine slurm --out "$out/plan" -- "$@"
step "plan written: $out/plan/sweep-array.sh"

cdir=$(mktemp -d /tmp/glint-slurm-XXXXXX)
trap '"$cluster_scripts/slurm-down.sh" "$cdir"' EXIT
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("0.0.0.0", 0)); print(s.getsockname()[1])'; }
"$cluster_scripts/slurm-up.sh" "$cdir" "$(free_port)" "$(free_port)" $$ </dev/null
export SLURM_CONF=$cdir/etc/slurm.conf
step "cluster up"

job=$(cd "$out/plan" && sbatch --parsable sweep-array.sh)
job=${job%%;*}
step "submitted array job $job ($shards tasks)"
# Poll `scontrol show job` (no accounting database, so no sacct) until every task has ended.
ended='^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED)$'
t_sub=$SECONDS
while :; do
  states=$(scontrol show job -o "$job" 2>/dev/null |
    sed -n 's/.*ArrayTaskId=\([0-9]*\) .*JobState=\([A-Z_]*\) .*ExitCode=\([0-9:]*\).*/\1 \2 \3/p')
  n=$(printf '%s\n' "$states" | grep -c . || true)
  running=$(printf '%s\n' "$states" | awk -v e="$ended" 'NF && $2 !~ e' | wc -l)
  [ "$n" = "$shards" ] && [ "$running" = 0 ] && break
  # reasons that never clear by waiting
  stuck=$(squeue -h -j "$job" -o %r 2>/dev/null | grep -m1 -E 'Partition(Time|Node)Limit|Invalid' || true)
  if [ -n "$stuck" ]; then
    echo "slurm-local: job $job cannot start: $stuck (see $out/plan/sweep-array.sh's #SBATCH lines)" >&2
    exit 1
  fi
  if [ -n "${ARRAY_TIMEOUT:-}" ] && ((SECONDS - t_sub > ARRAY_TIMEOUT)); then
    echo "slurm-local: job $job not finished after ${ARRAY_TIMEOUT}s" >&2
    exit 1
  fi
  sleep 1
done
bad=$(printf '%s\n' "$states" | awk '$2 != "COMPLETED" || $3 != "0:0"')
if [ -n "$bad" ]; then
  echo "slurm-local: tasks that failed (index, state, exit):" >&2
  echo "$bad" >&2
  exit 1
fi
step "array done ($((SECONDS - t_sub)) s for $shards tasks)"
"$cluster_scripts/slurm-down.sh" "$cdir"
trap - EXIT
unset SLURM_CONF

t_m=$SECONDS
bash "$out/plan/merge.sh" >/dev/null
step "merged into $out/plan/merged ($((SECONDS - t_m)) s)"

if [ -z "$whole" ]; then
  whole=$out/whole
  t_w=$SECONDS
  "$glint" sweep "$@" --out "$whole" --quiet --no-hw >/dev/null
  step "unsharded sweep in $whole ($((SECONDS - t_w)) s)"
fi

m=$out/plan/merged
cmp "$m/sweep-state.json" "$whole/sweep-state.json"
strip='walk(if type == "object" then del(.ns_per_sample, .elapsed_s, .seconds) else . end)'
if ! cmp <(jq -c "$strip" "$m/report.json") <(jq -c "$strip" "$whole/report.json"); then
  echo "slurm-local: merged report.json differs from the unsharded one (timing fields aside)" >&2
  exit 1
fi
step "the merged sweep is the unsharded one bit for bit (sweep-state.json, report.json)"
