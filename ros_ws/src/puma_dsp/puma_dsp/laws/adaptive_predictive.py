"""What the adaptive predictive laws of thesis §5.5 share: the estimator's orders, θ0, inputs.

The laws are the predictive laws of §4.4 made adaptive, redesigned on every sample's estimate
with the fixed laws' own designs (:mod:`puma_dsp.design.predictive`):

* ``adaptive_monoreg`` (§5.5.1, eq. 5.90) and ``gain_scheduled`` (§5.5.2, Table 5.2, no
  estimation): :mod:`puma_dsp.laws.adaptive_monoreg`;
* ``adaptive_output_feedback`` (§5.5.3, eq. 5.91): :mod:`puma_dsp.laws.adaptive_output_feedback`.

The estimating laws identify the joint in increments
(:class:`~puma_dsp.identification.increments.IncrementIdentifier`), starting from θ0 =
:func:`prior_model`: order 3 the joint's ZOH model exactly, order 2 that model reduced
(:func:`~puma_dsp.design.adaptive_pid.reduced_model`: the fast pole dropped).

A new estimate is designed on only if it is plausible and its design is sound: σ' Schur stable
(no pole besides the integrator on or outside the unit circle), δ(1) > 0 (a positive volt
drives the joint forward), a finite design with P > 0 (Monoreg) or a positive inverse gain
(output feedback), and a closed loop on the estimate that is Schur stable. Otherwise the last
good design stays in use, ``fallbacks`` counts it and ``fault`` describes it until ``reset``.

A non-finite measurement or reference field, or one beyond :data:`~puma_dsp.laws.base.
INPUT_LIMIT` (1e6 rad) in magnitude, returns NaN and leaves every state (history, estimator,
design) exactly as it was (:func:`usable`). After ``reset`` a law assumes the joint has rested,
with 0 V applied, at the angle its first step measures (as the fixed laws do); the
estimator's first update comes once its regressor holds measured samples.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import isfinite
from typing import ClassVar, Generic, Protocol, TypeVar

from puma_description.linear import DiscreteModel
from puma_dsp.design.adaptive_pid import reduced_model
from puma_dsp.design.predictive import third_order
from puma_dsp.gains import GainError
from puma_dsp.identification.increments import IdentifiedModel, IncrementIdentifier
from puma_dsp.identification.rls import Rls
from puma_dsp.laws.base import INPUT_LIMIT, FallsBack, Reference, estimate_text

DesignT = TypeVar("DesignT")


class EstimatingGains(Protocol):
    """The gains every estimating law has: its design's α and H, and the estimator's order,
    P0 and μ∞, beside :class:`~puma_dsp.laws.model_gains.ModelGains`' joint."""

    LAW: ClassVar[str]

    @property
    def joint(self) -> int | None: ...
    @property
    def alpha(self) -> float: ...
    @property
    def horizon(self) -> float: ...
    @property
    def order(self) -> float: ...
    @property
    def p0(self) -> float: ...
    @property
    def forgetting(self) -> float: ...
    def model(self, h: float) -> DiscreteModel: ...

ORDERS = (2, 3)
"""The model orders the adaptive laws identify."""

ORDER_CHOICES = tuple((float(order), "") for order in ORDERS)
"""The values of the gain ``order`` (:func:`puma_dsp.gains.gain`'s ``choices``)."""


def usable(measurement: float, reference: Reference) -> bool:
    """True if the measurement and every reference field are finite, and the measurement and
    the setpoint are within :data:`~puma_dsp.laws.base.INPUT_LIMIT`."""
    q = reference.q
    return (
        isfinite(measurement) and isfinite(q) and isfinite(reference.qd)
        and isfinite(reference.qdd) and abs(measurement) <= INPUT_LIMIT and abs(q) <= INPUT_LIMIT
    )


def prior_model(gains: EstimatingGains, h: float, order: int) -> IdentifiedModel:
    """θ0's model: the joint's ZOH model (order 3) or its reduction to second order (order 2),
    with no offset."""
    model = gains.model(h)
    if order == 3:
        den, num = third_order(model.den, model.num)
    else:
        a1, a0, b1, b0 = reduced_model(model)
        den, num = third_order((1.0, a1, a0), (b1, b0))
    return IdentifiedModel(den, num, 0.0)


class Redesigns(FallsBack, Generic[DesignT]):
    """Mixin of an estimating law: identify the joint, redesign on each changed estimate, keep
    the last good design when the new one fails (eqs. 5.90, 5.91).

    The law calls :meth:`_start_identifier` from its ``__init__``, :meth:`_identify` each sample
    after the first, :meth:`_restart_identifier` from ``reset``, and gives :meth:`_design_on`,
    its design on an identified model (or the sentence why there is none). (No ``__slots__``
    here: the laws keep ``_identifier``, ``_initial``, ``_theta``, ``_model`` and ``_in_use``
    in their own.)
    """

    _identifier: IncrementIdentifier
    _initial: tuple[tuple[float, ...], IdentifiedModel, DesignT]
    _theta: tuple[float, ...]
    _model: IdentifiedModel
    _in_use: DesignT

    def _design_on(self, model: IdentifiedModel) -> DesignT | str:
        raise NotImplementedError

    def _start_identifier(self, gains: EstimatingGains, h: float) -> None:
        """The identifier from θ0 (:func:`prior_model`, ``gains.order``, ``p0``, ``forgetting``)
        and the design on it; :class:`~puma_dsp.gains.GainError` if that design fails."""
        order = int(gains.order)
        self._identifier = IncrementIdentifier(
            prior_model(gains, h, order), order, h, gains.p0, gains.forgetting
        )
        theta = self._identifier.rls.theta
        design = self._design(theta)
        if isinstance(design, str):
            raise GainError(
                f"{gains.LAW} design on joint {gains.joint}'s model with alpha = {gains.alpha!r},"
                f" horizon = {gains.horizon!r} fails: it {design}"
            )
        self._initial = (theta, self._identifier.model(theta), design)
        self._restart_identifier()

    def _restart_identifier(self) -> None:
        """Back to θ0 and its design, no fallback."""
        self._identifier.reset()
        self._theta, self._model, self._in_use = self._initial
        self._clear_fallbacks()

    def _design(self, theta: Sequence[float]) -> DesignT | str:
        why = self._identifier.implausible(theta)
        if why:
            return why
        return self._design_on(self._identifier.model(theta))

    def _identify(self, dy: float, u1: float) -> bool:
        """One estimator update on Δy(k) (rad) and u(k−1) (V), and the redesign if the estimate
        changed; True if a new design (and model) is now in use."""
        self._identifier.observe(dy, u1)
        theta = self._identifier.rls.theta
        if theta == self._theta:
            return False
        self._theta = theta
        design = self._design(theta)
        if isinstance(design, str):
            self._fall_back(
                f"estimate θ = {estimate_text(theta)} {design}; keeping the last good gains"
            )
            return False
        self._model = self._identifier.model(theta)
        self._in_use = design
        return True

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
    def design(self) -> DesignT:
        """The design in use."""
        return self._in_use


__all__ = ["ORDERS", "ORDER_CHOICES", "EstimatingGains", "Redesigns", "prior_model", "usable"]
