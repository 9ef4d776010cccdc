"""Adaptive and gain-scheduled Monoreg predictive control (thesis §5.5.1, §5.5.2).

* ``gain_scheduled`` (§5.5.2, :class:`GainScheduledLaw`): the Monoreg law of §4.4.1 on the
  joint's fixed ZOH model with α and H switched along the trajectory by Table 5.2
  (:mod:`puma_dsp.laws.schedule`); no estimation ("this type of adaptive algorithm contains no
  parameter estimation technique", §5.5).
* ``adaptive_monoreg`` (§5.5.1, :class:`AdaptiveMonoregLaw`): eq. (5.90), the Monoreg law
  redesigned every sample on the joint model identified online.

Both step eq. (4.63) as one difference equation on the measured angles and applied volts; what
the adaptive laws share (θ0, the checks on an estimate, the inputs refused) is in
:mod:`puma_dsp.laws.adaptive_predictive`.
"""

from __future__ import annotations

import math
from dataclasses import field
from math import isfinite, nan
from typing import ClassVar, TypeVar

from puma_dsp.design.predictive import (
    MonoregPolynomials,
    monoreg_characteristic,
    monoreg_polynomials,
    schur_stable,
    third_order,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, gain
from puma_dsp.identification.increments import IdentifiedModel
from puma_dsp.laws.adaptive_predictive import ORDER_CHOICES, Redesigns, usable
from puma_dsp.laws.base import ClampedLaw, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains
from puma_dsp.laws.schedule import ScheduleRow, check_schedule, table_5_2


class GainScheduledGains(ModelGains):
    """Tuning of the gain-scheduled Monoreg law (§5.5.2)."""

    LAW: ClassVar[str] = "gain_scheduled"

    duration: float = gain("s", positive=True, source="Table 5.2", tuning=False)
    """The trajectory time T the schedule's shares are fractions of."""
    schedule: tuple[ScheduleRow, ...] = field(default_factory=table_5_2, kw_only=True)
    """Not a gain: the rows (share, α, H); Table 5.2 by default."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "schedule", check_schedule(self.LAW, self.schedule))


class AdaptiveMonoregGains(ModelGains):
    """Tuning of the adaptive Monoreg law (§5.5.1)."""

    LAW: ClassVar[str] = "adaptive_monoreg"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.47")
    """The reference trajectory's decay per sample α."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 4.48")
    """The coincidence horizon H."""
    order: float = gain(positive=True, choices=ORDER_CHOICES, source="§5.5.1.1")
    """The identified model's order: 2 (the thesis) or 3 (the joint's ZOH model)."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I (the thesis: 1000)."""
    forgetting: float = gain(positive=True, at_most=1.0, source="eq. 5.9")
    """μ∞, the forgetting factor eq. (5.9)'s schedule rises to from 0.95."""


def monoreg_on(model: IdentifiedModel, alpha: float, horizon: int) -> MonoregPolynomials | str:
    """The Monoreg law (eq. 4.63) designed on ``model``, or why it is refused (a phrase): P ≤ 0
    or non-finite gains, or a closed loop on the model that is not Schur stable."""
    poly = monoreg_polynomials(model.den, model.num, alpha, horizon)
    if not (poly.kr > 0.0 and isfinite(sum(poly))):
        return "gives no Monoreg design (P ≤ 0 or non-finite gains)"
    if not schur_stable(monoreg_characteristic(model.den, model.num, poly)):
        return "gives an unstable closed loop"
    return poly


GainsT = TypeVar("GainsT", bound=ModelGains)


class _PolynomialMonoreg(ClampedLaw[GainsT]):
    """Eq. (4.63) as one difference equation (:class:`~puma_dsp.design.predictive.
    MonoregPolynomials`), on the measured angles and the applied volts of the last samples."""

    __slots__ = ("_poly", "_rest", "_u1", "_u2", "_y1", "_y2")

    def __init__(self, name: str, gains: GainsT, h: float, u_limit: float) -> None:
        super().__init__(name, gains, h, u_limit)
        self._y1 = self._y2 = self._u1 = self._u2 = 0.0
        self._rest = True

    def _forget(self) -> None:
        self._y1 = self._y2 = self._u1 = self._u2 = 0.0
        self._rest = True

    def _control(self, y: float, cp: float, poly: MonoregPolynomials, offset: float) -> float:
        """u(k) (V, clamped) from y(k) and Cp; commits the history."""
        y1, y2, u1, u2 = self._y1, self._y2, self._u1, self._u2
        u = clamp(
            poly.kr * cp - poly.s0 * y - poly.s1 * y1 - poly.s2 * y2 - poly.r1 * u1
            - poly.r2 * u2 - poly.kh * offset,
            self._limit,
        )
        self._y1, self._y2, self._u1, self._u2 = y, y1, u, u1
        self._rest = False
        return u


class GainScheduledLaw(_PolynomialMonoreg[GainScheduledGains]):
    """The Monoreg law on the joint's ZOH model with α and H scheduled by time (§5.5.2).

    The law has no clock (time is not an input to ``step``): the time along the trajectory is
    k·h, k the number of steps since construction or :meth:`reset` (0 at the first). The DSP
    resets a law while the brakes are on and steps it from the move's first sample in the
    standard scenarios, so k·h is the trajectory time there; a move that starts later than the
    law's first step (homing, an approach) shifts the schedule by that delay. The reference
    cannot replace the clock: it carries no trajectory duration or start.

    Row i of the schedule applies from the first sample with k·h ≥ (share_1 + … + share_(i−1))·T
    (to 1e-9 of a sample), T the gain ``duration``; the last row stays in use after T. Every
    row's design is made once, in the constructor (the model does not change); switching rows
    keeps the history, which does not depend on α or H, so the law moves between them without
    a reset. A refused (NaN) sample does not advance k.

    The switch is hard, as Table 5.2's: the output jumps when a row takes over (joint 2 on the
    standard move: 39 V at 1.28 s, leaving the (0.1, 3) row's high gains, 19 V at 2.0 s).

    Parameters
    ----------
    gains : GainScheduledGains
        T, the schedule and the joint.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_designs", "_k", "_row", "_starts")

    def __init__(
        self, gains: GainScheduledGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        model = gains.model(self._h)
        den, num = third_order(model.den, model.num)
        self._designs = tuple(
            monoreg_polynomials(den, num, row.alpha, row.horizon) for row in gains.schedule
        )
        starts, elapsed = [], 0.0
        for row in gains.schedule:
            boundary = elapsed * gains.duration / self._h
            starts.append(math.ceil(boundary - 1e-9))
            elapsed += row.share
        self._starts = tuple(starts)
        self._k = 0
        self._row = 0
        self._poly = self._designs[0]

    @property
    def switch_samples(self) -> tuple[int, ...]:
        """The sample k (since reset) at which each row takes over (0 for the first)."""
        return self._starts

    @property
    def tuning(self) -> ScheduleRow:
        """The schedule row the next step uses."""
        return self._gains.schedule[self._next_row()]

    def _next_row(self) -> int:
        row, starts = self._row, self._starts
        while row + 1 < len(starts) and self._k >= starts[row + 1]:
            row += 1
        return row

    def reset(self) -> None:
        """Back to the first row at k = 0; the next step starts at rest at the angle it measures."""
        self._forget()
        self._k = 0
        self._row = 0
        self._poly = self._designs[0]

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.63) with this sample's row: the clamped voltage (V), or NaN."""
        if not usable(measurement, reference):
            return nan
        row = self._next_row()
        if row != self._row:
            self._row = row
            self._poly = self._designs[row]
        y = measurement
        if self._rest:
            self._y1 = self._y2 = y
        self._k += 1
        return self._control(y, reference.q, self._poly, 0.0)


class AdaptiveMonoregLaw(Redesigns[MonoregPolynomials], _PolynomialMonoreg[AdaptiveMonoregGains]):
    """The adaptive Monoreg law, eq. (5.90): identify, redesign eq. (4.63), apply.

    Each sample: (1) the estimator takes Δy(k) and u(k−1); (2) if the estimate changed, the
    Monoreg law is designed on it (:func:`~puma_dsp.design.predictive.monoreg_polynomials`:
    C·A^H and P from H steps of the model's free response, the thesis's per-sample
    "(A^H − I)"), with the estimated offset h cancelled over the horizon (kh·h); a design
    that fails the checks of :mod:`puma_dsp.laws.adaptive_predictive` keeps the last good one; (3)

        u(k) = kr·Cp − s0·y(k) − s1·y(k−1) − s2·y(k−2) − r1·u(k−1) − r2·u(k−2) − kh·h,

    eq. (4.63) with the observable form's states x2, x3 rebuilt from the past by the current
    model (for a model that does not change this is the fixed :class:`~puma_dsp.laws.
    predictive.MonoregLaw` exactly), clamped. Eq. (5.90) prints Cp − S0(k): S0 is the state x1,
    the measured angle y(k).

    Parameters
    ----------
    gains : AdaptiveMonoregGains
        α, H, the estimator's order, P0 and μ∞, and the joint (θ0 from its model).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.

    Raises
    ------
    GainError
        The design on θ0 fails the checks (e.g. H = 1: the model's zero at −2.57 becomes an
        unstable closed-loop pole).
    """

    __slots__ = ("_fallbacks", "_fault", "_identifier", "_in_use", "_initial", "_model", "_theta")

    def __init__(
        self, gains: AdaptiveMonoregGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        self._start_identifier(gains, self._h)

    def _design_on(self, model: IdentifiedModel) -> MonoregPolynomials | str:
        return monoreg_on(model, self._gains.alpha, int(self._gains.horizon))

    def reset(self) -> None:
        """Back to θ0, its design and no fault; the next step starts at rest."""
        self._forget()
        self._restart_identifier()

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (5.90): the clamped voltage (V), or NaN for unusable inputs."""
        if not usable(measurement, reference):
            return nan
        y = measurement
        if self._rest:
            self._y1 = self._y2 = y
            self._identifier.observe(0.0, 0.0)  # at rest: Δy = 0 under 0 V
        else:
            self._identify(y - self._y1, self._u1)
        return self._control(y, reference.q, self._in_use, self._model.offset)


__all__ = [
    "AdaptiveMonoregGains",
    "AdaptiveMonoregLaw",
    "GainScheduledGains",
    "GainScheduledLaw",
    "monoreg_on",
]
