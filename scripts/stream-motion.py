#!/usr/bin/env python3
"""Stream a motion file to jointd as set-points from outside (docs/motions.md, "Streaming").

An example client of setpoints.start / setpoints.send / setpoints.stop over the control socket,
with the standard library and PyYAML only. It stops the daemon's cyclic motion (motion.stop) and
waits until it holds, enters the stream, blends from the posture the stream starts at to the
motion's phase 0 (a quintic, within the joints' velocity limits), streams --cycles cycles sampled
at the trajectory rate (50 Hz on GuRoo), then leaves the stream; the motion then waits for
motion.start. Samples go as notifications (no answer); every --check-every-th is a request whose
answer is read, so a refusal stops the client with the daemon's message. The last line printed is
the stream's `stats` section as JSON.

A shape (raised_cosine, two_harmonics) is sampled from its closed form; the path between keyframes
is the periodic trigonometric interpolant of the keyframes, as the
daemon's (Boost.Math's cardinal_trigonometric); for motions of fewer than N/2 harmonics, as every
motion of the project, the two are the same function.

    scripts/stream-motion.py config/motions/wave.yaml --socket /run/jointd/control.sock
"""

import argparse
import json
import math
import socket
import sys
import time

import yaml


class Client:
    """JSON-RPC 2.0 over the Unix socket, one message a line."""

    def __init__(self, path, timeout):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        self.sock.connect(path)
        self.buffer = b""
        self.next_id = 1

    def send(self, method, params=None, notify=False):
        message = {"jsonrpc": "2.0", "method": method}
        if params is not None:
            message["params"] = params
        if not notify:
            message["id"] = self.next_id
            self.next_id += 1
        self.sock.sendall(json.dumps(message).encode() + b"\n")
        return None if notify else self.answer(message["id"])

    def answer(self, wanted):
        while True:
            while b"\n" not in self.buffer:
                chunk = self.sock.recv(65536)
                if not chunk:
                    raise ConnectionError("jointd closed the connection")
                self.buffer += chunk
            line, self.buffer = self.buffer.split(b"\n", 1)
            message = json.loads(line)
            if message.get("id") == wanted:
                return message

    def call(self, method, params=None):
        reply = self.send(method, params)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']['message']}")
        return reply["result"]


class TrigPath:
    """One joint's periodic trigonometric interpolant of N equispaced keyframes (rad)."""

    def __init__(self, values):
        n = len(values)
        self.n = n
        self.terms = []  # (harmonic, cos coefficient, sin coefficient)
        self.mean = sum(values) / n
        for m in range(1, n // 2 + 1):
            a = 2 / n * sum(v * math.cos(2 * math.pi * m * k / n) for k, v in enumerate(values))
            b = 2 / n * sum(v * math.sin(2 * math.pi * m * k / n) for k, v in enumerate(values))
            if 2 * m == n:  # the Nyquist harmonic: its cosine half, no sine
                a, b = a / 2, 0.0
            self.terms.append((m, a, b))

    def position(self, phase):
        w = 2 * math.pi * phase
        return self.mean + sum(a * math.cos(m * w) + b * math.sin(m * w) for m, a, b in self.terms)

    def rate(self, phase):  # rad per cycle
        w = 2 * math.pi * phase
        return sum(2 * math.pi * m * (b * math.cos(m * w) - a * math.sin(m * w))
                   for m, a, b in self.terms)


class ShapePath:
    """One joint of a motion file's shape (docs/motions.md, "Shapes"): position and its rate per
    cycle from closed forms of the phase's angle w = 2 pi phase (rad)."""

    def __init__(self, position, rate):
        self.position_of, self.rate_of = position, rate

    def position(self, phase):
        return self.position_of(2 * math.pi * phase)

    def rate(self, phase):  # rad per cycle
        return self.rate_of(2 * math.pi * phase)


def raised_cosine(p):
    rest, amplitude = math.radians(p.get("rest_deg", 0)), math.radians(p.get("amplitude_deg", 0))
    return ShapePath(lambda w: rest + amplitude * (1 - math.cos(w)) / 2,
                     lambda w: amplitude * math.pi * math.sin(w))


def two_harmonics(p):
    rest, first, second = (math.radians(p.get(k, 0)) for k in ("rest_deg", "first_deg", "second_deg"))
    s = 2 * math.pi * p.get("shift", 0)
    return ShapePath(
        lambda w: rest + first * (math.sin(w + s) - math.sin(s))
        + second * (math.sin(2 * (w + s)) - math.sin(2 * s)),
        lambda w: 2 * math.pi * (first * math.cos(w + s) + 2 * second * math.cos(2 * (w + s))))


SHAPES = {"raised_cosine": raised_cosine, "two_harmonics": two_harmonics}


def load_motion(path, joints):
    """The motion file's period and a function phase -> {joint: (q, dq/dphase)} for `joints`."""
    with open(path) as f:
        doc = yaml.safe_load(f)
    shape = doc.get("shape", "keyframes")
    paths = {}
    held = {}
    if shape == "keyframes":
        for column, name in enumerate(doc["joints"]):
            paths[name] = TrigPath([math.radians(frame["deg"][column]) for frame in doc["keyframes"]])
        held = {name: math.radians(deg) for name, deg in (doc.get("hold_deg") or {}).items()}
    elif shape in SHAPES:
        for name, parameters in doc["joints"].items():
            paths[name] = SHAPES[shape]({key: float(value) for key, value in parameters.items()})
    else:
        sys.exit(f"{path}: shape {shape} is not one of keyframes, {', '.join(SHAPES)}")
    for name in list(paths) + list(held):
        if name not in joints:
            sys.exit(f"{path}: joint {name} is not one of the daemon's ({', '.join(joints)})")

    def sample(phase):
        out = {}
        for name in joints:
            if name in paths:
                out[name] = (paths[name].position(phase), paths[name].rate(phase))
            else:
                out[name] = (held.get(name, 0.0), 0.0)
        return out

    return float(doc["period_s"]), sample


def wait_until_held(client, timeout):
    """motion.stop, then setpoints.start once the cycle has ended and the motion holds."""
    deadline = time.monotonic() + timeout
    # Always: a motion still settling into its rest posture is not running yet, but will be; the
    # stop then comes at the end of its first cycle. A held motion ignores it.
    client.call("motion.stop")
    # `stats` is read-only and not audited: poll it, not the start.
    while client.call("stats")["motion_running"]:
        if time.monotonic() > deadline:
            raise RuntimeError(f"the motion still runs after {timeout} s")
        time.sleep(0.05)
    while True:
        reply = client.send("setpoints.start")
        if "result" in reply:
            return reply["result"]
        # Settling into its rest posture still, a motion refuses the stream for a moment.
        if time.monotonic() > deadline or "motion" not in reply["error"]["message"]:
            raise RuntimeError(f"setpoints.start: {reply['error']['message']}")
        time.sleep(0.1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("motion", help="a motion file (docs/motions.md)")
    parser.add_argument("--socket", default="/run/jointd/control.sock")
    parser.add_argument("--cycles", type=float, default=1, help="cycles to stream (default 1)")
    parser.add_argument("--period", type=float, default=0, help="replaces the file's period_s")
    parser.add_argument("--check-every", type=int, default=25,
                        help="every n-th sample is answered (default 25)")
    parser.add_argument("--wait", type=float, default=30,
                        help="seconds to wait for the motion to hold (default 30)")
    args = parser.parse_args()

    client = Client(args.socket, timeout=10)
    start = wait_until_held(client, args.wait)
    joints = list(start["posture_rad"])
    period, sample = load_motion(args.motion, joints)
    if args.period > 0:
        period = args.period
    tick = start["period_s"]
    limits = start["velocity_limit_rad_s"]
    first = sample(0.0)
    posture = start["posture_rad"]

    # The blend to phase 0: a quintic's peak rate is 1.875 distance / duration; keep it at half the
    # limit at most, and a second at least.
    blend_s = max([1.0] + [1.875 * abs(first[j][0] - posture[j]) / (0.5 * limits[j]) for j in joints])
    blend_ticks = math.ceil(blend_s / tick)
    cycle_ticks = round(args.cycles * period / tick)
    sent = 0
    began = time.monotonic()
    try:
        for k in range(1, blend_ticks + cycle_ticks + 1):
            if k <= blend_ticks:
                s = k / blend_ticks
                shape = s ** 3 * (10 - 15 * s + 6 * s * s)
                rate = 30 * s * s * (1 - s) ** 2 / (blend_ticks * tick)
                setpoints = {j: [posture[j] + (first[j][0] - posture[j]) * shape,
                                 (first[j][0] - posture[j]) * rate] for j in joints}
            else:
                phase = ((k - blend_ticks) * tick / period) % 1.0
                setpoints = {j: [q, dq / period] for j, (q, dq) in sample(phase).items()}
            answered = k % args.check_every == 0
            reply = client.send("setpoints.send", {"joints": setpoints}, notify=not answered)
            if reply is not None and "error" in reply:
                raise RuntimeError(f"setpoints.send: {reply['error']['message']}")
            if reply is not None and reply["result"].get("held"):
                print(f"jointd held the posture before sample {k}: {reply['result']['note']}")
            sent += 1
            # Paced by the clock, sampled by the count: late samples are still the motion's.
            delay = began + k * tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
    finally:
        stopped = client.send("setpoints.stop")
    if "error" in stopped:
        raise RuntimeError(f"setpoints.stop: {stopped['error']['message']}")
    result = stopped["result"]
    print(f"streamed {sent} samples ({blend_ticks} of the blend into phase 0, {cycle_ticks} of "
          f"{args.cycles:g} cycles of {period:g} s): {result['messages']} messages, "
          f"{result['refused']} refused, {result['holds']} holds")
    print(json.dumps(client.call("stats")["setpoints"]))


if __name__ == "__main__":
    try:
        main()
    except (RuntimeError, OSError) as e:
        sys.exit(f"stream-motion: {e}")
