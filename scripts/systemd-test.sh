#!/usr/bin/env bash
# jointd.service under a real systemd as PID 1. The files `cmake --install` puts in the prefix (the
# install step of scripts/run.sh, here into a staging folder so the host is left alone) are bound
# over /usr/local of a container booted with systemd-nspawn --volatile=yes from the host's own
# /usr (with its /etc/alternatives and ld.so.cache, through which libraries such as LAPACK are
# found): a tmpfs root, nothing downloaded. In it, with the unit exactly as installed:
#   - systemd-sysusers makes the jointd user; `systemctl start jointd` reaches active (READY=1)
#     with its status text; the process runs as jointd with no capability;
#   - the unit's limits in /proc/PID/limits, and the RT thread's SCHED_FIFO priority and VmLck —
#     where this machine lets PID 1 raise the limits; where it cannot (no CAP_SYS_RESOURCE, as in
#     CI's container) those checks are skipped with that reason, and jointd's warning must name
#     the limit it found;
#   - the control socket's owner, group and mode, and its directory's; a member of the group reads
#     through it and is known by its own uid (no user namespace hides it);
#   - kill -9: restarted, ExecStopPost ran, the drives disarmed and the motion waits for an
#     operator; SIGSTOP: the watchdog kills and restarts it within WatchdogSec + RestartSec;
#   - a call the filter refuses (a drop-in that takes mlockall away) is logged naming the call and
#     the filter; `systemctl stop`: ramp, disarm, tables on disk, ExecStopPost;
#   - three failed starts (a broken config bound over the installed one) hit StartLimitBurst;
#   - `systemd-analyze security jointd` on the live unit at most 3.0; `journalctl -p warning`
#     shows warnings and worse only, and the JOINT= field.
# Then the same install under systemd as PID 1 of the qemu guest with Linux CAN that
# scripts/vcan-test.sh boots too (scripts/lib/qemu-guest.sh; its PID 1 holds every capability):
# the socketcan backend on vcan0 against the can_board_sim process, the start, the limits applied
# (RTPRIO 90, MEMLOCK unlimited), the RT thread SCHED_FIFO at its priority and VmLck, the socket;
# kill -9, judged from candump -L by tests/vcan/judge_candump.py (systemd_kill9): ExecStopPost's
# jointd-disarm disarmed every page before systemd restarted jointd, which then drove nothing
# until the operator's `jointctl arm` and `jointctl motion start`. Whatever happens the container
# and the guest are stopped and the staging folder removed; a failed check prints the unit's
# status and journal (the guest's console and journal).
#   Usage: scripts/systemd-test.sh [build dir]      (default: build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
# --guest SHARE BUILD: the checks under the qemu guest's systemd (run by the guest's test unit;
# SHARE is the host's folder for the results).
guest=
if [[ ${1:-} == --guest ]]; then guest=$2; shift 2; fi
build=${1:-build/release}
started=$SECONDS

[[ -n $guest ]] || command -v systemd-nspawn >/dev/null || { echo "systemd-test: no systemd-nspawn (package systemd-container)" >&2; exit 1; }
command -v nsenter >/dev/null || { echo "systemd-test: no nsenter (package util-linux)" >&2; exit 1; }
[[ -x $build/daemon/jointd ]] || { echo "systemd-test: $build/daemon/jointd not built" >&2; exit 1; }
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
[[ $prefix == /usr/* ]] ||
  { echo "systemd-test: the prefix $prefix is not under /usr, which the container shares" >&2; exit 1; }

work=$(mktemp -d /tmp/jointd-systemd-test.XXXXXX)
machine=jointd-test-$$
nspawn=
leader=
cursor=
[[ -z $guest ]] || leader=1  # the guest's own PID 1: fail() shows the unit's status and journal
stop_container() {
  if [[ -n $nspawn ]] && kill -0 "$nspawn" 2>/dev/null; then
    kill -TERM "$nspawn" 2>/dev/null  # nspawn shuts the container's systemd down in order
    for _ in $(seq 100); do kill -0 "$nspawn" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$nspawn" 2>/dev/null || true
    wait "$nspawn" 2>/dev/null || true
  fi
  leader=
}
cleanup() {
  stop_container
  if [[ -n $guest && -n ${boards:-} ]]; then
    echo quit >&3
    kill "$candump" 2>/dev/null
    wait "$boards" "$candump" 2>/dev/null
    cp /run/boards.log "$bus_log" "$guest/"
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# A command in the container (or the guest), with its environment rather than ours.
in_container() {
  if [[ -n $guest ]]; then
    env -i PATH=/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$@"
  else
    nsenter -t "$leader" -a -- env -i PATH=/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$@"
  fi
}
fail() {
  echo "systemd-test: FAILED: $*" >&2
  if [[ -n $leader ]]; then
    in_container systemctl status --no-pager -l jointd >&2 || true
    in_container journalctl --no-pager -n 120 -u jointd >&2 || true
    [[ -z $guest ]] || in_container journalctl --no-pager -b -n 200 >"$guest/journal.txt" || true
  else
    tail -40 "$work/nspawn.log" >&2 || true
  fi
  exit 1
}
pass() { echo "systemd-test: ok: $*"; }
skip() { echo "systemd-test: skipped: $*"; }
property() { in_container systemctl show -P "$1" jointd; }
# Up to $1 tenths of a second for the command after it to succeed.
wait_until() {
  local tries=$1
  shift
  for _ in $(seq "$tries"); do "$@" && return 0; sleep 0.1; done
  return 1
}
running_again() {
  [[ $(property ActiveState) == active && $(property MainPID) != "$1" && $(property MainPID) != 0 ]]
}
# The journal of the unit's current invocation.
invocation_log() {
  in_container journalctl --no-pager -o cat -u jointd _SYSTEMD_INVOCATION_ID="$(property InvocationID)"
}
# The unit's journal since `mark` was called.
mark() {
  cursor=$(in_container journalctl --no-pager -q -n 1 --show-cursor -o cat | sed -n 's/^-- cursor: //p')
}
log_since_mark() { in_container journalctl --no-pager -o cat -u jointd --after-cursor="$cursor"; }
stats_json() { in_container jointctl --json stats; }

# In the guest: the boards of the config on vcan0 (the can_board_sim process, as faults.sh runs
# it) and candump -L recording the bus from before jointd starts; the installed config with the
# backend on them (tests/vcan/jointd-vcan.yaml: socketcan on vcan0, the crouch starting by
# itself) bound over the installed one, and the generator run again for it.
guest_can_setup() {
  installed=$prefix
  state=$(systemctl is-system-running 2>&1) || true  # "starting": this script is a boot job
  [[ $(readlink /proc/1/exe) == */systemd ]] || fail "PID 1 is not systemd"
  pass "systemd $(systemctl --version | head -1 | cut -d' ' -f2) is PID 1 of the qemu guest ($state) after $(cut -d' ' -f1 /proc/uptime) s"
  { ip link add dev vcan0 type vcan && ip link set vcan0 up; } || fail "no vcan0"
  bus_log=/run/systemd_kill9.log
  chrt -f 50 candump -L -D -d -r 4194304 "vcan0,0:0,#FFFFFFFF" >"$bus_log" 2>/dev/null &
  candump=$!
  mkfifo /run/boards.ctl
  chrt -f 90 "$build/hal/can_board_sim/can_board_sim" --config "$guest/boards.yaml" \
    --interface vcan0 --idle-period 0.005 </run/boards.ctl >/run/boards.log 2>&1 &
  boards=$!
  exec 3>/run/boards.ctl
  wait_until 300 grep -q ready /run/boards.log || fail "the boards' process: $(cat /run/boards.log)"
  sed 's|\.\./\.\./config/||g' tests/vcan/jointd-vcan.yaml >/run/jointd-vcan.yaml
  mount --bind /run/jointd-vcan.yaml "$prefix/etc/jointd/jointd.yaml"
  systemctl daemon-reload
  [[ $(property BindsTo) == sys-subsystem-net-devices-vcan0.device ]] ||
    fail "jointd-generator did not bind the unit to vcan0's device: BindsTo=$(property BindsTo)"
  pass "boards on vcan0, candump recording; the unit bound to $(property BindsTo)"
}
# A marker frame on the bus for the judge (judge_candump.py's MARKS).
bus_mark() { cansend vcan0 "7F0#$1"; }
if [[ -z $guest ]]; then
  echo "== installing into $work/stage (cmake --install, as scripts/run.sh does)"
  DESTDIR=$work/stage cmake --install "$build" >/dev/null
  installed=$work/stage$prefix
  unit_file=$installed/lib/systemd/system/jointd.service
  [[ -f $unit_file ]] || fail "the install put no unit at $prefix/lib/systemd/system"

  echo "== booting systemd in container $machine (the host's /usr, $prefix from the install)"
  systemd-nspawn --quiet --directory=/ --volatile=yes --boot --register=no --keep-unit \
    --machine="$machine" --console=pipe --bind-ro="$work/stage$prefix:$prefix" \
    --bind-ro=/etc/alternatives --bind-ro=/etc/ld.so.cache \
    </dev/null >"$work/nspawn.log" 2>&1 &
  nspawn=$!
  container_init() {
    leader=$(cat /proc/"$nspawn"/task/*/children 2>/dev/null | awk '{print $1}')
    [[ -n $leader && $(cat /proc/"$leader"/comm 2>/dev/null) == systemd ]]
  }
  wait_until 300 container_init || { leader=; fail "systemd never came up in the container"; }
  booted() {
    state=$(timeout 120 nsenter -t "$leader" -a -- systemctl is-system-running --wait 2>&1) || true
    [[ $state == running || $state == degraded ]]
  }
  wait_until 300 booted || fail "the container's boot: $state"
  [[ $(in_container readlink /proc/1/exe) == */systemd ]] || fail "PID 1 is not systemd"
  pass "systemd $(in_container systemctl --version | head -1 | cut -d' ' -f2) is PID 1 ($state) after $((SECONDS - started)) s"
else
  guest_can_setup
fi

in_container systemd-sysusers
jointd_uid=$(in_container id -u jointd) || fail "systemd-sysusers made no jointd user"
in_container systemctl daemon-reload
[[ $(property LoadState) == loaded ]] || fail "jointd.service did not load"

echo "== systemctl start jointd"
in_container systemctl start jointd || fail "systemctl start jointd"
[[ $(property ActiveState)/$(property SubState) == active/running ]] || fail "not active/running"
status_text=$(property StatusText)
[[ $status_text == running\ *joints* || $status_text == cycle\ * ]] ||
  fail "status text '$status_text'"
pass "active (Type=notify: READY=1 came), status '$status_text'"
pid=$(property MainPID)
[[ $(in_container awk '/^Uid:/ {print $2}' /proc/"$pid"/status) == "$jointd_uid" ]] ||
  fail "jointd does not run as the jointd user"
[[ $(in_container awk '/^CapEff:/ {print $2}' /proc/"$pid"/status) == 0000000000000000 ]] ||
  fail "jointd holds capabilities"
pass "runs as jointd (uid $jointd_uid) with no capability"

echo "== real time: the unit's limits"
limits=$(in_container cat /proc/"$pid"/limits)
rtprio=$(awk '/^Max realtime priority/ {print $4 ":" $5}' <<<"$limits")
memlock=$(awk '/^Max locked memory/ {print $4 ":" $5}' <<<"$limits")
echo "   /proc/$pid/limits: RTPRIO $rtprio, MEMLOCK $memlock"
rt_priority=$(sed -nE 's/^ *rt_priority: *([0-9]+).*/\1/p' "$installed/etc/jointd/guroo-crouch.yaml")
if [[ $rtprio == 90:90 && $memlock == unlimited:unlimited ]]; then
  pass "LimitRTPRIO=90 and LimitMEMLOCK=infinity applied"
  rt_task=$(in_container sh -c "grep -l '^jointd-rt\$' /proc/$pid/task/*/comm" | cut -d/ -f5)
  [[ -n $rt_task ]] || fail "no jointd-rt thread"
  # /proc/PID/task/TID/stat: field 40 rt_priority, 41 policy (1: SCHED_FIFO).
  read -r priority policy < <(in_container awk '{print $(NF-12), $(NF-11)}' /proc/"$pid"/task/"$rt_task"/stat)
  [[ $policy == 1 && $priority == "$rt_priority" ]] ||
    fail "the RT thread has policy $policy priority $priority, not SCHED_FIFO $rt_priority"
  locked=$(in_container awk '/^VmLck:/ {print $2}' /proc/"$pid"/status)
  ((locked > 0)) || fail "no memory locked (VmLck $locked kB)"
  pass "the RT thread runs SCHED_FIFO $priority, VmLck $locked kB"
elif ! prlimit --rtprio=90:90 true 2>/dev/null; then
  skip "SCHED_FIFO and VmLck: this machine's PID 1 cannot raise RLIMIT_RTPRIO to 90 nor RLIMIT_MEMLOCK (prlimit --rtprio=90:90 fails even for root here: no CAP_SYS_RESOURCE); a PID 1 that holds it, as on the robot's PC, can"
  invocation_log | grep -q "RLIMIT_RTPRIO is ${rtprio%%:*}, the request needs $rt_priority: under systemd this is the unit's LimitRTPRIO= not applied" ||
    fail "jointd's warning does not name RLIMIT_RTPRIO as it found it"
  invocation_log | grep -q "RLIMIT_MEMLOCK is [0-9]* bytes, the request needs unlimited: under systemd this is the unit's LimitMEMLOCK=infinity not applied" ||
    fail "jointd's warning does not name RLIMIT_MEMLOCK as it found it"
  pass "jointd's warnings name the limits it found: $(invocation_log | grep -o 'RLIMIT_RTPRIO is [^:]*' | head -1)"
else
  fail "this machine can raise RLIMIT_RTPRIO, yet the unit's process has RTPRIO $rtprio, MEMLOCK $memlock"
fi

echo "== the control socket"
[[ $(in_container stat -c '%U:%G %a' /run/jointd/control.sock) == jointd:jointd\ 660 ]] ||
  fail "socket: $(in_container stat -c '%U:%G %a' /run/jointd/control.sock)"
[[ $(in_container stat -c '%U:%G %a' /run/jointd) == jointd:jointd\ 750 ]] ||
  fail "its directory: $(in_container stat -c '%U:%G %a' /run/jointd)"
stats_json >/dev/null || fail "jointctl stats through the socket"
pass "/run/jointd/control.sock jointd:jointd 0660 in a 0750 directory; jointctl answers"
# A member of the jointd group reads, may not change, and jointd knows it by its own uid.
in_container useradd --uid 1400 --user-group --groups jointd alice
as_alice() { in_container setpriv --reuid 1400 --regid 1400 --init-groups jointctl "$@"; }
as_alice stats >/dev/null || fail "a member of the jointd group cannot read"
refusal=$(as_alice set l_knee_pitch pi.kp 5 2>&1) && fail "a reader changed a parameter"
grep -q "uid 1400 may only read" <<<"$refusal" || fail "the peer is not known by its uid: $refusal"
pass "a member of group jointd (uid 1400) reads and is refused a change as uid 1400"

# What ExecStopPost's jointd-disarm logs: the simulation has no bus; on vcan0 every frame sent.
if [[ -z $guest ]]; then
  disarm_line="jointd-disarm: backend sim drives no CAN bus: nothing to disarm"
else
  disarm_line="jointd-disarm: ([0-9]+) of \\1 disarm frames sent to [0-9]+ boards on vcan0"
  # The crouch started by itself: armed command frames of board 0 on the bus.
  armed_on_the_bus() { grep -qE ' 100#[0-9A-F]{14}1[1357]$' "$bus_log"; }
  wait_until 600 armed_on_the_bus || fail "jointd never armed the boards"
  sleep 1
  bus_mark 01
fi
echo "== kill -9"
restarts=$(property NRestarts)
mark
in_container kill -KILL "$pid"
if [[ -n $guest ]]; then
  # ExecStopPost done, RestartSec (2 s) to go: whatever disarmed the boards so far was jointd-disarm.
  restart_pending() { [[ $(property SubState) == auto-restart ]]; }
  wait_until 300 restart_pending || fail "no auto-restart after kill -9"
  bus_mark 03
  # How the killed process ended, as systemd saw it: code 2 (CLD_KILLED), signal 9.
  ended=$(property ExecMainCode):$(property ExecMainStatus)
fi
wait_until 300 running_again "$pid" || fail "not restarted after kill -9"
[[ -z $guest ]] || bus_mark 06
(($(property NRestarts) == restarts + 1)) || fail "NRestarts did not count the restart"
log_since_mark | grep -qE "$disarm_line" ||
  fail "ExecStopPost's jointd-disarm did not run after the kill"
invocation_log | grep -q "the drives stay disarmed and the motion waits for an operator" ||
  fail "the restarted jointd does not wait for an operator"
stats=$(stats_json) || fail "jointctl stats after the restart"
python3 -c 'import json, sys; s = json.load(sys.stdin); sys.exit(0 if s["motion_waiting"] else 1)' \
  <<<"$stats" || fail "the motion is not waiting: $stats"
pass "restarted (pid $pid -> $(property MainPID)), jointd-disarm ran ($(log_since_mark | grep -oE "$disarm_line")), drives disarmed, the motion waits for an operator"

if [[ -n $guest ]]; then
  # The operator's start, as faults.sh's operator_starts: the judge sees disarmed exchanges until
  # `jointctl arm`, then the hold, then the crouch.
  [[ $ended == 2:9 ]] || fail "systemd saw jointd end with code:status $ended, not killed by SIGKILL"
  echo "jointd exit 137" >"$guest/systemd_kill9.exit"
  sleep 1.5
  bus_mark 04
  in_container jointctl arm >/dev/null || fail "jointctl arm"
  sleep 1
  bus_mark 05
  in_container jointctl motion start >/dev/null || fail "jointctl motion start"
  sleep 2
  in_container systemctl stop jointd
  echo "systemd-test: guest checks passed in $((SECONDS - started)) s" | tee "$guest/status"
  exit 0
fi

echo "== SIGSTOP: the watchdog"
pid=$(property MainPID)
watchdog_s=$(($(property WatchdogUSec | sed 's/s$//')))
restart_s=$(($(property RestartUSec | sed 's/s$//')))
mark
# When the process stopped, on the clock systemd's timestamps use (CLOCK_MONOTONIC): the
# journal's own time of a line logged just before.
in_container systemd-cat -t jointd-systemd-test echo "SIGSTOP to jointd"
in_container kill -STOP "$pid"
stopped_us=$(in_container journalctl --no-pager -t jointd-systemd-test -n 1 -o json |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["__MONOTONIC_TIMESTAMP"])')
wait_until 600 running_again "$pid" || fail "not restarted within 60 s of SIGSTOP"
# systemd's timestamps (CLOCK_MONOTONIC, µs) of its watchdog's timeout and of the unit's failure
# (the killed process gone, ExecStopPost done: RestartSec counts from there), from the journal;
# the new process's exec from the unit (its start-up to READY=1 is its own).
times=$(in_container journalctl --no-pager -u jointd -o json --after-cursor="$cursor" |
  python3 -c '
import json, sys
found = {}
for line in sys.stdin:
    entry = json.loads(line)
    for key, text in (("timeout", "Watchdog timeout"), ("exited", "Failed with result")):
        if key not in found and text in entry.get("MESSAGE", ""):
            found[key] = int(entry["__MONOTONIC_TIMESTAMP"])
print(found.get("timeout", ""), found.get("exited", ""))')
read -r timeout_us exited_us <<<"$times"
[[ -n $timeout_us && -n $exited_us ]] || fail "systemd logged no watchdog timeout and failure: '$times'"
started_us=$(property ExecMainStartTimestampMonotonic)
seconds() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", (b - a) / 1e6}'; }
to_timeout=$(seconds "$stopped_us" "$timeout_us")
to_restart=$(seconds "$exited_us" "$started_us")
took=$(seconds "$stopped_us" "$started_us")
# The timeout comes at most WatchdogSec after the last ping (before SIGSTOP), the new process
# RestartSec after the old one is gone; 0.3 s each for the journal's and systemd's own moments.
awk -v t="$to_timeout" -v limit="$watchdog_s" 'BEGIN {exit !(t <= limit + 0.3)}' ||
  fail "the watchdog fired $to_timeout s after SIGSTOP, more than WatchdogSec = $watchdog_s s"
awk -v t="$to_restart" -v limit="$restart_s" 'BEGIN {exit !(t <= limit + 0.3)}' ||
  fail "the new jointd started $to_restart s after the unit failed, more than RestartSec = $restart_s s"
pass "the watchdog fired $to_timeout s after SIGSTOP (WatchdogSec $watchdog_s s), SIGABRT, ExecStopPost, a new jointd $to_restart s after (RestartSec $restart_s s): $took s in all"
in_container systemctl reset-failed jointd  # the restarts so far count against StartLimitBurst

echo "== a call the filter refuses is named"
in_container mkdir -p /run/systemd/system/jointd.service.d
in_container sh -c 'printf "[Service]\nSystemCallFilter=~@memlock\n" >/run/systemd/system/jointd.service.d/refuse.conf'
in_container systemctl daemon-reload
in_container systemctl restart jointd || fail "restart with mlockall filtered"
invocation_log | grep -q "mlockall(MCL_CURRENT|MCL_FUTURE) refused: the unit's system call filter forbids it" ||
  fail "a refused mlockall is not logged as the filter's refusal"
pass "logged: $(invocation_log | grep -o 'mlockall.*the unit.s system call filter forbids it')"
in_container rm /run/systemd/system/jointd.service.d/refuse.conf
in_container systemctl daemon-reload
in_container systemctl restart jointd || fail "restart as shipped"
in_container systemctl reset-failed jointd

echo "== systemd-analyze security on the live unit"
report=$(in_container systemd-analyze security --no-pager jointd)
exposure=$(sed -nE 's/.*Overall exposure level for jointd.service: ([0-9.]+).*/\1/p' <<<"$report")
[[ -n $exposure ]] || fail "no exposure in: $report"
awk -v e="$exposure" 'BEGIN {exit !(e <= 3.0)}' || fail "exposure $exposure, more than 3.0"
pass "exposure $exposure"

echo "== the journal: priorities and fields"
# A parameter out of its range: refused, and logged naming the joint.
in_container jointctl set l_knee_pitch pi.kp -5 >/dev/null 2>&1 && fail "pi.kp -5 was accepted"
wait_until 50 sh -c "nsenter -t $leader -a -- journalctl --no-pager -u jointd JOINT=l_knee_pitch | grep -q l_knee_pitch" ||
  fail "no journal entry with JOINT=l_knee_pitch"
pass "JOINT= field: $(in_container journalctl --no-pager -o cat -u jointd JOINT=l_knee_pitch | tail -1)"
in_container journalctl --no-pager -u jointd -p warning -o json SYSLOG_IDENTIFIER=jointd >"$work/warnings.json"
in_container journalctl --no-pager -u jointd -o json SYSLOG_IDENTIFIER=jointd >"$work/all.json"
python3 - "$work/warnings.json" "$work/all.json" <<'PY' || fail "journalctl -p warning"
import json, sys
warnings = [json.loads(line) for line in open(sys.argv[1])]
every = [json.loads(line) for line in open(sys.argv[2])]
assert warnings, "no warning of jointd's in the journal"
assert all(int(e["PRIORITY"]) <= 4 for e in warnings), "-p warning showed a line above 4"
infos = [e for e in every if int(e["PRIORITY"]) == 6]
assert infos, "no info line of jointd's"
assert len(warnings) < len(every), "-p warning filtered nothing"
print(f"systemd-test: ok: journalctl -p warning: {len(warnings)} of jointd's {len(every)} lines, "
      f"every one PRIORITY <= 4; {len(infos)} info lines left out")
PY

echo "== systemctl stop"
tables=/var/lib/jointd
mark
in_container touch /run/before-stop
in_container systemctl stop jointd
[[ $(property ActiveState) == inactive && $(property Result) == success ]] ||
  fail "after stop: $(property ActiveState), result $(property Result)"
stop_log=$(log_since_mark)
for line in "stopping (commands ramp to zero)" "drives disarmed" \
  "jointd-disarm: backend sim drives no CAN bus: nothing to disarm"; do
  grep -qF "$line" <<<"$stop_log" || fail "stop: no '$line' in the journal"
done
saved=$(in_container find "$tables" -name '*.table' -newer /run/before-stop | wc -l)
((saved > 0)) || fail "no learned table saved under $tables"
pass "ramp, disarm, ExecStopPost, $saved learned tables saved under $tables ($(in_container ls "$tables" | tr '\n' ' '))"

echo "== StartLimitBurst: three failed starts"
in_container sh -c "printf 'daemon: {rt_priority: high}\n' >/run/broken.yaml &&
  mount --bind /run/broken.yaml $prefix/etc/jointd/jointd.yaml"
mark
in_container systemctl start jointd 2>/dev/null && fail "jointd started with a broken config"
# systemd 252 leaves Result=exit-code after the automatic restarts; its journal says why it stops.
start_limit_hit() { log_since_mark | grep -q "Start request repeated too quickly"; }
wait_until 300 start_limit_hit || fail "no start limit after $(log_since_mark | grep -c 'Main process exited') failed starts"
[[ $(property ActiveState) == failed ]] || fail "after the start limit: $(property ActiveState)"
burst=$(property StartLimitBurst)
starts=$(log_since_mark | grep -c "Main process exited, code=exited, status=2")
((starts == burst)) || fail "$starts failed starts before the start limit, not StartLimitBurst=$burst"
in_container umount "$prefix/etc/jointd/jointd.yaml"
in_container systemctl reset-failed jointd
pass "the start limit after $starts failed starts (StartLimitBurst=$burst), the unit failed"

pass "the container's checks in $((SECONDS - started)) s"
stop_container

# The same unit under the systemd of the qemu guest with Linux CAN (scripts/lib/qemu-guest.sh),
# whose PID 1 holds every capability: the RT limits applied, and kill -9 on a bus. Its root is a
# tmpfs over the host's /usr (9p, read-only), the install over $prefix, this tree at its path (the
# script and the boards' process) and $work/share for the results; /etc holds a machine-id
# (no first-boot questions), the libraries' alternatives and the test unit, which runs this
# script with --guest and powers the guest off.
echo "== the qemu guest: systemd as PID 1, the socketcan backend on vcan0"
guest_started=$SECONDS
source scripts/lib/qemu-guest.sh
guest_name=systemd-test
guest_require
root=$work/root
share=$work/share
modules="$guest_can_modules fs/netfs/netfs.ko fs/fscache/fscache.ko net/9p/9pnet.ko
  net/9p/9pnet_virtio.ko fs/9p/9p.ko"
# shellcheck disable=SC2086
guest_root $modules
mkdir -p "$root/newroot" "$share/etc/systemd/system/multi-user.target.wants"
guest_boards_configs "$share"
tr -d - </proc/sys/kernel/random/uuid >"$share/etc/machine-id"
cp -a /etc/alternatives /etc/ld.so.cache "$share/etc/"
cat >"$share/etc/systemd/system/jointd-guest-test.service" <<UNIT
[Unit]
Description=scripts/systemd-test.sh's checks under the guest's systemd
After=multi-user.target
[Service]
Type=oneshot
StandardOutput=journal+console
StandardError=journal+console
ExecStart=$PWD/scripts/systemd-test.sh --guest /share $build
ExecStopPost=/usr/bin/systemctl poweroff --no-block
UNIT
ln -s ../jointd-guest-test.service "$share/etc/systemd/system/multi-user.target.wants/"
nine_p="-t 9p -o trans=virtio,version=9p2000.L,msize=512000"
{
  echo '#!/bin/busybox sh'
  echo '/bin/busybox --install -s /bin'
  echo 'export PATH=/bin'
  echo 'mount -t proc proc /proc && mount -t sysfs sysfs /sys && mount -t devtmpfs devtmpfs /dev'
  # shellcheck disable=SC2086
  guest_insmod_line $modules
  echo 'mount -t tmpfs -o mode=0755 root /newroot'
  echo "mkdir -p /newroot/usr /newroot/share /newroot/etc /newroot$PWD"
  echo "mount $nine_p,cache=loose,ro usr /newroot/usr"
  echo "mount $nine_p,cache=loose,ro stage /newroot$prefix"
  echo "mount $nine_p,ro source /newroot$PWD"
  echo "mount $nine_p share /newroot/share"
  echo 'for link in bin sbin lib lib64; do ln -s usr/$link /newroot/$link; done'
  echo 'cp -a /newroot/share/etc/. /newroot/etc/'
  echo 'echo "GUEST: systemd from the host'"'"'s /usr, $(cut -d" " -f1 /proc/uptime) s after boot"'
  echo 'umount /proc /sys /dev'
  echo 'exec switch_root /newroot /lib/systemd/systemd'
} >"$root/init"
chmod +x "$root/init"
virtfs() { echo "local,path=$1,mount_tag=$2,security_model=none${3:+,$3}"; }
guest_console_filter='(GUEST:|systemd-test:)'
guest_boot "${SYSTEMD_GUEST_TIMEOUT:-480}" \
  "systemd.unit=multi-user.target systemd.firstboot=off systemd.mask=serial-getty@ttyS0.service" \
  -virtfs "$(virtfs /usr usr readonly=on)" -virtfs "$(virtfs "$installed" stage readonly=on)" \
  -virtfs "$(virtfs "$PWD" source readonly=on)" -virtfs "$(virtfs "$share" share)"
guest_failed() {
  echo "systemd-test: FAILED in the guest: $*" >&2
  tail -60 "$work/console.log" >&2
  [[ ! -f $share/journal.txt ]] || { echo "== the guest's journal" >&2; cat "$share/journal.txt" >&2; }
  exit 1
}
results=${SYSTEMD_GUEST_RESULTS:-$build/systemd-guest-results}
rm -rf "$results" && mkdir -p "$results"
cp "$share"/*.log "$share"/*.exit "$share"/*.txt "$work/console.log" "$results/" 2>/dev/null || true
[[ -f $share/status ]] || guest_failed "its checks did not pass"
echo "== kill -9 under the guest's systemd, judged from candump ($results/systemd_kill9.log)"
python3 tests/vcan/judge_candump.py "$results" tests/vcan/jointd-vcan.yaml systemd_kill9 ||
  guest_failed "the bus says the boards were not disarmed and held as they must be"
pass "the qemu guest's checks in $((SECONDS - guest_started)) s"
echo "systemd-test: passed in $((SECONDS - started)) s"
