#!/usr/bin/env python3
"""The side-by-side table of docs/results.md ("Both engines"): every run of the experiments' and
the ILC's grids on Simbody and on MuJoCo, from two results trees of scripts/experiments.sh (the
ILC's in their ilc/ folder, scripts/ilc-experiments.sh).

For each run: the knee's steady RMS (deg, the legs' mean) with learning off -> on (the run's
"-off" twin: crouch, load or walk with FAM off), the pitch mean square (the three pitch joints'
steady RMS squared, averaged) off -> on, whether it fell (and in which cycle) and the smallest
margin of the centre of pressure to the support polygon (mm).

  compare_engines.py SIMBODY_RESULTS MUJOCO_RESULTS > table.md
"""
from __future__ import annotations

import json
import pathlib
import sys

PITCH = ("hip_pitch", "knee_pitch", "ankle_pitch")
FALLEN_TILT_DEG = 34  # a cycle tilting the body further has it on the floor (plot_results.py)


def reports(root: pathlib.Path) -> dict[str, dict]:
    found = {}
    for report in sorted(root.glob("*/report.json")) + sorted(root.glob("sweep-*/*/report.json")):
        found[report.parent.relative_to(root).as_posix()] = json.loads(report.read_text())
    for report in sorted((root / "ilc").glob("*.json")):
        found["ilc/" + report.stem] = json.loads(report.read_text())
    return found


def steady(report: dict, joint: str) -> float:
    values = [j.get("steady_rms_deg", 0.0) for j in report["joints"] if j["name"].endswith(joint)]
    return sum(values) / len(values)


def fall_cycle(report: dict) -> int | None:
    for cycle in report["cycle_summary"]:
        if cycle["max_tilt_deg"] > FALLEN_TILT_DEG:
            return cycle["cycle"]
    return None


def figures(report: dict) -> dict:
    pitch = sum(steady(report, j) ** 2 for j in PITCH) / len(PITCH)
    fall = fall_cycle(report) if report.get("fell") else None
    margin = (report.get("balance") or {}).get("min_margin_mm")
    return {"knee": steady(report, "knee_pitch"), "pitch": pitch,
            "fell": "no" if fall is None else f"cycle {fall}",
            # stepping touches the polygon's edge at every step: 0, not -0
            "margin": None if fall is not None or margin is None else max(margin, 0.0)}


def twin(name: str) -> str | None:
    """The learning-off run a run is measured against: its motion's, as long."""
    prefix, _, rest = name.partition("/")
    base = rest if prefix == "ilc" else name
    if "-off" in base:
        return None
    if base.startswith("sweep-"):  # every sweep is of the crouch
        return "crouch-off"
    base = base.removeprefix("ilc-")
    for motion in ("crouch", "load", "walk"):
        if base.startswith(motion + "-") or base == motion:
            off = f"{motion}-off" + ("-long" if "-long" in base and motion == "walk" else "")
            return ("ilc/" if prefix == "ilc" else "") + off
    return None


def cell(on: dict, off: dict | None, key: str, digits: int) -> str:
    text = f"{on[key]:.{digits}f}"
    return f"{off[key]:.{digits}f} → {text}" if off else text


def main() -> int:
    simbody, mujoco = (reports(pathlib.Path(a)) for a in sys.argv[1:3])
    print("| run | knee RMS, Simbody | knee RMS, MuJoCo | pitch mean square, Simbody | "
          "pitch mean square, MuJoCo | fell S / M | smallest margin S / M (mm) |")
    print("|---|---|---|---|---|---|---|")
    def order(name: str) -> tuple:  # a sweep's points by value
        head, _, value = name.partition("/")
        try:
            return (head, float(value), "")
        except ValueError:
            return (head, 0.0, value)

    for name in sorted(set(simbody) & set(mujoco), key=order):
        rows = []
        for results in (simbody, mujoco):
            on = figures(results[name])
            off_name = twin(name)
            off = figures(results[off_name]) if off_name in results else None
            rows.append((on, off))
        (s, s_off), (m, m_off) = rows
        margin = " / ".join("fell" if f["margin"] is None else f"{f['margin']:.0f}" for f in (s, m))
        print(f"| {name} | {cell(s, s_off, 'knee', 3)} | {cell(m, m_off, 'knee', 3)} | "
              f"{cell(s, s_off, 'pitch', 3)} | {cell(m, m_off, 'pitch', 3)} | "
              f"{s['fell']} / {m['fell']} | {margin} |")
    missing = sorted(set(simbody) ^ set(mujoco))
    if missing:
        print(f"\nOnly on one engine: {', '.join(missing)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
