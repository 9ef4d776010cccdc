"""Sampled arms for Monte-Carlo campaigns: plant parameters drawn from stated spreads.

An uncertainty file (YAML; the shipped one is ``puma_tools/data/uncertainty.yaml``) maps a plant
parameter, named by its path in ``puma560.yaml`` (``links.mass``, ``motors.resistance``, …) or
``payload.mass`` (the payload test's mass), to a distribution of its *relative* error:

    motors.resistance: {distribution: uniform, spread: 0.15}   # factor 1 + U(−0.15, 0.15)
    links.mass: {distribution: normal, spread: 0.05}           # factor 1 + 0.05·z, |z| ≤ 3

Every element of a vector or matrix parameter (each joint's R, each link's mass) gets its own
factor. A parameter whose error is another's (one magnet sets a motor's torque and back-EMF
constants) takes that one's factors, drawn earlier in the file:

    motors.emf_constant: {same_as: motors.torque_constant}
 Arm i of a campaign seeded S draws its factors from ``numpy.random.default_rng((S, i))``
in the file's order, so an arm is the same whatever else the campaign holds. The laws keep the
nominal model; only the plant (:class:`SampledPlant`) is the sampled arm.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from puma_description.dynamics import NOMINAL, ModelVariant, Payload
from puma_description.parameters import PlantParameters, load_parameters
from puma_sim.plant import Plant

DISTRIBUTIONS = ("normal", "uniform")
PAYLOAD_MASS = "payload.mass"
_TRUNCATION = 3.0
"""A normal factor's z is clipped to ±3, so a spread < 1/3 keeps every parameter positive."""


class UncertaintyError(ValueError):
    """An uncertainty file or value that cannot be used; the message names it."""


@dataclass(frozen=True)
class Spread:
    """One parameter's relative error: ``normal`` (standard deviation) or ``uniform`` (±), or
    the factors of parameter ``same_as`` (then ``distribution`` and ``spread`` are unused)."""

    parameter: str
    distribution: str
    spread: float
    same_as: str | None = None

    def __post_init__(self) -> None:
        if self.parameter != PAYLOAD_MASS and self.parameter not in _numeric_paths():
            raise UncertaintyError(
                f"unknown parameter {self.parameter!r}; valid: {', '.join(parameter_names())}"
            )
        if self.same_as is not None:
            return  # checked against the file's earlier entries (parse_uncertainty)
        if self.distribution not in DISTRIBUTIONS:
            raise UncertaintyError(f"{self.parameter}: unknown distribution "
                                   f"{self.distribution!r}; valid: {', '.join(DISTRIBUTIONS)}")
        limit = 1.0 / _TRUNCATION if self.distribution == "normal" else 1.0
        if isinstance(self.spread, bool) or not isinstance(self.spread, int | float) or not (
            math.isfinite(self.spread) and 0.0 <= self.spread < limit
        ):
            raise UncertaintyError(f"{self.parameter}: spread must be a number in [0, "
                                   f"{limit:.3g}) for {self.distribution}, got {self.spread!r}")

    def draw(self, rng: np.random.Generator, shape: tuple[int, ...]) -> Any:
        """Factors (1 + relative error) of ``shape``."""
        if self.distribution == "normal":
            z = np.clip(rng.standard_normal(shape), -_TRUNCATION, _TRUNCATION)
        else:
            z = rng.uniform(-1.0, 1.0, shape)
        return 1.0 + self.spread * z

    def text(self) -> str:
        """As a report names it: ``links.mass normal 0.05``, ``motors.emf_constant as
        motors.torque_constant``."""
        if self.same_as is not None:
            return f"{self.parameter} as {self.same_as}"
        return f"{self.parameter} {self.distribution} {self.spread:g}"

    def as_dict(self) -> dict[str, Any]:
        """The JSON form."""
        if self.same_as is not None:
            return {"same_as": self.same_as}
        return {"distribution": self.distribution, "spread": self.spread}


@functools.cache
def _numeric_paths() -> dict[str, tuple[int, ...]]:
    """Every scaled parameter of ``puma560.yaml``: its path and shape."""
    params = load_parameters()
    paths: dict[str, tuple[int, ...]] = {"gravity": ()}
    for group in ("links", "motors"):
        for field in dataclasses.fields(getattr(params, group)):
            shape = np.shape(getattr(getattr(params, group), field.name))
            paths[f"{group}.{field.name}"] = tuple(int(n) for n in shape)
    return paths


def parameter_names() -> list[str]:
    """Every parameter an uncertainty file may name."""
    return [*_numeric_paths(), PAYLOAD_MASS]


def parse_uncertainty(document: Any, source: str = "uncertainty") -> tuple[Spread, ...]:
    """The spreads of a parsed uncertainty document (a mapping parameter → spread)."""
    if not isinstance(document, dict) or not document:
        raise UncertaintyError(f"{source}: expected a mapping of parameter: "
                               "{distribution: normal|uniform, spread: number}")
    spreads: list[Spread] = []
    for name, entry in document.items():
        try:
            spreads.append(_spread(str(name), entry, spreads))
        except UncertaintyError as error:
            raise UncertaintyError(f"{source}: {error}") from None
    return tuple(spreads)


def _spread(name: str, entry: Any, earlier: Sequence[Spread]) -> Spread:
    """One entry of an uncertainty document, ``earlier`` its entries before it."""
    if isinstance(entry, dict) and set(entry) == {"same_as"}:
        other = entry["same_as"]
        drawn = {s.parameter for s in earlier if s.same_as is None}
        if other not in drawn:
            raise UncertaintyError(f"{name}: same_as must name a parameter drawn earlier in the "
                                   f"file ({', '.join(sorted(drawn)) or 'none yet'}), got "
                                   f"{other!r}")
        shapes = _numeric_paths()
        if shapes.get(name, ()) != shapes.get(other, ()):
            raise UncertaintyError(f"{name}: same_as {other}: their shapes differ "
                                   f"({shapes.get(name, ())} against {shapes.get(other, ())})")
        return Spread(name, "", 0.0, same_as=other)
    if not isinstance(entry, dict) or set(entry) != {"distribution", "spread"}:
        raise UncertaintyError(f"{name}: expected {{distribution, spread}} or {{same_as}}, "
                               f"got {entry!r}")
    return Spread(name, entry["distribution"], entry["spread"])


def default_uncertainty_path() -> Path:
    """The shipped uncertainty file."""
    return Path(__file__).resolve().parents[1] / "data" / "uncertainty.yaml"


def load_uncertainty(path: str | Path | None = None) -> tuple[Spread, ...]:
    """The spreads of ``path`` (default: the shipped file); UncertaintyError names a bad one."""
    path = Path(path) if path is not None else default_uncertainty_path()
    try:
        text = path.read_text("utf-8")
    except OSError as error:
        raise UncertaintyError(f"cannot read uncertainty file {str(path)!r}: "
                               f"{error.strerror or error}") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise UncertaintyError(f"{path}: not YAML: {error}".splitlines()[0]) from None
    return parse_uncertainty(document, str(path))


@dataclass(frozen=True)
class SampledArm:
    """Arm ``index`` of a campaign seeded ``seed``: one factor tuple per parameter."""

    index: int
    seed: int
    factors: tuple[tuple[str, tuple[float, ...]], ...]

    @property
    def name(self) -> str:
        """``arm7``."""
        return f"arm{self.index}"

    def inputs(self) -> dict[str, Any]:
        """The JSON form (the cache key's share of it)."""
        return {"index": self.index, "seed": self.seed,
                "factors": {name: list(values) for name, values in self.factors}}

    def factor(self, name: str) -> tuple[float, ...]:
        """The factors of ``name`` (1s if the file does not vary it)."""
        return dict(self.factors).get(name, ())

    def parameters(self, nominal: PlantParameters | None = None) -> PlantParameters:
        """The nominal parameters with every sampled factor applied."""
        params = nominal if nominal is not None else load_parameters()
        groups: dict[str, Any] = {"links": params.links, "motors": params.motors}
        gravity = params.gravity
        for name, values in self.factors:
            if name == PAYLOAD_MASS:
                continue
            if name == "gravity":
                gravity = gravity * values[0]
                continue
            group, field = name.split(".")
            current = np.asarray(getattr(groups[group], field), dtype=np.float64)
            scaled = current * np.asarray(values).reshape(current.shape)
            value: Any = (tuple(float(v) for v in scaled) if scaled.ndim == 1
                          else tuple(tuple(float(v) for v in row) for row in scaled))
            groups[group] = dataclasses.replace(groups[group], **{field: value})
        return dataclasses.replace(params, gravity=gravity, links=groups["links"],
                                   motors=groups["motors"])


def sample_arm(spreads: Sequence[Spread], seed: int, index: int) -> SampledArm:
    """Arm ``index`` of the campaign seeded ``seed`` (independent of the other arms)."""
    rng = np.random.default_rng((seed, index))
    shapes = _numeric_paths()
    factors: dict[str, tuple[float, ...]] = {}
    for spread in spreads:
        if spread.same_as is not None:
            factors[spread.parameter] = factors[spread.same_as]
            continue
        shape = shapes.get(spread.parameter, ())
        drawn = np.asarray(spread.draw(rng, shape), dtype=np.float64).reshape(-1)
        factors[spread.parameter] = tuple(float(v) for v in drawn)
    return SampledArm(index, seed, tuple(factors.items()))


def sample_arms(spreads: Sequence[Spread], count: int, seed: int) -> list[SampledArm]:
    """Arms 0 … ``count`` − 1 of the campaign seeded ``seed``."""
    return [sample_arm(spreads, seed, i) for i in range(count)]


class SampledPlant(Plant):
    """The plant of a sampled arm: its parameters, and its payload mass × the arm's factor."""

    def __init__(self, arm: SampledArm, arms: int = 1, variant: ModelVariant = NOMINAL,
                 payload: Payload | None = None) -> None:
        scale = arm.factor(PAYLOAD_MASS)
        self.payload_scale = scale[0] if scale else 1.0
        super().__init__(arm.parameters(), arms, variant, payload)

    def set_payload(self, mass: float, position: Sequence[float] | None = None) -> None:
        """As :meth:`Plant.set_payload`, the mass × the arm's payload factor."""
        super().set_payload(float(mass) * self.payload_scale, position)


__all__ = ["DISTRIBUTIONS", "PAYLOAD_MASS", "SampledArm", "SampledPlant", "Spread",
           "UncertaintyError", "default_uncertainty_path", "load_uncertainty", "parameter_names",
           "parse_uncertainty", "sample_arm", "sample_arms"]
