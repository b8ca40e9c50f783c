#!/usr/bin/python3
"""A stand-in for jointd in the tool's tests: --describe prints two plugins' declarations; a run
scores the config's fam.alpha (knee RMS |alpha - 0.7| + 0.1, hip roll 0.1 worse than learning
off above alpha 1.2 and in (0.72, 0.8], falls above alpha 1.8, fails at exactly 1.5) and writes
a report shaped like jointd's, after $FAKE_JOINTD_RUN_S seconds (a trial long enough to kill
its worker in); --check refuses a config that is no YAML or has a top-level key jointd's configs
have not."""
import argparse
import json
import os
import sys
import time

import yaml

DESCRIBE = {"plugins": [
    {"name": "fam", "summary": "fake", "rate": "trajectory", "path": "/fake/jointd_fam.so",
     "params": [
         {"name": "alpha", "type": "double", "unit": "", "min": 0, "max": 10, "default": 0.2,
          "doc": "", "runtime": True, "limit": False},
         {"name": "error_sets", "type": "int", "unit": "", "min": 2, "max": 128, "default": 64,
          "doc": "", "runtime": False, "limit": False},
         {"name": "alpha_mode", "type": "enum", "unit": "", "min": 0, "max": 1, "default": 0,
          "doc": "", "runtime": True, "limit": False, "choices": ["per_update", "per_cycle"]},
         {"name": "learning", "type": "bool", "unit": "", "min": 0, "max": 1, "default": 1,
          "doc": "", "runtime": True, "limit": False}]}],
    "refused": []}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--describe", action="store_true")
    p.add_argument("--check", action="store_true")
    p.add_argument("--config")
    p.add_argument("--lockstep", action="store_true")
    p.add_argument("--duration", type=float)
    p.add_argument("--steady-cycles", type=int, default=3)
    p.add_argument("--report")
    p.add_argument("--telemetry")
    p.add_argument("--log-level")
    p.add_argument("--plugin-dir", action="append")
    args = p.parse_args()
    if args.describe:
        print(json.dumps(DESCRIBE))
        return 0
    try:
        with open(args.config) as f:
            doc = yaml.safe_load(f) or {}
    except yaml.YAMLError as e:
        print(f"fake jointd: {args.config}: {e}", file=sys.stderr)
        return 2
    unknown = set(doc) - {"include", "joints", "daemon"}
    if unknown:
        print(f"fake jointd: {args.config}: unknown key {sorted(unknown)[0]}", file=sys.stderr)
        return 2
    if args.check:
        return 0
    time.sleep(float(os.environ.get("FAKE_JOINTD_RUN_S", "0")))
    fam = doc.get("joints", {}).get("settings", {}).get("learning", {}).get("fam")
    learning = fam is not None or "fam" in str(doc.get("include", ""))
    alpha = (fam or {}).get("alpha", 0.2)
    if alpha == 1.5:
        print("fake jointd: refused", file=sys.stderr)
        return 2
    knee = abs(alpha - 0.7) + 0.1 if learning else 2.0
    cycles = [knee * (1 + 4.0 / (c + 1)) for c in range(8)] if learning else [knee] * 8
    joints = [{"name": "l_knee_pitch", "steady_rms_deg": knee, "cycle_rms_deg": cycles},
              {"name": "l_hip_roll", "steady_rms_deg":
                  0.05 + (0.1 if alpha > 1.2 or 0.72 < alpha <= 0.8 else 0),
               "cycle_rms_deg": [0.05] * 8}]
    report = {"fell": alpha > 1.8, "joints": joints, "wall_s": 0.01,
              "simulated_s": args.duration, "config": args.config}
    with open(args.report, "w") as f:
        json.dump(report, f)
    if args.telemetry:
        open(args.telemetry, "w").write("t\n0\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
