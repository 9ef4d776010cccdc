"""Pick-and-place knots (thesis §3.2): initial, lift-off, set-down and final."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from puma_upper.kinematics import (
    KNOT_NAMES,
    JointRangeError,
    PoseError,
    UnreachableError,
    forward,
    inverse,
    pick_place_knots,
    pose_xyz_rpy,
    retreat_pose,
)


def down_pose(x: float, y: float, z: float, yaw: float = 0.0) -> NDArray[np.float64]:
    """A hand pointing straight down (approach a = -z0: roll π about x0), turned by yaw."""
    return pose_xyz_rpy([x, y, z], [math.pi, 0.0, yaw])


def test_retreat_moves_back_along_the_approach_vector_keeping_orientation() -> None:
    # a = -z0, so backing 0.05 m away from the object along -a raises the hand by 0.05 m
    T = down_pose(0.5, 0.2, 0.1)
    lifted = retreat_pose(T, 0.05)
    np.testing.assert_allclose(lifted[:3, 3], [0.5, 0.2, 0.15], atol=1e-15)
    np.testing.assert_array_equal(lifted[:3, :3], T[:3, :3])
    # for a tilted hand the step is -0.05 a, whatever a is
    T = forward(np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2]))
    np.testing.assert_allclose(retreat_pose(T, 0.05)[:3, 3], T[:3, 3] - 0.05 * T[:3, 2])


def test_knots_are_the_four_poses_solved_in_one_configuration() -> None:
    T0, Tf = down_pose(0.5, 0.2, 0.1, yaw=0.3), down_pose(0.2, 0.55, 0.05, yaw=-0.4)
    knots = pick_place_knots(T0, Tf, departure=0.05, approach=0.08, config="lun")
    assert knots.q.shape == (4, 6)
    assert knots.poses.shape == (4, 4, 4)
    assert knots.config == "lun"
    assert knots.degenerate == (False, False, False, False)
    np.testing.assert_allclose(knots.poses[1][:3, 3], [0.5, 0.2, 0.15], atol=1e-15)
    np.testing.assert_allclose(knots.poses[2][:3, 3], [0.2, 0.55, 0.13], atol=1e-15)
    for pose, q in zip(knots.poses, knots.q, strict=True):
        np.testing.assert_allclose(forward(q), pose, atol=1e-9)
        assert inverse(pose, "lun").config == "lun"
    # lift-off is 5 cm from the start: no joint moves by anything like a turn
    assert np.max(np.abs(knots.q[1] - knots.q[0])) < 0.5
    assert len(KNOT_NAMES) == 4


def test_each_knot_is_taken_the_nearest_turn_to_the_previous_one() -> None:
    # yaw 2.9 rad at the start, -2.9 rad (= 3.383 rad) at the end: the hand turns 0.48 rad
    # about its axis, so q6 should move ~0.48 rad, not ~5.8 rad back round the other way.
    T0, Tf = down_pose(0.5, 0.2, 0.1, yaw=2.9), down_pose(0.5, 0.25, 0.1, yaw=-2.9)
    knots = pick_place_knots(T0, Tf, 0.05, 0.05, config="lun")
    steps = np.abs(np.diff(knots.q, axis=0))
    assert np.max(steps) < 1.0


def test_the_initial_knot_follows_the_current_joint_vector() -> None:
    # The arm stands at q6 = 3.3 rad (inside ±266°); the solver's plain answer is 3.3 - 2π.
    q_now = np.array([0.3, -0.5, 0.8, 0.4, 0.9, 3.3])
    T0 = forward(q_now)
    knots = pick_place_knots(T0, T0, 0.02, 0.02, config="ldn", q_current=q_now)
    np.testing.assert_allclose(knots.q[0], q_now, atol=1e-12)
    np.testing.assert_allclose(knots.q[3], q_now, atol=1e-12)


def test_a_degenerate_knot_keeps_the_previous_knots_q4() -> None:
    # q5 = 0: the approach a lies along the forearm z3. Backing off along a moves the wrist
    # centre along the forearm, which bends the elbow and turns z3 away from a: lift-off and
    # set-down are regular, the initial and final knots degenerate. The initial knot keeps
    # the current q4 = 0.7 rad, the final one the set-down knot's q4.
    q_now = np.array([0.4, -0.6, 1.1, 0.7, 0.0, -0.5])
    T0 = forward(q_now)
    knots = pick_place_knots(T0, T0, 0.03, 0.03, config="ldn", q_current=q_now)
    assert knots.degenerate == (True, False, False, True)
    assert knots.q[0, 3] == 0.7
    assert knots.q[3, 3] == knots.q[2, 3]
    for pose, q in zip(knots.poses, knots.q, strict=True):
        np.testing.assert_allclose(forward(q), pose, atol=1e-9)


def test_a_knot_outside_the_joint_ranges_is_refused_naming_knot_and_joint() -> None:
    # In "ldf" this pose needs q4 = 0.4 - π = -157.1°, outside -110..170°.
    T0 = forward(np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2]))
    with pytest.raises(JointRangeError, match=r"initial knot \(config ldf\): joint 4 at "
                       r"-157\.1° is outside -110\.\.170°"):
        pick_place_knots(T0, T0, 0.01, 0.01, config="ldf")
    knots = pick_place_knots(T0, T0, 0.01, 0.01, config="ldf", require_in_range=False)
    assert knots.q[0, 3] == pytest.approx(0.4 - math.pi)


@pytest.mark.parametrize(
    ("departure", "approach", "name"),
    [(-0.01, 0.05, "departure"), (0.05, float("nan"), "approach"), ("x", 0.05, "departure")],
)
def test_a_bad_distance_is_refused_naming_it(
    departure: object, approach: object, name: str
) -> None:
    T0 = down_pose(0.5, 0.2, 0.1)
    with pytest.raises(PoseError, match=name):
        pick_place_knots(T0, T0, departure, approach)  # type: ignore[arg-type]


def test_an_unreachable_set_down_raises_unreachable() -> None:
    # final hand at 0.8 m out, 0.3 m up: wrist centre 0.3 + d6 up; the set-down point 0.4 m
    # above that is sqrt(0.8² + 0.75625² - d2²) = 1.09 m from the shoulder > reach 0.865 m.
    T0, Tf = down_pose(0.5, 0.2, 0.1), down_pose(0.8, 0.0, 0.3)
    with pytest.raises(UnreachableError, match="beyond the reach"):
        pick_place_knots(T0, Tf, 0.05, 0.4)
