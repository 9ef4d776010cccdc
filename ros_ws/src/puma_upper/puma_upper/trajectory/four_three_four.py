"""The 4-3-4 trajectory (thesis §3.2.1, eq. 3.31–3.81).

Each joint moves on a quartic from the initial knot to lift-off, a cubic from lift-off to
set-down and a quartic from set-down to the final knot. In normalised time (t ∈ [0, 1], the last
segment in t̄ = t − 1 ∈ [−1, 0], eq. 3.61) the known coefficients are

    a_10 = θ_0,  a_11 = v_0 t_1,  a_12 = a_0 t_1² / 2                        (3.39–3.43)
    a_20 = θ_1                                                              (3.48, corrected)
    a_n0 = θ_f,  a_n1 = v_f t_n,  a_n2 = a_f t_n² / 2                        (3.64–3.68)

and the seven others, x = (a_13, a_14, a_21, a_22, a_23, a_n3, a_n4), solve y = C x (3.77–3.81):
lift-off position (3.74), velocity (3.55) and acceleration (3.56) continuity, set-down position
(3.75), velocity (3.72) and acceleration (3.73) continuity, and the final displacement (3.76).
C depends on the segment times only, so all joints are solved in one call with one right-hand
side column each.
"""

from __future__ import annotations

import numpy as np

from puma_upper.trajectory.knots import KNOT_NAMES, Durations, Knots, Trajectory, check_durations
from puma_upper.trajectory.polynomials import FloatArray, PiecewisePolynomial, taylor_shift

PLANNER = "4-3-4"


def system_matrix(t1: float, t2: float, tn: float) -> FloatArray:
    """The 7×7 matrix C of eq. 3.79 for segment times t_1, t_2, t_n (s).

    Rows: lift-off position, velocity, acceleration; set-down position, velocity, acceleration;
    final displacement. det C = 12 (3t_2² + 2t_2(t_1 + t_n) + t_1 t_n) / (t_1² t_2⁴ t_n²), so C
    is invertible whenever all three times are positive (the thesis's claim after eq. 3.81).
    """
    return np.array(
        [
            [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / t1, 4.0 / t1, -1.0 / t2, 0.0, 0.0, 0.0, 0.0],
            [6.0 / t1**2, 12.0 / t1**2, 0.0, -2.0 / t2**2, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0 / t2, 2.0 / t2, 3.0 / t2, -3.0 / tn, 4.0 / tn],
            [0.0, 0.0, 0.0, 2.0 / t2**2, 6.0 / t2**2, 6.0 / tn**2, -12.0 / tn**2],
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0],
        ]
    )


def right_hand_side(knots: Knots, t1: float, tn: float) -> FloatArray:
    """y of eq. 3.78, one column per joint, shape (7, n).

    y = (δ_1 − a_0 t_1²/2 − v_0 t_1, −a_0 t_1 − v_0, −a_0, δ_2, −a_f t_n + v_f, a_f,
    δ_n + a_f t_n²/2 − v_f t_n) with δ_1 = θ_1 − θ_0, δ_2 = θ_2 − θ_1, δ_n = θ_f − θ_2.
    """
    v0, a0 = knots.initial_velocity, knots.initial_acceleration
    vf, af = knots.final_velocity, knots.final_acceleration
    return np.stack(
        [
            knots.lift_off - knots.initial - 0.5 * a0 * t1**2 - v0 * t1,
            -a0 * t1 - v0,
            -a0,
            knots.set_down - knots.lift_off,
            -af * tn + vf,
            af,
            knots.final - knots.set_down + 0.5 * af * tn**2 - vf * tn,
        ]
    )


def plan_434(knots: Knots, durations: Durations, *, start: float = 0.0) -> Trajectory:
    """Plan a 4-3-4 trajectory through ``knots`` with segment times (t_1, t_2, t_n) in s.

    ``start`` is the time of the initial knot (s). Raises :class:`SegmentTimeError` unless all
    three times are positive and finite: the system 3.77 is only solved for positive times.
    """
    t1, t2, tn = check_durations(durations, 3, PLANNER)
    x = np.linalg.solve(system_matrix(t1, t2, tn), right_hand_side(knots, t1, tn))
    first = np.stack(
        [knots.initial, knots.initial_velocity * t1, 0.5 * knots.initial_acceleration * t1**2,
         x[0], x[1]]
    )
    middle = np.stack([knots.lift_off, x[2], x[3], x[4]])
    last_shifted = np.stack(
        [knots.final, knots.final_velocity * tn, 0.5 * knots.final_acceleration * tn**2,
         x[5], x[6]]
    )
    path = PiecewisePolynomial.from_normalised(
        start, (t1, t2, tn), [first, middle, taylor_shift(last_shifted, -1.0)]
    )
    return Trajectory("434", path, KNOT_NAMES)
