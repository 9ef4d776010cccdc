"""The URDF's link frames (puma_description.frames): the tree, robot_state_publisher's
transforms, and the arm's hand frame equal to the DH forward kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from puma_description.frames import KinematicTree, UrdfError, quaternion, rpy_matrix
from puma_description.urdf import puma560_urdf
from puma_upper.kinematics import forward, link_frames

JOINTS = [f"joint{i}" for i in range(1, 7)]


@pytest.fixture(scope="module")
def tree() -> KinematicTree:
    return KinematicTree.from_urdf(puma560_urdf())


def _matrix(translation: tuple[float, ...], q: tuple[float, ...]) -> np.ndarray:
    x, y, z, w = q
    out = np.eye(4)
    out[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    out[:3, 3] = translation
    return out


def test_the_arms_tree_is_a_chain_from_base_link_to_link6(tree: KinematicTree) -> None:
    assert tree.root == "base_link"
    assert tree.tip == "link6"
    assert tree.links == ("base_link", *(f"link{i}" for i in range(1, 7)))
    assert tree.moving_joints == tuple(JOINTS)
    assert tree.static_transforms() == []  # no fixed joint


def test_each_link_pose_is_lees_frame_and_link6_is_forward(tree: KinematicTree) -> None:
    # link{i} sits on joint i's axis; Lee's frame i = link{i} · Trans(x, a_i) Rot(x, alpha_i)
    # and a6 = alpha6 = 0, so link6 is the hand frame T = forward(q) (eqs. 3.1-3.10).
    q = np.random.default_rng(7).uniform(-math.pi, math.pi, (200, 6))
    poses = tree.poses({name: q[:, i] for i, name in enumerate(JOINTS)})
    for k in range(len(q)):
        assert np.abs(poses["link6"][k] - forward(q[k])).max() < 1e-12
        lee = link_frames(q[k])
        # the z axes (the joint axes) and link4's origin, the wrist centre, agree
        for i in range(1, 7):
            assert np.abs(poses[f"link{i}"][k][:3, 2] - lee[i - 1][:3, 2]).max() < 1e-12
        assert np.abs(poses["link4"][k][:3, 3] - lee[4][:3, 3]).max() < 1e-12


def test_transforms_compose_to_the_pose_parent_link_to_child_link_in_joint_order(
    tree: KinematicTree,
) -> None:
    q = {"joint1": 0.4, "joint2": -1.1, "joint3": 0.7}  # the wrist joints are not given: 0
    transforms = tree.transforms(q)
    assert [(t.parent, t.child) for t in transforms] == [
        (f"link{i}" if i else "base_link", f"link{i + 1}") for i in range(6)]
    pose = np.eye(4)
    for t in transforms:
        assert math.isclose(sum(v * v for v in t.rotation), 1.0, abs_tol=1e-15)
        pose = pose @ _matrix(t.translation, t.rotation)
    assert np.abs(pose - forward([0.4, -1.1, 0.7, 0.0, 0.0, 0.0])).max() < 1e-12


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.0), (math.pi, 0.0, 0.0), (0.0, math.pi, 0.0),
                                 (0.0, 0.0, math.pi), (0.3, -1.2, 2.9), (-2.0, 1.5, -0.1),
                                 (math.pi / 2, math.pi / 2, 0.0)])
def test_quaternion_gives_back_the_rotation_at_any_angle(rpy: tuple[float, float, float]) -> None:
    rotation = rpy_matrix(*rpy)
    q = quaternion(rotation)
    assert np.abs(_matrix((0.0, 0.0, 0.0), q)[:3, :3] - rotation).max() < 1e-15


def test_fixed_prismatic_and_continuous_joints_as_robot_state_publisher_has_them() -> None:
    urdf = """<robot name="r">
      <link name="world"/><link name="slider"/><link name="wheel"/><link name="tool"/>
      <joint name="b_fixed" type="fixed"><parent link="wheel"/><child link="tool"/>
        <origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/></joint>
      <joint name="a_slide" type="prismatic"><parent link="world"/><child link="slider"/>
        <axis xyz="0 2 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
      <joint name="c_spin" type="continuous"><parent link="slider"/><child link="wheel"/>
        <origin xyz="1 0 0"/><axis xyz="1 0 0"/></joint>
    </robot>"""
    tree = KinematicTree.from_urdf(urdf)
    assert (tree.root, tree.tip, tree.moving_joints) == ("world", "tool", ("a_slide", "c_spin"))
    slide, spin = tree.transforms({"a_slide": 0.25, "c_spin": math.pi / 2})
    assert (slide.parent, slide.child, slide.translation) == ("world", "slider", (0.0, 0.25, 0.0))
    assert np.allclose(spin.rotation, (math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)))
    (fixed,) = tree.static_transforms()
    assert (fixed.parent, fixed.child, fixed.translation) == ("wheel", "tool", (0.0, 0.0, 0.5))
    assert np.allclose(fixed.rotation, (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))
    tool = tree.poses({"a_slide": 0.25, "c_spin": math.pi / 2})["tool"][0]
    # Trans(0, 0.25, 0) · Trans(1, 0, 0) Rot(x, 90°) · Trans(0, 0, 0.5) Rot(z, 90°): the fixed
    # offset 0.5 along z turned onto -y, so p = (1, 0.25 - 0.5, 0); x_tool = Rot(x, 90°) y = z.
    assert np.allclose(tool[:3, 3], (1.0, -0.25, 0.0))
    assert np.allclose(tool[:3, 0], (0.0, 0.0, 1.0))


@pytest.mark.parametrize(("urdf", "match"), [
    ("<robot", "is not XML"),
    ('<robot name="r"><link name="a"/><link name="b"/></robot>', "2 root links"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="floating">'
     '<parent link="a"/><child link="b"/></joint></robot>', "'j' is of type 'floating'"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/></joint></robot>', "'j' lacks a <parent link> or a <child link>"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint></robot>', "zero axis"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
     '<parent link="a"/><child link="b"/><origin xyz="0 nan 0"/></joint></robot>',
     "xyz='0 nan 0' is not three finite numbers"),
    ('<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
     '<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>'
     '<joint name="k" type="fixed"><parent link="b"/><child link="c"/></joint></robot>',
     "'c' is the child of joints 'j' and 'k'"),
])
def test_a_urdf_that_is_not_a_tree_of_known_joints_is_refused_naming_the_fault(
    urdf: str, match: str,
) -> None:
    with pytest.raises(UrdfError, match=match):
        KinematicTree.from_urdf(urdf)
