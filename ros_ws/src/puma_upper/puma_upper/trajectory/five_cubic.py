"""The 5-cubic (cubic spline) trajectory (thesis §3.2.2, eq. 3.82–3.97).

Five cubics per joint through six knots: the four of the move plus two extra knots between
lift-off and set-down whose positions are free, fixed by continuity ("it is not necessary to know
these locations exactly"). The end segments are determined by their own conditions (eq. 3.86,
3.87); the middle three start from the state reached at lift-off (eq. 3.88–3.90) and have one
free coefficient each, the cubic terms, given in closed form by eq. 3.91–3.97:

    a_23 = t_2² x_1 / D,  a_33 = t_3² x_2 / D,  a_43 = t_4² x_3 / D,   D = u (u − t_2)(u − t_4)
    x_1 = k_1 (u − t_2) + k_2 (t_4² − d) − k_3 [(u − t_4) d + t_4² (t_4 − t_2)]
    x_2 = −k_1 (u + t_3) + k_2 (c − t_4²) + k_3 [(u − t_4) c + t_4² (u − t_2)]
    x_3 = k_1 (u − t_4) + k_2 (d − c) + k_3 [(t_4 − t_2) c − d (u − t_2)]
    u = t_2 + t_3 + t_4,  c = 3u² − 3u t_2 + t_2²,  d = 3t_4² + 3t_3 t_4 + t_3²
    k_1 = θ_4 − θ_1 − v_1 u − a_1 u² / 2
    k_2 = (v_4 − v_1 − a_1 u − (a_4 − a_1) u / 2) / 3
    k_3 = (a_4 − a_1) / 6

with θ_1, v_1, a_1 the lift-off state and θ_4, v_4, a_4 the set-down state. The printed k_2 and
k_3 (eq. 3.95b–c) lack the divisors 3 and 6; without them the spline misses set-down.

Those 20 conditions are the (N+1)-cubic spline's with N = 4 and the extra knots at the thirds
(or the given split) of the lift-off → set-down interval, and their solution is unique, so the
plan is computed by :func:`~puma_upper.trajectory.cubic_spline.spline_path` — one banded solve
for every number of points; the tests check it against the closed form above.
"""

from __future__ import annotations

import numpy as np

from puma_upper.trajectory.cubic_spline import spline_path
from puma_upper.trajectory.knots import Durations, Knots, Trajectory, Waypoints, check_durations

PLANNER = "5-cubic"
KNOT_NAMES = ("initial", "lift-off", "extra-1", "extra-2", "set-down", "final")


def five_segment_times(durations: Durations) -> tuple[float, float, float, float, float]:
    """(t_1, t_2, t_3, t_4, t_n) in s from 5 times, or from 3 (t_1, t_mid, t_n) with the
    lift-off → set-down time split in three equal parts (the extra knots evenly spaced in time,
    as the standard scenario specifies)."""
    if len(durations) == 3:
        t1, mid, tn = check_durations(durations, 3, PLANNER)
        return t1, mid / 3.0, mid / 3.0, mid / 3.0, tn
    t1, t2, t3, t4, tn = check_durations(durations, 5, PLANNER)
    return t1, t2, t3, t4, tn


def plan_5cubic(knots: Knots, durations: Durations, *, start: float = 0.0) -> Trajectory:
    """Plan a 5-cubic trajectory through ``knots``.

    ``durations`` is (t_1, t_mid, t_n) in s — the extra knots then split t_mid evenly — or the
    five segment times (t_1, t_2, t_3, t_4, t_n). ``start`` is the time of the initial knot (s).
    Non-positive or non-finite times raise :class:`SegmentTimeError`.
    """
    lengths = five_segment_times(durations)
    breaks = start + np.concatenate(([0.0], np.cumsum(lengths)))
    points = Waypoints(
        breaks[[0, 1, 4, 5]], knots.positions, knots.initial_velocity,
        knots.initial_acceleration, knots.final_velocity, knots.final_acceleration,
    )
    path, _ = spline_path(points, extra_knots=(float(breaks[2]), float(breaks[3])))
    return Trajectory("5cubic", path, KNOT_NAMES)
