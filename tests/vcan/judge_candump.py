#!/usr/bin/env python3
"""Judges the fault scenarios of tests/vcan/faults.sh from their candump -L logs: what the boards
were commanded and when, read from the bus (docs/can-protocol.md), not from jointd's own view.

A judge is a function of the scenario's name, registered with @scenario: it gets the Run (the
parsed log, the exit status jointd died with, the settings of the config) and returns one line for
the report, "what the robot did | time to drives off", or raises Failed.

    judge_candump.py RESULTS_DIR CONFIG.yaml [SCENARIO...]
        judge each scenario (default: every one faults.sh runs) from its log there; exit 1 on a
        failure
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
import re
import sys

import yaml

COMMAND_BASE, STATUS_BASE, HEARTBEAT_BASE, PAGE_STRIDE = 0x100, 0x180, 0x700, 0x10
MARKER_ID = 0x7F0
ARM, DIAGNOSTICS, CLEAR_FAULT = 1, 2, 4
SENTINEL = -32768
BOARD_ARMED, BOARD_FAULTED = 2, 3
FAULT_WATCHDOG = 1
MARKS = {"fault": 0x01, "end": 0x02, "stop_post": 0x03, "arm": 0x04, "motion": 0x05,
         "start": 0x06}
POSITION_SENTINEL = -131072  # a status channel's "no reading"
POSITION_RAD = 20e-6  # per status count
VOLTS = 0.002  # per DC command count
CHANNELS_PER_PAGE = 3
FOOT_BASE = 0x300  # + the foot sensor board's number
FOOT_CELLS, FOOT_CELL_BITS, FOOT_SENTINEL, NEWTONS = 4, 13, 8191, 0.2  # per cell count
# GuRoo's weight (34.7 kg x 9.81 m/s²): what the boards' standing mock plant puts on the eight cells
# (scripts/vcan-test.sh's boards-feet.yaml), each cell rounded to 0.2 N on the bus.
STANDING_N = 340.4
STANDING_TOLERANCE_N = 2.0


class Failed(Exception):
    pass


@dataclasses.dataclass
class Frame:
    time: float
    can_id: int
    extended: bool
    data: bytes


@dataclasses.dataclass
class Command:
    time: float
    board: int
    page: int
    raw: tuple[int, int, int]
    sequence: int
    flags: int

    @property
    def armed(self) -> bool:
        return bool(self.flags & ARM)


@dataclasses.dataclass
class Exchange:
    """One sequence number's command frames, as jointd sends them: every page of every board."""
    time: float
    sequence: int
    pages: dict[tuple[int, int], Command]

    @property
    def armed(self) -> bool:
        return any(c.armed for c in self.pages.values())


LINE = re.compile(r"^\((\d+\.\d+)\)\s+\S+\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$")


DROPS = re.compile(r"^DROPCOUNT: dropped (\d+)")


def dropped(text: str) -> int:
    """Frames candump -d says it could not record."""
    return sum(int(m.group(1)) for m in map(DROPS.match, text.splitlines()) if m)


def parse(text: str) -> list[Frame]:
    frames = []
    for line in text.splitlines():
        match = LINE.match(line)
        if not match:
            continue
        ident = match.group(2)
        frames.append(Frame(float(match.group(1)), int(ident, 16), len(ident) == 8,
                            bytes.fromhex(match.group(3))))
    return frames


@dataclasses.dataclass
class Joint:
    board: int
    channel: int
    dc_motor: bool
    range: tuple[float, float]

    @property
    def page(self) -> tuple[int, int]:
        return (self.board, self.channel // CHANNELS_PER_PAGE)

    @property
    def slot(self) -> int:
        return self.channel % CHANNELS_PER_PAGE


def status_positions(frame: Frame) -> tuple[int, int, int, tuple[int, int, int]]:
    """A status frame's (board, page, sequence, three raw positions)."""
    word = int.from_bytes(frame.data, "little")
    raw = []
    for slot in range(CHANNELS_PER_PAGE):
        value = (word >> (18 * slot)) & 0x3FFFF
        raw.append(value - (1 << 18) if value & (1 << 17) else value)
    offset = frame.can_id - STATUS_BASE
    return offset & 0xF, offset >> 4, (word >> 54) & 0xFF, tuple(raw)


@dataclasses.dataclass
class FootForces:
    time: float
    board: int
    cells: tuple[int, ...]  # raw counts, FOOT_SENTINEL: no reading
    sequence: int
    fault: bool

    @property
    def newtons(self) -> float:
        return sum(c * NEWTONS for c in self.cells)


def foot_forces(frame: Frame) -> FootForces | None:
    if frame.extended or len(frame.data) != 8 or not 0 <= frame.can_id - FOOT_BASE < 16:
        return None
    word = int.from_bytes(frame.data, "little")
    cells = tuple((word >> (FOOT_CELL_BITS * c)) & FOOT_SENTINEL for c in range(FOOT_CELLS))
    return FootForces(frame.time, frame.can_id - FOOT_BASE, cells, (word >> 52) & 0xFF,
                      bool(word >> 63))


def command(frame: Frame) -> Command | None:
    if frame.extended or len(frame.data) != 8:
        return None
    offset = frame.can_id - COMMAND_BASE
    if not 0 <= offset < 2 * PAGE_STRIDE or frame.data[7] >> 4 != 1:
        return None
    raw = tuple(int.from_bytes(frame.data[i:i + 2], "little", signed=True) for i in (0, 2, 4))
    return Command(frame.time, offset & 0xF, offset >> 4, raw, frame.data[6], frame.data[7] & 7)


@dataclasses.dataclass
class Run:
    name: str
    frames: list[Frame]
    exit_status: int | None  # as the guest's shell gave it: 128 + signal when killed
    pages: set[tuple[int, int]]  # every (board, page) the robot has
    stale_limit_ticks: int
    period_s: float
    dropped: int = 0  # frames candump could not record
    joints: dict[str, "Joint"] = dataclasses.field(default_factory=dict)
    feet: dict[str, int] = dataclasses.field(default_factory=dict)  # name: sensor board
    stats: dict[str, dict] = dataclasses.field(default_factory=dict)  # jointctl stats by when

    @property
    def commands(self) -> list[Command]:
        return [c for c in map(command, self.frames) if c]

    def exchanges(self) -> list[Exchange]:
        """Command frames grouped by sequence in the order sent; a new group starts at page 0 of
        board 0 or at a sequence change."""
        out: list[Exchange] = []
        for c in self.commands:
            if not out or c.sequence != out[-1].sequence or (c.board, c.page) in out[-1].pages:
                out.append(Exchange(c.time, c.sequence, {}))
            out[-1].pages[(c.board, c.page)] = c
        return out

    def mark(self, what: str) -> float:
        for f in self.frames:
            if f.can_id == MARKER_ID and not f.extended and f.data[:1] == bytes([MARKS[what]]):
                return f.time
        raise Failed(f"{self.name}: no '{what}' marker on the bus")

    def statuses(self) -> list[Frame]:
        return [f for f in self.frames if not f.extended and len(f.data) == 8
                and 0 <= f.can_id - STATUS_BASE < 2 * PAGE_STRIDE]

    def heartbeats(self, after: float) -> dict[int, list[Frame]]:
        beats: dict[int, list[Frame]] = {}
        for f in self.frames:
            if (f.time > after and not f.extended and len(f.data) == 4
                    and 0 <= f.can_id - HEARTBEAT_BASE < 16):
                beats.setdefault(f.can_id - HEARTBEAT_BASE, []).append(f)
        return beats


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms"


def longest_gap(run: Run, times: list[float], after: float) -> tuple[float, float]:
    """The longest pause in `times` that begins from `after` on: (its start, its end)."""
    times = [t for t in times if t > after - 1]
    gaps = [(b - a, a, b) for a, b in zip(times, times[1:]) if a >= after - 0.1]
    if not gaps:
        raise Failed(f"{run.name}: no frames around the fault")
    length, start, end = max(gaps)
    if length < 0.5:
        raise Failed(f"{run.name}: no pause of the frames after the fault (longest {ms(length)})")
    return start, end


def last_armed_before(run: Run, t: float) -> Command:
    armed = [c for c in run.commands if c.armed and c.time <= t]
    if not armed:
        raise Failed(f"{run.name}: no armed command before the fault: the crouch never ran")
    return armed[-1]


def disarmed_after(run: Run, t: float, only=lambda c: True, until=float("inf")) -> float:
    """When every page has had a disarmed command (of those `only` picks) after `t` and no armed
    command followed it before `until`: the time of the last page's. Fails naming the pages left
    out."""
    later = [c for c in run.commands if t < c.time < until]
    first_disarm: dict[tuple[int, int], float] = {}
    for c in later:
        if not c.armed and only(c):
            first_disarm.setdefault((c.board, c.page), c.time)
    missing = sorted(run.pages - first_disarm.keys())
    if missing:
        raise Failed(f"{run.name}: pages (board, page) {missing} got no disarm after the fault "
                     f"(or an armed command after it)")
    rearmed = [c for c in later if c.armed and c.time > first_disarm[(c.board, c.page)]]
    if rearmed:
        raise Failed(f"{run.name}: board {rearmed[0].board} armed again after its disarm")
    return max(first_disarm.values())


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


ERROR_FLAG = 0x20000000
ERROR_BUS_OFF = 0x40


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


def channel_commands(run: Run, joint: Joint, exchanges: list[Exchange]) -> list[Command | None]:
    """The joint's page's command in each exchange (None where the log misses it)."""
    return [e.pages.get(joint.page) for e in exchanges]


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


def longest_hold(values: list[int]) -> int:
    longest = run = 0
    for i, v in enumerate(values):
        run = run + 1 if i and v == values[i - 1] else 1
        longest = max(longest, run)
    return longest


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


def duplicated(frames: list[Frame], board: int) -> int:
    """Second statuses for one page and sequence since that page's last command."""
    answered: dict[int, set[int]] = {}
    twice = 0
    for f in frames:
        c = command(f)
        if c and c.board == board:
            answered[c.page] = set()
        elif (not f.extended and len(f.data) == 8
              and 0 <= f.can_id - STATUS_BASE < 2 * PAGE_STRIDE):
            b, page, sequence, _ = status_positions(f)
            if b == board and page in answered:
                twice += sequence in answered[page]
                answered[page].add(sequence)
    return twice


def ahead_of_sequence(frames: list[Frame], board: int) -> int:
    """Statuses of the sequence after the board's last command, before that sequence's command."""
    last, ahead = None, 0
    for f in frames:
        c = command(f)
        if c and c.board == board:
            last = c.sequence
        elif (last is not None and not f.extended and len(f.data) == 8
              and 0 <= f.can_id - STATUS_BASE < 2 * PAGE_STRIDE):
            b, _, sequence, _ = status_positions(f)
            ahead += b == board and sequence == (last + 1) & 0xFF
    return ahead


@scenario
def duplicate(run: Run) -> str:
    return extra_statuses(run, 1, duplicated, "duplicated statuses")


@scenario
def early(run: Run) -> str:
    return extra_statuses(run, 1, ahead_of_sequence, "early statuses")


def dc_volts(exchanges: list[Exchange], dc_pages: set) -> list[float]:
    return [abs(r) * VOLTS for e in exchanges for p, c in e.pages.items() if p in dc_pages
            for r in c.raw if r != SENTINEL]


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


def foot_answers(run: Run, exchanges: list[Exchange]) -> list[dict[int, list[FootForces]]]:
    """Each exchange's foot forces frames by sensor board: those after its first command frame and
    before the next exchange's."""
    answers: list[dict[int, list[FootForces]]] = [{} for _ in exchanges]
    starts = [e.time for e in exchanges]
    i = 0
    for f in filter(None, map(foot_forces, run.frames)):
        while i + 1 < len(starts) and starts[i + 1] <= f.time:
            i += 1
        if starts and f.time >= starts[0]:
            answers[i].setdefault(f.board, []).append(f)
    return answers


def stats_counter(run: Run, when: str, section: str | None, key: str) -> int:
    if when not in run.stats:
        raise Failed(f"{run.name}: no jointctl stats '{when}'")
    stats = run.stats[when]
    return (stats[section] if section else stats)[key]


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


def load_stats(results: pathlib.Path, name: str) -> dict[str, dict]:
    """jointctl --json stats saved as <name>.stats-<when>."""
    stats = {}
    for path in results.glob(f"{name}.stats-*"):
        try:
            stats[path.name.split(".stats-", 1)[1]] = json.loads(path.read_text())
        except json.JSONDecodeError:
            pass  # the judge names the one it misses
    return stats


def load_run(results: pathlib.Path, name: str, config: dict) -> Run:
    text = (results / f"{name}.log").read_text()
    frames = parse(text)
    exit_file = results / f"{name}.exit"
    status = None
    if exit_file.exists():
        found = re.findall(r"jointd exit (\d+)", exit_file.read_text())
        status = int(found[-1]) if found else None
    hal = config["hal"]
    pages = {(b, 0) for b in range(hal["boards"])}
    for joint in hal["joints"]:
        if joint["actuator"] == "servo":
            pages.add((joint["board"], 1))
    joints = {j["name"]: Joint(j["board"], j["channel"], j["actuator"] == "dc_motor",
                               tuple(j["range"])) for j in hal["joints"]}
    feet = {f["name"]: f["board"] for f in hal["socketcan"].get("feet", [])}
    return Run(name, frames, status, pages, hal["socketcan"].get("stale_limit_ticks", 1),
               hal["period_s"], dropped(text), joints, feet, load_stats(results, name))


def load_config(path: pathlib.Path) -> dict:
    """The config with its includes merged (a map merges key by key; the including file wins)."""
    def merge(into: dict, layer: dict) -> None:
        for key, value in layer.items():
            if isinstance(value, dict) and isinstance(into.get(key), dict):
                merge(into[key], value)
            else:
                into[key] = value
    text = yaml.safe_load(path.read_text()) or {}
    includes = text.pop("include", [])
    merged: dict = {}
    for include in [includes] if isinstance(includes, str) else includes:
        merge(merged, load_config(path.parent / include))
    merge(merged, text)
    return merged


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
