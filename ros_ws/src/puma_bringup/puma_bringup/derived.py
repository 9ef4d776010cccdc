"""The channels a recording derives from the messages it records: ``/tf``, ``/tf_static`` and
``/hand_path`` (:data:`puma_msgs_py.topics.DERIVED_TOPICS`), so that Foxglove's 3D panel (or
RViz) shows the arm moving from the file alone. Plain Python, no rclpy.

**Where they are made: in the recorder.** ``tf2_msgs`` has no wheel on PyPI, and rclpy cannot
create a publisher for a type it cannot import, so no node of the graph can publish ``/tf``.
The recorder already receives every ``/joint_states`` and ``/upper/setpoints`` message as CDR
bytes, at the log time it writes them with; :class:`DerivedChannels` turns each into the
derived messages, which the recorder writes beside it at the same log time. The file is then
complete however the run ends (a killed recorder's writer finishes it with what it had), and
the derived messages are interleaved with what they come from in log time, which a reader, a
replay and Foxglove's seek need. A pass over the finished file at close would need a second
file and a rename, and would leave a killed run's recording without transforms. On a full
ROS install, robot_state_publisher (fed the same URDF) publishes the same ``/tf`` on the
graph.

**/tf** follows robot_state_publisher (Jazzy): one ``TransformStamped`` per moving joint of
the URDF, ``header.frame_id`` its parent link, ``child_frame_id`` its child link, stamped with
the joint state's ``header.stamp``, joints in name order; a state is turned into transforms when
its stamp is at least 1/``tf_hz`` past the last one that was (its ``publish_frequency``, 20 Hz;
a stamp earlier than that one, a replay starting again, starts over). Joints 1-3 are the
measured ones of ``/joint_states``; the wrist joints 4-6, which the arm does not model, are at 0
(robot_state_publisher would leave their links out, a joint_state_publisher would give them 0).
**/tf_static**: the fixed joints' transforms, once, with the first joint state (empty for the
arm's URDF, which has no fixed joint: robot_state_publisher latches an empty message then too).

**/hand_path**: a ``MarkerArray`` of two ``LINE_STRIP`` markers in the URDF's root frame,
through the hand positions (origin of the URDF's tip link, ``link6`` = the arm matrix T's p):
ns ``planned`` from the latest ``/upper/setpoints`` table, every point through the URDF's
kinematics, and ns ``actual``, the hand's trace from the measured joints of each state made
into transforms (plus the latest). Points closer than ``resolution_m`` (1 mm) to the previous
one kept are left out (a table's or a trace's last point is kept), so a strip's size follows
the path's length, not the run's. The whole array is republished every 1/``hand_path_hz``
(5 Hz) of the states' stamps, so the latest message alone (all Foxglove shows after a seek)
draws both paths. The messages are rosbags' classes serialised to CDR
(:func:`puma_bag.serialize`); the schemas are rosbag2's definitions of the types
(:func:`puma_bag.message_definition`, with the bundled ``tf2_msgs`` one).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from puma_bag import MessageDefinition, message_definition, serialize
from puma_bag.serialization import typestore
from puma_description.frames import KinematicTree, Transform
from puma_msgs_py import topics
from puma_msgs_py.codecs.stamps import NS_PER_S
from puma_msgs_py.codecs.trajectory_cdr import trajectory_fields_from_cdr
from puma_msgs_py.codecs.wire import JointStateCodec
from puma_msgs_py.errors import MessageLayoutError, TrajectoryError
from puma_msgs_py.qos import offered_qos_profiles_yaml

TF_HZ: Final = 20.0
"""Default /tf rate (Hz of the states' stamps): robot_state_publisher's ``publish_frequency``."""
HAND_PATH_HZ: Final = 5.0
"""Default /hand_path rate (Hz of the states' stamps)."""
RESOLUTION_M: Final = 1e-3
"""Default spacing (m) below which a hand path point is left out."""
LINE_WIDTH_M: Final = 0.005
PLANNED: Final = "planned"
ACTUAL: Final = "actual"
COLOURS: Final = {PLANNED: (0.2, 0.5, 1.0, 1.0), ACTUAL: (1.0, 0.45, 0.0, 1.0)}  # RGBA
LINE_STRIP: Final = 4  # visualization_msgs/Marker
ADD: Final = 0
_TF: Final = "tf2_msgs/msg/TFMessage"
_MARKERS: Final = "visualization_msgs/msg/MarkerArray"
_STATE_CODEC: Final = JointStateCodec(topics.JOINT_NAMES, (3, 3, 3))


@dataclass(frozen=True)
class Channel:
    """One derived channel: the contract's topic name, its type, offered QoS and schema."""

    name: str
    type_name: str
    qos_yaml: str
    definition: MessageDefinition


def channels() -> list[Channel]:
    """The derived channels to register, in :data:`~puma_msgs_py.topics.DERIVED_TOPICS` order."""
    return [
        Channel(spec.name, spec.type_name, offered_qos_profiles_yaml(spec.qos),
                message_definition(spec.type_name))
        for spec in topics.DERIVED_TOPICS.values()
    ]


_THIN_WINDOW = 64
"""Points searched at once for the next one to keep (a path moves little per 5-ms sample)."""


def thin(points: NDArray[np.float64], resolution_m: float) -> NDArray[np.float64]:
    """``points`` (n, 3) without those closer than ``resolution_m`` to the previous one kept;
    the first and the last are kept (the last unless it equals the one kept before it).

    Each next point to keep is searched for in windows of :data:`_THIN_WINDOW` points at once
    (one numpy call each), so a 10-minute table (120 001 points) takes milliseconds, not a
    Python call per point."""
    n = len(points)
    if n == 0:
        return points
    kept = [0]
    start = 1
    while start < n:
        window = points[start:start + _THIN_WINDOW]
        far = np.linalg.norm(window - points[kept[-1]], axis=1) >= resolution_m
        if far.any():
            kept.append(start + int(np.argmax(far)))
            start = kept[-1] + 1
        else:
            start += len(window)
    if kept[-1] != n - 1 and math.dist(points[-1], points[kept[-1]]) > 0.0:
        kept.append(n - 1)
    return points[kept]


def _period_ns(hz: float, name: str) -> int:
    if not (math.isfinite(hz) and hz > 0.0):
        raise ValueError(f"{name} = {hz!r} Hz must be a positive number")
    return round(NS_PER_S / hz)


class DerivedChannels:
    """Derives ``/tf``, ``/tf_static`` and ``/hand_path`` from ``/joint_states`` and
    ``/upper/setpoints`` (module docstring) for the URDF ``urdf``.

    :meth:`joint_state` takes a state's CDR bytes and returns the derived messages to write at
    its log time; :meth:`setpoints` takes a setpoint table's. Bytes that are not such a message
    raise a :class:`~puma_msgs_py.errors.MessageLayoutError` naming the fault, and change
    nothing.
    """

    def __init__(
        self,
        urdf: str,
        *,
        tf_hz: float = TF_HZ,
        hand_path_hz: float = HAND_PATH_HZ,
        resolution_m: float = RESOLUTION_M,
    ) -> None:
        self.tree = KinematicTree.from_urdf(urdf)
        self.hand = self.tree.tip
        self._tf_ns = _period_ns(tf_hz, "tf_hz")
        self._path_ns = _period_ns(hand_path_hz, "hand_path_hz")
        if not (math.isfinite(resolution_m) and resolution_m >= 0.0):
            raise ValueError(f"resolution_m = {resolution_m!r} m must be a number >= 0")
        self._resolution = resolution_m
        self._types = typestore().types
        self._static_sent = False
        self._last_tf: int | None = None  # stamp of the last state made into transforms
        self._last_path: int | None = None  # stamp of the last /hand_path
        self.planned = np.zeros((0, 3))  #: the planned hand path (n, 3), m, thinned
        self._trace: list[NDArray[np.float64]] = []  # the kept trace points
        self._hand = np.zeros((0, 3))  # the latest hand position, if any

    # -- inputs -------------------------------------------------------------------------------

    def joint_state(self, data: bytes | memoryview) -> list[tuple[str, bytes]]:
        """The derived messages (contract topic, CDR bytes) of one ``/joint_states`` message,
        in the order to write them: ``/tf_static`` once, ``/tf`` and ``/hand_path`` when due."""
        state = _STATE_CODEC.decode(data)
        if len(state.position) != len(state.names):
            raise MessageLayoutError(
                f"JointState has {len(state.names)} names and {len(state.position)} positions")
        stamp = state.stamp_ns
        out: list[tuple[str, bytes]] = []
        if not self._static_sent:
            self._static_sent = True
            out.append((topics.TF_STATIC, self._tf_message(self.tree.static_transforms(), stamp)))
        if self._last_tf is not None and stamp < self._last_tf:
            self._last_tf = self._last_path = None  # time went back: start over
        if self._last_tf is not None and stamp < self._last_tf + self._tf_ns:
            return out
        self._last_tf = stamp
        positions = dict(zip(state.names, state.position, strict=True))
        out.append((topics.TF, self._tf_message(self.tree.transforms(positions), stamp)))
        self._add_to_trace(self.tree.poses(positions)[self.hand][0, :3, 3])
        if self._last_path is None or stamp >= self._last_path + self._path_ns:
            markers = self._marker_array(stamp)
            if markers is not None:
                self._last_path = stamp
                out.append((topics.HAND_PATH, markers))
        return out

    def setpoints(self, data: bytes | memoryview) -> None:
        """Take a ``/upper/setpoints`` table: its hand path becomes the planned one."""
        table = trajectory_fields_from_cdr(data)
        positions = table.points[0]
        m = len(table.joint_names)
        n = len(positions.lengths)
        if n and np.any(positions.lengths != m):
            raise TrajectoryError(
                f"JointTrajectory has {m} joint names and points with "
                f"{sorted(set(positions.lengths.tolist()))} positions")
        columns = positions.flat.reshape(n, m)
        poses = self.tree.poses(
            {name: columns[:, i] for i, name in enumerate(table.joint_names)} if n else {})
        self.planned = thin(poses[self.hand][:n, :3, 3], self._resolution)

    @property
    def trace(self) -> NDArray[np.float64]:
        """The actual hand path so far (n, 3), m: the kept points and the latest position."""
        points = [*self._trace]
        if len(self._hand) and (not points or math.dist(points[-1], self._hand) > 0.0):
            points.append(self._hand)
        return np.array(points).reshape(-1, 3)

    # -- the messages -------------------------------------------------------------------------

    def _add_to_trace(self, hand: NDArray[np.float64]) -> None:
        self._hand = hand
        if not self._trace or math.dist(self._trace[-1], hand) >= self._resolution:
            self._trace.append(hand)

    def _header(self, stamp_ns: int, frame_id: str) -> Any:
        sec, nanosec = divmod(stamp_ns, NS_PER_S)
        t = self._types
        return t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame_id)

    def _tf_message(self, transforms: Sequence[Transform], stamp_ns: int) -> bytes:
        t = self._types
        stamped = [
            t["geometry_msgs/msg/TransformStamped"](
                header=self._header(stamp_ns, tf.parent),
                child_frame_id=tf.child,
                transform=t["geometry_msgs/msg/Transform"](
                    translation=t["geometry_msgs/msg/Vector3"](*tf.translation),
                    rotation=t["geometry_msgs/msg/Quaternion"](*tf.rotation),
                ),
            )
            for tf in transforms
        ]
        return serialize(t[_TF](transforms=stamped), _TF)

    def _marker(self, ns: str, points: NDArray[np.float64], stamp_ns: int) -> Any:
        t = self._types
        point = t["geometry_msgs/msg/Point"]
        empty = np.zeros(0, dtype=np.uint8)
        return t["visualization_msgs/msg/Marker"](
            header=self._header(stamp_ns, self.tree.root), ns=ns, id=0, type=LINE_STRIP,
            action=ADD,
            pose=t["geometry_msgs/msg/Pose"](
                position=point(0.0, 0.0, 0.0),
                orientation=t["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0)),
            scale=t["geometry_msgs/msg/Vector3"](LINE_WIDTH_M, 0.0, 0.0),
            color=t["std_msgs/msg/ColorRGBA"](*COLOURS[ns]),
            lifetime=t["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
            frame_locked=False,
            points=[point(float(x), float(y), float(z)) for x, y, z in points],
            colors=[], texture_resource="",
            texture=t["sensor_msgs/msg/CompressedImage"](
                header=self._header(0, ""), format="", data=empty),
            uv_coordinates=[], text="", mesh_resource="",
            mesh_file=t["visualization_msgs/msg/MeshFile"](filename="", data=empty),
            mesh_use_embedded_materials=False,
        )

    def _marker_array(self, stamp_ns: int) -> bytes | None:
        """The /hand_path message: each path of two points or more; None if neither has."""
        markers = [self._marker(ns, points, stamp_ns)
                   for ns, points in ((PLANNED, self.planned), (ACTUAL, self.trace))
                   if len(points) >= 2]
        if not markers:
            return None
        return serialize(self._types[_MARKERS](markers=markers), _MARKERS)


__all__ = [
    "ACTUAL",
    "HAND_PATH_HZ",
    "PLANNED",
    "RESOLUTION_M",
    "TF_HZ",
    "Channel",
    "DerivedChannels",
    "channels",
    "thin",
]
