#!/usr/bin/env python3
"""The tables of scripts/self-tuning-experiments.sh from its reports (RESULTS/<run>.json).

Steady state is the report's (the last 3 cycles' RMS), the mean of the two legs, degrees;
"c40-59" is the RMS over cycles 40-59 of a 60-cycle run (the root of the mean of the squared cycle
RMS), per joint of the left leg as docs/results.md's section 6 gives it.
"""
import json
import math
import sys
from pathlib import Path

PITCH = ("hip_pitch", "knee_pitch", "ankle_pitch")
LEG = PITCH + ("hip_roll", "ankle_roll")


def load(out, name):
    path = out / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def joint(report, name):
    return next(j for j in report["joints"] if j["name"] == name)


def steady(report, pitch):
    return sum(joint(report, f"{s}_{pitch}")["steady_rms_deg"] for s in "lr") / 2


def late(report, name, first=40, last=60):
    cycles = joint(report, name)["cycle_rms_deg"][first:last]
    return math.sqrt(sum(c * c for c in cycles) / len(cycles)) if cycles else float("nan")


def fell(report):
    return "falls" if report["fell"] else "stands"


def steady_table(out, names):
    print("| run | hip | knee | ankle | robot |")
    print("|---|---|---|---|---|")
    for name in names:
        r = load(out, name)
        if r is None:
            continue
        print(f"| {name} | " + " | ".join(f"{steady(r, p):.4f}" for p in PITCH) + f" | {fell(r)} |")
    print()


def gaits(out):
    print("Eight gaits, 60 cycles, RMS over cycles 40-59 (left leg, deg): off / default FAM / "
          "fading leak; the worst of the fading leak against off over both legs' pitch joints.")
    print()
    print("| gait (period s, sway, lift deg) | " + " | ".join(LEG) + " | fading worst vs off |")
    print("|---|" + "---|" * (len(LEG) + 1))
    for period in (6, 7):
        for sway in (5, 6):
            for lift in (4, 6):
                name = f"gait-{period}-{sway}-{lift}"
                runs = [load(out, f"{name}-{k}") for k in ("off", "fam", "fading")]
                if None in runs:
                    continue
                cells = [" / ".join(f"{late(r, 'l_' + j):.3f}" for r in runs) for j in LEG]
                worst = max(late(runs[2], f"{s}_{p}") / late(runs[0], f"{s}_{p}")
                            for s in "lr" for p in PITCH)
                falls = " (a fall)" if any(r["fell"] for r in runs) else ""
                print(f"| {period}, {sway}, {lift} | " + " | ".join(cells) +
                      f" | {100 * (worst - 1):+.0f} %{falls} |")
    print()


def rolls_learning(out):
    print("The fading leak learning the pitch joints only, the pitch joints' FAM on the rolls too, "
          "and the rolls with their own (fam-fading-rolls.yaml): the worst leg joint of both legs "
          "against off, RMS over cycles 40-59 (deg), and how many of the ten leg joints are not "
          "below off.")
    print()
    print("| gait (period s, sway, lift deg) | pitch joints learn | the rolls learn too | "
          "the rolls' own FAM |")
    print("|---|---|---|---|")
    kinds = ("fading", "fading-rolls", "rolls-own")
    for period in (6, 7):
        for sway in (5, 6):
            for lift in (4, 6):
                name = f"gait-{period}-{sway}-{lift}"
                off = load(out, f"{name}-off")
                runs = [load(out, f"{name}-{k}") for k in kinds]
                if off is None or None in runs:
                    continue
                cells = []
                for r in runs:
                    changes = [(late(r, f"{s}_{j}") - late(off, f"{s}_{j}"), f"{s}_{j}")
                               for s in "lr" for j in LEG]
                    worst = max(changes)
                    above = sum(1 for change, _ in changes if not change < 0)
                    cells.append("falls" if r["fell"] else
                                 f"{worst[1]} {worst[0]:+.3f} ({above} of 10 not below)")
                print(f"| {period}, {sway}, {lift} | " + " | ".join(cells) + " |")
    print()
    print("The rolls' own FAM, RMS over cycles 40-59 (deg), learning off / the rolls' own FAM, "
          "both legs (left, right).")
    print()
    print("| gait (period s, sway, lift deg) | " +
          " | ".join(f"{s}_{j}" for j in ("hip_roll", "ankle_roll", "knee_pitch") for s in "lr") +
          " |")
    print("|---|" + "---|" * 6)
    for period in (6, 7):
        for sway in (5, 6):
            for lift in (4, 6):
                name = f"gait-{period}-{sway}-{lift}"
                runs = [load(out, f"{name}-{k}") for k in ("off", "rolls-own")]
                if None in runs:
                    continue
                cells = [" / ".join(f"{late(r, f'{s}_{j}'):.3f}" for r in runs)
                         for j in ("hip_roll", "ankle_roll", "knee_pitch") for s in "lr"]
                print(f"| {period}, {sway}, {lift} | " + " | ".join(cells) + " |")
    print()


def slowdown(out):
    off = load(out, "crouch-off-long")
    print("60 crouch cycles: knee over cycles 40-59 (deg), smallest balance margin (mm), "
          "slow-downs and roll-backs.")
    print()
    print("| run | knee c40-59 | vs off | hip c40-59 | ankle c40-59 | smallest margin | "
          "slowdowns | rollbacks | robot |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in ("crouch-off-long", "paper-supervised-long", "paper-slowed-long",
                 "paper-slowed-all-long"):
        r = load(out, name)
        if r is None:
            continue
        knee = late(r, "l_knee_pitch")
        versus = f"{100 * (knee / late(off, 'l_knee_pitch') - 1):+.1f} %" if off else "–"
        margin = r.get("balance", {}).get("min_margin_mm", float("nan"))
        sup = r.get("supervisor", {})
        print(f"| {name} | {knee:.3f} | {versus} | {late(r, 'l_hip_pitch'):.3f} | "
              f"{late(r, 'l_ankle_pitch'):.3f} | {margin:.1f} | {sup.get('slowdowns', '–')} | "
              f"{sup.get('rollbacks', '–')} | {fell(r)} |")
    print()
    print("The default FAM and the ILC as configured (the slow-down on) and with each opt-in "
          "trigger: steady state, the largest change of a pitch joint's against the same run with "
          "the slow-down off (max_slowdown 0), and the halvings.")
    print()
    print("| run | hip | knee | ankle | largest change | slowdowns |")
    print("|---|---|---|---|---|---|")
    for motion in ("crouch", "load", "walk"):
        for learner in ("fam", "ilc"):
            plain = load(out, f"{motion}-{learner}-unslowed")
            for variant in ("", "-rise", "-shrink"):
                slowed = load(out, f"{motion}-{learner}{variant}")
                if plain is None or slowed is None:
                    continue
                change = max(abs(steady(slowed, p) / steady(plain, p) - 1) for p in PITCH)
                label = f"{motion} {learner}" + (f", slow_on_{variant[1:]}" if variant else "")
                print(f"| {label} | " + " | ".join(f"{steady(slowed, p):.4f}" for p in PITCH) +
                      f" | {100 * change:.2f} % | {slowed['supervisor'].get('slowdowns', '–')} |")
    print()


def main():
    out = Path(sys.argv[1])
    steady_table(out, ["crouch-off", "crouch-fam", "crouch-fam-noleak", "crouch-fam-fading",
                       "crouch-fam-fading-rolls", "load-off", "load-fam", "load-fam-fading"])
    gaits(out)
    rolls_learning(out)
    slowdown(out)


if __name__ == "__main__":
    main()
