"""3-5-3 planner (thesis §3.2, derived like the 4-3-4): boundary and continuity conditions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory import Knots, SegmentTimeError, plan_353
from trajectory_cases import TOL, random_knots, state


def test_every_boundary_and_continuity_condition_holds_for_random_knots_and_times() -> None:
    # Same 14 conditions as the 4-3-4 (§3.2.1 list 1–14) with degrees 3, 5, 3.
    rng = np.random.default_rng(353)
    for case in range(400):
        n = int(rng.integers(1, 7))
        knots = random_knots(rng, n)
        durations = rng.uniform(0.2, 3.0, size=3)
        start = float(rng.uniform(-2.0, 2.0))
        path = plan_353(knots, durations, start=start).path
        c = path.coefficients
        np.testing.assert_allclose(path.breaks, start + np.cumsum([0.0, *durations]), atol=TOL)
        t1, t2, tn = durations
        checks = {
            "initial": (state(c[0], 0.0), [knots.initial, knots.initial_velocity,
                                           knots.initial_acceleration]),
            "final": (state(c[2], tn), [knots.final, knots.final_velocity,
                                        knots.final_acceleration]),
            "lift-off": (state(c[0], t1)[0], knots.lift_off),
            "set-down": (state(c[2], 0.0)[0], knots.set_down),
            "continuity at lift-off": (state(c[0], t1), state(c[1], 0.0)),
            "continuity at set-down": (state(c[1], t2), state(c[2], 0.0)),
        }
        for name, (actual, expected) in checks.items():
            np.testing.assert_allclose(actual, np.asarray(expected), atol=TOL, rtol=0,
                                       err_msg=f"case {case}: {name}")
        # Degrees 3, 5, 3: the end segments have no s^4 or s^5 terms.
        assert c.shape[1] == 6
        assert np.all(c[[0, 2], 4:] == 0.0)


def test_a_cubic_motion_is_reproduced_exactly() -> None:
    # q(τ) = −0.1 + 0.2τ + 0.4τ² − 0.07τ³ fits every segment (degrees 3, 5, 3), so with knots and
    # boundary rates taken from it the unique solution is q itself.
    q = np.array([-0.1, 0.2, 0.4, -0.07])
    times = np.array([0.0, 0.5, 2.5, 3.5])
    at = [npoly.polyval(times, npoly.polyder(q, m)) for m in range(3)]
    knots = Knots.of(*at[0][:, None], initial_velocity=[at[1][0]],
                     initial_acceleration=[at[2][0]], final_velocity=[at[1][-1]],
                     final_acceleration=[at[2][-1]])
    tau = np.linspace(0.0, 3.5, 71)
    positions, velocities, _ = plan_353(knots, np.diff(times)).path.evaluate(tau)
    np.testing.assert_allclose(positions[:, 0], npoly.polyval(tau, q), atol=1e-12)
    np.testing.assert_allclose(velocities[:, 0], npoly.polyval(tau, npoly.polyder(q)), atol=1e-12)


def test_the_standard_move_leaves_lift_off_at_the_end_cubic_s_rate() -> None:
    # First cubic from rest, 0 → 0.1 rad in 1 s: a3 = 0.1, so q = 0.1 s³, v(1) = 0.3 rad/s,
    # a(1) = 0.6 rad/s²; the quintic must start with exactly that state.
    knots = Knots.of([0.0], [0.1], [0.9], [1.0])
    path = plan_353(knots, (1.0, 2.0, 1.0)).path
    _, v, a = path.evaluate(np.array([1.0]))
    assert v[0, 0] == pytest.approx(0.3, abs=1e-12)
    assert a[0, 0] == pytest.approx(0.6, abs=1e-12)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_non_positive_or_non_finite_segment_times_are_refused(bad: float) -> None:
    with pytest.raises(SegmentTimeError, match=rf"^Segment 2 time is {bad} s; the 3-5-3 planner"):
        plan_353(Knots.of([0.0], [0.1], [0.9], [1.0]), (1.0, bad, 1.0))
