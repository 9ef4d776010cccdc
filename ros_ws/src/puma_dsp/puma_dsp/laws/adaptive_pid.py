"""Adaptive PD and PID control on a recursively identified joint model (thesis §5.2).

Every sample each law identifies the second-order model of eq. (5.24),
y(k) = −a1·y(k−1) − a0·y(k−2) + b1·u(k−1) + b0·u(k−2) (y: joint angle in rad, u: applied
volts), by RLS (eq. 5.6-5.7, :class:`~puma_dsp.identification.rls.Rls`), and redesigns its
controller on the estimate (:mod:`puma_dsp.design.adaptive_pid` has the algebra and the notes on
the printed equations):

* ``adaptive_pd`` (§5.2.1, :class:`AdaptivePdLaw`): a PD whose zero cancels the estimated
  non-integrator pole p2, scaled to the velocity constant Kv of eq. (5.28) (dimensionless, as
  printed: Kv[1/s]·h);
* ``adaptive_pid`` (§5.2.2, :class:`AdaptivePidLaw`): a velocity-form PID placing the
  closed-loop poles (eq. 5.30-5.43), after a learning period; its identifier keeps θ0's
  sampling zero and estimates three parameters (see :class:`SecondOrderIdentifier`);
* ``adaptive_pid_frozen`` (§5.2.2.2, Fig 5.7): the self-tuning variant, identification turned
  off and the controller frozen at the end of the learning period.

Reusable API (for composite laws, e.g. computed torque + adaptive PD, §6.2.2)
---------------------------------------------------------------------------
``pd_from_estimate(theta, kv, h) -> (kp, kd) | None`` (re-exported from the design module):
θ = (a1, a0, b1, b0); Kp in V/rad, Kd in V·s/rad; None when θ admits no valid design.

``AdaptivePdFeedback(theta0, kv, h, mu=…, p0=…, learning=0, forcing=False,
gain_ratio=GAIN_RATIO)``: identifier + design + PD, no clamp, no reference handling. Per
sample::

    u_fb = feedback.update(error, measurement, applied)

with ``error`` = q_ref(k) − y(k) (rad), ``measurement`` = y(k) (rad) and ``applied`` = the
voltage the motor actually got at the *previous* sample, u(k−1) (V, after any clamp; a composite
law passes its total u_ff + u_fb). It returns the PD's u_fb(k) (V), unclamped, or NaN (state
unchanged) for unusable inputs. Properties: ``estimator`` (the Rls), ``kp``/``kd`` (the gains in
use), ``theta`` (the estimate's (a1, a0, b1, b0)), ``fault``, ``fallbacks``; ``reset()``.
:func:`initial_estimate` gives θ0 for a joint (its ZOH model reduced to second order).

Start-up and fallback
---------------------
θ0 is the joint's ZOH model reduced to eq. (5.24)'s form (:func:`initial_estimate`), so from
the first sample the controller is the design on the nominal model (for adaptive_pd exactly the
fixed-model PD with the same Kv). During the learning period (``learning`` s) the estimator runs
but the controller keeps that initial design; afterwards it is redesigned every sample. An
estimate that admits no valid design (complex or unstable p2, b1 + b0 ≤ 0, a singular or
unstable PID design, non-finite numbers) or an implausible one (Kp, or the PID's r0, more than
:data:`GAIN_RATIO` times away from the initial design's) leaves the last good gains in use,
counts a fallback
and sets ``fault`` to a sentence naming the estimate; ``fault`` keeps the latest such sentence
until :meth:`reset` (the offline runner and the DSP's diagnostics read it at any time).

Gravity (joint 2) is a load disturbance of about −13.7 V at q = 0 that eq. (5.24) cannot
explain: without a forcing term the estimator bends (a1, a0, b1, b0) to absorb it. With
``forcing = 1`` the regressor gains a constant 1 and θ a fifth parameter, the forcing term of
MRLS (eq. 5.10-5.12), which absorbs the slowly varying gravity load (μ forgets the old pose);
the design uses only the first four parameters.

Unusable inputs: a non-finite error, measurement, applied voltage or reference field, or one
beyond :data:`INPUT_LIMIT` in magnitude (no joint angle or voltage comes near it; it keeps the
RLS arithmetic from overflowing), returns NaN and leaves every state exactly as it was.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import isfinite, isnan, nan
from typing import ClassVar

from puma_dsp.design.adaptive_pid import (
    closed_loop_polynomial,
    pd_from_estimate,
    pid_from_estimate,
    reduced_model,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, check_value, gain
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings
from puma_dsp.laws.base import ClampedLaw, FallsBack, Reference, clamp
from puma_dsp.laws.model_gains import ModelGains, joint_model

GAIN_RATIO = 10.0
"""Default plausibility bound of the adaptive designs: the redesigned Kp (PD) or r0 (PID) may
differ from the design on the nominal model θ0 by at most this factor either way. The arm
changes the joints' gains far less than that: the diagonal of D(q) + Ia varies by at most a
factor 1.35 (joint 1) over all poses, the rated 2.5 kg payload included. An estimate further
out has been bent by closed-loop data that do not excite it (the regressor is a linear function
of the reference and the feedback) or by an unmodelled load, not by the arm."""

INPUT_LIMIT = 1e6
"""|angle| (rad), |error| (rad) or |volts| (V) beyond which an input is treated as unusable."""


def initial_estimate(joint: int, h: float) -> tuple[float, float, float, float]:
    """θ0 = (a1, a0, b1, b0) for ``joint`` (1-3) at ``h`` (s): its ZOH model reduced to
    second order (:func:`puma_dsp.design.adaptive_pid.reduced_model`)."""
    return reduced_model(joint_model(joint, h))


def _fmt(theta: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in theta) + ")"


class SecondOrderIdentifier:
    """RLS on eq. (5.24)'s model from the measured angle y(k) and the applied volts u(k−1).

    Parameters
    ----------
    theta0 : sequence of 4 floats
        (a1, a0, b1, b0) to start from.
    mu : float
        Forgetting factor, in (0, 1].
    p0 : float
        Initial covariance P(0) = p0·I, > 0.
    forcing : bool
        Add MRLS's forcing term (eq. 5.10-5.12): a constant 1 in φ whose parameter (rad per
        sample, starting at 0) absorbs a slowly varying load such as gravity.
    fixed_zero : bool
        Keep θ0's numerator zero z0 = −b0/b1 and identify only the numerator's scale g
        (b1 = g, b0 = −g·z0) on the regressor u(k−1) − z0·u(k−2): three parameters (a1, a0, g)
        instead of four. False is the thesis's four-parameter model.

    Notes
    -----
    Why fix the zero: closed-loop data identify b1 + b0 (the gain) well but b1 and b0 apart
    hardly at all, because the applied voltage is smooth (u(k−1) ≈ u(k−2)), and the
    second-order model cannot follow the third-order joint (its fast pole 0.21-0.24 is
    lumped). On the standard move the four-parameter estimate of joint 1 wanders to
    b1 ≈ −8.7·10⁻⁴, b0 ≈ 9.2·10⁻⁴ rad/V: a zero at +1.06 beside the integrator, on which pole
    placement (which uses b1 and b0 separately) is singular. The zero is the ZOH's sampling
    zero (≈ −2.57 for every joint), a property of the sampling, not of the arm's inertia or
    load, so fixing it loses nothing the adaptation is meant to track. The PD design needs
    only b1 + b0 and p2 and runs on the thesis's four parameters.

    :meth:`observe` takes y(k) and u(k−1). Its first call after construction or :meth:`reset`
    only records: the joint is taken to have rested at y(0) with u(−1) applied:
    y(−1) = y(−2) = y(0) and u(−2) = u(−1).
    """

    __slots__ = ("_forcing", "_rls", "_started", "_u2", "_y1", "_y2", "_zero")

    def __init__(
        self,
        theta0: Sequence[float],
        mu: float,
        p0: float,
        forcing: bool = False,
        fixed_zero: bool = False,
    ) -> None:
        start = [float(v) for v in theta0]
        if len(start) != 4 or not all(isfinite(v) for v in start):
            raise GainError(f"initial estimate {list(theta0)!r} must be 4 finite parameters")
        self._zero: float | None = None
        if fixed_zero:
            if start[2] == 0.0:
                raise GainError(f"initial estimate {list(theta0)!r} has b1 = 0: no zero to fix")
            self._zero = -start[3] / start[2]
            del start[3]
        self._forcing = bool(forcing)
        if self._forcing:
            start.append(0.0)
        self._rls = Rls(start, Forgetting.constant(mu), RlsSettings(p0=p0))
        self._started = False
        self._y1 = self._y2 = self._u2 = 0.0

    @property
    def estimator(self) -> Rls:
        """The RLS estimator (its ``health`` feeds the DSP's diagnostics)."""
        return self._rls

    @property
    def model(self) -> tuple[float, float, float, float]:
        """The current model (a1, a0, b1, b0) of eq. (5.24) (without the forcing term)."""
        t = self._rls.theta
        if self._zero is not None:
            return t[0], t[1], t[2], -t[2] * self._zero
        return t[0], t[1], t[2], t[3]

    @property
    def forcing(self) -> bool:
        """True if θ carries MRLS's forcing term as its last parameter."""
        return self._forcing

    def reset(self) -> None:
        """Back to θ0 and P(0), with no history."""
        self._rls.reset()
        self._started = False
        self._y1 = self._y2 = self._u2 = 0.0

    def observe(self, y: float, applied: float) -> None:
        """Take y(k) (rad) and u(k−1) (V): one RLS update, then shift the history."""
        if not self._started:
            self._y1 = self._y2 = y
            self._u2 = applied
            self._started = True
            return
        y1, y2, u2 = self._y1, self._y2, self._u2
        zero = self._zero
        if zero is None:
            phi: tuple[float, ...] = (-y1, -y2, applied, u2)
        else:
            phi = (-y1, -y2, applied - zero * u2)
        self._rls.update((*phi, 1.0) if self._forcing else phi, y)
        self._y2, self._y1, self._u2 = y1, y, applied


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
            f"PD design on estimate θ = {_fmt(estimate)} failed ({why}); keeping "
            f"Kp = {self._kp:.4g} V/rad, Kd = {self._kd:.4g} V·s/rad"
        )


def _check_factor(label: str, value: object) -> float:
    mu = check_value(label, value, "", positive=True)
    if mu > 1.0:
        raise GainError(f"{label} is {mu!r}; it must lie in (0, 1]")
    return mu


_FORCING = ((0.0, "off"), (1.0, "on"))
"""The values of the gain ``forcing``: plain RLS (eq. 5.1) or MRLS's forcing term (eq. 5.10)."""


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
    forcing: float = gain("(0 or 1)", choices=_FORCING, source="eq. 5.10")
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
        self._feedback = adaptive_pd_feedback(_joint(gains), gains, self._h)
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


def _joint(gains: ModelGains) -> int:
    if gains.joint is None:
        gains.model(DEFAULT_H)  # raises GainError naming the law
    assert gains.joint is not None
    return gains.joint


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
    forcing: float = gain("(0 or 1)", choices=_FORCING, source="eq. 5.10")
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
        theta0 = initial_estimate(_joint(gains), self._h)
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
            f"PID pole placement on estimate θ = {_fmt(estimate)} failed ({why}); keeping "
            f"s1 = {s1:.4g}, r = ({r0:.4g}, {r1:.4g}, {r2:.4g}) V/rad"
        )


__all__ = [
    "GAIN_RATIO",
    "INPUT_LIMIT",
    "AdaptivePdFeedback",
    "AdaptivePdGains",
    "AdaptivePdLaw",
    "AdaptivePidFrozenGains",
    "AdaptivePidGains",
    "AdaptivePidLaw",
    "SecondOrderIdentifier",
    "adaptive_pd_feedback",
    "initial_estimate",
    "pd_from_estimate",
]
