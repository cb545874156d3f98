#!/usr/bin/env bash
# A real one-node Slurm cluster for the tests, from Debian's slurm-wlm and munge, without
# systemd: munged, slurmctld and slurmd run from a folder of their own and are stopped by
# the pids in their pid files (never by name, so nothing else on the machine is touched).
#
#   tests/slurm/cluster.sh start DIR   # DIR must be empty or absent; prints SLURM_CONF=...
#   tests/slurm/cluster.sh stop DIR    # stops the daemons of DIR (DIR itself is left)
#
# `start` exits 0 once `sinfo` reports the node idle, 2 if Slurm or munge is not installed
# or not running as root (what the tests report as a skip), 1 if the daemons would not
# come up (their logs are printed). Ports are chosen free, so clusters can coexist.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 64
}
[ $# -eq 2 ] || usage
action=$1
T=$(realpath -m "$2")

stop() {
  local name pid
  # slurmd first (it runs the jobs), munged last (the others authenticate through it).
  for name in run/slurmd run/slurmctld munged; do
    [ -s "$T/$name.pid" ] || continue
    pid=$(cat "$T/$name.pid")
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -KILL "$pid" 2>/dev/null || true
  done
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

start() {
  local missing=""
  for tool in munged mungekey slurmctld slurmd sinfo sbatch squeue scontrol python3; do
    command -v "$tool" >/dev/null || missing="$missing $tool"
  done
  if [ -n "$missing" ]; then
    echo "cannot start a Slurm cluster: not installed:$missing (apt-get install slurm-wlm munge)" >&2
    exit 2
  fi
  if [ "$(id -u)" -ne 0 ]; then
    echo "cannot start a Slurm cluster: slurmd must run as root (uid is $(id -u))" >&2
    exit 2
  fi
  if [ -e "$T" ] && [ -n "$(ls -A "$T")" ]; then
    echo "$T is not empty" >&2
    exit 64
  fi
  mkdir -p "$T/state" "$T/spool" "$T/run"
  mungekey --create --keyfile "$T/munge.key" >/dev/null
  chmod 400 "$T/munge.key"
  munged --key-file="$T/munge.key" --socket="$T/munge.sock" --pid-file="$T/munged.pid" \
    --log-file="$T/munged.log" --seed-file="$T/munge.seed" -f
  local host ctld_port slurmd_port
  host=$(hostname -s)
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
  local cpus memory
  # At least four CPUs, more than a small machine has (config_overrides lets slurmd accept
  # that), so the four tasks of a 2 x 2 sweep write into their store at the same time.
  cpus=$(nproc)
  [ "$cpus" -ge 4 ] || cpus=4
  memory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
  cat >"$T/slurm.conf" <<CONF
# Written by tests/slurm/cluster.sh for a test cluster in $T.
ClusterName=chutetest
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$T/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
# A test job that is cancelled or hits its limit is killed 5 s after its SIGTERM.
KillWait=5
SlurmdParameters=config_overrides
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$T/slurm.conf
  if ! slurmctld -f "$SLURM_CONF" || ! slurmd -f "$SLURM_CONF"; then
    echo "slurmctld or slurmd would not start" >&2
    tail -n 20 "$T"/*.log >&2 || true
    stop
    exit 1
  fi
  for _ in $(seq 150); do
    if [ "$(sinfo -h -o %T 2>/dev/null)" = "idle" ]; then
      echo "SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.2
  done
  echo "the Slurm node did not become idle within 30 s; sinfo says: $(sinfo -h -o %T 2>&1)" >&2
  tail -n 20 "$T"/*.log >&2 || true
  stop
  exit 1
}

case $action in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
