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

from math import isfinite

from puma_dsp.design.adaptive_pid import reduced_model
from puma_dsp.design.predictive import third_order
from puma_dsp.identification.increments import IdentifiedModel
from puma_dsp.laws.base import INPUT_LIMIT, Reference
from puma_dsp.laws.model_gains import ModelGains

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


__all__ = ["ORDERS", "ORDER_CHOICES", "prior_model", "usable"]
