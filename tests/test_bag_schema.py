"""rosbag2's concatenated message definitions and type hashes (puma_bag.schema).

The rule (rosbag2_cpp LocalMessageDefinitionSource::get_full_text, Jazzy): root .msg text, then
for each dependency, sorted per file, depth first, each once:
"\\n" + 80 "=" + "\\n" + "MSG: " + <type as written> + "\\n" + <its .msg text>.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from puma_bag import (
    DefinitionNotFoundError,
    TypeNameError,
    message_definition,
    schema_text,
    type_hash,
)
from puma_bag.schema import (
    BUNDLED_SHARE,
    default_share_dirs,
    parse_idl_dependencies,
    parse_msg_dependencies,
)

SHARE = Path(sys.prefix) / "share"
BAR = "=" * 80
JOINT_STATE_HASH = "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"


def _msg(package: str, name: str, share: Path = SHARE) -> str:
    return (share / package / "msg" / f"{name}.msg").read_bytes().decode()


def _write(share: Path, package: str, name: str, text: str, suffix: str = ".msg") -> None:
    path = share / package / "msg" / f"{name}{suffix}"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text.encode())


def test_joint_state_schema_is_root_then_header_then_time_byte_for_byte() -> None:
    # JointState.msg uses std_msgs/Header (as written); Header.msg uses builtin_interfaces/Time.
    # Expected, by the rule: JointState text, delimiter "MSG: std_msgs/Header", Header text,
    # delimiter "MSG: builtin_interfaces/Time", Time text. Raw texts, trailing newlines kept.
    expected = (
        _msg("sensor_msgs", "JointState")
        + f"\n{BAR}\nMSG: std_msgs/Header\n"
        + _msg("std_msgs", "Header")
        + f"\n{BAR}\nMSG: builtin_interfaces/Time\n"
        + _msg("builtin_interfaces", "Time")
    )
    assert schema_text("sensor_msgs/msg/JointState", [SHARE]) == expected
    assert expected.count("MSG: ") == 2  # the derivation above has exactly two dependencies


def test_joint_trajectory_dependencies_are_sorted_depth_first_with_package_added() -> None:
    # JointTrajectory.msg: std_msgs/Header, JointTrajectoryPoint (no package -> trajectory_msgs/).
    # Sorted: "std_msgs/Header" < "trajectory_msgs/JointTrajectoryPoint". Depth first: Header's
    # own dependency (Time) comes before JointTrajectoryPoint, whose Duration comes last.
    text = schema_text("trajectory_msgs/msg/JointTrajectory", [SHARE])
    headers = [line for line in text.split("\n") if line.startswith("MSG: ")]
    assert headers == [
        "MSG: std_msgs/Header",
        "MSG: builtin_interfaces/Time",
        "MSG: trajectory_msgs/JointTrajectoryPoint",
        "MSG: builtin_interfaces/Duration",
    ]
    assert text.startswith(_msg("trajectory_msgs", "JointTrajectory"))


def test_diagnostic_array_dependencies_follow_sorted_order_not_file_order() -> None:
    # DiagnosticArray.msg lists std_msgs/Header before DiagnosticStatus, but rosbag2 sorts:
    # "diagnostic_msgs/DiagnosticStatus" < "std_msgs/Header". DiagnosticStatus (constants,
    # comments, a trailing blank line) is copied verbatim and followed by its own KeyValue.
    text = schema_text("diagnostic_msgs/msg/DiagnosticArray", [SHARE])
    headers = [line for line in text.split("\n") if line.startswith("MSG: ")]
    assert headers == [
        "MSG: diagnostic_msgs/DiagnosticStatus",
        "MSG: diagnostic_msgs/KeyValue",
        "MSG: std_msgs/Header",
        "MSG: builtin_interfaces/Time",
    ]
    status = _msg("diagnostic_msgs", "DiagnosticStatus")
    assert "byte OK=0" in status and status.endswith("\n\n")
    assert f"MSG: diagnostic_msgs/DiagnosticStatus\n{status}\n{BAR}\n" in text


def test_clock_schema_is_clock_then_time() -> None:
    # Clock.msg has one field, builtin_interfaces/Time clock.
    expected = (
        _msg("rosgraph_msgs", "Clock")
        + f"\n{BAR}\nMSG: builtin_interfaces/Time\n"
        + _msg("builtin_interfaces", "Time")
    )
    assert schema_text("rosgraph_msgs/msg/Clock", [SHARE]) == expected


def test_dependencies_ignore_primitives_comments_bounds_and_defaults() -> None:
    text = (
        "# std_msgs/Header not_a_field (comment)\n"
        "uint8 OK=0\n"
        "int32[<=3] bounded\n"
        "float64[4] fixed\n"
        "string<=10 short_name\n"
        "int32 with_default 5\n"
        "string greeting 'hi there'  # trailing comment\n"
        "\n"
        "  builtin_interfaces/Time[] stamps\n"
        "Sub[<=2] subs\n"
        "Sub again\n"
    )
    # Only the two non-primitive field types; "Sub" gets the file's package; each once, sorted.
    assert parse_msg_dependencies(text, "pkg") == ["builtin_interfaces/Time", "pkg/Sub"]


def test_idl_dependencies_come_from_includes() -> None:
    text = '#include "std_msgs/msg/Header.idl"\n#include <pkg/msg/Sub.idl>\nmodule pkg {};\n'
    assert parse_idl_dependencies(text) == ["pkg/msg/Sub", "std_msgs/msg/Header"]


def test_a_dependency_used_twice_is_written_once(tmp_path: Path) -> None:
    # Root uses b/Leaf and c/Mid; Mid uses b/Leaf again. Sorted: b/Leaf, c/Mid. Leaf is written
    # under Root and skipped under Mid.
    _write(tmp_path, "a", "Root", "b/Leaf leaf\nc/Mid mid\n")
    _write(tmp_path, "b", "Leaf", "int32 x\n")
    _write(tmp_path, "c", "Mid", "b/Leaf leaf\nfloat64 y\n")
    expected = (
        "b/Leaf leaf\nc/Mid mid\n"
        f"\n{BAR}\nMSG: b/Leaf\nint32 x\n"
        f"\n{BAR}\nMSG: c/Mid\nb/Leaf leaf\nfloat64 y\n"
    )
    assert schema_text("a/msg/Root", [tmp_path]) == expected


def test_missing_msg_falls_back_to_idl_like_rosbag2(tmp_path: Path) -> None:
    # No .msg anywhere: encoding ros2idl, the root gets a delimiter of its own, "IDL: " headers.
    _write(tmp_path, "a", "Root", '#include "b/msg/Leaf.idl"\nmodule a {};\n', ".idl")
    _write(tmp_path, "b", "Leaf", "module b {};\n", ".idl")
    definition = message_definition("a/msg/Root", [tmp_path])
    assert definition.encoding == "ros2idl"
    assert definition.text == (
        f"{BAR}\nIDL: a/msg/Root\n"
        '#include "b/msg/Leaf.idl"\nmodule a {};\n'
        f"\n{BAR}\nIDL: b/msg/Leaf\nmodule b {{}};\n"
    )


def test_missing_definition_names_the_type_and_the_search_path(tmp_path: Path) -> None:
    _write(tmp_path, "a", "Root", "b/Gone gone\n")
    with pytest.raises(DefinitionNotFoundError, match=r"\.msg file for 'b/Gone'") as info:
        message_definition("a/msg/Root", [tmp_path])
    assert str(tmp_path) in str(info.value)
    assert isinstance(info.value, LookupError)


@pytest.mark.parametrize("name", ["JointState", "sensor_msgs/msg/", "a/b/c/D", "pkg/srv/Foo"])
def test_type_names_rosbag2_cannot_parse_are_refused(name: str) -> None:
    with pytest.raises(TypeNameError, match="is not of the form"):
        schema_text(name, [SHARE])


def test_first_share_dir_with_the_package_wins(tmp_path: Path) -> None:
    # Like ament_index: the package found first is used even if it lacks the file.
    first, second = tmp_path / "first", tmp_path / "second"
    _write(first, "a", "Root", "int8 from_first\n")
    _write(second, "a", "Root", "int8 from_second\n")
    assert schema_text("a/msg/Root", [first, second]) == "int8 from_first\n"


def test_default_share_dirs_follow_ament_prefix_path(monkeypatch: pytest.MonkeyPatch) -> None:
    # ... and end with the package's bundled definitions, which any install of the package wins.
    monkeypatch.setenv("AMENT_PREFIX_PATH", "/opt/one:/opt/two")
    assert default_share_dirs() == [Path("/opt/one/share"), Path("/opt/two/share"), BUNDLED_SHARE]
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    assert default_share_dirs() == [Path(sys.prefix) / "share", BUNDLED_SHARE]


def test_type_hash_is_read_from_the_installed_type_description() -> None:
    # Value from share/sensor_msgs/msg/JointState.json (also what `ros2 topic info -v` shows).
    assert type_hash("sensor_msgs/msg/JointState", [SHARE]) == JOINT_STATE_HASH
    assert type_hash("sensor_msgs/JointState", [SHARE]) == JOINT_STATE_HASH
    assert message_definition("sensor_msgs/msg/JointState", [SHARE]).type_hash == JOINT_STATE_HASH


def test_type_hash_is_empty_without_a_type_description(tmp_path: Path) -> None:
    _write(tmp_path, "a", "Root", "int8 x\n")
    assert type_hash("a/msg/Root", [tmp_path]) == ""


@pytest.mark.ros
def test_type_hash_matches_what_the_ros_graph_reports() -> None:
    # rosbag2's recorder stores the hash discovery reports for the topic's publishers.
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.node import Node  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    context = Context()
    rclpy.init(context=context)
    try:
        node = Node("bag_schema_hash_probe", context=context)
        node.create_publisher(JointState, "/bag_schema_hash_probe", 10)
        infos = node.get_publishers_info_by_topic("/bag_schema_hash_probe")
        assert str(infos[0].topic_type_hash) == type_hash("sensor_msgs/msg/JointState", [SHARE])
        node.destroy_node()  # type: ignore[no-untyped-call]
    finally:
        context.try_shutdown()
