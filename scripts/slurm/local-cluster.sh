#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on loopback, for CI and for trying
# scripts/slurm/ on one machine (Debian packages slurm-wlm and munge; run as root).
#   local-cluster.sh start DIR [OWNER_PID]
#                                writes DIR/slurm.conf and a munge key, starts munged,
#                                slurmctld and slurmd, waits until the node is idle;
#                                with OWNER_PID, a watcher stops the cluster once that
#                                process is gone (even SIGKILLed, when no trap runs)
#   local-cluster.sh stop DIR    stops what was started from DIR (its pid files)
# Everything (config, key, sockets, state, spool, logs) lives in DIR; nothing under
# /etc or /run is touched. Clients need SLURM_CONF=DIR/slurm.conf. The ports are
# free ones picked at start, so a cluster of another checkout does not collide.
# The daemons run in one process group of their own (DIR/cluster.pgid), which stop
# ends as a whole; then the sessions of the job steps (slurmstepd and the tasks it
# runs, found by the cluster's SLURM_CONF in their environment). A pid or group from
# a file is only signalled while it is still the process that file names (a reused
# pid is left alone). Waits scale with NOCTUA_TEST_TIMEOUT_SCALE (default 1).
set -euo pipefail
usage() { echo "usage: $0 start DIR [OWNER_PID] | stop DIR" >&2; exit 2; }
[ $# -ge 2 ] || usage
action="$1" dir="$2"

scaled() { awk -v n="$1" -v s="${NOCTUA_TEST_TIMEOUT_SCALE:-1}" 'BEGIN { n *= s; printf "%d", n == int(n) ? n : int(n) + 1 }'; }

# Field N of /proc/PID/stat after the command name (which may hold spaces): 22 is
# the start time in ticks since boot (a pid and its start time name one process
# for good), 5 the process group.
stat_field() {
  local s n=$(($2 - 2))
  s="$(cat "/proc/$1/stat" 2>/dev/null)" || return 1
  s="${s##*) }"
  # shellcheck disable=SC2086
  set -- $s
  echo "${!n}"
}
start_time() { stat_field "$1" 22; }
pgrp_of() { stat_field "$1" 5; }
# Sessions of the job steps of the cluster in DIR: slurmstepd runs each step in
# a session of its own, outside the daemons' group, with the cluster's SLURM_CONF
# (inherited from slurmd) in its environment.
step_sessions() {
  local d="$1" p s
  for p in /proc/[0-9]*; do
    [ "$(cat "$p/comm" 2>/dev/null)" = slurmstepd ] || continue
    tr '\0' '\n' < "$p/environ" 2>/dev/null | grep -qxF "SLURM_CONF=$d/slurm.conf" || continue
    s="$(cat "$p/stat" 2>/dev/null)" || continue
    s="${s##*) }"
    # shellcheck disable=SC2086
    set -- $s
    echo "$4"
  done | sort -u
}
signal_session() {  # signal_session SIGNAL SID: every process of session SID
  local sig="$1" sid="$2" p s
  for p in /proc/[0-9]*; do
    s="$(cat "$p/stat" 2>/dev/null)" || continue
    s="${s##*) }"
    # shellcheck disable=SC2086
    set -- $s
    if [ "$4" = "$sid" ]; then kill "-$sig" "${p#/proc/}" 2>/dev/null || true; fi
  done
}

# PID is the process DIR/NAME.pid was written for: same start time (DIR/NAME.start).
is_ours() {
  local d="$1" name="$2" pid="$3"
  [ -f "$d/$name.start" ] && [ "$(start_time "$pid" || true)" = "$(cat "$d/$name.start")" ]
}
record() {  # record DIR NAME PID: pid file and start time
  echo "$3" > "$1/$2.pid"
  start_time "$3" > "$1/$2.start" || true
}

stop() {
  local d="$1" name pid pgid=""
  [ -f "$d/cluster.pgid" ] && pgid="$(cat "$d/cluster.pgid")"
  # The group is ours while one of its recorded daemons is alive in it; the caller's
  # own group (start failing half-way) is left to the per-daemon kills below.
  local group_alive=""
  for name in slurmd slurmctld munged; do
    [ -f "$d/$name.pid" ] || continue
    pid="$(cat "$d/$name.pid")"
    if [ -n "$pgid" ] && is_ours "$d" "$name" "$pid" && [ "$(pgrp_of "$pid" || true)" = "$pgid" ]; then
      group_alive=1
    fi
  done
  if [ -n "$group_alive" ] && [ "$pgid" != "$(pgrp_of $$)" ]; then
    kill -TERM -- "-$pgid" 2>/dev/null || true
    for _ in $(seq "$(scaled 50)"); do kill -0 -- "-$pgid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$pgid" 2>/dev/null || true
  fi
  for name in slurmd slurmctld munged watcher; do
    [ -f "$d/$name.pid" ] || continue
    pid="$(cat "$d/$name.pid")"
    if is_ours "$d" "$name" "$pid" && [ "$pid" != "$$" ] && kill "$pid" 2>/dev/null; then
      for _ in $(seq "$(scaled 50)"); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$d/$name.pid" "$d/$name.start"
  done
  rm -f "$d/cluster.pgid"
  # Job steps outlive slurmd: their sessions go last, once nothing starts new ones.
  local sid sessions
  sessions="$(step_sessions "$d")"
  if [ -n "$sessions" ]; then
    for sid in $sessions; do signal_session TERM "$sid"; done
    sleep 1
    for sid in $sessions; do signal_session KILL "$sid"; done
  fi
}

# The watcher (own session, so that stopping the group does not end it half-way):
# polls the owner and stops the cluster once the owner is gone.
watch() {
  local d="$1" owner="$2" owner_start="$3"
  while [ "$(start_time "$owner" || true)" = "$owner_start" ]; do sleep 1; done
  rm -f "$d/watcher.pid" "$d/watcher.start"
  stop "$d"
}

free_port() {  # a TCP port nobody listens on, above $1
  local p="$1"
  while ss -Htln "sport = :$p" | grep -q . || [ "$p" = "${2:-}" ]; do p=$((p + 1)); done
  echo "$p"
}

case "$action" in
  stop) stop "$dir"; exit 0 ;;
  watch) watch "$dir" "$3" "$4"; exit 0 ;;
  start) ;;
  *) usage ;;
esac
owner="${3:-}"
# The daemons started below inherit this script's process group: make it a new one.
if [ "$(pgrp_of $$)" != "$$" ]; then exec setsid -w bash "$0" "$@"; fi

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
echo $$ > "$dir/cluster.pgid"
if [ -n "$owner" ]; then
  owner_start="$(start_time "$owner")" || { echo "local-cluster: owner pid $owner is not running" >&2; false; }
  setsid bash "$0" watch "$dir" "$owner" "$owner_start" > /dev/null 2>&1 < /dev/null &
  record "$dir" watcher $!
fi
munged --force --foreground --socket "$dir/munge/munge.socket" --key-file "$dir/munge/munge.key" \
  --pid-file "$dir/munge/munged.daemon.pid" --log-file "$dir/munged.log" --seed-file "$dir/munge/seed" \
  > "$dir/munged.out" 2>&1 &
record "$dir" munged $!
for _ in $(seq "$(scaled 50)"); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$dir/munge/munge.socket" ] || { echo "local-cluster: munged did not start ($dir/munged.log)" >&2; false; }
slurmctld -D -i > "$dir/slurmctld.out" 2>&1 &
record "$dir" slurmctld $!
slurmd -D -N localhost > "$dir/slurmd.out" 2>&1 &
record "$dir" slurmd $!
state=""
for _ in $(seq "$(scaled 120)"); do
  state="$(sinfo -h -N -n localhost -o %T 2>/dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.25
done
if [ "$state" != "idle" ]; then
  echo "local-cluster: node not idle after $(scaled 30) s (state '$state'); logs in $dir" >&2
  tail -n 5 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  false
fi
echo "local-cluster: up; export SLURM_CONF=$dir/slurm.conf" >&2
