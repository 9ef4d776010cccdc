"""The link frames of a URDF: its kinematic tree and each joint's transform, as
robot_state_publisher computes them (no rclpy).

:meth:`KinematicTree.from_urdf` reads the ``<joint>`` elements of a URDF text (the arm's:
:func:`puma_description.urdf.puma560_urdf`). A joint moves its child link relative to its
parent link by

    parent_T_child(q) = Trans(xyz) Rot(z, yaw) Rot(y, pitch) Rot(x, roll) · M(q),

with the joint's ``<origin xyz rpy>`` (URDF's fixed-axis roll, pitch, yaw) and its motion
M(q) along the unit ``<axis>``: Rot(axis, q) for a ``revolute`` or ``continuous`` joint (rad),
Trans(axis·q) for a ``prismatic`` one (m), the identity for a ``fixed`` one. A link's pose in
the root link is the product of these from the root down.

robot_state_publisher publishes one ``geometry_msgs/TransformStamped`` per joint, frame_id the
parent link and child_frame_id the child link: the moving joints on ``/tf`` from each
``/joint_states`` (:meth:`KinematicTree.transforms`, joints in name order, as its
``std::map`` holds them), the fixed ones once on ``/tf_static``
(:meth:`KinematicTree.static_transforms`). A moving joint missing from the given positions is
at 0 here (robot_state_publisher leaves its frame out; the arm's ``/joint_states`` names the
primary joints only, and the wrist is held at 0). Rotations are unit quaternions (x, y, z, w).

A URDF with another joint type (``floating``, ``planar``), a joint without parent or child, a
link that is the child of two joints, or other than one root link raises :class:`UrdfError`
naming it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

MOVING_TYPES = frozenset({"revolute", "continuous", "prismatic"})
JOINT_TYPES = MOVING_TYPES | {"fixed"}


class UrdfError(ValueError):
    """A URDF text this module cannot read as a tree of joints; the message names the fault."""


@dataclass(frozen=True)
class Joint:
    """One ``<joint>`` of a URDF: the links it joins, its origin (4×4, m) and unit axis."""

    name: str
    type: str
    parent: str
    child: str
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]

    def motion(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """``parent_T_child`` for each of the positions ``q`` (n,): (n, 4, 4)."""
        n = q.shape[0]
        motion = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        if self.type == "prismatic":
            motion[:, :3, 3] = q[:, None] * self.axis
        elif self.type != "fixed":  # Rodrigues: R = E + sin q K + (1 - cos q) K²
            x, y, z = self.axis
            k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
            motion[:, :3, :3] += (np.sin(q)[:, None, None] * k
                                  + (1.0 - np.cos(q))[:, None, None] * (k @ k))
        result: NDArray[np.float64] = self.origin @ motion
        return result


@dataclass(frozen=True)
class Transform:
    """One transform as a ``geometry_msgs/TransformStamped`` carries it: ``parent_T_child``
    with translation (m) and rotation, a unit quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """URDF's ``rpy``: Rot(z, yaw) Rot(y, pitch) Rot(x, roll) (3×3)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def quaternion(rotation: ArrayLike) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix (3×3), from its largest of
    w², x², y², z² (Shepperd's method, accurate for any angle)."""
    r = np.asarray(rotation, dtype=np.float64)
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > max(r[0, 0], r[1, 1], r[2, 2]):
        s = 2.0 * math.sqrt(1.0 + trace)  # s = 4w
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
    elif r[0, 0] >= r[1, 1] and r[0, 0] >= r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])  # s = 4x
        q = (s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    elif r[1, 1] >= r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])  # s = 4y
        q = ((r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])  # s = 4z
        q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s)
    norm = math.sqrt(sum(v * v for v in q))
    x, y, z, w = (float(v / norm) for v in q)
    return x, y, z, w


def _numbers(element: ET.Element | None, key: str, default: str, where: str) -> list[float]:
    text = default if element is None else element.get(key, default)
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise UrdfError(f"{where}: {key}={text!r} is not three finite numbers")
    return values


def _joint(element: ET.Element) -> Joint:
    name = element.get("name", "")
    kind = element.get("type", "")
    where = f"URDF joint {name!r}"
    if kind not in JOINT_TYPES:
        raise UrdfError(f"{where} is of type {kind!r}, not one of {', '.join(sorted(JOINT_TYPES))}")
    parent, child = element.find("parent"), element.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise UrdfError(f"{where} lacks a <parent link> or a <child link>")
    origin_element = element.find("origin")
    origin = np.eye(4)
    origin[:3, 3] = _numbers(origin_element, "xyz", "0 0 0", where)
    origin[:3, :3] = rpy_matrix(*_numbers(origin_element, "rpy", "0 0 0", where))
    axis = np.array(_numbers(element.find("axis"), "xyz", "1 0 0", where))
    length = float(np.linalg.norm(axis))
    if kind in MOVING_TYPES and length == 0.0:
        raise UrdfError(f"{where} has a zero axis")
    return Joint(name, kind, str(parent.get("link")), str(child.get("link")), origin,
                 axis / length if length else axis)


@dataclass(frozen=True)
class KinematicTree:
    """The joints of a URDF, parents before children, and its root link."""

    root: str
    joints: tuple[Joint, ...]

    @classmethod
    def from_urdf(cls, text: str) -> KinematicTree:
        """Read the joints of the URDF ``text``; :class:`UrdfError` naming what is wrong."""
        try:
            robot = ET.fromstring(text)
        except ET.ParseError as error:
            raise UrdfError(f"the URDF is not XML: {error}") from None
        joints = [_joint(element) for element in robot.findall("joint")]
        links = [link.get("name", "") for link in robot.findall("link")]
        by_child: dict[str, Joint] = {}
        for joint in joints:
            if joint.child in by_child:
                raise UrdfError(f"URDF link {joint.child!r} is the child of joints "
                                f"{by_child[joint.child].name!r} and {joint.name!r}")
            by_child[joint.child] = joint
        roots = [link for link in links if link not in by_child]
        if len(roots) != 1:
            raise UrdfError(f"the URDF has {len(roots)} root links ({', '.join(roots)}), not one")
        ordered: list[Joint] = []
        frontier = [roots[0]]
        while frontier:  # breadth first from the root: parents before children
            parent = frontier.pop(0)
            for joint in joints:
                if joint.parent == parent:
                    ordered.append(joint)
                    frontier.append(joint.child)
        unreached = [joint.name for joint in joints if joint not in ordered]
        if unreached:
            raise UrdfError(f"URDF joints {', '.join(unreached)} are not below the root link "
                            f"{roots[0]!r}")
        return cls(roots[0], tuple(ordered))

    @property
    def moving_joints(self) -> tuple[str, ...]:
        """The names of the joints that move, in name order (robot_state_publisher's)."""
        return tuple(sorted(j.name for j in self.joints if j.type in MOVING_TYPES))

    @property
    def links(self) -> tuple[str, ...]:
        """Every link: the root, then each joint's child in tree order."""
        return (self.root, *(joint.child for joint in self.joints))

    @property
    def tip(self) -> str:
        """The one link without a child (the hand of a serial arm); :class:`UrdfError` for a
        tree with several."""
        parents = {joint.parent for joint in self.joints}
        tips = [link for link in self.links if link not in parents]
        if len(tips) != 1:
            raise UrdfError(f"the URDF has {len(tips)} tip links ({', '.join(tips)}), not one")
        return tips[0]

    def _positions(self, positions: Mapping[str, ArrayLike]) -> tuple[dict[str, NDArray[
            np.float64]], int]:
        """Each moving joint's positions as a 1-D array (0 for one not given), and their count."""
        given = {name: np.atleast_1d(np.asarray(v, dtype=np.float64))
                 for name, v in positions.items()}
        sizes = {v.shape for v in given.values()}
        if len(sizes) > 1 or any(len(s) != 1 for s in sizes):
            raise UrdfError(f"joint positions of different shapes: {sorted(sizes)}")
        n = next(iter(sizes))[0] if sizes else 1
        return {j.name: given.get(j.name, np.zeros(n)) for j in self.joints}, n

    def poses(self, positions: Mapping[str, ArrayLike]) -> dict[str, NDArray[np.float64]]:
        """Each link's pose in the root link, (n, 4, 4) m, for n samples of the joint
        positions (``{joint name: (n,) values}``, rad or m; a moving joint not given: 0)."""
        q, n = self._positions(positions)
        out = {self.root: np.broadcast_to(np.eye(4), (n, 4, 4)).copy()}
        for joint in self.joints:
            out[joint.child] = out[joint.parent] @ joint.motion(q[joint.name])
        return out

    def transforms(self, positions: Mapping[str, float]) -> list[Transform]:
        """The moving joints' ``parent_T_child`` at one sample ``positions`` (a moving joint
        not given: 0), in joint-name order: one ``/tf`` message."""
        q, _ = self._positions(positions)
        by_name = {joint.name: joint for joint in self.joints}
        return [_transform(by_name[name], by_name[name].motion(q[name])[0])
                for name in self.moving_joints]

    def static_transforms(self) -> list[Transform]:
        """The fixed joints' ``parent_T_child`` in joint-name order: the ``/tf_static``
        message (empty for a URDF without fixed joints)."""
        fixed = sorted((j for j in self.joints if j.type == "fixed"), key=lambda j: j.name)
        return [_transform(joint, joint.origin) for joint in fixed]


def _transform(joint: Joint, matrix: NDArray[np.float64]) -> Transform:
    x, y, z = (float(v) for v in matrix[:3, 3])
    return Transform(joint.parent, joint.child, (x, y, z), quaternion(matrix[:3, :3]))


__all__ = [
    "JOINT_TYPES",
    "MOVING_TYPES",
    "Joint",
    "KinematicTree",
    "Transform",
    "UrdfError",
    "quaternion",
    "rpy_matrix",
]
