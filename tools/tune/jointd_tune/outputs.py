"""What a study leaves in its folder: trials.csv, best.yaml, plots/, summary.md. All of it is
read from the storage, so `report` works while workers still run."""
from __future__ import annotations

import csv
import math
import os
import time
from typing import Any

import optuna
import yaml
from optuna.trial import TrialState

from .space import MOTION
from .spec import Spec
from .storage import HEARTBEAT_ATTR, retry_of
from .study import SURPLUS


def finished(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """Trials with a result (complete or pruned) and parameters."""
    return [t for t in study.get_trials(deepcopy=False,
                                        states=(TrialState.COMPLETE, TrialState.PRUNED))
            if t.params]


def feasible(trial: optuna.trial.FrozenTrial) -> bool:
    return (trial.state == TrialState.COMPLETE and not trial.user_attrs.get("fell", False)
            and "failed" not in trial.user_attrs and trial.user_attrs.get("constraint", 0.0) <= 0)


def best_trial(study: optuna.Study) -> optuna.trial.FrozenTrial | None:
    """The lowest score among complete trials that stood, ran and broke no constraint."""
    candidates = [t for t in finished(study) if feasible(t)]
    return min(candidates, key=lambda t: t.value) if candidates else None


def _rerun(study: optuna.Study) -> dict[int, optuna.trial.FrozenTrial]:
    """Dead trial's number -> the trial that re-runs its point."""
    return {retry_of(t): t for t in study.get_trials(deepcopy=False) if retry_of(t) is not None}


def _lost(trial: optuna.trial.FrozenTrial, rerun: dict) -> bool:
    """A trial that is no result: one created as the queue emptied, or a dead run re-run."""
    return trial.state == TrialState.FAIL and (SURPLUS in trial.user_attrs
                                                or trial.number in rerun)


def results(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The study's trials, each once: popped from the queue, and not a dead run that another
    trial re-runs (the re-run stands in its place)."""
    rerun = _rerun(study)
    return [t for t in study.get_trials(deepcopy=False)
            if t.state != TrialState.WAITING and not _lost(t, rerun)]


def unfinished(study: optuna.Study) -> int:
    """Trials of the study without a result: queued, running, or failed and not re-run."""
    return sum(1 for t in results(study) if t.state not in (TrialState.COMPLETE,
                                                            TrialState.PRUNED)) + len(
        study.get_trials(deepcopy=False, states=(TrialState.WAITING,)))


def progress(study: optuna.Study) -> str:
    done = sum(1 for t in results(study) if t.state in (TrialState.COMPLETE, TrialState.PRUNED))
    return f"{done} of {done + unfinished(study)} trials finished"


def recovery(spec: Spec, study: optuna.Study) -> list[str]:
    """What happened to the trials whose worker died, in words for `status` and summary.md."""
    rerun = _rerun(study)
    lines, surplus = [], 0
    now = time.time()
    for t in study.get_trials(deepcopy=False):
        where = t.user_attrs.get("worker", "its worker unknown: it died as it took the trial")
        if t.state == TrialState.FAIL and SURPLUS in t.user_attrs:
            surplus += 1
        elif t.state == TrialState.FAIL and t.number in rerun:
            again = rerun[t.number]
            lines.append(f"trial {t.number} ({where}): its worker died (no heartbeat for "
                         f"{spec.heartbeat.grace_s} s); re-run as trial {again.number} "
                         f"({again.state.name.lower()})")
        elif t.state == TrialState.FAIL:
            lines.append(f"trial {t.number} ({where}) failed and is not re-run")
        elif t.state == TrialState.RUNNING and HEARTBEAT_ATTR in t.system_attrs and \
                now - t.system_attrs[HEARTBEAT_ATTR] > spec.heartbeat.grace_s:
            lines.append(f"trial {t.number} ({where}): no heartbeat for "
                         f"{now - t.system_attrs[HEARTBEAT_ATTR]:.0f} s; the next worker to look "
                         "fails and re-queues it")
    if surplus:
        lines.append(f"{surplus} trial{'s' if surplus > 1 else ''} created as the queue emptied "
                     "ran nothing (failed, not counted)")
    return lines


def write_csv(spec: Spec, study: optuna.Study, path: str) -> int:
    trials = results(study)
    keys = [p.key for p in spec.params]
    per_motion = ["score", "fell", "wall_s", "worst_joint", "excess_deg"] + spec.objective.joints
    header = (["trial", "state", "score", "fell", "failed", "feasible", "wall_s", "retry_of"]
              + keys + [f"{m}.{f}" for m in spec.motions for f in per_motion])
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(header)
        for t in trials:
            attrs = t.user_attrs
            out.writerow([t.number, t.state.name, "" if t.value is None else t.value,
                          attrs.get("fell", ""), attrs.get("failed", ""), feasible(t),
                          attrs.get("wall_s", ""), "" if retry_of(t) is None else retry_of(t)]
                         + [t.params.get(k, "") for k in keys]
                         + [attrs.get(f"{m}.{f}", "") for m in spec.motions for f in per_motion])
    return len(trials)


def best_config(spec: Spec, trial: optuna.trial.FrozenTrial) -> dict[str, Any]:
    doc: dict[str, Any] = {}
    for p in spec.params:
        if p.kind == MOTION:
            continue
        settings = doc.setdefault("joints", {}).setdefault("settings", {})
        settings.setdefault(p.group, {}).setdefault(p.controller, {})[p.name] = \
            p.config_value(trial.params[p.key])
    return doc


def write_best(spec: Spec, trial: optuna.trial.FrozenTrial, path: str) -> None:
    with open(path, "w") as f:
        f.write(f"# Best of study {spec.name} (jointd-tune): trial {trial.number}, score "
                f"{trial.value:.4f}.\n# Include it after the base config: "
                f"include: [BASE.yaml, {os.path.basename(path)}]\n")
        yaml.safe_dump(best_config(spec, trial), f, sort_keys=False)


def write_plots(study: optuna.Study, folder: str, importance_worthwhile: bool) -> list[str]:
    """Optimisation history, parameter importance (fANOVA, needs scikit-learn), slices. A plot
    that cannot be drawn yet (too few trials) is skipped and named."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as ov

    os.makedirs(folder, exist_ok=True)
    skipped = []
    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    for name, draw in (("history", ov.plot_optimization_history),
                       ("importance", ov.plot_param_importances), ("slices", ov.plot_slice)):
        if name == "importance" and not importance_worthwhile:
            skipped.append("importance (fewer than two searched parameters)")
            continue
        try:
            if len(complete) < 2:
                raise ValueError("fewer than 2 complete trials")
            result = draw(study)
            axes = result.flat[0] if hasattr(result, "flat") else result
            if name == "history":
                axes.set_yscale("log")  # a fall's score would flatten every other trial
            figure = axes.figure
            figure.set_size_inches(max(figure.get_size_inches()[0], 8), 5)
            figure.savefig(os.path.join(folder, f"{name}.png"), dpi=90, bbox_inches="tight")
            plt.close("all")
        except (ValueError, RuntimeError, ImportError, ZeroDivisionError) as e:
            skipped.append(f"{name} ({e})")
            plt.close("all")
    return skipped


def importances(study: optuna.Study) -> dict[str, float]:
    try:
        return optuna.importance.get_param_importances(study)
    except (ValueError, RuntimeError, ImportError, ZeroDivisionError):
        return {}


def against_off(spec: Spec, trial: optuna.trial.FrozenTrial, motion: str) -> float | None:
    """How much worse than learning off the motion's worst joint ends (degrees; the constraint
    allows up to the tolerance), or None when not recorded. Summary and table both show this."""
    excess = trial.user_attrs.get(f"{motion}.excess_deg")
    return None if excess is None else excess + spec.objective.tolerance_deg


def _excess(spec: Spec, trial: optuna.trial.FrozenTrial) -> str:
    """Where a trial is worst against learning off: 'worst: stepping r_ankle_roll +0.230°'."""
    worst = max(((against_off(spec, trial, m), m) for m in spec.motions
                 if against_off(spec, trial, m) is not None), default=None)
    if worst is None:
        return "no excess recorded"
    joint = trial.user_attrs.get(f"{worst[1]}.worst_joint", "")
    return f"worst: {worst[1]} {joint} {worst[0]:+.3f}° on learning off"


def fmt(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def summary(spec: Spec, study: optuna.Study, skipped_plots: list[str]) -> str:
    states: dict[str, int] = {}
    for t in results(study):
        states[t.state.name] = states.get(t.state.name, 0) + 1
    done = finished(study)
    fell = sum(1 for t in done if t.user_attrs.get("fell"))
    failed = sum(1 for t in done if "failed" in t.user_attrs)
    infeasible = sum(1 for t in done if t.state == TrialState.COMPLETE and not feasible(t)
                     and not t.user_attrs.get("fell") and "failed" not in t.user_attrs)
    wall = [t.user_attrs["wall_s"] for t in done if "wall_s" in t.user_attrs]
    lines = [f"# Study {spec.name}", "",
             f"Spec `{spec.path}`; sampler {spec.sampler}, seed {spec.seed}; objective: "
             f"{spec.objective.reduce} of the steady-state RMS of {', '.join(spec.objective.joints)}"
             f" (last {spec.steady_cycles} cycles) over {', '.join(spec.motions)}"
             + ("; no joint more than "
                f"{spec.objective.tolerance_deg}° worse than learning off" if
                spec.objective.no_worse_than_off else "") + ".", "",
             f"Trials: {progress(study)}: "
             + ", ".join(f"{n} {s.lower()}" for s, n in sorted(states.items()))
             + f"; {fell} fell, {failed} failed, {infeasible} broke the constraint"
             + (f"; {sum(wall):.0f} s of trial wall time" if wall else "") + ".", ""]
    best = best_trial(study)
    stood = [t for t in done if t.state == TrialState.COMPLETE and not t.user_attrs.get("fell")
             and "failed" not in t.user_attrs]
    if stood and spec.objective.no_worse_than_off:
        lowest = min(stood, key=lambda t: t.value)
        if best is None:  # which trials to look at instead
            nearest = min(stood, key=lambda t: (t.user_attrs.get("constraint", 0.0), t.value))
            lines += [f"No trial kept the constraint. Ignoring it, the lowest score is trial "
                      f"{lowest.number}'s {lowest.value:.4f}° ({_excess(spec, lowest)}); the "
                      f"trial nearest to keeping it is {nearest.number} at {nearest.value:.4f}° "
                      f"({_excess(spec, nearest)}).", ""]
        elif lowest.number != best.number:  # what keeping it costs
            lines += [f"Ignoring the constraint, the lowest score would be trial "
                      f"{lowest.number}'s {lowest.value:.4f}° ({_excess(spec, lowest)}).", ""]
    recovered = recovery(spec, study)
    lines += [f"Workers: {line}." for line in recovered] + ([""] if recovered else [])
    if best is None:
        lines.append("No feasible trial yet.")
    else:
        lines += [f"Best: trial {best.number}, score **{best.value:.4f}°**.", "",
                  "| parameter | value |", "|---|---|"]
        lines += [f"| {k} | {fmt(v)} |" for k, v in best.params.items()]
        lines += ["", "| motion | score [deg] | worst joint against learning off | "
                  "its change [deg] |", "|---|---|---|---|"]
        for m in spec.motions:
            if f"{m}.score" in best.user_attrs:
                change = against_off(spec, best, m)
                lines.append(f"| {m} | {best.user_attrs[f'{m}.score']:.4f} | "
                             f"{best.user_attrs.get(f'{m}.worst_joint', '—')} | "
                             + ("—" if change is None else f"{change:+.3f}") + " |")
    # fANOVA ranks two or more searched parameters; on a grid over many categories (the motion
    # of the experiments' runs) it tells nothing and takes minutes.
    searched = [p for p in spec.params if p.values is None]
    ranked = importances(study) if len(done) >= 4 and len(searched) >= 2 else {}
    if ranked:
        lines += ["", "Parameter importance (fANOVA): " + ", ".join(
            f"{k} {v:.2f}" for k, v in ranked.items()) + "."]
    if skipped_plots:
        lines += ["", "Plots not drawn: " + "; ".join(skipped_plots) + "."]
    return "\n".join(lines) + "\n"


def write_all(spec: Spec, study: optuna.Study, study_dir: str, plots: bool = True) -> str:
    os.makedirs(study_dir, exist_ok=True)
    rows = write_csv(spec, study, os.path.join(study_dir, "trials.csv"))
    best = best_trial(study)
    if best is not None and any(p.kind != MOTION for p in spec.params):
        write_best(spec, best, os.path.join(study_dir, "best.yaml"))
    searched = [p for p in spec.params if p.values is None]
    skipped = write_plots(study, os.path.join(study_dir, "plots"), len(searched) >= 2) \
        if plots else []
    text = summary(spec, study, skipped)
    with open(os.path.join(study_dir, "summary.md"), "w") as f:
        f.write(text)
    return f"{rows} trials in {os.path.join(study_dir, 'trials.csv')}" + (
        f"; best trial {best.number}: {best.value:.4f}" if best is not None and not math.isnan(
            best.value) else "")
