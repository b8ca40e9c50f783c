#!/usr/bin/python3
"""jointd-tune's throughput (docs/tuning.md): one study (config/studies/throughput.yaml) run with
1 and 2 local workers and through a 2-task Slurm array (scripts/slurm-test.sh), against the bare
lockstep run of the same motion measured in the same run, alone and two at once (what the
machine's two cores give right now). Prints a Markdown table and where each study's time went:
start-up, jointd, the trial's own bookkeeping, between trials (sampling, storage round trips),
and the end (report and plots). The load average is printed beside every figure: on a shared
machine the ratios, not the seconds, are the result.

    nice -n 5 scripts/tune-benchmark.py [BUILD_DIR]      (root, for the Slurm part)
"""
from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tools", "tune"))

from jointd_tune import study as studies  # noqa: E402
from jointd_tune.spec import load  # noqa: E402

SPEC = os.path.join(REPO, "config", "studies", "throughput.yaml")
TUNE = os.path.join(REPO, "tools", "tune", "jointd-tune")


def loadavg() -> str:
    with open("/proc/loadavg") as f:
        return f.read().split()[0]


def bare_runs(jointd: str, plugins: str, motion, parallel: int, rounds: int) -> list[float]:
    """Wall time of plain `jointd --lockstep` runs of the study's motion, `parallel` at once."""
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            start = time.monotonic()
            runs = [subprocess.Popen([jointd, "--plugin-dir", plugins, "--config", motion.config,
                                      "--lockstep", "--duration", f"{motion.duration_s:g}",
                                      "--report", os.path.join(tmp, f"{r}-{i}.json"),
                                      "--log-level", "warn"], stdout=subprocess.DEVNULL)
                    for i in range(parallel)]
            for run in runs:
                if run.wait() != 0:
                    raise SystemExit(f"tune-benchmark: {jointd} exited {run.returncode}")
            walls.append(time.monotonic() - start)
    return walls


def breakdown(spec, url: str, started: float, ended: float) -> dict[str, float]:
    """Per-trial means and the study's ends, from the trials' own timestamps."""
    study = studies.open_study(spec, url)
    trials = [t for t in study.get_trials(deepcopy=False) if t.state.name == "COMPLETE"]
    by_worker: dict[str, list] = {}
    for t in trials:
        by_worker.setdefault(t.user_attrs["worker"], []).append(t)
    gaps = []
    for own in by_worker.values():
        own.sort(key=lambda t: t.datetime_start)
        gaps += [(b.datetime_start - a.datetime_complete).total_seconds()
                 for a, b in zip(own, own[1:])]
    first = min(t.datetime_start for t in trials).timestamp()
    last = max(t.datetime_complete for t in trials).timestamp()
    return {"jointd": statistics.mean(t.user_attrs["crouch.wall_s"] for t in trials),
            "bookkeeping": statistics.mean(t.user_attrs["wall_s"] - t.user_attrs["crouch.wall_s"]
                                           for t in trials),
            "sampling": statistics.mean((t.datetime_complete - t.datetime_start).total_seconds()
                                       - t.user_attrs["wall_s"] for t in trials),
            "between": statistics.mean(gaps) if gaps else 0.0,
            "start": first - started, "end": ended - last, "trials": len(trials)}


def main() -> int:
    build = os.path.realpath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build",
                                                                                  "release"))
    jointd, plugins = os.path.join(build, "daemon", "jointd"), os.path.join(build, "plugins")
    spec = load(SPEC, jointd, [plugins])
    motion = next(iter(spec.motions.values()))
    rows = []
    load_before = loadavg()
    one = bare_runs(jointd, plugins, motion, 1, 4)
    two = bare_runs(jointd, plugins, motion, 2, 2)
    bare = statistics.mean(one)
    print(f"bare jointd run: {bare:.2f} s alone, {statistics.mean(two):.2f} s two at once "
          f"(2 cores give {2 * bare / statistics.mean(two):.2f}x; load {load_before} "
          f"-> {loadavg()})")
    with tempfile.TemporaryDirectory() as tmp:
        for label, workers in (("local, 1 worker", 1), ("local, 2 workers", 2)):
            folder = os.path.join(tmp, f"w{workers}")
            before = loadavg()
            start = time.time()
            subprocess.run([TUNE, "run", SPEC, "--workers", str(workers), "--dir", folder,
                            "--jointd", jointd, "--plugin-dir", plugins], check=True,
                           stdout=subprocess.DEVNULL)
            end = time.time()
            rows.append((label, workers, end - start, before, breakdown(
                spec, f"journal:{folder}/journal.log", start, end)))
        folder = os.path.join(tmp, "slurm")
        before = loadavg()
        done = subprocess.run([os.path.join(REPO, "scripts", "slurm-test.sh"), build],
                              env=dict(os.environ, STUDY=SPEC, TRIALS=str(spec.trials),
                                       STORAGES="journal", NO_KILL="1", KEEP_STUDY=folder),
                              capture_output=True, text=True)
        if done.returncode != 0:
            print(done.stdout + done.stderr, file=sys.stderr)
            return 1
        wall = float(re.search(r"submit --wait took ([\d.]+) s", done.stdout).group(1))
        end = os.path.getmtime(os.path.join(folder, "summary.md"))
        rows.append(("Slurm, 2-task array", 2, wall, before, breakdown(
            spec, f"journal:{folder}/journal.log", end - wall, end)))
    print(f"\n{spec.trials} trials of {motion.name} ({motion.duration_s:g} s simulated); "
          f"bare run {bare:.2f} s\n")
    print("| backend | wall [s] | trials/min | per trial over bare | start-up [s] | jointd [s] "
          "| bookkeeping [s] | sampling, tell [s] | between trials [s] | end [s] | load |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, workers, wall, before, b in rows:
        per_trial = wall * workers / b["trials"]
        print(f"| {label} | {wall:.1f} | {60 * b['trials'] / wall:.1f} | "
              f"{100 * (per_trial - bare) / bare:+.0f} % | {b['start']:.1f} | {b['jointd']:.2f} | "
              f"{b['bookkeeping']:.3f} | {b['sampling']:.3f} | {b['between']:.3f} | "
              f"{b['end']:.1f} | {before} |")
    print(f"\n2 workers against 1: {rows[0][2] / rows[1][2]:.2f}x; load now {loadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
