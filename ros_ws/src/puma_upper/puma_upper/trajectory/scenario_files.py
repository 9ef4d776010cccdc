"""Scenario files: one YAML schema for the built-in scenarios and for a user's own move.

A file is a mapping with these keys (SI units; ``docs/running.md``, "Your own move")::

    name: standard              # letters, digits, "-", "_", "." (a recording's file name)
    summary: "..."              # optional: one line for listings
    planner: 5cubic             # 434 | 353 | 5cubic (thesis §3.2) | step (a held setpoint)
    q0: [0.0, 0.0, 0.0]         # rad, joints 1-3 at rest at t = 0, inside their ranges
    qf: [1.0, -1.0, 1.0]        # rad, joints 1-3 at the end of the move, inside their ranges
    duration: 4.0               # s >= 10 h, q0 -> qf (not for step)
    lift_off: {displacement: 0.1, time: 0.25}  # fractions of the displacement and of the
    set_down: {displacement: 0.9, time: 0.75}  # duration, each in (0, 1), lift-off first
    run_length: 6.0             # s, duration .. 3600: the move, then qf held
    h: 0.005                    # s, sampling step, 1e-4 .. 0.1 and a whole number of ns
    voltage_limit: 40.0         # optional, V > 0 (default: the plant's)
    model_gravity_scale: 1.0    # optional, >= 0 (default 1): gravity of the law's model
    payload: {mass: 2.5, time: 3.0}  # optional: kg > 0, s in [0, run_length]
    model_payload: true         # optional (default false; needs payload): the law's model is
                                # told of the payload when it is added
    metrics: [peak, static, rms, total]  # optional (default: by planner)

:func:`scenario_from_document` checks every key: an unknown, missing, mistyped or
out-of-range one raises :class:`~puma_upper.trajectory.errors.ScenarioFileError`, one sentence
naming the key and the file. The same check serves ``puma run --from/--to``, naming its flags
instead (``labels``). :func:`scenario_text` writes a scenario back in this schema, losslessly.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import yaml

from puma_description.parameters import load_parameters
from puma_msgs_py.limits import H_RANGE, MAX_RUN_S, MIN_MOVE_STEPS
from puma_msgs_py.yamlfmt import safe_load
from puma_upper.trajectory.errors import ScenarioFileError, TrajectoryError
from puma_upper.trajectory.planning import METHODS
from puma_upper.trajectory.scenario_data import (
    PUMA560_JOINT_RANGES,
    STEP,
    KnotRule,
    Payload,
    Scenario,
)
from puma_upper.trajectory.validation import validate_trajectory

PLANNERS: Final = (*METHODS, STEP)
TRACKING_METRICS: Final = ("peak", "static", "rms", "total")
STEP_METRICS: Final = ("static", "overshoot", "settling_2pct")
METRICS: Final = (*TRACKING_METRICS, "overshoot", "settling_2pct", "added_total")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
_NS = 1e9


class _RuleError(Exception):
    """A value fails its key's rule; ``requirement`` completes "…; it must …"."""

    def __init__(self, requirement: str) -> None:
        super().__init__(requirement)
        self.requirement = requirement


@dataclass(frozen=True)
class _Key:
    unit: str  #: the comment of a written file
    when: str  #: "always", "move" (not for step) or "optional"


KEYS: Final[dict[str, _Key]] = {
    "name": _Key("letters, digits, - _ .", "always"),
    "summary": _Key("one line for listings", "optional"),
    "planner": _Key(" | ".join(PLANNERS), "always"),
    "q0": _Key("rad, joints 1-3 at t = 0 (at rest)", "always"),
    "qf": _Key("rad, joints 1-3 at the end of the move", "always"),
    "duration": _Key("s, q0 -> qf", "move"),
    "lift_off": _Key("fractions of the displacement and of the duration", "move"),
    "set_down": _Key("fractions of the displacement and of the duration", "move"),
    "run_length": _Key("s, the move then qf held", "always"),
    "h": _Key("s, sampling step", "always"),
    "voltage_limit": _Key("V, motor voltage limit (±)", "optional"),
    "model_gravity_scale": _Key("1, gravity factor of the law's internal model", "optional"),
    "payload": _Key("kg added at the wrist centre at time s", "optional"),
    "model_payload": _Key("true: the law's internal model is told of the payload", "optional"),
    "metrics": _Key("names of the metrics reported", "optional"),
}
"""Every key of the schema, in the order a written file lists them."""


def _boolean(value: object) -> bool:
    if not isinstance(value, bool):
        raise _RuleError("be true or false")
    return value


def _number(value: object) -> float:
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            pass
        else:  # YAML 1.1 reads 5e-3 (no dot) as text
            raise _RuleError(f"be a number, not text (write {value!r} with a dot, e.g. 5.0e-3)")
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _RuleError("be a finite number")
    return float(value)


def _positive(unit: str) -> Callable[[object], float]:
    def check(value: object) -> float:
        number = _number(value)
        if not number > 0.0:
            raise _RuleError(f"be > 0 {unit}")
        return number

    return check


def _text(value: object) -> str:
    if not isinstance(value, str):
        raise _RuleError("be text")
    return value


def _name(value: object) -> str:
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise _RuleError("be a name of letters, digits, '-', '_' and '.' (not starting with one of "
                   "the last three)")
    return value


def _planner(value: object) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        value = str(value)  # YAML reads an unquoted 434 as a number
    if value not in PLANNERS:
        raise _RuleError(f"be one of {', '.join(PLANNERS)}")
    return str(value)


def _joint_angles(value: object) -> tuple[float, float, float]:
    """Three joint angles (rad) inside the PUMA 560's ranges."""
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise _RuleError("be a list of 3 joint angles, rad")
    q = tuple(_number(v) for v in value)
    for joint, (angle, (low, high)) in enumerate(zip(q, PUMA560_JOINT_RANGES, strict=True), 1):
        if not low <= angle <= high:
            raise _RuleError(f"put joint {joint} inside its range {low:.4f} … {high:.4f} rad "
                       f"(it is at {angle:g} rad)")
    return q[0], q[1], q[2]


def _mapping(value: object, keys: tuple[str, ...]) -> dict[str, float]:
    if not isinstance(value, Mapping) or set(value) != set(keys):
        raise _RuleError(f"be a mapping of exactly {', '.join(keys)}")
    return {key: _number(value[key]) for key in keys}


def _fractions(value: object) -> tuple[float, float]:
    values = _mapping(value, ("displacement", "time"))
    if not all(0.0 < v < 1.0 for v in values.values()):
        raise _RuleError("have a displacement and a time strictly between 0 and 1")
    return values["displacement"], values["time"]


def _metrics(value: object) -> tuple[str, ...]:
    if (not isinstance(value, list) or not value
            or not all(isinstance(v, str) and v in METRICS for v in value)):
        raise _RuleError(f"be a non-empty list of {', '.join(METRICS)}")
    return tuple(value)


class _Reader:
    """Checks one document's keys; each fault becomes one ScenarioFileError sentence."""

    def __init__(self, document: Mapping[str, Any], where: str, labels: Mapping[str, str]):
        self.document = document
        self.where = where
        self.labels = labels

    def fault(self, key: str, text: str) -> ScenarioFileError:
        label = self.labels.get(key, key)
        return ScenarioFileError(f"{label}{self.where} {text}")

    def get(self, key: str, check: Callable[[object], Any]) -> Any:
        value = self.document[key]
        try:
            return check(value)
        except _RuleError as bad:
            raise self.fault(key, f"is {value!r}; it must {bad.requirement}") from None

    def rule(self, key: str, held: bool, requirement: str) -> None:
        if not held:
            raise self.fault(key, f"is {self.document[key]!r}; it must {requirement}")


def _check_keys(reader: _Reader, planner: str) -> None:
    document = reader.document
    for key in document:
        if key not in KEYS:
            raise reader.fault(str(key), f"is not a scenario key; the keys are {', '.join(KEYS)}")
        if planner == STEP and KEYS[key].when == "move":
            raise reader.fault(key, "is not a key of a step scenario (it holds qf from t = 0)")
    for key, spec in KEYS.items():
        needed = spec.when == "always" or (spec.when == "move" and planner != STEP)
        if needed and key not in document:
            raise reader.fault(key, f"is missing ({spec.unit})")


def scenario_from_document(
    document: object, where: str = "", *, origin: str = "", labels: Mapping[str, str] | None = None,
) -> Scenario:
    """The scenario a parsed file (or ``puma run``'s flags) describes, every key checked.

    ``where`` follows each key in a message (``" in /path/move.yaml"``); ``labels`` rename keys
    in messages (``{"qf": "--to"}``); ``origin`` becomes :attr:`Scenario.origin`.
    """
    if not isinstance(document, Mapping):
        raise ScenarioFileError(f"The scenario{where} is {document!r}; it must be a mapping of "
                                f"{', '.join(KEYS)}")
    reader = _Reader(document, where, labels or {})
    planner: str = reader.get("planner", _planner) if "planner" in document else ""
    _check_keys(reader, planner)  # a missing planner is named here
    name = reader.get("name", _name)
    q0 = reader.get("q0", _joint_angles)
    qf = reader.get("qf", _joint_angles)
    h = reader.get("h", _positive("s"))
    reader.rule("h", H_RANGE[0] <= h <= H_RANGE[1] and abs(h * _NS - round(h * _NS)) < 1e-6,
                f"lie in {H_RANGE[0]:g} … {H_RANGE[1]:g} s and be a whole number of ns")
    run_length = reader.get("run_length", _positive("s"))
    reader.rule("run_length", h <= run_length <= MAX_RUN_S,
                f"lie in h … {MAX_RUN_S:g} s, {h:g} … {MAX_RUN_S:g} s")
    duration, rule = None, None
    if planner != STEP:
        duration = reader.get("duration", _positive("s"))
        reader.rule("duration", duration >= MIN_MOVE_STEPS * h,
                    f"be at least {MIN_MOVE_STEPS} sampling steps, {MIN_MOVE_STEPS * h:g} s")
        lift, lift_t = reader.get("lift_off", _fractions)
        down, down_t = reader.get("set_down", _fractions)
        reader.rule("set_down", down > lift and down_t > lift_t,
                    "lie after lift_off, in displacement and in time")
        reader.rule("run_length", run_length >= duration,
                    f"be at least the duration, {duration:g} s")
        rule = KnotRule(lift, down, lift_t, down_t)
    payload = None
    if "payload" in document:
        values = reader.get("payload", lambda v: _mapping(v, ("mass", "time")))
        reader.rule("payload", values["mass"] > 0.0 and 0.0 <= values["time"] <= run_length,
                    f"have a mass > 0 kg and a time in 0 … {run_length:g} s (the run)")
        payload = Payload(values["mass"], values["time"])
    known = False
    if "model_payload" in document:
        known = reader.get("model_payload", _boolean)
        reader.rule("model_payload", payload is not None or not known,
                    "be false without a payload")
    gravity = 1.0
    if "model_gravity_scale" in document:
        gravity = reader.get("model_gravity_scale", _number)
        reader.rule("model_gravity_scale", gravity >= 0.0, "be >= 0")
    metrics = STEP_METRICS if planner == STEP else TRACKING_METRICS
    if "metrics" in document:
        metrics = reader.get("metrics", _metrics)
    scenario = Scenario(
        name=name,
        summary=reader.get("summary", _text) if "summary" in document else "",
        planner=planner, q0=q0, qf=qf, duration=duration, knot_rule=rule,
        run_length=run_length, h=h,
        voltage_limit=(reader.get("voltage_limit", _positive("V"))
                       if "voltage_limit" in document else load_parameters().voltage_limit),
        payload=payload, model_payload=known, model_gravity_scale=gravity, metrics=metrics,
        origin=origin,
    )
    try:
        validate_trajectory(scenario.trajectory, joint_ranges=PUMA560_JOINT_RANGES)
    except TrajectoryError as error:
        detail = str(error)
        raise reader.fault("planner", f"is {planner!r}; its move leaves the joint ranges "
                                      f"({detail[:1].lower()}{detail[1:]})") from None
    return scenario


def read_scenario(text: str, where: str, *, origin: str = "") -> Scenario:
    """The scenario of a file's ``text``; ``where`` (``" in …"``) names it in messages."""
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise ScenarioFileError(f"The scenario{where} is not valid YAML{line}") from None
    return scenario_from_document(document, where, origin=origin)


def load_scenario_file(path: str | Path) -> Scenario:
    """The scenario in the file at ``path``; :attr:`Scenario.origin` is its absolute path."""
    resolved = Path(path).expanduser().resolve()
    try:
        text = resolved.read_text("utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise ScenarioFileError(f"The scenario file {path} cannot be read: {reason}") from None
    return read_scenario(text, f" in {resolved}", origin=str(resolved))


def scenario_document(scenario: Scenario) -> dict[str, Any]:
    """The file keys of ``scenario`` (plain Python values, floats exact)."""
    document: dict[str, Any] = {
        "name": scenario.name, "summary": scenario.summary, "planner": scenario.planner,
        "q0": [float(v) for v in scenario.q0], "qf": [float(v) for v in scenario.qf],
    }
    if scenario.duration is not None and scenario.knot_rule is not None:
        rule = scenario.knot_rule
        document["duration"] = scenario.duration
        document["lift_off"] = {"displacement": rule.lift_off, "time": rule.lift_off_time}
        document["set_down"] = {"displacement": rule.set_down, "time": rule.set_down_time}
    document.update(run_length=scenario.run_length, h=scenario.h,
                    voltage_limit=scenario.voltage_limit,
                    model_gravity_scale=scenario.model_gravity_scale)
    if scenario.payload is not None:
        document["payload"] = {"mass": scenario.payload.mass, "time": scenario.payload.time}
    if scenario.model_payload:
        document["model_payload"] = True
    document["metrics"] = list(scenario.metrics)
    return document


def scenario_text(scenario: Scenario) -> str:
    """``scenario`` as a scenario file: one key a line, its unit in a comment. Values are
    JSON, which YAML reads back exactly (floats as their shortest repr)."""
    lines = [f"# Scenario {scenario.name} (schema: docs/running.md, \"Your own move\")."]
    for key, value in scenario_document(scenario).items():
        lines.append(f"{key}: {json.dumps(value)}  # {KEYS[key].unit}")
    return "\n".join(lines) + "\n"


def write_scenario(scenario: Scenario, path: Path) -> Scenario:
    """Write ``scenario`` to ``path`` and return it as read back (origin: the file)."""
    path.write_text(scenario_text(scenario), "utf-8")
    return load_scenario_file(path)


__all__ = [
    "KEYS",
    "METRICS",
    "PLANNERS",
    "STEP_METRICS",
    "TRACKING_METRICS",
    "load_scenario_file",
    "read_scenario",
    "scenario_document",
    "scenario_from_document",
    "scenario_text",
    "write_scenario",
]
