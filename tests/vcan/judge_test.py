#!/usr/bin/env python3
"""judge_candump.py on made-up candump logs: each judge passes the bus a correct run leaves and
fails the one a broken run would (no disarm frames, a page left armed, a late stop, a disarm in
the flood)."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import judge_candump as judge  # noqa: E402

PAGES = {(0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0), (5, 1)}


class Bus:
    """Writes candump -L lines."""

    def __init__(self):
        self.t = 100.0
        self.lines = []

    def frame(self, can_id, data, dt=0.0001):
        self.t += dt
        self.lines.append(f"({self.t:.6f}) vcan0 {can_id:03X}#{data.hex().upper()}")

    def command(self, board, page, sequence, flags, volts_raw=1000):
        raw = -32768 if not flags & judge.ARM else volts_raw
        data = b"".join(raw.to_bytes(2, "little", signed=True) for _ in range(3))
        self.frame(0x100 + 0x10 * page + board, data + bytes([sequence, 0x10 | flags]))

    def exchange(self, sequence, flags=judge.ARM, pages=PAGES, replies=True):
        self.t += 0.004
        for board, page in sorted(pages, key=lambda p: (p[1], p[0])):
            self.command(board, page, sequence, flags)
            if replies:
                word = (sequence << 54) | ((1 << 62) if flags & judge.ARM else 0)
                self.frame(0x180 + 0x10 * page + board, word.to_bytes(8, "little"))

    def heartbeat(self, board, state, faults=0):
        self.frame(0x700 + board, bytes([1, board == 5, state, faults]))

    def mark(self, what):
        self.frame(judge.MARKER_ID, bytes([judge.MARKS[what]]))

    def stop_frames(self, sequence):
        for board, page in sorted(PAGES, key=lambda p: (p[1], p[0])):
            self.command(board, page, sequence, 0)

    def run(self, name, exit_status=None):
        return judge.Run(name, judge.parse("\n".join(self.lines)), exit_status, PAGES, 3, 0.004)


def driving(bus, exchanges=10):
    for sequence in range(10, 10 + exchanges):
        bus.exchange(sequence)


class Kill9(unittest.TestCase):
    def test_disarm_frames_after_the_last_armed_command_pass(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        for sequence in range(3):
            bus.stop_frames(sequence)
        bus.mark("stop_post")
        self.assertIn("7 pages", judge.kill9(bus.run("kill9", 137)))

    def test_no_disarm_frames_fail(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.mark("stop_post")
        with self.assertRaises(judge.Failed):
            judge.kill9(bus.run("kill9", 137))

    def test_a_page_left_out_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        for board, page in sorted(PAGES - {(5, 1)}):
            bus.command(board, page, 0, 0)
        bus.mark("stop_post")
        with self.assertRaisesRegex(judge.Failed, r"\(5, 1\)"):
            judge.kill9(bus.run("kill9", 137))

    def test_a_process_that_did_not_die_of_sigkill_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.stop_frames(0)
        bus.mark("stop_post")
        with self.assertRaisesRegex(judge.Failed, "exit status"):
            judge.kill9(bus.run("kill9", 0))


class FatalSignal(unittest.TestCase):
    def test_the_handlers_frames_pass_and_an_armed_command_after_them_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.stop_frames(0)
        self.assertIn("handler", judge.sigsegv(bus.run("sigsegv", 139)))
        bus.command(0, 0, 21, judge.ARM)
        with self.assertRaisesRegex(judge.Failed, "armed again"):
            judge.sigsegv(bus.run("sigsegv", 139))


class Watchdog(unittest.TestCase):
    def test_every_board_must_report_its_watchdog(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.t += 0.1
        for board in range(6):
            bus.heartbeat(board, judge.BOARD_FAULTED, judge.FAULT_WATCHDOG)
        self.assertIn("watchdog", judge.kill9_watchdog(bus.run("kill9_watchdog", 137)))
        bus.heartbeat(3, judge.BOARD_ARMED)
        with self.assertRaisesRegex(judge.Failed, "board 3"):
            judge.kill9_watchdog(bus.run("kill9_watchdog", 137))


class BoardSilence(unittest.TestCase):
    def silent(self, armed_without_replies):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        sequence = 30
        for _ in range(armed_without_replies):
            bus.exchange(sequence, replies=False)
            sequence += 1
        for _ in range(200):
            bus.exchange(sequence, judge.CLEAR_FAULT, replies=False)
            sequence += 1
        bus.mark("end")
        for _ in range(5):
            bus.exchange(sequence)
            sequence += 1
        return bus.run("board_silence")

    def test_disarmed_within_the_stale_limit_passes(self):
        self.assertIn("after 3 armed exchanges", judge.board_silence(self.silent(3)))

    def test_armed_longer_fails(self):
        with self.assertRaisesRegex(judge.Failed, "stale_limit_ticks"):
            judge.board_silence(self.silent(5))


class ForeignFlood(unittest.TestCase):
    def flood(self, disarm_at=None):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        for sequence in range(30, 80):
            bus.exchange(sequence, 0 if sequence == disarm_at else judge.ARM)
            for can_id in (0x000, 0x120, 0x7EF):
                bus.frame(can_id, bytes(8))
        bus.mark("end")
        return bus.run("foreign_flood")

    def test_armed_throughout_passes(self):
        self.assertIn("no stop", judge.foreign_flood(self.flood()))

    def test_a_disarm_in_the_flood_fails(self):
        with self.assertRaisesRegex(judge.Failed, "disarmed"):
            judge.foreign_flood(self.flood(disarm_at=50))


class Parsing(unittest.TestCase):
    def test_candump_lines_and_drop_reports(self):
        text = ("(1.000001) vcan0 115#0080008000800011\n"
                "DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)\n"
                "(1.000002) vcan0 12345678#00\n")
        frames = judge.parse(text)
        self.assertEqual(len(frames), 2)
        self.assertTrue(frames[1].extended)
        command = judge.command(frames[0])
        self.assertEqual((command.board, command.page, command.armed), (5, 1, True))
        self.assertIsNone(judge.command(frames[1]))
        self.assertEqual(judge.dropped(text), 3)


if __name__ == "__main__":
    unittest.main()
