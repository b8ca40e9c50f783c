#!/usr/bin/env python3
"""Checks the sizes of the code: no tracked source file over 600 lines, no function over 60.

Files: every *.cpp, *.hpp, *.py and *.sh that git tracks, tests included. Functions: those of
the C++ code outside tests/, measured by clang-tidy's readability-function-size (LineThreshold
60: the lines of the body, comments and blank lines included) over every translation unit of the
build's compile_commands.json, and the headers they include, in parallel.

clang-tidy parses every unit with all its headers, most of which hold no long function; so a
unit is analysed only when it, or a header of ours it includes (ninja's dependency log), has a
brace block of MAX_FUNCTION_LINES - PREFILTER_MARGIN lines or more that is no namespace, class,
struct, union or enum (a lexer that skips comments, strings and preprocessor lines finds them).
Without ninja's log, or with --all-units, every unit is analysed.

Offenders that others are splitting are listed in size_exceptions.txt, each with who and why;
the list only shrinks: an entry whose file or function is no longer over fails too.

  check_sizes.py --root DIR --build DIR [--exceptions FILE] [--clang-tidy EXE] [--jobs N]
                 [--all-units]
  exit 0: clean; 1: an offender or a stale exception, listed; 2: the check could not run
"""
from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 60
SOURCE_SUFFIXES = (".cpp", ".hpp", ".py", ".sh")
# The C++ outside these is measured function by function.
NOT_MEASURED = ("tests/", "build/")
CHECK_CONFIG = ("{Checks: '-*,readability-function-size', CheckOptions: "
                f"[{{key: readability-function-size.LineThreshold, value: {MAX_FUNCTION_LINES}}}]}}")
WARNING = re.compile(r"^(?P<path>[^:\n]+):(?P<line>\d+):\d+: warning: function '(?P<name>[^']+)' "
                     r"exceeds recommended size/complexity thresholds \[readability-function-size\]")
NOTE = re.compile(r"^[^:\n]+:\d+:\d+: note: (?P<lines>\d+) lines including whitespace")
# A block this much shorter than the limit still sends its units to clang-tidy: the lexer's count
# of a block and clang-tidy's of a function body need not agree to the line.
PREFILTER_MARGIN = 10
NOT_A_FUNCTION = re.compile(r"\b(namespace|class|struct|union|enum)\b|\bextern\s*\"C\"")


class CheckError(Exception):
    pass


def tracked_sources(root: pathlib.Path) -> list[str]:
    listed = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True,
                            check=False)
    if listed.returncode != 0:
        raise CheckError(f"git ls-files in {root}: {listed.stderr.decode().strip()}")
    names = [n for n in listed.stdout.decode().split("\0") if n.endswith(SOURCE_SUFFIXES)]
    return sorted(n for n in names if (root / n).is_file())


def file_offenders(root: pathlib.Path) -> dict[str, int]:
    sizes = {}
    for name in tracked_sources(root):
        with open(root / name, "rb") as source:
            lines = sum(1 for _ in source)
        if lines > MAX_FILE_LINES:
            sizes[name] = lines
    return sizes


def measured_units(root: pathlib.Path, build: pathlib.Path) -> list[str]:
    database = build / "compile_commands.json"
    try:
        entries = json.loads(database.read_text())
    except (OSError, ValueError) as e:
        raise CheckError(f"{database}: {e}")
    units = set()
    for entry in entries:
        path = pathlib.Path(entry["directory"], entry["file"]).resolve()
        try:
            relative = path.relative_to(root).as_posix()
        except ValueError:
            continue  # generated outside the source tree
        if not relative.startswith(NOT_MEASURED):
            units.add(str(path))
    return sorted(units)


def skip_quoted(text: str, i: int) -> int:
    """The index after the string or character literal (or raw string) that starts at i."""
    if text.startswith('R"', i):
        opening = text.find("(", i + 2)
        closing = text.find(")" + text[i + 2:opening] + '"', opening)
        return len(text) if closing < 0 else closing + opening - i
    quote, j = text[i], i + 1
    while j < len(text) and text[j] != quote:
        j += 2 if text[j] == "\\" else 1
    return j + 1


def skip_not_code(text: str, i: int) -> int:
    """The index after the comment, literal or preprocessor line at i; i if there is none."""
    if text.startswith("//", i):
        end = text.find("\n", i)
        return len(text) if end < 0 else end
    if text.startswith("/*", i):
        end = text.find("*/", i + 2)
        return len(text) if end < 0 else end + 2
    if text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
        return skip_quoted(text, i)
    if text[i] == '"' or (text[i] == "'" and not (i > 0 and text[i - 1].isalnum())):
        return skip_quoted(text, i)  # 1'000 is a digit separator, not a character
    if text[i] == "#" and text[text.rfind("\n", 0, i) + 1:i].strip() == "":
        end = i
        while (end := text.find("\n", end + 1)) > 0 and text[end - 1] == "\\":
            pass
        return len(text) if end < 0 else end
    return i


def long_blocks(text: str, min_lines: int) -> list[int]:
    """First lines of the brace blocks of at least min_lines lines that may be function bodies."""
    found, open_blocks = [], []
    head: list[str] = []  # the code since the last brace or semicolon: what opens the next block
    i, line = 0, 1
    while i < len(text):
        skipped = skip_not_code(text, i)
        if skipped != i:
            line += text.count("\n", i, skipped)
            head.append(" ")
            i = skipped
            continue
        c = text[i]
        if c == "{":
            open_blocks.append((line, "".join(head)))
        elif c == "}" and open_blocks:
            first, opener = open_blocks.pop()
            if line - first + 1 >= min_lines and not NOT_A_FUNCTION.search(opener):
                found.append(first)
        if c in "{};":
            head.clear()
        else:
            head.append(c)
            line += c == "\n"
        i += 1
    return found


def ninja_dependencies(build: pathlib.Path) -> dict[str, set[str]] | None:
    """Each unit's source and headers (resolved paths) from ninja's log; None without one."""
    if shutil.which("ninja") is None or not (build / ".ninja_deps").exists():
        return None
    listed = subprocess.run(["ninja", "-C", str(build), "-t", "deps"], capture_output=True,
                            text=True, check=False)
    if listed.returncode != 0:
        return None
    units: dict[str, set[str]] = {}
    current: set[str] = set()
    for line in listed.stdout.splitlines():
        if line and not line[0].isspace():
            current = set()
        elif line.strip():
            path = pathlib.Path(build, line.strip()).resolve()
            current.add(str(path))
            if path.suffix == ".cpp":
                units[str(path)] = current
    return units


def units_with_long_blocks(root: pathlib.Path, build: pathlib.Path,
                           units: list[str]) -> list[str]:
    """Of `units`, those whose source or one of our headers has a block that may be too long."""
    dependencies = ninja_dependencies(build)
    if dependencies is None:
        return units
    suspects = set()
    for name in tracked_sources(root):
        path = root / name
        if path.suffix in (".cpp", ".hpp") and long_blocks(
                path.read_text(errors="replace"), MAX_FUNCTION_LINES - PREFILTER_MARGIN):
            suspects.add(str(path.resolve()))
    return [u for u in units if u not in dependencies or dependencies[u] & suspects]


def header_filter(root: pathlib.Path) -> str:
    """The headers measured, as clang-tidy's (POSIX extended) regular expression."""
    rooms = sorted(p.name for p in root.iterdir()
                   if p.is_dir() and not p.name.startswith(".") and f"{p.name}/" not in NOT_MEASURED)
    escaped = re.sub(r"([.\[\](){}*+?|^$\\])", r"\\\1", str(root))
    return f"^{escaped}/({'|'.join(rooms)})/"


def analyse(clang_tidy: str, build: pathlib.Path, headers: str, unit: str) -> str:
    done = subprocess.run(
        [clang_tidy, "-p", str(build), f"--config={CHECK_CONFIG}", f"--header-filter={headers}",
         "--quiet", unit], capture_output=True, text=True, check=False)
    if done.returncode != 0 and "error:" in done.stdout + done.stderr:
        raise CheckError(f"clang-tidy failed on {unit}:\n{done.stdout}{done.stderr}")
    return done.stdout


def function_offenders(root: pathlib.Path, build: pathlib.Path, clang_tidy: str, jobs: int,
                       all_units: bool) -> dict[str, int]:
    """'file function' -> its lines, for each function over the limit (once, if in a header)."""
    units = measured_units(root, build)
    if not units:
        raise CheckError(f"{build}/compile_commands.json names no translation unit under {root}")
    if not all_units:
        units = units_with_long_blocks(root, build, units)
    found: dict[str, int] = {}
    headers = header_filter(root)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        for output in pool.map(lambda unit: analyse(clang_tidy, build, headers, unit), units):
            where = None
            for line in output.splitlines():
                if match := WARNING.match(line):
                    path = pathlib.Path(match["path"]).resolve().relative_to(root).as_posix()
                    where = f"{path} {match['name']}"
                elif where and (match := NOTE.match(line)):
                    found[where] = int(match["lines"])
                    where = None
    return found


def read_exceptions(path: pathlib.Path) -> tuple[dict[str, str], list[str]]:
    """'file PATH' / 'function PATH NAME' -> the reason; and the problems of the list itself."""
    exceptions, problems = {}, []
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        entry, _, reason = line.partition("#")
        words = entry.split()
        kind_ok = (len(words) == 2 and words[0] == "file") or (
            len(words) == 3 and words[0] == "function")
        if not kind_ok or not reason.strip():
            problems.append(f"{path.name}:{number}: expected `file PATH # who: why` or "
                            f"`function PATH NAME # who: why`, got: {raw}")
            continue
        exceptions[" ".join(words)] = reason.strip()
    return exceptions, problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=pathlib.Path, required=True)
    parser.add_argument("--build", type=pathlib.Path, required=True,
                        help="the build folder whose compile_commands.json is analysed")
    parser.add_argument("--exceptions", type=pathlib.Path,
                        default=pathlib.Path(__file__).with_name("size_exceptions.txt"))
    parser.add_argument("--clang-tidy", default="clang-tidy-14")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--all-units", action="store_true",
                        help="analyse every unit, not only those with a long block")
    args = parser.parse_args()
    root, build = args.root.resolve(), args.build.resolve()
    try:
        if shutil.which(args.clang_tidy) is None:
            raise CheckError(f"{args.clang_tidy} not found (scripts/install-deps.sh installs it)")
        exceptions, problems = read_exceptions(args.exceptions)
        offenders = {f"file {name}": f"{lines} lines (at most {MAX_FILE_LINES})"
                     for name, lines in file_offenders(root).items()}
        offenders.update({f"function {where}": f"{lines} lines (at most {MAX_FUNCTION_LINES})"
                          for where, lines in
                          function_offenders(root, build, args.clang_tidy, args.jobs,
                                             args.all_units).items()})
    except CheckError as e:
        print(f"check_sizes: {e}", file=sys.stderr)
        return 2
    for entry, size in sorted(offenders.items()):
        if entry not in exceptions:
            problems.append(f"{entry}: {size}; split it (or, for another's zone, list it in "
                            f"{args.exceptions.name} with who and why)")
    for entry in sorted(exceptions):
        if entry not in offenders:
            problems.append(f"{entry}: listed in {args.exceptions.name} but no longer over: "
                            f"take it off the list")
    for problem in problems:
        print(problem)
    listed = len(exceptions)
    print(f"check_sizes: {len(offenders)} over the limits ({listed} listed), "
          f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
