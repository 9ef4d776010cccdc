"""What the planners take (four knots and segment times, or N timed points) and what they return.

Thesis §3.2, after Paul: a joint-interpolated move has four positions per joint — initial,
lift-off, set-down, final (Fig. 3.2) — with the velocity and acceleration given at the initial
and final knots (normally zero) and continuity of position, velocity and acceleration required
at the two intermediate ones. :class:`Knots` holds those four; :class:`Waypoints` holds any
N ≥ 2 timed points with the same boundary rates, for the spline through all of them
(:mod:`puma_upper.trajectory.cubic_spline`). Both planners return a :class:`Trajectory`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import numpy.typing as npt

from puma_upper.trajectory.errors import (
    JointCountError,
    KnotError,
    NonFiniteError,
    SegmentTimeError,
)
from puma_upper.trajectory.polynomials import (
    FloatArray,
    PiecewisePolynomial,
    all_finite,
    readonly,
    require_increasing,
)

KNOT_NAMES = ("initial", "lift-off", "set-down", "final")
_LABELS = {
    "initial": "initial knot",
    "lift_off": "lift-off knot",
    "set_down": "set-down knot",
    "final": "final knot",
}

_PLANNER_LABELS = {"434": "4-3-4", "353": "3-5-3", "5cubic": "5-cubic"}

Durations = Sequence[float] | npt.NDArray[np.floating[Any]]
"""Segment times in s: a sequence of floats or a 1-D float array."""


def boundary_rates(n: int, *rates: npt.ArrayLike | None) -> tuple[FloatArray, ...]:
    """``rates`` (v_0, a_0, v_f, a_f) as float arrays, each omitted one as n zeros."""
    return tuple(
        np.zeros(n) if rate is None else np.asarray(rate, dtype=np.float64) for rate in rates
    )


@dataclass(frozen=True, eq=False)
class Knots:
    """The four knots of one move, every field shape (n,), positions in rad.

    Build with :meth:`Knots.of`, which accepts sequences and defaults the boundary rates to zero.
    ``initial_velocity``/``final_velocity`` are in rad/s, the accelerations in rad/s² (v_0, a_0,
    v_f, a_f of the thesis's boundary conditions 1–3 and 12–14, §3.2.1).
    """

    initial: FloatArray
    lift_off: FloatArray
    set_down: FloatArray
    final: FloatArray
    initial_velocity: FloatArray
    initial_acceleration: FloatArray
    final_velocity: FloatArray
    final_acceleration: FloatArray

    def __post_init__(self) -> None:
        names = [field.name for field in fields(self)]
        values = [np.asarray(getattr(self, name), dtype=np.float64) for name in names]
        n = values[0].size
        if n < 1:
            raise JointCountError("the initial knot has no joints; a move needs at least one")
        for name, value in zip(names, values, strict=True):
            label = _LABELS.get(name, name.replace("_", " "))
            if value.ndim != 1:
                raise KnotError(f"The {label} must be a 1-D array (one value per joint), "
                                f"got shape {value.shape}")
            if value.size != n:
                raise JointCountError(
                    f"The {label} has {value.size} values, expected {n} (one per joint)"
                )
        table = readonly(values)  # one (8, n) block; the fields are its read-only rows
        if not all_finite(table):
            row, joint = (int(v) for v in np.argwhere(~np.isfinite(table))[0])
            raise NonFiniteError(
                f"The {_LABELS.get(names[row], names[row].replace('_', ' '))} of joint {joint + 1} "
                f"is not finite "
                f"({table[row, joint]})"
            )
        for name, row_values in zip(names, table, strict=True):
            object.__setattr__(self, name, row_values)

    @classmethod
    def of(
        cls,
        initial: npt.ArrayLike,
        lift_off: npt.ArrayLike,
        set_down: npt.ArrayLike,
        final: npt.ArrayLike,
        *,
        initial_velocity: npt.ArrayLike | None = None,
        initial_acceleration: npt.ArrayLike | None = None,
        final_velocity: npt.ArrayLike | None = None,
        final_acceleration: npt.ArrayLike | None = None,
    ) -> Knots:
        """Knots from array-likes (rad, rad/s, rad/s²); omitted boundary rates are zero."""
        n = np.asarray(initial, dtype=np.float64).size
        return cls(
            np.asarray(initial, dtype=np.float64),
            np.asarray(lift_off, dtype=np.float64),
            np.asarray(set_down, dtype=np.float64),
            np.asarray(final, dtype=np.float64),
            *boundary_rates(n, initial_velocity, initial_acceleration, final_velocity,
                            final_acceleration),
        )

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return int(self.initial.size)

    @property
    def positions(self) -> FloatArray:
        """The four knot positions stacked, shape (4, n), in the order of :data:`KNOT_NAMES`."""
        return np.stack([self.initial, self.lift_off, self.set_down, self.final])

    @property
    def at_rest(self) -> bool:
        """True when the move starts and ends with zero velocity and acceleration."""
        return not any(
            np.any(v)
            for v in (self.initial_velocity, self.initial_acceleration, self.final_velocity,
                      self.final_acceleration)
        )


@dataclass(frozen=True, eq=False)
class Waypoints:
    """N ≥ 2 timed points of one move, for the spline through every one of them.

    ``times``: shape (N,), s, finite and strictly increasing (point 0 is where the move starts).
    ``positions``: shape (N, n), rad, one row per point. The boundary rates, shape (n,) each,
    are those of :class:`Knots`: v_0, a_0 at point 0 and v_f, a_f at point N − 1 (rad/s,
    rad/s²). Build with :meth:`Waypoints.of`, which defaults them to zero.
    """

    times: FloatArray
    positions: FloatArray
    initial_velocity: FloatArray
    initial_acceleration: FloatArray
    final_velocity: FloatArray
    final_acceleration: FloatArray

    def __post_init__(self) -> None:
        times = readonly(self.times)
        positions = readonly(self.positions)
        if times.ndim != 1 or times.size < 2:
            raise KnotError(f"A move through points needs at least 2 points, got times of shape "
                            f"{times.shape}")
        if positions.ndim != 2 or positions.shape[0] != times.size or positions.shape[1] < 1:
            raise JointCountError(
                f"The positions must have shape ({times.size}, n): one row of n >= 1 joint angles "
                f"per point, got {positions.shape}"
            )
        for p, value in enumerate(times):
            if not math.isfinite(value):
                raise NonFiniteError(f"Time of point {p} is not finite ({value})")
        if not all_finite(positions):
            p, i = (int(v) for v in np.argwhere(~np.isfinite(positions))[0])
            raise NonFiniteError(
                f"Point {p} position of joint {i + 1} is not finite ({positions[p, i]})"
            )
        require_increasing(times)
        n = positions.shape[1]
        for name in ("initial_velocity", "initial_acceleration", "final_velocity",
                     "final_acceleration"):
            rate = readonly(np.asarray(getattr(self, name), dtype=np.float64).reshape(-1))
            label = name.replace("_", " ")
            if rate.size != n:
                raise JointCountError(
                    f"The {label} has {rate.size} values, expected {n} (one per joint)"
                )
            if not all_finite(rate):
                i = int(np.argmax(~np.isfinite(rate)))
                raise NonFiniteError(f"The {label} of joint {i + 1} is not finite ({rate[i]})")
            object.__setattr__(self, name, rate)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)

    @classmethod
    def of(
        cls,
        times: npt.ArrayLike,
        positions: npt.ArrayLike,
        *,
        initial_velocity: npt.ArrayLike | None = None,
        initial_acceleration: npt.ArrayLike | None = None,
        final_velocity: npt.ArrayLike | None = None,
        final_acceleration: npt.ArrayLike | None = None,
    ) -> Waypoints:
        """Waypoints from array-likes (s, rad, rad/s, rad/s²); omitted boundary rates are zero."""
        rows = np.asarray(positions, dtype=np.float64)
        return cls(
            np.asarray(times, dtype=np.float64), rows,
            *boundary_rates(rows.shape[1] if rows.ndim == 2 else 0, initial_velocity,
                            initial_acceleration, final_velocity, final_acceleration),
        )

    @property
    def n_points(self) -> int:
        """Number of points N."""
        return int(self.times.size)

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return int(self.positions.shape[1])


def check_durations(durations: Durations, count: int, planner: str) -> tuple[float, ...]:
    """The segment times as floats, or :class:`SegmentTimeError` naming the bad one.

    Every planner divides by its segment times (eq. 3.34–3.35), and the 4-3-4 system (3.77) is
    invertible for all positive times (det C = 12 (3t_2² + 2t_2(t_1 + t_n) + t_1 t_n) /
    (t_1² t_2⁴ t_n²) > 0) but singular for some negative ones, so anything but a positive finite
    number of seconds is refused.
    """
    values = tuple(float(d) for d in durations)
    if len(values) != count:
        raise SegmentTimeError(
            f"The {planner} planner needs {count} segment times, got {len(values)}"
        )
    for j, value in enumerate(values, start=1):
        if not (math.isfinite(value) and value > 0.0):
            raise SegmentTimeError(
                f"Segment {j} time is {value} s; the {planner} planner needs positive finite "
                "segment times"
            )
    return values


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A planned reference: the piecewise polynomial and what its boundaries are.

    ``method`` is ``"434"``, ``"353"``, ``"5cubic"``, ``"ncubic"`` (the spline through N points)
    or ``"step"``; ``knot_names`` has one entry per segment boundary (``path.breaks``), e.g.
    ("initial", "lift-off", "extra-1", "extra-2", "set-down", "final") for the 5-cubic.
    """

    method: str
    path: PiecewisePolynomial
    knot_names: tuple[str, ...]

    def __post_init__(self) -> None:
        if len(self.knot_names) != self.path.breaks.size:
            raise KnotError(
                f"{len(self.knot_names)} knot names for {self.path.breaks.size} segment boundaries"
            )

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return self.path.n_joints

    @property
    def label(self) -> str:
        """The planner as the thesis names it: "4-3-4", "3-5-3", "5-cubic"; the spline through N
        points is the (N+1)-cubic, e.g. "6-cubic" for 5 points."""
        if self.method == "ncubic":
            return f"{self.path.n_segments}-cubic"
        return _PLANNER_LABELS.get(self.method, self.method)

    @property
    def knot_times(self) -> FloatArray:
        """Times of the knots (segment boundaries) in s, shape (S+1,)."""
        return self.path.breaks

    @property
    def knot_positions(self) -> FloatArray:
        """Positions at the knots in rad, shape (S+1, n)."""
        return self.path.evaluate(self.path.breaks)[0]

    @property
    def duration(self) -> float:
        """End time minus start time, s."""
        return self.path.end - self.path.start
