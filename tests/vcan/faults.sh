#!/bin/sh
# Fault scenarios of the real jointd on vcan0, run in the qemu guest by scripts/vcan-test.sh: the
# daemon (socketcan backend, the crouch) against the can_board_sim process, with candump -L
# recording the bus to $RESULTS/<scenario>.log. The host judges the logs (judge_candump.py): what
# the boards were commanded and when, from the bus, not from jointd's own view.
#
# A scenario is a function scenario_<name>: start_run (or start_boards and start_jointd, for a
# jointd that does not arm by itself), then the fault or the operator's action, marked on the bus
# with `mark` (a frame of identifier 0x7F0, which no node of the protocol uses and jointd's filter
# drops), then end_run. Its judge is the function of the same name in judge_candump.py.
#   faults.sh RESULTS_DIR [scenario...]        (default: every scenario)
set -u
RESULTS=$1
shift
ROOT=${JOINTD_ROOT:-/jointd}
CONFIG=$ROOT/tests/vcan/jointd-vcan.yaml
# The robot's default start (motion.start on_request), and a state directory (kill -9 leaves its
# running marker); both with the control socket at $SOCKET.
OPERATOR_CONFIG=$ROOT/tests/vcan/jointd-vcan-operator.yaml
STATE_CONFIG=$ROOT/tests/vcan/jointd-vcan-state.yaml
# GuRoo's two foot sensor boards declared (and the control socket), and the boards' process with
# them, reading its mock plant's standing feet.
FEET_CONFIG=$ROOT/tests/vcan/jointd-vcan-feet.yaml
BOARDS_FEET_CONFIG=$ROOT/boards-feet.yaml
SOCKET=/tmp/jointd-vcan.sock
STATE_DIR=/tmp/jointd-vcan-state
BOARDS_CONFIG=$ROOT/boards.yaml
IF=vcan0
CANDUMP=
BOARDS=
JOINTD=
NAME=

# Marker codes the judge knows: 01 the fault begins, 02 it ends, 03 jointd-disarm ran, 04 the
# operator arms, 05 the operator starts the motion, 06 jointd starts (again).
mark() { cansend $IF "7F0#$1"; }

log_of() { echo "$RESULTS/$NAME.$1"; }

# candump -L appending to the scenario's log (every data frame and, #FFFFFFFF, every error frame;
# -D: on through the interface going down; -d: a line for frames it had to drop, which a 4 MB receive buffer and a real-time priority below
# jointd's and the boards' (above the flood's) avoid);
# a moment to open its socket before frames matter.
record_bus() {
  chrt -f 50 candump -L -D -d -r 4194304 "$IF,0:0,#FFFFFFFF" >>"$RESULTS/$NAME.log" 2>/dev/null &
  CANDUMP=$!
  sleep 0.3
}

# Until the command after TRIES and WHY succeeds (tried every 0.1 s, at most TRIES times) while
# jointd lives; else says WHY with the end of jointd's log.
wait_for() {
  tries=$1 why=$2
  shift 2
  for _ in $(seq 1 "$tries"); do
    "$@" && return 0
    kill -0 "$JOINTD" 2>/dev/null || break
    sleep 0.1
  done
  echo "VCAN-FAULT: $NAME: $why"; tail -5 "$(log_of jointd)"
  return 1
}

# An armed command frame of board 0 (flags nibble with ARM) in the log: the crouch runs.
armed_on_the_bus() { grep -qE ' 100#[0-9A-F]{14}1[1357]$' "$RESULTS/$NAME.log"; }
wait_armed() { wait_for 600 "jointd never armed" armed_on_the_bus; }

# The bus recorded and the boards up (of the boards' config $2, default $BOARDS_CONFIG), jointd
# not yet.
start_boards() {
  NAME=$1
  : >"$RESULTS/$NAME.log"
  record_bus
  rm -f "/tmp/$NAME.ctl" && mkfifo "/tmp/$NAME.ctl"
  # The boards are hardware of their own on the robot: here they answer at a real-time priority
  # above jointd's, so the emulated machine's one CPU does not make them late.
  chrt -f 90 "$ROOT/bin/can_board_sim" --config "${2:-$BOARDS_CONFIG}" --interface $IF \
    --idle-period 0.005 <"/tmp/$NAME.ctl" >"$(log_of boards)" 2>&1 &
  BOARDS=$!
  exec 3>"/tmp/$NAME.ctl"  # the boards' control line stays open until end_run
  for _ in $(seq 1 300); do grep -q ready "$(log_of boards)" && break; sleep 0.1; done
}

start_jointd() {
  "$ROOT/bin/jointd" --config "${1:-$CONFIG}" >>"$(log_of jointd)" 2>&1 &
  JOINTD=$!
}

start_run() {
  start_boards "$1"
  start_jointd
  wait_armed
}

# The way the unit's ExecStopPost runs it once jointd is gone.
exec_stop_post() {
  "$ROOT/bin/jointd-disarm" --config "$CONFIG" >>"$(log_of disarm)" 2>&1
  mark 03
}

# jointd's end: its exit status as the shell gives it (128 + signal when killed).
reap_jointd() {
  wait "$JOINTD"
  echo "jointd exit $?" >>"$(log_of exit)"
  JOINTD=
}

end_run() {
  if [ -n "$JOINTD" ]; then kill -TERM "$JOINTD" 2>/dev/null; reap_jointd; fi
  echo quit >&3
  exec 3>&-
  wait "$BOARDS"
  sleep 0.2
  kill "$CANDUMP" 2>/dev/null
  wait "$CANDUMP" 2>/dev/null
  echo "VCAN-FAULT: $NAME: $(wc -l <"$RESULTS/$NAME.log") frames recorded"
}

scenario_kill9() {
  start_run kill9 || return
  sleep 3
  mark 01
  kill -KILL "$JOINTD"
  reap_jointd
  exec_stop_post
  sleep 0.5
  end_run
}

# The boards' own watchdogs, with nothing else: no ExecStopPost.
scenario_kill9_watchdog() {
  start_run kill9_watchdog || return
  sleep 3
  mark 01
  kill -KILL "$JOINTD"
  reap_jointd
  sleep 0.5
  end_run
}

# A fatal signal: jointd's own handler sends the disarm frames; no ExecStopPost.
fatal_signal() {
  start_run "$1" || return
  sleep 3
  mark 01
  kill "-$2" "$JOINTD"
  reap_jointd
  sleep 0.5
  end_run
}
scenario_sigsegv() { fatal_signal sigsegv SEGV; }
scenario_sigabrt() { fatal_signal sigabrt ABRT; }

# Every board falls silent (its process stopped), then comes back.
scenario_board_silence() {
  start_run board_silence || return
  sleep 3
  mark 01
  kill -STOP "$BOARDS"
  sleep 1
  kill -CONT "$BOARDS"
  mark 02
  sleep 4
  end_run
}

# A foreign node floods the bus: identifiers around the protocol's (below, between and above its
# ranges, boards this robot does not have), extended frames with random identifiers, random
# lengths and data. Not the boards' own identifiers: a node that forges those is a fault of its
# own (duplicated statuses, judged elsewhere).
scenario_foreign_flood() {
  start_run foreign_flood || return
  sleep 2
  mark 01
  flood=
  for id in 000 0FF 120 186 1A0 27F 2A0 6FF 70F 7EF; do
    cangen $IF -g 50 -I $id -L r -D r -i & flood="$flood $!"
  done
  cangen $IF -g 25 -e -I r -L r -D r -i & flood="$flood $!"
  sleep 3
  kill $flood
  wait $flood 2>/dev/null
  mark 02
  sleep 1
  end_run
}

# The interface goes down for a second and comes back.
scenario_bus_down_up() {
  start_run bus_down_up || return
  sleep 3
  mark 01
  ip link set $IF down
  sleep 1
  ip link set $IF up
  sleep 0.3
  mark 02
  sleep 4
  end_run
}

# The CAN controller reports bus-off (an error frame, here a foreign node's: vcan has no controller
# of its own) and no restart frame follows: every joint safe at once, then back on the boards'
# answers (before, only CAN_ERR_RESTARTED ended it: safe until jointd restarted).
scenario_bus_off() {
  start_run bus_off || return
  sleep 3
  mark 01
  cansend $IF 20000040#0000000000000000
  sleep 3
  end_run
}

# The boards' process answers for one channel with something no joint can read: from the first
# such status, that joint goes undriven (the sentinel) while everything else runs on.
bad_reading() {
  start_run "$1" || return
  sleep 2
  mark 01
  echo "$2" >&3
  sleep 1.5
  mark 02
  sleep 1.5
  end_run
}
# The left knee (config/hal/guroo.yaml: board 1 channel 0) reads the "no reading" sentinel for
# 250 exchanges; the left ankle pitch (board 1 channel 1) -2.2 rad, outside its [-0.8, 0.9].
scenario_no_reading() { bad_reading no_reading "no_reading 1 250 0"; }
scenario_out_of_range() { bad_reading out_of_range "reading 1 250 1 -2.2"; }

# Board 1 (the left knee and ankle) answers every command twice, or sends a status of the next
# sequence before its command, for 250 exchanges: the old duplicate froze a motor's voltage.
extra_statuses() {
  start_run "$1" || return
  sleep 2
  mark 01
  echo "$2 1 250" >&3
  sleep 1.5
  mark 02
  sleep 0.5
  end_run
}
scenario_duplicate() { extra_statuses duplicate duplicate; }
scenario_early() { extra_statuses early early; }

socket_answers() { "$ROOT/bin/jointctl" -s $SOCKET stats >/dev/null 2>&1; }
wait_socket() { wait_for 300 "jointd's control socket never answered" socket_answers; }

# jointd's stats (JSON) into $RESULTS/<scenario>.stats-<when>, for the judge.
save_stats() { "$ROOT/bin/jointctl" -s $SOCKET --json stats >"$(log_of "stats-$1")" 2>&1; }

# The right foot's sensor board (board 1: 0x301) falls silent for 250 of its exchanges (1 s), then
# answers again: the joints driven on, its foot missed (stats before, during and after, and again
# 1 s later), valid again once it answers.
scenario_foot_silence() {
  start_boards foot_silence "$BOARDS_FEET_CONFIG"
  start_jointd "$FEET_CONFIG"
  wait_armed || return
  wait_socket || return
  sleep 2
  save_stats before
  mark 01
  echo "foot_silence 1 250" >&3
  sleep 0.6
  save_stats during
  sleep 1.4
  mark 02
  save_stats after
  sleep 1
  save_stats end
  end_run
}

# jointd up and waiting (disarmed) for 1.5 s, then the operator: arm, hold 1 s, start the motion.
operator_starts() {
  wait_socket || return
  sleep 1.5
  mark 04
  "$ROOT/bin/jointctl" -s $SOCKET arm >>"$(log_of jointctl)" 2>&1
  sleep 1
  mark 05
  "$ROOT/bin/jointctl" -s $SOCKET motion start >>"$(log_of jointctl)" 2>&1
  sleep 2
}

# The robot's default: motion.start on_request.
scenario_waits_for_operator() {
  start_boards waits_for_operator
  mark 06
  start_jointd "$OPERATOR_CONFIG"
  operator_starts
  end_run
}

# motion.start auto, but the last run was killed: its running marker is in the state directory.
scenario_unclean_restart() {
  rm -rf $STATE_DIR && mkdir -p $STATE_DIR
  start_boards unclean_restart
  start_jointd "$STATE_CONFIG"
  wait_armed || return
  sleep 1
  kill -KILL "$JOINTD"
  reap_jointd
  exec_stop_post
  mark 06
  start_jointd "$STATE_CONFIG"
  operator_starts
  end_run
}

all="kill9 kill9_watchdog sigsegv sigabrt board_silence foreign_flood bus_down_up bus_off no_reading
  out_of_range duplicate early waits_for_operator unclean_restart foot_silence"
for scenario in ${*:-$all}; do
  echo "VCAN-FAULT: $scenario, $(cut -d' ' -f1 /proc/uptime) s after boot"
  "scenario_$scenario"
done
