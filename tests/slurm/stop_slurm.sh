#!/usr/bin/env bash
# Stops the daemons that start_slurm.sh DIR started (by their pid files only,
# never by name), then removes nothing: DIR's logs stay for a post-mortem.
set -uo pipefail
dir=${1:?usage: stop_slurm.sh DIR}

stop() {  # pid_file: TERM, then KILL after 10 s
  local pid
  [[ -f $1 ]] || return 0
  pid=$(<"$1")
  kill -TERM "$pid" 2>/dev/null || return 0
  for _ in $(seq 1 50); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.2
  done
  kill -KILL "$pid" 2>/dev/null
}

if [[ -f $dir/slurm.conf ]]; then
  # Jobs still running under this cluster would outlive slurmd otherwise.
  SLURM_CONF=$dir/slurm.conf scancel --quiet --full -u root 2>/dev/null || true
  SLURM_CONF=$dir/slurm.conf scancel --quiet -u root 2>/dev/null || true
fi
stop "$dir/slurmd.daemon.pid"
stop "$dir/slurmctld.daemon.pid"
stop "$dir/munge/munged.pid"
exit 0
