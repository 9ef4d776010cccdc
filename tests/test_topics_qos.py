"""Topic table and QoS profiles: names, types, profiles, rosbag2 offered_qos_profiles text."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from typing import Any

import pytest
import rclpy
import yaml
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSCompatibility, ReliabilityPolicy, qos_check_compatible
from rclpy.qos import QoSProfile as _QoSProfile
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2.metadata import parse_qos

from puma_msgs_py import qos, topics
from puma_msgs_py.codecs.messages import trajectory_from_msg, trajectory_to_msg
from puma_msgs_py.errors import JointError, SpecError
from puma_msgs_py.qos import QosSpec, offered_qos_profiles, offered_qos_profiles_yaml
from puma_msgs_py.topics import TOPICS

ROSBAG2_KEYS = [  # rosbag2_storage qos.cpp, convert<rclcpp::QoS>::encode, in its order
    "history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
    "liveliness_lease_duration", "avoid_ros_namespace_conventions",
]
INFINITE = {"sec": 9223372036, "nsec": 854775807}  # RMW_DURATION_INFINITE as Jazzy writes it
QoSProfile: Any = _QoSProfile  # rclpy is untyped
BUS_TOPICS = [
    "/plant/motor_volts",
    *(f"/board/joint{j}/{kind}" for j in (1, 2, 3) for kind in ("sensors", "command")),
]
LOOP_TOPICS = ["/joint_states", *BUS_TOPICS]


# --- names ----------------------------------------------------------------------------------


def test_per_joint_topic_and_word_names() -> None:
    assert topics.sensors_topic(2) == "/board/joint2/sensors"
    assert topics.command_topic(3) == "/board/joint3/command"
    assert topics.sensor_word_names(1) == (
        "joint1/encoder_count", "joint1/pot_adc", "joint1/index", "joint1/armed",
        "joint1/brake_release",
    )
    assert topics.command_word_names(2) == ("joint2/dac_word", "joint2/arm_reset")
    assert [topics.joint_name(j) for j in topics.JOINTS] == ["joint1", "joint2", "joint3"]
    assert topics.joint_index("joint3") == 3


@pytest.mark.parametrize("joint", [0, 4, -1, True, 1.0, "1", None])
def test_a_joint_other_than_1_2_3_is_rejected(joint: Any) -> None:
    with pytest.raises(JointError, match="is not one of 1, 2, 3"):
        topics.sensors_topic(joint)


def test_an_unknown_joint_name_is_rejected() -> None:
    with pytest.raises(JointError, match="'joint4' is not one of joint1, joint2, joint3"):
        topics.joint_index("joint4")


# --- the table ------------------------------------------------------------------------------


def test_table_lists_every_topic_of_the_graph() -> None:
    expected = {
        "/clock", "/joint_states", "/plant/motor_volts", "/plant/payload", "/plant/brake_release",
        "/board/brake_release", "/upper/setpoints", "/upper/goal", "/upper/goal_pose",
        "/upper/status", "/robot_description",
        "/diagnostics", *LOOP_TOPICS,
    }
    assert set(TOPICS) == expected
    assert all(name == spec.name for name, spec in TOPICS.items())


@pytest.mark.parametrize("name", sorted(TOPICS))
def test_each_topic_type_is_a_standard_message_class(name: str) -> None:
    spec = TOPICS[name]
    package, middle, type_ = spec.type_name.split("/")
    assert middle == "msg"
    assert package in {
        "std_msgs", "sensor_msgs", "trajectory_msgs", "diagnostic_msgs", "rosgraph_msgs",
    }
    cls = spec.msg_class()
    assert cls.__name__ == type_ and cls.__module__.startswith(f"{package}.msg")
    assert spec.publishers and spec.subscribers and spec.meaning
    assert "recorder" in spec.subscribers


def test_loop_topics_are_joint_states_the_public_one_reliable_the_card_buses_best_effort() -> None:
    for name in LOOP_TOPICS:
        assert TOPICS[name].type_name == "sensor_msgs/msg/JointState"
    assert TOPICS["/joint_states"].qos == qos.LOOP
    assert all(TOPICS[name].qos == qos.BUS for name in BUS_TOPICS)
    loop, bus = qos.LOOP, qos.BUS
    assert (loop.reliability, loop.durability, loop.depth) == ("reliable", "volatile", 10)
    assert (bus.reliability, bus.durability, bus.depth) == ("best_effort", "volatile", 10)


def test_setpoints_are_reliable_transient_local_depth_1() -> None:
    spec = TOPICS["/upper/setpoints"]
    assert spec.type_name == "trajectory_msgs/msg/JointTrajectory"
    assert (spec.qos.reliability, spec.qos.durability, spec.qos.depth) == (
        "reliable", "transient_local", 1,
    )
    assert set(spec.subscribers) >= {"dsp1", "dsp2", "dsp3"}


def test_the_robot_description_is_latched_as_robot_state_publisher_offers_it() -> None:
    # robot_state_publisher: std_msgs/String, reliable, transient-local, depth 1.
    spec = TOPICS["/robot_description"]
    assert spec.type_name == "std_msgs/msg/String"
    assert (spec.qos.reliability, spec.qos.durability, spec.qos.depth) == (
        "reliable", "transient_local", 1,
    )
    assert spec.publishers == ("plant",)
    assert topics.endpoint_name(spec.name) == "robot_description"


def test_the_derived_topics_are_tf2s_and_a_marker_array_none_on_the_graph() -> None:
    # tf2_ros: DynamicBroadcasterQoS (reliable, volatile, 100) on /tf, StaticBroadcasterQoS
    # (reliable, transient-local, 1) on /tf_static, both absolute under a namespace.
    derived = topics.DERIVED_TOPICS
    assert {name: spec.type_name for name, spec in derived.items()} == {
        "/tf": "tf2_msgs/msg/TFMessage", "/tf_static": "tf2_msgs/msg/TFMessage",
        "/hand_path": "visualization_msgs/msg/MarkerArray",
    }
    assert not set(derived) & set(TOPICS)
    tf, static = derived["/tf"].qos, derived["/tf_static"].qos
    assert (tf.reliability, tf.durability, tf.depth) == ("reliable", "volatile", 100)
    assert (static.reliability, static.durability, static.depth) == (
        "reliable", "transient_local", 1)
    assert [topics.endpoint_name(n) for n in derived] == ["/tf", "/tf_static", "hand_path"]
    assert all(spec.publishers == ("recorder",) and spec.meaning for spec in derived.values())
    for spec in derived.values():
        loaded = yaml.safe_load(offered_qos_profiles_yaml(spec.qos))
        assert loaded == offered_qos_profiles(spec.qos)


def test_each_joint_has_its_own_dsp_on_its_own_topics() -> None:
    for j in topics.JOINTS:
        assert TOPICS[topics.sensors_topic(j)].subscribers == (f"dsp{j}", "recorder")
        assert TOPICS[topics.command_topic(j)].publishers == (f"dsp{j}",)


def test_unknown_topic_lookup_names_it() -> None:
    with pytest.raises(KeyError, match="/board/joint4/sensors"):
        topics.topic_spec("/board/joint4/sensors")


# --- rosbag2 offered_qos_profiles -----------------------------------------------------------


@pytest.mark.parametrize("name", sorted(TOPICS))
def test_offered_qos_yaml_parses_to_the_rosbag2_maps(name: str) -> None:
    text = offered_qos_profiles_yaml(TOPICS[name].qos)
    loaded = yaml.safe_load(text)
    assert loaded == offered_qos_profiles(TOPICS[name].qos)
    assert isinstance(loaded, list) and len(loaded) == 1
    assert list(loaded[0]) == ROSBAG2_KEYS
    assert not text.endswith("\n")  # YAML::Dump writes none


def test_loop_profile_yaml_is_what_rosbag2_jazzy_writes() -> None:
    # Jazzy (metadata v9): policy strings, unset durations = RMW_DURATION_INFINITE.
    assert offered_qos_profiles_yaml(qos.LOOP) == "\n".join([
        "- history: keep_last",
        "  depth: 10",
        "  reliability: reliable",
        "  durability: volatile",
        "  deadline:",
        "    sec: 9223372036",
        "    nsec: 854775807",
        "  lifespan:",
        "    sec: 9223372036",
        "    nsec: 854775807",
        "  liveliness: automatic",
        "  liveliness_lease_duration:",
        "    sec: 9223372036",
        "    nsec: 854775807",
        "  avoid_ros_namespace_conventions: false",
    ])


def test_version_8_writes_rmw_enum_integers() -> None:
    # rmw enums: keep_last 1, reliable 1, best_effort 2, transient_local 1, volatile 2,
    # automatic 1 — as in pre-Jazzy bags ("reliability: 1\n  durability: 2").
    latched, clock = offered_qos_profiles([qos.LATCHED, qos.CLOCK_SUBSCRIBER], version=8)
    assert (latched["history"], latched["reliability"], latched["durability"]) == (1, 1, 1)
    assert (clock["reliability"], clock["durability"], clock["liveliness"]) == (2, 2, 1)


def test_set_durations_are_written_as_sec_and_nsec() -> None:
    # 1.5 s deadline = 1 s + 500 000 000 ns.
    spec = QosSpec(reliability="reliable", durability="volatile", depth=5,
                   deadline_ns=1_500_000_000)
    (entry,) = yaml.safe_load(offered_qos_profiles_yaml(spec))
    assert entry["deadline"] == {"sec": 1, "nsec": 500_000_000}
    assert entry["lifespan"] == INFINITE


def test_one_entry_per_publisher_and_empty_list() -> None:
    loaded = yaml.safe_load(offered_qos_profiles_yaml([qos.DIAGNOSTICS, qos.LOOP, qos.LATCHED]))
    assert [e["durability"] for e in loaded] == ["volatile", "volatile", "transient_local"]
    assert offered_qos_profiles_yaml([]) == "[]"
    assert yaml.safe_load(offered_qos_profiles_yaml([])) == []


def test_rosbags_reads_our_offered_qos_text() -> None:
    # Independent reader (rosbags, a test-only oracle) must see the same policies.
    (parsed,) = parse_qos(offered_qos_profiles_yaml(qos.SETPOINTS))
    assert parsed.history == QosHistory.KEEP_LAST and parsed.depth == 1
    assert parsed.reliability == QosReliability.RELIABLE
    assert parsed.durability == QosDurability.TRANSIENT_LOCAL
    assert tuple(parsed.deadline) == (9223372036, 854775807)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"reliability": "reliable_ish"}, "reliability policy 'reliable_ish'"),
        ({"durability": "latched"}, "durability policy 'latched'"),
        ({"depth": 0}, "depth 0 with history keep_last"),
        ({"depth": -3, "history": "keep_all"}, "depth -3"),
        ({"deadline_ns": 0}, "deadline 0"),
    ],
)
def test_invalid_profiles_are_rejected(kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"reliability": "reliable", "durability": "volatile", "depth": 10}
    args.update(kwargs)
    with pytest.raises(SpecError, match=message):
        QosSpec(**args)


# --- rclpy side -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "spec", [qos.LOOP, qos.LATCHED, qos.COMMAND, qos.CLOCK_PUBLISHER, qos.CLOCK_SUBSCRIBER],
)
def test_spec_to_rclpy_and_back_is_identity(spec: QosSpec) -> None:
    assert QosSpec.from_rclpy(spec.to_rclpy()) == spec


def test_rclpy_default_profile_reads_as_the_diagnostics_profile() -> None:
    # rclpy's default QoSProfile(depth=10) leaves liveliness and durations at system default;
    # Fast DDS resolves those to automatic / infinite, which is what from_rclpy records.
    assert QosSpec.from_rclpy(QoSProfile(depth=10)) == qos.DIAGNOSTICS


def test_clock_publisher_serves_rclpys_own_clock_subscription() -> None:
    # rclpy's TimeSource subscribes with QoSProfile(depth=1, reliability=BEST_EFFORT).
    time_source = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert QosSpec.from_rclpy(time_source) == qos.CLOCK_SUBSCRIBER
    ok, _ = qos_check_compatible(qos.CLOCK_PUBLISHER.to_rclpy(), qos.CLOCK_SUBSCRIBER.to_rclpy())
    assert ok == QoSCompatibility.OK
    # Against the raw TimeSource profile rmw can only warn that the reader's liveliness is
    # "system default" (which Fast DDS resolves to automatic); nothing else differs.
    ok, reason = qos_check_compatible(qos.CLOCK_PUBLISHER.to_rclpy(), time_source)
    assert ok == QoSCompatibility.WARNING
    assert reason.count(";") == 1 and "liveliness" in reason
    # The recorder can subscribe to /clock reliably as well.
    ok, _ = qos_check_compatible(qos.CLOCK_PUBLISHER.to_rclpy(), qos.LOOP.to_rclpy())
    assert ok == QoSCompatibility.OK


def test_a_transient_local_reader_needs_a_latched_writer() -> None:
    # Why every setpoint subscriber must use LATCHED too: a volatile writer cannot serve it.
    ok, _ = qos_check_compatible(qos.LATCHED.to_rclpy(), qos.LATCHED.to_rclpy())
    assert ok == QoSCompatibility.OK
    ok, _ = qos_check_compatible(qos.LOOP.to_rclpy(), qos.LATCHED.to_rclpy())
    assert ok == QoSCompatibility.ERROR


@pytest.mark.ros
def test_a_late_subscriber_still_gets_the_setpoint_table() -> None:
    spec = TOPICS[topics.SETPOINTS]
    context = Context()
    rclpy.init(context=context)
    try:
        upper = rclpy.create_node("upper_test", context=context)
        dsp = rclpy.create_node("dsp_test", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(upper)
        executor.add_node(dsp)
        publisher = upper.create_publisher(spec.msg_class(), spec.name, spec.qos.to_rclpy())
        publisher.publish(trajectory_to_msg(0, topics.JOINT_NAMES, [0.0, 0.005], [[0.0] * 3] * 2))
        received: list[Any] = []  # the DSP subscribes only after the table was published
        dsp.create_subscription(
            spec.msg_class(), spec.name, received.append, spec.qos.to_rclpy()
        )
        deadline = time.monotonic() + 10.0
        while not received and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert len(received) == 1
        assert trajectory_from_msg(received[0]).t_ns.tolist() == [0, 5_000_000]
    finally:
        executor.shutdown()
        rclpy.shutdown(context=context)


def test_names_qos_and_word_codecs_import_without_any_ros_package() -> None:
    code = (
        "import sys, puma_msgs_py.topics, puma_msgs_py.qos, puma_msgs_py.codecs; "
        "ros = sorted({m.split('.')[0] for m in sys.modules} & {'rclpy', 'sensor_msgs', "
        "'std_msgs', 'trajectory_msgs', 'builtin_interfaces', 'rosidl_parser'}); print(ros)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True,
        env=os.environ.copy(),
    )
    assert out.stdout.strip().splitlines()[-1] == "[]"
