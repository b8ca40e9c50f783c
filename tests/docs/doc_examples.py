#!/usr/bin/env python3
"""Runs the examples of the docs against a live jointd, so that they stay true.

jointd runs in lockstep on the shipped config/jointd.yaml (the simulated GuRoo, its 21 joints and
groups, the default FAM; its crouch's cycle 600 s long), with a socket and a state directory of this run's own. In every Markdown
file given (docs/*.md, README.md), in its code blocks (fenced or indented):

  - a line `jointctl ARGS` (a `# comment` after it is not part of it) is run through the real
    jointctl and must exit 0;
  - a line `$ jointctl ARGS` is run, and the lines after it up to the next `$ ` line are what it
    prints: each must match the line it printed, numbers standing for any number, `...` for any
    lines; `$ echo $?` with the exit code after it is the exit code of the command before;
  - a JSON-RPC request line, bare or in `echo '...' | socat ...`, is sent over the socket with
    socat; the JSON lines after it are its answers (a reply, notifications), each checked for the
    shape of the real one: the same keys (`, ...` where the doc leaves some out), the same types,
    the same strings (numbers in them free), an error's code; without them, the answer must not be
    an error;
  - `<!-- doc-examples: log -->` before a block: its lines are lines the daemon logged, found in
    its log (numbers free) once the file's examples ran;
  - `<!-- doc-examples: skip (REASON) -->` before a block: not run, for the reason given.

The examples of a file run in its order, one daemon for all files, started again when an example
stopped it. A command in running text (`jointctl WORDS` in backticks) must be a command jointctl
knows (`jointctl WORDS --help` exits 0). Paths of the robot's installation in the docs
(/run/jointd/control.sock, /var/lib/jointd) stand for this run's.

  doc_examples.py --jointd PATH --jointctl PATH --plugin-dir DIR --source DIR FILE.md...
exit 0: every example held; 1: the examples that did not, each with its file and line.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

ROBOT_SOCKET = "/run/jointd/control.sock"
ROBOT_STATE = "/var/lib/jointd"
NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
ELLIPSIS = "\u2026"  # stands for what the doc left out of an object or array
COMMAND_TIMEOUT_S = 60


class Example:
    def __init__(self, path: pathlib.Path, line: int, kind: str, text: str):
        self.path, self.line, self.kind, self.text = path, line, kind, text
        self.shown: list[str] = []  # the output or answers the doc shows
        self.exit_code = 0

    def where(self) -> str:
        return f"{self.path.name}:{self.line}"


def code_blocks(lines: list[str]):
    """(first line number, lines, marker) of each fenced or indented block."""
    i = 0
    marker = None
    while i < len(lines):
        line = lines[i]
        found = re.match(r"\s*<!-- doc-examples: (log|skip)\b.*-->", line)
        if found:
            marker = found.group(1)
            i += 1
            continue
        if line.strip().startswith("```"):
            start = i + 1
            i += 1
            while i < len(lines) and not lines[i].strip().startswith("```"):
                i += 1
            yield start + 1, lines[start:i], marker
            marker = None
            i += 1
            continue
        if line.startswith("    ") and (i == 0 or not lines[i - 1].strip()):
            start = i
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                i += 1
            block = [l[4:] for l in lines[start:i]]
            while block and not block[-1].strip():
                block.pop()
            yield start + 1, block, marker
            marker = None
            continue
        if line.strip() and not line.lstrip().startswith("<!--"):
            marker = None  # a marker is for the block right after it
        i += 1


def request_in(line: str):
    """The JSON-RPC request of a line (bare, or echoed into socat), else None."""
    echoed = re.search(r"echo '([\[{].*[}\]])'", line)
    text = echoed.group(1) if echoed else line.strip()
    if not text.startswith(("{", "[")):
        return None
    try:
        message = json.loads(text)
    except json.JSONDecodeError:
        return None
    batch = message if isinstance(message, list) else [message]
    if all(isinstance(m, dict) and m.get("jsonrpc") == "2.0" and "method" in m for m in batch):
        if any("id" in m for m in batch) or echoed:
            return text
    return None


def answer_in(line: str) -> bool:
    text = line.strip()
    return text.startswith(("{", "[")) and any(f'"{key}"' in text
                                               for key in ("result", "error", "method"))


def examples_of(path: pathlib.Path):
    lines = path.read_text().split("\n")
    examples: list[Example] = []
    problems: list[str] = []
    for first, block, marker in code_blocks(lines):
        if marker == "skip":
            continue
        if marker == "log":
            for k, line in enumerate(block):
                if line.strip():
                    examples.append(Example(path, first + k, "log", line.strip()))
            continue
        current = None
        for k, line in enumerate(block):
            number = first + k
            stripped = line.strip()
            if stripped.startswith("$ "):
                command = stripped[2:]
                if command == "echo $?":
                    current = Example(path, number, "exit", command)
                    examples.append(current)
                elif command.startswith("jointctl"):
                    current = Example(path, number, "shell", command)
                    examples.append(current)
                else:
                    current = None
                continue
            if current is not None and current.kind in ("shell", "exit"):
                current.shown.append(line)
                continue
            if re.match(r"jointctl(\s|$)", stripped):
                command = re.sub(r"\s+#.*$", "", stripped)
                current = Example(path, number, "jointctl", command)
                examples.append(current)
                continue
            request = request_in(stripped)
            if request is not None:
                current = Example(path, number, "rpc", request)
                examples.append(current)
                continue
            if answer_in(stripped):
                if current is None or current.kind != "rpc":
                    problems.append(f"{path.name}:{number}: a JSON-RPC answer without its request "
                                    f"before it in the block (or mark the block "
                                    f"`<!-- doc-examples: skip (why) -->`)")
                else:
                    current.shown.append(stripped)
                continue
            if stripped and "socat" not in stripped:  # socat: the request's pipe goes on
                current = None
    for exit_example in [e for e in examples if e.kind == "exit"]:
        index = examples.index(exit_example)
        before = examples[index - 1] if index > 0 else None
        if before is None or before.kind != "shell" or not exit_example.shown:
            problems.append(f"{exit_example.where()}: `$ echo $?` after no `$ jointctl` command")
            continue
        before.exit_code = int(exit_example.shown[0].strip())
    return [e for e in examples if e.kind != "exit"], problems


def inline_commands(path: pathlib.Path):
    """(line, words) of each `jointctl WORDS` in running text."""
    text = path.read_text()
    prose = re.sub(r"```.*?```", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    for found in re.finditer(r"`(jointctl(?: [^`]+)?)`", prose):
        words = found.group(1).split()[1:]
        line = prose.count("\n", 0, found.start()) + 1
        if words and not words[0].startswith("-") and not words[0].isupper():  # ARGS: a slot
            yield line, words


class Run:
    def __init__(self, args, folder: pathlib.Path):
        self.args = args
        self.folder = folder
        self.socket = folder / "c.sock"
        self.state = folder / "state"
        self.config = folder / "jointd.yaml"
        self.config.write_text(
            f"include: {args.source / 'config/jointd.yaml'}\n"
            f"daemon:\n  state_dir: {self.state}\n  control:\n    socket: {self.socket}\n"
            # In lockstep an 8 s crouch cycle passes in a tenth of a second, so a switch asked
            # for would be taken between two requests of one batch; a cycle of 600 s keeps it
            # pending as on the robot.
            f"motion:\n  motions:\n    crouch:\n"
            f"      {{file: {args.source / 'config/motions/crouch.yaml'}, period_s: 600}}\n")
        self.logs: list[pathlib.Path] = []
        self.daemon = None
        self.env = dict(os.environ, JOINTD_SOCKET=str(self.socket),
                        PATH=f"{pathlib.Path(args.jointctl).parent}:{os.environ['PATH']}")

    def substitute(self, text: str) -> str:
        return text.replace(ROBOT_SOCKET, str(self.socket)).replace(ROBOT_STATE, str(self.state))

    def serving(self) -> bool:
        """Whether the daemon answers `stats` as running (not stopped, nor on its way out)."""
        try:
            with socket.socket(socket.AF_UNIX) as probe:
                probe.settimeout(COMMAND_TIMEOUT_S)
                probe.connect(str(self.socket))
                probe.sendall(b'{"jsonrpc":"2.0","id":0,"method":"stats"}\n')
                answer = b""
                while not answer.endswith(b"\n"):
                    answer += probe.recv(1 << 20)
                return json.loads(answer)["result"]["running"]
        except (OSError, ValueError, KeyError):
            return False

    def ensure_daemon(self):
        """A daemon that serves: the one there, or a new one once an example stopped it."""
        if self.daemon is not None and self.daemon.poll() is None:
            # An example that stopped it (jointctl stop, daemon.stop) left it on its way out.
            if "controlled stop requested" not in self.logs[-1].read_text() and self.serving():
                return
        if self.daemon is not None:
            self.daemon.wait(timeout=COMMAND_TIMEOUT_S)
        log = self.folder / f"jointd-{len(self.logs)}.log"
        self.logs.append(log)
        self.daemon = subprocess.Popen(
            [self.args.jointd, "--config", str(self.config), "--lockstep", "--plugin-dir",
             self.args.plugin_dir], stdout=log.open("w"), stderr=subprocess.STDOUT)
        give_up = time.monotonic() + 30
        while time.monotonic() < give_up and self.daemon.poll() is None:
            if self.serving():
                return
            time.sleep(0.05)
        raise RuntimeError(f"jointd did not serve {self.socket}:\n{log.read_text()}")

    def stop(self) -> int:
        if self.daemon is None or self.daemon.poll() is not None:
            return 0 if self.daemon is None else self.daemon.returncode
        self.daemon.send_signal(signal.SIGTERM)
        return self.daemon.wait(timeout=30)

    def log_text(self) -> str:
        return "".join(log.read_text() for log in self.logs)


def line_pattern(doc_line: str, run: Run) -> re.Pattern:
    """A doc's line as a pattern: its numbers stand for any number, `...` in it for anything."""
    def literal(text: str) -> str:
        pieces = re.split(f"({NUMBER})", text)
        return "".join(NUMBER if k % 2 else re.escape(p) for k, p in enumerate(pieces))
    return re.compile(".*".join(literal(part)
                                for part in run.substitute(doc_line.rstrip()).split("...")))


def output_differs(shown: list[str], printed: list[str], run: Run):
    """None when `printed` is what `shown` shows, else the first line that is not."""
    k = 0
    for n, doc_line in enumerate(shown):
        if doc_line.strip() == "...":
            rest = shown[n + 1:]
            while k < len(printed) and output_differs(rest, printed[k:], run):
                k += 1
            return None if k < len(printed) or not rest else f"no lines after `...` match {rest}"
        if k >= len(printed):
            return f"missing: {doc_line!r}"
        if not line_pattern(doc_line, run).fullmatch(printed[k].rstrip()):
            return f"shown {doc_line!r}, printed {printed[k]!r}"
        k += 1
    return None if k == len(printed) else f"printed more: {printed[k]!r}"


def doc_json(text: str):
    """A JSON line of the doc, its `...` (left-out members) made a placeholder."""
    text = re.sub(r"([\[{])\s*\.\.\.\s*(?=[}\]])", r"\1" + f'"{ELLIPSIS}"', text)
    text = re.sub(r",\s*\.\.\.\s*(?=[}\]])", f',"{ELLIPSIS}"', text)
    text = re.sub(f'"{ELLIPSIS}"(?=\\s*}})', f'"{ELLIPSIS}":"{ELLIPSIS}"', text)
    return json.loads(text)


def shape_differs(doc, real, where: str, run: Run):
    """None when `real` has the shape `doc` shows, else where and how it differs."""
    if isinstance(doc, dict):
        if not isinstance(real, dict):
            return f"{where}: an object in the doc, {json.dumps(real)[:80]} in the answer"
        open_ended = ELLIPSIS in doc
        for key, value in doc.items():
            if key == ELLIPSIS:
                continue
            if key not in real:
                return f"{where}: the doc's \"{key}\" is not in the answer (it has {sorted(real)})"
            if key == "code" and value != real[key]:  # an error's code, exactly
                return f"{where}.code: {value} in the doc, {real[key]} in the answer"
            differs = shape_differs(value, real[key], f"{where}.{key}", run)
            if differs:
                return differs
        extra = sorted(set(real) - set(doc))
        if extra and not open_ended:
            return f"{where}: the answer has {extra} too (show them, or `, ...`)"
        return None
    if isinstance(doc, list):
        if not isinstance(real, list):
            return f"{where}: an array in the doc, {json.dumps(real)[:80]} in the answer"
        items = [d for d in doc if d != ELLIPSIS]
        if len(real) < len(items) or (ELLIPSIS not in doc and len(real) != len(items)):
            return f"{where}: {len(items)} items in the doc, {len(real)} in the answer"
        for k, item in enumerate(items):
            differs = shape_differs(item, real[k], f"{where}[{k}]", run)
            if differs:
                return differs
        return None
    if isinstance(doc, bool) or doc is None:
        return None if doc == real else f"{where}: {json.dumps(doc)} in the doc, {json.dumps(real)}"
    if isinstance(doc, (int, float)):
        numeric = isinstance(real, (int, float)) and not isinstance(real, bool)
        return None if numeric else f"{where}: a number in the doc, {json.dumps(real)}"
    if isinstance(doc, str):
        if isinstance(real, str) and line_pattern(doc, run).fullmatch(real):
            return None
        return f"{where}: {json.dumps(doc)} in the doc, {json.dumps(real)} in the answer"
    return f"{where}: {doc!r}?"


def run_rpc(example: Example, run: Run):
    request = run.substitute(example.text)
    expected = [doc_json(line) for line in example.shown] or [None]
    with subprocess.Popen(["socat", "-", f"UNIX-CONNECT:{run.socket}"], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, text=True) as peer:
        peer.stdin.write(request + "\n")
        peer.stdin.flush()
        answers = []
        for _ in expected:
            answers.append(peer.stdout.readline())
        peer.stdin.close()
        peer.wait(timeout=COMMAND_TIMEOUT_S)
    for shown, line in zip(expected, answers):
        if not line:
            return "no answer (the connection closed)"
        real = json.loads(line)
        if shown is None:
            errors = [m for m in (real if isinstance(real, list) else [real]) if "error" in m]
            return f"answered with an error: {line.strip()}" if errors else None
        differs = shape_differs(shown, real, "answer", run)
        if differs:
            return f"{differs}\n    the answer: {line.strip()}"
    return None


def run_command(example: Example, run: Run):
    done = subprocess.run(run.substitute(example.text), shell=True, env=run.env,
                          cwd=run.args.source, capture_output=True, text=True,
                          timeout=COMMAND_TIMEOUT_S)
    printed = (done.stdout + done.stderr).rstrip("\n")
    if done.returncode != example.exit_code:
        return f"exit code {done.returncode}, the doc says {example.exit_code}:\n{printed}"
    if example.kind == "shell":
        differs = output_differs(example.shown, printed.split("\n") if printed else [], run)
        if differs:
            return f"{differs}\n    it printed:\n{printed}"
    return None


def check_inline(path: pathlib.Path, run: Run, failures: list[str]):
    for line, words in inline_commands(path):
        done = subprocess.run([run.args.jointctl, *words, "--help"], capture_output=True,
                              text=True, timeout=COMMAND_TIMEOUT_S)
        if done.returncode != 0:
            failures.append(f"{path.name}:{line}: `jointctl {' '.join(words)}` is no command of "
                            f"jointctl:\n{done.stdout}{done.stderr}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jointd", required=True)
    parser.add_argument("--jointctl", required=True)
    parser.add_argument("--plugin-dir", required=True)
    parser.add_argument("--source", required=True, type=pathlib.Path)
    parser.add_argument("docs", nargs="+", type=pathlib.Path)
    args = parser.parse_args()
    args.source = args.source.resolve()

    failures: list[str] = []
    counts = {"jointctl": 0, "shell": 0, "rpc": 0, "log": 0}
    started = time.monotonic()
    # Socket paths must stay under 108 bytes: a short folder.
    folder = pathlib.Path(tempfile.mkdtemp(prefix="jdx-", dir="/tmp"))
    run = Run(args, folder)
    try:
        for path in args.docs:
            examples, problems = examples_of(path)
            failures += problems
            check_inline(path, run, failures)
            logged = []
            for example in examples:
                counts[example.kind] += 1
                if example.kind == "log":
                    logged.append(example)
                    continue
                run.ensure_daemon()
                try:
                    failed = run_rpc(example, run) if example.kind == "rpc" else run_command(
                        example, run)
                except (subprocess.TimeoutExpired, json.JSONDecodeError) as e:
                    failed = f"{type(e).__name__}: {e}"
                if failed:
                    failures.append(f"{example.where()}: {example.text}\n    {failed}")
            if logged:
                run.stop()  # the log is complete
                text = run.log_text()
                for example in logged:
                    if not line_pattern(example.text, run).search(text):
                        failures.append(f"{example.where()}: not in the daemon's log: "
                                        f"{example.text}")
        exit_code = run.stop()
        if exit_code != 0:
            failures.append(f"jointd exited {exit_code} at the end:\n{run.log_text()[-3000:]}")
    finally:
        if run.daemon is not None and run.daemon.poll() is None:
            run.daemon.kill()
        shutil.rmtree(folder, ignore_errors=True)
    print(f"{counts['jointctl'] + counts['shell']} jointctl examples, {counts['rpc']} JSON-RPC "
          f"examples, {counts['log']} log lines in {len(args.docs)} files; "
          f"{time.monotonic() - started:.1f} s")
    for failure in failures:
        print(f"FAILED {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
