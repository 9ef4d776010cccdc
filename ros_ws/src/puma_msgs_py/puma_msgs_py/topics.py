"""Topic names, joint names, hardware-word names and the standard message type of each topic.

The contract of the node graph (see ``docs/contract.md``): standard interfaces only, no
custom IDL. Importing this module needs no ROS package; :meth:`TopicSpec.msg_class` imports
the message class when asked.

Roles (who publishes / subscribes): ``plant`` (ground truth, ``/clock``), ``board`` (the
interface card, thesis §8.2), ``dsp1`` … ``dsp3`` (one lower-level controller per joint,
200 Hz), ``upper`` (PC level: planning, setpoint download), ``recorder`` (every topic),
``operator`` (the ``puma`` CLI or a user).

Every message of the control loop carries the step it belongs to in ``header.stamp``
(= k·h, see :mod:`puma_msgs_py.codecs.stamps`).
"""

from __future__ import annotations

import importlib
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Final

from puma_msgs_py import qos
from puma_msgs_py.errors import JointError
from puma_msgs_py.qos import QosSpec

#: Joint indices of the three primary joints, as the thesis numbers them.
JOINTS: Final = (1, 2, 3)
#: Joint names in ``/joint_states``, ``/plant/motor_volts`` and the trajectories.
JOINT_NAMES: Final = ("joint1", "joint2", "joint3")

CLOCK: Final = "/clock"
#: Default rate of ``/clock`` in a lockstep run (Hz of simulated time; the plant's ``clock_hz``,
#: ``puma run --clock-hz``): every 4th step at h = 5 ms. The loop itself runs on its stamped
#: messages; ``/clock`` serves the nodes on simulated time.
CLOCK_HZ: Final = 50.0
JOINT_STATES: Final = "/joint_states"
MOTOR_VOLTS: Final = "/plant/motor_volts"
PAYLOAD: Final = "/plant/payload"
PLANT_BRAKE_RELEASE: Final = "/plant/brake_release"
BOARD_BRAKE_RELEASE: Final = "/board/brake_release"
SETPOINTS: Final = "/upper/setpoints"
GOAL: Final = "/upper/goal"
GOAL_POSE: Final = "/upper/goal_pose"
STATUS: Final = "/upper/status"
DIAGNOSTICS: Final = "/diagnostics"
ROBOT_DESCRIPTION: Final = "/robot_description"
TF: Final = "/tf"
TF_STATIC: Final = "/tf_static"
HAND_PATH: Final = "/hand_path"

#: Word names, in message order, of the board → DSP sensor message (suffixes after ``joint{j}/``).
SENSOR_WORDS: Final = ("encoder_count", "pot_adc", "index", "armed", "brake_release")
#: Word names, in message order, of the DSP → board command message.
COMMAND_WORDS: Final = ("dac_word", "arm_reset")


def check_joint(joint: int) -> int:
    """Return ``joint`` if it is 1, 2 or 3; raise :class:`JointError` otherwise."""
    try:
        index = operator.index(joint)
    except TypeError:
        index = 0
    if isinstance(joint, bool) or index not in JOINTS:
        raise JointError(f"joint {joint!r} is not one of {', '.join(map(str, JOINTS))}")
    return index


def joint_name(joint: int) -> str:
    """``joint1`` … ``joint3`` for joint index 1 … 3."""
    return JOINT_NAMES[check_joint(joint) - 1]


def joint_index(name: str) -> int:
    """1 … 3 for ``joint1`` … ``joint3``; :class:`JointError` for any other name."""
    try:
        return JOINT_NAMES.index(name) + 1
    except ValueError:
        raise JointError(f"joint name {name!r} is not one of {', '.join(JOINT_NAMES)}") from None


def sensors_topic(joint: int) -> str:
    """Board → DSP hardware words of one joint: ``/board/joint{j}/sensors``."""
    return f"/board/joint{check_joint(joint)}/sensors"


def command_topic(joint: int) -> str:
    """DSP → board hardware words of one joint: ``/board/joint{j}/command``."""
    return f"/board/joint{check_joint(joint)}/command"


def sensor_word_names(joint: int) -> tuple[str, ...]:
    """``JointState.name`` of a sensor message: ``joint{j}/encoder_count`` … (fixed order)."""
    j = check_joint(joint)
    return tuple(f"joint{j}/{word}" for word in SENSOR_WORDS)


def command_word_names(joint: int) -> tuple[str, ...]:
    """``JointState.name`` of a command message: ``joint{j}/dac_word``, ``joint{j}/arm_reset``."""
    j = check_joint(joint)
    return tuple(f"joint{j}/{word}" for word in COMMAND_WORDS)


@dataclass(frozen=True, slots=True)
class TopicSpec:
    """One topic of the graph: name, standard type, QoS and who talks on it."""

    name: str
    type_name: str  #: full ROS type, e.g. ``sensor_msgs/msg/JointState``
    qos: QosSpec  #: the profile publishers offer and subscribers request
    publishers: tuple[str, ...]
    subscribers: tuple[str, ...]
    meaning: str  #: what the fields hold, with units

    def msg_class(self) -> Any:
        """The Python message class (``sensor_msgs.msg.JointState`` …), imported on demand."""
        package, _, type_ = self.type_name.split("/")
        return getattr(importlib.import_module(f"{package}.msg"), type_)


_DSPS: Final = ("dsp1", "dsp2", "dsp3")
_JOINT_STATE: Final = "sensor_msgs/msg/JointState"


def _table() -> dict[str, TopicSpec]:
    specs = [
        TopicSpec(
            CLOCK, "rosgraph_msgs/msg/Clock", qos.CLOCK_PUBLISHER, ("plant",),
            ("upper", "recorder"),
            "clock = simulated time k·h of every n-th step k, n = 1/(clock_hz·h) (4 at the "
            "default 50 Hz; sim mode only, absent in wall mode); the "
            "board and the DSPs are event-driven in lockstep (each answers the stamped "
            "message of its step) and need no clock",
        ),
        TopicSpec(
            JOINT_STATES, _JOINT_STATE, qos.LOOP, ("plant",),
            ("board", "upper", "recorder", "operator"),
            "ground truth of step k; name joint1..3, position q (rad), velocity q̇ (rad/s), "
            "effort = motor torque referred to the joint, kt·i (N·m); stamp = k·h (the upper "
            "level starts each goal from it; the operator role: puma run's monitor, which "
            "follows the run's clock here when it injects process faults)",
        ),
        TopicSpec(
            MOTOR_VOLTS, _JOINT_STATE, qos.BUS, ("board",), ("plant", "recorder"),
            "amplifier output of step k; name joint1..3, effort = motor terminal volts (V, "
            "after ×4 gain and ±40 V saturation), position and velocity empty; stamp = k·h",
        ),
        TopicSpec(
            PAYLOAD, "std_msgs/msg/Float64", qos.LATCHED, ("operator", "upper"),
            ("plant", "recorder"),
            "data = payload point mass at the wrist centre (kg); applied from the plant's "
            "next step (schedule deterministic changes with the plant's parameters)",
        ),
        TopicSpec(
            BOARD_BRAKE_RELEASE, "std_msgs/msg/Bool", qos.LATCHED, ("upper", "operator"),
            ("board", "recorder"),
            "data = BRAKE RELEASE ENABLE line (thesis §8.2.4): true releases all brakes",
        ),
        TopicSpec(
            PLANT_BRAKE_RELEASE, "std_msgs/msg/Bool", qos.LATCHED, ("board",),
            ("plant", "recorder"),
            "data = the board's BRAKE RELEASE ENABLE output to the MFU: true = brakes off",
        ),
        TopicSpec(
            SETPOINTS, "trajectory_msgs/msg/JointTrajectory", qos.SETPOINTS, ("upper",),
            (*_DSPS, "recorder"),
            "setpoint table of one move, sampled every h; header.stamp = time of point 0; "
            "joint_names joint1..3; positions (rad), velocities (rad/s), accelerations "
            "(rad/s²); time_from_start = k·h",
        ),
        TopicSpec(
            GOAL, "trajectory_msgs/msg/JointTrajectory", qos.COMMAND, ("operator",),
            ("upper", "recorder"),
            "points of a joint-space move, 2 or 4 knots or any other number >= 2 to pass "
            "through; header.stamp = requested start (0 = at once); positions (rad) at each "
            "point's time_from_start; velocities/accelerations optional",
        ),
        TopicSpec(
            GOAL_POSE, "trajectory_msgs/msg/MultiDOFJointTrajectory", qos.COMMAND,
            ("operator",), ("upper", "recorder"),
            "Cartesian pick-and-place move; header.stamp = requested start (0 = at once); "
            "header.frame_id = configuration (lun…, empty = lun); joint_names = hand, retreat; "
            "2 points: hand pose T6 in frame 0 (m, unit quaternion) and the retreat (0, 0, -d) "
            "m to lift-off / set-down; time_from_start 0 and T s (T = 0: from the limits)",
        ),
        TopicSpec(
            STATUS, "diagnostic_msgs/msg/DiagnosticStatus", qos.STATUS, ("upper",),
            ("operator", "recorder"),
            "state of the upper level: level OK/WARN/ERROR, name 'upper', message = one "
            "sentence, values = key/value strings: state=waiting|ready|downloaded|running|done|"
            "rejected|preempted|aborted|holding|braked, goal (id of the goal it concerns, 0 = "
            "none), outcome (accepted|rejected|preempted|done|aborted when this status gives "
            "that goal's outcome, else empty), move, source, start, end (s), progress (0..1)",
        ),
        TopicSpec(
            ROBOT_DESCRIPTION, "std_msgs/msg/String", qos.LATCHED, ("plant",),
            ("operator", "recorder"),
            "data = the arm's URDF (puma_description.urdf: links base_link, link1..6, joints "
            "joint1..6; m, rad, kg), published once at start-up and latched, as "
            "robot_state_publisher does; the operator role: robot_state_publisher, RViz",
        ),
        TopicSpec(
            DIAGNOSTICS, "diagnostic_msgs/msg/DiagnosticArray", qos.DIAGNOSTICS,
            ("plant", "board", *_DSPS, "upper", "recorder", "operator"),
            ("operator", "upper", "recorder"),
            "per-node status: overruns, jitter, faults, saturation counts; the operator's "
            "cross-talk warning (another graph heard on the domain); the recorder's "
            "ready = every loop topic's publisher matched on its side (the upper level "
            "releases the brakes only then); header.stamp = now",
        ),
    ]
    for j, dsp in zip(JOINTS, _DSPS, strict=True):
        specs.append(TopicSpec(
            sensors_topic(j), _JOINT_STATE, qos.BUS, ("board",), (dsp, "recorder"),
            f"hardware words of step k (thesis §8.2); name = {', '.join(sensor_word_names(j))}; "
            "position = each word as an exact integer: 16-bit counter 0..65535, 12-bit pot "
            "ADC 0..4095, index pulse seen since last step 0/1, ARMED STATUS 0/1, brake "
            "line 0/1; stamp = k·h",
        ))
        specs.append(TopicSpec(
            command_topic(j), _JOINT_STATE, qos.BUS, (dsp,), ("board", "recorder"),
            f"DSP output for step k; name = {', '.join(command_word_names(j))}; position = "
            "12-bit DAC word −2048..2047 (signed, 0 = 0 V), ARM RESET 0/1 (the board arms on "
            "0→1); stamp = k·h of the sensor sample it answers",
        ))
    return {spec.name: spec for spec in specs}


#: Every topic of the graph: name → :class:`TopicSpec` (read-only).
TOPICS: Final[Mapping[str, TopicSpec]] = MappingProxyType(_table())

#: The topics a recording holds that no node publishes on the graph: the recorder derives them
#: from ``/joint_states``, ``/upper/setpoints`` and the URDF (``puma_bringup.derived``) and
#: writes them into the file beside what it records, for Foxglove's and RViz's 3D views.
#: name → :class:`TopicSpec` (read-only; ``msg_class`` needs ``tf2_msgs`` for the first two,
#: which is not on PyPI).
DERIVED_TOPICS: Final[Mapping[str, TopicSpec]] = MappingProxyType({spec.name: spec for spec in (
    TopicSpec(
        TF, "tf2_msgs/msg/TFMessage", qos.TF, ("recorder",), ("operator",),
        "robot_state_publisher's transforms from the measured joints of /joint_states: one "
        "geometry_msgs/TransformStamped per moving URDF joint, header.frame_id = its parent "
        "link, child_frame_id = its child link (base_link → link1 … link5 → link6), "
        "translation (m), rotation (unit quaternion); joints 1-3 as measured, the wrist joints "
        "4-6 at 0; header.stamp = the joint state's stamp, at most tf_hz (20 Hz) of it",
    ),
    TopicSpec(
        TF_STATIC, "tf2_msgs/msg/TFMessage", qos.TF_STATIC, ("recorder",), ("operator",),
        "the URDF's fixed joints' transforms, once, with the first joint state (empty for the "
        "arm's URDF, which has no fixed joint), as robot_state_publisher latches them",
    ),
    TopicSpec(
        HAND_PATH, "visualization_msgs/msg/MarkerArray", qos.LATCHED, ("recorder",),
        ("operator",),
        "two LINE_STRIP markers in the URDF's root frame (base_link), points = hand positions "
        "(origin of link6, m) 1 mm apart or more: ns 'planned' = the latest setpoint table "
        "through the kinematics, ns 'actual' = the hand's trace from the measured joints so "
        "far; republished every 1/hand_path_hz (5 Hz) of the joint states' stamps",
    ),
)})


GLOBAL_NAMES: Final = frozenset({CLOCK, TF, TF_STATIC})
"""Names that stay absolute under a namespace: ``/clock`` (rclpy's time source reads it there;
remap it, ``-r /clock:=/arm2/clock``, to give an arm in simulated time a clock of its own), and
``/tf``, ``/tf_static``, where tf2's broadcasters and listeners (robot_state_publisher, RViz,
Foxglove) have them."""


def endpoint_name(name: str) -> str:
    """The name a node creates its endpoint with: the contract's name made relative, so that
    it resolves in the node's namespace (``/upper/goal`` → ``upper/goal``, which a node in
    ``/arm2`` resolves to ``/arm2/upper/goal``); :data:`GLOBAL_NAMES` stay as they are. In the
    root namespace every name resolves to the contract's."""
    return name if name in GLOBAL_NAMES else name.lstrip("/")


def topic_spec(name: str) -> TopicSpec:
    """The :class:`TopicSpec` of ``name``; ``KeyError`` naming it if it is not in the graph."""
    try:
        return TOPICS[name]
    except KeyError:
        raise KeyError(f"topic {name!r} is not part of the PUMA 560 graph") from None


#: The roles of the arm itself: what its nodes expect when started alone, from their entry
#: points (a recorder joins when it is started; it is not waited for).
ARM_ROLES: Final = ("plant", "board", *_DSPS, "upper")
#: Every role of a full graph run (``puma run`` with recording).
GRAPH_ROLES: Final = (*ARM_ROLES, "recorder")

HOLD: Final = "/upper/hold"
BRAKE: Final = "/upper/brake"
RELEASE: Final = "/upper/release"


@dataclass(frozen=True, slots=True)
class ServiceSpec:
    """One service of the graph: name, standard type, the role that serves it, what it does."""

    name: str
    type_name: str  #: full ROS type, e.g. ``std_srvs/srv/Trigger``
    server: str
    meaning: str

    def srv_class(self) -> Any:
        """The Python service class (``std_srvs.srv.Trigger`` …), imported on demand."""
        package, _, type_ = self.type_name.split("/")
        return getattr(importlib.import_module(f"{package}.srv"), type_)


_TRIGGER: Final = "std_srvs/srv/Trigger"
#: Every service of the graph: name → :class:`ServiceSpec` (read-only). Each answers
#: ``success`` and one sentence in ``message``.
SERVICES: Final[Mapping[str, ServiceSpec]] = MappingProxyType({
    spec.name: spec for spec in (
        ServiceSpec(HOLD, _TRIGGER, "upper",
                    "stop: every joint holds where it is (a running goal is preempted)"),
        ServiceSpec(BRAKE, _TRIGGER, "upper",
                    "stop, hold and apply the brakes; goals are refused until a release"),
        ServiceSpec(RELEASE, _TRIGGER, "upper",
                    "release the brakes (clearing a tripped watchdog); the arm holds where it is"),
    )
})

#: The topics of the lockstep exchange, stamped with their step: a step the plant publishes
#: again (a reply lost on the best-effort buses) repeats each of their messages byte for byte.
STEP_TOPICS: Final = frozenset({
    CLOCK, JOINT_STATES, MOTOR_VOLTS,
    *(sensors_topic(j) for j in JOINTS), *(command_topic(j) for j in JOINTS),
})


def expected_subscriber_roles(topic: str, roles: Sequence[str]) -> tuple[str, ...]:
    """The ``roles`` present in a run that subscribe to ``topic`` (``operator`` aside).

    A node waits until each of its publishers has matched these (each a node of that name)
    before it takes part in a run, so that no message of the loop is published into the void.
    """
    return tuple(role for role in topic_spec(topic).subscribers if role in roles)


def expected_publisher_roles(topic: str, roles: Sequence[str]) -> tuple[str, ...]:
    """The ``roles`` present in a run that publish on ``topic`` (``operator`` aside).

    A best-effort reader drops the samples of a writer its own side of discovery has not
    matched yet, so a node also waits until its loop subscriptions have matched these.
    """
    return tuple(role for role in topic_spec(topic).publishers if role in roles)


__all__ = [
    "ARM_ROLES",
    "BOARD_BRAKE_RELEASE",
    "BRAKE",
    "CLOCK",
    "CLOCK_HZ",
    "COMMAND_WORDS",
    "DERIVED_TOPICS",
    "DIAGNOSTICS",
    "GLOBAL_NAMES",
    "GOAL",
    "GOAL_POSE",
    "GRAPH_ROLES",
    "HAND_PATH",
    "HOLD",
    "JOINTS",
    "JOINT_NAMES",
    "JOINT_STATES",
    "MOTOR_VOLTS",
    "PAYLOAD",
    "PLANT_BRAKE_RELEASE",
    "RELEASE",
    "ROBOT_DESCRIPTION",
    "SENSOR_WORDS",
    "SERVICES",
    "SETPOINTS",
    "STATUS",
    "STEP_TOPICS",
    "TF",
    "TF_STATIC",
    "TOPICS",
    "ServiceSpec",
    "TopicSpec",
    "check_joint",
    "command_topic",
    "command_word_names",
    "endpoint_name",
    "expected_publisher_roles",
    "expected_subscriber_roles",
    "joint_index",
    "joint_name",
    "sensor_word_names",
    "sensors_topic",
]
