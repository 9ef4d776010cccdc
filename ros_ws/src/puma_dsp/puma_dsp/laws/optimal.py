"""The frequency-domain optimal controller (thesis §4.3, eq. 4.44-4.46).

The law ``optimal`` is K(z) of :mod:`puma_dsp.design.optimal`, designed for its joint's ZOH model
(eq. 2.33 at the law's h) and the weights q (error, 1/rad²) and r (control, 1/V²), times a
loop-gain factor ``kscale``. It acts on the position error e(k) = q_ref(k) − q(k) (rad) and
gives the motor voltage (V), clamped to ±u_limit.

Its gains carry the joint whose model it is designed on (:mod:`puma_dsp.laws.model_gains`).
"""

from __future__ import annotations

import functools
from math import isfinite, nan
from typing import ClassVar

from puma_description.linear import DiscreteModel
from puma_dsp.design.optimal import OptimalController, optimal_controller
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, gain
from puma_dsp.laws.base import ClampedLaw, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains


class OptimalGains(ModelGains):
    """Design parameters of the optimal law: the weights of J = Σ q·e² + r·u² (eq. 4.26)."""

    LAW: ClassVar[str] = "optimal"

    q: float = gain("1/rad²", positive=True, source="eq. 4.26")
    """Error weight q. Only q/r shapes K(z) (eq. 4.46 is unchanged when both are scaled
    together)."""
    r: float = gain("1/V²", positive=True, source="eq. 4.26")
    """Control weight r."""
    kscale: float = gain("(factor on K(z))", positive=True, source="§4.3.4", default=1.0)
    """Factor on the designed K(z): 1 is the optimal controller; the thesis lowered joint 2's
    ("gain reduced to 695" from 836.32)."""


@functools.lru_cache(maxsize=64)
def _optimal_design(model: DiscreteModel, q: float, r: float) -> OptimalController:
    return optimal_controller(model, q, r)


class OptimalLaw(ClampedLaw[OptimalGains]):
    """The optimal controller of eq. (4.46) on the error, in direct form, clamped:

    u(k) = kscale·(n0·e(k) + n1·e(k−1) + n2·e(k−2)) − d1·v(k−1) − d2·v(k−2),

    with K(z) = (n0·z² + n1·z + n2)/(z² + d1·z + d2) (:func:`~puma_dsp.design.optimal.
    optimal_controller`, the common factor z − 1 cancelled) and v the unclamped output.

    Parameters
    ----------
    gains : OptimalGains
        q (1/rad²), r (1/V²), kscale, and the joint whose ZOH model it is designed on.
    h : float
        Sampling interval (s), > 0; the model is discretised at it.
    u_limit : float
        Output clamp (V), > 0.

    Notes
    -----
    K(z) has its poles inside the unit circle (0.61 and 0.26 for joint 1 with the presets), so
    the recursion runs on the unclamped v: the controller stays the linear K(z) while the
    output sits on a rail, and nothing winds up. After :meth:`reset` every past e and v is 0.
    ``reference.qd`` and ``reference.qdd`` are not used, but a non-finite one makes
    :meth:`step` return NaN (see :meth:`puma_dsp.laws.base.ControlLaw.step`).
    """

    __slots__ = (
        "_d1", "_d2", "_design", "_e1", "_e2", "_n0", "_n1", "_n2", "_v1", "_v2",
    )

    def __init__(
        self, gains: OptimalGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("optimal", gains, h, u_limit)
        self._design = _optimal_design(gains.model(self._h), gains.q, gains.r)
        self._n0, self._n1, self._n2 = (gains.kscale * n for n in self._design.num)
        _, self._d1, self._d2 = self._design.den
        self._e1 = self._e2 = self._v1 = self._v2 = 0.0

    @property
    def design(self) -> OptimalController:
        """The optimal K(z) before ``kscale`` (spectral factor, numerator, denominator)."""
        return self._design

    def reset(self) -> None:
        """Return to the zero state: e(k−1) = e(k−2) = v(k−1) = v(k−2) = 0."""
        self._e1 = self._e2 = self._v1 = self._v2 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of K(z): the clamped voltage (V), or NaN for non-finite inputs."""
        e = reference.q - measurement
        if not (isfinite(e) and isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        e1 = self._e1
        v1 = self._v1
        v = self._n0 * e + self._n1 * e1 + self._n2 * self._e2 - self._d1 * v1 - self._d2 * self._v2
        if not isfinite(v):  # errors near 1e300 rad: keep the state finite
            return nan
        self._e2, self._e1, self._v2, self._v1 = e1, e, v1, v
        return clamp(v, self._limit)


__all__ = ["OptimalGains", "OptimalLaw"]
