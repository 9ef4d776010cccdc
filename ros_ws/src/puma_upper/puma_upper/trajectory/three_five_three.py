"""The 3-5-3 trajectory (thesis §3.2, "very similar to the 4-3-4"; derived here).

A cubic from the initial knot to lift-off, a quintic from lift-off to set-down, a cubic from
set-down to the final knot. Unlike the 4-3-4 there is no linear system: each end cubic has four
coefficients and four conditions of its own (position, velocity and acceleration at the end knot,
position at the intermediate one — eq. 3.85–3.87, the same cubics as the 5-cubic's end
segments), which fixes the velocity and acceleration at lift-off and set-down; the quintic then
joins those two full states (six conditions, six coefficients).
"""

from __future__ import annotations

from puma_upper.trajectory.knots import KNOT_NAMES, Durations, Knots, Trajectory, check_durations
from puma_upper.trajectory.polynomials import (
    PiecewisePolynomial,
    cubic_approach,
    cubic_departure,
    end_state,
    quintic_between,
)

PLANNER = "3-5-3"


def plan_353(knots: Knots, durations: Durations, *, start: float = 0.0) -> Trajectory:
    """Plan a 3-5-3 trajectory through ``knots`` with segment times (t_1, t_2, t_n) in s.

    ``start`` is the time of the initial knot (s); non-positive or non-finite times raise
    :class:`SegmentTimeError`.
    """
    t1, t2, tn = check_durations(durations, 3, PLANNER)
    first = cubic_departure(
        knots.initial, knots.lift_off, knots.initial_velocity, knots.initial_acceleration, t1
    )
    last = cubic_approach(
        knots.set_down, knots.final, knots.final_velocity, knots.final_acceleration, tn
    )
    lift_off_state = end_state(first, t1)
    set_down_state = (knots.set_down, last[1] / tn, 2.0 * last[2] / tn**2)
    middle = quintic_between(lift_off_state, set_down_state, t2)
    path = PiecewisePolynomial.from_normalised(start, (t1, t2, tn), [first, middle, last])
    return Trajectory("353", path, KNOT_NAMES)
