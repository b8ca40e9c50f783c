"""Search spaces from the plugins' own declarations (`jointd --describe`), narrowed by a spec.

A parameter is `CONTROLLER.PARAM` on a joint group; its type, range and choices come from the
plugin, so a spec cannot ask for a value the daemon would refuse.
"""
from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass, field
from typing import Any

MOTION = "motion"  # the one parameter that is no plugin's: which of the spec's motions a trial runs


class SpecError(ValueError):
    """A spec the tool cannot run, with what to change."""


def describe(jointd: str, plugin_dirs: list[str]) -> dict[str, dict]:
    """Plugin name -> its declaration, from `jointd --describe`."""
    command = [jointd, "--describe"] + [a for d in plugin_dirs for a in ("--plugin-dir", d)]
    try:
        out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        detail = getattr(e, "stderr", "") or str(e)
        raise SpecError(f"{' '.join(command)} failed: {detail.strip()} "
                        "(a jointd with --describe is needed for the search space)") from e
    return {p["name"]: p for p in json.loads(out)["plugins"]}


@dataclass
class Param:
    """One tuned parameter: `key` as Optuna names it, where it goes in a config, its space."""

    key: str            # "fam.alpha" (or "group/fam.alpha" when not on the spec's group)
    group: str
    controller: str
    name: str
    kind: str           # double, int, bool, enum; "motion" for the motion parameter
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    choices: list[Any] = field(default_factory=list)
    values: list[Any] | None = None  # the grid's points

    def suggest(self, trial) -> Any:
        if self.values is not None:
            return trial.suggest_categorical(self.key, self.values)
        if self.kind == "double":
            return trial.suggest_float(self.key, self.low, self.high, log=self.log, step=self.step)
        if self.kind == "int":
            return trial.suggest_int(self.key, int(self.low), int(self.high), log=self.log,
                                     step=int(self.step or 1))
        return trial.suggest_categorical(self.key, self.choices)

    def config_value(self, value: Any) -> Any:
        """The value as jointd's YAML takes it: a number, true/false or a choice's name."""
        if self.kind == "double":
            return float(value)
        if self.kind == "int":
            return int(float(value))
        if self.kind == "bool":
            return value if isinstance(value, bool) else str(value).lower() in ("true", "1")
        return value


def _number_list(entry: dict, key: str, where: str) -> list[float] | None:
    value = entry.get(key)
    if value is None:
        return None
    if not (isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) for v in value)):
        raise SpecError(f"{where}: {key} must be [low, high], got {value!r}")
    return [float(v) for v in value]


def _check_value(decl: dict, value: Any, where: str) -> None:
    kind = decl["type"]
    if kind == "enum":
        if value not in decl["choices"]:
            raise SpecError(f"{where}: {value!r} is not one of {decl['choices']}")
        return
    if kind == "bool":
        if str(value).lower() not in ("true", "false", "1", "0"):
            raise SpecError(f"{where}: {value!r} is not a bool")
        return
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise SpecError(f"{where}: {value!r} is not a number") from None
    if kind == "int" and number != int(number):
        raise SpecError(f"{where}: {value!r} is not an integer")
    low, high = decl["min"], decl["max"]
    if (low is not None and number < low) or (high is not None and number > high):
        raise SpecError(f"{where}: {value!r} is outside the declared [{low}, {high}] "
                        f"{decl['unit']}".rstrip())


def build_param(key: str, entry: dict | None, default_group: str, plugins: dict[str, dict],
                motions: list[str]) -> Param:
    """A Param from one `parameters:` entry of a spec, checked against the declarations."""
    entry = dict(entry or {})
    where = f"parameters.{key}"
    if key == MOTION:
        values = entry.pop("values", motions)
        unknown = [v for v in values if v not in motions]
        if unknown or entry:
            raise SpecError(f"{where}: takes only values: a list of the spec's motions "
                            f"({', '.join(motions)}); got {unknown or sorted(entry)}")
        return Param(MOTION, "", "", MOTION, MOTION, values=list(values))
    group, _, dotted = key.rpartition("/")
    group = entry.pop("group", group or default_group)
    controller, dot, name = dotted.partition(".")
    if not dot or not group:
        raise SpecError(f"{where}: name it CONTROLLER.PARAM (e.g. fam.alpha) on a joint group "
                        "(the spec's group: or GROUP/CONTROLLER.PARAM)")
    if controller not in plugins:
        raise SpecError(f"{where}: no plugin '{controller}' (loadable: {', '.join(sorted(plugins))})")
    decls = {p["name"]: p for p in plugins[controller]["params"]}
    if name not in decls:
        raise SpecError(f"{where}: plugin '{controller}' declares no '{name}' "
                        f"(it has {', '.join(decls)})")
    decl = decls[name]
    param = Param(key, group, controller, name, decl["type"])
    if "values" in entry:
        values = entry.pop("values")
        for v in values:
            _check_value(decl, v, where)
        param.values = list(values)
    elif decl["type"] in ("double", "int"):
        declared = [decl["min"], decl["max"]]
        narrowed = _number_list(entry, "range", where)
        entry.pop("range", None)
        low, high = narrowed or declared
        if low is None or high is None or math.isinf(low) or math.isinf(high):
            raise SpecError(f"{where}: the declared range [{decl['min']}, {decl['max']}] is open: "
                            "give range: [low, high]")
        if not declared[0] <= low < high <= declared[1]:
            raise SpecError(f"{where}: range [{low}, {high}] must lie inside the declared "
                            f"[{declared[0]}, {declared[1]}] {decl['unit']}".rstrip())
        param.low, param.high = low, high
        param.log = bool(entry.pop("log", False))
        if param.log and low <= 0:
            raise SpecError(f"{where}: log: true needs a range above 0, got [{low}, {high}]")
        param.step = entry.pop("step", None)
    else:
        choices = entry.pop("choices", decl["choices"] if decl["type"] == "enum" else [False, True])
        for c in choices:
            _check_value(decl, c, where)
        param.choices = list(choices)
    if entry:
        raise SpecError(f"{where}: unknown keys {sorted(entry)} (range, log, step, choices, "
                        "values, group)")
    return param
