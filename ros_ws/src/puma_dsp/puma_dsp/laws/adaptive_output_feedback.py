"""Adaptive output-feedback predictive control (thesis §5.5.3, eq. 5.91).

The inverse-model law of §4.4.2, with its least-squares mismatch line, redesigned every sample
on the joint model identified online (:class:`AdaptiveOutputFeedbackLaw`); what the adaptive
predictive laws share (θ0, the checks on an estimate, the inputs refused) is in
:mod:`puma_dsp.laws.adaptive_predictive`.
"""

from __future__ import annotations

import math
from math import isfinite, nan
from operator import mul
from typing import ClassVar

from puma_dsp.design.predictive import (
    InverseModelTerms,
    inverse_model_terms,
    rst_characteristic,
    schur_stable,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, gain
from puma_dsp.identification.increments import IdentifiedModel
from puma_dsp.laws.adaptive_predictive import ORDER_CHOICES, Redesigns, usable
from puma_dsp.laws.base import ClampedLaw, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains


class AdaptiveOutputFeedbackGains(ModelGains):
    """Tuning of the adaptive output-feedback law (§5.5.3)."""

    LAW: ClassVar[str] = "adaptive_output_feedback"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.69")
    """The reference trajectory's decay per sample α (the thesis: ≥ 0.97)."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 5.91")
    """H (eq. 5.91: 4)."""
    window: float = gain("samples", positive=True, whole=2, source="§4.4.2.1")
    """N, the mismatch line's length (as the fixed law)."""
    order: float = gain(positive=True, choices=ORDER_CHOICES, source="§5.5.1.1")
    """The identified model's order: 2 or 3."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I."""
    forgetting: float = gain(positive=True, at_most=1.0, source="eq. 5.9")
    """μ∞ of eq. (5.9)'s forgetting schedule."""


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


class AdaptiveOutputFeedbackLaw(
    Redesigns[InverseModelTerms], ClampedLaw[AdaptiveOutputFeedbackGains]
):
    """The adaptive output-feedback law, eq. (5.91): identify, redesign §4.4.2's law, apply.

    Each sample the estimator takes Δy(k) and u(k−1); a changed estimate that passes the checks
    of :mod:`puma_dsp.laws.adaptive_predictive` replaces the internal model and the inverse model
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
        "_centre", "_fallbacks", "_fault", "_identifier", "_in_use", "_initial", "_model",
        "_rest", "_slopes", "_theta", "_u", "_window", "_y1", "_ym",
    )

    def __init__(
        self,
        gains: AdaptiveOutputFeedbackGains,
        h: float = DEFAULT_H,
        u_limit: float = DEFAULT_U_LIMIT,
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        n = int(gains.window)
        centred = [(n - 1) / 2.0 - m for m in range(n)]  # ε(k − m) sits at time −m
        spread = math.fsum(c * c for c in centred)
        self._slopes = tuple(c / spread for c in centred)  # slope = Σ_m slopes[m]·ε(k − m)
        self._start_identifier(gains, self._h)
        self._centre = self._centre_of(self._in_use)
        self._ym = (0.0, 0.0, 0.0)  # y_m(k), y_m(k−1), y_m(k−2) once stepped
        self._u = (0.0, 0.0, 0.0)  # u(k−1), u(k−2), u(k−3)
        self._window = (0.0,) * n  # ε(k−1) … ε(k−N)
        self._y1 = 0.0
        self._rest = True

    def _centre_of(self, terms: InverseModelTerms) -> float:
        return terms.lead + terms.level * (len(self._slopes) - 1) / 2.0

    def _design_on(self, model: IdentifiedModel) -> InverseModelTerms | str:
        return inverse_model_on(model, self._gains.alpha, int(self._gains.horizon))

    def reset(self) -> None:
        """Back to θ0, its design and no fault; the next step starts at rest."""
        self._restart_identifier()
        self._centre = self._centre_of(self._in_use)
        self._ym = (0.0, 0.0, 0.0)
        self._u = (0.0, 0.0, 0.0)
        self._window = (0.0,) * len(self._slopes)
        self._y1 = 0.0
        self._rest = True

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (5.91) with compensation: the clamped voltage (V), or NaN."""
        if not usable(measurement, reference):
            return nan
        y = measurement
        u1, u2, u3 = self._u
        if self._rest:
            self._identifier.observe(0.0, 0.0)  # at rest: Δy = 0 under 0 V
            ym = ym1 = ym2 = y
        else:
            if self._identify(y - self._y1, u1):
                self._centre = self._centre_of(self._in_use)
            (_, b1, b2, b3), (a1, a2, a3), offset = self._model
            ym0, ym1, ym2 = self._ym
            ym = -b1 * ym0 - b2 * ym1 - b3 * ym2 + a1 * u1 + a2 * u2 + a3 * u3 + offset
            ym1, ym2 = ym0, ym1
        window = (y - ym, *self._window[:-1])
        terms = self._in_use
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


__all__ = ["AdaptiveOutputFeedbackGains", "AdaptiveOutputFeedbackLaw", "inverse_model_on"]
