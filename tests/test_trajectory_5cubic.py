"""5-cubic planner (thesis §3.2.2, eq. 3.82–3.97): conditions, extra knots, the closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory import Knots, SegmentTimeError, plan_5cubic
from trajectory_cases import TOL, random_knots, state


def test_every_boundary_and_continuity_condition_holds_for_random_knots_and_times() -> None:
    # 20 conditions for 5 cubics: initial and final q, v, a (6); lift-off and set-down positions
    # (2) with q/v/a continuity (6); the two free extra knots' q/v/a continuity (6).
    rng = np.random.default_rng(5)
    for case in range(400):
        n = int(rng.integers(1, 7))
        knots = random_knots(rng, n)
        durations = rng.uniform(0.2, 3.0, size=5)
        start = float(rng.uniform(-2.0, 2.0))
        path = plan_5cubic(knots, durations, start=start).path
        c = path.coefficients
        np.testing.assert_allclose(path.breaks, start + np.cumsum([0.0, *durations]), atol=TOL)
        checks = {
            "initial": (state(c[0], 0.0), [knots.initial, knots.initial_velocity,
                                           knots.initial_acceleration]),
            "final": (state(c[4], durations[4]), [knots.final, knots.final_velocity,
                                                  knots.final_acceleration]),
            "lift-off": (state(c[1], 0.0)[0], knots.lift_off),
            "set-down": (state(c[4], 0.0)[0], knots.set_down),
        }
        for j in range(4):
            checks[f"continuity at knot {j + 1}"] = (state(c[j], durations[j]),
                                                     state(c[j + 1], 0.0))
        for name, (actual, expected) in checks.items():
            np.testing.assert_allclose(actual, np.asarray(expected), atol=TOL, rtol=0,
                                       err_msg=f"case {case}: {name}")
        assert c.shape[1] == 4  # five cubics


def test_three_times_put_the_extra_knots_evenly_between_lift_off_and_set_down() -> None:
    # (t1, t_mid, tn) = (1, 2, 1): the middle 2 s split in three, knots at 1, 5/3, 7/3, 3 s.
    path = plan_5cubic(Knots.of([0.0], [0.1], [0.9], [1.0]), (1.0, 2.0, 1.0)).path
    np.testing.assert_allclose(path.breaks, [0.0, 1.0, 5 / 3, 7 / 3, 3.0, 4.0], atol=1e-15)


def test_the_standard_move_has_the_hand_derived_extra_knots_and_peak_velocity() -> None:
    # 0 → 0.1 (1 s) → … → 0.9 (3 s) → 1 (4 s) from rest to rest. First cubic q = 0.1 s³ gives
    # v1 = 0.3, a1 = 0.6 at lift-off; by symmetry v4 = 0.3, a4 = −0.6 at set-down and q̈(2 s) = 0.
    # With jerk j on the first middle cubic (σ = τ − 1 ∈ [0, 2/3]) and −3(0.6 + 2j/3) on the
    # second, the middle displacement 2·∫₀¹ q̇ dσ = 2·(53/90 + 4j/27) must be 0.8, so
    # j = −51/40. Then q(5/3 s) = 0.1 + 0.2 + 2/15 + j·8/162 = 10/27 and, by symmetry,
    # q(7/3 s) = 17/27. q̇ = 0.3 + 0.6σ + jσ²/2 peaks at σ = 0.6/1.275 = 8/17 with 15/34 rad/s.
    path = plan_5cubic(Knots.of([0.0], [0.1], [0.9], [1.0]), (1.0, 2.0, 1.0)).path
    q, _, _ = path.evaluate(path.breaks[2:4])
    np.testing.assert_allclose(q[:, 0], [10 / 27, 17 / 27], atol=1e-12)
    peak, when = path.peak_abs(1)
    assert peak[0] == pytest.approx(15 / 34, abs=1e-12)
    assert when[0] == pytest.approx(1 + 8 / 17, abs=1e-9) or when[0] == pytest.approx(
        3 - 8 / 17, abs=1e-9
    )


def test_a_cubic_motion_is_reproduced_exactly() -> None:
    # One cubic q(τ) = 0.2 − 0.3τ + 0.25τ² − 0.04τ³ satisfies all 20 conditions when the knots
    # (including where the extra knots fall) and boundary rates come from it: unique solution.
    q = np.array([0.2, -0.3, 0.25, -0.04])
    times = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.3])
    at = [npoly.polyval(times, npoly.polyder(q, m)) for m in range(3)]
    knots = Knots.of([at[0][0]], [at[0][1]], [at[0][4]], [at[0][5]],
                     initial_velocity=[at[1][0]], initial_acceleration=[at[2][0]],
                     final_velocity=[at[1][-1]], final_acceleration=[at[2][-1]])
    tau = np.linspace(0.0, 3.3, 67)
    positions, _, accelerations = plan_5cubic(knots, np.diff(times)).path.evaluate(tau)
    np.testing.assert_allclose(positions[:, 0], npoly.polyval(tau, q), atol=1e-12)
    np.testing.assert_allclose(accelerations[:, 0], npoly.polyval(tau, npoly.polyder(q, 2)),
                               atol=1e-12)


@pytest.mark.parametrize("durations", [(1.0, 0.0, 1.0), (1.0, 0.5, 0.5, -0.5, 1.0),
                                       (1.0, math.inf, 1.0)])
def test_non_positive_or_non_finite_segment_times_are_refused(durations: tuple[float, ...]) -> None:
    with pytest.raises(SegmentTimeError, match="the 5-cubic planner needs positive finite"):
        plan_5cubic(Knots.of([0.0], [0.1], [0.9], [1.0]), durations)


def test_four_segment_times_are_refused() -> None:
    with pytest.raises(SegmentTimeError, match="needs 5 segment times, got 4"):
        plan_5cubic(Knots.of([0.0], [0.1], [0.9], [1.0]), (1.0, 1.0, 1.0, 1.0))
