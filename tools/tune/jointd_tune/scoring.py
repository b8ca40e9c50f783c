"""The objective: steady-state RMS of the chosen joints, a fall the worst score, and the
constraint that no joint ends worse than with learning off."""
from __future__ import annotations

import math

from .runner import MotionResult
from .spec import Objective


def reduce(values: list[float], how: str) -> float:
    if not values:
        return math.nan
    if how == "max":
        return max(values)
    if how == "mean":
        return sum(values) / len(values)
    return math.sqrt(sum(v * v for v in values) / len(values))


def motion_score(result: MotionResult, objective: Objective) -> float:
    missing = [j for j in objective.joints if j not in result.steady]
    if missing:
        raise KeyError(f"{result.motion}: the report has no joint {', '.join(missing)}")
    return reduce([result.steady[j] for j in objective.joints], objective.reduce)


def cycle_scores(result: MotionResult, objective: Objective) -> list[float]:
    """The objective's reduction of each cycle's RMS: the intermediate values pruning sees."""
    n = min(len(result.cycles.get(j, [])) for j in objective.joints)
    return [reduce([result.cycles[j][c] for j in objective.joints], objective.reduce)
            for c in range(n)]


def worst_excess(result: MotionResult, off: dict[str, float],
                 tolerance_deg: float) -> tuple[float, str]:
    """How far the joint that gained most on learning off lies above it plus the tolerance
    (<= 0: no joint worse), and which joint that is."""
    excess, joint = -math.inf, ""
    for name, rms in result.steady.items():
        if name in off and rms - off[name] - tolerance_deg > excess:
            excess, joint = rms - off[name] - tolerance_deg, name
    return excess, joint
