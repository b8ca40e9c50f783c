"""A study spec (YAML) read into checked settings; every error names the key to fix."""
from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass, field
from typing import Any

import yaml

from .space import MOTION, Param, SpecError, build_param
from .storage import Heartbeat

SAMPLERS = ("tpe", "random", "grid")
REDUCTIONS = ("rms", "mean", "max")


@dataclass
class Motion:
    name: str
    config: str              # absolute path of the config the trial's config includes
    duration_s: float
    off: str | None = None   # the same motion with learning off, for the no-worse constraint
    weight: float = 1.0


@dataclass
class Objective:
    joints: list[str]
    reduce: str = "rms"          # over the joints of one motion
    fall_score: float = 90.0     # degrees: worse than any run that stands
    no_worse_than_off: bool = False
    tolerance_deg: float = 0.01  # "worse" is more than this above learning off


@dataclass
class Spec:
    path: str
    name: str
    jointd: str
    plugin_dirs: list[str]
    group: str
    raw_parameters: dict[str, Any]
    motions: dict[str, Motion]
    objective: Objective
    trials: int
    seed: int
    sampler: str
    steady_cycles: int
    pruner_startup_trials: int | None  # None: no pruning
    run_dir: str                        # template, relative to the runs folder
    telemetry: bool
    telemetry_rate_hz: float | None
    extra_config: dict[str, Any]        # merged into every trial's config
    storage: str | None
    enqueue: list[dict[str, Any]] = field(default_factory=list)  # points tried first
    slurm: dict[str, Any] = field(default_factory=dict)
    heartbeat: Heartbeat = field(default_factory=Heartbeat)
    params: list[Param] = field(default_factory=list)
    includes: list[str] = field(default_factory=list)  # configs included after each motion's
    lines: dict[str, int] = field(default_factory=dict)  # key_lines of the spec's file

    def resolve_params(self, plugins: dict[str, dict]) -> None:
        """The search space from the plugins' declarations; an error names the spec's line."""
        try:
            self.params = [build_param(k, v, self.group, plugins, list(self.motions))
                           for k, v in self.raw_parameters.items()]
            keys = {p.key for p in self.params}
            for number, point in enumerate(self.enqueue):
                if not isinstance(point, dict) or set(point) != keys:
                    raise SpecError(f"enqueue: point {number} needs a value for each of "
                                    f"{sorted(keys)}")
        except SpecError as e:
            raise located(self.path, self.lines, e) from None

    def check_motions(self) -> None:
        """Every motion's configs as jointd loads them (`jointd --check`): a config that does not
        load would fail every trial, so it stops the study before the first."""
        checked: set[str] = set()
        for motion in self.motions.values():
            for key, config in (("config", motion.config), ("learning_off", motion.off)):
                if config is None or config in checked:
                    continue
                checked.add(config)
                command = [self.jointd, "--check", "--config", config, "--log-level", "error"]
                command += [a for d in self.plugin_dirs for a in ("--plugin-dir", d)]
                try:
                    done = subprocess.run(command, capture_output=True, text=True)
                except OSError as e:
                    raise SpecError(f"jointd: cannot start {self.jointd}: {e}") from None
                if done.returncode != 0:
                    why = (done.stderr.strip() or done.stdout.strip()).splitlines()[-3:]
                    raise located(self.path, self.lines, SpecError(
                        f"motions.{motion.name}.{key}: {config} does not load: "
                        + " / ".join(why)))

    @property
    def tunes_motion(self) -> bool:
        return any(p.kind == MOTION for p in self.params)

    def grid(self) -> dict[str, list[Any]]:
        missing = [p.key for p in self.params if p.values is None]
        if missing:
            raise SpecError(f"sampler: grid needs values: [...] on every parameter; "
                            f"{', '.join(missing)} has none")
        return {p.key: p.values for p in self.params}


def _take(section: dict, key: str, kind, default, where: str):
    value = section.pop(key, default)
    if value is None and default is None:
        return None
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind):
        raise SpecError(f"{where}{key}: expected {getattr(kind, '__name__', kind)}, got {value!r}")
    return value


def _no_more(section: dict, where: str) -> None:
    if section:
        raise SpecError(f"{where or 'spec'}: unknown keys {sorted(section)}")


def _path(base_dir: str, value: str) -> str:
    return os.path.normpath(os.path.join(base_dir, os.path.expanduser(value)))


def default_jointd() -> str:
    """$JOINTD, else jointd on PATH, else the release build of this checkout."""
    if os.environ.get("JOINTD"):
        return os.environ["JOINTD"]
    found = shutil.which("jointd")
    if found:
        return found
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "../../../build/release/daemon/jointd"))


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a key given twice in one mapping (it keeps the last)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first at line {seen[key] + 1})",
                    key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


def key_lines(node: yaml.Node, prefix: str = "") -> dict[str, int]:
    """The line (1-based) of every key of a YAML document, by its dotted path (a spec error's
    way of naming it: motions.crouch.config, parameters.fam.alpha)."""
    lines: dict[str, int] = {}
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = f"{prefix}{key_node.value}"
            lines[key] = key_node.start_mark.line + 1
            lines.update(key_lines(value_node, key + "."))
    return lines


def located(path: str, lines: dict[str, int], error: SpecError) -> SpecError:
    """The error with the spec's file and the line of the key it starts with."""
    key = str(error).split(": ", 1)[0]
    line = lines.get(key) or lines.get(key.split(".", 1)[0])
    return SpecError(f"{path}:{line}: {error}" if line else f"{path}: {error}")


def load(path: str, jointd: str | None = None, plugin_dirs: list[str] | None = None) -> Spec:
    with open(path) as f:
        text = f.read()
    try:
        doc = yaml.load(text, Loader=_UniqueKeyLoader) or {}
    except yaml.YAMLError as e:
        raise SpecError(f"{path}: {e}") from None
    if not isinstance(doc, dict):
        raise SpecError(f"{path}: a spec is a mapping")
    lines = key_lines(yaml.compose(text, Loader=yaml.SafeLoader))
    base = os.path.dirname(os.path.abspath(path))
    try:
        spec = _read(dict(doc), path, base, jointd, plugin_dirs)
    except SpecError as e:
        raise located(path, lines, e) from None
    spec.lines = lines
    return spec


def _read(doc: dict, path: str, base: str, jointd, plugin_dirs) -> Spec:
    name = _take(doc, "name", str, os.path.splitext(os.path.basename(path))[0], "")
    binary = dict(_take(doc, "jointd", dict, {}, ""))
    binary_path = jointd or (_path(base, binary["binary"]) if "binary" in binary else None) \
        or default_jointd()
    dirs = plugin_dirs if plugin_dirs is not None else [
        _path(base, d) for d in binary.get("plugin_dirs", [])]
    motions = {}
    for motion_name, entry in _take(doc, "motions", dict, {}, "").items():
        where = f"motions.{motion_name}."
        entry = dict(entry or {})
        config = _path(base, _take(entry, "config", str, "", where))
        off = _take(entry, "learning_off", str, None, where)
        motions[motion_name] = Motion(
            motion_name, config, _take(entry, "duration_s", float, 0.0, where),
            _path(base, off) if off else None, _take(entry, "weight", float, 1.0, where))
        _no_more(entry, where.rstrip("."))
        if not os.path.isfile(config):
            raise SpecError(f"{where}config: no file {config}")
        if motions[motion_name].duration_s <= 0:
            raise SpecError(f"{where}duration_s: give the run's simulated seconds (> 0)")
    if not motions:
        raise SpecError("motions: name at least one, e.g. crouch: {config: ..., duration_s: 98}")
    objective_doc = dict(_take(doc, "objective", dict, {}, ""))
    objective = Objective(
        joints=_take(objective_doc, "joints", list, [], "objective."),
        reduce=_take(objective_doc, "reduce", str, "rms", "objective."),
        fall_score=_take(objective_doc, "fall_score", float, 90.0, "objective."),
        no_worse_than_off=_take(objective_doc, "no_worse_than_off", bool, False, "objective."),
        tolerance_deg=_take(objective_doc, "tolerance_deg", float, 0.01, "objective."))
    _no_more(objective_doc, "objective")
    if not objective.joints:
        raise SpecError("objective.joints: list the joints whose steady-state RMS is scored")
    if objective.reduce not in REDUCTIONS:
        raise SpecError(f"objective.reduce: one of {', '.join(REDUCTIONS)}")
    if objective.no_worse_than_off:
        lacking = [m.name for m in motions.values() if m.off is None]
        if lacking:
            raise SpecError(f"objective.no_worse_than_off: motions {', '.join(lacking)} have no "
                            "learning_off: config (the same motion with learning off)")
    sampler = _take(doc, "sampler", str, "tpe", "")
    if sampler not in SAMPLERS:
        raise SpecError(f"sampler: one of {', '.join(SAMPLERS)}, got {sampler!r}")
    pruning = dict(_take(doc, "pruning", dict, {"startup_trials": 10}, ""))
    startup = None if pruning.pop("enabled", True) is False else \
        _take(pruning, "startup_trials", int, 10, "pruning.")
    _no_more(pruning, "pruning")
    run = dict(_take(doc, "run", dict, {}, ""))
    beat = dict(_take(doc, "heartbeat", dict, {}, ""))
    heartbeat = Heartbeat(_take(beat, "interval_s", int, Heartbeat.interval_s, "heartbeat."),
                          _take(beat, "grace_s", int, Heartbeat.grace_s, "heartbeat."))
    _no_more(beat, "heartbeat")
    if not 0 < heartbeat.interval_s < heartbeat.grace_s:
        raise SpecError("heartbeat: give 0 < interval_s < grace_s (seconds)")
    spec = Spec(
        path=os.path.abspath(path), name=name, jointd=binary_path, plugin_dirs=dirs,
        group=_take(doc, "group", str, "learning", ""),
        raw_parameters=_take(doc, "parameters", dict, {}, ""), motions=motions,
        objective=objective, trials=_take(doc, "trials", int, 0, ""),
        seed=_take(doc, "seed", int, 0, ""), sampler=sampler,
        steady_cycles=_take(doc, "steady_cycles", int, 3, ""),
        pruner_startup_trials=startup,
        run_dir=_take(run, "dir", str, "trials/{trial:05d}/{motion}", "run."),
        telemetry=_take(run, "telemetry", bool, False, "run."),
        telemetry_rate_hz=_take(run, "telemetry_rate_hz", float, None, "run."),
        extra_config=_take(run, "config", dict, {}, "run."),
        storage=_take(doc, "storage", str, None, ""),
        enqueue=_take(doc, "enqueue", list, [], ""),
        slurm=_take(doc, "slurm", dict, {}, ""), heartbeat=heartbeat)
    _no_more(run, "run")
    _no_more(doc, "")
    if spec.sampler != "grid" and spec.trials <= 0:
        raise SpecError("trials: how many trials the study runs (> 0)")
    return spec
