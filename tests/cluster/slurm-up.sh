#!/usr/bin/env bash
# Start a single-node Slurm cluster (munged, slurmctld, slurmd) whose every file lives in DIR,
# and wait until its one node is idle. Must run as root. Stop it with slurm-down.sh DIR.
#
#   slurm-up.sh DIR CTLD_PORT SLURMD_PORT [WATCH_PID]
#
# DIR must exist and be empty. With WATCH_PID, a watchdog tears the cluster down when that
# process ends without doing so itself (a test killed by a signal runs no destructor).
# UP_TIMEOUT (seconds, default 120) bounds every wait. Client commands reach the cluster with
# SLURM_CONF=DIR/etc/slurm.conf. On failure: a message, the log tails, exit 1; whatever was
# started is left for slurm-down.sh.
#
# Pitfalls met on Slurm 22.05 / munge 0.5.15 (Debian 12):
# - munged refuses a socket whose every parent directory is not searchable by all
#   ("Socket is inaccessible: execute permissions for all required"): mktemp -d gives 0700.
# - slurmd names itself after the hostname unless given -N; the node line's NodeHostname and
#   NodeAddr are independent of that name.
# - slurmd logs "Domain socket directory ...: No such file or directory" and carries on
#   if SlurmdSpoolDir is missing; create it first.
# - The daemons fork and return before the forked child has written its pid file.
# - Harmless lines in the logs: "Could not open node state file" (fresh StateSaveLocation),
#   "xcpuinfo_hwloc_topo_load: failed", "mpi/pmix ... can not load PMIx library", and in
#   munged.log "Unauthorized credential for client UID=0 GID=0" (jobs run all the same).
# - Everything started in the background gets stdin/stdout/stderr redirected: a watchdog
#   holding the caller's stdout pipe keeps a reader that waits for EOF (Rust's
#   Command::output) waiting until the watchdog ends.
# - Where PID 1 is a minimal init, the daemons' exited parents stay zombies for a while.
set -euo pipefail
dir=$1
ctld_port=$2
slurmd_port=$3
watch_pid=${4:-}
timeout=${UP_TIMEOUT:-120}
here=$(cd "$(dirname "$0")" && pwd)
export PATH="$PATH:/usr/sbin:/sbin"

conf=$dir/etc/slurm.conf
fail() {
  echo "slurm-up: $*" >&2
  for f in "$dir"/log/*.log; do
    [ -f "$f" ] && { echo "--- tail of $f" >&2; tail -n 20 "$f" >&2; }
  done
  exit 1
}
# wait_for WHAT COMMAND...: poll COMMAND every 0.2 s until it succeeds, for at most $timeout s.
wait_for() {
  local what=$1 t0=$SECONDS
  shift
  until "$@" >/dev/null 2>&1; do
    ((SECONDS - t0 < timeout)) || fail "timed out after ${timeout}s waiting for $what"
    sleep 0.2
  done
}
alive() { kill -0 "$(cat "$1" 2>/dev/null)" 2>/dev/null; }

[ "$(id -u)" = 0 ] || fail "must run as root"
[ -z "$(ls -A "$dir")" ] || fail "$dir is not empty"
: >"$dir/.glint-slurm" # slurm-down.sh removes only a directory with this mark
chmod 0755 "$dir"
mkdir -p "$dir"/{etc,run,log,state,spool,munge}
: >"$dir/etc/plugstack.conf"

# munge: a fresh key; socket, pid, log and seed files in DIR, apart from any system munged.
mungekey --create --keyfile="$dir/etc/munge.key" 2>>"$dir/log/munged.log"
munged --socket="$dir/run/munge.sock" --key-file="$dir/etc/munge.key" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munged.seed" </dev/null >>"$dir/log/munged.log" 2>&1 ||
  fail "munged did not start"
wait_for "munged" munge --socket="$dir/run/munge.sock" --no-input
wait_for "munged's pid file" test -s "$dir/run/munged.pid"

# slurm.conf: the template with this run's directory, ports and the machine's CPUs/memory.
# `slurmd -C` prints "NodeName=HOST CPUs=... RealMemory=..." first; keep all but the name.
hw=$(slurmd -C | sed -n 1p | sed 's/^NodeName=[^ ]* //')
[[ $hw == *CPUs=* && $hw == *RealMemory=* ]] || fail "unexpected 'slurmd -C' output: $hw"
sed -e "s|@DIR@|$dir|g" -e "s|@CTLD_PORT@|$ctld_port|g" -e "s|@SLURMD_PORT@|$slurmd_port|g" \
  -e "s|@NODE_HW@|$hw|g" "$here/slurm.conf.in" >"$conf"

# The daemons fork into the background once initialised; they find the config by SLURM_CONF.
SLURM_CONF=$conf slurmctld </dev/null >>"$dir/log/slurmctld.log" 2>&1 || fail "slurmctld did not start"
wait_for "slurmctld to answer" env SLURM_CONF="$conf" scontrol ping
SLURM_CONF=$conf slurmd -N glintnode </dev/null >>"$dir/log/slurmd.log" 2>&1 || fail "slurmd did not start"
# The pid files are written by the forked daemons, a moment after their parents return.
wait_for "slurmctld's pid file" test -s "$dir/run/slurmctld.pid"
wait_for "slurmd's pid file" test -s "$dir/run/slurmd.pid"

if [ -n "$watch_pid" ]; then
  # Runs without SLURM_CONF in its environment, so that slurm-down.sh does not take it for
  # a job process of this cluster.
  setsid bash -c 'while kill -0 "$1" 2>/dev/null && [ -d "$2" ]; do sleep 1; done
                  [ -d "$2" ] && exec "$3/slurm-down.sh" "$2"' \
    watchdog "$watch_pid" "$dir" "$here" </dev/null >/dev/null 2>&1 &
  echo $! >"$dir/run/watchdog.pid"
fi

node_idle() {
  alive "$dir/run/slurmctld.pid" || fail "slurmctld exited"
  alive "$dir/run/slurmd.pid" || fail "slurmd exited"
  [ "$(SLURM_CONF=$conf sinfo -h -N -n glintnode -o %T)" = idle ]
}
t0=$SECONDS
until node_idle; do
  ((SECONDS - t0 < timeout)) || fail "timed out after ${timeout}s waiting for the node to be idle: $(SLURM_CONF=$conf sinfo -h -N -o '%N %T %E' 2>&1)"
  sleep 0.2
done
echo "slurm-up: cluster in $dir is up ($(slurmctld -V), node glintnode: $hw)"
