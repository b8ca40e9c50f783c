#!/usr/bin/env bash
# jointd-tune on a cluster, for real: starts a single-node Slurm from Debian's slurm-wlm and munge
# (munged, slurmctld and slurmd on this machine, as root, no systemd), submits a small study
# (tests/tune/slurm-study.yaml: 8 trials in 2 array tasks) with `jointd-tune submit --wait`,
# checks its results, and stops the daemons and removes its files whatever happens.
#
#   scripts/slurm-test.sh [BUILD_DIR]      default: build/release
#
# Environment: STUDY (another spec, e.g. for docs/tuning.md's throughput), TRIALS (the trials it
# must finish, default 8; each of the 2 tasks runs half), NO_PLOTS=1 (skip the plots).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
build=$(realpath "${1:-build/release}")
jointd=$build/daemon/jointd
[[ -x $jointd ]] || { echo "slurm-test: no jointd at $jointd; build it first" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || { echo "slurm-test: slurmd must run as root" >&2; exit 1; }

tmp=$(mktemp -d /tmp/jointd-slurm.XXXXXX)
chmod 0755 "$tmp"
pids=()
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "slurm-test: $*" >&2
  for log in "$tmp"/log/*; do echo "--- $log"; tail -n 20 "$log"; done >&2
  exit 1
}
# Waits until the command succeeds, for at most $1 seconds.
wait_for() {
  local seconds=$1
  shift
  for _ in $(seq $((seconds * 10))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.1; done
  return 1
}

# munge: its own key, socket and files (munged checks that nobody else may write them).
mkdir -p "$tmp/munge" "$tmp/log" "$tmp/spool" "$tmp/state"
chmod 0700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
munged --socket="$socket" --key-file="$tmp/munge/munge.key" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" --force
wait_for 10 test -s "$tmp/munge/munged.pid" || fail "munged did not start"
pids+=("$(cat "$tmp/munge/munged.pid")")
wait_for 10 munge --socket="$socket" -n || fail "munge cannot make a credential"

# Slurm: this host by its short name at 127.0.0.1 (no DNS needed), ports apart from any real
# Slurm, no cgroups, no accounting.
host=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=jointd-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool/slurmd-%n
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF" -i
wait_for 20 test -s "$tmp/slurmctld.pid" || fail "slurmctld did not start"
pids+=("$(cat "$tmp/slurmctld.pid")")
slurmd -f "$SLURM_CONF"
wait_for 20 test -s "$tmp/slurmd.pid" || fail "slurmd did not start"
pids+=("$(cat "$tmp/slurmd.pid")")
node_idle() { [[ $(sinfo -h -n "$host" -o %t) == idle ]]; }
wait_for 60 node_idle || fail "node $host not idle: $(sinfo -h -n "$host" -o '%t %E' 2>&1)"
echo "slurm-test: single-node Slurm up ($host, $cpus CPUs)"

spec=${STUDY:-tests/tune/slurm-study.yaml}
trials=${TRIALS:-8}
plots=()
[[ -n ${NO_PLOTS:-} ]] && plots=(--no-plots)
study=$tmp/study
start=$EPOCHREALTIME
"$repo/tools/tune/jointd-tune" submit "$spec" --dir "$study" --wait --tasks 2 "${plots[@]}" \
  --jointd "$jointd" --plugin-dir "$build/plugins" || fail "the study's job failed"
echo "slurm-test: submit --wait took $(awk -v a="$start" -v b="$EPOCHREALTIME" \
  'BEGIN { printf "%.1f", b - a }') s"
"$repo/tools/tune/jointd-tune" status "$spec" --dir "$study" \
  --jointd "$jointd" --plugin-dir "$build/plugins"

# The study's results: every trial from both tasks, each a real run, a best config and the plots.
/usr/bin/python3 - "$study" "$trials" "${plots[*]}" <<'CHECK' || fail "the study's results are wrong"
import csv, glob, os, sys, yaml
study, trials, no_plots = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rows = list(csv.DictReader(open(os.path.join(study, "trials.csv"))))
assert len(rows) == trials, f"{len(rows)} trials, not {trials}"
assert all(r["state"] in ("COMPLETE", "PRUNED") for r in rows), [r["state"] for r in rows]
assert all(r["failed"] == "" for r in rows), [r["failed"] for r in rows]
assert all(float(r["crouch.wall_s"]) > 0 for r in rows)
reports = glob.glob(os.path.join(study, "trials", "*", "crouch", "report.json"))
assert len(reports) == trials, f"{len(reports)} reports"
outs = glob.glob(os.path.join(study, "slurm", "task-*_*.out"))
ran = [int(open(o).read().split(": ")[-1].split()[0]) for o in outs]
assert sorted(ran) == [trials // 2, trials - trials // 2], f"tasks ran {ran} trials"
best = yaml.safe_load(open(os.path.join(study, "best.yaml")))
assert 0.05 <= best["joints"]["settings"]["learning"]["fam"]["alpha"] <= 2.0, best
for name in ("summary.md",) + (() if no_plots else ("plots/history.png",)):
    assert os.path.exists(os.path.join(study, name)), name
feasible = [float(r["score"]) for r in rows if r["feasible"] == "True"]
print(f"slurm-test: {trials} trials in 2 tasks, {len(feasible)} feasible, best {min(feasible, default=float('nan')):.3f} deg")
CHECK
echo "slurm-test: ok"
