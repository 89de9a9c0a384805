#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying `sail_sweep --executor slurm` and for
# the tests (docs/monte_carlo.md, "Slurm"). Debian 12 slurm-wlm 22.05 + munge, run as root,
# without systemd or cgroups.
#
#   bash scripts/local_slurm.sh start    # munged, slurmctld, slurmd; waits for the node to be idle
#   bash scripts/local_slurm.sh status   # exit 0 when the node accepts jobs
#   bash scripts/local_slurm.sh stop     # stops the daemons this script started
#
# It writes /etc/slurm/slurm.conf (marked as its own) and refuses to replace a slurm.conf it did
# not write. State: /run/sailsim-slurm (which daemons it started), logs in /var/log/slurm.
set -euo pipefail

STATE=/run/sailsim-slurm
CONF=/etc/slurm/slurm.conf
MARK="# written by sailsim scripts/local_slurm.sh"
HOST=$(hostname -s)

die() { echo "local_slurm: $*" >&2; exit 1; }

node_ready() {
  local s
  s=$(sinfo -h -n "$HOST" -o '%T' 2>/dev/null | head -1) || return 1
  case "$s" in idle*|mix*|alloc*|completing*) return 0 ;; *) return 1 ;; esac
}

pid_alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

start() {
  [ "$(id -u)" = 0 ] || die "must run as root (the daemons need it)"
  for b in munged munge unmunge slurmctld slurmd sinfo sbatch scontrol; do
    command -v "$b" > /dev/null || die "'$b' not found: apt-get install -y slurm-wlm munge"
  done
  mkdir -p "$STATE"

  # munge: key, folders, daemon.
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /etc/munge/munge.key /run/munge /var/lib/munge /var/log/munge
  chmod 0400 /etc/munge/munge.key
  if ! munge -n 2>/dev/null | unmunge > /dev/null 2>&1; then
    su -s /bin/sh munge -c /usr/sbin/munged
    touch "$STATE/munged"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge > /dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge > /dev/null || die "munged does not answer (see /var/log/munge)"
  fi

  # slurm.conf: one node with this machine's cores and memory, one default partition.
  if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; not replacing it"
  fi
  local cpus mem
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print int($2/1024)}' /proc/meminfo) * 9 / 10 ))
  mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
  cat > "$CONF.tmp" <<EOF
$MARK
ClusterName=sailsim
SlurmctldHost=$HOST
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=60
MinJobAge=300
NodeName=$HOST CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$CONF.tmp" "$CONF"

  if ! pid_alive /run/slurmctld.pid; then
    slurmctld && touch "$STATE/slurmctld"
  fi
  if ! pid_alive /run/slurmd.pid; then
    slurmd && touch "$STATE/slurmd"
  fi
  for _ in $(seq 60); do
    node_ready && break
    if sinfo -h -n "$HOST" -o '%T' 2>/dev/null | grep -qE 'down|drain'; then
      scontrol update nodename="$HOST" state=resume 2>/dev/null || true
    fi
    sleep 1
  done
  node_ready || die "node $HOST is not idle after 60 s: $(sinfo -h -N 2>&1 | head -3); see /var/log/slurm/"
  echo "local_slurm: cluster up, node $HOST ($cpus CPUs, ${mem} MB), partition 'local'"
}

stop_daemon() {  # name pidfile
  local name=$1 pidfile=$2
  if [ -f "$STATE/$name" ] && pid_alive "$pidfile"; then
    local pid
    pid=$(cat "$pidfile")
    kill "$pid"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" || true
  fi
  rm -f "$STATE/$name"
}

stop() {
  stop_daemon slurmd /run/slurmd.pid
  stop_daemon slurmctld /run/slurmctld.pid
  stop_daemon munged /run/munge/munged.pid
  echo "local_slurm: stopped the daemons this script had started"
}

status() {
  if node_ready; then
    sinfo
    exit 0
  fi
  echo "local_slurm: no usable local cluster (node $HOST not idle)" >&2
  sinfo 2>&1 | head -5 >&2 || true
  exit 1
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
