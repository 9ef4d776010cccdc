"""The live view: a Foxglove WebSocket server streaming the arm while it runs.

``puma bringup --view [PORT]`` and ``puma run --view [PORT]`` add this node to the launcher's
own process. It serves the Foxglove WebSocket protocol with the ``foxglove-sdk`` server (the
ecosystem's bridge); a user opens Foxglove, *Open connection → Foxglove WebSocket*,
``ws://localhost:8765``, and loads the shipped layout (``puma_bringup/data/foxglove-layout.json``).

Channels: each topic of :data:`VIEW_TOPICS` as its ROS type, the CDR bytes as received, with
its ``ros2msg`` schema (what a bag's schema holds, :func:`puma_bag.message_definition`); the
every-step ones at most :data:`VIEW_HZ` times a wall second (a view needs no more, and a
lockstep run goes many times faster than real time). ``/view/error`` (JSON) carries the
tracking error e = r − q (rad) of each forwarded ``/joint_states`` against the downloaded move
(:class:`puma_analysis.tracking.TrackingError`). The server stops when the node is destroyed.
"""

from __future__ import annotations

import functools
import time
from typing import Any, Final

import foxglove
from rclpy.node import Node

from puma_analysis.tracking import TrackingError
from puma_bag import message_definition
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import joint_states_from_cdr, trajectory_arrays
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
ERROR_TOPIC: Final = "/view/error"
ERROR_SCHEMA: Final = {
    "type": "object",
    "title": "TrackingError",
    "description": "e = r - q (rad) per joint: the move's setpoint less the measured angle",
    "properties": {
        "stamp": {"type": "number", "description": "s on the run's clock"},
        **{name: {"type": "number"} for name in topics.JOINT_NAMES},
    },
}


class ViewNode(Node):
    """Forwards the arm's topics to a Foxglove WebSocket server on ``host:port`` (port 0: any
    free one, :attr:`port`)."""

    def __init__(
        self, *, port: int = DEFAULT_PORT, host: str = "127.0.0.1", **kwargs: Any
    ) -> None:
        super().__init__(NAME, **kwargs)
        self._fox_context = foxglove.Context()
        try:
            self._server = foxglove.start_server(
                name="PUMA 560", host=host, port=port, context=self._fox_context
            )
        except RuntimeError as error:  # the port taken since it was checked
            raise ValueError(f"live view on port {port}: {error}") from None
        self._channels = {name: self._channel(name) for name in VIEW_TOPICS}
        self._error_channel = foxglove.Channel(
            ERROR_TOPIC, schema=ERROR_SCHEMA, context=self._fox_context
        )
        self._period_ns = round(1e9 / VIEW_HZ)
        self._sent_ns = dict.fromkeys(EVERY_STEP, 0)
        self._tracking = TrackingError()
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
        schema = foxglove.Schema(
            name=spec.type_name, encoding=definition.encoding,
            data=definition.text.encode(),
        )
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
                self._log_error(data)
            elif name == topics.SETPOINTS:
                fields = trajectory_fields_from_cdr(data)
                moving = fields.time_from_start_ns.size > 0
                self._tracking.set_move(trajectory_arrays(fields) if moving else None)
        except ContractError as error:  # a bad message is the view's to skip, not to raise
            self.get_logger().warning(f"view: {name}: {error}", throttle_duration_sec=5.0)

    def _log_error(self, data: bytes) -> None:
        state = joint_states_from_cdr(data)
        error = self._tracking.at(state.stamp_ns, state.position.tolist())
        if error is not None:
            self._error_channel.log(
                {"stamp": state.stamp_ns / 1e9, **dict(zip(topics.JOINT_NAMES, error, strict=True))}
            )

    def destroy_node(self) -> None:
        """Stop the server, then destroy the node."""
        self._server.stop()
        super().destroy_node()


__all__ = ["DEFAULT_PORT", "ERROR_TOPIC", "VIEW_HZ", "VIEW_TOPICS", "ViewNode"]
