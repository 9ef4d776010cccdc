"""Adaptive predictive control, thesis §5.5: the predictive laws of §4.4 made adaptive.

* ``gain_scheduled`` (§5.5.2, :class:`GainScheduledLaw`): the Monoreg law on the joint's fixed
  ZOH model with α and H switched along the trajectory by Table 5.2
  (``puma_dsp/data/monoreg_schedule.yaml``); no estimation ("this type of adaptive algorithm
  contains no parameter estimation technique", §5.5).
* ``adaptive_monoreg`` (§5.5.1, :class:`AdaptiveMonoregLaw`): eq. (5.90), the Monoreg law
  redesigned every sample on the joint model identified online.
* ``adaptive_output_feedback`` (§5.5.3, :class:`AdaptiveOutputFeedbackLaw`): eq. (5.91), the
  inverse-model law of §4.4.2 (with its mismatch line) redesigned every sample on the estimate.

The designs are the fixed laws' own, in floats (:mod:`puma_dsp.design.predictive`: 5-10 µs per
redesign with its checks), so every sample's estimate is designed on, as the thesis does, with
no redesign interval: a whole step measures 20-26 µs median (RLS on 4-6 parameters is most of
it; the fixed laws take 1-3 µs).

Identification (:class:`IncrementIdentifier`)
---------------------------------------------
The joint's integrator is known (the angle is the integral of the speed), so the model is
identified in increments, Δy(k) = y(k) − y(k−1):

    Δy(k) = −c1·Δy(k−1) [− c2·Δy(k−2)] + n1·u(k−1) + n2·u(k−2) [+ n3·u(k−3)] + h,

the bracketed terms for ``order`` 3. That is σ(z) = (z − 1)·σ'(z), σ'(z) = z + c1 (order 2) or
z² + c1·z + c2 (order 3), δ(z) = n1·z + n2 (order 2) or n1·z² + n2·z + n3. h is the forcing
term of MRLS (eq. 5.10-5.12): it absorbs gravity (joint 2 holds ≈ 13.7 V at q = 0), which a
plain ARX would bend the other parameters to explain. The regression is run on the speeds
v(k) = Δy(k)/h_s (rad/s, h_s the sampling interval), so θ = (c1[, c2], g1, g2[, g3], w) with
g = n/h_s (rad/(V·s)) and w = h/h_s (rad/s): in rad per sample the Δy regressors are ~1e-4,
their parameters' covariance must grow to ~1e6 for the estimate to converge, and RLS's
covariance bound (trace ≤ 10·n·p0) would hold them near θ0. It runs on the
:class:`~puma_dsp.identification.models.ArxEstimator` (na = order − 1, nb = order, forcing),
with P(0) = p0·I (the thesis: 1000) and eq. (5.9)'s forgetting schedule, μ(0) = 0.95 rising as
μ(k) = 0.95·μ(k−1) + 0.05·μ∞ to the gain ``forgetting`` μ∞.

Departures from the printed text: §5.5.1.1 identifies (b1·z + b0)/(z² + a1·z + a0) with both
poles free (its a/b letters are swapped against §4.4's, where b is the denominator, as here);
with the integrator free the estimate wanders across 1 and the offset h cannot be told from
(1 + Σb)·y at rest. θ0 is the joint's model: order 3 its ZOH model exactly, order 2 that model
reduced (:func:`~puma_dsp.design.adaptive_pid.reduced_model`: the fast pole dropped).

Fallback
--------
A new estimate is designed on only if it is plausible and its design is sound: σ' Schur stable
(no pole besides the integrator on or outside the unit circle), δ(1) > 0 (a positive volt
drives the joint forward), a finite design with P > 0 (Monoreg) or a positive inverse gain
(output feedback), and a closed loop on the estimate that is Schur stable
(:func:`~puma_dsp.design.predictive.monoreg_characteristic`,
:func:`~puma_dsp.design.predictive.rst_characteristic`). Otherwise the last good design stays
in use, :attr:`fallbacks` counts it and :attr:`fault` describes it until :meth:`reset`.

Inputs
------
A non-finite measurement or reference field, or one beyond
:data:`~puma_dsp.laws.adaptive_pid.INPUT_LIMIT` (1e6 rad) in magnitude, returns NaN and leaves
every state (history, estimator, design) exactly as it was. After :meth:`reset` a law assumes
the joint has rested, with 0 V applied, at the angle its first step measures (as the fixed laws
do); the estimator's first update comes once its regressor holds measured samples.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import field
from importlib import resources
from math import isfinite, nan
from operator import mul
from typing import ClassVar, NamedTuple, TypeVar

import yaml

from puma_dsp.design.adaptive_pid import reduced_model
from puma_dsp.design.predictive import (
    Den,
    InverseModelTerms,
    MonoregPolynomials,
    Num,
    inverse_model_terms,
    monoreg_characteristic,
    monoreg_polynomials,
    rst_characteristic,
    schur_stable,
    third_order,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, gain
from puma_dsp.identification.models import ArxEstimator
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings
from puma_dsp.laws.adaptive_pid import INPUT_LIMIT
from puma_dsp.laws.base import ClampedLaw, FallsBack, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains

FORGETTING_START = 0.95
"""μ(0) of eq. (5.9)'s schedule (the printed "μ(0) equal to zero" would divide P by zero)."""

FORGETTING_RATE = 0.95
"""ρ of eq. (5.9), μ(k) = ρ·μ(k−1) + (1 − ρ)·μ∞."""

ORDERS = (2, 3)
"""The model orders the adaptive laws identify."""


def _fmt(values: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


def _usable(measurement: float, reference: Reference) -> bool:
    q = reference.q
    return (
        isfinite(measurement) and isfinite(q) and isfinite(reference.qd)
        and isfinite(reference.qdd) and abs(measurement) <= INPUT_LIMIT and abs(q) <= INPUT_LIMIT
    )


# -- Table 5.2 -----------------------------------------------------------------------------------


class ScheduleRow(NamedTuple):
    """One row of the gain schedule: for ``share`` of the trajectory time use α and H."""

    share: float
    alpha: float
    horizon: int


def _schedule_number(law: str, row: int, name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not isfinite(value):
        raise GainError(f"{law} schedule row {row} {name} is {value!r}; it must be a number")
    return float(value)


def check_schedule(law: str, rows: object) -> tuple[ScheduleRow, ...]:
    """The rows as :class:`ScheduleRow` s, or GainError naming the bad row and value: every share
    > 0 with a sum of 1 (to 1e-9), 0 < α < 1, H a whole number ≥ 1."""
    if not isinstance(rows, Sequence) or isinstance(rows, str) or not rows:
        raise GainError(f"{law} schedule is {rows!r}; it must be a non-empty list of rows")
    checked = []
    for i, row in enumerate(rows, 1):
        if isinstance(row, ScheduleRow):
            values: dict[str, object] = row._asdict()
        elif isinstance(row, dict):
            values = row
        else:
            raise GainError(f"{law} schedule row {i} is {row!r}; it needs share, alpha, horizon")
        if set(values) != set(ScheduleRow._fields):
            raise GainError(
                f"{law} schedule row {i} has keys {sorted(values)}; it needs share, alpha, horizon"
            )
        share, alpha, horizon = (
            _schedule_number(law, i, name, values[name]) for name in ScheduleRow._fields
        )
        if not share > 0.0:
            raise GainError(f"{law} schedule row {i} share is {share!r}; it must be > 0")
        if not 0.0 < alpha < 1.0:
            raise GainError(
                f"{law} schedule row {i} alpha is {alpha!r} per sample; it must lie strictly "
                f"between 0 and 1"
            )
        if not (float(horizon).is_integer() and horizon >= 1):
            raise GainError(
                f"{law} schedule row {i} horizon is {horizon!r} samples; it must be a whole "
                f"number ≥ 1"
            )
        checked.append(ScheduleRow(share, alpha, int(horizon)))
    total = math.fsum(row.share for row in checked)
    if abs(total - 1.0) > 1e-9:
        raise GainError(f"{law} schedule shares add up to {total!r}; they must add up to 1")
    return tuple(checked)


@functools.cache
def table_5_2() -> tuple[ScheduleRow, ...]:
    """Table 5.2 (§5.5.2.1), from ``puma_dsp/data/monoreg_schedule.yaml``."""
    text = resources.files("puma_dsp").joinpath("data/monoreg_schedule.yaml").read_text("utf-8")
    document = yaml.safe_load(text)
    return check_schedule("gain_scheduled", document.get("rows") if document else None)


# -- gains ---------------------------------------------------------------------------------------


_ORDERS = tuple((float(order), "") for order in ORDERS)


class AdaptiveMonoregGains(ModelGains):
    """Tuning of the adaptive Monoreg law (§5.5.1)."""

    LAW: ClassVar[str] = "adaptive_monoreg"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.47")
    """The reference trajectory's decay per sample α."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 4.48")
    """The coincidence horizon H."""
    order: float = gain(positive=True, choices=_ORDERS, source="§5.5.1.1")
    """The identified model's order: 2 (the thesis) or 3 (the joint's ZOH model)."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I (the thesis: 1000)."""
    forgetting: float = gain(positive=True, at_most=1.0, source="eq. 5.9")
    """μ∞, the forgetting factor eq. (5.9)'s schedule rises to from 0.95."""


class AdaptiveOutputFeedbackGains(ModelGains):
    """Tuning of the adaptive output-feedback law (§5.5.3)."""

    LAW: ClassVar[str] = "adaptive_output_feedback"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.69")
    """The reference trajectory's decay per sample α (the thesis: ≥ 0.97)."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 5.91")
    """H (eq. 5.91: 4)."""
    window: float = gain("samples", positive=True, whole=2, source="§4.4.2.1")
    """N, the mismatch line's length (as the fixed law)."""
    order: float = gain(positive=True, choices=_ORDERS, source="§5.5.1.1")
    """The identified model's order: 2 or 3."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I."""
    forgetting: float = gain(positive=True, at_most=1.0, source="eq. 5.9")
    """μ∞ of eq. (5.9)'s forgetting schedule."""


class GainScheduledGains(ModelGains):
    """Tuning of the gain-scheduled Monoreg law (§5.5.2)."""

    LAW: ClassVar[str] = "gain_scheduled"

    duration: float = gain("s", positive=True, source="Table 5.2")
    """The trajectory time T the schedule's shares are fractions of."""
    schedule: tuple[ScheduleRow, ...] = field(default_factory=table_5_2, kw_only=True)
    """Not a gain: the rows (share, α, H); Table 5.2 by default."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "schedule", check_schedule(self.LAW, self.schedule))


# -- identification ------------------------------------------------------------------------------


class IdentifiedModel(NamedTuple):
    """σ(q)·y = δ(q)·u + offset, padded to third order (:func:`~puma_dsp.design.predictive.
    third_order`); offset in rad per sample."""

    den: Den
    num: Num
    offset: float


def prior_model(gains: ModelGains, h: float, order: int) -> IdentifiedModel:
    """θ0's model: the joint's ZOH model (order 3) or its reduction to second order (order 2),
    with no offset."""
    model = gains.model(h)
    if order == 3:
        den, num = third_order(model.den, model.num)
    else:
        a1, a0, b1, b0 = reduced_model(model)
        den, num = third_order((1.0, a1, a0), (b1, b0))
    return IdentifiedModel(den, num, 0.0)


class IncrementIdentifier:
    """The joint's model identified online in increments (see the module notes).

    θ = (c1[, c2], g1, g2[, g3], w): σ'(z) = z + c1 or z² + c1·z + c2, δ(z)/h_s with h_s the
    sampling interval (rad/(V·s)), and the offset per second w (rad/s).

    Parameters
    ----------
    prior : IdentifiedModel
        θ0's model; it must have an integrator (σ(1) = 0, as the joint models do).
    order : int
        2 or 3.
    h : float
        The sampling interval (s) the increments are divided by.
    p0 : float
        P(0) = p0·I.
    forgetting : float
        μ∞ of eq. (5.9)'s schedule.
    """

    __slots__ = ("_arx", "_h", "_order", "_rate")

    def __init__(
        self, prior: IdentifiedModel, order: int, h: float, p0: float, forgetting: float
    ) -> None:
        _, b1, b2, _ = prior.den
        c1 = b1 + 1.0  # σ'(z) = σ(z)/(z − 1) by synthetic division
        c2 = b2 + c1
        rate = 1.0 / h
        g1, g2, g3 = (n * rate for n in prior.num)
        w = prior.offset * rate
        theta0 = (c1, g1, g2, w) if order == 2 else (c1, c2, g1, g2, g3, w)
        self._order = order
        self._h = h
        self._rate = rate
        self._arx = ArxEstimator(
            order - 1, order, forcing=True,
            forgetting=Forgetting(FORGETTING_START, forgetting, FORGETTING_RATE),
            settings=RlsSettings(p0=p0), theta0=theta0,
        )

    @property
    def arx(self) -> ArxEstimator:
        """The ARX estimator on the speeds Δy/h (θ = (c1[, c2], g1, g2[, g3], w))."""
        return self._arx

    @property
    def rls(self) -> Rls:
        """The RLS underneath."""
        return self._arx.rls

    def reset(self) -> None:
        """Back to θ0 and P(0), with no history."""
        self._arx.reset()

    def observe(self, dy: float, applied: float) -> None:
        """Take Δy(k) = y(k) − y(k−1) (rad) and u(k−1) (V)."""
        self._arx.update(dy * self._rate, applied)

    def model(self, theta: Sequence[float]) -> IdentifiedModel:
        """The model σ = (z − 1)·σ' of θ, padded to third order (δ and the offset per sample)."""
        h = self._h
        if self._order == 2:
            c1, g1, g2, w = theta
            return IdentifiedModel((1.0, c1 - 1.0, -c1, 0.0), (g1 * h, g2 * h, 0.0), w * h)
        c1, c2, g1, g2, g3, w = theta
        return IdentifiedModel((1.0, c1 - 1.0, c2 - c1, -c2), (g1 * h, g2 * h, g3 * h), w * h)

    def implausible(self, theta: Sequence[float]) -> str:
        """"" if θ can be a joint (σ' Schur stable, δ(1) > 0), else why not (a phrase)."""
        if self._order == 2:
            c1, g1, g2, _ = theta
            stable, gain = abs(c1) < 1.0, g1 + g2
        else:
            c1, c2, g1, g2, g3, _ = theta
            stable, gain = abs(c2) < 1.0 and abs(c1) < 1.0 + c2, g1 + g2 + g3
        if not stable:
            return "has a pole besides the integrator on or outside the unit circle"
        if not gain > 0.0:
            return f"has a non-positive gain δ(1)/h = {gain:.4g} rad/(V·s)"
        return ""


def monoreg_on(model: IdentifiedModel, alpha: float, horizon: int) -> MonoregPolynomials | str:
    """The Monoreg law (eq. 4.63) designed on ``model``, or why it is refused (a phrase): P ≤ 0
    or non-finite gains, or a closed loop on the model that is not Schur stable."""
    poly = monoreg_polynomials(model.den, model.num, alpha, horizon)
    if not (poly.kr > 0.0 and isfinite(sum(poly))):
        return "gives no Monoreg design (P ≤ 0 or non-finite gains)"
    if not schur_stable(monoreg_characteristic(model.den, model.num, poly)):
        return "gives an unstable closed loop"
    return poly


def inverse_model_on(model: IdentifiedModel, alpha: float, horizon: int) -> InverseModelTerms | str:
    """The inverse model (eq. 4.64-4.68) of ``model``, or why it is refused (a phrase): a
    non-positive or non-finite inverse gain, or a closed loop on the model (no mismatch, so
    y_m = y) that is not Schur stable: gain·u(k) + pu1·u(k−1) + pu2·u(k−2) =
    (ty + py0)·y(k) + py1·y(k−1) + py2·y(k−2) + tc·Cp."""
    terms = inverse_model_terms(model.den, model.num, alpha, horizon)
    if not (terms.gain > 0.0 and isfinite(terms.ty + terms.tc + terms.gain)):
        return f"gives an inverse model with a non-positive gain {terms.gain:.4g} rad/V"
    py0, py1, py2 = terms.past_y
    closed = rst_characteristic(
        model.den, model.num, (terms.gain, *terms.past_u), (-(terms.ty + py0), -py1, -py2)
    )
    if not schur_stable(closed):
        return "gives an unstable closed loop"
    return terms


# -- the laws ------------------------------------------------------------------------------------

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
        if not _usable(measurement, reference):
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


class AdaptiveMonoregLaw(FallsBack, _PolynomialMonoreg[AdaptiveMonoregGains]):
    """The adaptive Monoreg law, eq. (5.90): identify, redesign eq. (4.63), apply.

    Each sample: (1) the estimator takes Δy(k) and u(k−1); (2) if the estimate changed, the
    Monoreg law is designed on it (:func:`~puma_dsp.design.predictive.monoreg_polynomials`:
    C·A^H and P from H steps of the model's free response, the thesis's per-sample
    "(A^H − I)"), with the estimated offset h cancelled over the horizon (kh·h); a design
    that fails the checks of the module notes keeps the last good one; (3)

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

    __slots__ = ("_fallbacks", "_fault", "_identifier", "_initial", "_model", "_theta")

    def __init__(
        self, gains: AdaptiveMonoregGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        order = int(gains.order)
        prior = prior_model(gains, self._h, order)
        self._identifier = IncrementIdentifier(prior, order, self._h, gains.p0, gains.forgetting)
        theta = self._identifier.rls.theta
        design = self._design(theta)
        if isinstance(design, str):
            raise GainError(
                f"{gains.LAW} design on joint {gains.joint}'s model with alpha = {gains.alpha!r},"
                f" horizon = {gains.horizon!r} fails: it {design}"
            )
        self._initial = (theta, self._identifier.model(theta), design)
        self._theta, self._model, self._poly = self._initial
        self._clear_fallbacks()

    @property
    def estimator(self) -> Rls:
        """The RLS estimator (its ``health`` feeds the DSP's diagnostics)."""
        return self._identifier.rls

    @property
    def identifier(self) -> IncrementIdentifier:
        """The increment-model identifier around :attr:`estimator`."""
        return self._identifier



    @property
    def model(self) -> IdentifiedModel:
        """The model the design in use was made on."""
        return self._model

    @property
    def design(self) -> MonoregPolynomials:
        """The design in use."""
        return self._poly

    def _design(self, theta: Sequence[float]) -> MonoregPolynomials | str:
        why = self._identifier.implausible(theta)
        if why:
            return why
        gains = self._gains
        return monoreg_on(self._identifier.model(theta), gains.alpha, int(gains.horizon))

    def reset(self) -> None:
        """Back to θ0, its design and no fault; the next step starts at rest."""
        self._forget()
        self._identifier.reset()
        self._theta, self._model, self._poly = self._initial
        self._clear_fallbacks()

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (5.90): the clamped voltage (V), or NaN for unusable inputs."""
        if not _usable(measurement, reference):
            return nan
        y = measurement
        if self._rest:
            self._y1 = self._y2 = y
            self._identifier.observe(0.0, 0.0)  # at rest: Δy = 0 under 0 V
        else:
            self._identifier.observe(y - self._y1, self._u1)
            theta = self._identifier.rls.theta
            if theta != self._theta:
                self._theta = theta
                design = self._design(theta)
                if isinstance(design, str):
                    self._fall_back(
                        f"estimate θ = {_fmt(theta)} {design}; keeping the last good gains"
                    )
                else:
                    self._model = self._identifier.model(theta)
                    self._poly = design
        return self._control(y, reference.q, self._poly, self._model.offset)


class AdaptiveOutputFeedbackLaw(FallsBack, ClampedLaw[AdaptiveOutputFeedbackGains]):
    """The adaptive output-feedback law, eq. (5.91): identify, redesign §4.4.2's law, apply.

    Each sample the estimator takes Δy(k) and u(k−1); a changed estimate that passes the checks
    of the module notes replaces the internal model and the inverse model
    (:func:`~puma_dsp.design.predictive.inverse_model_terms`; for H = 4, eq. 5.91's
    u(k) = {y(k+4) + b1·y(k+3) + b2·y(k+2) + b3·y(k+1)}/(a1 + a2 + a3) on the reference
    trajectory). Then, as :class:`~puma_dsp.laws.predictive.OutputFeedbackLaw` (which it equals
    for a model that does not change), the internal model gives y_m(k) (with the estimated
    offset h), the mismatch ε(k) = y(k) − y_m(k) is fitted by a least-squares line over the last
    N samples, and

        gain·u(k) = ty·y(k) + tc·Cp − Σ_i b_(H−i)·ε̂(k+i) + Σ py·y_m − Σ pu·u − h,

    clamped.

    Parameters
    ----------
    gains : AdaptiveOutputFeedbackGains
        α, H, N, the estimator's order, P0 and μ∞, and the joint.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.

    Raises
    ------
    GainError
        The design on θ0 fails the checks (e.g. α below the model's slow pole: the H ≥ 4 law's
        gain −α·σ(α)/δ(1) turns negative).
    """

    __slots__ = (
        "_centre", "_fallbacks", "_fault", "_identifier", "_initial", "_model", "_rest",
        "_slopes", "_terms", "_theta", "_u", "_window", "_y1", "_ym",
    )

    def __init__(
        self,
        gains: AdaptiveOutputFeedbackGains,
        h: float = DEFAULT_H,
        u_limit: float = DEFAULT_U_LIMIT,
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        order = int(gains.order)
        prior = prior_model(gains, self._h, order)
        self._identifier = IncrementIdentifier(prior, order, self._h, gains.p0, gains.forgetting)
        n = int(gains.window)
        centred = [(n - 1) / 2.0 - m for m in range(n)]  # ε(k − m) sits at time −m
        spread = math.fsum(c * c for c in centred)
        self._slopes = tuple(c / spread for c in centred)  # slope = Σ_m slopes[m]·ε(k − m)
        theta = self._identifier.rls.theta
        terms = self._design(theta)
        if isinstance(terms, str):
            raise GainError(
                f"{gains.LAW} design on joint {gains.joint}'s model with alpha = {gains.alpha!r},"
                f" horizon = {gains.horizon!r} fails: it {terms}"
            )
        self._initial = (theta, self._identifier.model(theta), terms)
        self._theta, self._model, self._terms = self._initial
        self._centre = self._centre_of(terms)
        self._ym = (0.0, 0.0, 0.0)  # y_m(k), y_m(k−1), y_m(k−2) once stepped
        self._u = (0.0, 0.0, 0.0)  # u(k−1), u(k−2), u(k−3)
        self._window = (0.0,) * n  # ε(k−1) … ε(k−N)
        self._y1 = 0.0
        self._rest = True
        self._clear_fallbacks()

    @property
    def estimator(self) -> Rls:
        """The RLS estimator (its ``health`` feeds the DSP's diagnostics)."""
        return self._identifier.rls

    @property
    def identifier(self) -> IncrementIdentifier:
        """The increment-model identifier around :attr:`estimator`."""
        return self._identifier



    @property
    def model(self) -> IdentifiedModel:
        """The internal model in use."""
        return self._model

    @property
    def design(self) -> InverseModelTerms:
        """The inverse model in use."""
        return self._terms

    def _centre_of(self, terms: InverseModelTerms) -> float:
        return terms.lead + terms.level * (len(self._slopes) - 1) / 2.0

    def _design(self, theta: Sequence[float]) -> InverseModelTerms | str:
        why = self._identifier.implausible(theta)
        if why:
            return why
        gains = self._gains
        return inverse_model_on(self._identifier.model(theta), gains.alpha, int(gains.horizon))

    def reset(self) -> None:
        """Back to θ0, its design and no fault; the next step starts at rest."""
        self._identifier.reset()
        self._theta, self._model, self._terms = self._initial
        self._centre = self._centre_of(self._terms)
        self._ym = (0.0, 0.0, 0.0)
        self._u = (0.0, 0.0, 0.0)
        self._window = (0.0,) * len(self._slopes)
        self._y1 = 0.0
        self._rest = True
        self._clear_fallbacks()

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (5.91) with compensation: the clamped voltage (V), or NaN."""
        if not _usable(measurement, reference):
            return nan
        y = measurement
        u1, u2, u3 = self._u
        if self._rest:
            self._identifier.observe(0.0, 0.0)  # at rest: Δy = 0 under 0 V
            ym = ym1 = ym2 = y
        else:
            self._identifier.observe(y - self._y1, u1)
            theta = self._identifier.rls.theta
            if theta != self._theta:
                self._theta = theta
                terms = self._design(theta)
                if isinstance(terms, str):
                    self._fall_back(
                        f"estimate θ = {_fmt(theta)} {terms}; keeping the last good gains"
                    )
                else:
                    self._model = self._identifier.model(theta)
                    self._terms = terms
                    self._centre = self._centre_of(terms)
            (_, b1, b2, b3), (a1, a2, a3), offset = self._model
            ym0, ym1, ym2 = self._ym
            ym = -b1 * ym0 - b2 * ym1 - b3 * ym2 + a1 * u1 + a2 * u2 + a3 * u3 + offset
            ym1, ym2 = ym0, ym1
        window = (y - ym, *self._window[:-1])
        terms = self._terms
        fitted = (terms.level * sum(window) / len(window)
                  + self._centre * sum(map(mul, self._slopes, window)))
        py0, py1, py2 = terms.past_y
        pu1, pu2 = terms.past_u
        u = clamp(
            (terms.ty * y + terms.tc * reference.q - fitted + py0 * ym + py1 * ym1 + py2 * ym2
             - pu1 * u1 - pu2 * u2 - self._model.offset) / terms.gain,
            self._limit,
        )
        self._ym = (ym, ym1, ym2)
        self._u = (u, u1, u2)
        self._window = window
        self._y1 = y
        self._rest = False
        return u


__all__ = [
    "FORGETTING_RATE",
    "FORGETTING_START",
    "ORDERS",
    "AdaptiveMonoregGains",
    "AdaptiveMonoregLaw",
    "AdaptiveOutputFeedbackGains",
    "AdaptiveOutputFeedbackLaw",
    "GainScheduledGains",
    "GainScheduledLaw",
    "IdentifiedModel",
    "IncrementIdentifier",
    "ScheduleRow",
    "check_schedule",
    "inverse_model_on",
    "monoreg_on",
    "prior_model",
    "table_5_2",
]
