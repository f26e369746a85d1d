#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on loopback, for CI and for trying
# scripts/slurm/ on one machine (Debian packages slurm-wlm and munge; run as root).
#   local-cluster.sh start DIR   writes DIR/slurm.conf and a munge key, starts munged,
#                                slurmctld and slurmd, waits until the node is idle
#   local-cluster.sh stop DIR    stops the daemons started from DIR (their pid files)
# Everything (config, key, sockets, state, spool, logs) lives in DIR; nothing under
# /etc or /run is touched. Clients need SLURM_CONF=DIR/slurm.conf. The ports are
# free ones picked at start, so a cluster of another checkout does not collide.
set -euo pipefail
usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
action="$1" dir="$2"

stop() {
  local d="$1" name pid
  for name in slurmd slurmctld munged; do
    [ -f "$d/$name.pid" ] || continue
    pid="$(cat "$d/$name.pid")"
    if kill "$pid" 2>/dev/null; then
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$d/$name.pid"
  done
}

free_port() {  # a TCP port nobody listens on, above $1
  local p="$1"
  while ss -Htln "sport = :$p" | grep -q . || [ "$p" = "${2:-}" ]; do p=$((p + 1)); done
  echo "$p"
}

case "$action" in
  stop) stop "$dir"; exit 0 ;;
  start) ;;
  *) usage ;;
esac

[ "$(id -u)" -eq 0 ] || { echo "local-cluster: needs root (SlurmUser=root)" >&2; exit 2; }
for c in munged mungekey slurmctld slurmd sinfo ss; do
  command -v "$c" >/dev/null || { echo "local-cluster: $c not found (Debian: munge, slurm-wlm, iproute2)" >&2; exit 2; }
done
mkdir -p "$dir"
dir="$(realpath "$dir")"
mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
chmod 700 "$dir/munge"
mungekey --create --keyfile "$dir/munge/munge.key" --force
chmod 600 "$dir/munge/munge.key"

# The node as slurmd sees it (CPUs, sockets, RealMemory), named localhost: a node
# configured with more than it has would be drained at registration.
hw="$(slurmd -C | head -1 | sed -E 's/^NodeName=[^ ]+ //')"
ctld_port="$(free_port $((20000 + $$ % 20000)))"
d_port="$(free_port $((ctld_port + 1)) "$ctld_port")"
cat > "$dir/slurm.conf" <<CONF
# Written by scripts/slurm/local-cluster.sh: a single-node cluster on loopback.
ClusterName=noctua-local
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.daemon.pid
SlurmdPidFile=$dir/slurmd.daemon.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
# No cgroups in containers or CI: track processes by parent pid, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"

# Failing half-way must not leave daemons behind.
trap 'stop "$dir"' ERR
munged --force --foreground --socket "$dir/munge/munge.socket" --key-file "$dir/munge/munge.key" \
  --pid-file "$dir/munge/munged.daemon.pid" --log-file "$dir/munged.log" --seed-file "$dir/munge/seed" \
  > "$dir/munged.out" 2>&1 &
echo $! > "$dir/munged.pid"
for _ in $(seq 50); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$dir/munge/munge.socket" ] || { echo "local-cluster: munged did not start ($dir/munged.log)" >&2; false; }
slurmctld -D -i > "$dir/slurmctld.out" 2>&1 &
echo $! > "$dir/slurmctld.pid"
slurmd -D -N localhost > "$dir/slurmd.out" 2>&1 &
echo $! > "$dir/slurmd.pid"
state=""
for _ in $(seq 120); do
  state="$(sinfo -h -N -n localhost -o %T 2>/dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.25
done
if [ "$state" != "idle" ]; then
  echo "local-cluster: node not idle after 30 s (state '$state'); logs in $dir" >&2
  tail -n 5 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  false
fi
echo "local-cluster: up; export SLURM_CONF=$dir/slurm.conf" >&2
