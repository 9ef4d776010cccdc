"""The named scenarios (project scenario specification): knots, times, run length, extra facts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from puma_upper.trajectory import (
    PUMA560_JOINT_RANGES,
    SCENARIO_NAMES,
    UnknownScenarioError,
    scenario,
    standard_move,
    validate_trajectory,
)

# Facts from the scenario specification, copied here so the test checks the module against them.
Q0, QF = np.zeros(3), np.array([1.0, -1.0, 1.0])
LIFT_OFF, SET_DOWN = 0.1 * QF, 0.9 * QF  # 10 % / 90 % of each joint's displacement from 0


@pytest.mark.parametrize(("name", "method", "knot_times"), [
    ("standard", "5cubic", [0.0, 1.0, 5 / 3, 7 / 3, 3.0, 4.0]),  # extra knots evenly in 1..3 s
    ("standard-434", "434", [0.0, 1.0, 3.0, 4.0]),
    ("standard-353", "353", [0.0, 1.0, 3.0, 4.0]),
])
def test_standard_scenarios_have_the_specified_knots_and_times(
    name: str, method: str, knot_times: list[float]
) -> None:
    s = scenario(name)
    trajectory = s.trajectory
    assert trajectory.method == method
    np.testing.assert_allclose(trajectory.knot_times, knot_times, atol=1e-15)
    names = list(trajectory.knot_names)
    q = trajectory.knot_positions
    for role, expected in (("initial", Q0), ("lift-off", LIFT_OFF), ("set-down", SET_DOWN),
                           ("final", QF)):
        np.testing.assert_allclose(q[names.index(role)], expected, atol=1e-12)
    _, qd, qdd = trajectory.path.evaluate(np.array([0.0, 4.0]))
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)  # at rest at both ends
    np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
    np.testing.assert_array_equal(s.q0, Q0)
    assert (s.run_length, s.h, s.voltage_limit) == (6.0, 0.005, 40.0)
    assert (s.payload, s.model_gravity_scale) == (None, 1.0)
    validate_trajectory(trajectory, joint_ranges=PUMA560_JOINT_RANGES)


def test_the_standard_table_runs_6_s_and_holds_qf_for_the_last_2() -> None:
    # 6 s at 5 ms, both ends: 1201 rows; from t = 4 s (row 800) on, q = qf at rest.
    table = scenario("standard").setpoints()
    assert len(table) == 1201
    assert table.t[-1] == pytest.approx(6.0)
    np.testing.assert_allclose(table.q[800:], np.broadcast_to(QF, (401, 3)), atol=1e-12)
    np.testing.assert_allclose(table.qd[800:], 0.0, atol=1e-12)


def test_payload_and_mismatch_are_the_standard_move_with_their_extra_facts() -> None:
    payload, mismatch = scenario("payload"), scenario("mismatch")
    standard = scenario("standard").setpoints()
    for s in (payload, mismatch):
        np.testing.assert_array_equal(s.setpoints().q, standard.q)
    assert payload.payload is not None
    assert (payload.payload.mass, payload.payload.time) == (2.5, 3.0)
    assert "end of link 3" in payload.payload.location
    assert mismatch.model_gravity_scale == 0.5
    assert mismatch.payload is None


def test_setpoint_is_a_3_s_step_to_half_a_radian_from_rest_at_zero() -> None:
    s = scenario("setpoint")
    table = s.setpoints()
    assert len(table) == 601  # 3 s at 5 ms, both ends
    np.testing.assert_array_equal(s.q0, Q0)
    np.testing.assert_array_equal(table.q, np.broadcast_to([0.5, -0.5, 0.5], (601, 3)))
    assert np.all(table.qd == 0.0)
    assert np.all(table.qdd == 0.0)
    assert s.trajectory.method == "step"
    assert "settling_2pct" in s.metrics


def test_every_listed_scenario_builds_and_an_unknown_name_is_refused() -> None:
    for name in SCENARIO_NAMES:
        assert scenario(name).name == name
    with pytest.raises(UnknownScenarioError, match=r"^Unknown scenario 'standrad'; expected one"):
        scenario("standrad")


def test_joint_ranges_are_the_thesis_fig_3_1_values_in_radians() -> None:
    expected = [[-160, 160], [-225, 45], [-45, 225]]
    np.testing.assert_allclose(PUMA560_JOINT_RANGES, np.radians(expected), rtol=1e-15)
    assert PUMA560_JOINT_RANGES[1, 1] == pytest.approx(math.pi / 4)


def test_standard_move_defaults_to_the_5_cubic() -> None:
    assert standard_move().method == "5cubic"
    np.testing.assert_array_equal(standard_move().knot_times,
                                  scenario("standard").trajectory.knot_times)
