"""The gains of a control law: their declaration, their validation and the errors of both.

A law's gains are a subclass of :class:`Gains`, which makes it a frozen dataclass. Each gain is
declared once, as a field made by :func:`gain`: its unit, its range and the thesis equation or
section it comes from. Construction converts every gain to float and checks it against that
declaration; :meth:`Gains.from_mapping` does the same for a preset or a parameter set, naming
the joint.

Errors form one small hierarchy rooted at :class:`LawError`, a ``ValueError``; every message
names the offending value. They are raised only while building a law, never inside its step.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from numbers import Real
from typing import Any, ClassVar, Self, dataclass_transform

DEFAULT_H = 0.005
"""The thesis's sampling interval (s): 200 Hz."""

DEFAULT_U_LIMIT = 40.0
"""The amplifier's rails (V), thesis §4.3.4."""


class LawError(ValueError):
    """Base class of every error raised while building a control law (bad name, joint, gain)."""


class GainError(LawError):
    """A gain, sampling interval, output limit or preset is malformed; the message names it."""


def check_value(label: str, value: object, unit: str, *, positive: bool) -> float:
    """Return ``value`` as a float, or raise :class:`GainError` naming ``label`` and the value.

    Parameters
    ----------
    label : str
        What the value is, as it should read in the message (``"pid gain ti of joint 2"``).
    value : object
        The candidate: a real number (``bool`` is refused).
    unit : str
        Its unit, printed after the value (``"s"``, ``"V/rad"``).
    positive : bool
        True: it must be > 0; False: it must be ≥ 0. Either way it must be finite.
    """
    rule = "a finite positive number" if positive else "a finite non-negative number"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise GainError(f"{label} is {value!r}; it must be {rule}")
    number = float(value)
    if not math.isfinite(number) or number < 0.0 or (positive and number == 0.0):
        raise GainError(f"{label} is {number!r} {unit}; it must be {rule}")
    return number


_GAIN = "puma_dsp.gain"
"""The key of a gain's :class:`GainSpec` in its field's metadata."""


@dataclasses.dataclass(frozen=True, slots=True)
class GainSpec:
    """One gain of a law, as declared with :func:`gain`.

    Every gain is a finite number ≥ 0 (> 0 if ``positive``); the other attributes narrow the
    range further.

    Attributes
    ----------
    name : str
        The key (the field's name).
    unit : str
        Its unit, as printed after a value (``"V/rad"``; ``""`` for a pure number).
    source : str
        Where the thesis defines it (``"eq. 4.6"``, ``"§5.5.1"``).
    positive : bool
        True: > 0; False: ≥ 0.
    below : float or None
        An upper bound the gain must stay strictly below.
    at_most : float or None
        An upper bound the gain may reach.
    whole : int or None
        The gain is a count: a whole number ≥ this.
    choices : tuple of (float, str)
        The only values allowed, each with what it selects (``(0.0, "off")``); empty: any.
    tuning : bool
        False: not a tuning parameter of the law's design but a safeguard (the pole radius a
        redesign must respect) or a fact of the run (the trajectory time a schedule is laid
        over); the robustness sweep holds it at its preset.
    """

    name: str
    unit: str
    source: str
    positive: bool = False
    below: float | None = None
    at_most: float | None = None
    whole: int | None = None
    choices: tuple[tuple[float, str], ...] = ()
    tuning: bool = True

    def check(self, law: str, value: object, where: str = "") -> float:
        """``value`` as a float if it is a finite number ≥ 0 (> 0 if ``positive``), else
        :class:`GainError` naming ``law``, the gain, ``where`` (`` of joint 2``) and the value."""
        return check_value(f"{law} gain {self.name}{where}", value, self.unit,
                           positive=self.positive)

    def check_range(self, law: str, value: float) -> None:
        """:class:`GainError` unless the float ``value`` (as :meth:`check` returns it) lies in
        the declared range: below the upper bound, a whole number, one of the choices."""
        rule = self.rule(value)
        if rule:
            shown = f" {self.unit}" if self.unit and not self.choices else ""
            raise GainError(f"{law} gain {self.name} is {value!r}{shown}; {rule}")

    def rule(self, value: float) -> str:
        """"" if ``value`` is in range past the lower bound, else the rule it breaks."""
        if self.choices and value not in {v for v, _ in self.choices}:
            return "it must be " + " or ".join(
                f"{v:g} ({label})" if label else f"{v:g}" for v, label in self.choices
            )
        if self.whole is not None and not (value.is_integer() and value >= self.whole):
            return f"it must be a whole number ≥ {self.whole}"
        if (self.below is not None and value >= self.below) or (
            self.at_most is not None and value > self.at_most
        ):
            low = "(0" if self.positive else "[0"
            if self.below is not None:
                if self.positive:
                    return f"it must lie strictly between 0 and {self.below:g}"
                return f"it must lie in {low}, {self.below:g})"
            return f"it must lie in {low}, {self.at_most:g}]"
        return ""


def gain(
    unit: str = "",
    *,
    source: str,
    positive: bool = False,
    below: float | None = None,
    at_most: float | None = None,
    whole: int | None = None,
    choices: Iterable[tuple[float, str]] = (),
    default: float | None = None,
    tuning: bool = True,
) -> Any:
    """Declare one gain of a :class:`Gains` subclass: ``kp: float = gain("V/rad", source=…)``.

    The arguments are those of :class:`GainSpec` (the name is the field's); ``default`` makes
    the gain optional. Returns the dataclass field, whose metadata holds the spec.
    """
    spec = GainSpec("", unit, source, positive, below, at_most, whole, tuple(choices),
                    tuning)
    metadata = {_GAIN: spec}
    if default is None:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def _listed(names: Iterable[str]) -> str:
    return ", ".join(names)


@dataclass_transform(frozen_default=True, field_specifiers=(dataclasses.field, gain))
class Gains:
    """Base of every law's gains: a frozen dataclass of floats, validated on construction.

    A subclass (itself made a frozen dataclass) sets ``LAW``, the registry name, and declares
    each gain with :func:`gain`; fields made with :func:`dataclasses.field` are not gains
    (the joint of a model-based law). Construction converts each gain to float and raises
    :class:`GainError` for a value outside its declared range.
    """

    LAW: ClassVar[str] = ""
    SPECS: ClassVar[tuple[GainSpec, ...]] = ()
    """The gains as declared, in field order (set for each subclass from its fields)."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        dataclasses.dataclass(frozen=True)(cls)
        cls.SPECS = tuple(
            dataclasses.replace(f.metadata[_GAIN], name=f.name)
            for f in dataclasses.fields(cls)  # type: ignore[arg-type]
            if _GAIN in f.metadata
        )

    def __post_init__(self) -> None:
        for spec in self.SPECS:
            object.__setattr__(self, spec.name, spec.check(self.LAW, getattr(self, spec.name)))
        for spec in self.SPECS:
            spec.check_range(self.LAW, getattr(self, spec.name))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The gain keys, in field order."""
        return tuple(spec.name for spec in cls.SPECS)

    @classmethod
    def check_keys(cls, keys: Iterable[str]) -> None:
        """Raise :class:`GainError` if ``keys`` holds an unknown key or lacks one of the gains."""
        names = cls.names()
        present = list(keys)
        unknown = sorted(set(present) - set(names))
        if unknown:
            plural = "s" if len(unknown) > 1 else ""
            raise GainError(
                f"unknown {cls.LAW} gain{plural} {_listed(unknown)}; "
                f"the {cls.LAW} gains are {_listed(names)}"
            )
        missing = [name for name in names if name not in present]
        if missing:
            raise GainError(f"missing {cls.LAW} gain {_listed(missing)}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, object], joint: int | None = None) -> Self:
        """Build from a key → value mapping; ``joint`` (1-3) only adds itself to messages."""
        cls.check_keys(values)
        where = "" if joint is None else f" of joint {joint}"
        checked = {spec.name: spec.check(cls.LAW, values[spec.name], where) for spec in cls.SPECS}
        return cls(**checked)

    def as_dict(self) -> dict[str, float]:
        """The gains as a fresh key → value dict, in field order."""
        return {spec.name: float(getattr(self, spec.name)) for spec in self.SPECS}


__all__ = [
    "DEFAULT_H",
    "DEFAULT_U_LIMIT",
    "GainError",
    "GainSpec",
    "Gains",
    "LawError",
    "check_value",
    "gain",
]
