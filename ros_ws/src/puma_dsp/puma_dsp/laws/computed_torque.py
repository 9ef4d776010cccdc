"""Computed torque (thesis §6.2): the inverse of the arm + motor model as feedforward, alone
(``computed_torque``, §6.2.1) or with an adaptive PD feedback layer (``computed_torque_apd``,
§6.2.2).

The feedforward, eq. (6.6) on the forward differences of the downloaded setpoint table
(eq. 6.3-6.5), is :class:`~puma_dsp.laws.feedforward.Feedforward`; the feedback layer is the
adaptive PD of §5.2.1 (:class:`~puma_dsp.laws.adaptive_pd.AdaptivePdFeedback`). Each DSP
computes only its own joint's row, from all three joints' desired states (the
:class:`~puma_dsp.laws.base.Reference` field ``ahead``).
"""

from __future__ import annotations

from math import isfinite, isnan, nan
from typing import ClassVar

from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError
from puma_dsp.identification.rls import Rls
from puma_dsp.laws.adaptive_pd import AdaptivePdFeedback, AdaptivePdGains, adaptive_pd_feedback
from puma_dsp.laws.base import ClampedLaw, Reference, clamp
from puma_dsp.laws.feedforward import Feedforward, joint_inverse
from puma_dsp.laws.model_gains import ModelGains


def _model_joint(gains: ModelGains) -> int:
    if gains.joint is None:
        raise GainError(
            f"{gains.LAW} computes its joint's row of the arm's inverse model, but its gains "
            f"name no joint; build them with joint=1, 2 or 3"
        )
    return gains.joint


def _informed(law: ComputedTorqueLaw | ComputedTorqueApdLaw, mass: float) -> None:
    if not (isfinite(mass) and mass >= 0.0):
        raise GainError(f"{law.name}: a payload must be a finite mass >= 0 kg, got {mass!r}")
    gains = law.gains
    law.feedforward.model = joint_inverse(_model_joint(gains), gains.variant, float(mass))


class ComputedTorqueGains(ModelGains):
    """Computed torque has no gains: only the joint and the internal model's variant.

    The preset is the empty mapping ``{}``; :class:`~puma_dsp.laws.model_gains.ModelGains`
    carries ``joint`` (the row computed) and ``variant`` (the ``mismatch`` scenario's
    gravity × 0.5).
    """

    LAW: ClassVar[str] = "computed_torque"


class ComputedTorqueLaw(ClampedLaw[ComputedTorqueGains]):
    """Computed torque alone (§6.2.1): u(k) = V_j of eq. 6.6, clamped to ±u_limit.

    The measurement is not used (pure feedforward: a static error from model mismatch stays,
    §6.2.4), but a non-finite one still gives NaN, as the law contract requires. Without
    feedback, any error the start leaves (the current starts at 0 A, not at the holding current
    the model assumes: ≈ 1.4e-3 rad on joint 2) drifts on: joint 2's open loop is unstable under
    gravity with the upper arm raised (q2 = −1 rad: e-folding ≈ 2.4 s).

    Parameters
    ----------
    gains : ComputedTorqueGains
        The joint (1-3) and the internal model's variant.
    h : float
        Sampling interval (s), > 0: the forward differences' step.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_ff",)

    def __init__(
        self, gains: ComputedTorqueGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("computed_torque", gains, h, u_limit)
        self._ff = Feedforward(joint_inverse(_model_joint(gains), gains.variant), self._h)

    @property
    def feedforward(self) -> Feedforward:
        """The feedforward (its internal model and last known desired positions)."""
        return self._ff

    def reset(self) -> None:
        """Forget the last known desired positions of the other joints."""
        self._ff.reset()

    def set_payload(self, mass: float) -> None:
        """Tell the internal model of a point mass (kg; 0 removes it) at the wrist centre: a
        known load (§6.2: "load variation can be accounted for, as long as the load variation
        is known"). Kept across :meth:`reset`."""
        _informed(self, mass)

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. 6.6: the clamped voltage (V), or NaN for non-finite inputs."""
        ff = self._ff
        if not ff.usable(measurement, reference):
            return nan
        u = ff.volts(reference)
        if isnan(u):  # overflow inside the model; state unchanged
            return nan
        ff.remember(reference)
        return clamp(u, self._limit)


class ComputedTorqueApdGains(AdaptivePdGains):
    """Gains of the adaptive PD feedback layer of §6.2.2: those of ``adaptive_pd`` (§5.2.1).

    kv (eq. 5.28 as printed, Kv[1/s]·h), mu, p0, learning (s) and forcing (0/1), validated as
    :class:`~puma_dsp.laws.adaptive_pd.AdaptivePdGains`; plus the joint and the internal
    model's variant. The thesis: μ = 0.99, P0 = 1000, Kv = 0.4.
    """

    LAW: ClassVar[str] = "computed_torque_apd"


class ComputedTorqueApdLaw(ClampedLaw[ComputedTorqueApdGains]):
    """Computed torque with an adaptive PD feedback layer (§6.2.2, Fig 6.1):

        u(k) = clamp(u_ff(k) + u_fb(k)),   u_ff = V_j of eq. 6.6,
        u_fb = ((Kp·h + Kd)/h)·e(k) − (Kd/h)·e(k−1),   e = reference.q − y(k)

    with (Kp, Kd) redesigned every sample on the RLS estimate of the joint's second-order
    model (:class:`~puma_dsp.laws.adaptive_pd.AdaptivePdFeedback`, eq. 5.23-5.29). As the
    thesis says, the feedforward is fixed and only the feedback adapts; the identifier is fed
    the *total* applied input u(k−1) (after the clamp) and the measured position.

    The PD has no integral action: a constant torque the model misses (the ``mismatch``
    scenario's half gravity, 3.69 V on joint 2 at the standard move's end) leaves a static
    error of that voltage over Kp (≈ 1e-3 rad with the Kp ≈ 3700 V/rad the estimate settles
    to), a hundredth of the thesis's 0.11 rad for the feedforward alone (here the arm falls
    ≈ 1.7 rad without feedback).

    Parameters
    ----------
    gains : ComputedTorqueApdGains
        Kv, μ, P0, learning period, forcing flag, the joint (its row of the inverse model and
        θ0 from its ZOH model) and the internal model's variant.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.
    """

    __slots__ = ("_fb", "_ff", "_u1")

    def __init__(
        self, gains: ComputedTorqueApdGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("computed_torque_apd", gains, h, u_limit)
        joint = _model_joint(gains)
        self._ff = Feedforward(joint_inverse(joint, gains.variant), self._h)
        self._fb = adaptive_pd_feedback(joint, gains, self._h)
        self._u1 = 0.0

    @property
    def feedforward(self) -> Feedforward:
        """The feedforward (its internal model and last known desired positions)."""
        return self._ff

    @property
    def feedback(self) -> AdaptivePdFeedback:
        """The identifier, PD design and PD."""
        return self._fb

    @property
    def estimator(self) -> Rls:
        """The feedback layer's RLS estimator."""
        return self._fb.estimator

    @property
    def fault(self) -> str:
        """"" or the latest PD design fallback, one sentence."""
        return self._fb.fault

    def reset(self) -> None:
        """Back to θ0 and the initial PD, no past error or output, no known positions."""
        self._ff.reset()
        self._fb.reset()
        self._u1 = 0.0


    def set_payload(self, mass: float) -> None:
        """Tell the feedforward's internal model of a point mass (kg; 0 removes it) at the
        wrist centre, as :meth:`ComputedTorqueLaw.set_payload`."""
        _informed(self, mass)
    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: the clamped voltage (V), or NaN (state unchanged) for unusable inputs."""
        ff = self._ff
        if not ff.usable(measurement, reference):
            return nan
        u_ff = ff.volts(reference)
        if isnan(u_ff):
            return nan
        u_fb = self._fb.update(reference.q - measurement, measurement, self._u1)
        u = clamp(u_ff + u_fb, self._limit)
        if isnan(u):  # the feedback refused its inputs (|y| ≥ 1e6 rad): it is unchanged
            return nan
        ff.remember(reference)
        self._u1 = u
        return u


__all__ = [
    "ComputedTorqueApdGains",
    "ComputedTorqueApdLaw",
    "ComputedTorqueGains",
    "ComputedTorqueLaw",
]
