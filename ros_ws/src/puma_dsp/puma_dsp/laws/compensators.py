"""Lead, lag and lag-lead compensators (thesis §4.2.1-4.2.3), designed in the w-plane.

Their "gains" are design specifications: the velocity-error constant Kv (1/s), the phase
margin (deg) and, for lag and lag-lead, the corner ratio of eq. (4.24). Building a law runs the
Bode design of :mod:`puma_dsp.design.frequency` on the joint's ZOH model (the thesis's linear
model, eq. 2.33, parameter set A, sampled at the law's h), solving the procedure's free choice
so that the phase margin is met exactly, and steps the resulting D(z) as a difference equation
on the position error e(k) = q_ref(k) − q(k) (rad), giving u(k) (V) clamped to ±u_limit:

    u(k) = b0·e(k) + b1·e(k−1) + b2·e(k−2) − a1·u(k−1) − a2·u(k−2)

(first order for lead and lag, b2 = a2 = 0). The design needs the joint, which the registry
passes to :meth:`CompensatorGains.from_mapping`; it is kept in the gains' ``joint`` field, which
is not a gain (not in ``as_dict`` nor in the presets, and refused as a key).

Specifications (§4.2.1.2, §4.2.2.2, §4.2.3.2; joints 1, 2, 3): a: Kv = 50, 30, 60/s with
PM = 45° (the presets; also the lag-lead's); b: Kv = 25, 15, 20/s with PM = 60°
(:data:`SPEC_B`). With spec b joint 3 already has 61.2° at K = 280.7 V/rad, so its design adds
no network (D = K).

What the thesis printed for spec a (it designed joint 1 with K = 800 V/rad, i.e. Kv = 49/s,
and fixed safety margins; our designs meet the specifications exactly, so they differ, see
:mod:`puma_dsp.design.frequency`):

- lead: u = 1256 [e(k) − 0.848 e(k−1)] + 0.762 u(k−1) for joint 1, but its own design values
  (a = 1.698, τ = 0.018 s) map to 1287.8 [e(k) − 0.8485 e(k−1)] + 0.7561 u(k−1) (and ours on
  this model, Kv = 50 and PM = 45° met exactly, to 1567.2 [e(k) − 0.853 e(k−1)] + 0.718 u(k−1));
  joint 2: 1147 [e(k) − 0.91 e(k−1)] + 0.87 u(k−1); joint 3: 1085.27 [e(k) − 0.94 e(k−1)]
  + 0.922 u(k−1);
- lag, joint 1: 464 [e(k) − 0.98 e(k−1)] + 0.99 u(k−1) (i.e. 0.988 and 0.993);
- lag-lead, joint 1: 770 [e(k) − 1.883 e(k−1) + 0.884 e(k−2)] + 1.815 u(k−1) − 0.816 u(k−2).
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from math import isfinite, isnan, nan
from typing import ClassVar

from puma_description.linear import DiscreteModel
from puma_dsp.design.frequency import (
    Compensator,
    DesignError,
    design_lag,
    design_lag_lead,
    design_lead,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, gain
from puma_dsp.laws.base import ClampedLaw, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains

SPEC_A: tuple[dict[str, float], ...] = (
    {"kv": 50.0, "phase_margin_deg": 45.0},
    {"kv": 30.0, "phase_margin_deg": 45.0},
    {"kv": 60.0, "phase_margin_deg": 45.0},
)
"""The thesis's specification a per joint (1-3): the presets of ``lead``, ``lag``, ``lag_lead``."""

SPEC_B: tuple[dict[str, float], ...] = (
    {"kv": 25.0, "phase_margin_deg": 60.0},
    {"kv": 15.0, "phase_margin_deg": 60.0},
    {"kv": 20.0, "phase_margin_deg": 60.0},
)
"""Specification b per joint (1-3), for lead and lag: ``make_law("lead", j, gains=SPEC_B[j-1])``."""



class CompensatorGains(ModelGains, ABC):
    """Base of the compensators' specifications: Kv and the phase margin, the joint, ``design``.

    Every procedure of §4.2 meets a velocity-error constant and a phase margin; a subclass adds
    its own specifications and the design it runs (which refuses a phase margin of 90° or more).
    """

    kv: float = gain("1/s", positive=True, source="§4.2.1.2")
    """Velocity-error constant Kv."""
    phase_margin_deg: float = gain("deg", positive=True, source="§4.2.1.2")
    """Phase margin, below 90°."""

    @abstractmethod
    def design(self, plant: DiscreteModel) -> Compensator:
        """The compensator meeting these specifications on ``plant`` (the joint's ZOH model)."""


class LeadGains(CompensatorGains):
    """Specifications of the lead compensator, §4.2.1 (eq. 4.17-4.21): Kv and the phase margin."""

    LAW: ClassVar[str] = "lead"

    def design(self, plant: DiscreteModel) -> Compensator:
        """:func:`puma_dsp.design.frequency.design_lead`, the safety margin solved."""
        return design_lead(plant, self.kv, self.phase_margin_deg)


class _LagSectionGains(CompensatorGains):
    """Specifications of a compensator with a lag section (lag, lag-lead): Kv, PM, corner ratio."""

    corner_ratio: float = gain("(ratio)", positive=True, source="eq. 4.24")
    """The lag section's new crossover over its upper corner 1/(a·τ), above 1 (the thesis:
    10); the design refuses 1 or less."""


class LagGains(_LagSectionGains):
    """Specifications of the lag compensator, §4.2.2 (eq. 4.22-4.24): Kv, PM, corner ratio."""

    LAW: ClassVar[str] = "lag"

    def design(self, plant: DiscreteModel) -> Compensator:
        """:func:`puma_dsp.design.frequency.design_lag`, the safety margin solved."""
        return design_lag(plant, self.kv, self.phase_margin_deg, self.corner_ratio)


class LagLeadGains(_LagSectionGains):
    """Specifications of the lag-lead compensator, §4.2.3 (eq. 4.25): Kv, PM, corner ratio."""

    LAW: ClassVar[str] = "lag_lead"

    def design(self, plant: DiscreteModel) -> Compensator:
        """:func:`puma_dsp.design.frequency.design_lag_lead`, the lag section's share solved."""
        return design_lag_lead(plant, self.kv, self.phase_margin_deg, self.corner_ratio)


@functools.lru_cache(maxsize=64)
def designed(gains: CompensatorGains, h: float) -> Compensator:
    """The compensator ``gains`` specify for their joint at h (s), designed once per pair.

    Raises
    ------
    GainError
        No joint in ``gains``, or specifications the design refuses (the message names them).
    """
    plant = gains.model(h)  # GainError if the gains name no joint
    try:
        return gains.design(plant)
    except DesignError as error:
        raise GainError(f"{gains.LAW} gains of joint {gains.joint}: {error}") from error


class CompensatorLaw(ClampedLaw[CompensatorGains]):
    """A designed compensator D(z) stepped as its difference equation, clamped (§4.2).

    u(k) = b0·e(k) + b1·e(k−1) + b2·e(k−2) − a1·u(k−1) − a2·u(k−2), with
    D(z) = (b0 + b1·z⁻¹ + b2·z⁻²)/(1 + a1·z⁻¹ + a2·z⁻²) from :func:`designed`.

    Parameters
    ----------
    gains : CompensatorGains
        The specifications, with their joint (:class:`LeadGains`, :class:`LagGains`,
        :class:`LagLeadGains`); the law's name is theirs (``"lead"``, ``"lag"`` or
        ``"lag_lead"``).
    h : float
        Sampling interval (s), > 0; the design is redone for it.
    u_limit : float
        Output clamp (V), > 0: u(k) is limited to [−u_limit, u_limit].

    Notes
    -----
    The stored u(k−1), u(k−2) are the *clamped* outputs, so the lag's near-integrator
    (pole ≈ 0.99) cannot wind up while the output sits on a rail; unclamped, the law is exactly
    D(z). After :meth:`reset` every stored error and output is 0. ``reference.qd`` and
    ``reference.qdd`` are not used, but a non-finite one still makes :meth:`step` return NaN
    (see :meth:`puma_dsp.laws.base.ControlLaw.step`).
    """

    __slots__ = (
        "_a1",
        "_a2",
        "_b0",
        "_b1",
        "_b2",
        "_compensator",
        "_e1",
        "_e2",
        "_u1",
        "_u2",
    )

    def __init__(
        self, gains: CompensatorGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        self._compensator = designed(gains, self._h)
        b, a = self._compensator.z_plane()
        padding = [0.0] * (3 - len(a))
        self._b0, self._b1, self._b2 = [float(c) for c in b] + padding
        _, self._a1, self._a2 = [float(c) for c in a] + padding
        self._e1 = self._e2 = self._u1 = self._u2 = 0.0

    @property
    def compensator(self) -> Compensator:
        """The design: K, the networks, D(w) and D(z)."""
        return self._compensator

    @property
    def coefficients(self) -> tuple[tuple[float, float, float], tuple[float, float]]:
        """((b0, b1, b2) in V/rad, (a1, a2)) of the difference equation."""
        return (self._b0, self._b1, self._b2), (self._a1, self._a2)

    def reset(self) -> None:
        """Return to the zero state: e(k−1) = e(k−2) = u(k−1) = u(k−2) = 0."""
        self._e1 = self._e2 = self._u1 = self._u2 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of the difference equation: the clamped voltage (V), or NaN."""
        e = reference.q - measurement
        if not (isfinite(e) and isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        u1 = self._u1
        e1 = self._e1
        u = self._b0 * e + self._b1 * e1 + self._b2 * self._e2 - self._a1 * u1 - self._a2 * self._u2
        u = clamp(u, self._limit)
        if isnan(u):  # inf − inf from errors near 1e300 rad: keep the state finite
            return nan
        self._u2 = u1
        self._u1 = u
        self._e2 = e1
        self._e1 = e
        return u


__all__ = [
    "SPEC_A",
    "SPEC_B",
    "CompensatorGains",
    "CompensatorLaw",
    "LagGains",
    "LagLeadGains",
    "LeadGains",
    "designed",
]
