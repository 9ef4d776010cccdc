"""Where a move may start: at the arm's measured position, within a tolerance.

Plain library (no rclpy). A setpoint table whose first point is far from where the arm is
would have the DSPs' laws close the whole gap in one sample, on the amplifier's rail; the
upper level refuses such a goal with :class:`StartOffsetError` (one sentence naming the joint,
both angles and the tolerance) before anything is downloaded.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from puma_upper.trajectory import TrajectoryError

DEFAULT_START_TOLERANCE = 0.05
"""rad: how far a goal's first point may be from the arm's position, per joint (2.9°)."""


class StartOffsetError(TrajectoryError):
    """A goal's first point is further from the arm's measured position than the tolerance."""


def check_tolerance(tolerance: float) -> float:
    """``tolerance`` (rad) if it is a finite number >= 0; else :class:`TrajectoryError`."""
    if not (math.isfinite(tolerance) and tolerance >= 0.0):
        raise TrajectoryError(f"The start tolerance is {tolerance!r} rad; it must be >= 0")
    return tolerance


def check_start(first: npt.ArrayLike, measured: npt.ArrayLike, tolerance: float) -> None:
    """Refuse a move whose first point ``first`` (rad, one per joint) is more than
    ``tolerance`` (rad) from the arm's ``measured`` position (rad) on any joint.

    ``tolerance`` 0 means unchecked (as joint_trajectory_controller reads a zero tolerance);
    the joint furthest off is named.
    """
    if check_tolerance(tolerance) == 0.0:
        return
    start = np.asarray(first, dtype=np.float64)
    where = np.asarray(measured, dtype=np.float64)
    offset = np.abs(start - where)
    j = int(np.argmax(offset))
    if offset[j] > tolerance:
        raise StartOffsetError(
            f"Point 0 puts joint {j + 1} at {start[j]:.6f} rad, {offset[j]:.6f} rad from the "
            f"arm's position {where[j]:.6f} rad (start tolerance {tolerance:g} rad); start the "
            "goal where the arm is"
        )


__all__ = ["DEFAULT_START_TOLERANCE", "StartOffsetError", "check_start", "check_tolerance"]
