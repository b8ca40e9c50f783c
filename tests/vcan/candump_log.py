#!/usr/bin/env python3
"""The candump -L log of a vcan fault scenario as the boards saw it (docs/can-protocol.md): the
frames parsed into commands, exchanges, statuses, heartbeats and foot forces, the run's config
with its includes merged, and the queries the judges of judge_candump.py share."""
from __future__ import annotations

import dataclasses
import json
import pathlib
import re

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


ERROR_FLAG = 0x20000000


ERROR_BUS_OFF = 0x40


def channel_commands(run: Run, joint: Joint, exchanges: list[Exchange]) -> list[Command | None]:
    """The joint's page's command in each exchange (None where the log misses it)."""
    return [e.pages.get(joint.page) for e in exchanges]


def longest_hold(values: list[int]) -> int:
    longest = run = 0
    for i, v in enumerate(values):
        run = run + 1 if i and v == values[i - 1] else 1
        longest = max(longest, run)
    return longest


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


def dc_volts(exchanges: list[Exchange], dc_pages: set) -> list[float]:
    return [abs(r) * VOLTS for e in exchanges for p, c in e.pages.items() if p in dc_pages
            for r in c.raw if r != SENTINEL]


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
