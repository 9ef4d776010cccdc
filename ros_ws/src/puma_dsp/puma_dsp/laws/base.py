"""What every control law shares: the per-step reference, the protocol, gains and errors.

A control law is a plain object built from validated gains and a fixed sampling interval h. It
holds no ROS, no clock and no logging: the DSP controller that wraps it owns time, I/O and fault
reporting, and calls :meth:`ControlLaw.step` once per sample (200 Hz, h = 5 ms in the thesis).

Errors form one small hierarchy rooted at :class:`LawError`, a ``ValueError``; every message
names the offending value. They are raised only while building a law, never inside ``step``.

:class:`ClampedLaw` holds what every law has besides its arithmetic: the registry name, the
validated h and u_limit (:func:`check_sampling`) and the gains; :func:`clamp` is the output limit
the laws' ``step`` applies.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from math import isfinite
from numbers import Real
from typing import ClassVar, Generic, NamedTuple, Protocol, Self, TypeVar, runtime_checkable

DEFAULT_H = 0.005
"""The thesis's sampling interval (s): 200 Hz."""

DEFAULT_U_LIMIT = 40.0
"""The amplifier's rails (V), thesis §4.3.4."""


class LawError(ValueError):
    """Base class of every error raised while building a control law (bad name, joint, gain)."""


class UnknownLawError(LawError):
    """A control-law name is not registered; the message lists the valid names."""


class GainError(LawError):
    """A gain, sampling interval, output limit or preset is malformed; the message names it."""


class Reference(NamedTuple):
    """The setpoint of one joint for one step.

    Attributes
    ----------
    q : float
        Desired position (rad).
    qd : float
        Desired velocity (rad/s); 0 for a constant setpoint.
    qdd : float
        Desired acceleration (rad/s²); 0 for a constant setpoint.
    ahead : sequence of (float, float, float)
        The desired positions (rad) of all three primary joints at samples k, k+1, k+2, k+3,
        from the downloaded setpoint table: what a multivariable law (computed torque,
        §6.2.1) differences forward (eq. 6.3-6.5). Empty when no table is in use (homing, the
        approach, or a law stepped without one); before the move the table's first row is
        repeated, after it the last.
    """

    q: float
    qd: float = 0.0
    qdd: float = 0.0
    ahead: Sequence[tuple[float, float, float]] = ()


@runtime_checkable
class ControlLaw(Protocol):
    """One joint's discrete control law, stepped every h seconds by the DSP controller.

    Attributes
    ----------
    name : str
        The registry name of the law (``"pd"``, ``"pid"`` …).
    h : float
        The fixed sampling interval (s) the law's coefficients were computed for.
    """

    @property
    def name(self) -> str:
        """The registry name of the law."""
        ...

    @property
    def h(self) -> float:
        """The sampling interval (s)."""
        ...

    def reset(self) -> None:
        """Return to the zero state: every stored past error and output is 0."""
        ...

    def step(self, measurement: float, reference: Reference) -> float:
        """Advance one sample and return the motor voltage u(k) (V).

        Parameters
        ----------
        measurement : float
            The measured joint position at sample k (rad).
        reference : Reference
            The setpoint for sample k.

        Returns
        -------
        float
            The control voltage, clamped to the law's output limit (±u_limit V); or ``math.nan``
            when the inputs are unusable.

        Notes
        -----
        ``step`` never raises for bad numbers: it runs inside the 200 Hz loop. If the
        measurement or any field of the reference is NaN or infinite, it returns ``math.nan``
        and leaves the law's state exactly as it was, so the next finite step gives what it
        would have given had the faulty sample never arrived. The caller (the DSP controller)
        detects the NaN, holds its output safe and reports the fault.
        """
        ...


@runtime_checkable
class Supervised(Protocol):
    """A law that can fall back on its own (an adaptive law's redesign, a diverging estimator).

    ``fault`` is "" while healthy, else one sentence on the latest fallback (the law keeps
    giving a safe output; the DSP reports the sentence in its diagnostics).
    """

    @property
    def fault(self) -> str:
        """"" or the latest fallback, one sentence."""
        ...


class FallsBack:
    """Mixin of a law that keeps its last good design when a redesign fails, and says so.

    It gives the law :class:`Supervised`'s ``fault`` (the latest fallback, one sentence, ""
    since :meth:`_clear_fallbacks`) and a ``fallbacks`` count; the law calls
    :meth:`_fall_back` with the sentence each time it keeps its last good design. (No
    ``__slots__`` here: the laws keep ``_fault`` and ``_fallbacks`` in their own.)
    """

    _fault: str
    _fallbacks: int

    @property
    def fault(self) -> str:
        """"" if every design since the last reset succeeded, else the latest fallback."""
        return self._fault

    @property
    def fallbacks(self) -> int:
        """Samples since the last reset on which a design failed and the last good one stayed."""
        return self._fallbacks

    def _clear_fallbacks(self) -> None:
        self._fault = ""
        self._fallbacks = 0

    def _fall_back(self, sentence: str) -> None:
        self._fallbacks += 1
        self._fault = sentence


def law_condition(law: object) -> dict[str, str]:
    """Diagnostic key-values of a law: ``law_fault`` if it is :class:`Supervised`, and the
    health counters (``estimator_<counter>``, ``estimator_excited``) of its ``estimator``."""
    values: dict[str, str] = {}
    if isinstance(law, Supervised) and law.fault:
        values["law_fault"] = law.fault
    health = getattr(getattr(law, "estimator", None), "health", None)
    if health is not None:
        values.update({f"estimator_{key}": str(n) for key, n in health.counts().items()})
        values["estimator_excited"] = str(health.excited)
        if health.last_event:
            values["estimator_event"] = health.last_event
    return values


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


@dataclass(frozen=True, slots=True)
class GainSpec:
    """One gain of a law: its key, its unit and whether it must be strictly positive."""

    name: str
    unit: str
    positive: bool = False


def _listed(names: Iterable[str]) -> str:
    return ", ".join(names)


@dataclass(frozen=True)
class Gains:
    """Base of every law's gains: a frozen dataclass of floats, validated on construction.

    A subclass sets ``LAW`` (the registry name) and ``SPECS`` (one :class:`GainSpec` per field,
    in field order). Construction converts each field to float and raises :class:`GainError`
    for a non-finite, negative (or, where required, zero) value.
    """

    LAW: ClassVar[str] = ""
    SPECS: ClassVar[tuple[GainSpec, ...]] = ()

    def __post_init__(self) -> None:
        for spec in self.SPECS:
            label = f"{self.LAW} gain {spec.name}"
            value = check_value(label, getattr(self, spec.name), spec.unit, positive=spec.positive)
            object.__setattr__(self, spec.name, value)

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
        checked = {
            spec.name: check_value(
                f"{cls.LAW} gain {spec.name}{where}",
                values[spec.name],
                spec.unit,
                positive=spec.positive,
            )
            for spec in cls.SPECS
        }
        return cls(**checked)

    def as_dict(self) -> dict[str, float]:
        """The gains as a fresh key → value dict, in field order."""
        return {spec.name: float(getattr(self, spec.name)) for spec in self.SPECS}


G = TypeVar("G", bound=Gains)


def check_sampling(law: str, h: object, u_limit: object) -> tuple[float, float]:
    """(h, u_limit) as floats, or :class:`GainError` naming ``law`` and the offending value.

    Parameters
    ----------
    law : str
        The law's name, as it should read in the message (``"pid"``).
    h : object
        The sampling interval (s): a finite number > 0; checked first.
    u_limit : object
        The output clamp (V): a finite number > 0.
    """
    return (
        check_value(f"{law} sampling interval h", h, "s", positive=True),
        check_value(f"{law} output limit u_limit", u_limit, "V", positive=True),
    )


def finite_inputs(measurement: float, reference: Reference) -> bool:
    """True if the measurement and every field of the reference are finite (not NaN, not ±inf).

    The guard of :meth:`ControlLaw.step` for laws that use the measurement and the setpoint
    separately; a law on the error e = q − measurement tests e itself, which also catches an
    overflowing difference.
    """
    return (
        isfinite(measurement)
        and isfinite(reference.q)
        and isfinite(reference.qd)
        and isfinite(reference.qdd)
    )


def clamp(u: float, limit: float) -> float:
    """``u`` limited to [−limit, limit]; NaN passes through unchanged, for the caller to test."""
    return limit if u > limit else -limit if u < -limit else u


class ClampedLaw(Generic[G]):
    """What every control law holds besides its arithmetic: name, h, u_limit and gains.

    A law subclasses it, calls ``super().__init__(name, gains, h, u_limit)`` first in its own
    constructor (which validates h and u_limit, :func:`check_sampling`) and writes out its own
    ``reset`` and ``step``, limiting the output with :func:`clamp` (or its own rule).

    Parameters
    ----------
    name : str
        The registry name (``"pd"``); it also names the law in the construction errors.
    gains : Gains
        The validated gains the law is built from.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0: u(k) is limited to [−u_limit, u_limit].
    """

    __slots__ = ("_gains", "_h", "_limit", "_name")

    def __init__(self, name: str, gains: G, h: float, u_limit: float) -> None:
        self._h, self._limit = check_sampling(name, h, u_limit)
        self._name = name
        self._gains = gains

    @property
    def name(self) -> str:
        """The registry name of the law."""
        return self._name

    @property
    def h(self) -> float:
        """The sampling interval (s)."""
        return self._h

    @property
    def u_limit(self) -> float:
        """The output clamp (V)."""
        return self._limit

    @property
    def gains(self) -> G:
        """The gains the law was built from."""
        return self._gains

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._gains!r}, h={self._h!r}, u_limit={self._limit!r})"


@dataclass(frozen=True)
class LawInfo(Generic[G]):
    """One registered control law.

    Attributes
    ----------
    name : str
        Registry name (``"pid"``).
    title : str
        Human-readable name (``"Fixed-gain PID"``).
    section : str
        The thesis section that derives it (``"4.1.2"``).
    gains : type[Gains]
        Its gains class (a frozen dataclass, validated on construction).
    factory : Callable[[G, float, float], ControlLaw]
        Builds the law from (gains, h in s, u_limit in V).
    internal_model : bool
        True if the law holds a nonlinear model of the arm (computed torque), which the
        ``mismatch`` scenario builds with a scaled variant (:class:`ModelGains` ``variant``).
    feedforward_only : bool
        True if the law has no feedback at all (pure computed torque): it cannot follow a
        reference it has no trajectory for, such as the homing search, so it cannot home.
    """

    name: str
    title: str
    section: str
    gains: type[G]
    factory: Callable[[G, float, float], ControlLaw]
    internal_model: bool = False
    feedforward_only: bool = False


__all__ = [
    "DEFAULT_H",
    "DEFAULT_U_LIMIT",
    "ClampedLaw",
    "ControlLaw",
    "FallsBack",
    "GainError",
    "GainSpec",
    "Gains",
    "LawError",
    "LawInfo",
    "Reference",
    "Supervised",
    "UnknownLawError",
    "check_sampling",
    "check_value",
    "clamp",
    "finite_inputs",
    "law_condition",
]
