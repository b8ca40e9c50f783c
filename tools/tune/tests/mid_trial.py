"""Waits until a worker is mid-trial, for the kill tests: a trial RUNNING on a worker whose name
(the trial's `worker` attribute: host, pid, Slurm task) contains a given text, after at least one
trial has finished. Prints the trial's number and its worker's name, tab-separated.

    python3 mid_trial.py SPEC STORAGE_URL MATCH [TIMEOUT_S]
"""
from __future__ import annotations

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import optuna  # noqa: E402
from optuna.trial import TrialState  # noqa: E402

from jointd_tune.spec import load  # noqa: E402
from jointd_tune.storage import open_storage  # noqa: E402


def wait(spec_path: str, url: str, match: str, timeout_s: float = 300) -> tuple[int, str]:
    spec = load(spec_path, jointd="unused")
    deadline = time.monotonic() + timeout_s
    study = None
    while time.monotonic() < deadline:
        try:
            study = study or optuna.load_study(study_name=spec.name,
                                               storage=open_storage(url, spec.heartbeat))
        except KeyError:  # not created yet
            time.sleep(0.2)
            continue
        trials = study.get_trials(deepcopy=False)
        if any(t.state == TrialState.COMPLETE for t in trials):
            for t in trials:
                if t.state == TrialState.RUNNING and match in t.user_attrs.get("worker", ""):
                    return t.number, t.user_attrs["worker"]
        time.sleep(0.2)
    raise TimeoutError(f"no trial running on a worker matching {match!r} in {timeout_s:g} s")


if __name__ == "__main__":
    number, worker = wait(sys.argv[1], sys.argv[2], sys.argv[3],
                          float(sys.argv[4]) if len(sys.argv) > 4 else 300)
    print(f"{number}\t{worker}")
