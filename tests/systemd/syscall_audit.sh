#!/usr/bin/env bash
# Every system call jointd and jointd-disarm make is one the unit's SystemCallFilter= allows:
# both traced with strace -f doing what the unit has them do — jointd in real time (SCHED_FIFO,
# mlockall, the loop's timer, the control socket created and asked for its stats, sd_notify with
# the watchdog, the journal) for a few seconds of the simulated crouch, then jointd-disarm on the
# simulation's config and on a socketcan one (this kernel has no AF_CAN: its socket() is traced,
# the calls after it in the qemu guest's runs). The allowed set is the unit's own filter lines
# expanded by systemd-analyze syscall-filter, plus the calls systemd always allows.
# The generator is traced too, though systemd runs generators outside any unit's sandbox.
#   syscall_audit.sh UNIT JOINTD JOINTD_DISARM JOINTCTL GENERATOR CONFIG_DIR
set -euo pipefail
unit=$1 jointd=$2 disarm=$3 jointctl=$4 generator=$5 config_dir=$(realpath "$6")
work=$(mktemp -d)
daemon=
cleanup() {
  [[ -z $daemon ]] || kill "$daemon" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "syscall_audit: $*"; exit 1; }
command -v strace >/dev/null || fail "strace missing (package strace)"

# The unit's filter: its SystemCallFilter= lines in order (an allow list, then ~ removals).
python3 - "$unit" >"$work/allowed" <<'PY'
import subprocess, sys
def expand(name, seen=None):
    if not name.startswith("@"):
        return {name}
    out = subprocess.run(["systemd-analyze", "syscall-filter", "--no-pager", name],
                         check=True, capture_output=True, text=True).stdout
    calls = set()
    for line in out.splitlines()[1:]:
        line = line.strip()
        if line and not line.startswith("#"):
            calls |= expand(line)
    return calls
allowed = None
for line in open(sys.argv[1]):
    if not line.startswith("SystemCallFilter="):
        continue
    value = line.split("=", 1)[1].strip()
    deny = value.startswith("~")
    names = set().union(*(expand(n) for n in value.lstrip("~").split()))
    if allowed is None:
        assert not deny, "the unit's filter is expected to be an allow list"
        allowed = names
    elif deny:
        allowed -= names
    else:
        allowed |= names
# Allowed whatever the filter says (systemd.exec(5), SystemCallFilter=).
allowed |= {"execve", "exit", "exit_group", "getrlimit", "rt_sigreturn", "sigreturn"}
print("\n".join(sorted(allowed)))
PY
(($(wc -l <"$work/allowed") > 100)) || fail "the unit's filter expanded to too few calls"

trace() { strace -f -qq -o "$work/trace.$1" "${@:2}"; }

# jointd as the unit runs it: real time, the simulation's config with a control socket and a state
# directory (as RuntimeDirectory= and StateDirectory= give it), sd_notify and its watchdog.
mkdir -p "$work/state"
python3 -c '
import socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM); s.bind(sys.argv[1])
end = time.time() + 60
while time.time() < end:
    s.settimeout(1)
    try: s.recv(4096)
    except socket.timeout: pass
' "$work/notify" &
listener=$!
for _ in $(seq 50); do [[ -S $work/notify ]] && break; sleep 0.1; done
NOTIFY_SOCKET=$work/notify WATCHDOG_USEC=2000000 JOURNAL_STREAM=0:0 \
  RUNTIME_DIRECTORY=$work STATE_DIRECTORY=$work/state \
  strace -f -qq -o "$work/trace.jointd" "$jointd" --config "$config_dir/jointd.yaml" --duration 6 \
  >"$work/jointd.log" 2>&1 &
daemon=$!
for _ in $(seq 300); do [[ -S $work/control.sock ]] && break; sleep 0.1; done
[[ -S $work/control.sock ]] || fail "jointd's control socket never appeared"
sleep 1
"$jointctl" --socket "$work/control.sock" stats >/dev/null || fail "jointctl stats failed"
wait "$daemon" || { tail -20 "$work/jointd.log"; fail "jointd under strace exited $?"; }
daemon=
kill "$listener" 2>/dev/null || true

trace disarm-sim "$disarm" --config "$config_dir/jointd.yaml" >/dev/null
printf 'include: %s/hal/guroo.yaml\nhal:\n  backend: socketcan\n  socketcan: {interface: can0}\n' \
  "$config_dir" >"$work/robot.yaml"
trace disarm-can "$disarm" --config "$work/robot.yaml" >/dev/null 2>&1 || true
JOINTD_DISARM=$disarm JOINTD_CONFIG=$work/robot.yaml trace generator "$generator" "$work/gen" \
  "$work/gen-early" "$work/gen-late"

status=0
for what in jointd disarm-sim disarm-can generator; do
  # "PID name(args) = ..." and "PID <... name resumed> ...": the call names.
  sed -nE 's/^[0-9]+ +(<\.\.\. )?([a-z0-9_]+)[( ].*/\2/p' "$work/trace.$what" | sort -u >"$work/calls.$what"
  refused=$(comm -23 "$work/calls.$what" "$work/allowed")
  if [[ -n $refused ]]; then
    echo "syscall_audit: $what calls what the unit's filter refuses: $(echo $refused)"
    status=1
  else
    echo "syscall_audit: $what: $(wc -l <"$work/calls.$what") distinct calls, every one allowed"
  fi
done
grep -q '^sched_setscheduler$' "$work/calls.jointd" || fail "jointd never asked for SCHED_FIFO"
grep -q '^mlockall$' "$work/calls.jointd" || fail "jointd never locked its memory"
grep -q '^socket$' "$work/calls.disarm-can" || fail "jointd-disarm never opened a CAN socket"
exit $status
