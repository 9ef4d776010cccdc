"""Forward kinematics of the PUMA 560 (thesis §3.1.1) and its data file (Fig. 3.1)."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import roboticstoolbox as rtb
import yaml
from numpy.typing import NDArray
from spatialmath import SE3

from puma_upper.kinematics import (
    JointVectorError,
    KinematicsDataError,
    default_model,
    forward,
    link_frames,
    load_model,
    pose_xyz_rpy,
    wrist_position,
)

# Fig. 3.1 of the thesis, in mm and degrees (the test's own copy, to check the data file).
A2, A3, D2, D4, D6 = 0.4318, -0.02032, 0.14909, 0.43307, 0.05625
ALPHA_DEG = (-90, 0, 90, -90, 90, 0)
RANGES_DEG = ((-160, 160), (-225, 45), (-45, 225), (-110, 170), (-100, 100), (-266, 266))


def random_q(rng: np.random.Generator, n: int) -> NDArray[np.float64]:
    return rng.uniform(-math.pi, math.pi, size=(n, 6))


def data_document() -> dict[str, object]:
    data = resources.files("puma_description").joinpath("data", "puma560_kinematics.yaml")
    text = data.read_text()
    document: dict[str, object] = yaml.safe_load(text)
    return document


def test_data_file_holds_the_fig_3_1_table_in_si_units() -> None:
    model = default_model()
    assert [link.a for link in model.links] == pytest.approx([0, A2, A3, 0, 0, 0], abs=1e-15)
    assert [link.d for link in model.links] == pytest.approx([0, D2, 0, D4, 0, D6], abs=1e-15)
    assert [math.degrees(link.alpha) for link in model.links] == pytest.approx(ALPHA_DEG)
    # cos 90° is stored exactly 0, not 6e-17, so q = 0 gives an exact T
    assert [link.cos_alpha for link in model.links] == [0, 1, 0, 0, 0, 1]
    ranges = [(math.degrees(r.lower), math.degrees(r.upper)) for r in model.ranges]
    np.testing.assert_allclose(ranges, RANGES_DEG, rtol=1e-15)
    # the drawn pose (90, 0, 90, 0, 0, 0) is kept for reference only
    assert [math.degrees(link.theta_drawn) for link in model.links] == pytest.approx(
        [90, 0, 90, 0, 0, 0]
    )
    assert "Fig. 3.1" in model.source


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda doc: doc.update(extra=1), "unknown key 'extra' in puma.yaml: top level"),
        (lambda doc: doc.pop("units"), "missing key 'units'"),
        (lambda doc: doc["links"][1].update(mass=17.4), r"unknown key 'mass' in .*links\[1\]"),
        (lambda doc: doc["links"][3].pop("d"), r"missing key 'd' in .*links\[3\]"),
        (lambda doc: doc["links"][2].update(a=float("nan")), r"links\[2\]\.a is not finite"),
        (lambda doc: doc["links"][0].update(range=[0, float("inf")]),
         r"links\[0\]\.range\[1\] is not finite"),
        (lambda doc: doc["links"][4].update(alpha="ninety"), r"links\[4\]\.alpha must be a num"),
        (lambda doc: doc["links"][5].update(range=[10, -10]), "lower < upper"),
        (lambda doc: doc["units"].update(length="m"), "units.length must be 'mm'"),
        (lambda doc: doc["links"].pop(), "links must have 6 entries, got 5"),
        (lambda doc: doc["links"][1].update(joint=3), r"links\[1\]\.joint must be 2"),
    ],
)
def test_loading_refuses_a_malformed_file_naming_the_key(
    tmp_path: Path, edit: object, message: str
) -> None:
    document = data_document()
    edit(document)  # type: ignore[operator]
    path = tmp_path / "puma.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(KinematicsDataError, match=message) as caught:
        load_model(path)
    assert isinstance(caught.value, ValueError)


def test_loading_the_untouched_document_from_a_path_gives_the_default_model(
    tmp_path: Path,
) -> None:
    path = tmp_path / "copy.yaml"
    path.write_text(yaml.safe_dump(data_document()))
    assert load_model(path) == default_model()


def test_q_zero_has_identity_orientation_and_the_hand_above_the_elbow() -> None:
    # eqs. 3.4/3.5 at q = 0: T1 = [I | (a2 + a3, d2, 0)], T2 = [I | (0, 0, d4 + d6)]
    expected = np.eye(4)
    expected[:3, 3] = [A2 + A3, D2, D4 + D6]
    np.testing.assert_allclose(forward(np.zeros(6)), expected, atol=1e-15)


def test_q_zero_is_upper_arm_horizontal_forearm_up_as_in_the_dynamics() -> None:
    frames = link_frames(np.zeros(6))
    shoulder, elbow, wrist = frames[1, :3, 3], frames[2, :3, 3], frames[4, :3, 3]
    # elbow (frame 2) level with the shoulder, a2 out along x0 (plus the offset d2 along y0)
    np.testing.assert_allclose(elbow - shoulder, [A2, D2, 0.0], atol=1e-15)
    # wrist centre (frame 4) d4 straight above the elbow, set back by a3 (-20 mm) only
    np.testing.assert_allclose(wrist - elbow, [A3, 0.0, D4], atol=1e-15)


def test_a_positive_q2_lowers_the_elbow() -> None:
    # elbow height z = -a2 sin q2 (eq. 3.4, T1's p_z with a3 dropped): q2 = 0.01 -> -4.318 mm
    q = np.array([0.0, 0.01, 0.0, 0.0, 0.0, 0.0])
    assert link_frames(q)[2, 2, 3] == pytest.approx(-A2 * math.sin(0.01), abs=1e-15)
    assert link_frames(q)[2, 2, 3] < 0.0


def thesis_arm_matrix(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Eqs. 3.7-3.10 written out (the OCR's subscripts read as C23 = cos(q2 + q3) etc.)."""
    c1, c2, c4, c5, c6 = np.cos(q[[0, 1, 3, 4, 5]])
    s1, s2, s4, s5, s6 = np.sin(q[[0, 1, 3, 4, 5]])
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    n_in = c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6
    n_out = s4 * c5 * c6 + c4 * s6
    s_in = -c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6
    s_out = -s4 * c5 * s6 + c4 * c6
    a_in = c23 * c4 * s5 + s23 * c5
    p_in = D6 * a_in + s23 * D4 + A3 * c23 + A2 * c2
    p_out = D6 * s4 * s5 + D2
    return np.array([
        [c1 * n_in - s1 * n_out, c1 * s_in - s1 * s_out, c1 * a_in - s1 * s4 * s5,
         c1 * p_in - s1 * p_out],
        [s1 * n_in + c1 * n_out, s1 * s_in + c1 * s_out, s1 * a_in + c1 * s4 * s5,
         s1 * p_in + c1 * p_out],
        [-s23 * (c4 * c5 * c6 - s4 * s6) - c23 * s5 * c6,
         s23 * (c4 * c5 * s6 + s4 * c6) + c23 * s5 * s6,
         -s23 * c4 * s5 + c23 * c5,
         D6 * (c23 * c5 - s23 * c4 * s5) + c23 * D4 - A3 * s23 - A2 * s2],
        [0.0, 0.0, 0.0, 1.0],
    ])


def test_forward_agrees_with_the_thesis_closed_form_eqs_3_7_to_3_10() -> None:
    for q in random_q(np.random.default_rng(7), 500):
        np.testing.assert_allclose(forward(q), thesis_arm_matrix(q), atol=1e-14)


def robotics_toolbox_robot() -> rtb.DHRobot:
    """A standard-DH robot with our table: rtb's RevoluteDH is Rz(q) Tz(d) Tx(a) Rx(alpha)."""
    links = [rtb.RevoluteDH(a=link.a, d=link.d, alpha=link.alpha) for link in default_model().links]
    return rtb.DHRobot(links, name="puma560-lee")


def test_forward_and_link_frames_agree_with_the_robotics_toolbox() -> None:
    robot = robotics_toolbox_robot()
    for q in random_q(np.random.default_rng(11), 300):
        np.testing.assert_allclose(forward(q), robot.fkine(q).A, atol=1e-14)
        np.testing.assert_allclose(link_frames(q), np.array(robot.fkine_all(q).A), atol=1e-14)


def test_link_frames_start_at_the_base_and_end_at_the_hand() -> None:
    q = np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2])
    frames = link_frames(q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_array_equal(frames[0], np.eye(4))
    np.testing.assert_array_equal(frames[6], forward(q))


def test_wrist_position_is_frame_4_origin_and_p_minus_d6_a() -> None:
    # eq. 3.12 is the position column of 0T4, and eq. 3.11 says p = p6 - d6 a
    for q in random_q(np.random.default_rng(3), 200):
        p = np.array(wrist_position(q[:3]))
        np.testing.assert_allclose(p, link_frames(q)[4, :3, 3], atol=1e-15)
        T = forward(q)
        np.testing.assert_allclose(p, T[:3, 3] - D6 * T[:3, 2], atol=1e-15)


def test_forward_accepts_a_list_as_well_as_an_array() -> None:
    q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    np.testing.assert_array_equal(forward(q), forward(np.array(q)))


@pytest.mark.parametrize(
    ("q", "message"),
    [
        (np.zeros(5), r"q must have 6 joint angles, got shape \(5,\)"),
        (np.zeros((2, 6)), r"got shape \(2, 6\)"),
        ([0, 0, 0, float("nan"), 0, 0], r"q\[3\] is not finite: nan"),
        ([0, 0, 0, 0, 0, float("inf")], r"q\[5\] is not finite: inf"),
        ([0, 0, "x", 0, 0, 0], r"q\[2\] is not a number: 'x'"),
        ("abcdef", "q must be a sequence of 6 joint angles"),
        ([0.0] * 7, "q must have 6 joint angles, got 7"),
    ],
)
def test_forward_refuses_a_bad_joint_vector_naming_it(q: object, message: str) -> None:
    with pytest.raises(JointVectorError, match=message):
        forward(q)  # type: ignore[arg-type]


def test_pose_xyz_rpy_is_rz_ry_rx_like_the_robotics_toolbox() -> None:
    expected = SE3.Trans(0.5, -0.2, 0.3) * SE3.RPY(0.3, -0.7, 1.9, order="zyx")
    np.testing.assert_allclose(
        pose_xyz_rpy([0.5, -0.2, 0.3], [0.3, -0.7, 1.9]), expected.A, atol=1e-15
    )
