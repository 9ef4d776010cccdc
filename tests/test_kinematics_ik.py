"""Inverse kinematics of the PUMA 560 by the geometric method of thesis §3.1.2."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import replace

import numpy as np
import pytest
import roboticstoolbox as rtb
from numpy.typing import ArrayLike, NDArray
from spatialmath import SE3

from puma_upper.kinematics import (
    CONFIGURATIONS,
    ConfigurationError,
    IkSolution,
    JointRangeError,
    JointVectorError,
    KinematicsDataError,
    PoseError,
    UnreachableError,
    configuration_of,
    default_model,
    forward,
    inverse,
    inverse_all,
    inverse_nearest,
    link_frames,
    nearest,
    parse_configuration,
    pose_xyz_rpy,
    primary_inverse,
    wrist_indicator,
    wrist_position,
)

# Fig. 3.1 (metres, degrees), the test's own copy
A2, A3, D2, D4, D6 = 0.4318, -0.02032, 0.14909, 0.43307, 0.05625
FOREARM = math.hypot(A3, D4)
REACH = A2 + FOREARM  # 0.4318 + 0.433546 = 0.865346 m
RANGES_DEG = ((-160, 160), (-225, 45), (-45, 225), (-110, 170), (-100, 100), (-266, 266))


def angle_gap(q1: ArrayLike, q2: ArrayLike) -> float:
    """The largest joint difference, each wrapped into [-π, π] (rad)."""
    d = np.asarray(q1, dtype=float) - np.asarray(q2, dtype=float)
    return float(np.max(np.abs(np.arctan2(np.sin(d), np.cos(d)))))


def random_poses(seed: int, n: int) -> Iterator[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """(q, T = forward(q)) for q uniform in [-π, π]^6: every such T is reachable."""
    rng = np.random.default_rng(seed)
    for q in rng.uniform(-math.pi, math.pi, size=(n, 6)):
        yield q, forward(q)


def is_regular(q: NDArray[np.float64]) -> bool:
    """Away from the three singularities, where two configurations merge."""
    px, py, pz = wrist_position(q[:3])
    r = math.sqrt(max(px * px + py * py - D2 * D2, 0.0))  # shoulder: wrist on the d2 cylinder
    cos_phi = (r * r + pz * pz - A2 * A2 - FOREARM * FOREARM) / (2 * A2 * FOREARM)  # elbow
    return r > 1e-3 and abs(cos_phi) < 1 - 1e-6


def test_forward_of_every_solution_is_the_pose_for_thousands_of_poses() -> None:
    worst = 0.0
    for _, T in random_poses(seed=1, n=3000):
        solutions = inverse_all(T)
        assert [s.config for s in solutions] == list(CONFIGURATIONS)
        for s in solutions:
            worst = max(worst, float(np.max(np.abs(forward(s.q) - T))))
    assert worst < 1e-9


def test_the_sampled_joint_vector_is_among_the_eight_solutions() -> None:
    for q, T in random_poses(seed=2, n=1000):
        gaps = [angle_gap(s.q, q) for s in inverse_all(T)]
        assert min(gaps) < 1e-9


def test_the_eight_solutions_are_distinct_away_from_singularities() -> None:
    checked = 0
    for q, T in random_poses(seed=3, n=1000):
        solutions = inverse_all(T)
        if not is_regular(q) or any(abs(math.sin(s.q[4])) < 1e-3 for s in solutions):
            continue
        checked += 1
        # left/right differ in q1, up/down in q3, n/f in q4 by π: no two alike
        for i, a in enumerate(solutions):
            for b in solutions[i + 1 :]:
                assert angle_gap(a.q, b.q) > 1e-3, (a, b)
    assert checked > 900


def test_each_solution_is_in_the_configuration_it_is_labelled_with() -> None:
    for q, T in random_poses(seed=4, n=500):
        if not is_regular(q):
            continue
        for s in inverse_all(T):
            assert configuration_of(s.q) == s.config


def test_right_arm_means_a_positive_q2_raises_the_wrist() -> None:
    # Fu-Gonzalez-Lee's definition: for a RIGHT arm a positive q2 moves the wrist towards +z0
    # (dpz/dq2 = -(a2 C2 + a3 C23 + d4 S23) = -u > 0 when u < 0); for a LEFT arm it lowers it.
    step = 1e-6
    for q, T in random_poses(seed=5, n=300):
        if not is_regular(q):
            continue
        for s in inverse_all(T):
            z0 = wrist_position(s.q[:3])[2]
            z1 = wrist_position((s.q[0], s.q[1] + step, s.q[2]))[2]
            assert (z1 > z0) == (s.config[0] == "r")


def test_elbow_up_means_the_elbow_is_above_the_shoulder_to_wrist_line() -> None:
    # In the arm plane, with coordinates (h, z): h along the horizontal reach direction
    # (cos q1, sin q1) and z up. The elbow E is above the line from the shoulder (origin of
    # frame 1, at 0) to the wrist W when the cross product W × E points "up" for a wrist ahead
    # (W_h > 0), or "down" for a wrist behind (W_h < 0): sign(W_h) (W_h E_z - W_z E_h) > 0.
    for q, T in random_poses(seed=6, n=300):
        if not is_regular(q):
            continue
        for s in inverse_all(T):
            frames = link_frames(s.q)
            h = np.array([math.cos(s.q[0]), math.sin(s.q[0]), 0.0])
            elbow, wrist = frames[2, :3, 3], frames[4, :3, 3]
            e_h, e_z, w_h, w_z = elbow @ h, elbow[2], wrist @ h, wrist[2]
            cross = w_h * e_z - w_z * e_h
            if abs(cross) < 1e-6 or abs(w_h) < 1e-6:
                continue
            assert (math.copysign(1.0, w_h) * cross > 0) == (s.config[1] == "u")


def test_no_flip_means_q5_non_negative() -> None:
    for _, T in random_poses(seed=7, n=300):
        for s in inverse_all(T):
            assert (s.q[4] >= 0.0) == (s.config[2] == "n")


def test_q_zero_is_a_left_arm_with_the_elbow_below() -> None:
    # At q = 0 the wrist is ahead of the shoulder (u = a2 + a3 > 0: LEFT, ARM = -1) and the
    # elbow, level with the shoulder, lies below the line up to the wrist: ELBOW = ARM sign(d4)
    # = -1. This is Corke's remark that the zero pose is "a lefty for Lee".
    assert configuration_of([0.0, 0.0, 0.0, 0.0, 0.5, 0.0]) == "ldn"


def test_inverse_in_one_configuration_matches_that_member_of_all_eight() -> None:
    q = np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2])
    T = forward(q)
    every = {s.config: s for s in inverse_all(T)}
    for word in CONFIGURATIONS:
        assert inverse(T, word) == every[word]
    # the sampled q is left arm, elbow below, wrist not flipped
    assert angle_gap(every["ldn"].q, q) < 1e-12


def puma_in_paul_frames() -> rtb.DHRobot:
    """Corke's Puma560 object, re-tabled so that it is exactly our arm in Paul's frames.

    Our table uses Lee's frames, twists (-90, 0, 90, -90, 90, 0)°. Replacing frames 1, 2 and 4
    by themselves turned π about their x axis (z -> -z) leaves the base and frames 3, 5, 6 -
    and so T - unchanged, and changes each A_i = Rz(q) Tz(d) Tx(a) Rx(α) as follows: if frame
    i-1 or i (not both) is turned, α_i gains π; if frame i-1 is turned, q_i and d_i change
    sign. That gives Paul's twists (90, 0, -90, 90, -90, 0)°, the joint signs
    (+, -, -, +, -, +) and d2 -> -d2. Because α2 = 0, z1 ∥ z2 and the offset -d2 may move
    from link 2 to link 3, where Corke's ``ikine_a`` reads the shoulder offset (his d3);
    only frame 2's origin moves. His solver also takes T's origin as the wrist centre (his
    d6 = 0), so our d6 goes into the tool transform Tz(d6), which ``ikine_a`` removes.
    """
    robot = rtb.models.DH.Puma560()
    table = [  # (a, d, alpha)
        (0.0, 0.0, math.pi / 2), (A2, 0.0, 0.0), (A3, -D2, -math.pi / 2),
        (0.0, D4, math.pi / 2), (0.0, 0.0, -math.pi / 2), (0.0, 0.0, 0.0),
    ]
    for link, (a, d, alpha) in zip(robot.links, table, strict=True):
        link.a, link.d, link.alpha = a, d, alpha
    robot.tool = SE3(0.0, 0.0, D6)
    return robot


PAUL_SIGNS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, 1.0])


def test_the_paul_frame_robot_is_our_arm() -> None:
    robot = puma_in_paul_frames()
    for q, T in random_poses(seed=8, n=200):
        np.testing.assert_allclose(robot.fkine(PAUL_SIGNS * q).A, T, atol=1e-14)


def test_robotics_toolbox_ikine_a_solutions_are_among_ours() -> None:
    # Corke's letters map to ours with l and r swapped: his 'r' branch, θ1 = atan2(py, px) +
    # asin(d3 / r), was written for his d3 = +0.150 m and our arm has d3 = -d2 in his frames,
    # so it gives the other shoulder. His elbow (u/d) and wrist (n/f) letters agree with ours.
    robot = puma_in_paul_frames()
    swap_arm = {"l": "r", "r": "l"}
    for q, T in random_poses(seed=9, n=150):
        if not is_regular(q):
            continue
        ours = {s.config: s for s in inverse_all(T)}
        for word in CONFIGURATIONS:
            theirs = robot.ikine_a(T, word)
            assert theirs.success, theirs.reason
            assert angle_gap(ours[swap_arm[word[0]] + word[1:]].q, PAUL_SIGNS * theirs.q) < 1e-9


def test_a_degenerate_wrist_keeps_the_current_q4_and_says_so() -> None:
    # q5 = 0 puts joint 6's axis on joint 4's: only q4 + q6 = 0.3 + (-0.5) = -0.2 is fixed.
    q = np.array([0.4, -0.6, 1.1, 0.3, 0.0, -0.5])
    T = forward(q)
    current = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    solution = inverse(T, "ldn", q_current=current)
    assert solution.degenerate
    assert solution.q[3] == 1.0  # kept at the current q4
    assert solution.q[5] == pytest.approx(-0.2 - 1.0, abs=1e-12)  # q6 = (q4 + q6) - q4
    np.testing.assert_allclose(forward(solution.q), T, atol=1e-12)
    # the flipped word gives the same solution; without a current q, q4 = 0
    assert inverse(T, "ldf", q_current=current).q == solution.q
    assert inverse(T, "ldn").q[3] == 0.0
    # the other three arm/elbow choices put z3 elsewhere: not degenerate
    assert [s.degenerate for s in inverse_all(T)] == [
        c.startswith("ld") for c in CONFIGURATIONS
    ]


def test_a_nearly_degenerate_wrist_is_flagged_and_still_exact() -> None:
    q = np.array([0.4, -0.6, 1.1, 0.3, 1e-10, -0.5])  # |sin q5| = 1e-10 < 1e-9
    T = forward(q)
    solution = inverse(T, "ldn", q_current=q)
    assert solution.degenerate
    np.testing.assert_allclose(forward(solution.q), T, atol=1e-9)
    assert not inverse(forward(q + np.array([0, 0, 0, 0, 1e-6, 0])), "ldn").degenerate


def test_an_unreachable_pose_names_the_distance_and_the_reach() -> None:
    # Hand at (2, 0, 0), a = z0: wrist centre (2, 0, -d6); its distance from the shoulder in
    # the arm plane is sqrt(2² + d6² - d2²) = sqrt(3.980936) = 1.99523 m; reach 0.865346 m.
    with pytest.raises(UnreachableError, match=r"1\.9952 m from the shoulder, beyond the "
                       r"reach 0\.8653 m") as caught:
        inverse_all(pose_xyz_rpy([2.0, 0.0, 0.0]))
    assert isinstance(caught.value, ValueError)
    assert caught.value.distance == pytest.approx(math.sqrt(4 + D6**2 - D2**2))
    assert caught.value.reach == pytest.approx(REACH)


def test_a_wrist_inside_the_shoulder_offset_cylinder_is_unreachable() -> None:
    # wrist centre (0.05, 0, 0.3): 0.05 m from the waist axis < d2 = 0.14909 m, so no θ1
    # puts the offset d2 and the arm plane through it (eq. 3.13 needs px² + py² >= d2²)
    T = pose_xyz_rpy([0.05, 0.0, 0.3 + D6])
    with pytest.raises(UnreachableError, match=r"0\.0500 m from the waist axis, inside the "
                       r"shoulder offset d2 = 0\.1491 m"):
        inverse(T, "lun")


def test_the_stretched_arm_at_the_reach_boundary_still_solves() -> None:
    # q3 = atan2(d4, a3) puts the forearm in line with the upper arm: wrist at full reach
    q = np.array([0.2, -0.4, math.atan2(D4, A3), 0.1, 0.7, 0.3])
    T = forward(q)
    for s in inverse_all(T):
        np.testing.assert_allclose(forward(s.q), T, atol=1e-9)


def in_thesis_ranges(q: Sequence[float]) -> bool:
    return all(
        math.radians(lo) - 1e-9 <= a <= math.radians(hi) + 1e-9
        for a, (lo, hi) in zip(q, RANGES_DEG, strict=True)
    )


def test_range_flags_match_the_fig_3_1_ranges_and_filtering_keeps_the_flagged() -> None:
    seen_out = seen_in = 0
    for _, T in random_poses(seed=10, n=300):
        solutions = inverse_all(T)
        for s in solutions:
            assert s.in_range == in_thesis_ranges(s.q)
        seen_in += sum(s.in_range for s in solutions)
        seen_out += sum(not s.in_range for s in solutions)
        assert inverse_all(T, in_range_only=True) == [s for s in solutions if s.in_range]
    assert seen_in > 0 and seen_out > 0


def test_an_angle_beyond_pi_is_returned_a_turn_away_when_that_is_in_range() -> None:
    # q2 = -200° is in -225..45°, but atan2 gives +160°, outside; the solver adds -360°.
    q = np.array([0.1, math.radians(-200.0), 1.0, 0.2, 0.5, 0.3])
    solution = inverse(forward(q), configuration_of(q))
    assert solution.q[1] == pytest.approx(math.radians(-200.0), abs=1e-12)
    assert solution.in_range


def test_nearest_picks_the_configuration_of_the_reference_and_unwraps_joint_6() -> None:
    # q6 = 3.3 rad (189°) is inside ±266°; the solver's raw q6 is 3.3 - 2π = -2.983 rad.
    q = np.array([0.3, -0.5, 0.8, 0.4, 0.9, 3.3])
    T = forward(q)
    assert inverse(T, "ldn").q[5] == pytest.approx(3.3 - 2 * math.pi, abs=1e-12)
    best = nearest(inverse_all(T), q + 0.01)
    assert best.config == "ldn"
    np.testing.assert_allclose(best.q, q, atol=1e-12)
    assert inverse_nearest(T, q + 0.01) == best


def test_nearest_skips_out_of_range_solutions_unless_asked_not_to() -> None:
    q = np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2])
    T = forward(q)
    flipped = inverse(T, "ldf")  # q4 = 0.4 - π = -157°, outside -110..170°
    assert not flipped.in_range
    assert nearest(inverse_all(T), flipped.q, in_range_only=False).config == "ldf"
    assert nearest(inverse_all(T), flipped.q).config != "ldf"
    with pytest.raises(JointRangeError, match="no solution within the joint ranges among 1"):
        nearest([flipped], flipped.q)


def test_primary_joints_round_trip_through_the_wrist_centre() -> None:
    for q, _ in random_poses(seed=12, n=500):
        if not is_regular(q):
            continue
        word = configuration_of(q)
        q123 = primary_inverse(wrist_position(q[:3]), word[:2])
        assert angle_gap(q123, q[:3]) < 1e-9
        # a full word is accepted too, the wrist letter is ignored
        assert primary_inverse(wrist_position(q[:3]), word) == q123


def test_primary_inverse_of_an_unreachable_point_raises() -> None:
    with pytest.raises(UnreachableError, match="beyond the reach"):
        primary_inverse([1.0, 1.0, 1.0], "lu")


def test_wrist_indicator_is_the_sign_of_s_dot_y5() -> None:
    # eq. 3.23: WRIST = +1 (down) when s·y5 > 0; y5 is frame 5's y column, s is T's y column
    for q, _ in random_poses(seed=13, n=200):
        frames = link_frames(q)
        s_dot_y5 = frames[6, :3, 1] @ frames[5, :3, 1]
        assert wrist_indicator(q) == (1 if s_dot_y5 > 0 else -1)


@pytest.mark.parametrize(
    ("text", "canonical"), [("lun", "lun"), ("nul", "lun"), ("fdr", "rdf"), ("ruf", "ruf")]
)
def test_configuration_letters_may_come_in_any_order(text: str, canonical: str) -> None:
    assert parse_configuration(text) == canonical


@pytest.mark.parametrize("text", ["", "lu", "lunf", "llu", "lux", "LUN", "abc"])
def test_a_bad_configuration_string_is_refused_naming_it(text: str) -> None:
    with pytest.raises(ConfigurationError, match=f"bad configuration {text!r}"):
        inverse(np.eye(4), text)


@pytest.mark.parametrize(
    ("T", "message"),
    [
        (np.eye(3), r"4×4 homogeneous transform, got shape \(3, 3\)"),
        (np.full((4, 4), np.nan), r"T\[0\]\[0\] is not finite: nan"),
        (np.diag([1.0, 1.0, 1.0, 2.0]), "bottom row must be"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), "not right-handed orthonormal"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "not right-handed orthonormal"),
        ([["a"] * 4] * 4, "4×4 array of numbers"),
    ],
)
def test_a_bad_pose_is_refused_naming_the_fault(T: object, message: str) -> None:
    with pytest.raises(PoseError, match=message):
        inverse_all(T)  # type: ignore[arg-type]


def test_a_bad_current_joint_vector_is_refused_naming_it() -> None:
    with pytest.raises(JointVectorError, match="q_current must have 6 joint angles, got 5"):
        inverse(forward(np.zeros(6)), "ldn", q_current=[0.0] * 5)


def test_solution_to_dict_is_json_ready() -> None:
    s = IkSolution("lun", (0.0, 1.0, 2.0, 3.0, 0.5, -1.0), True, False)
    assert s.to_dict() == {
        "config": "lun", "q": [0.0, 1.0, 2.0, 3.0, 0.5, -1.0], "in_range": True,
        "degenerate": False,
    }


def test_the_model_refuses_a_table_the_geometric_method_cannot_solve() -> None:
    model = default_model()
    links = list(model.links)
    links[2] = replace(links[2], d=0.1)
    with pytest.raises(KinematicsDataError, match=r"links\[2\]\.d = 0"):
        inverse(np.eye(4), "lun", model=replace(model, links=tuple(links)))
