"""The ``offered_qos_profiles`` text rosbag2 (Jazzy, metadata version 9) stores per topic.

rosbag2 stores the QoS profiles the publishers of a topic offered, so ``ros2 bag play`` can
offer the same. In an MCAP channel's metadata it is a YAML *string* (``YAML::Dump`` of a list);
inside the ``serialized_metadata`` YAML it is the same list as a YAML *node*. Each profile is a
map with the :data:`QOS_KEYS`: policies as strings (``keep_last``, ``reliable``; version 8 used
integers), ``depth`` an integer, durations as ``{sec, nsec}``.

No rclpy import: :func:`qos_profile_dict` reads an ``rclpy.qos.QoSProfile`` by duck typing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import yaml

from puma_msgs_py.yamlfmt import dump, safe_load

from .errors import InvalidQosError

#: Keys of one profile, in the order rosbag2 writes them.
QOS_KEYS = (
    "history",
    "depth",
    "reliability",
    "durability",
    "deadline",
    "lifespan",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
)
_DURATION_KEYS = ("deadline", "lifespan", "liveliness_lease_duration")
_POLICY_KEYS = ("history", "reliability", "durability", "liveliness")
_NS_PER_S = 1_000_000_000


def _duration(nanoseconds: int) -> dict[str, int]:
    """rclcpp's ``{sec, nsec}`` split of a duration (``ns / 1e9``, ``ns % 1e9``)."""
    return {"sec": nanoseconds // _NS_PER_S, "nsec": nanoseconds % _NS_PER_S}


def qos_profile_dict(profile: Any) -> dict[str, Any]:
    """Return the version-9 map of an ``rclpy.qos.QoSProfile`` (read by attribute, no import).

    Policies are written with their ``short_key`` (``keep_last``, ``reliable``, ...), durations
    as ``{sec, nsec}``.
    """
    return {
        "history": profile.history.short_key,
        "depth": int(profile.depth),
        "reliability": profile.reliability.short_key,
        "durability": profile.durability.short_key,
        "deadline": _duration(int(profile.deadline.nanoseconds)),
        "lifespan": _duration(int(profile.lifespan.nanoseconds)),
        "liveliness": profile.liveliness.short_key,
        "liveliness_lease_duration": _duration(int(profile.liveliness_lease_duration.nanoseconds)),
        "avoid_ros_namespace_conventions": bool(profile.avoid_ros_namespace_conventions),
    }


def _check_profile(index: int, profile: object) -> dict[str, Any]:
    if not isinstance(profile, Mapping):
        raise InvalidQosError(f"QoS profile {index} is {profile!r}, not a map of QoS policies.")
    missing = [key for key in QOS_KEYS if key not in profile]
    if missing:
        raise InvalidQosError(f"QoS profile {index} lacks {', '.join(missing)}: {profile!r}.")
    for key in _POLICY_KEYS:
        value = profile[key]
        if isinstance(value, bool) or not isinstance(value, str | int):
            raise InvalidQosError(f"QoS profile {index}: {key} is {value!r}, not a policy name.")
    for key in _DURATION_KEYS:
        value = profile[key]
        if not (isinstance(value, Mapping) and {"sec", "nsec"} <= set(value)):
            raise InvalidQosError(f"QoS profile {index}: {key} is {value!r}, not {{sec, nsec}}.")
    return {key: profile[key] for key in QOS_KEYS}


def offered_qos_yaml(profiles: Sequence[Mapping[str, Any] | Any]) -> str:
    """Return the ``offered_qos_profiles`` YAML text of a list of profiles.

    Each item is a map with the :data:`QOS_KEYS` or an ``rclpy.qos.QoSProfile``. An empty list
    gives ``""`` (what rosbag2 stores when it knows no offer).
    """
    checked = [
        _check_profile(i, p if isinstance(p, Mapping) else qos_profile_dict(p))
        for i, p in enumerate(profiles)
    ]
    return dump(checked) if checked else ""


def parse_offered_qos(text: str) -> list[dict[str, Any]]:
    """Parse an ``offered_qos_profiles`` text into a list of profile maps (``""`` gives ``[]``).

    Raises :class:`InvalidQosError` if it is not YAML, not a list, or a profile lacks a policy.
    """
    if text.strip() == "":
        return []
    try:
        value = safe_load(text)
    except yaml.YAMLError as exc:
        raise InvalidQosError(f"offered_qos_profiles is not YAML ({exc}): {text!r}.") from None
    if not isinstance(value, list):
        raise InvalidQosError(f"offered_qos_profiles is not a YAML list of profiles: {text!r}.")
    return [_check_profile(i, p) for i, p in enumerate(value)]


__all__ = ["QOS_KEYS", "offered_qos_yaml", "parse_offered_qos", "qos_profile_dict"]
