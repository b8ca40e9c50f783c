"""The Optuna study behind a spec: its storage, its samplers, the trial function, the workers.

Every worker, a local process or a Slurm array task, runs `worker()` on the same storage; no other
coordination exists. Every trial of the study is queued once (`prepare`; Optuna pops a waiting
trial for one worker only), so parallel workers never run a trial twice, and the heartbeats
(storage.py) put a dead worker's trial back in the queue.
"""
from __future__ import annotations

import json
import math
import os
import re
import socket
import time
from typing import Any

import optuna
from optuna.trial import TrialState

from . import scoring
from .runner import MotionResult, run_motion
from .space import MOTION
from .spec import Spec
from .storage import open_storage

STEPS_PER_MOTION = 1000  # intermediate-value steps: motion index * this + cycle
IDLE_POLL_S = 0.5  # a worker with nothing queued looks again this often (a storage read)
SURPLUS = "surplus"  # user attribute of a trial created when the queue had just emptied


class Surplus(Exception):
    """Ends a trial that came from no queue entry: it is failed and counted nowhere."""

optuna.logging.set_verbosity(optuna.logging.WARNING)


def storage_url(spec: Spec, study_dir: str, override: str | None = None) -> str:
    return override or spec.storage or f"journal:{os.path.join(study_dir, 'journal.log')}"


def _constraints(trial: optuna.trial.FrozenTrial) -> list[float]:
    return [trial.user_attrs.get("constraint", 0.0)]


def sampler(spec: Spec, worker_index: int):
    seed = spec.seed + worker_index  # each worker its own stream, else they propose alike
    if spec.sampler == "grid":
        return optuna.samplers.GridSampler(spec.grid(), seed=seed)
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    constraints = _constraints if spec.objective.no_worse_than_off else None
    return optuna.samplers.TPESampler(seed=seed, constraints_func=constraints)


def pruner(spec: Spec):
    if spec.pruner_startup_trials is None:
        return optuna.pruners.NopPruner()
    # "Clearly bad": worse than three quarters of the trials at the same cycle.
    return optuna.pruners.PercentilePruner(75.0, n_startup_trials=spec.pruner_startup_trials)


def open_study(spec: Spec, url: str, worker_index: int = 0) -> optuna.Study:
    return optuna.create_study(study_name=spec.name, storage=open_storage(url, spec.heartbeat),
                               sampler=sampler(spec, worker_index), pruner=pruner(spec),
                               direction="minimize", load_if_exists=True)


def prepare(spec: Spec, study: optuna.Study) -> None:
    """Once per study, before its workers: every trial it runs, queued. The spec's enqueued
    points (e.g. the current defaults, to compare against) come first, then the grid's points or
    as many open trials (the sampler proposes their values) as make `trials`. Workers only pop
    the queue (atomically, in either storage), so the study runs exactly these trials, however
    many workers start or die. The spec's text is stored last, for the record and as the mark
    that the queue is complete."""
    if "spec" in study.user_attrs:
        return
    points = list(spec.enqueue)
    if spec.sampler == "grid":
        keys = list(spec.grid())
        grid = [{}]
        for key in keys:
            grid = [dict(p, **{key: v}) for p in grid for v in spec.grid()[key]]
        points += grid
    else:
        points += [{}] * (spec.trials - len(points))
    for point in points:
        study.enqueue_trial(point)
    study.set_user_attr("spec_path", spec.path)
    with open(spec.path) as f:
        study.set_user_attr("spec", f.read())


_FIELD = re.compile(r"\{([^{}:]+)(?::([^{}]*))?\}")


def run_dir_of(template: str, trial_number: int, motion: str, values: dict[str, Any]) -> str:
    """{trial}, {motion} and {PARAM} (e.g. {fam.alpha}) of the spec's run.dir, with a format."""
    fields = dict(values, trial=trial_number, motion=motion)

    def field(match):
        key, fmt = match.group(1), match.group(2) or ""
        if key not in fields:
            raise KeyError(f"run.dir: no field {{{key}}} (trial, motion, {', '.join(values)})")
        return format(fields[key], fmt)

    return _FIELD.sub(field, template)


def baseline(spec: Spec, study: optuna.Study, study_dir: str,
             folder: str = "baseline") -> dict[str, dict[str, float]]:
    """Steady RMS of every joint of each motion with learning off, run once and kept in the
    study. Workers that start together may each run it, each into its own folder: the runs are
    deterministic, so whichever stores it first stores the same figures."""
    if not spec.objective.no_worse_than_off:
        return {}
    if "baseline" in study.user_attrs:
        return study.user_attrs["baseline"]
    off, runs = {}, {}
    for motion in spec.motions.values():
        key = (motion.off, motion.duration_s)  # motions may share one learning-off run
        if key not in runs:
            off_motion = type(motion)(motion.name, motion.off, motion.duration_s)
            runs[key] = run_motion(spec, off_motion, [],
                                   os.path.join(study_dir, folder, motion.name), "learning off")
        result = runs[key]
        if not result.ok or result.fell:
            raise RuntimeError(f"the learning-off run of {motion.name} "
                               f"{'fell' if result.ok else 'failed: ' + result.error}")
        off[motion.name] = result.steady
    study.set_user_attr("baseline", off)
    return off


def _record(trial: optuna.Trial, result: MotionResult, score: float | None,
            joints: list[str]) -> None:
    trial.set_user_attr(f"{result.motion}.wall_s", round(result.wall_s, 3))
    trial.set_user_attr(f"{result.motion}.fell", result.fell)
    if score is not None:
        trial.set_user_attr(f"{result.motion}.score", score)
        for joint in joints:
            trial.set_user_attr(f"{result.motion}.{joint}", result.steady[joint])


def make_objective(spec: Spec, runs_dir: str, off: dict[str, dict[str, float]]):
    objective = spec.objective

    def run_trial(trial: optuna.Trial) -> float:
        # Not from the queue: another worker popped the last queued trial between this worker's
        # look at the queue and its ask (Trial.system_attrs is deprecated in 3.1).
        if "fixed_params" not in trial.study._storage.get_trial_system_attrs(trial._trial_id):
            trial.set_user_attr(SURPLUS, True)
            raise Surplus(f"trial {trial.number}: the queue was empty, it runs nothing")
        trial.set_user_attr("worker", worker_name())
        values = {p.key: p.suggest(trial) for p in spec.params}
        overrides = [(p, values[p.key]) for p in spec.params if p.kind != MOTION]
        motions = [values[MOTION]] if spec.tunes_motion else list(spec.motions)
        start = time.monotonic()
        weighted, weights, excess = 0.0, 0.0, -math.inf
        header = ", ".join(f"{k} = {v}" for k, v in values.items())
        try:
            for index, name in enumerate(motions):
                motion = spec.motions[name]
                result = run_motion(spec, motion, overrides,
                                    os.path.join(runs_dir, run_dir_of(spec.run_dir, trial.number,
                                                                      name, values)),
                                    f"trial {trial.number} of {spec.name}: {header}")
                if not result.ok or result.fell:
                    _record(trial, result, None, [])
                    trial.set_user_attr("fell", result.fell)
                    if not result.ok:
                        trial.set_user_attr("failed", f"{name}: {result.error}")
                    trial.set_user_attr("constraint", objective.fall_score)
                    return objective.fall_score
                score = scoring.motion_score(result, objective)
                _record(trial, result, score, objective.joints)
                if name in off:
                    worse, joint = scoring.worst_excess(result, off[name], objective.tolerance_deg)
                    trial.set_user_attr(f"{name}.worst_joint", joint)
                    trial.set_user_attr(f"{name}.excess_deg", worse)
                    excess = max(excess, worse)
                for cycle, value in enumerate(scoring.cycle_scores(result, objective)):
                    trial.report((weighted + motion.weight * value) / (weights + motion.weight),
                                 index * STEPS_PER_MOTION + cycle)
                weighted += motion.weight * score
                weights += motion.weight
                if index + 1 < len(motions) and trial.should_prune():
                    # Its later motions never ran, so it never showed it keeps the constraint:
                    # counted feasible, it would draw TPE to where pruned trials cluster.
                    trial.set_user_attr("constraint", max(excess, 0.0) + objective.tolerance_deg
                                        if off else 0.0)
                    raise optuna.TrialPruned(f"after {name}")
                trial.set_user_attr("constraint", max(excess, 0.0) if off else 0.0)
            trial.set_user_attr("fell", False)
            return weighted / weights
        except (KeyError, OSError, ValueError) as e:  # a spec or report problem: recorded
            trial.set_user_attr("failed", str(e))
            trial.set_user_attr("constraint", objective.fall_score)
            return objective.fall_score
        finally:
            trial.set_user_attr("wall_s", round(time.monotonic() - start, 3))

    return run_trial


def worker_name() -> str:
    """Where a trial runs: the host, the process and the Slurm array task, for `status`."""
    task = os.environ.get("SLURM_ARRAY_TASK_ID")
    return f"{socket.gethostname()} pid {os.getpid()}" + (
        f", Slurm task {os.environ.get('SLURM_ARRAY_JOB_ID')}_{task}" if task else "")


def worker(spec: Spec, study_dir: str, runs_dir: str, url: str, index: int) -> int:
    """One worker: queued trials until none waits and none runs elsewhere. While only other
    workers' trials run it waits, since one of them may die: its heartbeat stops, the trial is
    failed and re-queued (storage.requeue), and this worker runs it. Returns the number of trials
    it ran."""
    study = open_study(spec, url, index)
    prepare(spec, study)
    off = baseline(spec, study, study_dir, os.path.join("baseline", f"worker-{index}"))
    objective = make_objective(spec, runs_dir, off)
    ran = []
    while True:
        if study.get_trials(deepcopy=False, states=(TrialState.WAITING,)):
            study.optimize(objective, n_trials=1, catch=(Surplus,), callbacks=[
                lambda _, t: ran.append(t.number) if SURPLUS not in t.user_attrs else None])
        elif study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            time.sleep(min(IDLE_POLL_S, spec.heartbeat.interval_s))
            optuna.storages.fail_stale_trials(study)
        else:
            return len(ran)


def summary_json(study: optuna.Study) -> str:
    counts: dict[str, int] = {}
    for t in study.get_trials(deepcopy=False):
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    return json.dumps(counts)
