#!/usr/bin/env python3
"""Judges the fault scenarios of tests/vcan/faults.sh from their candump -L logs: what the boards
were commanded and when, read from the bus (docs/can-protocol.md), not from jointd's own view.

A judge is a function of the scenario's name, registered with @scenario: it gets the Run (the
parsed log, the exit status jointd died with, the settings of the config) and returns one line for
the report, "what the robot did | time to drives off", or raises Failed. What the bus says (the
frames, the run, the queries the judges share) is candump_log.py.

    judge_candump.py RESULTS_DIR CONFIG.yaml [SCENARIO...]
        judge each scenario (default: every one faults.sh runs) from its log there; exit 1 on a
        failure
"""
from __future__ import annotations

import pathlib
import sys

from candump_log import (BOARD_ARMED, BOARD_FAULTED, CHANNELS_PER_PAGE, COMMAND_BASE, ERROR_BUS_OFF,
                         ERROR_FLAG, FAULT_WATCHDOG, FOOT_SENTINEL, MARKER_ID, PAGE_STRIDE,
                         POSITION_RAD, POSITION_SENTINEL, SENTINEL, STATUS_BASE, Command, Exchange,
                         Failed, Joint, Run, ahead_of_sequence, channel_commands, dc_volts,
                         disarmed_after, duplicated, foot_answers, foot_forces, last_armed_before,
                         load_config, load_run, longest_gap, longest_hold, ms, stats_counter,
                         status_positions)

# GuRoo's weight (34.7 kg x 9.81 m/s²): what the boards' standing mock plant puts on the eight cells
# (scripts/vcan-test.sh's boards-feet.yaml), each cell rounded to 0.2 N on the bus.
STANDING_N = 340.4
STANDING_TOLERANCE_N = 2.0


SCENARIOS = {}


def scenario(judge):
    SCENARIOS[judge.__name__] = judge
    return judge


def expect_killed_by(run: Run, signal: int) -> None:
    if run.exit_status != 128 + signal:
        raise Failed(f"{run.name}: jointd exit status {run.exit_status}, expected {128 + signal}")


def disarmed_by_stop_post(run: Run, who: str, until=float("inf")) -> str:
    """Killed by SIGKILL while driving; between the kill and the stop_post marker jointd-disarm's
    disarm frames reached every page, and nothing armed a board again before `until`."""
    expect_killed_by(run, 9)
    killed = run.mark("fault")
    stop_post = run.mark("stop_post")
    jointd_disarm = lambda c: killed < c.time < stop_post and c.flags == 0 and c.sequence < 3
    last = last_command(run, lambda c: jointd_disarm(c) or c.time > stop_post)
    off = disarmed_after(run, killed, only=jointd_disarm, until=until)
    return (f"the last armed command, then jointd-disarm's disarm frames for all "
            f"{len(run.pages)} pages | {ms(off - last.time)} after the last armed command "
            f"(ExecStopPost as run by {who})")


@scenario
def kill9(run: Run) -> str:
    return disarmed_by_stop_post(run, "the harness")


def last_command(run: Run, stop_frame=lambda c: False) -> Command:
    """jointd's last command frame of a run it died in, the frames of whatever stopped the drives
    left out: armed, or there was nothing to stop."""
    commands = [c for c in run.commands if not stop_frame(c)]
    if not commands or not commands[-1].armed:
        raise Failed(f"{run.name}: jointd was not driving when it died: nothing to stop")
    return commands[-1]


@scenario
def kill9_watchdog(run: Run) -> str:
    expect_killed_by(run, 9)
    last = last_command(run)
    beats = run.heartbeats(last.time)
    boards = {b for b, _ in run.pages}
    worst = 0.0
    for board in sorted(boards):
        faulted = [f for f in beats.get(board, [])
                   if f.data[2] == BOARD_FAULTED and f.data[3] & FAULT_WATCHDOG]
        if not faulted:
            raise Failed(f"{run.name}: board {board} never reported its watchdog latched")
        if any(f.data[2] == BOARD_ARMED and f.time > faulted[0].time for f in beats[board]):
            raise Failed(f"{run.name}: board {board} reported armed after its watchdog latched")
        worst = max(worst, faulted[0].time - last.time)
    return (f"every board latches its watchdog (heartbeat: faulted, bit 0): drives off | seen "
            f"in the heartbeats {ms(worst)} after the last command (heartbeats every 100 ms; the "
            f"watchdog: 2 periods on the robot, 10 idle periods of 5 ms in the guest)")


def fatal_signal(run: Run, signal: int) -> str:
    expect_killed_by(run, signal)
    sent = run.mark("fault")
    handler = lambda c: c.time > sent and c.flags == 0 and c.sequence == 0
    last = last_command(run, handler)
    off = disarmed_after(run, sent, only=handler)
    return (f"jointd's handler sends the disarm frames for all {len(run.pages)} pages, then dies "
            f"of the signal | {ms(off - last.time)} after the last armed command, "
            f"{ms(off - sent)} after the signal")


@scenario
def sigsegv(run: Run) -> str:
    return fatal_signal(run, 11)


@scenario
def sigabrt(run: Run) -> str:
    return fatal_signal(run, 6)


@scenario
def board_silence(run: Run) -> str:
    # The silence is the longest pause of the replies from the fault on (once the boards run again
    # they answer the commands queued meanwhile).
    last_reply, resumed = longest_gap(run, [f.time for f in run.statuses()], run.mark("fault"))
    exchanges = run.exchanges()
    silent = [e for e in exchanges if last_reply < e.time <= resumed]
    armed = 0
    for e in silent:
        if not e.armed:
            break
        armed += 1
    else:
        raise Failed(f"{run.name}: commands stayed armed through the silence")
    if armed > run.stale_limit_ticks + 1:
        raise Failed(f"{run.name}: {armed} armed exchanges after the last reply, more than "
                     f"stale_limit_ticks + 1 = {run.stale_limit_ticks + 1}")
    off = silent[armed].time
    back = [e for e in exchanges if e.time > resumed and e.armed]
    recovery = (f"re-armed {back[0].time - resumed:.2f} s after the boards came back" if back
                else "not re-armed after the boards came back")
    return (f"commands go disarmed after {armed} armed exchanges without replies "
            f"(stale_limit_ticks {run.stale_limit_ticks}); {recovery} | "
            f"{ms(off - last_reply)} after the last reply")


@scenario
def foreign_flood(run: Run) -> str:
    start, end = run.mark("fault"), run.mark("end")
    ours = {COMMAND_BASE + PAGE_STRIDE * p + b for b, p in run.pages}
    foreign = [f for f in run.frames if start < f.time < end and f.can_id != MARKER_ID
               and (f.extended or f.can_id not in ours and not
                    0 <= f.can_id - STATUS_BASE < 2 * PAGE_STRIDE)]
    if len(foreign) < 100:
        raise Failed(f"{run.name}: only {len(foreign)} foreign frames: no flood")
    during = [e for e in run.exchanges() if start < e.time < end]
    if not during:
        raise Failed(f"{run.name}: no commands during the flood")
    # The emulated bus is one send queue shared with the flood: a command frame may be refused
    # (ENOBUFS) and its board misses an exchange. It must not miss stale_limit_ticks in a row,
    # nor ever be commanded disarmed.
    missed = {page: 0 for page in run.pages}
    partial = 0
    for e in during:
        disarmed = [p for p, c in e.pages.items() if not c.armed]
        if disarmed:
            raise Failed(f"{run.name}: exchange {e.sequence} at {e.time - start:.3f} s into the "
                         f"flood disarmed {sorted(disarmed)}")
        partial += set(e.pages) != run.pages
        for page in run.pages:
            missed[page] = 0 if page in e.pages else missed[page] + 1
            if missed[page] >= run.stale_limit_ticks:
                raise Failed(f"{run.name}: board page {page} got no command for {missed[page]} "
                             f"exchanges in a row during the flood")
    return (f"armed commands to every board through {len(foreign)} foreign frames in "
            f"{end - start:.1f} s ({len(during)} exchanges, {partial} with a command frame "
            f"missing from the log) | no stop")


@scenario
def bus_down_up(run: Run) -> str:
    start = run.mark("fault")
    last = last_armed_before(run, start)
    down, up = longest_gap(run, [f.time for f in run.frames], start)
    after = [e for e in run.exchanges() if e.time >= up]
    if not after:
        raise Failed(f"{run.name}: no commands after the interface came back")
    if after[0].armed:
        raise Failed(f"{run.name}: the first commands after the interface came back were armed: "
                     f"jointd did not go safe")
    armed = [e for e in after if e.armed]
    recovery = (f"re-armed {armed[0].time - up:.2f} s after the interface came back" if armed
                else "stays disarmed after the interface came back")
    return (f"nothing leaves while it is down ({down - start:.2f} s after the fault, for "
            f"{up - down:.2f} s); disarmed commands once it is up, {recovery} | last armed command "
            f"{ms(start - last.time)} before the interface went down")


@scenario
def bus_off(run: Run) -> str:
    errors = [f for f in run.frames if f.extended and f.can_id & ERROR_FLAG
              and f.can_id & ERROR_BUS_OFF and f.time > run.mark("fault")]
    if not errors:
        raise Failed(f"{run.name}: no bus-off error frame on the bus")
    error = errors[0].time
    after = [e for e in run.exchanges() if e.time > error]
    armed = next((i for i, e in enumerate(after) if not e.armed), None)
    if armed is None:
        raise Failed(f"{run.name}: commands stayed armed after the bus-off")
    if armed > 2:
        raise Failed(f"{run.name}: {armed} armed exchanges after the bus-off, more than 2")
    off = after[armed].time
    back = next((e for e in after[armed:] if e.armed), None)
    if back is None:
        raise Failed(f"{run.name}: never armed again: stuck in the safe state after a bus-off "
                     f"without a restart frame")
    return (f"disarmed commands from exchange {armed + 1} after the error frame; re-armed "
            f"{back.time - off:.2f} s later on the boards' answers (no restart frame) | "
            f"{ms(off - error)} after the error frame")


def others_driven(run: Run, joint: Joint, exchanges: list[Exchange]) -> None:
    """Every page armed and every channel but the joint's a drive command (not the sentinel)."""
    for e in exchanges:
        for page, c in e.pages.items():
            slots = [s for s in range(CHANNELS_PER_PAGE)
                     if page != joint.page or s != joint.slot]
            if not c.armed or any(c.raw[s] == SENTINEL for s in slots):
                raise Failed(f"{run.name}: board {page[0]} page {page[1]} commanded "
                             f"{'armed' if c.armed else 'disarmed'} {list(c.raw)} in exchange "
                             f"{e.sequence}: only the faulty joint may stop")


def refused_reading(run: Run, name: str, refused, what: str) -> str:
    """The joint's statuses that `refused` picks (its raw position) make its commands the sentinel
    within 2 exchanges, for as long as they come, and its own commands only: the board's other
    channels and every other board stay armed and driven; driven again once they end."""
    joint = run.joints[name]
    bad = [f for f in run.statuses()
           if status_positions(f)[:2] == joint.page and refused(status_positions(f)[3][joint.slot])]
    if not bad:
        raise Failed(f"{run.name}: no status of board {joint.board} carried {what} on channel "
                     f"{joint.channel}: no fault")
    first, last = bad[0].time, bad[-1].time
    exchanges = run.exchanges()
    after = [e for e in exchanges if e.time > first]
    commands = channel_commands(run, joint, after)
    undriven = next((i for i, c in enumerate(commands) if c and c.raw[joint.slot] == SENTINEL),
                    None)
    if undriven is None or undriven >= 2:
        raise Failed(f"{run.name}: {name}'s commands were not the sentinel within 2 exchanges of "
                     f"the first status with {what} (exchange {undriven})")
    # Undriven through the fault: the exchanges up to the last bad status's answer.
    held = [c for e, c in zip(after, commands) if c and e.time <= last]
    driven = [c for c in held[undriven:] if c.raw[joint.slot] != SENTINEL]
    if driven:
        raise Failed(f"{run.name}: {name} driven ({driven[0].raw[joint.slot]}) at "
                     f"{driven[0].time - first:.3f} s into the fault")
    back = next((c for e, c in zip(after, commands)
                 if c and e.time > last and c.armed and c.raw[joint.slot] != SENTINEL), None)
    if back is None:
        raise Failed(f"{run.name}: {name} never driven again after its readings came back")
    others_driven(run, joint, [e for e in exchanges if first - 1 < e.time < back.time + 1])
    return (f"{name} (board {joint.board} channel {joint.channel}) commanded the sentinel (drive "
            f"off) {undriven + 1} exchange(s) after the first status with {what}, through "
            f"{last - first:.2f} s of them; its board's other channels and the other boards "
            f"armed and driven throughout; driven again {ms(back.time - last)} after the last | "
            f"{ms(after[undriven].time - first)} after the first status")


@scenario
def no_reading(run: Run) -> str:
    return refused_reading(run, "l_knee_pitch", lambda raw: raw == POSITION_SENTINEL,
                           "the no-reading sentinel")


@scenario
def out_of_range(run: Run) -> str:
    low, high = run.joints["l_ankle_pitch"].range
    return refused_reading(run, "l_ankle_pitch",
                           lambda raw: not low - 0.1 <= raw * POSITION_RAD <= high + 0.1,
                           "a position outside the joint's range")


# The longest run of one DC command in a row that a channel moving with the crouch may show
# (0.1 s): in the guest's crouches the left knee's and ankle's longest runs are 1-5 exchanges, in
# the 1.5 s before the fault and while the extra statuses come alike (the judge prints both); the old
# duplicate bug held a voltage for 7.8 s, about 1900 exchanges. A channel whose command stays
# longer than this before the fault (not moving with the crouch: the ankle roll) is not judged.
MAX_HELD_EXCHANGES = 25


def extra_statuses(run: Run, board: int, counted, what: str) -> str:
    """Board `board` sent `what` (counted by `counted` over the fault's frames) between the
    markers: every page stays armed and each of its DC channels that moved before the fault keeps
    changing, never the same command more than MAX_HELD_EXCHANGES exchanges in a row."""
    start, end = run.mark("fault"), run.mark("end")
    extra = counted([f for f in run.frames if start < f.time < end], board)
    if extra < 50:
        raise Failed(f"{run.name}: only {extra} {what} from board {board}: no fault")
    exchanges = run.exchanges()
    clean = [e for e in exchanges if start - 1.5 < e.time < start]
    during = [e for e in exchanges if start < e.time < end]
    for e in during:
        disarmed = [p for p, c in e.pages.items() if not c.armed]
        if disarmed:
            raise Failed(f"{run.name}: exchange {e.sequence} disarmed {sorted(disarmed)}")
    held = {}
    for name, joint in sorted(run.joints.items()):
        if joint.board != board or not joint.dc_motor:
            continue
        series = lambda window: [c.raw[joint.slot] for c in channel_commands(run, joint, window)
                                 if c]
        if longest_hold(series(clean)) > MAX_HELD_EXCHANGES:
            continue  # not moving with the crouch before the fault: nothing to judge
        held[name] = (longest_hold(series(clean)), longest_hold(series(during)))
        if held[name][1] > MAX_HELD_EXCHANGES:
            raise Failed(f"{run.name}: {name}'s command held for {held[name][1]} exchanges in a "
                         f"row during the fault (at most {MAX_HELD_EXCHANGES})")
    if not held:
        raise Failed(f"{run.name}: no DC channel of board {board} moved before the fault")
    figures = ", ".join(f"{n} {a}/{b}" for n, (a, b) in held.items())
    return (f"{extra} {what} from board {board} in {end - start:.1f} s: every page armed, its "
            f"moving channels never held (longest run of one command before/during: {figures}; "
            f"at most {MAX_HELD_EXCHANGES}) | no stop, no frozen voltage")


@scenario
def duplicate(run: Run) -> str:
    return extra_statuses(run, 1, duplicated, "duplicated statuses")


@scenario
def early(run: Run) -> str:
    return extra_statuses(run, 1, ahead_of_sequence, "early statuses")


# The first armed DC commands hold each joint where it is: at most this many volts. The set-point
# is where the joint was measured, so a controller acts on the error since arming alone: 0.000 V
# in the guest's clean runs (the boards' mock plant stands still); the crouch's own commands reach
# 0.8-3.3 V in its first 2 s, a step to its posture would be volts at once.
HOLD_VOLTS = 0.5
FIRST_ARMED = 25  # exchanges: 0.1 s


def operator_start(run: Run) -> str:
    """From the start marker until the operator arms only disarmed commands; then armed ones,
    the first small (the joints held where they are); the crouch only after the motion start."""
    started, arm, motion = run.mark("start"), run.mark("arm"), run.mark("motion")
    exchanges = run.exchanges()
    waiting = [e for e in exchanges if started < e.time < arm]
    if not waiting or waiting[-1].time - waiting[0].time < 1.0:
        raise Failed(f"{run.name}: jointd did not run disarmed exchanges for 1 s before the arm")
    if any(e.armed for e in waiting):
        armed = next(e for e in waiting if e.armed)
        raise Failed(f"{run.name}: armed commands {armed.time - started:.2f} s after the start, "
                     f"before the operator armed")
    armed = [e for e in exchanges if e.time > arm and e.armed]
    if not armed or armed[0].time > motion:
        raise Failed(f"{run.name}: no armed commands after the operator armed")
    holding = [e for e in exchanges if armed[0].time <= e.time < motion]
    if not all(e.armed for e in holding):
        raise Failed(f"{run.name}: disarmed again before the motion start")
    dc_pages = {j.page for j in run.joints.values() if j.dc_motor}
    first = max(dc_volts(holding[:FIRST_ARMED], dc_pages), default=0.0)
    if first > HOLD_VOLTS:
        raise Failed(f"{run.name}: the first armed commands reach {first:.2f} V: a step, not a "
                     f"hold (at most {HOLD_VOLTS} V)")
    hold = max(dc_volts(holding, dc_pages), default=0.0)
    moving = max(dc_volts([e for e in exchanges if e.time > motion], dc_pages), default=0.0)
    if moving <= 2 * max(hold, first, 0.05):
        raise Failed(f"{run.name}: the crouch did not run after the motion start (at most "
                     f"{moving:.2f} V against {hold:.2f} V holding)")
    return (f"only disarmed commands for {waiting[-1].time - waiting[0].time:.2f} s until the "
            f"operator armed; armed {ms(armed[0].time - arm)} after `jointctl arm`, the first "
            f"{FIRST_ARMED} armed DC commands at most {first:.3f} V (holding: {hold:.2f} V); the "
            f"crouch after `jointctl motion start` (up to {moving:.1f} V) | no motion before the "
            f"operator's")


@scenario
def waits_for_operator(run: Run) -> str:
    return operator_start(run)


@scenario
def unclean_restart(run: Run) -> str:
    last_armed_before(run, run.mark("start"))  # the killed run drove, started by itself
    return f"after kill -9 with motion.start auto: {operator_start(run)}"


@scenario
def systemd_kill9(run: Run) -> str:
    """scripts/systemd-test.sh's qemu guest: jointd.service killed by SIGKILL, systemd's
    ExecStopPost, then the jointd systemd restarted waits for the operator."""
    disarmed = disarmed_by_stop_post(run, "systemd", until=run.mark("arm"))
    return (f"{disarmed}; restarted by systemd: "
            f"{operator_start(run)}")


# Foot frames the host may miss in the second after a foot sensor board is back (1 % of the ticks,
# at least this): the guest's runs so far miss 2 in 330 ticks, by its deadline, not on the bus.
MISSED_AFTER_MIN = 5


@scenario
def foot_silence(run: Run) -> str:
    """Every exchange of the crouch answered by each foot sensor board with its sequence and the
    standing robot's weight, but the silent one's while it is silent; the joints driven on through
    it (every exchange armed); jointd counting the silent foot's missed frames, and no more once it
    answers again."""
    if sorted(run.feet.values()) != [0, 1]:
        raise Failed(f"{run.name}: expected foot sensor boards 0 and 1, the config has {run.feet}")
    silent_board = 1
    start, end = run.mark("fault"), run.mark("end")
    quiet_from, back = longest_gap(
        run, [f.time for f in filter(None, map(foot_forces, run.frames))
              if f.board == silent_board], start)
    if back > end:
        raise Failed(f"{run.name}: board {silent_board} still silent at the end marker")
    exchanges = run.exchanges()
    armed = [i for i, e in enumerate(exchanges) if e.armed]
    if not armed:
        raise Failed(f"{run.name}: no armed exchange: the crouch never ran")
    driving = exchanges[armed[0]:armed[-1] + 1]
    answers = foot_answers(run, exchanges)[armed[0]:armed[-1] + 1]
    missed = {0: 0, 1: 0}
    silent = 0
    totals = []
    for e, answer in zip(driving, answers):
        in_silence = quiet_from < e.time < back
        if not e.armed and e.time > start:
            raise Failed(f"{run.name}: exchange {e.sequence} at {e.time - start:.3f} s after the "
                         f"fault disarmed: a silent foot sensor board must stop no drive")
        silent += in_silence and not answer.get(silent_board)
        for board in (0, 1):
            frames = answer.get(board, [])
            if len(frames) > 1:
                raise Failed(f"{run.name}: board {board} answered exchange {e.sequence} "
                             f"{len(frames)} times")
            if not frames:
                missed[board] += not (in_silence and board == silent_board)
                continue
            f = frames[0]
            if f.sequence != e.sequence:
                raise Failed(f"{run.name}: board {board} answered exchange {e.sequence} with "
                             f"sequence {f.sequence}")
            if f.fault or FOOT_SENTINEL in f.cells:
                raise Failed(f"{run.name}: board {board} reported a fault or a cell without a "
                             f"reading in exchange {e.sequence}: {f}")
        if all(len(answer.get(b, [])) == 1 for b in (0, 1)):
            totals.append(sum(answer[b][0].newtons for b in (0, 1)))
    if max(missed.values()) > run.dropped:
        raise Failed(f"{run.name}: exchanges without a foot forces frame (by board) {missed}, "
                     f"candump dropped {run.dropped} frames")
    if silent < 50:
        raise Failed(f"{run.name}: only {silent} exchanges during board {silent_board}'s silence")
    low, high = min(totals, default=0.0), max(totals, default=0.0)
    if abs(low - STANDING_N) > STANDING_TOLERANCE_N or abs(high - STANDING_N) > STANDING_TOLERANCE_N:
        raise Failed(f"{run.name}: both feet carry {low}-{high} N, not the standing robot's "
                     f"{STANDING_N} N (within {STANDING_TOLERANCE_N} N)")
    counted = {w: stats_counter(run, w, "backend", "foot_frames_missed")
               for w in ("before", "during", "after", "end")}
    # ("during" is for the loop's figures: jointctl under emulation may answer after the silence.)
    if not counted["before"] < counted["after"]:
        raise Failed(f"{run.name}: jointd's foot_frames_missed did not grow through the silence: "
                     f"{counted}")
    grew = counted["after"] - counted["before"]
    if not silent - 5 <= grew <= silent + run.stale_limit_ticks + 5:
        raise Failed(f"{run.name}: foot_frames_missed grew by {grew} through the silence, the bus "
                     f"shows {silent} exchanges without board {silent_board}'s frame")
    # Once it answers, no more than the emulated machine's hiccups (a frame after the deadline,
    # as a status may be: stale_limit_ticks 3 there).
    ticks_after = stats_counter(run, "end", None, "ticks") - stats_counter(run, "after", None, "ticks")
    if counted["end"] - counted["after"] > max(MISSED_AFTER_MIN, ticks_after // 100):
        raise Failed(f"{run.name}: foot_frames_missed grew from {counted['after']} to "
                     f"{counted['end']} in {ticks_after} ticks after board {silent_board} "
                     f"answered again")
    faults = stats_counter(run, "end", "backend", "foot_faults")
    if faults:
        raise Failed(f"{run.name}: {faults} foot faults counted: the boards reported none")
    rate = {}
    for a, b in (("before", "during"), ("after", "end")):
        ticks = stats_counter(run, b, None, "ticks") - stats_counter(run, a, None, "ticks")
        rate[a] = tuple(1000 * (stats_counter(run, b, None, k) - stats_counter(run, a, None, k))
                        / max(ticks, 1) for k in ("overruns", "missed_periods"))
    return (f"both foot sensor boards answer all {len(driving)} exchanges of the crouch with "
            f"their sequence, {low:.1f}-{high:.1f} N on both feet; board {silent_board} silent "
            f"for {silent} exchanges ({back - quiet_from:.2f} s: {silent / (back - quiet_from):.0f} "
            f"a second, {sum(start - 1 < e.time < start for e in exchanges)} in the second "
            f"before), every one armed and driven; "
            f"foot_frames_missed +{grew}, +{counted['end'] - counted['after']} in the "
            f"{ticks_after} ticks after; loop overruns / missed periods per 1000 "
            f"ticks while silent {rate['before'][0]:.0f} / {rate['before'][1]:.0f}, after "
            f"{rate['after'][0]:.0f} / {rate['after'][1]:.0f} | no stop")


# Scenarios whose jointd ran a config of its own (faults.sh), beside the one given.
SCENARIO_CONFIGS = {"foot_silence": "jointd-vcan-feet.yaml"}
# Judged only when named: scripts/systemd-test.sh's guest records it, not faults.sh.
NOT_FAULTS_SH = {"systemd_kill9"}


def main(argv: list[str]) -> int:
    results, config_path = pathlib.Path(argv[1]), pathlib.Path(argv[2])
    names = argv[3:] or [n for n in SCENARIOS if n not in NOT_FAULTS_SH]
    unknown = [n for n in names if n not in SCENARIOS]
    if unknown:
        print(f"judge_candump: no judge for {unknown}")
        return 2
    passed = 0
    for name in names:
        judge = SCENARIOS[name]
        try:
            if not (results / f"{name}.log").exists():
                raise Failed(f"{name}: no log")
            config = load_config(config_path.parent / SCENARIO_CONFIGS.get(name, config_path.name))
            run = load_run(results, name, config)
            note = f" (candump dropped {run.dropped} frames)" if run.dropped else ""
            print(f"{name} | {judge(run)}{note}")
            passed += 1
        except Failed as e:
            print(f"FAILED {e}")
    print(f"judge_candump: {passed} of {len(names)} scenarios passed")
    return 0 if passed == len(names) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
