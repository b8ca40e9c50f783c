#!/usr/bin/env python3
"""The Markdown tables of scripts/ilc-experiments.sh from its reports (RESULTS_DIR/<run>.json).

Steady state is the report's: the mean of the last 3 cycles' RMS, here averaged over both legs.
"Knee c20-end" is the range of the knee's cycle RMS from cycle 20 to the last: drift shows as a
wide range or a rising end.
"""
import json
import sys
from pathlib import Path

LEARNERS = [("off", "FAM off"), ("fam-paper", "FAM paper-literal"), ("fam", "FAM project default"),
            ("ilc", "ILC default")]
EXPERIMENTS = [("crouch", "crouch 8 s"), ("load", "5 kg load at 42 s"), ("walk", "walking"),
               ("crouch6", "crouch 6 s"), ("crouch10", "crouch 10 s"), ("noise", "crouch, σ 0.01°"),
               ("load-noise", "load, σ 0.01°")]
LEADS = [0, 4, 8, 12, 16, 20, 24]


def load(out, name):
    path = out / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def joint(report, pitch, key="steady_rms_deg"):
    values = [j[key] for j in report["joints"] if j["name"] in (f"l_{pitch}", f"r_{pitch}")]
    return sum(values) / len(values)


def knee_cycles(report):
    return next(j["cycle_rms_deg"] for j in report["joints"] if j["name"] == "l_knee_pitch")


def main():
    out = Path(sys.argv[1])
    print("| experiment | learner | knee | hip | ankle | knee vs off | knee c20–end | fell | cycles |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, title in EXPERIMENTS:
        off = load(out, f"{key}-off")
        for learner, label in LEARNERS:
            report = load(out, f"{key}-{learner}")
            if report is None:
                continue
            knee = joint(report, "knee_pitch")
            versus = f"{100 * (knee / joint(off, 'knee_pitch') - 1):+.1f} %" if off else "–"
            late = knee_cycles(report)[20:]
            span = f"{min(late):.3f}–{max(late):.3f}" if late else "–"
            print(f"| {title} | {label} | {knee:.3f} | {joint(report, 'hip_pitch'):.3f} | "
                  f"{joint(report, 'ankle_pitch'):.3f} | {versus} | {span} | "
                  f"{'yes' if report['fell'] else 'no'} | {report['cycles']} |")
    print()
    print("Lead sweep (36 cycles of the 8 s crouch; FAM: `actuator_delay_ticks`, ILC: "
          "`lead_ticks`): knee / hip / ankle steady RMS (deg), then the left knee's RMS in "
          "cycle 10 (how fast it learns), a fall marked.")
    print()
    print("| lead (ticks) | " + " | ".join(label for learner, label in LEARNERS[1:]) + " |")
    print("|---|" + "---|" * (len(LEARNERS) - 1))
    for ticks in LEADS:
        cells = []
        for learner, _ in LEARNERS[1:]:
            report = load(out, f"lead{ticks}-{learner}")
            if report is None:
                cells.append("–")
                continue
            cell = " / ".join(f"{joint(report, p):.3f}" for p in ("knee_pitch", "hip_pitch",
                                                                  "ankle_pitch"))
            cell += f"; c10 {knee_cycles(report)[10]:.3f}"
            cells.append(cell + (" (fell)" if report["fell"] else ""))
        print(f"| {ticks} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
