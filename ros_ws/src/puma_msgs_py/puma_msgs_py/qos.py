"""QoS profiles of the node graph, and rosbag2's ``offered_qos_profiles`` text for them.

The profiles are plain frozen values (:class:`QosSpec`), so this module imports without ROS and
the recorder and offline tools write rosbag2 metadata with no rclpy. A node is handed a spec by
its caller and turns it into an ``rclpy.qos.QoSProfile`` with :meth:`QosSpec.to_rclpy`; which
topic uses which profile is in ``topics.TOPICS``.

``/clock`` is offered reliable (``CLOCK_PUBLISHER``), which rclpy's best-effort reader
(``CLOCK_SUBSCRIBER``) matches and which lets the recorder keep every tick.

:func:`offered_qos_profiles` gives Jazzy's metadata (version 9: lower-case policy strings, an
unset duration as ``RMW_DURATION_INFINITE``; version ≤ 8: the rmw enum integers);
:func:`offered_qos_profiles_yaml` gives the same list as the YAML text an MCAP channel holds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

from puma_msgs_py.errors import SpecError
from puma_msgs_py.yamlfmt import dump

#: rmw's ``RMW_DURATION_INFINITE`` as rosbag2 writes it (sec, nsec).
INFINITE_DURATION: Final = (9223372036, 854775807)
_INFINITE_NS: Final = 9223372036854775807
_NS_PER_S: Final = 1_000_000_000

#: Policy strings (rmw's ``rmw_qos_*_policy_to_str``) and their rmw enum values (metadata v8).
HISTORY_POLICIES: Final[Mapping[str, int]] = {
    "system_default": 0, "keep_last": 1, "keep_all": 2, "unknown": 3,
}
RELIABILITY_POLICIES: Final[Mapping[str, int]] = {
    "system_default": 0, "reliable": 1, "best_effort": 2, "unknown": 3, "best_available": 4,
}
DURABILITY_POLICIES: Final[Mapping[str, int]] = {
    "system_default": 0, "transient_local": 1, "volatile": 2, "unknown": 3, "best_available": 4,
}
LIVELINESS_POLICIES: Final[Mapping[str, int]] = {
    "system_default": 0, "automatic": 1, "manual_by_topic": 3, "unknown": 4, "best_available": 5,
}


def _check_policy(kind: str, value: str, allowed: Mapping[str, int]) -> None:
    if value not in allowed:
        raise SpecError(f"{kind} policy {value!r} is not one of {', '.join(allowed)}")


def _check_duration(kind: str, value: int | None) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value <= 0):
        raise SpecError(f"{kind} {value!r} is not a positive integer of nanoseconds or None")


@dataclass(frozen=True, slots=True)
class QosSpec:
    """A QoS profile as plain data (policy names as rmw writes them; durations in ns).

    ``None`` for a duration means "not set" (rmw default = infinite). ``depth`` is the
    keep-last queue length (ignored by DDS for ``keep_all``).
    """

    reliability: str
    durability: str
    depth: int
    history: str = "keep_last"
    deadline_ns: int | None = None
    lifespan_ns: int | None = None
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int | None = None
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        _check_policy("history", self.history, HISTORY_POLICIES)
        _check_policy("reliability", self.reliability, RELIABILITY_POLICIES)
        _check_policy("durability", self.durability, DURABILITY_POLICIES)
        _check_policy("liveliness", self.liveliness, LIVELINESS_POLICIES)
        if isinstance(self.depth, bool) or not isinstance(self.depth, int) or self.depth < 0:
            raise SpecError(f"depth {self.depth!r} is not a non-negative integer")
        if self.history == "keep_last" and self.depth == 0:
            raise SpecError("depth 0 with history keep_last keeps nothing; give depth >= 1")
        _check_duration("deadline", self.deadline_ns)
        _check_duration("lifespan", self.lifespan_ns)
        _check_duration("liveliness_lease_duration", self.liveliness_lease_duration_ns)

    def to_rclpy(self) -> Any:
        """Return a new ``rclpy.qos.QoSProfile`` with these policies (imports rclpy here)."""
        from rclpy.duration import Duration  # noqa: PLC0415 - keep this module ROS-free
        from rclpy.qos import (  # noqa: PLC0415
            DurabilityPolicy,
            HistoryPolicy,
            LivelinessPolicy,
            QoSProfile,
            ReliabilityPolicy,
        )

        kwargs: dict[str, Any] = {
            "history": HistoryPolicy[self.history.upper()],
            "depth": self.depth,
            "reliability": ReliabilityPolicy[self.reliability.upper()],
            "durability": DurabilityPolicy[self.durability.upper()],
            "liveliness": LivelinessPolicy[self.liveliness.upper()],
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }
        for key, ns in (
            ("deadline", self.deadline_ns),
            ("lifespan", self.lifespan_ns),
            ("liveliness_lease_duration", self.liveliness_lease_duration_ns),
        ):
            if ns is not None:
                kwargs[key] = Duration(nanoseconds=ns)
        factory: Any = QoSProfile  # rclpy is untyped
        return factory(**kwargs)

    @classmethod
    def from_rclpy(cls, profile: Any) -> QosSpec:
        """Build a spec from an ``rclpy.qos.QoSProfile`` (e.g. one reported by discovery).

        rmw defaults are resolved the way Fast DDS resolves them: a zero or infinite duration
        becomes ``None``, ``system_default`` liveliness becomes ``automatic``.
        """
        liveliness = profile.liveliness.name.lower()
        if liveliness == "system_default":
            liveliness = "automatic"

        def duration(value: Any) -> int | None:
            ns = int(value.nanoseconds)
            return None if ns in (0, _INFINITE_NS) else ns

        return cls(
            reliability=profile.reliability.name.lower(),
            durability=profile.durability.name.lower(),
            depth=int(profile.depth),
            history=profile.history.name.lower(),
            deadline_ns=duration(profile.deadline),
            lifespan_ns=duration(profile.lifespan),
            liveliness=liveliness,
            liveliness_lease_duration_ns=duration(profile.liveliness_lease_duration),
            avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
        )


#: The public ground truth (``/joint_states``): reliable, so that reliable and best-effort
#: readers alike (rviz, robot_state_publisher, ``ros2 topic echo``) match it; 10 steps deep.
LOOP: Final = QosSpec(reliability="reliable", durability="volatile", depth=10)
#: The card's buses (board ↔ DSPs, amplifier → plant): best effort. Hardware registers are
#: read and written each tick with no retransmission (a late word is stale; the card's
#: watchdog counts a missing one), and a reliable writer's acknowledgements would lengthen
#: every step. Lockstep repairs a loss itself: the plant repeats a step that got no reply
#: (see ``puma_sim.nodes.plant``), and each node answers a repeat again.
BUS: Final = QosSpec(reliability="best_effort", durability="volatile", depth=10)
#: Latest-value topics: the setpoint download (a late DSP still gets it), brake, payload, the
#: robot description (robot_state_publisher's profile for it).
LATCHED: Final = QosSpec(reliability="reliable", durability="transient_local", depth=1)
#: The setpoint table (thesis §8.3 download): reliable + transient-local, depth 1.
SETPOINTS: Final = LATCHED
#: Goals to the upper level: reliable, volatile (a restarted node does not re-run old goals);
#: 100 deep, so that a burst of goals (100 in a second) waits for the planner, none lost.
COMMAND: Final = QosSpec(reliability="reliable", durability="volatile", depth=100)
#: The upper level's status: reliable, transient-local, 100 deep. Every goal's outcome is one
#: status; a reader of depth 1 gets the latest (latched), a deeper one every outcome of a burst.
STATUS: Final = QosSpec(reliability="reliable", durability="transient_local", depth=100)
#: What the plant offers on ``/clock`` (compatible with rclpy's best-effort reader).
CLOCK_PUBLISHER: Final = QosSpec(reliability="reliable", durability="volatile", depth=10)
#: What rclpy's ``TimeSource`` requests on ``/clock`` (rclpy/time_source.py, Jazzy).
CLOCK_SUBSCRIBER: Final = QosSpec(reliability="best_effort", durability="volatile", depth=1)
#: ``/diagnostics``: rclpy's default profile (diagnostic_updater and the aggregator use it).
DIAGNOSTICS: Final = QosSpec(reliability="reliable", durability="volatile", depth=10)
#: ``/tf``: tf2_ros's ``DynamicBroadcasterQoS`` (what robot_state_publisher offers), 100 deep.
TF: Final = QosSpec(reliability="reliable", durability="volatile", depth=100)
#: ``/tf_static``: tf2_ros's ``StaticBroadcasterQoS``, latched.
TF_STATIC: Final = LATCHED


def _duration_map(ns: int | None) -> dict[str, int]:
    if ns is None:
        return {"sec": INFINITE_DURATION[0], "nsec": INFINITE_DURATION[1]}
    return {"sec": ns // _NS_PER_S, "nsec": ns % _NS_PER_S}


def _as_list(profiles: QosSpec | Sequence[QosSpec]) -> list[QosSpec]:
    items = [profiles] if isinstance(profiles, QosSpec) else list(profiles)
    for item in items:
        if not isinstance(item, QosSpec):
            raise SpecError(f"{item!r} is not a QosSpec")
    return items


def offered_qos_profiles(
    profiles: QosSpec | Sequence[QosSpec], version: int = 9
) -> list[dict[str, Any]]:
    """rosbag2's ``offered_qos_profiles`` as a list of maps (one per publisher of the topic).

    ``version`` is the bag metadata version: 9 (Jazzy) writes policy strings, 8 and earlier
    the rmw enum integers. Key order is rosbag2's.
    """
    if version < 1:
        raise SpecError(f"metadata version {version!r} is not >= 1")

    def policy(name: str, table: Mapping[str, int]) -> str | int:
        return name if version >= 9 else table[name]

    return [
        {
            "history": policy(p.history, HISTORY_POLICIES),
            "depth": p.depth,
            "reliability": policy(p.reliability, RELIABILITY_POLICIES),
            "durability": policy(p.durability, DURABILITY_POLICIES),
            "deadline": _duration_map(p.deadline_ns),
            "lifespan": _duration_map(p.lifespan_ns),
            "liveliness": policy(p.liveliness, LIVELINESS_POLICIES),
            "liveliness_lease_duration": _duration_map(p.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": p.avoid_ros_namespace_conventions,
        }
        for p in _as_list(profiles)
    ]


def offered_qos_profiles_yaml(profiles: QosSpec | Sequence[QosSpec], version: int = 9) -> str:
    """The YAML text rosbag2 stores in an MCAP channel's ``offered_qos_profiles`` metadata.

    Laid out as yaml-cpp's ``YAML::Dump`` writes it (block sequence of maps, two-space
    indents, no trailing newline); ``yaml.safe_load`` of the text equals
    :func:`offered_qos_profiles`. An empty list is ``[]``.
    """
    return dump(offered_qos_profiles(profiles, version))


__all__ = [
    "BUS",
    "CLOCK_PUBLISHER",
    "CLOCK_SUBSCRIBER",
    "COMMAND",
    "DIAGNOSTICS",
    "DURABILITY_POLICIES",
    "HISTORY_POLICIES",
    "INFINITE_DURATION",
    "LATCHED",
    "LIVELINESS_POLICIES",
    "LOOP",
    "RELIABILITY_POLICIES",
    "SETPOINTS",
    "STATUS",
    "TF",
    "TF_STATIC",
    "QosSpec",
    "offered_qos_profiles",
    "offered_qos_profiles_yaml",
]
