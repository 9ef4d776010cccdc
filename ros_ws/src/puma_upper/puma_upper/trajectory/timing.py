"""Segment times from per-joint velocity and acceleration limits (Paul's time considerations).

Thesis §3.2, item 7b: the segment times are "based on the maximum velocity and acceleration of
the joints, and the maximum of these times is used (i.e. the maximum time of the slowest joint is
used for normalization)". Here the times keep fixed proportions (by default 1/4, 1/2, 1/4 of the
move, the standard scenario's knot times) and are scaled by one factor λ, the smallest for which
no joint exceeds either limit:

    λ = max_i max(V_i / v_max,i , sqrt(A_i / a_max,i))

where V_i, A_i are joint i's exact peak |q̇|, |q̈| of the plan with the unscaled proportions. For
a rest-to-rest move (zero boundary velocity and acceleration) the plan with times λ·p is exactly
q(τ / λ) — the time-scaled plan meets the same knots and continuity conditions, and the solution
is unique — so its peaks are V_i / λ and A_i / λ²: the slowest joint reaches its limit, every
other joint stays within its own. With non-zero boundary rates that scaling law does not hold,
and the times must be given.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from puma_upper.trajectory.errors import JointCountError, NonFiniteError, TimingError
from puma_upper.trajectory.knots import Durations, Knots
from puma_upper.trajectory.planning import plan
from puma_upper.trajectory.polynomials import FloatArray

DEFAULT_PROPORTIONS = (0.25, 0.5, 0.25)


def positive_per_joint(values: npt.ArrayLike, n_joints: int, label: str, unit: str) -> FloatArray:
    """``values`` as shape (n,), each positive and finite, or an error naming the bad joint."""
    array = np.asarray(values, dtype=np.float64).reshape(-1)
    if array.size != n_joints:
        raise JointCountError(
            f"The {label} has {array.size} values, expected {n_joints} (one per joint)"
        )
    for i, value in enumerate(array):
        if not math.isfinite(value):
            raise NonFiniteError(f"The {label} of joint {i + 1} is not finite ({value})")
        if value <= 0.0:
            raise TimingError(f"The {label} of joint {i + 1} is {value} {unit}; it must be > 0")
    return array


def durations_for_limits(
    method: str,
    knots: Knots,
    v_max: npt.ArrayLike,
    a_max: npt.ArrayLike,
    *,
    proportions: Durations = DEFAULT_PROPORTIONS,
) -> tuple[float, ...]:
    """Shortest segment times in the given ``proportions`` that respect the limits (s).

    ``v_max`` (rad/s) and ``a_max`` (rad/s²) are per joint, shape (n,). Returns the three times
    (t_1, t_mid, t_n) for :func:`~puma_upper.trajectory.planning.plan`; the slowest joint sets
    them. Raises :class:`TimingError` when the move is not rest-to-rest or no joint moves.
    """
    v_limit = positive_per_joint(v_max, knots.n_joints, "velocity limit", "rad/s")
    a_limit = positive_per_joint(a_max, knots.n_joints, "acceleration limit", "rad/s²")
    if not knots.at_rest:
        raise TimingError(
            "Segment times can be derived from the limits only for a move that starts and ends at "
            "rest (zero velocity and acceleration); give the segment times instead"
        )
    unit = plan(method, knots, proportions).path
    v_peak, _ = unit.peak_abs(1)
    a_peak, _ = unit.peak_abs(2)
    scale = float(np.max(np.maximum(v_peak / v_limit, np.sqrt(a_peak / a_limit))))
    if scale == 0.0:
        raise TimingError(
            "No joint moves (all four knots coincide), so the limits set no segment time; "
            "give the segment times instead"
        )
    return tuple(scale * float(p) for p in proportions)
