#!/usr/bin/env python3
"""Tables and figures of the experiments (docs/results.md) from the folder scripts/experiments.sh
writes: RESULTS/tables.md and RESULTS/figures/*.{png,svg}.

    python3 scripts/plot_results.py RESULTS [--runs-wall-s SECONDS]

Steady state is what the daemon reports: the RMS over the last 3 of 19 cycles.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

JOINTS = ["hip_pitch", "knee_pitch", "ankle_pitch"]
LABELS = {"hip_pitch": "hip pitch", "knee_pitch": "knee pitch", "ankle_pitch": "ankle pitch"}
COLOURS = {"hip_pitch": "tab:blue", "knee_pitch": "tab:red", "ankle_pitch": "tab:green"}
# The paper's Table 1 (RMS error in degrees) and its knee-only knee RMS (section 4).
PAPER_WITHOUT = {"hip_pitch": 0.34, "knee_pitch": 2.85, "ankle_pitch": 0.19}
PAPER_WITH = {"hip_pitch": 0.30, "knee_pitch": 1.87, "ankle_pitch": 0.17}
PAPER_KNEE_ONLY_KNEE = 1.93
LOAD_CYCLE = 5  # the payload arrives at 42 s: the start of cycle 5, after five cycles
GAIT_STRIDES = 16  # the walk's figures show strides 16-18: learned, before FAM and ILC fall
RECOVERED = 1.10  # back within 10 % of the pre-load RMS


class Run:
    """One run's report.json (and, on demand, its telemetry.csv)."""

    def __init__(self, folder):
        self.folder = folder
        with open(os.path.join(folder, "report.json")) as f:
            self.report = json.load(f)
        self.joints = {j["name"]: j for j in self.report["joints"]}

    def steady(self, joint, side="l"):
        return self.joints[f"{side}_{joint}"]["steady_rms_deg"]

    def overall(self, joint, side="l"):
        return self.joints[f"{side}_{joint}"]["rms_deg"]

    def cycles(self, joint, side="l"):
        return self.joints[f"{side}_{joint}"]["cycle_rms_deg"]

    def pitch_ms(self):
        """Mean square of the steady RMS over the six pitch joints (deg^2)."""
        values = [self.steady(j, s) ** 2 for j in JOINTS for s in "lr"]
        return sum(values) / len(values)

    def fell(self):
        return bool(self.report["fell"])

    def max_tilt(self):
        return max(c["max_tilt_deg"] for c in self.report["cycle_summary"])

    def fall_cycle(self):
        for c in self.report["cycle_summary"]:
            if c["max_tilt_deg"] > 34:
                return c["cycle"]
        return None

    def telemetry(self, columns):
        """time (s) and the named columns of telemetry.csv (NaN where a row leaves one empty)."""
        time, data = [], {c: [] for c in columns}
        with open(os.path.join(self.folder, "telemetry.csv")) as f:
            reader = csv.DictReader(f)
            for row in reader:
                time.append(float(row["time_s"]))
                for c in columns:
                    data[c].append(float(row[c]) if row[c] else math.nan)
        return time, data

    def balance_before_fall(self):
        """The balance cycles before the robot fell (all of them if it did not)."""
        cycles = self.report["balance"]["cycles"]
        fall = self.fall_cycle()
        return cycles if fall is None else cycles[:fall]


class Results:
    def __init__(self, root):
        self.root = root
        self.cache = {}

    def __getitem__(self, name):
        if name not in self.cache:
            self.cache[name] = Run(os.path.join(self.root, name))
        return self.cache[name]

    def sweep(self, name):
        """(value, run) of a sweep, in numeric order."""
        folder = os.path.join(self.root, name)
        values = sorted(os.listdir(folder), key=float)
        return [(float(v), self[f"{name}/{v}"]) for v in values]


def fmt(x, digits=3):
    """Three decimals, or three significant digits for the small values learning reaches."""
    return f"{x:.{digits}f}" if abs(x) >= 0.1 or x == 0 else f"{x:.{digits}g}"


def change(new, old):
    percent = 100.0 * (new - old) / old
    if percent >= 100:
        return f"x{new / old:.1f}"
    return f"{percent:+.0f} %" if abs(percent) < 99 else f"{percent:+.2f} %"


def status(run):
    if run.fell():
        return f"**fell** (cycle {run.fall_cycle()})"
    return f"stood (max tilt {run.max_tilt():.1f}°)"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


# --- tables ---------------------------------------------------------------------------------------


def table_1(r):
    off, fam, paper = r["crouch-off"], r["crouch-fam"], r["crouch-fam-paper"]
    rows = []
    for j in JOINTS:
        row = [LABELS[j]]
        for run in (off, fam, paper):
            left, right = run.steady(j, "l"), run.steady(j, "r")
            row += [f"{fmt(left)} / {fmt(right)} / {fmt((left + right) / 2)}"]
        row += [fmt(PAPER_WITHOUT[j], 2), fmt(PAPER_WITH[j], 2)]
        row += [change(fam.steady(j), off.steady(j))]
        rows.append(row)
    rows.append(["pitch mean square (deg²)", fmt(off.pitch_ms()), fmt(fam.pitch_ms()),
                 fmt(paper.pitch_ms()), "", "", change(fam.pitch_ms(), off.pitch_ms())])
    rows.append(["robot", status(off), status(fam), status(paper), "", "", ""])
    text = "### Table 1: crouch, steady-state RMS error (deg), left / right / mean\n\n"
    text += table(["joint", "FAM off", "FAM default", "FAM paper-literal", "paper without FAM",
                   "paper with FAM", "default vs off"], rows)
    text += "\nOver all 19 cycles (RMS of the whole run, deg, left leg):\n\n"
    rows = [[LABELS[j], fmt(off.overall(j)), fmt(fam.overall(j)), fmt(paper.overall(j))]
            for j in JOINTS]
    return text + table(["joint", "FAM off", "FAM default", "FAM paper-literal"], rows)


def steady_rows(r, names):
    rows = []
    for label, name in names:
        run = r[name]
        rows.append([label] + [fmt(run.steady(j)) for j in JOINTS]
                    + [fmt(run.pitch_ms()), status(run)])
    return rows


STEADY_HEADER = ["run", "hip", "knee", "ankle", "pitch mean square (deg²)", "robot"]


def table_knee_only(r):
    text = "### Knee-only FAM (coevolution), steady-state RMS (deg, left leg)\n\n"
    text += table(STEADY_HEADER, steady_rows(r, [
        ("FAM off", "crouch-off"), ("default FAM on hip, knee, ankle", "crouch-fam"),
        ("default FAM on the knees only", "crouch-fam-knee"),
        ("paper's FAM on hip, knee, ankle", "crouch-fam-paper"),
        ("paper's FAM on the knees only", "crouch-fam-paper-knee")]))
    return text + f"\nThe paper: knee {PAPER_WITH['knee_pitch']}° with FAM on all three, " \
                  f"{PAPER_KNEE_ONLY_KNEE}° on the knee only.\n"


def table_no_queue(r):
    text = "### No actuator activity queue, steady-state RMS (deg, left leg)\n\n"
    return text + table(STEADY_HEADER, steady_rows(r, [
        ("FAM off", "crouch-off"), ("default FAM, 12-tick queue", "crouch-fam"),
        ("default FAM, no queue", "crouch-fam-noqueue"),
        ("default FAM without leak, 12-tick queue", "crouch-fam-noleak"),
        ("default FAM without leak, no queue", "crouch-fam-noleak-noqueue"),
        ("paper's FAM, 12-tick queue", "crouch-fam-paper"),
        ("paper's FAM, no queue", "crouch-fam-paper-noqueue"),
        ("paper's FAM at alpha 0.1, 12-tick queue", "sweep-delay-paper/12"),
        ("paper's FAM at alpha 0.1, no queue", "sweep-delay-paper/0")]))


def table_sweep(r, name, title, parameter):
    off = r["crouch-off"]
    rows = []
    for value, run in r.sweep(name):
        rows.append([f"{value:g}"] + [fmt(run.steady(j)) for j in JOINTS]
                    + [fmt(run.pitch_ms()), change(run.pitch_ms(), off.pitch_ms()), status(run)])
    text = f"### {title}, steady-state RMS (deg, left leg)\n\n"
    return text + table([parameter, "hip", "knee", "ankle", "pitch mean square (deg²)",
                         "vs FAM off", "robot"], rows)


def load_effect(run, joint):
    rms = run.cycles(joint)
    before = rms[LOAD_CYCLE - 1]
    after = rms[LOAD_CYCLE]
    back = None
    for c in range(LOAD_CYCLE, len(rms)):
        if rms[c] <= RECOVERED * before:
            back = c - LOAD_CYCLE
            break
    return before, after, back


def table_load(r):
    rows = []
    for label, name in (("FAM off", "load-off"), ("default FAM", "load-fam")):
        run = r[name]
        for j in JOINTS:
            before, after, back = load_effect(run, j)
            rows.append([label, LABELS[j], fmt(before), fmt(after), change(after, before),
                         "—" if back is None else str(back), fmt(run.steady(j)), status(run)])
    text = "### 5 kg load at 42 s (start of cycle 5), RMS (deg, left leg)\n\n"
    text += table(["run", "joint", "cycle 4 (before)", "cycle 5 (loaded)", "jump",
                   "cycles until within 10 % of cycle 4", "steady state", "robot"], rows)
    return text + "\n'0 cycles': the loaded cycle itself is already within 10 % (or lower).\n"


def table_walk(r):
    text = "### Stepping in place, steady-state RMS (deg, left leg)\n\n"
    return text + table(STEADY_HEADER, steady_rows(r, [
        ("FAM off", "walk-off"), ("default FAM", "walk-fam"), ("paper's FAM", "walk-fam-paper")]))


def rms_of(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


def table_walk_long(r):
    """The long walks by thirds of 20 cycles: drift shows as a rising last third."""
    rows = []
    for label, name in (("FAM off", "walk-off-long"), ("default FAM", "walk-fam-long"),
                        ("default FAM, leak 0", "walk-fam-long-noleak")):
        run = r[name]
        row = [label]
        for j in JOINTS:
            rms = run.cycles(j)
            row.append(" / ".join(fmt(rms_of(rms[k:k + 20])) for k in (0, 20, 40)))
        rows.append(row + [status(run)])
    text = "### Stepping in place for 60 cycles: RMS over cycles 0-19 / 20-39 / 40-59 " \
           "(deg, left leg)\n\n"
    return text + table(["run", "hip", "knee", "ankle", "robot"], rows)


def table_pi(r):
    text = "### Poorly vs well-tuned knee PI, steady-state RMS (deg, left leg)\n\n"
    return text + table(STEADY_HEADER, steady_rows(r, [
        ("poor PI, FAM off", "crouch-off"), ("poor PI, default FAM", "crouch-fam"),
        ("tuned PI, FAM off", "crouch-tuned-off"), ("tuned PI, default FAM", "crouch-tuned-fam")]))


def table_guard(r):
    text = "### The supervisor, steady-state RMS (deg, left leg)\n\n"
    return text + table(STEADY_HEADER, steady_rows(r, [
        ("alpha 3 per cycle, supervisor on", "crouch-fam-fast"),
        ("alpha 3 per cycle, supervisor off", "crouch-fam-fast-noguard"),
        ("default FAM (rms_floor_deg 0.05)", "crouch-fam"),
        ("default FAM, floor 0.5 deg", "crouch-fam-floor05"),
        ("5 kg load, default FAM (floor 0.05)", "load-fam"),
        ("5 kg load, floor 0.5 deg", "load-fam-floor05"),
        ("paper's FAM, supervisor off (as the paper)", "crouch-fam-paper"),
        ("paper's FAM, supervisor on", "crouch-fam-paper-supervised")]))


BALANCE_RUNS = [
    ("crouch", [("learning off", "crouch-off"), ("default FAM", "crouch-fam"),
                ("ILC", "ilc-crouch"), ("paper's FAM", "crouch-fam-paper"),
                ("paper's FAM, no queue", "crouch-fam-paper-noqueue"),
                ("paper's FAM, supervised, 60 cycles", "crouch-fam-paper-supervised-long")]),
    ("5 kg load", [("learning off", "load-off"), ("default FAM", "load-fam"),
                   ("ILC", "ilc-load"), ("paper's FAM", "load-fam-paper"),
                   ("paper's FAM, no queue", "load-fam-paper-noqueue")]),
    ("stepping", [("learning off", "walk-off"), ("default FAM", "walk-fam"),
                  ("ILC", "ilc-walk"), ("paper's FAM", "walk-fam-paper"),
                  ("paper's FAM, no queue", "walk-fam-paper-noqueue")]),
]


def millimetres(x):
    """A margin to 0.1 mm; the edge itself (a rounding error either side) as 0.0."""
    return f"{x:.1f}" if abs(x) >= 0.05 else "0.0"


def table_balance(r):
    """Smallest margin, CoP excursion and time near the edge, until a fall."""
    rows = []
    for motion, runs in BALANCE_RUNS:
        for label, name in runs:
            run = r[name]
            cycles = run.balance_before_fall()
            steady = run.report["balance"]
            fall = run.fall_cycle()
            excursion = math.sqrt(sum(c["cop_excursion_mm"] ** 2 for c in cycles) / len(cycles))
            near = sum(c["near_edge_s"] for c in cycles) / len(cycles)
            rows.append([motion, label, millimetres(min(c["min_margin_mm"] for c in cycles)),
                         "fell" if fall is not None else millimetres(steady["steady_min_margin_mm"]),
                         f"{excursion:.2f}", f"{near:.2f}",
                         f"falls, cycle {fall}" if fall is not None else "stands"])
    return table(["motion", "run", "smallest margin (mm)", "steady smallest margin (mm)",
                  "CoP excursion (mm)", "near the edge (s per cycle)", "robot"], rows)


def table_acceptance(r):
    off = r["crouch-off"]
    rows = []
    for label, name, base in (("crouch", "crouch-fam", off), ("5 kg load", "load-fam", r["load-off"]),
                              ("walking", "walk-fam", r["walk-off"])):
        run = r[name]
        knee = 1 - run.steady("knee_pitch") / base.steady("knee_pitch")
        ms = 1 - run.pitch_ms() / base.pitch_ms()
        rows.append([label, f"{100 * knee:.1f} %", f"{100 * ms:.2f} %", status(run)])
    text = "### The default FAM against FAM off (steady state)\n\n"
    return text + table(["run", "knee RMS reduction", "pitch mean-square reduction", "robot"], rows)


def table_timing(r, names, runs_wall_s):
    total_sim = sum(r[n].report["simulated_s"] for n in names)
    total_wall = sum(r[n].report["wall_s"] for n in names)
    text = "### Run time\n\n"
    text += f"{len(names)} runs, {total_sim:.0f} s simulated in {total_wall:.0f} s of run wall time " \
            f"({total_sim / total_wall:.0f}x real time per run)"
    if runs_wall_s is not None:
        text += f"; the whole set took {runs_wall_s:.0f} s on the clock, two runs at a time"
    return text + ".\n"


# --- figures --------------------------------------------------------------------------------------


def save(fig, folder, name):
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(folder, f"{name}.{ext}"), dpi=110)
    plt.close(fig)


def errors_vs_time(run, title, folder, name, limit):
    columns = [f"l_{j}.error_rad" for j in JOINTS]
    time, data = run.telemetry(columns)
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for j, c in zip(JOINTS, columns):
        ax.plot(time, [math.degrees(v) for v in data[c]], lw=0.7, color=COLOURS[j],
                label=LABELS[j])
    ax.set_ylim(-limit, limit)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position error (deg)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    save(fig, folder, name)


def stride_bounds(run, first, count):
    """Where strides first .. first + count - 1 of a gait run (its cycles) begin, and the last ends
    (s)."""
    ends = [c["end_s"] for c in run.report["cycle_summary"]]
    if len(ends) < first + count:
        sys.exit(f"plot_results: {run.folder} has {len(ends)} strides, not {first + count}")
    return ends[first - 1:first + count]


def gait_strides(runs, title, folder, name, first, count=3):
    """The left leg's pitch joints over strides first .. first + count - 1 of each gait run (a
    column each): the angle desired (dashed) against measured, and the error beneath."""
    columns = [f"l_{j}.{v}_rad" for j in JOINTS for v in ("desired", "measured", "error")]
    fig, axes = plt.subplots(2, len(runs), figsize=(4.6 * len(runs) + 1.4, 6), sharex="col",
                             sharey="row", squeeze=False)
    for (label, run), (angle, error) in zip(runs, zip(*axes)):
        bounds = stride_bounds(run, first, count)
        begin, end = bounds[0], bounds[-1]
        time, data = run.telemetry(columns)
        rows = [i for i, t in enumerate(time) if begin < t <= end]
        t = [time[i] for i in rows]
        for j in JOINTS:
            deg = {v: [math.degrees(data[f"l_{j}.{v}_rad"][i]) for i in rows]
                   for v in ("desired", "measured", "error")}
            angle.plot(t, deg["desired"], "--", lw=0.9, color=COLOURS[j])
            angle.plot(t, deg["measured"], lw=0.9, color=COLOURS[j], label=LABELS[j])
            error.plot(t, deg["error"], lw=0.8, color=COLOURS[j], label=LABELS[j])
        for bound in bounds:
            for ax in (angle, error):
                ax.axvline(bound, color="k", lw=0.4, alpha=0.4)
        angle.set_title(f"{label}: strides {first}-{first + count - 1}", fontsize=9)
        angle.set_ylabel("angle (deg; dashed: desired)")
        error.set_ylabel("position error (deg)")
        error.set_xlabel("time (s)")
        for ax in (angle, error):
            ax.grid(alpha=0.3)
        angle.legend(fontsize=7, loc="upper right")
    fig.suptitle(title)
    save(fig, folder, name)


def gait_figures(r, folder):
    """The paper's figures 12 and 13 on the walking gait (section 13): the joints over three
    strides late in the walk, learning off and with the learners, before any of them fell."""
    gait_strides([("learning off", r["gait-off"])],
                 "Fig. 12: walking forward, learning off (left leg)", folder, "fig12_gait_off",
                 GAIT_STRIDES)
    gait_strides([("default FAM", r["gait-fam"]), ("ILC", r["gait-ilc"])],
                 "Fig. 13: walking forward with the learners (left leg)", folder,
                 "fig13_gait_learners", GAIT_STRIDES)


def rms_per_cycle(ax, run, style="-", suffix=""):
    for j in JOINTS:
        rms = run.cycles(j)
        ax.plot(range(len(rms)), rms, style, marker="o", ms=3, color=COLOURS[j],
                label=LABELS[j] + suffix)
    ax.set_xlabel("cycle (8 s crouch)")
    ax.set_ylabel("RMS error per cycle (deg)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")


def figure_rms(runs, title, folder, name, xlabel=None, mark_cycle=None):
    fig, ax = plt.subplots(figsize=(7, 4))
    styles = ["-", "--", ":"]
    for (run, suffix), style in zip(runs, styles):
        rms_per_cycle(ax, run, style, suffix)
    if xlabel:
        ax.set_xlabel(xlabel)
    if mark_cycle is not None:
        ax.axvline(mark_cycle - 0.5, color="k", lw=0.8)
        ax.text(mark_cycle - 0.4, ax.get_ylim()[1] * 0.7, "5 kg load", fontsize=8)
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=len(runs), loc="best", framealpha=0.6)
    save(fig, folder, name)


def sweep_panel(ax, r, name, off, parameter, title, log_x=False):
    """Steady-state RMS of each point of a sweep; dotted: FAM off; x: the robot fell."""
    points = r.sweep(name)
    values = [v for v, _ in points]
    for j in JOINTS:
        ax.plot(values, [run.steady(j) for _, run in points], "-o", ms=3, color=COLOURS[j],
                label=LABELS[j])
        ax.axhline(off.steady(j), color=COLOURS[j], ls=":", lw=0.8)
    fell = [v for v, run in points if run.fell()]
    if fell:
        top = max(run.steady("knee_pitch") for _, run in points)
        ax.plot(fell, [top] * len(fell), "kx", label="fell")
    ax.set_yscale("log")
    if log_x:
        ax.set_xscale("log")
        ax.set_xticks(values, [f"{v:g}" for v in values])
        ax.minorticks_off()
    ax.set_xlabel(parameter)
    ax.set_ylabel("steady-state RMS (deg)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)


def balance_figure(r, motion, runs, folder, name):
    """CoP trace (fore-aft) and each cycle's smallest margin, learning off against on."""
    fig, (trace, margin) = plt.subplots(2, 1, figsize=(9, 6))
    for (label, run_name), colour in zip(runs, ["black", "tab:red", "tab:blue"]):
        run = r[run_name]
        time, data = run.telemetry(["cop_x_mm"])
        trace.plot(time, data["cop_x_mm"], lw=0.5, color=colour, label=label)
        cycles = run.report["balance"]["cycles"]
        margin.plot(range(len(cycles)), [c["min_margin_mm"] for c in cycles], marker="o", ms=3,
                    color=colour, label=label)
    trace.set_xlabel("time (s)")
    trace.set_ylabel("CoP, fore-aft (mm)")
    trace.set_title(f"Balance, {motion}: centre of pressure under the pelvis")
    margin.set_xlabel("cycle")
    margin.set_ylabel("smallest margin (mm)")
    for ax in (trace, margin):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right")
    save(fig, folder, name)


def balance_figures(r, folder):
    for motion, runs in BALANCE_RUNS:
        balance_figure(r, motion, runs[:3], folder, "balance_" + runs[0][1].split("-")[0])


def figures(r, folder):
    os.makedirs(folder, exist_ok=True)
    balance_figures(r, folder)
    gait_figures(r, folder)
    off, fam = r["crouch-off"], r["crouch-fam"]
    limit = 1.1 * max(max(run.joints[f"l_{j}"]["max_deg"] for j in JOINTS) for run in (off, fam))
    errors_vs_time(off, "Fig. 6: joint position errors, crouch, FAM off", folder,
                   "fig06_crouch_errors_off", limit)
    errors_vs_time(fam, "Fig. 7: joint position errors, crouch, default FAM", folder,
                   "fig07_crouch_errors_fam", limit)
    figure_rms([(off, "")], "Fig. 8: RMS error per cycle, crouch, FAM off", folder,
               "fig08_crouch_rms_off")
    figure_rms([(fam, " (default)"), (r["crouch-fam-paper"], " (paper's)")],
               "Fig. 9: RMS error per cycle, crouch, FAM on", folder, "fig09_crouch_rms_fam")
    figure_rms([(r["load-off"], " off"), (r["load-fam"], " FAM")],
               "Fig. 10: 5 kg load at 42 s (40 s into the motion)", folder, "fig10_load",
               mark_cycle=LOAD_CYCLE)
    figure_rms([(r["crouch-fam-knee"], " (knee-only FAM)"), (fam, " (FAM on all three)")],
               "Fig. 11: RMS error per cycle, FAM on the knees only", folder, "fig11_knee_only")
    figure_rms([(r["walk-off"], "")], "Fig. 12: RMS error per cycle, stepping, FAM off", folder,
               "fig12_walk_off", xlabel="cycle (6 s step cycle)")
    figure_rms([(r["walk-fam"], "")], "Fig. 13: RMS error per cycle, stepping, default FAM",
               folder, "fig13_walk_fam", xlabel="cycle (6 s step cycle)")
    figure_rms([(r["walk-off-long"], " (off)"), (r["walk-fam-long"], " (default)"),
                (r["walk-fam-long-noleak"], " (leak 0)")],
               "Stepping for 60 cycles: FAM off, default FAM, default without forgetting", folder,
               "walk_long", xlabel="cycle (6 s step cycle)")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    sweep_panel(axes[0], r, "sweep-delay", off, "actuator queue length (50 Hz ticks)",
                "default FAM (dotted: FAM off)")
    sweep_panel(axes[1], r, "sweep-delay-paper", off, "actuator queue length (50 Hz ticks)",
                "paper's FAM at alpha 0.1 per update")
    save(fig, folder, "sweep-delay")
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    sweep_panel(axes[0][0], r, "sweep-phase-sets", off, "phase sets", "phase sets (default FAM)",
                True)
    sweep_panel(axes[0][1], r, "sweep-error-sets", off, "error sets", "error sets (default FAM)",
                True)
    sweep_panel(axes[1][0], r, "sweep-alpha", off, "alpha per cycle",
                "alpha (default FAM, per cycle)", True)
    sweep_panel(axes[1][1], r, "sweep-alpha-paper", off, "alpha per update",
                "alpha (paper's FAM, per 50 Hz update)", True)
    save(fig, folder, "sensitivity")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="the folder scripts/experiments.sh wrote")
    parser.add_argument("--runs-wall-s", type=float, help="wall time of the whole set, for the table")
    args = parser.parse_args()
    r = Results(args.results)
    names = []
    for dirpath, _, files in os.walk(args.results):
        if "report.json" in files:
            names.append(os.path.relpath(dirpath, args.results))
    if not names:
        sys.exit(f"plot_results: no report.json under {args.results}")
    parts = [
        "# Experiment results\n\nGenerated by scripts/plot_results.py from the runs of "
        "scripts/experiments.sh. RMS in degrees; steady state = the last 3 of 19 cycles; "
        "'pitch mean square' = mean of the squared steady-state RMS of the six hip, knee and "
        "ankle pitch joints.\n",
        table_acceptance(r), table_1(r), table_knee_only(r), table_no_queue(r),
        table_sweep(r, "sweep-delay", "Actuator-delay sweep (default FAM)", "queue (ticks)"),
        table_sweep(r, "sweep-delay-paper", "Actuator-delay sweep (paper's FAM, alpha 0.1)",
                    "queue (ticks)"),
        table_load(r), table_walk(r), table_walk_long(r), table_pi(r),
        table_sweep(r, "sweep-phase-sets", "Phase sets (default FAM)", "phase sets"),
        table_sweep(r, "sweep-error-sets", "Error sets (default FAM)", "error sets"),
        table_sweep(r, "sweep-alpha", "Alpha per cycle (default FAM)", "alpha"),
        table_sweep(r, "sweep-alpha-paper", "Alpha per update (paper's FAM)", "alpha"),
        table_guard(r), table_balance(r), table_timing(r, sorted(names), args.runs_wall_s),
    ]
    with open(os.path.join(args.results, "tables.md"), "w") as f:
        f.write("\n".join(parts))
    figures(r, os.path.join(args.results, "figures"))
    print(f"plot_results: {os.path.join(args.results, 'tables.md')} and "
          f"{len(os.listdir(os.path.join(args.results, 'figures')))} figure files")


if __name__ == "__main__":
    main()
