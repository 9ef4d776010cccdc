"""Fixed-gain PD and PID control (thesis §4.1.1, §4.1.2).

All act on the position error e(k) = q_ref(k) − q(k) (rad) and give the motor voltage u(k)
(V), clamped to ±u_limit (default 40 V, the amplifier's rails: a ×4 amplifier behind a ±10 V
DAC, thesis §4.3.4). All start from the zero state (every past error and output 0): there is
no bumpless hold voltage; the DSP controller decides what to apply before the first step.

The PID is the velocity form of eq. (4.14) (:class:`PidLaw`), which unsaturated equals the
positional form of eq. (4.11). Their gains, :class:`PdGains` and :class:`PidGains`, are declared
with the §4.1 procedures that tune them (:mod:`puma_dsp.design.pid_design`).
"""

from __future__ import annotations

from math import isfinite, isnan, nan

from puma_dsp.design.pid_design import PdGains, PidGains
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT
from puma_dsp.laws.base import ClampedLaw, Reference, clamp


def pd_coefficients(gains: PdGains, h: float) -> tuple[float, float]:
    """The coefficients (b0, b1) of eq. (4.9): u(k) = b0·e(k) + b1·e(k−1).

    b0 = (Kp·h + Kd)/h (V/rad), b1 = −Kd/h (V/rad); h in s.
    """
    return (gains.kp * h + gains.kd) / h, -gains.kd / h


def pid_coefficients(gains: PidGains, h: float) -> tuple[float, float, float]:
    """The coefficients (q0, q1, q2) of eq. (4.15), all in V/rad; h in s.

    q0 = Kg·(1 + Td/h), q1 = Kg·(h/Ti − 2·Td/h − 1), q2 = Kg·Td/h.
    """
    kg, ti, td = gains.kg, gains.ti, gains.td
    return kg * (1.0 + td / h), kg * (h / ti - 2.0 * td / h - 1.0), kg * td / h


class PdLaw(ClampedLaw[PdGains]):
    """The PD law of eq. (4.9): u(k) = ((Kp·h + Kd)/h)·e(k) − (Kd/h)·e(k−1), clamped.

    Parameters
    ----------
    gains : PdGains
        Kp (V/rad) and Kd (V·s/rad).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0: u(k) is limited to [−u_limit, u_limit].

    Notes
    -----
    The law stores only e(k−1) (0 after :meth:`reset`), so the clamp has no state to wind up.
    ``reference.qd`` and ``reference.qdd`` are not used, but a non-finite one still makes
    :meth:`step` return NaN (see :meth:`puma_dsp.laws.base.ControlLaw.step`).
    """

    __slots__ = ("_b0", "_b1", "_e1")

    def __init__(
        self, gains: PdGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("pd", gains, h, u_limit)
        self._b0, self._b1 = pd_coefficients(gains, self._h)
        self._e1 = 0.0

    @property
    def coefficients(self) -> tuple[float, float]:
        """(b0, b1) of eq. (4.9), V/rad."""
        return self._b0, self._b1

    def reset(self) -> None:
        """Forget the past error: e(k−1) = 0."""
        self._e1 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.9): the clamped voltage (V), or NaN for non-finite inputs."""
        e = reference.q - measurement
        if not (isfinite(e) and isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        u = clamp(self._b0 * e + self._b1 * self._e1, self._limit)
        if isnan(u):  # inf − inf from errors near 1e300 rad: keep the state finite
            return nan
        self._e1 = e
        return u


class PidLaw(ClampedLaw[PidGains]):
    """The PID law in velocity form, eq. (4.14): u(k) = u(k−1) + q0·e(k) + q1·e(k−1) + q2·e(k−2).

    q0, q1, q2 from eq. (4.15) (:func:`pid_coefficients`); its z-transform is eq. (4.13),
    U(z)/E(z) = (q0 + q1·z⁻¹ + q2·z⁻²)/(1 − z⁻¹).

    Parameters
    ----------
    gains : PidGains
        Kg (V/rad), Ti (s), Td (s).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0: u(k) is limited to [−u_limit, u_limit].

    Notes
    -----
    Anti-windup: the law stores the *clamped* u(k) as the next step's u(k−1). In velocity form
    the integrator is u itself, so clamping the stored value stops the integral winding up while
    the output sits on a rail: the output leaves the rail on the first sample whose increment
    q0·e(k) + q1·e(k−1) + q2·e(k−2) points back inside, e.g. as soon as the error changes sign.
    The price, with derivative action: the clamp also discards the derivative kick, and its
    reversal next sample is not discarded. With the joint-1 preset an error step of 0.1 rad
    gives u(0) = 980 V → 40 V, then 40 + (q0 + q1)·0.1 = −858 V → −40 V, from where the
    output climbs only at Kg·h/Ti·0.1 = 1.78 V per sample. Any error step above 40/q0 ≈ 4 mrad
    turns u(1) negative (above 80/|q0 + q1| ≈ 9 mrad, onto the −40 V rail). Smooth references
    (the thesis's splines) keep Δe small and do not meet it. Without a clamp the law is
    exactly eq. (4.14).

    After :meth:`reset` u(k−1) = e(k−1) = e(k−2) = 0. ``reference.qd`` and ``reference.qdd``
    are not used, but a non-finite one still makes :meth:`step` return NaN (see
    :meth:`puma_dsp.laws.base.ControlLaw.step`).
    """

    __slots__ = ("_e1", "_e2", "_q0", "_q1", "_q2", "_u1")

    def __init__(
        self, gains: PidGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("pid", gains, h, u_limit)
        self._q0, self._q1, self._q2 = pid_coefficients(gains, self._h)
        self._u1 = self._e1 = self._e2 = 0.0

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """(q0, q1, q2) of eq. (4.15), V/rad."""
        return self._q0, self._q1, self._q2

    def reset(self) -> None:
        """Return to the zero state: u(k−1) = e(k−1) = e(k−2) = 0."""
        self._u1 = self._e1 = self._e2 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.14): the clamped voltage (V), or NaN for non-finite inputs."""
        e = reference.q - measurement
        if not (isfinite(e) and isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        e1 = self._e1
        u = clamp(self._u1 + self._q0 * e + self._q1 * e1 + self._q2 * self._e2, self._limit)
        if isnan(u):  # inf − inf from errors near 1e300 rad: keep the state finite
            return nan
        self._u1 = u
        self._e2 = e1
        self._e1 = e
        return u


__all__ = [
    "PdGains",
    "PdLaw",
    "PidGains",
    "PidLaw",
    "pd_coefficients",
    "pid_coefficients",
]
