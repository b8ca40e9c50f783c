#!/usr/bin/env python3
"""judge_candump.py on made-up candump logs: each judge passes the bus a correct run leaves and
fails the one a broken run would (no disarm frames, a page left armed, a late stop, a disarm in
the flood, a refused reading still driven or stopping its neighbours, a frozen voltage, an
armed start before the operator's arm, a step at arming, a foot sensor board's frame missing, of
the wrong sequence or weight, a drive stopped for a silent foot, its missed frames not counted)."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import candump_log as log  # noqa: E402
import judge_candump as judge  # noqa: E402

PAGES = {(0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0), (5, 1)}
JOINTS = {"l_hip_pitch": log.Joint(0, 2, True, (-0.6, 1.6)),
          "l_knee_pitch": log.Joint(1, 0, True, (0.0, 2.2)),
          "l_ankle_pitch": log.Joint(1, 1, True, (-0.8, 0.9)),
          "l_ankle_roll": log.Joint(1, 2, True, (-0.5, 0.5)),
          "l_elbow_pitch": log.Joint(5, 2, False, (0.0, 2.2))}


class Bus:
    """Writes candump -L lines."""

    def __init__(self):
        self.t = 100.0
        self.lines = []

    def frame(self, can_id, data, dt=0.0001):
        self.t += dt
        self.lines.append(f"({self.t:.6f}) vcan0 {can_id:03X}#{data.hex().upper()}")

    def command(self, board, page, sequence, flags, volts_raw=1000):
        raws = volts_raw if isinstance(volts_raw, tuple) else (volts_raw,) * 3
        raws = raws if flags & log.ARM else (-32768,) * 3
        data = b"".join(raw.to_bytes(2, "little", signed=True) for raw in raws)
        self.frame(0x100 + 0x10 * page + board, data + bytes([sequence & 0xFF, 0x10 | flags]))

    def status(self, board, page, sequence, armed=True, positions=(0, 0, 0)):
        word = ((sequence & 0xFF) << 54) | ((1 << 62) if armed else 0)
        for slot, raw in enumerate(positions):
            word |= (raw & 0x3FFFF) << (18 * slot)
        self.frame(0x180 + 0x10 * page + board, word.to_bytes(8, "little"))

    def exchange(self, sequence, flags=log.ARM, pages=PAGES, replies=True,
                 raws=lambda page: 1000, positions=lambda page: (0, 0, 0), twice=()):
        """One exchange; raws and positions per (board, page); the boards in `twice` answer
        twice."""
        self.t += 0.004
        for board, page in sorted(pages, key=lambda p: (p[1], p[0])):
            self.command(board, page, sequence, flags, raws((board, page)))
            for _ in range(2 if board in twice else 1 if replies else 0):
                self.status(board, page, sequence, bool(flags & log.ARM),
                            positions((board, page)))

    def foot(self, board, sequence, cells=(213,) * 4, fault=False):
        word = ((sequence & 0xFF) << 52) | (int(fault) << 63)
        for c, raw in enumerate(cells):
            word |= raw << (13 * c)
        self.frame(0x300 + board, word.to_bytes(8, "little"))

    def heartbeat(self, board, state, faults=0):
        self.frame(0x700 + board, bytes([1, board == 5, state, faults]))

    def mark(self, what):
        self.frame(log.MARKER_ID, bytes([log.MARKS[what]]))

    def stop_frames(self, sequence):
        for board, page in sorted(PAGES, key=lambda p: (p[1], p[0])):
            self.command(board, page, sequence, 0)

    def run(self, name, exit_status=None):
        return log.Run(name, log.parse("\n".join(self.lines)), exit_status, PAGES, 3, 0.004,
                         joints=JOINTS)


def driving(bus, exchanges=10):
    for sequence in range(10, 10 + exchanges):
        bus.exchange(sequence)


def killed_then_disarmed(bus: Bus) -> Bus:
    """A crouch killed by SIGKILL, then jointd-disarm's three rounds of disarm frames."""
    driving(bus)
    bus.mark("fault")
    for sequence in range(3):
        bus.stop_frames(sequence)
    bus.mark("stop_post")
    return bus


class Kill9(unittest.TestCase):
    def test_disarm_frames_after_the_last_armed_command_pass(self):
        bus = killed_then_disarmed(Bus())
        self.assertIn("7 pages", judge.kill9(bus.run("kill9", 137)))

    def test_no_disarm_frames_fail(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.mark("stop_post")
        with self.assertRaises(log.Failed):
            judge.kill9(bus.run("kill9", 137))

    def test_a_page_left_out_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        for board, page in sorted(PAGES - {(5, 1)}):
            bus.command(board, page, 0, 0)
        bus.mark("stop_post")
        with self.assertRaisesRegex(log.Failed, r"\(5, 1\)"):
            judge.kill9(bus.run("kill9", 137))

    def test_disarm_frames_after_jointd_disarm_was_done_fail(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.mark("stop_post")
        for sequence in range(3):  # a restarted jointd's, not jointd-disarm's
            bus.stop_frames(sequence)
        with self.assertRaisesRegex(log.Failed, "got no disarm"):
            judge.kill9(bus.run("kill9", 137))

    def test_a_process_that_did_not_die_of_sigkill_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.stop_frames(0)
        bus.mark("stop_post")
        with self.assertRaisesRegex(log.Failed, "exit status"):
            judge.kill9(bus.run("kill9", 0))


class FatalSignal(unittest.TestCase):
    def test_the_handlers_frames_pass_and_an_armed_command_after_them_fails(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.stop_frames(0)
        self.assertIn("handler", judge.sigsegv(bus.run("sigsegv", 139)))
        bus.command(0, 0, 21, log.ARM)
        with self.assertRaisesRegex(log.Failed, "armed again"):
            judge.sigsegv(bus.run("sigsegv", 139))


class Watchdog(unittest.TestCase):
    def test_every_board_must_report_its_watchdog(self):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.t += 0.1
        for board in range(6):
            bus.heartbeat(board, log.BOARD_FAULTED, log.FAULT_WATCHDOG)
        self.assertIn("watchdog", judge.kill9_watchdog(bus.run("kill9_watchdog", 137)))
        bus.heartbeat(3, log.BOARD_ARMED)
        with self.assertRaisesRegex(log.Failed, "board 3"):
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
            bus.exchange(sequence, log.CLEAR_FAULT, replies=False)
            sequence += 1
        bus.mark("end")
        for _ in range(5):
            bus.exchange(sequence)
            sequence += 1
        return bus.run("board_silence")

    def test_disarmed_within_the_stale_limit_passes(self):
        self.assertIn("after 3 armed exchanges", judge.board_silence(self.silent(3)))

    def test_armed_longer_fails(self):
        with self.assertRaisesRegex(log.Failed, "stale_limit_ticks"):
            judge.board_silence(self.silent(5))


class BusOff(unittest.TestCase):
    def bus_off(self, armed_after=1, recovers=True):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        bus.lines.append(f"({bus.t + 0.001:.6f}) vcan0 20000040#0000000000000000")
        bus.t += 0.001
        sequence = 30
        for _ in range(armed_after):
            bus.exchange(sequence)
            sequence += 1
        for _ in range(20):
            bus.exchange(sequence, log.CLEAR_FAULT)
            sequence += 1
        for _ in range(5 if recovers else 0):
            bus.exchange(sequence)
            sequence += 1
        return bus.run("bus_off")

    def test_safe_at_once_and_back_on_the_answers_passes(self):
        self.assertIn("re-armed", judge.bus_off(self.bus_off()))

    def test_armed_too_long_fails(self):
        with self.assertRaisesRegex(log.Failed, "more than 2"):
            judge.bus_off(self.bus_off(armed_after=4))

    def test_stuck_in_the_safe_state_fails(self):
        with self.assertRaisesRegex(log.Failed, "stuck in the safe state"):
            judge.bus_off(self.bus_off(recovers=False))


class ForeignFlood(unittest.TestCase):
    def flood(self, disarm_at=None):
        bus = Bus()
        driving(bus)
        bus.mark("fault")
        for sequence in range(30, 80):
            bus.exchange(sequence, 0 if sequence == disarm_at else log.ARM)
            for can_id in (0x000, 0x120, 0x7EF):
                bus.frame(can_id, bytes(8))
        bus.mark("end")
        return bus.run("foreign_flood")

    def test_armed_throughout_passes(self):
        self.assertIn("no stop", judge.foreign_flood(self.flood()))

    def test_a_disarm_in_the_flood_fails(self):
        with self.assertRaisesRegex(log.Failed, "disarmed"):
            judge.foreign_flood(self.flood(disarm_at=50))


def moving(sequence):
    """Commands that change every exchange, as the crouch's do."""
    return lambda page: (1000 + 7 * sequence, 2000 - 5 * sequence, 300 + 3 * sequence)


class RefusedReading(unittest.TestCase):
    def refused(self, delay=1, neighbour_stops=False, back=True, reading=log.POSITION_SENTINEL,
                joint="l_knee_pitch"):
        """20 exchanges whose statuses carry `reading` for the joint's channel; its commands the
        sentinel from `delay` exchanges after the first."""
        slot = JOINTS[joint].slot
        bus = Bus()
        for sequence in range(10):
            bus.exchange(sequence, raws=moving(sequence))
        bus.mark("fault")
        for sequence in range(10, 50):
            faulty = sequence < 30
            undriven = 10 + delay <= sequence < 31 or not back and sequence >= 10 + delay

            def raws(page, sequence=sequence, undriven=undriven):
                values = list(moving(sequence)(page))
                if page == (1, 0) and undriven:
                    values[slot] = log.SENTINEL
                    if neighbour_stops:
                        values[2 - slot] = log.SENTINEL
                return tuple(values)

            def positions(page, faulty=faulty):
                values = [10000, 10000, 0]
                if page == (1, 0) and faulty:
                    values[slot] = reading
                return tuple(values)

            bus.exchange(sequence, raws=raws, positions=positions)
        bus.mark("end")
        return bus.run("no_reading")

    def test_the_sentinel_within_two_exchanges_passes(self):
        self.assertIn("1 exchange(s) after", judge.no_reading(self.refused(delay=1)))

    def test_a_later_stop_fails(self):
        with self.assertRaisesRegex(log.Failed, "within 2 exchanges"):
            judge.no_reading(self.refused(delay=3))

    def test_the_boards_other_channel_stopping_fails(self):
        with self.assertRaisesRegex(log.Failed, "only the faulty joint"):
            judge.no_reading(self.refused(neighbour_stops=True))

    def test_never_driven_again_fails(self):
        with self.assertRaisesRegex(log.Failed, "never driven again"):
            judge.no_reading(self.refused(back=False))

    def test_out_of_range_reading(self):
        outside = round(-2.2 / log.POSITION_RAD)
        run = self.refused(reading=outside, joint="l_ankle_pitch")
        self.assertIn("outside the joint's range", judge.out_of_range(run))
        inside = self.refused(reading=round(-0.75 / log.POSITION_RAD), joint="l_ankle_pitch")
        with self.assertRaisesRegex(log.Failed, "no fault"):
            judge.out_of_range(inside)


class ExtraStatuses(unittest.TestCase):
    def faulty(self, early=False, frozen=False):
        bus = Bus()
        for sequence in range(100):
            bus.exchange(sequence, raws=moving(sequence))
        bus.mark("fault")
        for sequence in range(100, 200):
            if early:
                bus.status(1, 0, sequence)
            held = lambda page, s=sequence: (1234, 1234, 1234) if page == (1, 0) else moving(s)(page)
            bus.exchange(sequence, raws=held if frozen else moving(sequence),
                         twice=() if early else (1,))
        bus.mark("end")
        return bus.run("early" if early else "duplicate")

    def test_moving_commands_pass(self):
        self.assertIn("100 duplicated statuses", judge.duplicate(self.faulty()))
        self.assertRegex(judge.early(self.faulty(early=True)), r"\d+ early statuses")

    def test_a_frozen_voltage_fails(self):
        with self.assertRaisesRegex(log.Failed, "held for 100 exchanges"):
            judge.duplicate(self.faulty(frozen=True))
        with self.assertRaisesRegex(log.Failed, "held for 100 exchanges"):
            judge.early(self.faulty(early=True, frozen=True))

    def test_no_extra_statuses_is_no_fault(self):
        bus = Bus()
        driving(bus, 20)
        bus.mark("fault")
        driving(bus, 100)
        bus.mark("end")
        with self.assertRaisesRegex(log.Failed, "no fault"):
            judge.duplicate(bus.run("duplicate"))


class OperatorStart(unittest.TestCase):
    def start(self, armed_early=False, first_raw=20, bus=None):
        bus = bus or Bus()
        bus.mark("start")
        for sequence in range(300):
            bus.exchange(sequence, log.ARM if armed_early and sequence > 200 else log.CLEAR_FAULT)
        bus.mark("arm")
        for sequence in range(300, 550):
            bus.exchange(sequence, raws=lambda page: first_raw)
        bus.mark("motion")
        for sequence in range(550, 700):
            bus.exchange(sequence, raws=moving(sequence))
        return bus

    def test_disarmed_until_the_arm_then_a_hold_then_the_crouch_passes(self):
        self.assertIn("only disarmed commands", judge.waits_for_operator(
            self.start().run("waits_for_operator")))

    def test_armed_before_the_operator_fails(self):
        with self.assertRaisesRegex(log.Failed, "before the operator armed"):
            judge.waits_for_operator(self.start(armed_early=True).run("waits_for_operator"))

    def test_a_step_at_arming_fails(self):
        with self.assertRaisesRegex(log.Failed, "a step"):
            judge.waits_for_operator(self.start(first_raw=1000).run("waits_for_operator"))

    def test_an_unclean_restart_must_follow_a_run_that_drove(self):
        bus = Bus()
        driving(bus)
        bus.stop_frames(0)
        bus.mark("stop_post")
        self.start(bus=bus)
        self.assertIn("after kill -9", judge.unclean_restart(bus.run("unclean_restart")))
        with self.assertRaisesRegex(log.Failed, "no armed command"):
            judge.unclean_restart(self.start().run("unclean_restart"))

    def test_systemd_kill9_disarms_before_the_restart_which_waits_for_the_operator(self):
        bus = self.start(bus=killed_then_disarmed(Bus()))
        self.assertIn("restarted by systemd: only disarmed commands",
                      judge.systemd_kill9(bus.run("systemd_kill9", 137)))
        unarmed = Bus()  # jointd-disarm never ran: only the restarted jointd's disarmed commands
        driving(unarmed)
        unarmed.mark("fault")
        unarmed.mark("stop_post")
        self.start(bus=unarmed)
        with self.assertRaisesRegex(log.Failed, "got no disarm"):
            judge.systemd_kill9(unarmed.run("systemd_kill9", 137))


class FootSilence(unittest.TestCase):
    """Board 1 (the right foot) silent for 150 exchanges; 213 counts a cell: 340.8 N on both."""

    def run_of(self, silent=150, echo=lambda s: s, disarm_at=None, right=(213,) * 4,
               missed=(0, 60, 150, 150)):
        bus = Bus()
        sequence = 10

        def exchange(boards):
            nonlocal sequence
            flags = log.CLEAR_FAULT if sequence == disarm_at else log.ARM
            bus.exchange(sequence, flags)
            for board in boards:
                bus.foot(board, echo(sequence), right if board == 1 else (213,) * 4)
            sequence += 1

        for _ in range(20):
            exchange((0, 1))
        bus.mark("fault")
        for _ in range(silent):
            exchange((0,))
        for _ in range(20):
            exchange((0, 1))
        bus.mark("end")
        for _ in range(20):
            exchange((0, 1))
        run = bus.run("foot_silence")
        run.feet = {"l_foot": 0, "r_foot": 1}
        ticks = (1000, 1150, 1400, 1650)
        run.stats = {when: {"ticks": t, "overruns": t // 10, "missed_periods": t // 20,
                            "backend": {"foot_frames_missed": m, "foot_faults": 0}}
                     for when, t, m in zip(("before", "during", "after", "end"), ticks, missed)}
        return run

    def test_answered_driven_through_and_counted_passes(self):
        verdict = judge.foot_silence(self.run_of())
        self.assertIn("silent for 150 exchanges", verdict)
        self.assertIn("340.8-340.8 N", verdict)

    def test_a_sequence_not_echoed_fails(self):
        with self.assertRaisesRegex(log.Failed, "with sequence"):
            judge.foot_silence(self.run_of(echo=lambda s: s - 1))

    def test_a_drive_stopped_for_the_silent_foot_fails(self):
        with self.assertRaisesRegex(log.Failed, "must stop no drive"):
            judge.foot_silence(self.run_of(disarm_at=100))

    def test_forces_not_the_standing_robots_fail(self):
        with self.assertRaisesRegex(log.Failed, "standing robot"):
            judge.foot_silence(self.run_of(right=(100,) * 4))

    def test_a_missing_frame_outside_the_silence_fails(self):
        run = self.run_of()
        first_right = next(i for i, f in enumerate(run.frames) if f.can_id == 0x301)
        del run.frames[first_right]
        with self.assertRaisesRegex(log.Failed, "without a foot forces frame"):
            judge.foot_silence(run)

    def test_missed_frames_not_counted_or_counted_after_fail(self):
        with self.assertRaisesRegex(log.Failed, "did not grow"):
            judge.foot_silence(self.run_of(missed=(0, 0, 0, 0)))
        self.assertIn("+150", judge.foot_silence(self.run_of(missed=(0, 150, 150, 150))))
        with self.assertRaisesRegex(log.Failed, "grew by 20"):
            judge.foot_silence(self.run_of(missed=(0, 10, 20, 20)))
        with self.assertRaisesRegex(log.Failed, "after board 1 answered again"):
            judge.foot_silence(self.run_of(missed=(0, 60, 150, 200)))


class Parsing(unittest.TestCase):
    def test_candump_lines_and_drop_reports(self):
        text = ("(1.000001) vcan0 115#0080008000800011\n"
                "DROPCOUNT: dropped 3 CAN frames on 'vcan0' socket (total drops 3)\n"
                "(1.000002) vcan0 12345678#00\n")
        frames = log.parse(text)
        self.assertEqual(len(frames), 2)
        self.assertTrue(frames[1].extended)
        command = log.command(frames[0])
        self.assertEqual((command.board, command.page, command.armed), (5, 1, True))
        self.assertIsNone(log.command(frames[1]))
        self.assertEqual(log.dropped(text), 3)


if __name__ == "__main__":
    unittest.main()
