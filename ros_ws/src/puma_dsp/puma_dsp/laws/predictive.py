"""The predictive laws of thesis §4.4: adapted Monoreg (§4.4.1) and output feedback (§4.4.2).

Both are designed in their constructor on their joint's ZOH model (eq. 2.33 at the law's h,
:mod:`puma_dsp.design.predictive`) from the reference trajectory's decay α per sample and the
horizon H (samples). Both give the motor voltage (V), clamped to ±u_limit, from the measured
joint angle y(k) (rad) and the setpoint Cp (rad).

Future setpoints: the thesis's laws assume the setpoint constant over the horizon (§4.4.1.2,
§4.4.2.2), so Cp is ``reference.q`` of the current sample; ``reference.qd`` and
``reference.qdd`` are not used (a non-finite one still gives NaN). Along a move this leaves a lag
of about qd·H·h/(1 − α^H) for Monoreg, which the thesis accepts ("in 5 ms the setpoint does not
change very much", §4.4.3).

After :meth:`reset` both laws assume the joint has been at rest, with 0 V applied, at the angle
their first step measures: the internal model starts there, so the first sample brings no
spurious motion into the predictions. (The models have an integrator, so any constant angle is a
rest state.)
"""

from __future__ import annotations

import functools
from math import isnan, nan
from operator import mul
from typing import ClassVar

import numpy as np

from puma_description.linear import DiscreteModel
from puma_dsp.design.predictive import (
    MonoregDesign,
    OutputFeedbackDesign,
    monoreg_design,
    output_feedback_design,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, gain
from puma_dsp.laws.base import ClampedLaw, Reference, clamp, finite_inputs
from puma_dsp.laws.model_gains import ModelGains

COMPENSATION = ((0.0, "none"), (1.0, "least-squares line"))
"""The choices of :attr:`OutputFeedbackGains.compensation`."""


class MonoregGains(ModelGains):
    """Tuning parameters of the adapted Monoreg law (§4.4.1.1)."""

    LAW: ClassVar[str] = "monoreg"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.47")
    """The reference trajectory's decay per sample α. The thesis's rule: α* = exp(−h/τ) for the
    system time constant τ; α < α* is faster with larger inputs."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 4.48")
    """The coincidence horizon H (stored as a float, like every gain). H = 1 inverts the model
    and is unstable: the ZOH zero at −2.57 becomes a pole."""


class OutputFeedbackGains(ModelGains):
    """Tuning parameters of the output-feedback (inverse-model) law (§4.4.2.1)."""

    LAW: ClassVar[str] = "output_feedback"

    alpha: float = gain("per sample", positive=True, below=1.0, source="eq. 4.69")
    """The reference trajectory's decay per sample α (the thesis: close to 1 at 200 Hz; 0.95)."""
    horizon: float = gain("samples", positive=True, whole=1, source="eq. 4.68")
    """H; the thesis's H = 4 equates u(k) … u(k+3)."""
    window: float = gain("samples", positive=True, whole=2, source="§4.4.2.1")
    """N, the number of past model-mismatch samples the least-squares straight line is fitted
    to (the thesis does not state it; unused without the compensation)."""
    compensation: float = gain("(0 or 1)", choices=COMPENSATION, source="§4.4.2.1")
    """0: eq. (4.68)-(4.69) as derived, the reference trajectory from the measured y(k) and no
    mismatch term (the law of the thesis's results, §4.4.2.3: peak errors 0.2/0.3/0.25 rad,
    "poor static accuracy"); 1: the least-squares straight line through the model mismatch
    added to the trajectory's points (§4.4.2.1's second compensation technique)."""


@functools.lru_cache(maxsize=64)
def _monoreg(model: DiscreteModel, alpha: float, horizon: int) -> MonoregDesign:
    return monoreg_design(model, alpha, horizon)


@functools.lru_cache(maxsize=64)
def _output_feedback(
    model: DiscreteModel, alpha: float, horizon: int, window: int
) -> OutputFeedbackDesign:
    return output_feedback_design(model, alpha, horizon, window)


class MonoregLaw(ClampedLaw[MonoregGains]):
    """The adapted Monoreg law, eq. (4.63), with the state rebuilt from the measured angle.

    u(k) = [(1 − α^H)·(Cp − y(k)) − C·(A^H − I)·x(k)] / P, clamped to ±u_limit.

    The internal model is the joint's ZOH model in observable canonical form
    (:func:`~puma_dsp.design.predictive.observable_form`, as the thesis's §5.5.1), whose state
    the DSP can know from the angle alone: x1(k) = y(k) is measured, and x2, x3 follow from the
    model's own update with the measured angle and the applied volts,

        x2(k+1) = −b2·y(k) + x3(k) + a2·u(k),   x3(k+1) = −b3·y(k) + a3·u(k),

    i.e. from y(k−1), y(k−2), u(k−1), u(k−2). For the linear model this is its exact state (a
    dead-beat observer), so the law is the state feedback of
    :attr:`~puma_dsp.design.predictive.MonoregDesign.feedback`.

    Parameters
    ----------
    gains : MonoregGains
        α, H and the joint whose ZOH model the law is designed on.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.

    Notes
    -----
    The update uses the clamped (applied) u, so the rebuilt state is the model's response to
    what the motor got, and nothing winds up on a rail.
    """

    __slots__ = (
        "_a2", "_a3", "_b2", "_b3", "_design", "_k1", "_k2", "_k3", "_kr", "_rest", "_x2",
        "_x3",
    )

    def __init__(
        self, gains: MonoregGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("monoreg", gains, h, u_limit)
        design = _monoreg(gains.model(self._h), gains.alpha, int(gains.horizon))
        self._design = design
        self._kr = design.reference_gain
        self._k1, self._k2, self._k3 = (float(k) for k in design.feedback)
        _, self._b2, self._b3 = (float(x) for x in -design.a[:, 0])
        _, self._a2, self._a3 = (float(x) for x in design.b)
        self._x2 = self._x3 = 0.0
        self._rest = True

    @property
    def design(self) -> MonoregDesign:
        """The internal model, C·A^H and P of eq. (4.61)-(4.63)."""
        return self._design

    def reset(self) -> None:
        """Forget the past: the next step starts the model at rest at the angle it measures."""
        self._x2 = self._x3 = 0.0
        self._rest = True

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.63): the clamped voltage (V), or NaN for non-finite inputs."""
        if not finite_inputs(measurement, reference):
            return nan
        y = measurement
        cp = reference.q
        if self._rest:  # at rest at y: x = y·(1, −(b2 + b3), −b3), the model's integrator mode
            x2, x3 = -(self._b2 + self._b3) * y, -self._b3 * y
        else:
            x2, x3 = self._x2, self._x3
        u = clamp(self._kr * cp - self._k1 * y - self._k2 * x2 - self._k3 * x3, self._limit)
        if isnan(u):  # inf − inf from angles near 1e300 rad: keep the state finite
            return nan
        self._x2 = -self._b2 * y + x3 + self._a2 * u
        self._x3 = -self._b3 * y + self._a3 * u
        self._rest = False
        return u


class OutputFeedbackLaw(ClampedLaw[OutputFeedbackGains]):
    """The inverse-model predictive law of §4.4.2, optionally with least-squares mismatch
    compensation (``compensation`` = 1; the preset is 0, the law of the thesis's results).

    Every sample (:class:`~puma_dsp.design.predictive.OutputFeedbackDesign`):

    1. the internal model, the joint's ZOH difference equation driven by the applied volts,
       gives y_m(k); the mismatch is ε(k) = y(k) − y_m(k);
    2. with the compensation, a least-squares straight line through ε(k − N + 1) … ε(k)
       predicts ε̂(k + i); without it ε̂ = 0;
    3. u(k) solves the model's difference equation at k + H for the targets
       y_r(k + i) − ε̂(k + i) (eq. 4.68, 4.69), with the inputs over the horizon equal to u(k),
       and is clamped.

    Without mismatch (ε = 0) and H ≥ 4 this is proportional control,
    u = K·(Cp − y(k)) with K = −α·σ(α)/δ(1) (:attr:`~puma_dsp.design.predictive.
    OutputFeedbackDesign.proportional_gain`; 103 V/rad for joint 1 with α = 0.95), and so is
    the law without the compensation on any joint: a constant input disturbance d (gravity)
    leaves the static error d/K. With the compensation the line's slope adds the volts that
    explain the joint's drift from the model: d makes ε ramp by δ(1)/σ'(1)·d per sample, the
    compensation then supplies −d and the static error goes to 0 (the slope acts as an
    integrator).

    Parameters
    ----------
    gains : OutputFeedbackGains
        α, H, N and the joint whose ZOH model the law is designed on.
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0.

    Notes
    -----
    The internal model has an integrator and runs open loop, so under a steady disturbance
    y_m and ε drift without bound (0.49 rad/s on joint 2 holding 13.7 V of gravity at q = 0);
    the law depends only on differences of them, so this costs precision only after days.
    """

    __slots__ = (
        "_a1", "_a2", "_a3", "_b1", "_b2", "_b3", "_design", "_gain", "_past_u", "_past_y",
        "_rest", "_tc", "_ty", "_u", "_weights", "_window", "_ym",
    )

    def __init__(
        self, gains: OutputFeedbackGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("output_feedback", gains, h, u_limit)
        design = _output_feedback(
            gains.model(self._h), gains.alpha, int(gains.horizon), int(gains.window)
        )
        self._design = design
        _, self._b1, self._b2, self._b3 = (float(x) for x in design.b)
        self._a1, self._a2, self._a3 = (float(x) for x in design.a)
        self._ty, self._tc, self._gain = design.ty, design.tc, design.gain
        weights = design.mismatch if gains.compensation else np.zeros_like(design.mismatch)
        self._weights = tuple(float(w) for w in weights)
        self._past_y = tuple(float(p) for p in design.past_y)
        self._past_u = tuple(float(p) for p in design.past_u)
        self._ym = (0.0, 0.0, 0.0)  # y_m(k), y_m(k−1), y_m(k−2) once stepped
        self._u = (0.0, 0.0, 0.0)  # u(k−1), u(k−2), u(k−3)
        self._window = (0.0,) * len(self._weights)  # ε(k−1) … ε(k−N)
        self._rest = True

    @property
    def design(self) -> OutputFeedbackDesign:
        """The inverse model's coefficients."""
        return self._design

    def reset(self) -> None:
        """Forget the past: the next step starts the model at rest at the angle it measures."""
        self._ym = (0.0, 0.0, 0.0)
        self._u = (0.0, 0.0, 0.0)
        self._window = (0.0,) * len(self._weights)
        self._rest = True

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.68)-(4.69) with compensation: the clamped voltage (V), or NaN."""
        if not finite_inputs(measurement, reference):
            return nan
        y = measurement
        cp = reference.q
        u1, u2, u3 = self._u
        if self._rest:
            ym = ym1 = ym2 = y
        else:
            ym0, ym1, ym2 = self._ym
            ym = (-self._b1 * ym0 - self._b2 * ym1 - self._b3 * ym2
                  + self._a1 * u1 + self._a2 * u2 + self._a3 * u3)
            ym1, ym2 = ym0, ym1
        window = (y - ym, *self._window[:-1])
        fitted = sum(map(mul, self._weights, window))
        py0, py1, py2 = self._past_y
        pu1, pu2 = self._past_u
        u = clamp(
            (self._ty * y + self._tc * cp - fitted + py0 * ym + py1 * ym1 + py2 * ym2
             - pu1 * u1 - pu2 * u2) / self._gain,
            self._limit,
        )
        if isnan(u):  # inf − inf from angles near 1e300 rad: keep the state finite
            return nan
        self._ym = (ym, ym1, ym2)
        self._u = (u, u1, u2)
        self._window = window
        self._rest = False
        return u


__all__ = [
    "COMPENSATION",
    "MonoregGains",
    "MonoregLaw",
    "OutputFeedbackGains",
    "OutputFeedbackLaw",
]
