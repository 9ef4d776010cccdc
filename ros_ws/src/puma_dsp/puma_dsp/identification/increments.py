"""A joint's model identified online in increments (thesis §5.5.1.1, eq. 5.9-5.12).

The joint's integrator is known (the angle is the integral of the speed), so the model is
identified in increments, Δy(k) = y(k) − y(k−1):

    Δy(k) = −c1·Δy(k−1) [− c2·Δy(k−2)] + n1·u(k−1) + n2·u(k−2) [+ n3·u(k−3)] + h,

the bracketed terms for order 3. That is σ(z) = (z − 1)·σ'(z), σ'(z) = z + c1 (order 2) or
z² + c1·z + c2 (order 3), δ(z) = n1·z + n2 (order 2) or n1·z² + n2·z + n3. h is the forcing
term of MRLS (eq. 5.10-5.12): it absorbs gravity (joint 2 holds ≈ 13.7 V at q = 0), which a
plain ARX would bend the other parameters to explain. The regression is run on the speeds
v(k) = Δy(k)/h_s (rad/s, h_s the sampling interval), so θ = (c1[, c2], g1, g2[, g3], w) with
g = n/h_s (rad/(V·s)) and w = h/h_s (rad/s): in rad per sample the Δy regressors are ~1e-4,
their parameters' covariance would have to grow to ~1e6 for the estimate to converge, and
RLS's covariance bound (trace ≤ 10·n·p0) would hold them near θ0. It runs on the
:class:`~puma_dsp.identification.models.ArxEstimator` (na = order − 1, nb = order, forcing),
with P(0) = p0·I and eq. (5.9)'s forgetting schedule, μ(0) = 0.95 rising as
μ(k) = 0.95·μ(k−1) + 0.05·μ∞ to μ∞.

§5.5.1.1 identifies (b1·z + b0)/(z² + a1·z + a0) with both poles free (its a/b letters are
swapped against §4.4's, where b is the denominator, as here); with the integrator free the
estimate wanders across 1 and the offset h cannot be told from (1 + Σb)·y at rest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from puma_dsp.identification.models import ArxEstimator
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings

FORGETTING_START = 0.95
"""μ(0) of eq. (5.9)'s schedule (the printed "μ(0) equal to zero" would divide P by zero)."""

FORGETTING_RATE = 0.95
"""ρ of eq. (5.9), μ(k) = ρ·μ(k−1) + (1 − ρ)·μ∞."""


class IdentifiedModel(NamedTuple):
    """σ(q)·y = δ(q)·u + offset, padded to third order (as :func:`puma_dsp.design.predictive.
    third_order` pads); offset in rad per sample."""

    den: tuple[float, float, float, float]
    num: tuple[float, float, float]
    offset: float


class IncrementIdentifier:
    """The joint's model identified online in increments (see the module docstring).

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


__all__ = ["FORGETTING_RATE", "FORGETTING_START", "IdentifiedModel", "IncrementIdentifier"]
