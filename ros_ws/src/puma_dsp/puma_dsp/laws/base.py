"""What every control law shares: the per-step reference, the protocol and the registry entry.

A control law is a plain object built from validated gains (:mod:`puma_dsp.gains`) and a fixed
sampling interval h. It holds no ROS, no clock and no logging: the DSP controller that wraps it
owns time, I/O and fault reporting, and calls :meth:`ControlLaw.step` once per sample (200 Hz,
h = 5 ms in the thesis).

:class:`ClampedLaw` holds what every law has besides its arithmetic: the registry name, the
validated h and u_limit (:func:`check_sampling`) and the gains; :func:`clamp` is the output limit
the laws' ``step`` applies.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from math import isfinite
from typing import Generic, NamedTuple, Protocol, TypeVar, runtime_checkable

from puma_dsp.gains import Gains, LawError, check_value

INPUT_LIMIT = 1e6
"""|angle| (rad), |error| (rad) or |volts| (V) beyond which an adaptive law refuses a sample as
it refuses a non-finite one: no joint turns a million radians, and it keeps the estimator's
arithmetic from overflowing."""


class UnknownLawError(LawError):
    """A control-law name is not registered; the message lists the valid names."""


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


@runtime_checkable
class KnowsPayload(Protocol):
    """A law with an internal model of the arm that can be told of a known load (computed
    torque, §6.2). The run tells it when its scenario says the load is known
    (``model_payload``)."""

    def set_payload(self, mass: float) -> None:
        """Include a point mass (kg; 0 removes it) at the wrist centre in the model."""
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


def estimate_text(values: Sequence[float]) -> str:
    """An estimate θ as it reads in a fallback sentence: ``(v1, v2, …)``, 6 significant digits."""
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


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
    "INPUT_LIMIT",
    "ClampedLaw",
    "ControlLaw",
    "FallsBack",
    "KnowsPayload",
    "LawInfo",
    "Reference",
    "Supervised",
    "UnknownLawError",
    "check_sampling",
    "clamp",
    "estimate_text",
    "finite_inputs",
    "law_condition",
]
