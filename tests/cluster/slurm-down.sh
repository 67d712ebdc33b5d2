#!/usr/bin/env bash
# Stop the cluster that slurm-up.sh started in DIR and remove DIR. Safe to run twice, on a
# half-started cluster, and on a directory slurm-up.sh never touched (it then only says so).
#
#   slurm-down.sh DIR
#
# It ends only processes of this cluster:
# - those whose environment holds this cluster's SLURM_CONF: slurmctld, slurmscriptd, slurmd,
#   slurmstepd and every job process (sbatch hands the submitter's environment on);
# - munged and the watchdog, by their pid files, each checked against its command line.
# The daemons get SIGTERM (SIGKILL if still there after 5 s); the job processes SIGKILL at
# once, since slurmstepd ignores SIGTERM. munged goes last, so that the slurm daemons can
# still authenticate while they shut down.
#
# Pitfalls: matching command lines that merely mention DIR also hits the shell or editor of
# whoever is looking at the logs; reading /proc/PID/environ once per process with a pipeline
# takes seconds on a busy machine, one grep over all of them takes milliseconds.
set -uo pipefail
# Run without SLURM_CONF: our own subshells would otherwise match the search below.
[ -n "${SLURM_CONF+set}" ] && exec env -u SLURM_CONF "$0" "$@"
dir=${1:?usage: slurm-down.sh DIR}
dir=${dir%/}
if [ ! -f "$dir/.glint-slurm" ]; then
  [ -e "$dir" ] && echo "slurm-down: $dir is not a cluster directory of slurm-up.sh; left alone" >&2
  exit 0
fi
conf=$dir/etc/slurm.conf

slurm_pids() {
  grep -lzxF "SLURM_CONF=$conf" /proc/[0-9]*/environ 2>/dev/null |
    sed 's|^/proc/\([0-9]*\)/environ$|\1|' | grep -vxF -e $$ -e "$PPID"
}
# pid_of NAME ARG: the PID in DIR/run/NAME.pid if that process has ARG among its arguments.
pid_of() {
  local pid
  pid=$(cat "$dir/run/$1.pid" 2>/dev/null) || return 0
  [ "$pid" != $$ ] && grep -qzxF -- "$2" "/proc/$pid/cmdline" 2>/dev/null && echo "$pid"
}
# is_daemon PID: PID is in one of the daemons' pid files.
is_daemon() {
  grep -qxF "$1" "$dir/run/slurmctld.pid" "$dir/run/slurmd.pid" "$dir/run/munged.pid" \
    "$dir/run/watchdog.pid" 2>/dev/null
}
# stop LIST_COMMAND...: end the listed processes: SIGTERM to a daemon, once; nothing to a
# daemon's child (slurmctld waits for its slurmscriptd and hangs if that is killed first);
# SIGKILL to any other; SIGKILL to all that are left after 5 s.
stop() {
  local pids p i stat termed=" "
  for ((i = 0; i < 25; i++)); do
    pids=$("$@")
    [ -z "$pids" ] && return
    for p in $pids; do
      stat=$(cat "/proc/$p/stat" 2>/dev/null) || continue
      stat=${stat##*) } # "PID (COMM) STATE PPID ...": COMM may hold spaces
      stat=${stat#* }
      if is_daemon "${stat%% *}"; then
        continue
      elif ! is_daemon "$p"; then
        kill -KILL "$p" 2>/dev/null
      elif [[ $termed != *" $p "* ]]; then
        kill -TERM "$p" 2>/dev/null
        termed+="$p "
      fi
    done
    sleep 0.2
  done
  echo "slurm-down: SIGKILL to $(echo $pids)" >&2
  # shellcheck disable=SC2086
  kill -KILL $pids 2>/dev/null
  sleep 0.2
}

stop slurm_pids
stop pid_of watchdog "$dir"
stop pid_of munged "--socket=$dir/run/munge.sock"
rm -rf "$dir"
