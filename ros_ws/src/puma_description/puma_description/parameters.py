"""Plant parameters: loading and validating ``data/puma560.yaml`` (SI units, sources in the file).

The loader is strict: an unknown or missing key, a list of the wrong length, or a non-finite
number raises :class:`ParameterError` naming the key (``links.mass[2]``, ``motors.friction``…).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from puma_msgs_py.yamlfmt import safe_load

JOINTS = 3


class ParameterError(ValueError):
    """A parameter file or value is malformed; the message names the key and the value."""


@dataclass(frozen=True)
class LinkParameters:
    """Bejczy's link data (thesis Tables 2.1, 2.2) in SI units.

    ``com[i]`` is link i's centre of mass in its own frame (m); ``gyration_sq[i]`` holds
    (kxx², kyy², kzz²) about that frame's axes through its origin (m²).
    """

    mass: tuple[float, float, float]
    com: tuple[tuple[float, float, float], ...]
    gyration_sq: tuple[tuple[float, float, float], ...]
    a2: float
    a3: float
    d3: float
    d4: float


@dataclass(frozen=True)
class MotorParameters:
    """Armature circuit and drive train per joint (eq. 2.21-2.24), referred as the file says."""

    resistance: tuple[float, float, float]
    inductance: tuple[float, float, float]
    gear_ratio: tuple[float, float, float]
    actuator_inertia: tuple[float, float, float]
    friction: tuple[float, float, float]
    torque_constant: tuple[float, float, float]
    emf_constant: tuple[float, float, float]


@dataclass(frozen=True)
class PlantParameters:
    """Everything the plant model needs; load with :func:`load_parameters`."""

    gravity: float
    links: LinkParameters
    motors: MotorParameters
    joint_limits: tuple[tuple[float, float], ...]
    voltage_limit: float
    payload_position: tuple[float, float, float]


_SCHEMA: dict[str, Any] = {
    "gravity": "scalar",
    "links": {
        "mass": "vec3",
        "com": "mat3x3",
        "gyration_sq": "mat3x3",
        "a2": "scalar",
        "a3": "scalar",
        "d3": "scalar",
        "d4": "scalar",
    },
    "motors": {
        "resistance": "vec3",
        "inductance": "vec3",
        "gear_ratio": "vec3",
        "actuator_inertia": "vec3",
        "friction": "vec3",
        "torque_constant": "vec3",
        "emf_constant": "vec3",
    },
    "joint_limits": "mat3x2",
    "voltage_limit": "scalar",
    "payload_position": "vec3",
}

_POSITIVE = {
    "gravity",
    "links.mass",
    "motors.resistance",
    "motors.inductance",
    "motors.gear_ratio",
    "motors.actuator_inertia",
    "motors.torque_constant",
    "motors.emf_constant",
    "voltage_limit",
}


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{key} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f"{key} must be finite, got {value!r}")
    return number


def _vector(key: str, value: Any, length: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != length:
        raise ParameterError(f"{key} must be a list of {length} numbers, got {value!r}")
    return tuple(_number(f"{key}[{i}]", item) for i, item in enumerate(value))


def _matrix(key: str, value: Any, rows: int, cols: int) -> tuple[tuple[float, ...], ...]:
    if not isinstance(value, list) or len(value) != rows:
        raise ParameterError(f"{key} must be a list of {rows} rows, got {value!r}")
    return tuple(_vector(f"{key}[{i}]", row, cols) for i, row in enumerate(value))


def _convert(key: str, kind: str, value: Any) -> Any:
    if kind == "scalar":
        number = _number(key, value)
        result: Any = number
        values: tuple[float, ...] = (number,)
    elif kind == "vec3":
        result = values = _vector(key, value, 3)
    else:
        rows, cols = (3, 3) if kind == "mat3x3" else (3, 2)
        result = _matrix(key, value, rows, cols)
        values = tuple(x for row in result for x in row)
    if key in _POSITIVE and min(values) <= 0.0:
        raise ParameterError(f"{key} must be > 0, got {value!r}")
    return result


def _check_keys(key: str, mapping: Any, expected: dict[str, Any]) -> None:
    if not isinstance(mapping, dict):
        raise ParameterError(f"{key or 'parameter file'} must be a mapping, got {mapping!r}")
    where = f"{key}." if key else ""
    unknown = sorted(set(mapping) - set(expected))
    missing = sorted(set(expected) - set(mapping))
    if unknown:
        raise ParameterError(f"unknown parameter key {where}{unknown[0]}")
    if missing:
        raise ParameterError(f"missing parameter key {where}{missing[0]}")


def _parse(document: Any) -> PlantParameters:
    _check_keys("", document, _SCHEMA)
    values: dict[str, Any] = {}
    for top, kind in _SCHEMA.items():
        if isinstance(kind, dict):
            _check_keys(top, document[top], kind)
            values[top] = {
                key: _convert(f"{top}.{key}", sub, document[top][key]) for key, sub in kind.items()
            }
        else:
            values[top] = _convert(top, kind, document[top])
    for joint, (lower, upper) in enumerate(values["joint_limits"], start=1):
        if lower >= upper:
            raise ParameterError(f"joint_limits[{joint - 1}] lower {lower} must be < upper {upper}")
    return PlantParameters(
        gravity=values["gravity"],
        links=LinkParameters(**values["links"]),
        motors=MotorParameters(**values["motors"]),
        joint_limits=values["joint_limits"],
        voltage_limit=values["voltage_limit"],
        payload_position=values["payload_position"],
    )


def parse_parameters(text: str) -> PlantParameters:
    """Parse and validate a parameter document given as YAML text."""
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        raise ParameterError(f"parameter file is not valid YAML: {error}") from None
    return _parse(document)


def load_parameters(path: str | Path | None = None) -> PlantParameters:
    """Load the plant parameters; ``None`` loads the shipped ``puma_description/data/puma560.yaml``
    (parsed once per process: the result is frozen, and every run and node asks for it)."""
    if path is None:
        return _shipped_parameters()
    return parse_parameters(Path(path).read_text("utf-8"))


@functools.cache
def _shipped_parameters() -> PlantParameters:
    return parse_parameters(
        resources.files("puma_description").joinpath("data/puma560.yaml").read_text("utf-8")
    )
