"""What the recorder derives (puma_bringup.derived): /tf at robot_state_publisher's rate and
stamps, /tf_static once, /hand_path republished at 5 Hz, their CDR as rclpy reads it, and the
bundled tf2_msgs/TFMessage definition as rosidl generates it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosbags.typesys import Stores, get_typestore
from rosidl_adapter.msg import convert_msg_to_idl
from rosidl_generator_type_description import generate_type_hash
from visualization_msgs.msg import MarkerArray

from puma_bag import deserialize, message_definition
from puma_bag.schema import BUNDLED_SHARE, DELIMITER_LINE
from puma_bringup.derived import DerivedChannels, channels, thin
from puma_bringup.options import RunOptions, plan_run
from puma_description.urdf import puma560_urdf
from puma_msgs_py import topics
from puma_msgs_py.codecs.trajectory_cdr import trajectory_to_cdr
from puma_msgs_py.codecs.wire import joint_state_to_cdr
from puma_msgs_py.errors import MessageLayoutError, TrajectoryError
from puma_upper.kinematics import forward

H_NS = 5_000_000
TF_TYPE = "tf2_msgs/msg/TFMessage"
TF_HASH = "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"
SHARE = Path(__file__).resolve().parents[1] / ".venv" / "share"


def _state(k: int, q: list[float]) -> bytes:
    return joint_state_to_cdr(k * H_NS, topics.JOINT_NAMES, q, [0.0] * 3, [0.0] * 3)


def _q(k: int) -> list[float]:
    """A slow move: 1 mrad per step on each joint."""
    return [1e-3 * k, -1e-3 * k, 0.5e-3 * k]


def _run(derived: DerivedChannels, steps: range) -> list[tuple[int, str, bytes]]:
    return [(k, topic, data) for k in steps
            for topic, data in derived.joint_state(_state(k, _q(k)))]


# -- the bundled definition ---------------------------------------------------------------------


def test_the_bundled_tfmessage_description_is_what_rosidl_generates(tmp_path: Path) -> None:
    # msg -> idl -> type description, as a ROS build of tf2_msgs runs it, against the
    # installed descriptions of its dependencies.
    msg = BUNDLED_SHARE / "tf2_msgs" / "msg" / "TFMessage.msg"
    source = tmp_path / "src" / "msg"
    source.mkdir(parents=True)
    (source / "TFMessage.msg").write_bytes(msg.read_bytes())
    idl = tmp_path / "idl"
    convert_msg_to_idl(tmp_path / "src", "tf2_msgs", Path("msg/TFMessage.msg"), idl / "msg")
    arguments = tmp_path / "arguments.json"
    arguments.write_text(json.dumps({
        "package_name": "tf2_msgs", "output_dir": str(tmp_path / "out"),
        "idl_tuples": [f"{idl}:msg/TFMessage.idl"],
        "include_paths": [f"{p}:{SHARE / p}" for p in
                          ("geometry_msgs", "std_msgs", "builtin_interfaces")],
    }))
    (generated,) = generate_type_hash(str(arguments))
    bundled = BUNDLED_SHARE / "tf2_msgs" / "msg" / "TFMessage.json"
    assert json.loads(generated.read_text()) == json.loads(bundled.read_text())
    # ... and its hash is the one rosbags computes for Jazzy's type.
    assert get_typestore(Stores.ROS2_JAZZY).hash_rihs01(TF_TYPE) == TF_HASH


def test_the_tf_schema_is_rosbag2s_text_from_the_bundled_msg_and_the_installed_ones() -> None:
    definition = message_definition(TF_TYPE)
    assert (definition.encoding, definition.type_hash) == ("ros2msg", TF_HASH)
    root, *dependencies = definition.text.split(f"\n{DELIMITER_LINE}\nMSG: ")
    assert root == "geometry_msgs/TransformStamped[] transforms\n"
    assert [d.split("\n", 1)[0] for d in dependencies] == [
        "geometry_msgs/TransformStamped", "geometry_msgs/Transform",
        "geometry_msgs/Quaternion", "geometry_msgs/Vector3", "std_msgs/Header",
        "builtin_interfaces/Time",
    ]
    assert [c.definition.type_hash for c in channels()] == [
        TF_HASH, TF_HASH,
        get_typestore(Stores.ROS2_JAZZY).hash_rihs01("visualization_msgs/msg/MarkerArray"),
    ]


# -- /tf and /tf_static ---------------------------------------------------------------------------


def test_tf_is_made_at_20_hz_of_the_stamps_with_tf_static_once_first() -> None:
    out = _run(DerivedChannels(puma560_urdf()), range(0, 401))
    assert [(k, t) for k, t, _ in out if t != topics.HAND_PATH][:3] == [
        (0, topics.TF_STATIC), (0, topics.TF), (10, topics.TF)]
    # every 10th step of h = 5 ms: 50 ms after the last one made into transforms
    assert [k for k, t, _ in out if t == topics.TF] == list(range(0, 401, 10))
    assert [k for k, t, _ in out if t == topics.TF_STATIC] == [0]
    static = deserialize(out[0][2], TF_TYPE)
    assert static.transforms == []


def test_tf_carries_the_states_stamp_and_the_joints_with_the_wrist_at_0() -> None:
    derived = DerivedChannels(puma560_urdf())
    out = derived.joint_state(_state(7, [0.3, -0.4, 0.5]))
    message = deserialize(dict(out)[topics.TF], TF_TYPE)
    assert [(t.header.frame_id, t.child_frame_id) for t in message.transforms] == [
        ("base_link", "link1"), ("link1", "link2"), ("link2", "link3"), ("link3", "link4"),
        ("link4", "link5"), ("link5", "link6")]
    assert {(t.header.stamp.sec, t.header.stamp.nanosec) for t in message.transforms} == {
        (0, 7 * H_NS)}
    # joint1 turns link1 about base_link's z by q1: quaternion (0, 0, sin q1/2, cos q1/2)
    rotation = message.transforms[0].transform.rotation
    assert np.allclose([rotation.x, rotation.y, rotation.z, rotation.w],
                       [0.0, 0.0, math.sin(0.15), math.cos(0.15)], rtol=0.0, atol=1e-15)


def test_a_stamp_earlier_than_the_last_starts_again_as_robot_state_publisher_does() -> None:
    derived = DerivedChannels(puma560_urdf())
    _run(derived, range(0, 21))
    again = [t for t, _ in derived.joint_state(_state(3, _q(3)))]
    assert topics.TF in again and topics.TF_STATIC not in again


def test_a_state_without_positions_derives_nothing_and_changes_nothing() -> None:
    derived = DerivedChannels(puma560_urdf())
    with pytest.raises(MessageLayoutError, match="3 names and 0 positions"):
        derived.joint_state(joint_state_to_cdr(0, topics.JOINT_NAMES))
    with pytest.raises(MessageLayoutError):
        derived.joint_state(b"\x00\x01\x00\x00\x01")
    assert [t for t, _ in derived.joint_state(_state(0, _q(0)))] == [topics.TF_STATIC, topics.TF]


@pytest.mark.parametrize(("tf_hz", "hand_path_hz"), [(0.0, 5.0), (20.0, -1.0), (math.nan, 5.0)])
def test_a_rate_that_is_not_positive_is_refused_naming_it(
    tf_hz: float, hand_path_hz: float,
) -> None:
    with pytest.raises(ValueError, match="must be a positive number"):
        DerivedChannels(puma560_urdf(), tf_hz=tf_hz, hand_path_hz=hand_path_hz)


# -- /hand_path -----------------------------------------------------------------------------------


def _hand(q: object) -> np.ndarray:
    return forward([*q, 0.0, 0.0, 0.0])[:3, 3]  # type: ignore[misc]


def test_hand_path_is_republished_at_5_hz_with_the_plan_and_the_trace() -> None:
    derived = DerivedChannels(puma560_urdf())
    plan = plan_run(RunOptions())
    derived.setpoints(plan.setpoints_cdr())
    out = _run(derived, range(0, 401))
    paths = [(k, data) for k, t, data in out if t == topics.HAND_PATH]
    assert [k for k, _ in paths] == list(range(0, 401, 40))  # every 0.2 s of the stamps
    # rclpy reads the bytes as visualization_msgs/MarkerArray
    message = deserialize_message(paths[-1][1], MarkerArray)
    planned, actual = message.markers
    for marker, ns in ((planned, "planned"), (actual, "actual")):
        assert (marker.ns, marker.id, marker.type, marker.action) == (ns, 0, 4, 0)
        assert marker.header.frame_id == "base_link"
        assert (marker.header.stamp.sec, marker.header.stamp.nanosec) == (2, 0)
        assert marker.scale.x > 0.0 and marker.color.a == 1.0
        assert marker.pose.orientation.w == 1.0
    points = np.array([(p.x, p.y, p.z) for p in planned.points])
    assert np.abs(points[0] - _hand(plan.table.q[0])).max() < 1e-9
    assert np.abs(points[-1] - _hand(plan.table.q[-1])).max() < 1e-9
    # the trace: the hand at each state made into transforms, 1 mm apart or more
    trace = np.array([(p.x, p.y, p.z) for p in actual.points])
    expected = thin(np.array([_hand(_q(k)) for k in range(0, 401, 10)]), 1e-3)
    assert np.abs(trace - expected).max() < 1e-9


def test_without_two_points_to_draw_there_is_no_hand_path() -> None:
    derived = DerivedChannels(puma560_urdf())
    out = [t for k in range(0, 200) for t, _ in derived.joint_state(_state(k, [0.1, 0.2, 0.3]))]
    assert topics.HAND_PATH not in out  # the hand held still: a trace of one point


def test_a_table_with_points_of_other_lengths_is_refused() -> None:
    bad = trajectory_to_cdr(0, topics.JOINT_NAMES, np.array([0, H_NS]), [np.zeros((2, 2))])
    with pytest.raises(TrajectoryError, match="3 joint names and points with \\[2\\] positions"):
        DerivedChannels(puma560_urdf()).setpoints(bad)


def _thin_point_by_point(points: np.ndarray, resolution_m: float) -> np.ndarray:
    """The rule of :func:`thin`, one point at a time."""
    kept = [0]
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[kept[-1]]) >= resolution_m:
            kept.append(i)
    if kept[-1] != len(points) - 1 and np.linalg.norm(points[-1] - points[kept[-1]]) > 0.0:
        kept.append(len(points) - 1)
    return points[kept]


@pytest.mark.parametrize("step_m", [1e-5, 2e-4, 9e-4, 3e-3])  # a sample's move: slow to fast
def test_thin_keeps_the_points_the_rule_keeps_one_at_a_time(step_m: float) -> None:
    walk = np.cumsum(np.random.default_rng(7).normal(0.0, step_m, (2000, 3)), axis=0)
    np.testing.assert_array_equal(thin(walk, 1e-3), _thin_point_by_point(walk, 1e-3))


def test_thin_keeps_the_ends_and_points_1_mm_apart() -> None:
    x = np.array([0.0, 0.4, 0.9, 1.0, 1.5, 2.2, 2.3]) * 1e-3
    points = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    # 0 kept; 1.0 is the first 1 mm from it; 2.2 the first 1 mm from 1.0; 2.3 the last
    assert thin(points, 1e-3)[:, 0].tolist() == pytest.approx([0.0, 1.0e-3, 2.2e-3, 2.3e-3])
    assert thin(points[:1], 1e-3).shape == (1, 3)
    assert thin(np.zeros((3, 3)), 1e-3).shape == (1, 3)
