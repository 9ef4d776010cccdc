"""The PUMA 560 kinematic model: DH table and joint ranges of thesis Fig. 3.1, loaded from YAML.

The data live in ``puma_description/data/puma560_kinematics.yaml`` (thesis units: mm and degrees,
with the source); :func:`load_model` converts them to metres and radians and refuses unknown or
missing keys and non-finite values with a :class:`KinematicsDataError` naming the key.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path

import yaml

from puma_msgs_py.yamlfmt import safe_load


class KinematicsDataError(ValueError):
    """The kinematic data file is malformed: unknown or missing key, non-finite value, …"""


N_JOINTS = 6
DATA_FILE = "puma560_kinematics.yaml"

_TOP_KEYS = frozenset({"source", "units", "links"})
_UNITS = {"length": "mm", "angle": "deg"}
_LINK_KEYS = frozenset({"joint", "theta_drawn", "alpha", "a", "d", "range"})
_MM = 1e-3
# The geometric inverse of §3.1.2 and the URDF assume the PUMA structure: these entries must be
# zero and the twists must be (-90, 0, 90, -90, 90, 0) degrees (Lee / Fu-Gonzalez-Lee frames).
_PUMA_ALPHA_DEG = (-90.0, 0.0, 90.0, -90.0, 90.0, 0.0)
_PUMA_ZEROS = (("a", 0), ("d", 0), ("d", 2), ("a", 3), ("a", 4), ("d", 4), ("a", 5))


def _cos_sin_deg(angle_deg: float) -> tuple[float, float]:
    """cos and sin of an angle in degrees, exact for multiples of 90° (cos 90° is 0, not 6e-17)."""
    quarter, rest = divmod(angle_deg, 90.0)
    if rest == 0.0:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(quarter) % 4]
    radians = math.radians(angle_deg)
    return math.cos(radians), math.sin(radians)


@dataclass(frozen=True, slots=True)
class DHLink:
    """One row of the DH table (eq. 3.2): lengths in metres, angles in radians.

    ``cos_alpha`` / ``sin_alpha`` are exact for the twists of ±90° and 0 used by the PUMA.
    ``theta_drawn`` is the pose drawn in Fig. 3.1, for reference only (not a joint offset).
    """

    a: float
    d: float
    alpha: float
    cos_alpha: float
    sin_alpha: float
    theta_drawn: float


@dataclass(frozen=True, slots=True)
class JointRange:
    """Joint travel ``lower..upper`` in radians (Fig. 3.1, "Joint range")."""

    lower: float
    upper: float

    def contains(self, angle: float, tol: float = 1e-9) -> bool:
        """True when ``angle`` (rad) lies in the range, ``tol`` rad of slack at either end."""
        return self.lower - tol <= angle <= self.upper + tol


@dataclass(frozen=True, slots=True)
class PumaGeometry:
    """The lengths the geometric inverse and the URDF use (metres, radians), from the DH table.

    ``a2, a3, d2, d4, d6`` as in Fig. 3.1; ``forearm = sqrt(a3² + d4²)`` is the distance from
    the elbow axis to the wrist centre and ``gamma = atan2(d4, a3)`` the value of θ3 that puts
    that line in line with the upper arm: the planar elbow angle is φ = θ3 - gamma (eq. 3.20
    writes the same as θ3 = Φ - β with Φ = π - φ and β = π - gamma).
    ``reach = a2 + forearm`` and ``min_reach = |a2 - forearm|`` bound the wrist centre's
    distance from the shoulder in the arm plane. ``lower`` / ``upper``: the joint ranges (rad).
    """

    a2: float
    a3: float
    d2: float
    d4: float
    d6: float
    forearm: float
    gamma: float
    reach: float
    min_reach: float
    lower: tuple[float, ...]
    upper: tuple[float, ...]


@dataclass(frozen=True)
class KinematicModel:
    """The six-link DH table and joint ranges (SI units) and where they came from."""

    links: tuple[DHLink, ...]
    ranges: tuple[JointRange, ...]
    source: str

    @cached_property
    def geometry(self) -> PumaGeometry:
        """The PUMA lengths (geometric inverse, URDF); refuses a table of another structure."""
        for key, index in _PUMA_ZEROS:
            value = getattr(self.links[index], key)
            if value != 0.0:
                raise KinematicsDataError(
                    f"the PUMA structure needs links[{index}].{key} = 0, got {value} m"
                )
        for index, (link, expected) in enumerate(zip(self.links, _PUMA_ALPHA_DEG, strict=True)):
            if not math.isclose(link.alpha, math.radians(expected), abs_tol=1e-12):
                raise KinematicsDataError(
                    f"the PUMA structure needs links[{index}].alpha = {expected}° "
                    f"(Lee frames), got {math.degrees(link.alpha)}°"
                )
        a2, a3 = self.links[1].a, self.links[2].a
        d2, d4, d6 = self.links[1].d, self.links[3].d, self.links[5].d
        forearm = math.hypot(a3, d4)
        return PumaGeometry(
            a2=a2, a3=a3, d2=d2, d4=d4, d6=d6, forearm=forearm, gamma=math.atan2(d4, a3),
            reach=a2 + forearm, min_reach=abs(a2 - forearm),
            lower=tuple(r.lower for r in self.ranges), upper=tuple(r.upper for r in self.ranges),
        )


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise KinematicsDataError(f"{where} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise KinematicsDataError(f"{where} is not finite: {number}")
    return number


def _check_keys(mapping: object, expected: frozenset[str], where: str) -> Mapping[str, object]:
    if not isinstance(mapping, Mapping):
        raise KinematicsDataError(f"{where} must be a mapping, got {type(mapping).__name__}")
    unknown = sorted(str(k) for k in mapping if k not in expected)
    if unknown:
        raise KinematicsDataError(f"unknown key {unknown[0]!r} in {where}")
    missing = sorted(expected - set(mapping))
    if missing:
        raise KinematicsDataError(f"missing key {missing[0]!r} in {where}")
    return mapping


def _parse_link(entry: object, index: int, where: str) -> tuple[DHLink, JointRange]:
    here = f"{where}links[{index}]"
    fields = _check_keys(entry, _LINK_KEYS, here)
    joint = fields["joint"]
    if joint != index + 1 or isinstance(joint, bool):
        raise KinematicsDataError(f"{here}.joint must be {index + 1}, got {joint!r}")
    alpha_deg = _number(fields["alpha"], f"{here}.alpha")
    cos_alpha, sin_alpha = _cos_sin_deg(alpha_deg)
    link = DHLink(
        a=_number(fields["a"], f"{here}.a") * _MM,
        d=_number(fields["d"], f"{here}.d") * _MM,
        alpha=math.radians(alpha_deg),
        cos_alpha=cos_alpha,
        sin_alpha=sin_alpha,
        theta_drawn=math.radians(_number(fields["theta_drawn"], f"{here}.theta_drawn")),
    )
    bounds = fields["range"]
    if not isinstance(bounds, Sequence) or isinstance(bounds, str) or len(bounds) != 2:
        raise KinematicsDataError(f"{here}.range must be [lower, upper] in deg, got {bounds!r}")
    lower = _number(bounds[0], f"{here}.range[0]")
    upper = _number(bounds[1], f"{here}.range[1]")
    if not lower < upper:
        raise KinematicsDataError(f"{here}.range must have lower < upper, got {lower}..{upper}")
    return link, JointRange(math.radians(lower), math.radians(upper))


def parse_model(document: object, where: str = "") -> KinematicModel:
    """Build a :class:`KinematicModel` from the parsed YAML document (mm, deg → m, rad).

    ``where`` (e.g. the file name) prefixes the key named in an error message.
    """
    prefix = f"{where}: " if where else ""
    top = _check_keys(document, _TOP_KEYS, f"{prefix}top level")
    source = top["source"]
    if not isinstance(source, str) or not source.strip():
        raise KinematicsDataError(f"{prefix}source must be a non-empty string, got {source!r}")
    units = _check_keys(top["units"], frozenset(_UNITS), f"{prefix}units")
    for key, unit in _UNITS.items():
        if units[key] != unit:
            raise KinematicsDataError(f"{prefix}units.{key} must be {unit!r}, got {units[key]!r}")
    entries = top["links"]
    if not isinstance(entries, Sequence) or isinstance(entries, str):
        raise KinematicsDataError(f"{prefix}links must be a list of {N_JOINTS} links")
    if len(entries) != N_JOINTS:
        raise KinematicsDataError(
            f"{prefix}links must have {N_JOINTS} entries, got {len(entries)}"
        )
    parsed = [_parse_link(entry, i, prefix) for i, entry in enumerate(entries)]
    return KinematicModel(
        links=tuple(link for link, _ in parsed),
        ranges=tuple(bounds for _, bounds in parsed),
        source=source,
    )


def load_model(path: str | os.PathLike[str] | None = None) -> KinematicModel:
    """Load the kinematic model from ``path``, or from the package's data file when None."""
    if path is None:
        text = resources.files("puma_description").joinpath("data", DATA_FILE).read_text("utf-8")
        name = DATA_FILE
    else:
        text = Path(path).read_text("utf-8")
        name = Path(path).name
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        raise KinematicsDataError(f"{name}: not valid YAML: {error}") from None
    return parse_model(document, name)


@functools.cache
def default_model() -> KinematicModel:
    """The package's PUMA 560 model (thesis Fig. 3.1), loaded once."""
    return load_model()
