"""The live view: a Foxglove WebSocket server streaming the arm while it runs.

``puma bringup --view [PORT]`` and ``puma run --view [PORT]`` add this node to the launcher's
own process. It serves the Foxglove WebSocket protocol with the ``foxglove-sdk`` server (the
ecosystem's bridge); a user opens Foxglove, *Open connection → Foxglove WebSocket*,
``ws://localhost:8765``, and loads the shipped layout (``puma_bringup/data/foxglove-layout.json``).

Channels: each topic of :data:`VIEW_TOPICS` as its ROS type, the CDR bytes as received, with
its ``ros2msg`` schema (what a bag's schema holds, :func:`puma_bag.message_definition`); the
every-step ones at most :data:`VIEW_HZ` times a wall second (a view needs no more, and a
lockstep run goes many times faster than real time). ``/tf``, ``/tf_static`` and
``/hand_path`` are derived from the forwarded states and the move as a recording derives them
(:class:`puma_bringup.derived.DerivedChannels`), so the 3D panel shows the arm from
``/robot_description`` and ``/tf``. ``/view/tracking`` (JSON) carries, for each forwarded
``/joint_states``, the move's setpoint r, the measured q and the tracking error e = r − q (rad,
joints 1-3; r as the DSPs take it, :meth:`puma_dsp.setpoints.JointTable.at`); ``/view/volts``
(JSON), for each
forwarded ``/plant/motor_volts``, the DSPs' latest commands in volts (their DAC words through
the card's DAC and ×4 amplifier) beside the amplifier's output (V). The server stops when the
node is destroyed.
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any, Final

import foxglove
from rclpy.node import Node

from puma_bag import message_definition
from puma_bringup.derived import DerivedChannels, channels
from puma_description.board import load_board_spec
from puma_description.urdf import puma560_urdf
from puma_dsp.setpoints import JointTable, SetpointError, joint_table
from puma_msgs_py import topics
from puma_msgs_py.codecs.dac_adc import dac_word_to_volts
from puma_msgs_py.codecs.messages import (
    command_from_cdr,
    joint_states_from_cdr,
    motor_volts_from_cdr,
    trajectory_arrays,
)
from puma_msgs_py.codecs.trajectory_cdr import trajectory_fields_from_cdr
from puma_msgs_py.errors import ContractError
from puma_runtime.node import subscription

NAME = "view"
DEFAULT_PORT: Final = 8765
VIEW_HZ: Final = 50.0
#: the topics forwarded: the arm's state, its move, its control words and volts, statuses
VIEW_TOPICS: Final = (
    topics.JOINT_STATES, topics.SETPOINTS, topics.MOTOR_VOLTS, topics.STATUS,
    topics.DIAGNOSTICS, topics.ROBOT_DESCRIPTION,
    *(topics.command_topic(j) for j in topics.JOINTS),
)
#: the topics published every step: forwarded at most VIEW_HZ times a second
EVERY_STEP: Final = frozenset(
    {topics.JOINT_STATES, topics.MOTOR_VOLTS, *(topics.command_topic(j) for j in topics.JOINTS)}
)
_COMMAND_JOINTS: Final = {topics.command_topic(j): j for j in topics.JOINTS}
_JOINTS: Final = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}


def _joint_arrays_schema(title: str, description: str, *fields: str) -> dict[str, Any]:
    """The JSON schema of a stamped message holding ``fields``, one value per joint each."""
    return {
        "type": "object", "title": title, "description": description,
        "properties": {
            "stamp": {"type": "number", "description": "s on the run's clock"},
            **dict.fromkeys(fields, _JOINTS),
        },
    }


TRACKING_TOPIC: Final = "/view/tracking"
TRACKING_SCHEMA: Final = _joint_arrays_schema(
    "puma.Tracking", "setpoint r, measured q and error e = r - q (rad) of joints 1-3",
    "reference", "measured", "error")
VOLTS_TOPIC: Final = "/view/volts"
VOLTS_SCHEMA: Final = _joint_arrays_schema(
    "puma.Volts", "the DSPs' latest commands and the amplifier's output (V), joints 1-3",
    "command", "output")


def _joint_tables(data: bytes) -> tuple[JointTable, ...]:
    """A download's table per joint, as the DSPs take it (none: an empty one, "stop and
    hold"); the sampling period is the table's own."""
    fields = trajectory_fields_from_cdr(data)
    if not fields.time_from_start_ns.size:
        return ()
    arrays = trajectory_arrays(fields)
    t = arrays.t_ns
    period = int(t[1] - t[0]) if t.size > 1 else 1
    return tuple(joint_table(arrays, name, period, (-math.inf, math.inf))
                 for name in topics.JOINT_NAMES)


class ViewNode(Node):
    """Forwards the arm's topics to a Foxglove WebSocket server on ``host:port`` (port 0: any
    free one, :attr:`port`)."""

    def __init__(
        self, *, port: int = DEFAULT_PORT, host: str = "127.0.0.1", **kwargs: Any
    ) -> None:
        super().__init__(NAME, **kwargs)
        self._fox_context = foxglove.Context()
        self._channels = {name: self._channel(name) for name in VIEW_TOPICS}
        self._tracking_channel, self._volts_channel = (
            foxglove.Channel(self.resolve_topic_name(topic.lstrip("/")), schema=schema,
                             context=self._fox_context)
            for topic, schema in ((TRACKING_TOPIC, TRACKING_SCHEMA), (VOLTS_TOPIC, VOLTS_SCHEMA))
        )
        self._dac = load_board_spec().dac
        self._command_volts: list[float | None] = [None, None, None]
        self._period_ns = round(1e9 / VIEW_HZ)
        self._sent_ns = dict.fromkeys(EVERY_STEP, 0)
        self._move: tuple[JointTable, ...] = ()  # the latest move, per joint (none yet)
        self._derived = DerivedChannels(puma560_urdf())
        self._derived_channels = {
            c.name: self._fox_channel(c.name, c.type_name, c.definition.encoding,
                                      c.definition.text)
            for c in channels()
        }
        # Every channel exists before the server does, so a client gets them all in its first
        # advertisement: a channel created while a client is connected can be advertised before
        # the server takes subscriptions to it ("subscribe to unknown channel").
        try:
            self._server = foxglove.start_server(
                name="PUMA 560", host=host, port=port, context=self._fox_context
            )
        except RuntimeError as error:  # the port taken since it was checked
            raise ValueError(f"live view on port {port}: {error}") from None
        for name in VIEW_TOPICS:
            subscription(self, name, functools.partial(self._forward, name), raw=True)
        self.get_logger().info(
            f"live view on ws://{host}:{self.port} (Foxglove: Open connection, Foxglove WebSocket)"
        )

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._server.port)

    def _channel(self, name: str) -> Any:
        spec = topics.topic_spec(name)
        definition = message_definition(spec.type_name)
        return self._fox_channel(name, spec.type_name, definition.encoding, definition.text)

    def _fox_channel(self, name: str, type_name: str, encoding: str, text: str) -> Any:
        """A CDR channel of ``type_name`` on ``name`` as resolved in this node's namespace."""
        schema = foxglove.Schema(name=type_name, encoding=encoding, data=text.encode())
        resolved = self.resolve_topic_name(topics.endpoint_name(name))
        return foxglove.Channel(
            resolved, schema=schema, message_encoding="cdr", context=self._fox_context
        )

    def _forward(self, name: str, data: bytes) -> None:
        now = time.monotonic_ns()
        if name in EVERY_STEP:
            if now - self._sent_ns[name] < self._period_ns:
                return
            self._sent_ns[name] = now
        self._channels[name].log(data)
        try:
            if name == topics.JOINT_STATES:
                for topic, derived in self._derived.joint_state(data):
                    self._derived_channels[topic].log(derived)
                self._log_tracking(data)
            elif name == topics.MOTOR_VOLTS:
                self._log_volts(data)
            elif name in _COMMAND_JOINTS:
                joint = _COMMAND_JOINTS[name]
                word = command_from_cdr(joint, data).dac_word
                self._command_volts[joint - 1] = dac_word_to_volts(word, self._dac)
            elif name == topics.SETPOINTS:
                self._derived.setpoints(data)
                self._move = _joint_tables(data)
        except (ContractError, SetpointError) as error:  # the view skips a bad message
            self.get_logger().warning(f"view: {name}: {error}", throttle_duration_sec=5.0)

    def _log_tracking(self, data: bytes) -> None:
        if self._move:
            state = joint_states_from_cdr(data)
            reference = [table.at(state.stamp_ns).q for table in self._move]
            q = state.position.tolist()
            self._tracking_channel.log({
                "stamp": state.stamp_ns / 1e9, "reference": list(reference), "measured": q,
                "error": [r - qj for r, qj in zip(reference, q, strict=True)],
            })

    def _log_volts(self, data: bytes) -> None:
        stamp_ns, output = motor_volts_from_cdr(data)
        self._volts_channel.log({
            "stamp": stamp_ns / 1e9, "command": list(self._command_volts), "output": list(output),
        })

    def destroy_node(self) -> None:
        """Stop the server, then destroy the node."""
        self._server.stop()
        super().destroy_node()


__all__ = [
    "DEFAULT_PORT", "TRACKING_TOPIC", "VIEW_HZ", "VIEW_TOPICS", "VOLTS_TOPIC", "ViewNode",
]
