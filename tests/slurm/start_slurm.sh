#!/usr/bin/env bash
# Starts a private single-node Slurm (munged, slurmctld, slurmd) on loopback,
# everything under one folder, so tests can submit real job arrays without
# touching /etc/slurm or /etc/munge. Usage:
#   start_slurm.sh DIR        (DIR is created; must be empty or absent)
# On success prints `export SLURM_CONF=DIR/slurm.conf` (also in DIR/env.sh)
# and exits 0 once `sinfo` reports the node idle. stop_slurm.sh DIR undoes it.
# Exit 3 means Slurm cannot start here (missing binaries or not root): callers
# skip; any other non-zero exit is a real failure, with the daemons' log tails.
set -euo pipefail

dir=${1:?usage: start_slurm.sh DIR}
for program in munged slurmctld slurmd sinfo sbatch python3; do
  if ! command -v "$program" >/dev/null; then
    echo "start_slurm: $program not found (Debian packages: slurm-wlm munge)" >&2
    exit 3
  fi
done
# SlurmUser=root keeps the daemons and the jobs under one user; slurmd must be
# root anyway to run jobs as the submitting user.
if [[ $(id -u) -ne 0 ]]; then
  echo "start_slurm: must run as root (slurmd launches jobs as their owner)" >&2
  exit 3
fi

mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
mkdir -p "$dir"/{munge,state,spool,log}
# munged wants its socket folder searchable by all (clients of any user
# connect) and writable by nobody else; the key itself is owner-read-only.
chmod 0755 "$dir" "$dir"/munge

dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$dir/munge/munge.key"
socket="$dir/munge/munge.socket"
munged --key-file="$dir/munge/munge.key" --socket="$socket" \
  --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munged.seed" --num-threads=2
# munged forks itself and writes its pid file before returning.

# Two ports nobody listens on, so a system Slurm (6817/6818) or a second test
# cluster does not collide with this one.
read -r ctld_port slurmd_port < <(python3 - <<'PY'
import socket
ports = []
sockets = []
for _ in range(2):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    sockets.append(s)
    ports.append(s.getsockname()[1])
print(*ports)
PY
)

# The node as slurmd sees it (CPUs, cores, memory), renamed localhost so the
# test does not depend on this machine's host name.
hardware=$(slurmd -C | head -n1 | sed -E 's/^NodeName=[^ ]+ //')

cat >"$dir/slurm.conf" <<CONF
ClusterName=sunlapse-test
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups: containers rarely delegate them, and a test cluster needs no
# resource fencing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
# Finished jobs stay visible to scontrol for 10 minutes: without slurmdbd,
# sacct has nothing, and that is how a finished task's state is read.
MinJobAge=600
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=localhost NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF="$dir/slurm.conf"
echo "export SLURM_CONF=$SLURM_CONF" >"$dir/env.sh"

# -D keeps them in the foreground so their pid is ours to stop; -c starts
# slurmctld from a clean state.
setsid slurmctld -D -c >"$dir/log/slurmctld.out" 2>&1 </dev/null &
echo $! >"$dir/slurmctld.daemon.pid"
setsid slurmd -D -N localhost >"$dir/log/slurmd.out" 2>&1 </dev/null &
echo $! >"$dir/slurmd.daemon.pid"

for _ in $(seq 1 60); do
  state=$(sinfo -h -N -n localhost -o '%t' 2>/dev/null || true)
  if [[ $state == idle ]]; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.5
done
echo "start_slurm: node never became idle (sinfo: '${state:-no answer}')" >&2
for log in "$dir"/log/*; do
  echo "--- $log" >&2
  tail -n 15 "$log" >&2
done
exit 1
