"""The project's named scenarios, as data, and the PUMA 560's joint ranges.

Every comparison in the project runs on these (offline vs graph, law vs law, ours vs the
thesis), so they live in one place. Facts copied from the project's scenario specification
(team reference "Standard scenarios", 2024) and the thesis (Gibbs 1991):

- ``standard``: 5-cubic (§3.2.2) from q0 = (0, 0, 0) to qf = (1, −1, 1) rad in 4 s; lift-off at
  10 % and set-down at 90 % of each joint's displacement, reached at 1 s and 3 s; the two extra
  knots evenly (in time) between them; zero velocity and acceleration at both ends; then hold qf
  for 2 s (run length 6 s). h = 5 ms (200 Hz); motor voltage limit ±40 V. Metrics per joint:
  peak |e|, static |e| (at the end of the run), RMS e, e_total = Σ|e(k)|·h (thesis ch. 7).
- ``standard-434``, ``standard-353``: the same knots and times with the 4-3-4 / 3-5-3 planner.
- ``payload``: as ``standard``, plus a 2.5 kg point mass (the PUMA 560's rated payload) at the
  wrist centre (end of link 3) from t = 3 s; metric: e_total of the error the payload adds.
- ``setpoint``: a step to qf = (0.5, −0.5, 0.5) rad from q0 = 0, held 3 s; metrics: static
  error, overshoot, 2 % settling time.
- ``mismatch``: as ``standard``, with the law's internal model built with gravity × 0.5
  (thesis §6.2.4: computed torque alone leaves ≈ 0.11 rad static error on joint 2).
- Joint ranges (thesis Fig. 3.1, joints 1–3): −160..160°, −225..45°, −45..225°.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from puma_description.parameters import load_parameters
from puma_upper.trajectory.errors import SamplingError, UnknownScenarioError
from puma_upper.trajectory.knots import Knots, Trajectory
from puma_upper.trajectory.planning import plan
from puma_upper.trajectory.polynomials import FloatArray, PiecewisePolynomial, readonly
from puma_upper.trajectory.setpoints import SetpointTable, sample

PUMA560_JOINT_RANGES: FloatArray = readonly(np.asarray(load_parameters().joint_limits))
"""Joint ranges of joints 1–3 (rad, shape (3, 2), rows (lower, upper)), from the plant's
parameter file (thesis Fig. 3.1: −160..160°, −225..45°, −45..225°)."""

H = 0.005
"""Sampling step of every scenario, s (200 Hz, thesis §2.3)."""
VOLTAGE_LIMIT = 40.0
"""Motor voltage limit, ±V."""
LIFT_OFF_FRACTION = 0.1
"""Lift-off knot: this fraction of each joint's displacement …"""
SET_DOWN_FRACTION = 0.9
"""Set-down knot: this fraction of each joint's displacement …"""
LIFT_OFF_TIME_FRACTION = 0.25
"""… reached at this fraction of the move's duration (1 s of 4 s)."""
SET_DOWN_TIME_FRACTION = 0.75
"""… reached at this fraction of the move's duration (3 s of 4 s)."""

STANDARD_Q0 = (0.0, 0.0, 0.0)
STANDARD_QF = (1.0, -1.0, 1.0)
STANDARD_DURATION = 4.0
STANDARD_RUN_LENGTH = 6.0
SETPOINT_QF = (0.5, -0.5, 0.5)
SETPOINT_RUN_LENGTH = 3.0

TRACKING_METRICS = ("peak", "static", "rms", "total")
STEP_METRICS = ("static", "overshoot", "settling_2pct")


@dataclass(frozen=True)
class Payload:
    """A point mass added to the arm during a run."""

    mass: float
    """kg (2.5: the PUMA 560's rated payload)."""
    time: float
    """s after the start of the run."""
    location: str
    """Where it is attached (``"wrist centre (end of link 3)"``)."""


@dataclass(frozen=True, eq=False)
class Scenario:
    """One named scenario: the reference and the facts other modules need to run it.

    Attributes
    ----------
    name: the registry key, e.g. ``"standard"``.
    summary: one line for ``puma`` listings.
    q0: the arm's joint positions at t = 0, rad, shape (n,) (at rest, brakes on; released at 0).
    trajectory: the reference; for ``setpoint`` a constant (method ``"step"``).
    run_length: s; the table holds the final position after the trajectory's last knot.
    h: sampling step, s.
    voltage_limit: motor voltage limit, ±V.
    payload: the payload added during the run, or None.
    model_gravity_scale: gravity factor of the law's internal model (1.0, or 0.5 in mismatch).
    metrics: names of the metrics reported (``peak``, ``static``, ``rms``, ``total`` …).
    """

    name: str
    summary: str
    q0: FloatArray
    trajectory: Trajectory
    run_length: float
    h: float = H
    voltage_limit: float = VOLTAGE_LIMIT
    payload: Payload | None = None
    model_gravity_scale: float = 1.0
    metrics: tuple[str, ...] = TRACKING_METRICS

    def setpoints(self, h: float | None = None, run_length: float | None = None) -> SetpointTable:
        """The reference sampled every ``h`` s (default :attr:`h`) over the whole run.

        ``run_length`` (s, default :attr:`run_length`) may lengthen the final hold; one that
        would cut the move short raises :class:`SamplingError`.
        """
        length = self.run_length if run_length is None else run_length
        if length < self.trajectory.path.end:
            raise SamplingError(
                f"A run length of {length:g} s would cut the {self.name} move, which ends at "
                f"{self.trajectory.path.end:.6g} s"
            )
        return sample(self.trajectory, self.h if h is None else h, until=length)


def pick_and_place_knots(q_from: npt.ArrayLike, q_to: npt.ArrayLike) -> Knots:
    """Rest-to-rest knots with lift-off at 10 % and set-down at 90 % of the displacement (rad)."""
    start = np.asarray(q_from, dtype=np.float64)
    delta = np.asarray(q_to, dtype=np.float64) - start
    return Knots.of(
        start, start + LIFT_OFF_FRACTION * delta, start + SET_DOWN_FRACTION * delta, q_to
    )


def pick_and_place_durations(duration: float) -> tuple[float, float, float]:
    """(t_1, t_mid, t_n) in s: lift-off at 1/4 and set-down at 3/4 of ``duration`` (s)."""
    return (
        LIFT_OFF_TIME_FRACTION * duration,
        (SET_DOWN_TIME_FRACTION - LIFT_OFF_TIME_FRACTION) * duration,
        (1.0 - SET_DOWN_TIME_FRACTION) * duration,
    )


def standard_move(method: str = "5cubic") -> Trajectory:
    """The standard move q0 = (0, 0, 0) → qf = (1, −1, 1) rad in 4 s, planned with ``method``."""
    return plan(
        method,
        pick_and_place_knots(STANDARD_Q0, STANDARD_QF),
        pick_and_place_durations(STANDARD_DURATION),
    )


def step_to(q_to: npt.ArrayLike, run_length: float) -> Trajectory:
    """A constant reference ``q_to`` (rad) over [0, ``run_length``] s: a step from wherever the
    arm is at t = 0."""
    return Trajectory("step", PiecewisePolynomial.constant(0.0, run_length, q_to),
                      ("step", "end"))


def _tracking(
    name: str,
    summary: str,
    method: str,
    *,
    payload: Payload | None = None,
    model_gravity_scale: float = 1.0,
    metrics: tuple[str, ...] = TRACKING_METRICS,
) -> Scenario:
    return Scenario(
        name=name,
        summary=summary,
        q0=readonly(STANDARD_Q0),
        trajectory=standard_move(method),
        run_length=STANDARD_RUN_LENGTH,
        payload=payload,
        model_gravity_scale=model_gravity_scale,
        metrics=metrics,
    )


def _build(name: str) -> Scenario:
    if name == "standard":
        return _tracking(name, "5-cubic (0,0,0) -> (1,-1,1) rad in 4 s, hold 2 s", "5cubic")
    if name == "standard-434":
        return _tracking(name, "as standard, 4-3-4 planner", "434")
    if name == "standard-353":
        return _tracking(name, "as standard, 3-5-3 planner", "353")
    if name == "payload":
        return _tracking(
            name, "as standard, 2.5 kg at the wrist centre from t = 3 s", "5cubic",
            payload=Payload(mass=2.5, time=3.0, location="wrist centre (end of link 3)"),
            metrics=("added_total",),
        )
    if name == "mismatch":
        return _tracking(
            name, "as standard, the law's model built with gravity x 0.5", "5cubic",
            model_gravity_scale=0.5,
        )
    return Scenario(
        name="setpoint",
        summary="step to (0.5,-0.5,0.5) rad from rest at 0, 3 s",
        q0=readonly(STANDARD_Q0),
        trajectory=step_to(SETPOINT_QF, SETPOINT_RUN_LENGTH),
        run_length=SETPOINT_RUN_LENGTH,
        metrics=STEP_METRICS,
    )


SCENARIO_NAMES = ("standard", "standard-434", "standard-353", "payload", "setpoint", "mismatch")


@functools.cache
def scenario(name: str) -> Scenario:
    """The scenario called ``name`` (one of :data:`SCENARIO_NAMES`); immutable, so cached."""
    if name not in SCENARIO_NAMES:
        raise UnknownScenarioError(
            f"Unknown scenario {name!r}; expected one of {', '.join(SCENARIO_NAMES)}"
        )
    return _build(name)

