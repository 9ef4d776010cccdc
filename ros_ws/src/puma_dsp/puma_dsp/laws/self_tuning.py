"""The self-tuning regulators of thesis §5.4: explicit (§5.4.1) and implicit (§5.4.2).

Both identify the joint on line with RLS (:class:`~puma_dsp.identification.rls.Rls`,
eq. 5.6-5.7) and apply the two-degree-of-freedom law R u = T u_c − S y (eq. 5.68), designed so
that the angle y (rad) follows the setpoint u_c = ``reference.q`` (rad) through the reference
model Hm(z) = z·Am(1)/(z − m)² (eq. 5.80; the thesis's Hm1: m = 0.7, Hm2: m = 0.4). The output
is the motor voltage (V), clamped to ±u_limit; the estimator sees the clamped voltage.

* ``str_explicit`` (:class:`ExplicitStrLaw`) estimates the plant, θ = (a1, a2, b0, b1) of
  A = z² + a1 z + a2, B = b0 z + b1, with φ(k−1) = (−y(k−1), −y(k−2), u(k−1), u(k−2)), and
  solves the Diophantine equation on every sample's estimate
  (:func:`~puma_dsp.design.self_tuning.explicit_design`, plain floats).
* ``str_implicit`` (:class:`ImplicitStrLaw`) estimates the controller directly, θ̃ = (s0, s1,
  r0, r1) of eq. (5.88), with φ̃(k−1) = (y(k−1), y(k−2), u(k−1), u(k−2)) and the filtered
  output y(k) + p1 y(k−1) + p2 y(k−2) (:func:`~puma_dsp.design.self_tuning.implicit_controller`).

With ``forcing`` = 1 both estimators carry the constant regressor of MRLS (eq. 5.10-5.12,
"a forcing term intended to include the nonlinear effects of torque-dependent terms"): h
absorbs gravity and friction, and the law cancels it (the constant v of
:class:`~puma_dsp.design.self_tuning.StrController`). Without it the brake release on joint 2
(13.7 V of gravity at q = 0) is explained by a negative gain: the estimate flips B(1) and the
first 0.1 s chatter between the rails.

Both start from θ(0) fitted to the joint's ZOH model (:func:`~puma_dsp.design.self_tuning.
arx_fit`; the implicit law from its minimum-phase image, :func:`~puma_dsp.design.self_tuning.
minimum_phase`, since it can only cancel the zero, mapped by :func:`~puma_dsp.design.
self_tuning.implicit_parameters`), and after :meth:`reset` assume the joint has been at rest
with 0 V at the angle their first step measures (as the predictive laws do). When the current
estimate admits no controller they keep the last good one and say so in :attr:`fault`
(sticky until :meth:`reset`; :attr:`fallbacks` counts the samples).
"""

from __future__ import annotations

import functools
from math import isnan, nan
from typing import ClassVar, TypeVar

from puma_description.linear import DiscreteModel
from puma_dsp.design.self_tuning import (
    DesignError,
    ReferenceModel,
    StrController,
    arx_fit,
    explicit_design,
    implicit_controller,
    implicit_parameters,
    minimum_phase,
    reference_model,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, gain
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings
from puma_dsp.laws.base import (
    INPUT_LIMIT,
    ClampedLaw,
    FallsBack,
    Reference,
    clamp,
    finite_inputs,
)
from puma_dsp.laws.model_gains import ModelGains

_FORCING = ((0.0, "RLS"), (1.0, "MRLS, eq. 5.10"))
"""The values of the gain ``forcing``: plain RLS (eq. 5.1-5.4) or MRLS's forcing term."""


def _usable(measurement: float, reference: Reference) -> bool:
    return (
        finite_inputs(measurement, reference)
        and abs(measurement) < INPUT_LIMIT
        and abs(reference.q) < INPUT_LIMIT
    )


class ExplicitStrGains(ModelGains):
    """Tuning of the explicit STR (§5.4.1)."""

    LAW: ClassVar[str] = "str_explicit"

    pole: float = gain("per sample", below=1.0, source="eq. 5.80")
    """The reference model's double pole m: Am = (z − m)². The thesis's Hm1 is 0.7 (p1 = −1.4,
    p2 = 0.49), the faster Hm2 0.4 (§5.4.1.2)."""
    observer_pole: float = gain("per sample", below=1.0, source="eq. 5.72-5.78")
    """ao: the observer pole added when the zero is not cancelled (the closed loop is
    Am·(z − ao)); 0 is dead-beat."""
    cancel_radius: float = gain(at_most=1.0, source="eq. 5.81", tuning=False)
    """The zero b of B is cancelled (the thesis's design) only if |b| is below this; 0 never
    cancels."""
    mu: float = gain(positive=True, at_most=1.0, source="eq. 5.7")
    """RLS forgetting factor μ."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I."""
    forcing: float = gain("(0 or 1)", choices=_FORCING, source="eq. 5.10-5.12")
    """1: the estimator has the forcing term h of MRLS, which the law cancels; 0: plain RLS."""


class ImplicitStrGains(ModelGains):
    """Tuning of the implicit STR (§5.4.2)."""

    LAW: ClassVar[str] = "str_implicit"

    pole: float = gain("per sample", below=1.0, source="eq. 5.80")
    """The reference model's double pole m (Hm1: 0.7, Hm2: 0.4)."""
    pole_radius: float = gain(positive=True, at_most=1.0, source="eq. 5.89", tuning=False)
    """An identified controller is used only if its pole −r1/r0 lies inside this radius
    (1: merely stable); otherwise the last good one is kept."""
    mu: float = gain(positive=True, at_most=1.0, source="eq. 5.7")
    """RLS forgetting factor μ."""
    p0: float = gain(positive=True, source="§5.1.1")
    """RLS initial covariance P(0) = p0·I."""
    forcing: float = gain("(0 or 1)", choices=_FORCING, source="eq. 5.10-5.12")
    """1: the identification model has the forcing term h (MRLS), 0: it has not."""


@functools.lru_cache(maxsize=16)
def _initial_estimate(model: DiscreteModel) -> tuple[float, float, float, float]:
    return arx_fit(model)


G = TypeVar("G", bound=ModelGains)


class _SelfTuningLaw(FallsBack, ClampedLaw[G]):
    """What both regulators share: the estimator, the controller in use, history and faults."""

    __slots__ = ("_controller", "_fallbacks", "_fault", "_forcing", "_initial", "_model",
                 "_rest", "_rls", "_samples", "_u1", "_u2", "_uc1", "_y1", "_y2")

    def __init__(self, name: str, gains: G, h: float, u_limit: float, theta0: tuple[float, ...],
                 model: ReferenceModel, estimator: tuple[float, float]) -> None:
        super().__init__(name, gains, h, u_limit)
        self._model = model
        self._forcing = len(theta0) == 5
        mu, p0 = estimator
        self._rls = Rls(theta0, Forgetting.constant(mu), RlsSettings(p0=p0))
        try:
            self._initial = self._design(theta0)
        except DesignError as error:
            raise GainError(f"{name} of joint {gains.joint}: no controller on the initial "
                            f"estimate: {error}") from None
        self.reset()

    def _design(self, theta: tuple[float, ...]) -> StrController:
        raise NotImplementedError

    @property
    def estimator(self) -> Rls:
        """The RLS estimator (its ``health`` is read by the DSP's diagnostics)."""
        return self._rls

    @property
    def controller(self) -> StrController:
        """The controller in use: R = z + r1, S = s0 z + s1, T = t0 z + t1."""
        return self._controller

    @property
    def reference(self) -> ReferenceModel:
        """The reference model Hm (p1, p2) the design aims for."""
        return self._model

    def reset(self) -> None:
        """Back to θ(0), P(0) and its controller; the next step starts at rest where it measures."""
        self._rls.reset()
        self._controller = self._initial
        self._clear_fallbacks()
        self._samples = 0
        self._y1 = self._y2 = self._u1 = self._u2 = self._uc1 = 0.0
        self._rest = True

    def _redesign(self) -> None:
        """Design on the current estimate, or keep the last good controller and report."""
        try:
            self._controller = self._design(self._rls.theta)
        except DesignError as error:
            self._fall_back(
                f"sample {self._samples}: {error}; keeping the last good controller "
                f"({self._fallbacks + 1} fallbacks since reset)"
            )

    def _control(self, y: float, uc: float) -> float:
        """u(k) of eq. (5.84) with the controller in use, clamped, and the history moved on.

        Finite gains, |angles| < :data:`~puma_dsp.laws.base.INPUT_LIMIT` and |u(k−1)| ≤ u_limit
        keep every term finite unless a gain is near 1e300 (inf − inf): then u(k−1) is held and
        reported.
        """
        if self._rest:
            y1, uc1, u1 = y, uc, 0.0
        else:
            y1, uc1, u1 = self._y1, self._uc1, self._u1
        c = self._controller
        u = clamp(-c.r1 * u1 + c.t0 * uc + c.t1 * uc1 - c.s0 * y - c.s1 * y1 - c.v, self._limit)
        if isnan(u):
            self._fall_back(f"sample {self._samples}: the controller {tuple(c)!r} gave NaN V; "
                           f"holding the last output")
            u = u1
        self._y2, self._y1 = y1, y
        self._u2, self._u1 = u1, u
        self._uc1 = uc
        self._rest = False
        self._samples += 1
        return u


class ExplicitStrLaw(_SelfTuningLaw[ExplicitStrGains]):
    """The explicit self-tuning regulator (§5.4.1): estimate A, B; solve eq. (5.71); control.

    Each sample k:

    1. RLS takes (φ(k−1), y(k)), φ(k−1) = (−y(k−1), −y(k−2), u(k−1), u(k−2)) (eq. 5.1-5.7);
    2. :func:`~puma_dsp.design.self_tuning.explicit_design` solves A R + B S = Am (B⁺ = z − b
       cancelled) or = Am (z − ao) (zero kept) on θ(k) — on failure the last good controller
       stays and :attr:`fault` says why;
    3. u(k) = −r1 u(k−1) + t0 u_c(k) + t1 u_c(k−1) − s0 y(k) − s1 y(k−1) (eq. 5.84), clamped.

    The thesis identifies the model with a six-entry θ (−(a+c), a, c, K, −K, b) against a
    four-entry regressor, which cannot be right; the four parameters of eq. (5.79) are
    a1 = −(a + c), a2 = a·c, b0 = K, b1 = −K·b, estimated here.

    Parameters
    ----------
    gains : ExplicitStrGains
        Hm's pole, the observer pole, the cancellation radius, μ, P0 and the joint (θ(0)).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_ao", "_radius")

    def __init__(
        self, gains: ExplicitStrGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        self._radius = gains.cancel_radius
        self._ao = gains.observer_pole
        model = reference_model(gains.pole)
        theta0 = _initial_estimate(gains.model(h)) + ((0.0,) if gains.forcing else ())
        super().__init__("str_explicit", gains, h, u_limit, theta0, model, (gains.mu, gains.p0))

    def _design(self, theta: tuple[float, ...]) -> StrController:
        return explicit_design(theta, self._model, self._radius, self._ao)

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: estimate, redesign, control; the clamped voltage (V), or NaN."""
        if not _usable(measurement, reference):
            return nan
        if not self._rest:
            if self._forcing:
                phi: tuple[float, ...] = (-self._y1, -self._y2, self._u1, self._u2, 1.0)
            else:
                phi = (-self._y1, -self._y2, self._u1, self._u2)
            self._rls.update(phi, measurement)
            self._redesign()
        return self._control(measurement, reference.q)


class ImplicitStrLaw(_SelfTuningLaw[ImplicitStrGains]):
    """The implicit (direct) self-tuning regulator (§5.4.2): estimate R̃, S̃; control.

    Each sample k:

    1. RLS takes φ̃(k−1) = (y(k−1), y(k−2), u(k−1), u(k−2)) and the filtered output
       y(k) + p1 y(k−1) + p2 y(k−2) = s0 y(k−1) + s1 y(k−2) + r0 u(k−1) + r1 u(k−2)
       (eq. 5.88, shifted back two samples);
    2. if the identified controller's pole −r1/r0 is inside ``pole_radius`` it is used
       (:func:`~puma_dsp.design.self_tuning.implicit_controller`), else the last good one stays;
    3. u(k) = [−r1 u(k−1) + (1 + p1 + p2) u_c(k) − s0 y(k) − s1 y(k−1)]/r0 (eq. 5.89, whose
       printed "r_c" is r0), clamped.

    For this second-order model the implicit regression is the explicit one re-parametrised
    (θ̃ = (p1 − a1, p2 − a2, b0, b1[, h]), :func:`~puma_dsp.design.self_tuning.
    implicit_parameters`): the prediction errors are equal and φ̃ = D·φ with D = diag(−1, −1,
    1, 1, 1), so P̃ = D·P·D from p0·I on. Started from corresponding estimates, and while both
    cancel the zero, the two laws would give the same volts. They part when the estimated zero
    leaves the unit circle, as it does on these joints (§5.4.3's "explicit ... more robust"):
    the explicit design then keeps the zero, the implicit form can only cancel it (eq. 5.86
    needs B⁻ = 1) and keeps its last good controller.

    Parameters
    ----------
    gains : ImplicitStrGains
        Hm's pole, the accepted controller-pole radius, μ, P0 and the joint (θ(0)).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_radius",)

    def __init__(
        self, gains: ImplicitStrGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        self._radius = gains.pole_radius
        model = reference_model(gains.pole)
        fit = minimum_phase(_initial_estimate(gains.model(h)))
        theta0 = implicit_parameters(fit + ((0.0,) if gains.forcing else ()), model)
        super().__init__("str_implicit", gains, h, u_limit, theta0, model, (gains.mu, gains.p0))

    def _design(self, theta: tuple[float, ...]) -> StrController:
        return implicit_controller(theta, self._model, self._radius)

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: estimate the controller, check it, control; the clamped voltage (V)."""
        if not _usable(measurement, reference):
            return nan
        if not self._rest:
            y1, y2 = self._y1, self._y2
            p1, p2 = self._model
            if self._forcing:
                phi: tuple[float, ...] = (y1, y2, self._u1, self._u2, 1.0)
            else:
                phi = (y1, y2, self._u1, self._u2)
            self._rls.update(phi, measurement + p1 * y1 + p2 * y2)
            self._redesign()
        return self._control(measurement, reference.q)


__all__ = [
    "ExplicitStrGains",
    "ExplicitStrLaw",
    "ImplicitStrGains",
    "ImplicitStrLaw",
]
