"""What a scenario is: a move (or a held setpoint), its run, and what the law's model is told.

A :class:`Scenario` holds the facts of a scenario file (:mod:`puma_upper.trajectory.scenario_files`)
and the trajectory they plan: q0 → qf in ``duration`` s with lift-off and set-down knots placed
by its :class:`KnotRule` (the 4-3-4, 3-5-3 or 5-cubic planner, thesis §3.2), or, with planner
``step``, the constant setpoint qf over the whole run.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from puma_description.parameters import load_parameters
from puma_msgs_py.limits import check_samples
from puma_upper.trajectory.errors import SamplingError
from puma_upper.trajectory.knots import Knots, Trajectory
from puma_upper.trajectory.planning import plan
from puma_upper.trajectory.polynomials import FloatArray, PiecewisePolynomial, readonly
from puma_upper.trajectory.setpoints import SetpointTable, sample

PUMA560_JOINT_RANGES: FloatArray = readonly(np.asarray(load_parameters().joint_limits))
"""Joint ranges of joints 1–3 (rad, shape (3, 2), rows (lower, upper)), from the plant's
parameter file (thesis Fig. 3.1: −160..160°, −225..45°, −45..225°)."""

STEP = "step"
"""The planner name of a constant setpoint (a step from wherever the arm is at t = 0)."""
PAYLOAD_LOCATION = "wrist centre (end of link 3)"
"""Where the plant attaches a payload (its parameter file's ``payload_position``)."""


@dataclass(frozen=True)
class Payload:
    """A point mass added to the arm during a run."""

    mass: float
    """kg (2.5: the PUMA 560's rated payload)."""
    time: float
    """s after the start of the run."""
    location: str = PAYLOAD_LOCATION
    """Where it is attached."""


@dataclass(frozen=True)
class KnotRule:
    """Where a rest-to-rest move's lift-off and set-down knots lie.

    ``lift_off`` / ``set_down``: fractions of each joint's displacement q0 → qf; ``lift_off_time``
    / ``set_down_time``: fractions of the move's duration at which they are reached.
    """

    lift_off: float
    set_down: float
    lift_off_time: float
    set_down_time: float

    def knots(self, q_from: npt.ArrayLike, q_to: npt.ArrayLike) -> Knots:
        """Rest-to-rest knots from ``q_from`` to ``q_to`` (rad)."""
        start = np.asarray(q_from, dtype=np.float64)
        delta = np.asarray(q_to, dtype=np.float64) - start
        return Knots.of(start, start + self.lift_off * delta, start + self.set_down * delta, q_to)

    def durations(self, duration: float) -> tuple[float, float, float]:
        """(t_1, t_mid, t_n) in s of a move of ``duration`` s."""
        return (
            self.lift_off_time * duration,
            (self.set_down_time - self.lift_off_time) * duration,
            (1.0 - self.set_down_time) * duration,
        )


def step_to(q_to: npt.ArrayLike, run_length: float) -> Trajectory:
    """A constant reference ``q_to`` (rad) over [0, ``run_length``] s: a step from wherever the
    arm is at t = 0."""
    return Trajectory(STEP, PiecewisePolynomial.constant(0.0, run_length, q_to), ("step", "end"))


@dataclass(frozen=True, eq=False)
class Scenario:
    """One scenario: the facts of its file and the reference they plan.

    Attributes
    ----------
    name: e.g. ``"standard"``.
    summary: one line for ``puma`` listings.
    planner: ``"434"``, ``"353"``, ``"5cubic"`` or ``"step"``.
    q0: the arm's joint positions at t = 0, rad, shape (3,) (at rest, brakes on; released at 0).
    qf: the final joint positions, rad, shape (3,).
    duration: s of the move q0 → qf (None for ``step``).
    knot_rule: where the lift-off and set-down knots lie (None for ``step``).
    run_length: s; the table holds qf after the move.
    h: sampling step, s.
    voltage_limit: motor voltage limit, ±V.
    payload: the payload added during the run, or None.
    model_payload: True if the law's internal model is told of the payload when it is added
        (the thesis's computed torque: "load variation can be accounted for, as long as the
        load variation is known", §6.2).
    model_gravity_scale: gravity factor of the law's internal model (1.0, or 0.5 in mismatch).
    metrics: names of the metrics reported (``peak``, ``static``, ``rms``, ``total`` …).
    origin: what a node is given to load the same scenario: a built-in's name, the absolute
        path of its file, or ``""`` (built in code; write it to a file first).
    trajectory: the reference planned from the above.
    """

    name: str
    summary: str
    planner: str
    q0: FloatArray
    qf: FloatArray
    duration: float | None
    knot_rule: KnotRule | None
    run_length: float
    h: float
    voltage_limit: float
    payload: Payload | None = None
    model_payload: bool = False
    model_gravity_scale: float = 1.0
    metrics: tuple[str, ...] = ()
    origin: str = ""
    trajectory: Trajectory = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "q0", readonly(self.q0))
        object.__setattr__(self, "qf", readonly(self.qf))
        if self.planner == STEP:
            trajectory = step_to(self.qf, self.run_length)
        else:
            if self.duration is None or self.knot_rule is None:
                raise SamplingError(f"The {self.planner} move {self.name} needs a duration "
                                    "and a knot rule")
            rule = self.knot_rule
            trajectory = plan(self.planner, rule.knots(self.q0, self.qf),
                              rule.durations(self.duration))
        object.__setattr__(self, "trajectory", trajectory)

    def setpoints(self, h: float | None = None, run_length: float | None = None) -> SetpointTable:
        """The reference sampled every ``h`` s (default :attr:`h`) over the whole run.

        ``run_length`` (s, default :attr:`run_length`) may lengthen the final hold; one that
        would cut the move short raises :class:`SamplingError`, one beyond the limits of
        :func:`~puma_msgs_py.limits.check_samples` :class:`~puma_msgs_py.limits.LimitError`.
        """
        length = self.run_length if run_length is None else run_length
        check_samples("the run", length, self.h if h is None else h)
        if length < self.trajectory.path.end:
            raise SamplingError(
                f"A run length of {length:g} s would cut the {self.name} move, which ends at "
                f"{self.trajectory.path.end:.6g} s"
            )
        return sample(self.trajectory, self.h if h is None else h, until=length)


__all__ = ["PAYLOAD_LOCATION", "PUMA560_JOINT_RANGES", "STEP", "KnotRule", "Payload", "Scenario",
           "step_to"]
