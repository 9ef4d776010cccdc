"""The PUMA 560 as a URDF, generated from the description's data files (no rclpy).

:func:`puma560_urdf` writes links ``base_link``, ``link1`` … ``link6`` and revolute joints
``joint1`` … ``joint6`` (``/joint_states`` names the primary joints ``joint1..3``) from the DH
table and joint ranges of thesis Fig. 3.1 (``data/puma560_kinematics.yaml``) and the link data
of Tables 2.1/2.2 (``data/puma560.yaml``). SI units: metres, radians, kilograms, N·m.

**Frames.** A URDF joint turns its child link about an axis through the child's origin, so
``link{i}``'s frame sits on joint i's axis (its z axis): Lee's frame i-1 moved d_i along
z_{i-1} and turned by q_i. Joint i's origin in its parent is the part of eq. 3.2's chain
between the two axes,

    origin_i = Trans(x, a_{i-1}) Rot(x, alpha_{i-1}) Trans(z, d_i)      (a_0 = alpha_0 = 0),

and Lee's frame i is ``link{i}`` · Trans(x, a_i) Rot(x, alpha_i). The PUMA has a_6 = 0 and
alpha_6 = 0, so ``link6`` *is* Lee's frame 6, the hand: its pose is the arm matrix T of
eqs. 3.1-3.10 (``puma_upper.kinematics.forward``).

**Limits.** ``lower``/``upper``: Fig. 3.1's ranges. ``effort``/``velocity`` of joints 1-3: the
drive at the ±40 V rails (§4.3.4) with the motor data of ``puma560.yaml`` (eq. 2.21-2.24): the
stall torque kt·V/R (N·m) and the steady speed kt·V/(R·H + ke·N·kt) (rad/s, = b·V/a2 of eq.
2.33). The thesis models no wrist drives: joints 4-6 carry 0 for both, which MoveIt (velocity)
and gazebo_ros_control read as "no limit"; leaving them out is no option, as urdfdom
(robot_state_publisher, RViz) refuses a revolute joint whose ``<limit>`` lacks either one.

**Inertials.** Links 1-3 carry Bejczy's mass, centre of mass c and radii of gyration k about
the axes of his frame i through its origin, with no products of inertia (the plant's model,
:mod:`puma_description.dynamics`). The tensor about the centre of mass is the parallel-axis
shift

    I_c = m·diag(kxx², kyy², kzz²) − m·(|c|²·E − c·cᵀ).

Bejczy's frames are not Lee's: his closed forms hold in the frames of the DH rows
(0, 0, alpha_1), (0, a2, alpha_2), (d3, a3, alpha_3) with the lengths of ``puma560.yaml``
(d3 = 150.5 mm, a3 = 19.1 mm against the table's d2 = 149.09 mm, a3 = −20.32 mm), as an
independent Lagrangian confirms (``tests/lagrangian.py``). They share the joint axes and Lee's
twists, so each is a fixed offset from ``link{i}``:

    link1 → frame 1: Rot(x, alpha_1)
    link2 → frame 2: Trans(x, a2) Trans(z, −d2)
    link3 → frame 3: Trans(x, a3) Trans(z, d3 − d2) Rot(x, alpha_3)

(d2 of the DH table), and the URDF's links 1-3 carry the plant's D(q) and G(q) (tested to
1e-9 through an independent URDF parser).
Link 2's data is not physically realisable (∫z²dm/m = 0.0219 m² < z2² = 0.0415 m²): its
tensor about the centre of mass has negative principal moments. It is written as the data
give it and the plant uses it (D + Ia stays positive definite), with an XML comment naming the
principal moments; a simulator that checks realisability refuses it. The thesis gives no
inertial data for links 4-6: they have no ``<inertial>``.

**Geometry** (visual = collision), from the table's lengths: on each link a cylinder on its
joint's axis (radius r = a2/10, length 2r) and cylinders of radius r/2 along a_i (the common
normal to the next axis) and d_{i+1} (along the next axis, up to the next link's origin).
``base_link`` (Lee's frame 0, at the shoulder) has none: the pedestal is not in the data.

A table of another structure than the PUMA's raises :class:`KinematicsDataError`, link data
whose upper arm is not the table's a2 a :class:`ParameterError`, each naming the value.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from puma_description.kinematics import DHLink, KinematicModel, PumaGeometry, default_model
from puma_description.parameters import JOINTS, ParameterError, PlantParameters, load_parameters

ROBOT_NAME = "puma560"
BASE_LINK = "base_link"
_A2_TOLERANCE = 1e-9  # m: how far the link data's upper arm a2 may be from the DH table's


def _link_name(i: int) -> str:
    """``link1`` … ``link6``: the body joint i moves (0: ``base_link``)."""
    return f"link{i}" if i else BASE_LINK


def _text(value: float) -> str:
    """A number as the shortest text that reads back to the same float (no ``-0.0``)."""
    return repr(float(value) + 0.0)


def _vector(values: Iterable[float]) -> str:
    return " ".join(_text(v) for v in values)


def _add_origin(parent: ET.Element, xyz: Iterable[float], rpy: Iterable[float]) -> None:
    ET.SubElement(parent, "origin", xyz=_vector(xyz), rpy=_vector(rpy))


def _rot_x(link: DHLink) -> NDArray[np.float64]:
    """Rot(x, alpha) of a DH row, with its exact cosine and sine."""
    c, s = link.cos_alpha, link.sin_alpha
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


# -- kinematics ---------------------------------------------------------------------------


def _joint_origin(
    previous: DHLink | None, link: DHLink
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """xyz, rpy of Trans(x, a_{i-1}) Rot(x, alpha_{i-1}) Trans(z, d_i) (joint 1: Trans(z, d_1))."""
    if previous is None:
        return (0.0, 0.0, link.d), (0.0, 0.0, 0.0)
    xyz = (previous.a, -previous.sin_alpha * link.d, previous.cos_alpha * link.d)
    return xyz, (previous.alpha, 0.0, 0.0)


def _drive_limits(params: PlantParameters) -> list[tuple[float, float]]:
    """(effort N·m, velocity rad/s) of joints 1-3 at the voltage rails V: kt·V/R at stall, and
    the steady speed with no load (V = R·i + ke·N·ω, kt·i = H·ω): kt·V/(R·H + ke·N·kt)."""
    m, volts = params.motors, params.voltage_limit
    return [
        (
            m.torque_constant[j] * volts / m.resistance[j],
            m.torque_constant[j] * volts / (
                m.resistance[j] * m.friction[j]
                + m.emf_constant[j] * m.gear_ratio[j] * m.torque_constant[j]
            ),
        )
        for j in range(JOINTS)
    ]


# -- inertials ----------------------------------------------------------------------------


Inertial = tuple[float, NDArray[np.float64], NDArray[np.float64]]
"""Mass (kg), centre of mass (m) and the tensor about it (kg·m²), in a link's URDF frame."""


def _link_inertials(
    links: tuple[DHLink, ...], geometry: PumaGeometry, params: PlantParameters
) -> list[Inertial]:
    """Links 1-3: Bejczy's data moved from his frame i onto ``link{i}`` (module docstring)."""
    data, a2, d2 = params.links, geometry.a2, geometry.d2
    if not math.isclose(data.a2, a2, rel_tol=0.0, abs_tol=_A2_TOLERANCE):
        raise ParameterError(
            f"links.a2 = {data.a2} m is not the DH table's a2 = {a2} m: links 2 and 3 "
            "would not sit on their joints"
        )
    frames = [  # rotation and origin of Bejczy's frame i in link{i}
        (_rot_x(links[0]), np.zeros(3)),
        (np.eye(3), np.array([a2, 0.0, -d2])),
        (_rot_x(links[2]), np.array([data.a3, 0.0, data.d3 - d2])),
    ]
    inertials = []
    for (rotation, origin), mass, com, gyration_sq in zip(
        frames, data.mass, data.com, data.gyration_sq, strict=True
    ):
        tensor = _centroidal_inertia(mass, com, gyration_sq)
        centre = origin + rotation @ np.asarray(com)
        inertials.append((mass, centre, rotation @ tensor @ rotation.T))
    return inertials


def _centroidal_inertia(
    mass: float, com: Sequence[float], gyration_sq: Sequence[float]
) -> NDArray[np.float64]:
    """Inertia tensor (kg·m²) about the centre of mass ``com`` (m), in the axes of the frame
    whose origin the radii of gyration squared ``gyration_sq`` (m²) refer to, with no products
    of inertia there: I_c = m·diag(k²) − m·(|c|²·E − c·cᵀ) (parallel-axis theorem)."""
    c = np.asarray(com, dtype=np.float64)
    about_origin = mass * np.diag(np.asarray(gyration_sq, dtype=np.float64))
    result: NDArray[np.float64] = about_origin - mass * (c @ c * np.eye(3) - np.outer(c, c))
    return result


def _principal_moments(tensor: NDArray[np.float64]) -> NDArray[np.float64]:
    """The principal moments of an inertia tensor (kg·m²), smallest first."""
    return np.asarray(np.linalg.eigvalsh(tensor), dtype=np.float64)


def _is_realisable(tensor: NDArray[np.float64]) -> bool:
    """True when some mass distribution has this tensor about its centre of mass: no principal
    moment is negative or greater than the other two together."""
    smallest, middle, largest = _principal_moments(tensor)
    return bool(smallest >= 0.0 and largest <= smallest + middle)


def _add_inertial(element: ET.Element, mass: float, com: NDArray[np.float64],
                  tensor: NDArray[np.float64]) -> None:
    inertial = ET.SubElement(element, "inertial")
    if not _is_realisable(tensor):
        moments = ", ".join(f"{v:.4g}" for v in _principal_moments(tensor))
        inertial.append(ET.Comment(
            f" not physically realisable: principal moments {moments} kg m^2 about the centre "
            "of mass. The link data as given (Bejczy, thesis Table 2.1), as the plant uses it. "
        ))
    _add_origin(inertial, com, (0.0, 0.0, 0.0))
    ET.SubElement(inertial, "mass", value=_text(mass))
    ET.SubElement(inertial, "inertia", attrib={
        f"i{'xyz'[r]}{'xyz'[c]}": _text(tensor[r, c])
        for r, c in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
    })


# -- geometry -----------------------------------------------------------------------------


def _add_cylinder(
    element: ET.Element, radius: float, length: float,
    xyz: Sequence[float], rpy: Sequence[float],
) -> None:
    for kind in ("visual", "collision"):
        shape = ET.SubElement(element, kind)
        _add_origin(shape, xyz, rpy)
        geometry = ET.SubElement(shape, "geometry")
        ET.SubElement(geometry, "cylinder", radius=_text(radius), length=_text(length))


def _add_shapes(element: ET.Element, link: DHLink, next_d: float, radius: float) -> None:
    """The joint's housing, then the cylinders along a_i and d_{i+1} (module docstring)."""
    _add_cylinder(element, radius, 2.0 * radius, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    if link.a:
        _add_cylinder(element, radius / 2.0, abs(link.a), (link.a / 2.0, 0.0, 0.0),
                      (0.0, math.pi / 2.0, 0.0))
    if next_d:
        middle = (link.a, -link.sin_alpha * next_d / 2.0, link.cos_alpha * next_d / 2.0)
        _add_cylinder(element, radius / 2.0, abs(next_d), middle, (link.alpha, 0.0, 0.0))


# -- the document -------------------------------------------------------------------------


def puma560_urdf(
    *, model: KinematicModel | None = None, params: PlantParameters | None = None
) -> str:
    """The URDF of the PUMA 560 (module docstring) as XML text.

    ``model``, ``params``: the kinematic model and the link data (default: the package's data
    files). Raises :class:`KinematicsDataError` for a table of another structure than the
    PUMA's and :class:`ParameterError` when the link data's a2 is not the table's.
    """
    model = model or default_model()
    params = params or load_parameters()
    geometry = model.geometry  # refuses a table of another structure, naming the entry
    links = model.links
    limits = [*_drive_limits(params), *[(0.0, 0.0)] * (len(links) - JOINTS)]
    inertials = _link_inertials(links, geometry, params)
    radius = geometry.a2 / 10.0

    robot = ET.Element("robot", name=ROBOT_NAME)
    robot.append(ET.Comment(
        f" Generated by puma_description.urdf. Joints and ranges: {model.source}. Inertials "
        "of links 1-3: the plant's link data (Bejczy, thesis Tables 2.1/2.2). SI units. "
        "Effort and velocity of joints 1-3: the drive at the "
        f"+-{params.voltage_limit:g} V rails; 0 on joints 4-6: not given. "
    ))
    ET.SubElement(robot, "link", name=BASE_LINK)
    for i, link in enumerate(links, start=1):
        element = ET.SubElement(robot, "link", name=_link_name(i))
        next_d = links[i].d if i < len(links) else 0.0
        _add_shapes(element, link, next_d, radius)
        if i <= len(inertials):
            _add_inertial(element, *inertials[i - 1])
        joint = ET.SubElement(robot, "joint", name=f"joint{i}", type="revolute")
        _add_origin(joint, *_joint_origin(links[i - 2] if i > 1 else None, link))
        ET.SubElement(joint, "parent", link=_link_name(i - 1))
        ET.SubElement(joint, "child", link=_link_name(i))
        ET.SubElement(joint, "axis", xyz="0 0 1")
        effort, velocity = limits[i - 1]
        bounds = model.ranges[i - 1]
        ET.SubElement(joint, "limit", lower=_text(bounds.lower), upper=_text(bounds.upper),
                      effort=_text(effort), velocity=_text(velocity))
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
