"""Checks to run before accepting a trajectory, worded like joint_trajectory_controller's.

Every check raises a :class:`~puma_upper.trajectory.errors.TrajectoryError` subclass whose
message is one sentence naming the fault, so a node can reject a goal with ``str(error)``.
Conventions: points are numbered from 0 as in a ``JointTrajectory`` message's ``points`` list
(joint_trajectory_controller's own wording), joints from 1 as in the thesis. Joint ranges and
limits are arguments (rad, rad/s, rad/s²); the PUMA 560's ranges are
:data:`puma_upper.trajectory.scenarios.PUMA560_JOINT_RANGES`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from puma_upper.trajectory.errors import (
    JointCountError,
    JointNameError,
    JointRangeError,
    KnotError,
    LimitError,
    NonFiniteError,
    TimeOrderError,
)
from puma_upper.trajectory.knots import KNOT_NAMES, Knots, Trajectory
from puma_upper.trajectory.polynomials import FloatArray, require_increasing
from puma_upper.trajectory.setpoints import SetpointTable
from puma_upper.trajectory.timing import positive_per_joint


def validate_joint_names(names: Sequence[str], expected: Sequence[str]) -> None:
    """Every incoming joint name is one of ``expected``, none repeated, none missing."""
    for name in names:
        if name not in expected:
            raise JointNameError(f"Incoming joint {name} doesn't match the controller's joints")
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise JointNameError(f"Incoming joint {name} appears more than once")
        seen.add(name)
    missing = [name for name in expected if name not in seen]
    if missing:
        raise JointNameError(f"Incoming trajectory has no values for joint {missing[0]}")


def joint_ranges_array(joint_ranges: npt.ArrayLike, n_joints: int) -> FloatArray:
    """``joint_ranges`` as shape (n, 2) of finite (lower, upper) rad with lower < upper."""
    ranges = np.asarray(joint_ranges, dtype=np.float64)
    if ranges.ndim != 2 or ranges.shape[1] != 2:
        raise KnotError(f"Joint ranges must have shape (n, 2), got {ranges.shape}")
    if ranges.shape[0] != n_joints:
        raise JointCountError(
            f"{ranges.shape[0]} joint ranges given, expected {n_joints} (one per joint)"
        )
    for i, (low, high) in enumerate(ranges):
        if not (math.isfinite(low) and math.isfinite(high)):
            raise NonFiniteError(f"The range of joint {i + 1} is not finite ([{low}, {high}])")
        if not low < high:
            raise KnotError(f"The range of joint {i + 1} is empty ([{low}, {high}] rad)")
    return ranges


def validate_points(
    times: npt.ArrayLike,
    positions: Iterable[npt.ArrayLike],
    *,
    n_joints: int,
    velocities: Iterable[npt.ArrayLike] | None = None,
    accelerations: Iterable[npt.ArrayLike] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Check the points of an incoming trajectory; return (times (P,), positions (P, n)).

    ``times`` are the points' ``time_from_start`` in s (≥ 0, strictly increasing), ``positions``
    one row of n joint angles (rad) per point; ``velocities`` and ``accelerations``, when given,
    must have a row per point of n finite values (or be empty rows, as in the message).
    """
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    rows = [np.asarray(row, dtype=np.float64).reshape(-1) for row in positions]
    if not rows:
        raise KnotError("Empty trajectory: it has no points")
    if len(rows) != t.size:
        raise KnotError(f"{len(rows)} points have positions but {t.size} have times")
    for p, row in enumerate(rows):
        if row.size != n_joints:
            raise JointCountError(
                f"Point {p} has {row.size} positions, expected {n_joints} (one per joint)"
            )
        _require_finite(row, f"Point {p} position")
    for plural, singular, given in (("velocities", "velocity", velocities),
                                    ("accelerations", "acceleration", accelerations)):
        if given is None:
            continue
        table = [np.asarray(values, dtype=np.float64).reshape(-1) for values in given]
        if len(table) != len(rows):
            raise KnotError(f"{len(table)} points have {plural} but {len(rows)} have positions")
        for p, array in enumerate(table):
            if array.size not in (0, n_joints):
                raise JointCountError(
                    f"Point {p} has {array.size} {singular} values, expected {n_joints} "
                    "(one per joint)"
                )
            _require_finite(array, f"Point {p} {singular}")
    for p, value in enumerate(t):
        if not math.isfinite(value):
            raise NonFiniteError(f"Time of point {p} is not finite ({value})")
    if t[0] < 0.0:
        raise TimeOrderError(f"Time of point 0 is {t[0]:.6f} s, before the trajectory starts")
    require_increasing(t)
    return t, np.stack(rows)


def validate_joint_ranges(positions: npt.ArrayLike, joint_ranges: npt.ArrayLike) -> None:
    """Every point (row of ``positions``, shape (P, n), rad) is inside the joint ranges."""
    q = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    ranges = joint_ranges_array(joint_ranges, q.shape[1])
    outside = (q < ranges[:, 0]) | (q > ranges[:, 1])
    if np.any(outside):
        p, i = (int(v) for v in np.argwhere(outside)[0])
        raise JointRangeError(
            f"Point {p} puts joint {i + 1} at {q[p, i]:.6f} rad, outside its range "
            f"[{ranges[i, 0]:.6f}, {ranges[i, 1]:.6f}] rad"
        )


def validate_knots(knots: Knots, joint_ranges: npt.ArrayLike) -> None:
    """The four knots (initial, lift-off, set-down, final) lie inside the joint ranges."""
    ranges = joint_ranges_array(joint_ranges, knots.n_joints)
    for name, q in zip(KNOT_NAMES, knots.positions, strict=True):
        outside = np.flatnonzero((q < ranges[:, 0]) | (q > ranges[:, 1]))
        if outside.size:
            i = int(outside[0])
            raise JointRangeError(
                f"The {name} knot puts joint {i + 1} at {q[i]:.6f} rad, outside its range "
                f"[{ranges[i, 0]:.6f}, {ranges[i, 1]:.6f}] rad"
            )


def validate_trajectory(
    trajectory: Trajectory,
    *,
    joint_ranges: npt.ArrayLike | None = None,
    v_max: npt.ArrayLike | None = None,
    a_max: npt.ArrayLike | None = None,
) -> None:
    """A planned trajectory's exact extrema respect the joint ranges and the limits.

    Paul's item 6 (§3.2): "the extrema of all the joint trajectories must be within the physical
    and geometric limits" — checked on the polynomials' true extrema, not on samples.
    """
    path = trajectory.path
    label = trajectory.label
    if joint_ranges is not None:
        ranges = joint_ranges_array(joint_ranges, path.n_joints)
        lows, t_lows, highs, t_highs = path.extremes(0)
        for i in range(path.n_joints):
            for value, when in ((lows[i], t_lows[i]), (highs[i], t_highs[i])):
                if not ranges[i, 0] <= value <= ranges[i, 1]:
                    raise JointRangeError(
                        f"The {label} trajectory takes joint {i + 1} to {value:.6f} rad at "
                        f"t = {when:.6f} s, outside its range "
                        f"[{ranges[i, 0]:.6f}, {ranges[i, 1]:.6f}] rad"
                    )
    for order, limits, quantity, unit in ((1, v_max, "velocity", "rad/s"),
                                          (2, a_max, "acceleration", "rad/s²")):
        if limits is None:
            continue
        limit = positive_per_joint(limits, path.n_joints, f"{quantity} limit", unit)
        peaks, when = path.peak_abs(order)
        _require_within(peaks, when, limit, quantity, unit)


def validate_table(
    table: SetpointTable,
    *,
    joint_ranges: npt.ArrayLike | None = None,
    v_max: npt.ArrayLike | None = None,
    a_max: npt.ArrayLike | None = None,
) -> None:
    """A setpoint table's samples respect the joint ranges and the limits (vectorised)."""
    if joint_ranges is not None:
        ranges = joint_ranges_array(joint_ranges, table.n_joints)
        outside = (table.q < ranges[:, 0]) | (table.q > ranges[:, 1])
        if np.any(outside):
            k, i = (int(v) for v in np.argwhere(outside)[0])
            raise JointRangeError(
                f"The setpoint at t = {table.t[k]:.6f} s puts joint {i + 1} at "
                f"{table.q[k, i]:.6f} rad, outside its range "
                f"[{ranges[i, 0]:.6f}, {ranges[i, 1]:.6f}] rad"
            )
    for values, limits, quantity, unit in ((table.qd, v_max, "velocity", "rad/s"),
                                           (table.qdd, a_max, "acceleration", "rad/s²")):
        if limits is None:
            continue
        limit = positive_per_joint(limits, table.n_joints, f"{quantity} limit", unit)
        rows = np.argmax(np.abs(values), axis=0)
        peaks = np.abs(values[rows, np.arange(table.n_joints)])
        _require_within(peaks, table.t[rows], limit, quantity, unit)


def _require_finite(values: FloatArray, label: str) -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise NonFiniteError(f"{label} of joint {bad[0] + 1} is not finite ({values[bad[0]]})")


def _require_within(
    peaks: FloatArray, when: FloatArray, limit: FloatArray, quantity: str, unit: str
) -> None:
    # A relative slack of 1e-9 lets a trajectory timed to touch its limit exactly pass.
    over = np.flatnonzero(peaks > limit * (1.0 + 1e-9))
    if over.size:
        i = int(over[0])
        raise LimitError(
            f"Joint {i + 1} {quantity} reaches {peaks[i]:.6f} {unit} at t = {when[i]:.6f} s, "
            f"above its limit {limit[i]:.6f} {unit}"
        )
