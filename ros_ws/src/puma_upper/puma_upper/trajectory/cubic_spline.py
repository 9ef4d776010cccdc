"""The (N+1)-cubic spline through N points (Lin, Chang & Luh 1983); the 5-cubic is its N = 4 case.

N ≥ 2 timed points (τ_p, θ_p) per joint, with velocity and acceleration given at both ends
(v_0, a_0, v_f, a_f): a cubic spline with continuous position, velocity and acceleration (C2)
and breaks only at the points has 4(N − 1) coefficients for 4N − 2 conditions (N positions,
3(N − 2) continuity, 4 end rates). Two extra knots whose positions are free — "it is not
necessary to know these locations exactly" (thesis §3.2.2) — make N + 1 cubics: 4(N + 1)
coefficients for N positions, 3N continuity and 4 end rates, a square system.

Segment k, between knots τ_k and τ_{k+1} (T_k = τ_{k+1} − τ_k s), written with the accelerations
M_k = q̈(τ_k) at its ends, s = τ − τ_k:

    q(τ_k + s) = θ_k + b_k s + M_k s² / 2 + (M_{k+1} − M_k) s³ / (6 T_k)
    b_k = (θ_{k+1} − θ_k) / T_k − T_k (2 M_k + M_{k+1}) / 6      velocity leaving knot k
    e_k = (θ_{k+1} − θ_k) / T_k + T_k (M_k + 2 M_{k+1}) / 6      velocity reaching knot k + 1

so position and acceleration are continuous by construction. What is left is velocity:

    b_0 = v_0,   b_k = e_{k−1} (k = 1 … S − 1),   e_{S−1} = v_f,   with M_0 = a_0, M_S = a_f,

S + 1 = N + 2 linear equations in the inner accelerations M_1 … M_{S−1} and the two free
positions. Equation k involves only the unknowns of knots k − 1, k and k + 1, so with the
unknowns ordered by knot the matrix is banded (at most two diagonals either side); it depends on
the times only, and ``scipy.linalg.solve_banded`` (LAPACK gbsv, partial pivoting) solves all
joints at once, one right-hand-side column each.

Where the extra knots go: by default (Lin, Chang & Luh; Biagiotti & Melchiorri, "Trajectory
Planning for Automatic Machines and Robots", 2008, §4.4.4) at the midpoints of the first and the
last interval, (τ_0 + τ_1)/2 and (τ_{N−2} + τ_{N−1})/2; with N = 2, one interval, at its thirds.
The thesis's 5-cubic puts both inside the middle interval of its four knots, at its thirds
(eq. 3.91–3.97 are the closed form of that case): :func:`~puma_upper.trajectory.plan_5cubic` is
:func:`spline_path` with those two extra knots.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import scipy  # submodules load on first use: scipy.linalg only when a spline is planned

from puma_upper.trajectory.errors import KnotError
from puma_upper.trajectory.knots import Trajectory, Waypoints
from puma_upper.trajectory.polynomials import FloatArray, PiecewisePolynomial

PLANNER = "(N+1)-cubic"


def default_extra_knots(times: FloatArray) -> tuple[float, float]:
    """Times (s) of the two free knots: the midpoints of the first and last of the intervals
    between ``times`` (shape (N,), increasing), or the thirds of the only one when N = 2."""
    if times.size == 2:
        step = (times[1] - times[0]) / 3.0
        return float(times[0] + step), float(times[1] - step)
    return float(0.5 * (times[0] + times[1])), float(0.5 * (times[-2] + times[-1]))


def _checked_extra_knots(times: FloatArray, extra_knots: Sequence[float]) -> FloatArray:
    extra = np.asarray(extra_knots, dtype=np.float64).reshape(-1)
    if extra.size != 2:
        raise KnotError(f"The {PLANNER} spline has 2 extra knots, got {extra.size}")
    for j, value in enumerate(extra, start=1):
        if not (math.isfinite(value) and times[0] < value < times[-1]) or np.any(times == value):
            raise KnotError(
                f"Extra knot {j} at t = {value:.6f} s must lie strictly inside the move "
                f"({times[0]:.6f}..{times[-1]:.6f} s) and off its points' times"
            )
    if extra[0] == extra[1]:
        raise KnotError(f"The two extra knots coincide at t = {extra[0]:.6f} s")
    return np.sort(extra)


def spline_path(
    points: Waypoints, extra_knots: Sequence[float] | None = None
) -> tuple[PiecewisePolynomial, npt.NDArray[np.intp]]:
    """The C2 cubic spline through ``points`` with two free extra knots (see the module).

    ``extra_knots`` are their times in s (default :func:`default_extra_knots`). Returns the
    piecewise polynomial (N + 1 cubics, breaks = the points' and the extra knots' times) and
    the indices of the two extra knots among its breaks.
    """
    times = points.times
    extra = (
        np.array(default_extra_knots(times)) if extra_knots is None
        else _checked_extra_knots(times, extra_knots)
    )
    breaks = np.sort(np.concatenate((times, extra)))
    free = np.searchsorted(breaks, extra)
    segments = breaks.size - 1
    lengths = np.diff(breaks)
    given = np.ones(breaks.size, dtype=bool)
    given[free] = False
    theta = np.zeros((breaks.size, points.n_joints))
    theta[given] = points.positions
    accel = np.zeros_like(theta)
    accel[0], accel[-1] = points.initial_acceleration, points.final_acceleration

    # Equation k = b_k − e_{k−1}: its coefficients on θ and M of knots k − 1, k, k + 1
    # (zero where knot k has no segment before or after it).
    before = np.concatenate(([0.0], lengths))  # T_{k−1}
    after = np.concatenate((lengths, [0.0]))  # T_k
    inv_before = np.concatenate(([0.0], 1.0 / lengths))
    inv_after = np.concatenate((1.0 / lengths, [0.0]))
    theta_coefficients = {-1: inv_before, 0: -(inv_before + inv_after), 1: inv_after}
    accel_coefficients = {-1: -before / 6.0, 0: -(before + after) / 3.0, 1: -after / 6.0}

    # Unknowns ordered by knot: a free position before its knot's acceleration.
    unknown_theta = ~given
    unknown_accel = np.zeros(breaks.size, dtype=bool)
    unknown_accel[1:-1] = True
    order = np.cumsum(np.stack([unknown_theta, unknown_accel], axis=1).reshape(-1)) - 1
    columns = {"theta": order[0::2], "accel": order[1::2]}
    unknowns = {"theta": unknown_theta, "accel": unknown_accel}
    known = {"theta": theta, "accel": accel}
    coefficients = {"theta": theta_coefficients, "accel": accel_coefficients}

    rhs = np.zeros_like(theta)
    rhs[0] += points.initial_velocity
    rhs[-1] -= points.final_velocity
    rows_list, cols_list, values_list = [], [], []
    k = np.arange(breaks.size)
    for name in ("theta", "accel"):
        for offset, weights in coefficients[name].items():
            j = k + offset
            inside = (j >= 0) & (j <= segments)
            rows, neighbours = k[inside], j[inside]
            is_unknown = unknowns[name][neighbours]
            rhs[rows[~is_unknown]] -= (
                weights[rows[~is_unknown], None] * known[name][neighbours[~is_unknown]]
            )
            rows_list.append(rows[is_unknown])
            cols_list.append(columns[name][neighbours[is_unknown]])
            values_list.append(weights[rows[is_unknown]])
    rows, cols, values = (np.concatenate(parts) for parts in (rows_list, cols_list, values_list))
    lower, upper = int(np.max(rows - cols)), int(np.max(cols - rows))
    band = np.zeros((lower + upper + 1, breaks.size))
    band[upper + rows - cols, cols] = values
    try:
        solution = scipy.linalg.solve_banded((lower, upper), band, rhs)
    except np.linalg.LinAlgError as error:
        raise KnotError(
            f"The {PLANNER} spline with extra knots at t = {extra[0]:.6f} s and {extra[1]:.6f} s "
            "has no unique solution"
        ) from error
    theta[unknown_theta] = solution[columns["theta"][unknown_theta]]
    accel[unknown_accel] = solution[columns["accel"][unknown_accel]]

    T = lengths[:, None]
    rise = theta[1:] - theta[:-1]
    leaving = rise / T - T * (2.0 * accel[:-1] + accel[1:]) / 6.0
    cubic = np.stack(
        [theta[:-1], leaving, 0.5 * accel[:-1], (accel[1:] - accel[:-1]) / (6.0 * T)], axis=1
    )
    return PiecewisePolynomial(breaks, cubic), free


def plan_ncubic(points: Waypoints, *, extra_knots: Sequence[float] | None = None) -> Trajectory:
    """Plan the (N+1)-cubic spline through every one of ``points`` (method ``"ncubic"``).

    ``extra_knots``: the two free knots' times, s (default: the midpoints of the first and last
    intervals, see :func:`default_extra_knots`). The knots are named ``"point 0"`` …
    ``"point N-1"`` and ``"extra-1"``, ``"extra-2"``; the trajectory starts at ``points.times[0]``.
    """
    path, free = spline_path(points, extra_knots)
    names = [f"point {p}" for p in range(points.n_points)]
    for j, index in enumerate(free.tolist(), start=1):  # in increasing order
        names.insert(index, f"extra-{j}")
    return Trajectory("ncubic", path, tuple(names))
