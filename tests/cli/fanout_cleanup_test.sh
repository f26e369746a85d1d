#!/usr/bin/env bash
# fanout_test.sh killed part-way, once its Slurm cluster is up, leaves no daemon
# (munged, slurmctld, slurmd, the cluster's watcher) and no work directory:
#  1. SIGTERM (ctest's timeout, `timeout`): its trap cleans up, exit 143;
#     a batch job running on the cluster (slurmstepd and its task) goes too;
#  2. SIGKILL of its whole process tree (no trap runs): the watcher stops the cluster;
#  3. SIGKILL with the watcher killed first: the next run reaps the leftovers (by
#     the pid files of its registered work directory; `--reap-only` here).
# Usage: fanout_cleanup_test.sh TOOLS_DIR. Exit 77 (skipped) as fanout_test.sh.
set -euo pipefail
tools="$(realpath "${1:?usage: $0 TOOLS_DIR}")"
here="$(cd "$(dirname "$0")" && pwd)"
skip() { echo "SKIPPED fanout_cleanup_cli_test: $*" >&2; exit 77; }
fail() { echo "FAILED fanout_cleanup_cli_test: $*" >&2; [ -f "$log" ] && tail -n 20 "$log" >&2; exit 1; }
scaled() { awk -v n="$1" -v s="${NOCTUA_TEST_TIMEOUT_SCALE:-1}" 'BEGIN { n *= s; printf "%d", n == int(n) ? n : int(n) + 1 }'; }
[ "$(id -u)" -eq 0 ] || skip "needs root (the test cluster runs with SlurmUser=root)"
for c in parallel sbatch sinfo slurmctld slurmd munged mungekey jq ss awk setsid; do
  command -v "$c" >/dev/null || skip "$c not found (scripts/install-deps.sh installs parallel, slurm-wlm, munge)"
done

# Runs of fanout_test.sh register and make their work directories here, apart from other runs.
scratch="$(mktemp -d "${TMPDIR:-/tmp}/noctua-fanout-cleanup-XXXXXX")"
export TMPDIR="$scratch"
log="$scratch/run.log"
finish() {
  local status=$?
  bash "$here/fanout_test.sh" --reap-only "$tools" 2>/dev/null || true  # whatever a failed case left
  rm -rf "$scratch"
  exit "$status"
}
trap finish EXIT

# A pid still names a live process (zombies, which a container's init may never
# reap, are dead).
alive() { [ -e "/proc/$1" ] && [ "$(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null)" != Z ]; }

# Starts fanout_test.sh in its own process group and waits until its cluster is up;
# sets run (its pid), cl (its cluster directory) and daemons (their pids).
start_run() {
  set -m
  bash "$here/fanout_test.sh" "$tools" > "$log" 2>&1 &
  run=$!
  set +m
  cl=""
  for _ in $(seq "$(scaled 600)"); do
    cl="$(ls -d "$scratch"/noctua-fanout-*/cluster 2>/dev/null | head -n 1 || true)"
    [ -n "$cl" ] && grep -q "local-cluster: up" "$log" && break
    alive "$run" || fail "fanout_test.sh ended before its cluster was up"
    sleep 0.1
  done
  grep -q "local-cluster: up" "$log" || fail "the cluster of fanout_test.sh did not come up in $(scaled 60) s"
  daemons="$(cat "$cl/munged.pid" "$cl/slurmctld.pid" "$cl/slurmd.pid" "$cl/watcher.pid")"
  for p in $daemons; do alive "$p" || fail "daemon $p not running after start"; done
}

# A batch job running on the cluster (its task's pid appended to daemons): job
# steps run outside the daemons' process group and must go too.
start_job() {
  SLURM_CONF="$cl/slurm.conf" sbatch -o /dev/null --wrap "echo \$\$ > $cl/job.pid; exec sleep 300" > /dev/null
  for _ in $(seq "$(scaled 300)"); do [ -s "$cl/job.pid" ] && break; sleep 0.1; done
  [ -s "$cl/job.pid" ] || fail "the test job did not start in $(scaled 30) s"
  daemons="$daemons $(cat "$cl/job.pid")"
}

# Ends fanout_test.sh and every process of its tree, as ctest's timeout does, with SIGKILL.
kill_tree() {
  local body
  body="$(ps -o pid= --ppid "$run" | tr -d ' ' || true)"
  kill -KILL "$run"
  for b in $body; do kill -KILL -- "-$b" 2>/dev/null || kill -KILL "$b" 2>/dev/null || true; done
  wait "$run" 2>/dev/null || true
}

expect_gone() {  # expect_gone WHAT PIDS...
  local what="$1" p
  shift
  for p in "$@"; do
    for _ in $(seq "$(scaled 150)"); do alive "$p" || break; sleep 0.1; done
    alive "$p" && fail "$what: process $p ($(cat "/proc/$p/comm" 2>/dev/null)) still running"
  done
  true
}

echo "== 1. SIGTERM once the cluster is up and runs a job" >&2
start_run
start_job
work="$(dirname "$cl")"
kill -TERM "$run"
code=0
wait "$run" || code=$?
[ "$code" -eq 143 ] || fail "SIGTERM: fanout_test.sh exited $code, expected 143"
# shellcheck disable=SC2086
expect_gone "SIGTERM" $daemons
[ ! -e "$work" ] || fail "SIGTERM: $work was left behind"
[ -z "$(ls "$scratch/noctua-fanout-runs")" ] || fail "SIGTERM: the run is still registered"
echo "SIGTERM: no daemon left, work directory removed" >&2

echo "== 2. SIGKILL of the process tree: the watcher stops the cluster" >&2
start_run
work="$(dirname "$cl")"
kill_tree
# shellcheck disable=SC2086
expect_gone "SIGKILL" $daemons
bash "$here/fanout_test.sh" --reap-only "$tools"
[ ! -e "$work" ] || fail "SIGKILL: --reap-only left $work"
echo "SIGKILL: the watcher stopped every daemon; the next run removed the work directory" >&2

echo "== 3. SIGKILL with the watcher gone too: the next run stops the cluster and its job" >&2
start_run
start_job
work="$(dirname "$cl")"
kill -KILL "$(cat "$cl/watcher.pid")"
kill_tree
sleep 2
for p in $(cat "$cl/munged.pid" "$cl/slurmctld.pid" "$cl/slurmd.pid"); do
  alive "$p" || fail "SIGKILL without watcher: daemon $p ended by itself (nothing left to reap: the case tests nothing)"
done
bash "$here/fanout_test.sh" --reap-only "$tools"
# shellcheck disable=SC2086
expect_gone "reaping" $daemons
[ ! -e "$work" ] || fail "reaping: $work was left behind"
echo "fanout_cleanup_cli_test: SIGTERM, SIGKILL and a killed watcher leave no daemon behind" >&2
