"""Adaptive pole-placement PID control on a recursively identified joint model (thesis §5.2.2).

Every sample the law identifies the second-order model of eq. (5.24) by RLS
(:class:`~puma_dsp.identification.second_order_rls.SecondOrderIdentifier`, keeping θ0's sampling
zero and estimating three parameters) and places the closed-loop poles with a velocity-form PID
(eq. 5.30-5.43, :mod:`puma_dsp.design.adaptive_pid`), after a learning period:

* ``adaptive_pid`` (§5.2.2): redesigned on every sample's estimate after the learning period;
* ``adaptive_pid_frozen`` (§5.2.2.2, Fig 5.7): the self-tuning variant, identification turned
  off and the PID frozen at the end of the learning period.

θ0, the learning period, the fallback (r0 more than :data:`~puma_dsp.laws.adaptive_pd.
GAIN_RATIO` times away from the initial design's, or a singular or unstable design) and the
inputs refused are as for the adaptive PD (:mod:`puma_dsp.laws.adaptive_pd`).
"""

from __future__ import annotations

from math import isfinite, nan
from typing import ClassVar

from puma_dsp.design.adaptive_pid import closed_loop_polynomial, pid_from_estimate
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, gain
from puma_dsp.identification.rls import Rls
from puma_dsp.identification.second_order_rls import SecondOrderIdentifier
from puma_dsp.laws.adaptive_pd import FORCING, GAIN_RATIO, initial_estimate
from puma_dsp.laws.base import (
    INPUT_LIMIT,
    ClampedLaw,
    FallsBack,
    Reference,
    clamp,
    estimate_text,
)
from puma_dsp.laws.model_gains import ModelGains


class AdaptivePidGains(ModelGains):
    """Gains of the adaptive pole-placement PID (§5.2.2)."""

    LAW: ClassVar[str] = "adaptive_pid"
    FROZEN: ClassVar[bool] = False

    wn: float = gain("rad/s", positive=True, source="eq. 5.37")
    """Natural frequency of the two closed-loop poles C places (c3 = c4 = 0: the other two at
    z = 0, §5.2.2.2)."""
    zeta: float = gain(positive=True, source="eq. 5.37")
    """Their damping ratio."""
    mu: float = gain(positive=True, at_most=1.0, source="eq. 5.7")
    """RLS forgetting factor μ (the thesis: 0.995)."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I (the thesis: 1000)."""
    learning: float = gain("s", source="§5.2.2")
    """Learning period: the estimator runs, the PID stays at the design on θ0."""
    forcing: float = gain("(0 or 1)", choices=FORCING, source="eq. 5.10")
    """1: MRLS's forcing term; 0: plain RLS (eq. 5.1)."""


class AdaptivePidFrozenGains(AdaptivePidGains):
    """Gains of the self-tuning PID (§5.2.2.2, Fig 5.7): as :class:`AdaptivePidGains`; at the
    end of the learning period the PID is designed once and identification stops (with
    ``learning`` = 0 it never starts: the PID stays the design on θ0)."""

    LAW: ClassVar[str] = "adaptive_pid_frozen"
    FROZEN: ClassVar[bool] = True


class AdaptivePidLaw(FallsBack, ClampedLaw[AdaptivePidGains]):
    """The pole-placement PID of §5.2.2 on an identified model, in velocity form, clamped:

    u(k) = (1 − s1)·u(k−1) + s1·u(k−2) + r0·e(k) + r1·e(k−1) + r2·e(k−2)     (eq. 5.31-5.33)

    with (s1, r0, r1, r2) from :func:`pid_from_estimate` for C = 1 + c1·z⁻¹ + c2·z⁻²
    (:func:`closed_loop_polynomial` of ``wn``, ``zeta``).

    Adaptive (``adaptive_pid``): during the learning period the PID is the design on θ0 while
    the estimator learns; afterwards it is redesigned on every sample's estimate. Self-tuning
    (``adaptive_pid_frozen``, gains class :class:`AdaptivePidFrozenGains`): at the end of the
    learning period it is designed once on the learned estimate, and identification stops.

    Parameters
    ----------
    gains : AdaptivePidGains
        ω_n, ζ, μ, P0, learning period, forcing flag and the joint.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.

    Notes
    -----
    The stored u(k−1), u(k−2) are the clamped (applied) voltages, which also feed the
    identifier: the integrator of S cannot wind up on a rail (as :class:`~puma_dsp.laws.pid.
    PidLaw`).
    """

    __slots__ = (
        "_c", "_coefficients", "_countdown", "_e1", "_e2", "_fallbacks", "_fault", "_frozen",
        "_identifier", "_initial", "_learning", "_r0_range", "_u1", "_u2",
    )

    def __init__(
        self, gains: AdaptivePidGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        theta0 = initial_estimate(gains.checked_joint(), self._h)
        self._c = closed_loop_polynomial(gains.wn, gains.zeta, self._h)
        design = pid_from_estimate(theta0, self._c)
        if design is None:
            raise GainError(
                f"{gains.LAW} gains wn = {gains.wn!r} rad/s, zeta = {gains.zeta!r} give an "
                f"unstable controller (|s1| >= 1) on joint {gains.joint}'s model"
            )
        self._initial = design
        self._r0_range = design[1] / GAIN_RATIO, design[1] * GAIN_RATIO
        self._frozen = type(gains).FROZEN
        self._learning = round(gains.learning / self._h)
        self._identifier = SecondOrderIdentifier(
            theta0, gains.mu, gains.p0, gains.forcing == 1.0, fixed_zero=True
        )
        self._coefficients = design
        self._countdown = self._learning
        self._u1 = self._u2 = self._e1 = self._e2 = 0.0
        self._clear_fallbacks()

    @property
    def estimator(self) -> Rls:
        """The RLS estimator."""
        return self._identifier.estimator

    @property
    def theta(self) -> tuple[float, float, float, float]:
        """The current model (a1, a0, b1, b0) of eq. (5.24) (b0 = −b1·z0, z0 fixed)."""
        return self._identifier.model

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        """(s1, r0, r1, r2) in use: s1 dimensionless, r's in V/rad."""
        return self._coefficients

    @property
    def learning(self) -> bool:
        """True while the learning period lasts."""
        return self._countdown > 0

    def reset(self) -> None:
        """Back to θ0, the initial design, no past errors or outputs, a new learning period."""
        self._identifier.reset()
        self._coefficients = self._initial
        self._countdown = self._learning
        self._u1 = self._u2 = self._e1 = self._e2 = 0.0
        self._clear_fallbacks()

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: the clamped voltage (V), or NaN (state unchanged) for unusable inputs."""
        e = reference.q - measurement
        if not (
            abs(e) < INPUT_LIMIT and abs(measurement) < INPUT_LIMIT
            and isfinite(reference.qd) and isfinite(reference.qdd)
        ):
            return nan
        countdown = self._countdown
        if countdown > 0 or not self._frozen:
            self._identifier.observe(measurement, self._u1)
        if countdown > 0:
            self._countdown = countdown - 1
            if countdown == 1 and self._frozen:
                self._redesign()
        elif not self._frozen:
            self._redesign()
        s1, r0, r1, r2 = self._coefficients
        u1 = self._u1
        u = clamp(
            (1.0 - s1) * u1 + s1 * self._u2 + r0 * e + r1 * self._e1 + r2 * self._e2,
            self._limit,
        )
        self._u2, self._u1 = u1, u
        self._e2, self._e1 = self._e1, e
        return u

    def _redesign(self) -> None:
        estimate = self._identifier.model
        design = pid_from_estimate(estimate, self._c)
        if design is not None:
            low, high = self._r0_range
            if low <= design[1] <= high:
                self._coefficients = design
                return
            why = f"r0 = {design[1]:.4g} V/rad, outside [{low:.4g}, {high:.4g}]"
        else:
            why = "singular system or unstable controller"
        s1, r0, r1, r2 = self._coefficients
        self._fall_back(
            f"PID pole placement on estimate θ = {estimate_text(estimate)} failed ({why}); keeping "
            f"s1 = {s1:.4g}, r = ({r0:.4g}, {r1:.4g}, {r2:.4g}) V/rad"
        )


__all__ = ["AdaptivePidFrozenGains", "AdaptivePidGains", "AdaptivePidLaw"]
