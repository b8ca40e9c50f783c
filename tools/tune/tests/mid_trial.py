"""Holds a worker mid-trial, for the kill tests: once a trial of the study has finished, creates
the hold file that held_jointd.py waits on, waits until a trial's run is held there, and prints
that trial's number and its worker's name (the trial's `worker` attribute: host, pid, Slurm
task), tab-separated. The trial cannot end before the caller kills its worker (SIGKILL, scancel)
and releases the hold once that worker is gone, which lets the other workers' held runs go on.

    python3 mid_trial.py hold SPEC STORAGE_URL HOLD_FILE [TIMEOUT_S]
    python3 mid_trial.py release HOLD_FILE WORKER_PID [TIMEOUT_S]
"""
from __future__ import annotations

import os
import re
import sys
import time
from typing import Callable, Optional, TypeVar

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import optuna  # noqa: E402
from optuna.trial import FrozenTrial, TrialState  # noqa: E402

from jointd_tune.spec import load  # noqa: E402
from jointd_tune.storage import open_storage  # noqa: E402

Found = TypeVar("Found")


def poll(what: str, look: Callable[[], Optional[Found]], deadline: float) -> Found:
    while time.monotonic() < deadline:
        found = look()
        if found is not None:
            return found
        time.sleep(0.1)
    raise TimeoutError(f"{what}: not seen in time")


def hold(spec_path: str, url: str, hold_file: str, timeout_s: float = 300) -> tuple[int, str]:
    spec = load(spec_path, jointd="unused")
    deadline = time.monotonic() + timeout_s

    def study():
        try:
            return optuna.load_study(study_name=spec.name,
                                     storage=open_storage(url, spec.heartbeat))
        except KeyError:  # not created yet
            return None

    loaded = poll("the study", study, deadline)

    def trials(state: TrialState) -> list[FrozenTrial]:
        return [t for t in loaded.get_trials(deepcopy=False) if t.state == state]

    poll("a finished trial", lambda: trials(TrialState.COMPLETE) or None, deadline)
    open(hold_file, "w").close()
    def first_held() -> Optional[str]:
        try:
            with open(hold_file + ".held") as f:
                return f.readline().strip() or None
        except FileNotFoundError:
            return None

    pid = poll("a trial held", first_held, deadline)
    on_pid = re.compile(rf" pid {pid}(,|$)")
    trial = poll(f"the trial of worker pid {pid}", lambda: next(
        (t for t in trials(TrialState.RUNNING) if on_pid.search(t.user_attrs.get("worker", ""))),
        None), deadline)
    return trial.number, trial.user_attrs["worker"]


def release(hold_file: str, worker_pid: int, timeout_s: float = 60) -> None:
    """Removes the hold once the killed worker has exited (gone, or a zombie its parent has not
    reaped): its own held run must not go on, only the other workers'."""
    def gone():
        try:
            with open(f"/proc/{worker_pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] == "Z" or None
        except FileNotFoundError:
            return True

    poll(f"the exit of worker pid {worker_pid}", gone, time.monotonic() + timeout_s)
    os.remove(hold_file)


if __name__ == "__main__":
    timeout = [float(a) for a in sys.argv[5 if sys.argv[1] == "hold" else 4:]]
    if sys.argv[1] == "hold":
        number, worker = hold(*sys.argv[2:5], *timeout)
        print(f"{number}\t{worker}")
    else:
        release(sys.argv[2], int(sys.argv[3]), *timeout)
