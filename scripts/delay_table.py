#!/usr/bin/env python3
"""Tables of scripts/delay-experiments.sh's reports (docs/results.md, section 14).

  scripts/delay_table.py RESULTS

Steady state = the report's steady_rms_deg (last 3 cycles), both legs' mean, degrees; the pitch
mean square is the mean of the six pitch joints' squared steady RMS. The sweep's best queue is the
one of the smallest pitch mean square; the plateau is every queue within 1 % of it. The stepping
gaits' steady state is cycles 40-59 of 60 instead (the root of the mean of the squared cycle RMS):
stepping's cycle RMS scatters by about 30 %.
"""
import json
import math
import pathlib
import re
import sys

JOINTS = ("hip_pitch", "knee_pitch", "ankle_pitch")
ROLLS = ("hip_roll", "ankle_roll")
KINDS = tuple(j.split("_")[0] for j in JOINTS)


def load(path):
    r = json.loads(path.read_text())
    steady = {j["name"]: j["steady_rms_deg"] for j in r["joints"]}
    legs = {k: (steady[f"l_{k}"] + steady[f"r_{k}"]) / 2 for k in JOINTS}
    pms = sum(steady[f"{s}_{k}"] ** 2 for s in "lr" for k in JOINTS) / 6
    delays = {d["joint"]: d for d in r.get("delay_estimates", [])}
    late = {}
    for j in r["joints"]:
        cycles = j["cycle_rms_deg"][40:60]
        late[j["name"]] = math.sqrt(sum(c * c for c in cycles) / len(cycles)) if cycles else None
    return {"legs": legs, "pms": pms, "fell": r["fell"], "delays": delays, "late": late}


def estimates(run):
    """The measured delay per pitch joint, 'l/r' when the legs differ, '-' for a leg without one
    (on auto: no answer identified, the learner's default in use)."""
    out = []
    for k in JOINTS:
        pair = [run["delays"].get(f"{s}_{k}") for s in "lr"]
        if pair == [None, None]:
            out.append("-")
            continue
        ticks = ["-" if p is None else str(p["delay_ticks"]) for p in pair]
        conf = min(p["confidence"] for p in pair if p is not None)
        out.append(ticks[0] if ticks[0] == ticks[1] else f"{ticks[0]}/{ticks[1]}")
        out[-1] += f" ({conf:.2f})"
    return out


def sweep(runs):
    print("## Sweep: the crouch, 19 cycles; knee steady RMS (deg) per queue, fall marked\n")
    pattern = re.compile(r"sweep-bus(\d+)-(.+)-q(\w+)$")
    table = {}
    for name, run in runs.items():
        m = pattern.match(name)
        if m:
            table.setdefault((int(m[1]), m[2]), {})[m[3]] = run
    if not table:
        return
    queues = sorted({q for row in table.values() for q in row if q != "auto"}, key=int)
    print("| bus (each way) | learner | " + " | ".join(queues) +
          " | best (pitch m.s.) | plateau (1 %) | auto: hip, knee, ankle (confidence) | auto knee |")
    print("|---|---|" + "---|" * len(queues) + "---|---|---|---|")
    for (bus, learner), row in sorted(table.items()):
        cells = []
        for q in queues:
            run = row.get(q)
            cells.append("" if run is None else
                         f"{run['legs']['knee_pitch']:.3f}" + (" (fell)" if run["fell"] else ""))
        swept = {q: row[q] for q in queues if q in row and not row[q]["fell"]}
        best = min(swept, key=lambda q: swept[q]["pms"]) if swept else "-"
        plateau = [q for q in swept if swept[q]["pms"] <= swept[best]["pms"] * 1.01] if swept else []
        span = f"{min(plateau, key=int)}–{max(plateau, key=int)}" if plateau else "-"
        auto = row.get("auto")
        auto_cells = ", ".join(estimates(auto)) if auto else "-"
        auto_knee = (f"{auto['legs']['knee_pitch']:.3f}" + (" (fell)" if auto["fell"] else "")
                     if auto else "-")
        print(f"| {bus} | {learner} | " + " | ".join(cells) +
              f" | {best} | {span} | {auto_cells} | {auto_knee} |")
    print()


def per_joint(runs):
    print("## Per joint: the leak-free FAM, one joint pair's queue swept, the others' at 12; "
          "that joint's steady RMS (deg, both legs' mean)\n")
    pattern = re.compile(r"joint-bus(\d+)-(hip|knee|ankle)-q(\d+)$")
    table = {}
    for name, run in runs.items():
        m = pattern.match(name)
        if m:
            table.setdefault((int(m[1]), m[2]), {})[int(m[3])] = run
    if not table:
        return
    queues = sorted({q for row in table.values() for q in row})
    print("| bus (each way) | joint | " + " | ".join(str(q) for q in queues) +
          " | best | plateau (1 %) | measured on auto (confidence) | on auto |")
    print("|---|---|" + "---|" * len(queues) + "---|---|---|---|")
    for (bus, kind), row in sorted(table.items(), key=lambda i: (i[0][0], KINDS.index(i[0][1]))):
        joint = f"{kind}_pitch"
        auto = runs.get(f"joint-bus{bus}-all-qauto")
        rms = {q: row[q]["legs"][joint] for q in row if not row[q]["fell"]}
        cells = [f"{row[q]['legs'][joint]:.4f}" + (" (fell)" if row[q]["fell"] else "")
                 if q in row else "" for q in queues]
        best = min(rms, key=rms.get) if rms else "-"
        plateau = [q for q in rms if rms[q] <= rms[best] * 1.01] if rms else []
        span = f"{min(plateau)}–{max(plateau)}" if plateau else "-"
        measured = estimates(auto)[JOINTS.index(joint)] if auto else "-"
        on_auto = f"{auto['legs'][joint]:.4f}" if auto else "-"
        print(f"| {bus} | {kind} | " + " | ".join(cells) +
              f" | {best} | {span} | {measured} | {on_auto} |")
    print()


def hand_vs_auto(runs):
    print("## Hand-set (12 ticks) against auto; steady RMS (deg), both legs' mean\n")
    print("| motion | learner | delay | hip | knee | ankle | pitch mean square | "
          "auto vs hand (pitch m.s.) | measured (confidence) | robot |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for motion in ("crouch", "load", "walk"):
        off = runs.get(f"auto-{motion}-off")
        if off:
            l = off["legs"]
            print(f"| {motion} | off | | {l['hip_pitch']:.4f} | {l['knee_pitch']:.4f} | "
                  f"{l['ankle_pitch']:.4f} | {off['pms']:.4f} | | | "
                  f"{'falls' if off['fell'] else 'stands'} |")
        for learner in ("fam", "ilc"):
            hand = runs.get(f"auto-{motion}-{learner}-q12")
            auto = runs.get(f"auto-{motion}-{learner}-qauto")
            for label, run in (("12", hand), ("auto", auto)):
                if run is None:
                    continue
                l = run["legs"]
                ratio = (f"{100 * (auto['pms'] / hand['pms'] - 1):+.1f} %"
                         if label == "auto" and hand else "")
                print(f"| {motion} | {learner} | {label} | {l['hip_pitch']:.4f} | "
                      f"{l['knee_pitch']:.4f} | {l['ankle_pitch']:.4f} | {run['pms']:.4f} | "
                      f"{ratio} | {', '.join(estimates(run))} | "
                      f"{'falls' if run['fell'] else 'stands'} |")
    print()


def gaits(runs):
    print("## The eight stepping gaits, 60 cycles: hand-set (12 ticks) against auto; RMS over "
          "cycles 40-59 (deg), both legs' mean\n")
    print("| gait (period s, sway, lift deg) | learner | " +
          " | ".join(f"{k}, 12 → auto" for k in JOINTS + ROLLS) +
          " | pitch mean square, auto vs 12 | measured on auto (confidence) | robot |")
    print("|---|---|" + "---|" * (len(JOINTS + ROLLS) + 3))
    pattern = re.compile(r"gaits-(\d+)-(\d+)-(\d+)-(fam|ilc)-q12$")
    for name in sorted(runs):
        m = pattern.match(name)
        auto = runs.get(name.replace("-q12", "-qauto")) if m else None
        if not auto:
            continue
        hand = runs[name]
        if any(None in (hand["late"].get(f"{s}_{k}"), auto["late"].get(f"{s}_{k}"))
               for s in "lr" for k in JOINTS + ROLLS):
            continue
        legs = {label: {k: (run["late"][f"l_{k}"] + run["late"][f"r_{k}"]) / 2 for k in JOINTS + ROLLS}
                for label, run in (("hand", hand), ("auto", auto))}
        pms = {label: sum(run["late"][f"{s}_{k}"] ** 2 for s in "lr" for k in JOINTS) / 6
               for label, run in (("hand", hand), ("auto", auto))}
        cells = [f"{legs['hand'][k]:.3f} → {legs['auto'][k]:.3f} "
                 f"({100 * (legs['auto'][k] / legs['hand'][k] - 1):+.0f} %)" for k in JOINTS + ROLLS]
        robot = "/".join("falls" if r["fell"] else "stands" for r in (hand, auto))
        print(f"| {m[1]}, {m[2]}, {m[3]} | {m[4]} | " + " | ".join(cells) +
              f" | {100 * (pms['auto'] / pms['hand'] - 1):+.0f} % | {', '.join(estimates(auto))} | "
              f"{robot} |")
    print()


def main():
    folder = pathlib.Path(sys.argv[1])
    runs = {p.stem: load(p) for p in sorted(folder.glob("*.json"))}
    sweep(runs)
    per_joint(runs)
    hand_vs_auto(runs)
    gaits(runs)


if __name__ == "__main__":
    main()
