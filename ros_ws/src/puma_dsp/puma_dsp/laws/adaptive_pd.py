"""Adaptive PD control on a recursively identified joint model (thesis §5.2.1).

Every sample the law identifies the second-order model of eq. (5.24) by RLS
(:class:`~puma_dsp.identification.second_order_rls.SecondOrderIdentifier`) and redesigns a PD whose
zero cancels the estimated non-integrator pole p2, scaled to the velocity constant Kv of
eq. (5.28) (dimensionless, as printed: Kv[1/s]·h); :mod:`puma_dsp.design.adaptive_pid` has the
algebra and the notes on the printed equations. The same feedback layer,
:class:`AdaptivePdFeedback` (identifier + design + PD, no clamp), serves computed torque with
adaptive PD (§6.2.2, :mod:`puma_dsp.laws.computed_torque`).

θ0 is the joint's ZOH model reduced to eq. (5.24)'s form (:func:`initial_estimate`), so from the
first sample the PD is the design on the nominal model (the fixed-model PD with the same Kv).
During the learning period the estimator runs but the PD keeps that design; afterwards it is
redesigned every sample. An estimate that admits no valid design (complex or unstable p2,
b1 + b0 ≤ 0, non-finite numbers) or an implausible one (Kp more than :data:`GAIN_RATIO` times
away from the initial design's) leaves the last good gains in use, counts a fallback and sets
``fault`` to a sentence naming the estimate, until ``reset``.

Gravity (joint 2) is a load disturbance of about −13.7 V at q = 0 that eq. (5.24) cannot
explain: without a forcing term the estimator bends (a1, a0, b1, b0) to absorb it. With
``forcing = 1`` θ gains MRLS's forcing term (eq. 5.10-5.12), which absorbs the slowly varying
gravity load (μ forgets the old pose); the design uses only the first four parameters.

A non-finite error, measurement, applied voltage or reference field, or one beyond
:data:`~puma_dsp.laws.base.INPUT_LIMIT` in magnitude, returns NaN and leaves every state
exactly as it was.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import isfinite, isnan, nan
from typing import ClassVar

from puma_dsp.design.adaptive_pid import pd_from_estimate, reduced_model
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, check_value, gain
from puma_dsp.identification.rls import Rls
from puma_dsp.identification.second_order_rls import SecondOrderIdentifier
from puma_dsp.laws.base import (
    INPUT_LIMIT,
    ClampedLaw,
    FallsBack,
    Reference,
    clamp,
    estimate_text,
)
from puma_dsp.laws.model_gains import ModelGains, joint_model

GAIN_RATIO = 10.0
"""Default plausibility bound of the adaptive designs: the redesigned Kp (PD) or r0 (PID) may
differ from the design on the nominal model θ0 by at most this factor either way. The arm
changes the joints' gains far less than that: the diagonal of D(q) + Ia varies by at most a
factor 1.35 (joint 1) over all poses, the rated 2.5 kg payload included. An estimate further
out has been bent by closed-loop data that do not excite it (the regressor is a linear function
of the reference and the feedback) or by an unmodelled load, not by the arm."""

FORCING = ((0.0, "off"), (1.0, "on"))
"""The values of the gain ``forcing``: plain RLS (eq. 5.1) or MRLS's forcing term (eq. 5.10)."""


def initial_estimate(joint: int, h: float) -> tuple[float, float, float, float]:
    """θ0 = (a1, a0, b1, b0) for ``joint`` (1-3) at ``h`` (s): its ZOH model reduced to
    second order (:func:`puma_dsp.design.adaptive_pid.reduced_model`)."""
    return reduced_model(joint_model(joint, h))


class AdaptivePdFeedback(FallsBack):
    """The adaptive PD of §5.2.1 as a reusable feedback term: identify, redesign, apply.

    Parameters
    ----------
    theta0 : sequence of 4 floats
        The initial estimate (a1, a0, b1, b0) (:func:`initial_estimate`); it must admit a
        valid design (:func:`pd_from_estimate`), which the law uses until the estimate gives
        one.
    kv : float
        Velocity constant of eq. (5.28), dimensionless (Kv[1/s]·h), > 0.
    h : float
        Sampling interval (s), > 0.
    mu : float
        Forgetting factor, in (0, 1].
    p0 : float
        Initial covariance, > 0.
    learning : float
        Learning period (s), ≥ 0: for the first ``learning`` seconds the estimator runs but the
        gains stay at the design on θ0.
    forcing : bool
        Identify with MRLS's forcing term (eq. 5.10).
    gain_ratio : float
        ≥ 1: a design whose Kp lies outside [Kp0/ratio, Kp0·ratio] (Kp0 the design on θ0) is
        taken as an estimate gone astray and refused like an invalid one
        (:data:`GAIN_RATIO` by default).

    Notes
    -----
    :meth:`update` computes, at sample k,

    1. one RLS update on (y(k), φ(k−1)) with φ's u(k−1) = ``applied``;
    2. after the learning period, (Kp, Kd) = :func:`pd_from_estimate` on θ(k); an estimate
       with no valid design keeps the previous gains (:attr:`fault`);
    3. u_fb(k) = ((Kp·h + Kd)/h)·e(k) − (Kd/h)·e(k−1) (eq. 5.23 / 4.9), in V.
    """

    __slots__ = (
        "_countdown", "_e1", "_fallbacks", "_fault", "_g0", "_g1", "_h", "_identifier",
        "_initial", "_kd", "_kp", "_kp_range", "_kv", "_learning",
    )

    def __init__(
        self,
        theta0: Sequence[float],
        kv: float,
        h: float,
        *,
        mu: float = 0.995,
        p0: float = 1000.0,
        learning: float = 0.0,
        forcing: bool = False,
        gain_ratio: float = GAIN_RATIO,
    ) -> None:
        self._kv = check_value("adaptive PD velocity constant kv", kv, "", positive=True)
        ratio = check_value("adaptive PD gain ratio", gain_ratio, "", positive=True)
        if ratio < 1.0:
            raise GainError(f"adaptive PD gain ratio is {ratio!r}; it must be >= 1")
        self._h = check_value("adaptive PD sampling interval h", h, "s", positive=True)
        seconds = check_value("adaptive PD learning period", learning, "s", positive=False)
        _check_factor("adaptive PD forgetting factor mu", mu)
        check_value("adaptive PD initial covariance p0", p0, "", positive=True)
        self._learning = round(seconds / self._h)
        start = tuple(float(v) for v in theta0)
        design = pd_from_estimate(start, self._kv, self._h) if len(start) == 4 else None
        if design is None:
            raise GainError(
                f"adaptive PD initial estimate {list(theta0)!r} admits no PD design; it needs "
                f"4 finite parameters with real poles, p2 in [0, 1) and b1 + b0 > 0"
            )
        self._initial = design
        self._kp_range = design[0] / ratio, design[0] * ratio
        self._identifier = SecondOrderIdentifier(start, mu, p0, forcing)
        self._kp = self._kd = self._g0 = self._g1 = self._e1 = 0.0
        self._countdown = 0
        self._clear_fallbacks()
        self.reset()

    # -- state ----------------------------------------------------------------------------
    @property
    def estimator(self) -> Rls:
        """The RLS estimator."""
        return self._identifier.estimator

    @property
    def theta(self) -> tuple[float, float, float, float]:
        """The current estimate (a1, a0, b1, b0) (without the forcing term)."""
        a1, a0, b1, b0 = self._identifier.model
        return a1, a0, b1, b0

    @property
    def kp(self) -> float:
        """The proportional gain in use (V/rad)."""
        return self._kp

    @property
    def kd(self) -> float:
        """The derivative gain in use (V·s/rad)."""
        return self._kd

    @property
    def kv(self) -> float:
        """The velocity constant of eq. (5.28) (dimensionless)."""
        return self._kv

    @property
    def learning(self) -> bool:
        """True while the learning period lasts (the gains are the initial design)."""
        return self._countdown > 0

    def reset(self) -> None:
        """Back to θ0, the initial design's gains, e(k−1) = 0 and a new learning period."""
        self._identifier.reset()
        self._set_gains(*self._initial)
        self._e1 = 0.0
        self._countdown = self._learning
        self._clear_fallbacks()

    def _set_gains(self, kp: float, kd: float) -> None:
        h = self._h
        self._kp, self._kd = kp, kd
        self._g0, self._g1 = (kp * h + kd) / h, -kd / h

    # -- one sample -----------------------------------------------------------------------
    def update(self, error: float, measurement: float, applied: float) -> float:
        """One sample: identify on (y(k), u(k−1) = ``applied``), redesign, return u_fb(k) (V).

        ``error`` e(k) = q_ref(k) − y(k) (rad), ``measurement`` y(k) (rad), ``applied``
        u(k−1) (V). Unclamped; NaN with the state unchanged for unusable inputs.
        """
        if not (
            abs(error) < INPUT_LIMIT and abs(measurement) < INPUT_LIMIT
            and abs(applied) < INPUT_LIMIT
        ):  # also false for NaN
            return nan
        self._identifier.observe(measurement, applied)
        if self._countdown > 0:
            self._countdown -= 1
        else:
            self._redesign()
        u = self._g0 * error + self._g1 * self._e1
        self._e1 = error
        return u

    def _redesign(self) -> None:
        estimate = self._identifier.model
        design = pd_from_estimate(estimate, self._kv, self._h)
        if design is not None:
            low, high = self._kp_range
            if low <= design[0] <= high:
                self._set_gains(*design)
                return
            why = f"Kp = {design[0]:.4g} V/rad, outside [{low:.4g}, {high:.4g}]"
        else:
            why = "complex or unstable pole, or no positive gain"
        self._fall_back(
            f"PD design on estimate θ = {estimate_text(estimate)} failed ({why}); keeping "
            f"Kp = {self._kp:.4g} V/rad, Kd = {self._kd:.4g} V·s/rad"
        )


def _check_factor(label: str, value: object) -> float:
    mu = check_value(label, value, "", positive=True)
    if mu > 1.0:
        raise GainError(f"{label} is {mu!r}; it must lie in (0, 1]")
    return mu


class AdaptivePdGains(ModelGains):
    """Gains of the adaptive PD (§5.2.1)."""

    LAW: ClassVar[str] = "adaptive_pd"

    kv: float = gain("(Kv·h)", positive=True, source="eq. 5.28")
    """Velocity constant Kv as printed, dimensionless (Kv[1/s]·h)."""
    mu: float = gain(positive=True, at_most=1.0, source="eq. 5.7")
    """RLS forgetting factor μ."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I (the thesis: 1000)."""
    learning: float = gain("s", source="§5.2.2")
    """Learning period, during which the gains stay at the design on θ0."""
    forcing: float = gain("(0 or 1)", choices=FORCING, source="eq. 5.10")
    """1: identify with MRLS's forcing term; 0: plain RLS (eq. 5.1)."""


class AdaptivePdLaw(ClampedLaw[AdaptivePdGains]):
    """The adaptive PD of §5.2.1: :class:`AdaptivePdFeedback` on e = q_ref − y, clamped.

    The identifier's u(k−1) is this law's own clamped output of the previous sample (0 V
    before the first).

    Parameters
    ----------
    gains : AdaptivePdGains
        Kv, μ, P0, learning period, forcing flag and the joint (θ0 from its ZOH model).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_feedback", "_u1")

    def __init__(
        self, gains: AdaptivePdGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__(gains.LAW, gains, h, u_limit)
        self._feedback = adaptive_pd_feedback(gains.checked_joint(), gains, self._h)
        self._u1 = 0.0

    @property
    def feedback(self) -> AdaptivePdFeedback:
        """The identifier, design and PD."""
        return self._feedback

    @property
    def estimator(self) -> Rls:
        """The RLS estimator."""
        return self._feedback.estimator

    @property
    def fault(self) -> str:
        """"" or the latest design fallback, one sentence."""
        return self._feedback.fault

    def reset(self) -> None:
        """Back to θ0, the initial gains, and no past error or output."""
        self._feedback.reset()
        self._u1 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: the clamped voltage (V), or NaN (state unchanged) for unusable inputs."""
        e = reference.q - measurement
        if not (isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        u = self._feedback.update(e, measurement, self._u1)
        if isnan(u):
            return nan
        u = clamp(u, self._limit)
        self._u1 = u
        return u


def adaptive_pd_feedback(joint: int, gains: AdaptivePdGains, h: float) -> AdaptivePdFeedback:
    """The §5.2.1 feedback layer of ``joint`` (1-3) at ``h`` s, tuned by ``gains``, starting
    from the joint's reduced ZOH model (:func:`initial_estimate`)."""
    return AdaptivePdFeedback(
        initial_estimate(joint, h), gains.kv, h,
        mu=gains.mu, p0=gains.p0, learning=gains.learning, forcing=gains.forcing == 1.0,
    )


__all__ = [
    "FORCING",
    "GAIN_RATIO",
    "AdaptivePdFeedback",
    "AdaptivePdGains",
    "AdaptivePdLaw",
    "adaptive_pd_feedback",
    "initial_estimate",
    "pd_from_estimate",
]
