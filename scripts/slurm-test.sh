#!/usr/bin/env bash
# jointd-tune on a cluster, for real: starts a single-node Slurm from Debian's slurm-wlm and munge
# (munged, slurmctld and slurmd on this machine, as root, no systemd) and a throwaway PostgreSQL
# (tools/tune/tests/pg_cluster.py: initdb and pg_ctl as the postgres user, a Unix socket in the
# temp folder), then runs a small study (tests/tune/slurm-study.yaml: 8 trials in 2 array tasks)
# with `jointd-tune submit --wait` on each storage, the journal file and PostgreSQL, cancelling
# one array task mid-trial (scancel) in each: the other task must run the dead task's trial again
# after its heartbeats stop, so that the study still ends with all 8 trials, each once. A daemon
# that fails prints its log; the daemons stop and the files go whatever happens.
#
#   scripts/slurm-test.sh [BUILD_DIR]      default: build/release
#
# Environment: STUDY (another spec, e.g. scripts/tune-benchmark.sh's), TRIALS (the trials it
# must finish, default 8), STORAGES (default "journal postgresql"), NO_KILL=1 (cancel no task),
# NO_PLOTS=1 (skip the plots), KEEP_STUDY=DIR (a copy of the last study's folder).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
build=$(realpath "${1:-build/release}")
jointd=$build/daemon/jointd
[[ -x $jointd ]] || { echo "slurm-test: no jointd at $jointd; build it first" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || { echo "slurm-test: slurmd must run as root" >&2; exit 1; }

tmp=$(mktemp -d /tmp/jointd-slurm.XXXXXX)
chmod 0755 "$tmp"
mkdir -p "$tmp/log"
pids=()
pg=$tmp/pg
cleanup() {
  local status=$? pid log
  if ((status != 0)); then  # every daemon's own words, before its folder goes
    for log in "$tmp"/log/* "$pg/postgres.log"; do
      [[ -f $log ]] && { echo "--- $log"; tail -n 30 "$log"; }
    done >&2
  fi
  [[ -d $pg/data ]] && /usr/bin/python3 "$repo/tools/tune/tests/pg_cluster.py" stop "$pg"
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
mkdir -p "$tmp/munge" "$tmp/spool" "$tmp/state"
chmod 0700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
munged --socket="$socket" --key-file="$tmp/munge/munge.key" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed" --force ||
  fail "munged exited $?"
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
slurmctld -f "$SLURM_CONF" -i || fail "slurmctld exited $?"
wait_for 20 test -s "$tmp/slurmctld.pid" || fail "slurmctld did not start"
pids+=("$(cat "$tmp/slurmctld.pid")")
slurmd -f "$SLURM_CONF" || fail "slurmd exited $?"
wait_for 20 test -s "$tmp/slurmd.pid" || fail "slurmd did not start"
pids+=("$(cat "$tmp/slurmd.pid")")
node_idle() { [[ $(sinfo -h -n "$host" -o %t) == idle ]]; }
wait_for 60 node_idle || fail "node $host not idle: $(sinfo -h -n "$host" -o '%t %E' 2>&1)"
echo "slurm-test: single-node Slurm up ($host, $cpus CPUs)"

# PostgreSQL: the cluster's study server, here a throwaway one on a socket in the temp folder.
pg_url=$(/usr/bin/python3 "$repo/tools/tune/tests/pg_cluster.py" start "$pg") ||
  fail "PostgreSQL did not start"
echo "slurm-test: PostgreSQL up ($pg_url)"

spec=${STUDY:-tests/tune/slurm-study.yaml}
trials=${TRIALS:-8}
plots=()
[[ -n ${NO_PLOTS:-} ]] && plots=(--no-plots)
tune=("$repo/tools/tune/jointd-tune")
where=(--jointd "$jointd" --plugin-dir "$build/plugins")

# One study on one storage: submit --wait, one task cancelled mid-trial, the results checked.
study_on() {
  local storage=$1 study=$tmp/study-$1 url killed=""
  url=journal:$study/journal.log
  [[ $storage == postgresql ]] && url=$pg_url
  local start=$EPOCHREALTIME
  local hold=$tmp/hold-$storage  # the real jointd, held at a trial's start on request
  HELD_JOINTD=$jointd HELD_JOINTD_HOLD=$hold "${tune[@]}" submit "$spec" --dir "$study" \
    --storage "$url" --wait --tasks 2 "${plots[@]}" --plugin-dir "$build/plugins" \
    --jointd "$repo/tools/tune/tests/held_jointd.py" >"$tmp/log/submit-$storage.log" 2>&1 &
  local submit=$!
  if [[ -z ${NO_KILL:-} ]]; then
    local found
    local held=("$repo/tools/tune/tests/mid_trial.py")
    found=$(/usr/bin/python3 "${held[@]}" hold "$spec" "$url" "$hold" 300) ||
      fail "$storage: no array task was held mid-trial"
    killed=${found##*Slurm task }
    scancel "$killed"
    local pid=${found##* pid }
    /usr/bin/python3 "${held[@]}" release "$hold" "${pid%%,*}" 60 ||
      fail "$storage: the cancelled task's worker (pid ${pid%%,*}) did not exit"
    echo "slurm-test: $storage: cancelled array task $killed (held in trial ${found%%$'\t'*})"
  fi
  wait "$submit" || { cat "$tmp/log/submit-$storage.log"; fail "$storage: the study is incomplete"; }
  cat "$tmp/log/submit-$storage.log"
  echo "slurm-test: $storage: submit --wait took $(awk -v a="$start" -v b="$EPOCHREALTIME" \
    'BEGIN { printf "%.1f", b - a }') s"
  "${tune[@]}" status "$spec" --dir "$study" --storage "$url" "${where[@]}" |
    tee "$tmp/log/status-$storage.log"
  # Every trial once, each a real run, the dead task's one re-run; a best config and the plots.
  /usr/bin/python3 - "$study" "$trials" "${plots[*]}" "$killed" "$tmp/log/status-$storage.log" \
    <<'CHECK' || fail "$storage: the study's results are wrong"
import csv, glob, os, sys, yaml
study, trials, no_plots, killed, status = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], open(sys.argv[5]).read()
rows = list(csv.DictReader(open(os.path.join(study, "trials.csv"))))
assert len(rows) == trials, f"{len(rows)} trials, not {trials}"
assert len({r["trial"] for r in rows}) == trials, [r["trial"] for r in rows]
assert all(r["state"] in ("COMPLETE", "PRUNED") for r in rows), [r["state"] for r in rows]
assert all(r["failed"] == "" for r in rows), [r["failed"] for r in rows]
assert all(float(r["crouch.wall_s"]) > 0 for r in rows)
for r in rows:
    assert os.path.exists(os.path.join(study, "trials", f"{int(r['trial']):05d}", "crouch", "report.json")), r["trial"]
reruns = [r for r in rows if r["retry_of"]]
if killed:
    assert len(reruns) == 1, f"re-runs: {[(r['trial'], r['retry_of']) for r in reruns]}"
    assert f"its worker died (no heartbeat for" in status and f"Slurm task {killed})" in status, status
    assert f"re-run as trial {reruns[0]['trial']}" in status, status
else:
    assert not reruns, reruns
    outs = glob.glob(os.path.join(study, "slurm", "task-*_*.out"))
    ran = [int(open(o).read().split(": ")[-1].split()[0]) for o in outs]
    assert sum(ran) == trials and len(ran) == 2, f"tasks ran {ran} trials"
best = yaml.safe_load(open(os.path.join(study, "best.yaml")))
assert 0.05 <= best["joints"]["settings"]["learning"]["fam"]["alpha"] <= 2.0, best
for name in ("summary.md",) + (() if no_plots else ("plots/history.png",)):
    assert os.path.exists(os.path.join(study, name)), name
feasible = [float(r["score"]) for r in rows if r["feasible"] == "True"]
print(f"slurm-test: {trials} trials in 2 tasks, each once, {len(reruns)} re-run, {len(feasible)} feasible, best {min(feasible, default=float('nan')):.3f} deg")
CHECK
  if [[ -n ${KEEP_STUDY:-} ]]; then cp -r "$study" "$KEEP_STUDY"; fi
}

for storage in ${STORAGES:-journal postgresql}; do
  study_on "$storage"
done
echo "slurm-test: ok"
