"""The live view: ``puma run --view PORT`` serves the Foxglove WebSocket protocol while the run
goes on, advertising the arm's channels with their schemas and streaming its transforms, and
stops with the run. The client here speaks the protocol as Foxglove does (``websockets``)."""

from __future__ import annotations

import asyncio
import json
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import websockets
from rosbags.typesys import Stores, get_typestore
from websockets.typing import Subprotocol

from puma_tools.cli import main

pytestmark = pytest.mark.ros

PUMA = str(Path(sys.executable).with_name("puma"))
SUBPROTOCOL = "foxglove.sdk.v1"  #: what foxglove-sdk 0.30's server speaks
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


async def _connect(port: int, deadline: float) -> Any:
    """Connect once the server listens (it starts before the nodes do)."""
    while True:
        try:
            return await websockets.connect(f"ws://127.0.0.1:{port}",
                                            subprotocols=[Subprotocol(SUBPROTOCOL)])
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.1)


async def _watch(port: int, topics: list[str], frames: int) -> tuple[
    str, dict[str, Any], list[list[str]], dict[str, list[bytes]], bool
]:
    """The negotiated subprotocol, the advertised channels by topic, the topics of each
    advertisement, the first ``frames`` message payloads of each of ``topics``, and whether
    the server closed at the run's end."""
    deadline = time.monotonic() + 60.0
    ws = await _connect(port, deadline)
    channels: dict[str, Any] = {}
    advertisements: list[list[str]] = []
    got: dict[str, list[bytes]] = {topic: [] for topic in topics}
    by_subscription: dict[int, str] = {}
    closed = False
    try:
        while time.monotonic() < deadline:
            message = await asyncio.wait_for(ws.recv(), timeout=30.0)
            if isinstance(message, str):
                document = json.loads(message)
                if document["op"] == "advertise":
                    advertisements.append([c["topic"] for c in document["channels"]])
                    for channel in document["channels"]:
                        channels[channel["topic"]] = channel
                    taken = set(by_subscription.values())
                    wanted = [t for t in topics if t in channels and t not in taken]
                    subscriptions = [
                        {"id": len(by_subscription) + k + 1, "channelId": channels[t]["id"]}
                        for k, t in enumerate(wanted)
                    ]
                    for entry, topic in zip(subscriptions, wanted, strict=True):
                        by_subscription[entry["id"]] = topic
                    if subscriptions:
                        await ws.send(json.dumps({"op": "subscribe",
                                                  "subscriptions": subscriptions}))
                continue
            # messageData: opcode 1, subscription id (uint32 LE), log time (uint64 LE), payload
            assert message[0] == 1
            topic = by_subscription[int.from_bytes(message[1:5], "little")]
            if len(got[topic]) < frames:
                got[topic].append(bytes(message[13:]))
            if all(len(v) >= frames for v in got.values()):
                break
        try:
            while True:  # the server stops with the run
                await asyncio.wait_for(ws.recv(), timeout=60.0)
        except websockets.ConnectionClosed:
            closed = True
    finally:
        await ws.close()
    return ws.subprotocol or "", channels, advertisements, got, closed


def test_a_run_with_view_streams_the_arm_to_a_foxglove_client_and_stops_with_it(
    tmp_path: Path,
) -> None:
    port = _free_port()
    run = subprocess.Popen([PUMA, "run", "--view", str(port), "--run-length", "8", "--json"],
                           cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        subprotocol, channels, advertisements, got, closed = asyncio.run(
            _watch(port, ["/tf", "/joint_states", "/view/tracking", "/view/volts"], frames=5))
        out, err = run.communicate(timeout=90)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == 0, err
    assert subprotocol == SUBPROTOCOL
    # all in the first advertisement: none created while the client subscribes (a race the
    # server loses: "subscribe to unknown channel", and that channel never comes)
    assert set(advertisements[0]) == set(channels), advertisements
    kinds = {topic: (c["encoding"], c["schemaName"], c["schemaEncoding"])
             for topic, c in channels.items()}
    assert kinds["/tf"] == ("cdr", "tf2_msgs/msg/TFMessage", "ros2msg")
    assert kinds["/joint_states"] == ("cdr", "sensor_msgs/msg/JointState", "ros2msg")
    assert kinds["/hand_path"] == ("cdr", "visualization_msgs/msg/MarkerArray", "ros2msg")
    assert kinds["/robot_description"] == ("cdr", "std_msgs/msg/String", "ros2msg")
    assert kinds["/view/tracking"][0] == kinds["/view/volts"][0] == "json"
    assert {"/upper/setpoints", "/plant/motor_volts", "/board/joint2/command"} <= set(kinds)
    assert "TransformStamped[] transforms" in channels["/tf"]["schema"]
    frames: list[Any] = [TYPESTORE.deserialize_cdr(data, "tf2_msgs/msg/TFMessage")
                         for data in got["/tf"]]
    assert all(len(f.transforms) == 6 and f.transforms[0].header.frame_id for f in frames)
    state: Any = TYPESTORE.deserialize_cdr(got["/joint_states"][0], "sensor_msgs/msg/JointState")
    assert list(state.name) == ["joint1", "joint2", "joint3"]
    tracking = [json.loads(data) for data in got["/view/tracking"]]
    for sample in tracking:  # rad: the arm follows its move
        assert sample["error"] == [r - q for r, q in zip(sample["reference"], sample["measured"],
                                                         strict=True)]
        assert max(map(abs, sample["error"])) < 0.05
    volts = [json.loads(data) for data in got["/view/volts"]]
    assert all(len(v["output"]) == 3 and all(abs(x) <= 40.0 for x in v["output"]) for v in volts)
    assert any(None not in v["command"] for v in volts)  # V: the DSPs' words, converted
    assert closed
    assert json.loads(out)["outcome"] == "finished"


@pytest.mark.parametrize(("argv", "named"), [
    (["run", "--view", "70000"], "argument --view: port 70000 is outside 0..65535"),
    (["run", "--view", "http"], "argument --view: not a port number: 'http'"),
    (["run", "--offline", "--view"], "--view watches the node graph: not with --offline"),
    (["bringup", "--view", "-1"], "argument --view: port -1 is outside 0..65535"),
])
def test_a_view_the_run_cannot_serve_is_refused_in_one_line(
    argv: list[str], named: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert named in err and err.count("\n") == 1


def test_a_port_already_taken_is_refused_before_anything_starts(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["run", "--view", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"argument --view: port {port} cannot be listened on (Address already in use)" in err


LAYOUT = Path(__file__).parents[1] / "ros_ws/src/puma_bringup/foxglove/puma560-layout.json"


def _panels(node: Any) -> list[str]:
    return [node] if isinstance(node, str) else [*_panels(node["first"]), *_panels(node["second"])]


def test_the_shipped_layout_shows_only_what_the_view_streams() -> None:
    from puma_bringup.nodes.view import TRACKING_TOPIC, VIEW_TOPICS, VOLTS_TOPIC  # noqa: PLC0415
    from puma_description.urdf import puma560_urdf  # noqa: PLC0415
    from puma_msgs_py.topics import DERIVED_TOPICS  # noqa: PLC0415

    layout = json.loads(LAYOUT.read_text())
    panels = _panels(layout["layout"])
    assert sorted(panels) == sorted(layout["configById"])  # every panel placed, and configured
    streamed = {*VIEW_TOPICS, *DERIVED_TOPICS, TRACKING_TOPIC, VOLTS_TOPIC}
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    assert len(paths) == 3 * 2 + 3 + 3 * 2  # q and r, e, command and output, per joint
    assert {path.split(".")[0] for path in paths} <= streamed
    arm = layout["configById"]["3D!arm"]
    assert arm["layers"]["urdf"]["topic"] in streamed
    assert set(arm["topics"]) <= streamed
    assert f'<link name="{arm["followTf"]}"' in puma560_urdf()
