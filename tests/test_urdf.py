"""The robot description: puma_description.urdf read back by yourdfpy (a test oracle only)
against the data files, the forward kinematics and the plant's dynamics; ``puma urdf``; the
latched /robot_description of a composed arm."""

from __future__ import annotations

import dataclasses
import io
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yourdfpy
from numpy.testing import assert_allclose
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.qos import QoSProfile as _QoSProfile
from std_msgs.msg import String

from puma_bringup.harness import running_arm
from puma_description.dynamics import Dynamics
from puma_description.kinematics import KinematicModel, KinematicsDataError, default_model
from puma_description.linear import linear_models
from puma_description.parameters import ParameterError, PlantParameters, load_parameters
from puma_description.urdf import puma560_urdf
from puma_tools.cli import main
from puma_upper.kinematics import forward, link_frames

MODEL = default_model()
PARAMS = load_parameters()
LOWER = np.array([r.lower for r in MODEL.ranges])
UPPER = np.array([r.upper for r in MODEL.ranges])
JOINT_NAMES = [f"joint{i}" for i in range(1, 7)]
LINK_NAMES = ["base_link", *(f"link{i}" for i in range(1, 7))]
QoSProfile: Any = _QoSProfile  # rclpy is untyped
PUMA = str(Path(sys.executable).with_name("puma"))


@pytest.fixture(scope="module")
def robot() -> Any:
    return yourdfpy.URDF.load(io.StringIO(puma560_urdf()), load_meshes=False,
                              load_collision_meshes=False)


def random_q(count: int, seed: int, joints: int = 6) -> np.ndarray:
    return np.random.default_rng(seed).uniform(LOWER[:joints], UPPER[:joints], (count, joints))


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle (rad) of the rotation between two rotation matrices: ‖A − B‖_F = 2√2·sin(θ/2)
    (accurate near 0, where arccos of the trace is not)."""
    return 2.0 * math.asin(min(1.0, float(np.linalg.norm(a - b)) / (2.0 * math.sqrt(2.0))))


# --- structure and frames -------------------------------------------------------------------


def test_six_revolute_joints_about_z_chain_base_link_to_link6(robot: Any) -> None:
    assert robot.validate()
    assert robot.robot.name == "puma560"
    assert robot.base_link == "base_link"
    assert robot.actuated_joint_names == JOINT_NAMES
    chain = [(j.name, j.type, j.parent, j.child, tuple(j.axis)) for j in robot.robot.joints]
    assert chain == [
        (name, "revolute", parent, child, (0.0, 0.0, 1.0))
        for name, parent, child in zip(JOINT_NAMES, LINK_NAMES, LINK_NAMES[1:], strict=False)
    ]


def test_link6_is_the_hand_pose_of_forward_q_for_1000_joint_vectors_in_range(robot: Any) -> None:
    worst_m = worst_rad = 0.0
    for q in random_q(1000, seed=7):
        robot.update_cfg(q)
        hand, expected = robot.get_transform("link6"), forward(q)
        worst_m = max(worst_m, float(np.linalg.norm(hand[:3, 3] - expected[:3, 3])))
        worst_rad = max(worst_rad, rotation_angle(hand[:3, :3], expected[:3, :3]))
    assert worst_m <= 1e-9
    assert worst_rad <= 1e-9


def test_link_i_is_lees_frame_i_minus_1_moved_d_i_along_its_z_and_turned_by_q_i(
    robot: Any,
) -> None:
    # The URDF's frame i sits on joint i's axis: link{i} = 0T_(i-1) · Trans(z, d_i) · Rot(z, q_i).
    for q in random_q(50, seed=8):
        robot.update_cfg(q)
        lee = link_frames(q)
        for i, (link, angle) in enumerate(zip(MODEL.links, q, strict=True), start=1):
            c, s = math.cos(angle), math.sin(angle)
            step = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, link.d], [0, 0, 0, 1]])
            assert_allclose(robot.get_transform(f"link{i}"), lee[i - 1] @ step, rtol=0,
                            atol=1e-12)


# --- limits ---------------------------------------------------------------------------------


def drive_limits(joint: int) -> tuple[float, float]:
    """Joint 1..3 at ±V: stall torque kt·V/R; steady speed b·V/a2 (eq. 2.33's final slope)."""
    m, volts = PARAMS.motors, PARAMS.voltage_limit
    model = linear_models(PARAMS)[joint - 1]
    return (m.torque_constant[joint - 1] * volts / m.resistance[joint - 1],
            model.b * volts / model.a2)


@pytest.mark.parametrize(("joint", "effort", "velocity"), [
    # kt·40/1.6 N·m; b·40/a2 rad/s from 687.1058/11219.45 … (the thesis's models, puma560.yaml)
    (1, *drive_limits(1)), (2, *drive_limits(2)), (3, *drive_limits(3)),
    (4, 0.0, 0.0), (5, 0.0, 0.0), (6, 0.0, 0.0),  # no wrist drives in the thesis: not given
])
def test_joint_limits_are_fig_3_1s_ranges_and_the_drives_at_the_rails(
    robot: Any, joint: int, effort: float, velocity: float,
) -> None:
    limit = robot.joint_map[f"joint{joint}"].limit
    assert (limit.lower, limit.upper) == (LOWER[joint - 1], UPPER[joint - 1])
    assert limit.effort == pytest.approx(effort, rel=1e-12, abs=0.0)
    assert limit.velocity == pytest.approx(velocity, rel=1e-12, abs=0.0)


def test_the_drive_limits_are_near_the_figures_worked_by_hand() -> None:
    # Joint 2: 5.1084·40/1.6 = 127.71 N·m; 5.1084·40/(1.6·0.6437 + 0.26006·107.815·5.1084)
    # = 204.34/(1.0299 + 143.23) = 1.4165 rad/s.
    assert drive_limits(2) == pytest.approx((127.71, 1.4165), abs=1e-3)


# --- inertials ------------------------------------------------------------------------------


def test_links_1_to_3_have_the_data_files_masses_and_the_others_no_inertial(robot: Any) -> None:
    masses = [robot.link_map[f"link{i}"].inertial.mass for i in (1, 2, 3)]
    assert masses == list(PARAMS.links.mass)
    assert [robot.link_map[name].inertial for name in ("base_link", "link4", "link5", "link6")] \
        == [None] * 4


def urdf_dynamics(robot: Any, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """D(q) and G(q) of joints 1-3 from the URDF's links alone (Jacobians of each centre of
    mass and link rotation from yourdfpy's frames): D = Σ m·Jvᵀ·Jv + Jwᵀ·I·Jw, G = Σ m·g·Jv_z."""
    robot.update_cfg(np.concatenate([q, np.zeros(3)]))
    frames = [robot.get_transform(f"link{i}") for i in (1, 2, 3)]
    inertia, gravity = np.zeros((3, 3)), np.zeros(3)
    for i, frame in enumerate(frames):
        inertial = robot.link_map[f"link{i + 1}"].inertial
        body = frame @ inertial.origin
        rotated = body[:3, :3] @ inertial.inertia @ body[:3, :3].T
        jv, jw = np.zeros((3, 3)), np.zeros((3, 3))
        for j in range(i + 1):  # joint j turns about z of link{j+1} through its origin
            axis, point = frames[j][:3, 2], frames[j][:3, 3]
            jv[:, j], jw[:, j] = np.cross(axis, body[:3, 3] - point), axis
        inertia += inertial.mass * jv.T @ jv + jw.T @ rotated @ jw
        gravity += inertial.mass * PARAMS.gravity * jv[2]
    return inertia, gravity


def test_the_urdfs_links_carry_the_plants_inertia_matrix_and_gravity_torques(robot: Any) -> None:
    # Bejczy's frames moved onto the URDF's links and the tensors shifted to the centre of
    # mass: the rigid-body dynamics of the URDF must be the plant's closed forms (D without Ia).
    dynamics = Dynamics(PARAMS)
    for q in random_q(200, seed=9, joints=3):
        inertia, gravity = urdf_dynamics(robot, q)
        assert_allclose(inertia, dynamics.inertia(q), rtol=0, atol=1e-9)
        assert_allclose(gravity, dynamics.gravity(q), rtol=0, atol=1e-9)


def inertial_comments() -> dict[str, str]:
    """Each link's comments inside its <inertial>, joined (links without one: absent; a
    comment's tag is the ``ET.Comment`` factory, not a name)."""
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    root = ET.fromstring(puma560_urdf(), parser=parser)
    return {
        link.get("name", ""): " ".join(
            str(child.text) for child in inertial if not isinstance(child.tag, str)
        )
        for link in root.iter("link") if (inertial := link.find("inertial")) is not None
    }


@pytest.mark.parametrize(("link", "realisable"), [("link1", True), ("link2", False),
                                                  ("link3", True)])
def test_a_tensor_no_body_can_have_is_written_as_given_and_flagged(
    robot: Any, link: str, realisable: bool,
) -> None:
    # Link 2 (Table 2.1): ∫z²dm/m = 0.0219 m² < z2² = 0.0415 m², so about its centre of mass
    # some principal moments come out negative.
    smallest, middle, largest = np.linalg.eigvalsh(robot.link_map[link].inertial.inertia)
    assert bool(smallest >= 0.0 and largest <= smallest + middle) is realisable
    comment = inertial_comments()[link]
    assert ("not physically realisable" in comment) is not realisable
    if not realisable:
        assert f"{smallest:.4g}" in comment


# --- bad data -------------------------------------------------------------------------------


def _kinematics(index: int, **change: float) -> KinematicModel:
    links = list(MODEL.links)
    links[index] = dataclasses.replace(links[index], **change)
    return dataclasses.replace(MODEL, links=tuple(links))


def _link_data(a2: float) -> PlantParameters:
    return dataclasses.replace(PARAMS, links=dataclasses.replace(PARAMS.links, a2=a2))


@pytest.mark.parametrize(("model", "params", "error", "sentence"), [
    (_kinematics(5, a=0.01), PARAMS, KinematicsDataError,
     "the PUMA structure needs links[5].a = 0, got 0.01 m"),
    (_kinematics(2, alpha=0.0), PARAMS, KinematicsDataError,
     "the PUMA structure needs links[2].alpha = 90.0° (Lee frames), got 0.0°"),
    (MODEL, _link_data(a2=0.45), ParameterError,
     "links.a2 = 0.45 m is not the DH table's a2 = 0.4318 m: links 2 and 3 would not sit on "
     "their joints"),
], ids=["hand offset", "twist", "upper arm"])
def test_data_the_urdf_cannot_hold_is_refused_naming_the_value(
    model: KinematicModel, params: PlantParameters, error: type[Exception], sentence: str,
) -> None:
    with pytest.raises(error) as refused:
        puma560_urdf(model=model, params=params)
    assert str(refused.value) == sentence


# --- puma urdf ------------------------------------------------------------------------------


def test_puma_urdf_prints_the_description(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["urdf"]) == 0
    assert capsys.readouterr().out == puma560_urdf()


def test_puma_urdf_out_writes_a_new_file(tmp_path: Path) -> None:
    path = tmp_path / "puma560.urdf"
    assert main(["urdf", "--out", str(path)]) == 0
    assert path.read_text("utf-8") == puma560_urdf()


def test_puma_urdf_out_refuses_an_existing_file_with_one_line_and_exit_2(tmp_path: Path) -> None:
    path = tmp_path / "mine.urdf"
    path.write_text("my own")
    done = subprocess.run([PUMA, "urdf", "--out", str(path)], capture_output=True, text=True,
                          timeout=60, check=False)
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == f"error: {path} exists already, not overwriting\n"  # no traceback
    assert path.read_text() == "my own"


# --- on the graph ---------------------------------------------------------------------------


@pytest.mark.ros
def test_a_composed_arm_latches_robot_description_for_a_node_that_subscribes_later() -> None:
    received: list[str] = []

    def on_description(msg: String) -> None:
        received.append(msg.data)

    with running_arm() as arm:
        arm.advance(0.1)  # the plant published it at start-up, before this node exists
        node = arm.node("late_listener")
        node.create_subscription(
            String, "/robot_description", on_description,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL),
        )
        assert arm.spin_until(lambda: bool(received), timeout_s=30.0)
    assert received == [puma560_urdf()]
