#!/usr/bin/env python3
"""Checks that the code keeps to the room table of docs/architecture.md.

The table between `<!-- rooms:begin -->` and `<!-- rooms:end -->` names each room (a folder),
the CMake libraries built from it and what it may include: other rooms, single headers of a room,
and packages. This script fails, naming file, line and edge, when
  - a source file includes a header of a room, or a package, that its row does not allow;
  - a room's library links a jointd library of a room its row does not allow;
  - the rooms' include edges form a cycle (even allowed ones);
  - a source file lies in no room, or a library is built that no row names.
The C++ standard library and the C/POSIX headers that need no package are always allowed, except
the I/O headers (`io` in the table), which a room must list to use.

  check_rooms.py [--root DIR]      exit 0: clean; 1: a violation, listed; 2: the table is broken
"""
from __future__ import annotations

import argparse
import pathlib
import re
import sys

SOURCE_SUFFIXES = {".c", ".cc", ".cpp", ".h", ".hpp"}
# Folders whose code is not a room: tests and benchmarks use the rooms through their public
# headers, whatever those allow.
NOT_ROOMS = ("tests/", "bench/", "build/", "docs/", "scripts/", "config/", "systemd/")

# Include prefixes of the packages the table may name.
PACKAGES = {
    "yaml-cpp": ("yaml-cpp/",),
    "fmt": ("fmt/",),
    "spdlog": ("spdlog/",),
    "nlohmann-json": ("nlohmann/",),
    "boost": ("boost/",),
    "gsl": ("gsl/",),
    "cli11": ("CLI/",),
    "libsystemd": ("systemd/",),
    "simbody": ("Simbody.h", "SimTK", "simbody/"),
    "mujoco": ("mujoco/",),
    "urdfdom": ("urdf_parser/", "urdf_model/", "urdf_world/", "console_bridge/"),
    "tinyxml": ("tinyxml.h",),
    "orocos-kdl": ("kdl/",),
    "linux-can": ("linux/can.h", "linux/can/"),
    "googletest": ("gtest/", "gmock/"),
    "benchmark": ("benchmark/",),
    # Files, sockets, processes and the terminal: what a room on the loop's path must not touch.
    "io": ("fstream", "iostream", "unistd.h", "fcntl.h", "poll.h", "dlfcn.h",
           "sys/socket.h", "sys/un.h", "sys/stat.h", "sys/mman.h", "net/", "grp.h", "pwd.h"),
}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


class TableError(Exception):
    pass


def read_table(doc: pathlib.Path) -> dict[str, dict]:
    text = doc.read_text()
    try:
        body = text.split("<!-- rooms:begin -->", 1)[1].split("<!-- rooms:end -->", 1)[0]
    except IndexError:
        raise TableError(f"{doc}: no <!-- rooms:begin --> ... <!-- rooms:end --> table")
    rooms: dict[str, dict] = {}
    for number, line in enumerate(body.splitlines(), 1):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[0].startswith("`"):
            continue
        room = cells[0].strip("`")
        libraries = re.findall(r"`([^`]+)`", cells[1])
        allowed_rooms, allowed_headers, packages = set(), set(), set()
        for entry in (e.strip() for e in cells[2].split(",")):
            if not entry or entry == "—":
                continue
            if entry.startswith("`"):
                name = entry.strip("`")
                (allowed_rooms if name.endswith("/") else allowed_headers).add(name)
            elif entry in PACKAGES:
                packages.add(entry)
            else:
                raise TableError(f"{doc}: room {room}: '{entry}' is neither a room, a header "
                                 f"nor a package ({', '.join(sorted(PACKAGES))})")
        rooms[room] = {"libraries": libraries, "rooms": allowed_rooms,
                       "headers": allowed_headers, "packages": packages}
    if not rooms:
        raise TableError(f"{doc}: the room table has no rows")
    for room, row in rooms.items():
        for other in row["rooms"]:
            if other not in rooms:
                raise TableError(f"{doc}: room {room} may include {other}, which is no room")
    return rooms


def room_of(path: str, rooms: dict) -> str | None:
    best = None
    for room in rooms:
        if path.startswith(room) and (best is None or len(room) > len(best)):
            best = room
    return best


def header_index(root: pathlib.Path, rooms: dict) -> dict[str, str]:
    """Maps each include spelling a room's headers are known by to the header's repo path."""
    index: dict[str, str] = {}
    for room in rooms:
        base = root / room
        for header in base.rglob("*"):
            if header.suffix not in {".h", ".hpp"}:
                continue
            rel = header.relative_to(root).as_posix()
            if room_of(rel, rooms) != room:
                continue
            parts = header.relative_to(base).parts
            if "include" in parts:  # <jointd/...> through the room's include folder
                at = parts.index("include")
                index["<" + "/".join(parts[at + 1:])] = rel
    return index


def resolve(kind: str, spelled: str, source: str, root: pathlib.Path, index: dict) -> str | None:
    """The repo path of an included jointd header, or None for a package or system header."""
    if kind == '"':
        here = (root / source).parent
        for base in [here] + [root / r for r in ("daemon",)]:
            candidate = (base / spelled).resolve()
            if candidate.is_file():
                try:
                    return candidate.relative_to(root.resolve()).as_posix()
                except ValueError:
                    return None
        return None
    return index.get("<" + spelled)


def package_of(spelled: str) -> str | None:
    for package, prefixes in PACKAGES.items():
        if any(spelled == p or spelled.startswith(p) for p in prefixes):
            return package
    return None


def allowed(row: dict, room: str, target_room: str, target: str) -> bool:
    return target_room == room or target_room in row["rooms"] or target in row["headers"]


def may_link(rooms: dict, room: str, library: str, library_room: str) -> bool:
    """A room may link the libraries of the rooms it may include; where it may include single
    headers of a room only, that room's first library (its interface) alone."""
    row = rooms[room]
    if allowed(row, room, library_room, ""):
        return True
    headers_there = any(h.startswith(library_room) for h in row["headers"])
    return headers_there and rooms[library_room]["libraries"][:1] == [library]


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def check_includes(root: pathlib.Path, rooms: dict, problems: list[str]) -> None:
    index = header_index(root, rooms)
    edges: dict[str, set[str]] = {}
    for path in sorted(root.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        rel = path.relative_to(root).as_posix()
        if rel.startswith(NOT_ROOMS) or "/." in "/" + rel:
            continue
        room = room_of(rel, rooms)
        if room is None:
            problems.append(f"{rel}: lies in no room of the table")
            continue
        row = rooms[room]
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            kind, spelled = match.groups()
            target = resolve(kind, spelled, rel, root, index)
            if target is not None:
                target_room = room_of(target, rooms)
                if target_room != room:
                    edges.setdefault(room, set()).add(target_room)
                if not allowed(row, room, target_room, target):
                    problems.append(f"{rel}:{number}: room {room} includes {spelled} of room "
                                    f"{target_room}, which its row does not allow")
                continue
            if kind == '"':
                problems.append(f"{rel}:{number}: includes \"{spelled}\", which is no file of a "
                                f"room (a jointd header is included by its room's path)")
                continue
            package = package_of(spelled)
            if spelled.startswith("jointd/"):
                problems.append(f"{rel}:{number}: <{spelled}> is no header of any room")
            elif package is not None and package not in row["packages"]:
                problems.append(f"{rel}:{number}: room {room} includes <{spelled}> of package "
                                f"{package}, which its row does not allow")
    cycle = find_cycle(edges)
    if cycle:
        problems.append("the rooms include each other in a cycle: " + " -> ".join(cycle))


LINK = re.compile(r"target_link_libraries\(\s*([\w-]+)(.*?)\)", re.S)
ADD_LIBRARY = re.compile(r"(?:add_library|jointd_add_controller_plugin)\(\s*([\w-]+)")


def check_links(root: pathlib.Path, rooms: dict, problems: list[str]) -> None:
    library_room: dict[str, str] = {}
    for room, row in rooms.items():
        for library in row["libraries"]:
            library_room[library] = room
    for cmake in sorted(root.rglob("CMakeLists.txt")):
        rel = cmake.relative_to(root).as_posix()
        if rel.startswith(NOT_ROOMS) or rel == "CMakeLists.txt":
            continue
        text = re.sub(r"#[^\n]*", "", cmake.read_text())
        for match in ADD_LIBRARY.finditer(text):
            name = match.group(1)
            if name.startswith("${"):
                continue
            if match.group(0).startswith("jointd_add_controller_plugin"):
                name = "jointd_" + name
            if name not in library_room:
                problems.append(f"{rel}: library {name} is in no row of the room table")
        for match in LINK.finditer(text):
            library, deps = match.group(1), match.group(2).split()
            room = library_room.get(library)
            if room is None:
                continue
            for dep in deps:
                dep_room = library_room.get(dep)
                if dep_room is not None and not may_link(rooms, room, dep, dep_room):
                    problems.append(f"{rel}: {library} (room {room}) links {dep} of room "
                                    f"{dep_room}, which its row does not allow")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=pathlib.Path,
                        default=pathlib.Path(__file__).resolve().parents[2])
    args = parser.parse_args()
    root = args.root.resolve()
    try:
        rooms = read_table(root / "docs" / "architecture.md")
    except TableError as error:
        print(f"check_rooms: {error}", file=sys.stderr)
        return 2
    problems: list[str] = []
    check_includes(root, rooms, problems)
    check_links(root, rooms, problems)
    for problem in problems:
        print(problem)
    print(f"check_rooms: {len(rooms)} rooms, {len(problems)} violation(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
