"""The project's named scenarios, a user's scenario file, and a point-to-point move.

Every comparison in the project runs on the named scenarios (offline vs graph, law vs law, ours
vs the thesis). Their facts live in one place, the scenario files shipped with this package
(``puma_upper/data/scenarios/<name>.yaml``, the schema of
:mod:`puma_upper.trajectory.scenario_files`), copied from the project's scenario specification
(team reference "Standard scenarios", 2024) and the thesis (Gibbs 1991):

- ``standard``: 5-cubic (§3.2.2) from q0 = (0, 0, 0) to qf = (1, −1, 1) rad in 4 s; lift-off at
  10 % and set-down at 90 % of each joint's displacement, reached at 1 s and 3 s; then hold qf
  for 2 s (run length 6 s); h = 5 ms.
- ``standard-434``, ``standard-353``: the same knots and times with the 4-3-4 / 3-5-3 planner.
- ``payload``: as ``standard``, plus 2.5 kg at the wrist centre from t = 3 s.
- ``setpoint``: a step to qf = (0.5, −0.5, 0.5) rad from q0 = 0, held 3 s.
- ``mismatch``: as ``standard``, with the law's internal model built with gravity × 0.5.

:func:`resolve_scenario` takes what a user or a node is given: a built-in name or a file path.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy.typing as npt

from puma_upper.trajectory.errors import ScenarioFileError, UnknownScenarioError
from puma_upper.trajectory.knots import Knots, Trajectory
from puma_upper.trajectory.planning import plan
from puma_upper.trajectory.scenario_data import (
    PUMA560_JOINT_RANGES,
    STEP,
    KnotRule,
    Payload,
    Scenario,
    step_to,
)
from puma_upper.trajectory.scenario_files import (
    STEP_METRICS,
    TRACKING_METRICS,
    load_scenario_file,
    read_scenario,
    scenario_document,
    scenario_from_document,
)

SCENARIO_NAMES = (
    "standard", "standard-434", "standard-353", "payload", "payload-unknown", "setpoint",
    "mismatch",
)
"""The built-in scenarios, one file each in ``puma_upper/data/scenarios``."""
SCENARIO_SUFFIXES = (".yaml", ".yml")
POINT_TO_POINT = "point-to-point"
"""The name of a :func:`point_to_point` move."""


def builtin_scenario_text(name: str) -> str:
    """The shipped file of the built-in scenario ``name``."""
    folder = resources.files("puma_upper").joinpath("data", "scenarios")
    return folder.joinpath(f"{name}.yaml").read_text("utf-8")


@functools.cache
def scenario(name: str) -> Scenario:
    """The built-in scenario ``name`` (one of :data:`SCENARIO_NAMES`); immutable, so cached."""
    if name not in SCENARIO_NAMES:
        raise UnknownScenarioError(
            f"Unknown scenario {name!r}; expected one of {', '.join(SCENARIO_NAMES)}"
        )
    where = f" in puma_upper/data/scenarios/{name}.yaml"
    loaded = read_scenario(builtin_scenario_text(name), where, origin=name)
    if loaded.name != name:
        raise ScenarioFileError(f"name{where} is {loaded.name!r}; it must be {name!r}")
    return loaded


def is_scenario_path(reference: str) -> bool:
    """Whether ``reference`` names a file: it ends in .yaml / .yml, holds a ``/``, or is an
    existing path that is not a built-in name (a built-in name is never shadowed)."""
    if reference.endswith(SCENARIO_SUFFIXES) or "/" in reference:
        return True
    return reference not in SCENARIO_NAMES and Path(reference).exists()


def resolve_scenario(reference: str) -> Scenario:
    """The scenario ``reference`` names: a scenario file's path (see :func:`is_scenario_path`)
    or a built-in name. A bad file raises ScenarioFileError, an unknown name
    UnknownScenarioError, each one sentence."""
    if is_scenario_path(reference):
        return load_scenario_file(reference)
    return scenario(reference)


def standard_rule() -> KnotRule:
    """The standard scenario's knot rule: lift-off at 10 % and set-down at 90 % of each joint's
    displacement, at 1/4 and 3/4 of the move's duration."""
    rule = scenario("standard").knot_rule
    assert rule is not None  # the standard scenario is a move
    return rule


def pick_and_place_knots(q_from: npt.ArrayLike, q_to: npt.ArrayLike) -> Knots:
    """Rest-to-rest knots by the standard rule (lift-off 10 %, set-down 90 %), rad."""
    return standard_rule().knots(q_from, q_to)


def pick_and_place_durations(duration: float) -> tuple[float, float, float]:
    """(t_1, t_mid, t_n) in s by the standard rule: lift-off at 1/4, set-down at 3/4 of
    ``duration`` (s)."""
    return standard_rule().durations(duration)


def standard_move(method: str = "5cubic") -> Trajectory:
    """The standard move q0 = (0, 0, 0) → qf = (1, −1, 1) rad in 4 s, planned with ``method``."""
    standard = scenario("standard")
    assert standard.duration is not None  # the standard scenario is a move
    rule = standard_rule()
    return plan(method, rule.knots(standard.q0, standard.qf), rule.durations(standard.duration))


def point_to_point_document(
    q_from: Sequence[float], q_to: Sequence[float], duration: float, planner: str,
    run_length: float | None = None,
) -> dict[str, Any]:
    """The scenario-file keys of a move ``q_from`` → ``q_to`` (rad) in ``duration`` s with
    ``planner``: the standard scenario's knot rule, step and hold (``run_length`` None: the
    move, then qf held as long as the standard scenario holds it, 2 s)."""
    standard = scenario("standard")
    assert standard.duration is not None  # the standard scenario is a move
    document = scenario_document(standard)
    hold = standard.run_length - standard.duration
    document.update(
        name=POINT_TO_POINT, summary=f"{planner} move in {duration!r} s", planner=planner,
        q0=list(q_from), qf=list(q_to), duration=duration,
        run_length=duration + hold if run_length is None else run_length,
    )
    return document


def point_to_point(
    q_from: Sequence[float], q_to: Sequence[float], duration: float, planner: str,
    run_length: float | None = None, *, labels: Mapping[str, str] | None = None,
) -> Scenario:
    """:func:`point_to_point_document` as a :class:`Scenario`, every key checked as in a file
    (``labels`` rename the keys in a refusal, e.g. ``{"qf": "--to"}``)."""
    return scenario_from_document(
        point_to_point_document(q_from, q_to, duration, planner, run_length), labels=labels
    )


__all__ = [
    "POINT_TO_POINT",
    "PUMA560_JOINT_RANGES",
    "SCENARIO_NAMES",
    "SCENARIO_SUFFIXES",
    "STEP",
    "STEP_METRICS",
    "TRACKING_METRICS",
    "KnotRule",
    "Payload",
    "Scenario",
    "builtin_scenario_text",
    "is_scenario_path",
    "pick_and_place_durations",
    "pick_and_place_knots",
    "point_to_point",
    "point_to_point_document",
    "resolve_scenario",
    "scenario",
    "standard_move",
    "step_to",
]
