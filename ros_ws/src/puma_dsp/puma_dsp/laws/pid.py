"""Fixed-gain PD and PID control (thesis §4.1.1, §4.1.2).

All act on the position error e(k) = q_ref(k) − q(k) (rad) and give the motor voltage u(k)
(V), clamped to ±u_limit (default 40 V, the amplifier's rails: a ×4 amplifier behind a ±10 V
DAC, thesis §4.3.4). All start from the zero state (every past error and output 0): there is
no bumpless hold voltage; the DSP controller decides what to apply before the first step.

The PID comes in the three forms of §4.1: velocity (eq. 4.14, :class:`PidLaw`), positional
(eq. 4.11, :class:`PositionalPidLaw`) and the general R/S/T form (eq. 4.3, :class:`RstPidLaw`).
Unsaturated the three give the same outputs; they differ in how they leave a rail.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from math import isfinite, isnan, nan
from typing import ClassVar

from puma_dsp.laws.base import (
    DEFAULT_H,
    DEFAULT_U_LIMIT,
    ClampedLaw,
    Gains,
    GainSpec,
    Reference,
    clamp,
    finite_inputs,
)


@dataclass(frozen=True)
class PdGains(Gains):
    """Gains of the PD law, eq. (4.6): G_c(s) = Kp + Kd·s.

    Attributes
    ----------
    kp : float
        Proportional gain Kp (V/rad), ≥ 0.
    kd : float
        Derivative gain Kd (V·s/rad), ≥ 0.
    """

    LAW: ClassVar[str] = "pd"
    SPECS: ClassVar[tuple[GainSpec, ...]] = (GainSpec("kp", "V/rad"), GainSpec("kd", "V·s/rad"))

    kp: float
    kd: float


@dataclass(frozen=True)
class PidGains(Gains):
    """Gains of the PID law, eq. (4.11): Kg·[e + (h/Ti)·Σe + (Td/h)·Δe].

    Attributes
    ----------
    kg : float
        Loop gain Kg (V/rad), ≥ 0.
    ti : float
        Integral time Ti (s), > 0.
    td : float
        Derivative time Td (s), ≥ 0.
    """

    LAW: ClassVar[str] = "pid"
    SPECS: ClassVar[tuple[GainSpec, ...]] = (
        GainSpec("kg", "V/rad"),
        GainSpec("ti", "s", positive=True),
        GainSpec("td", "s"),
    )

    kg: float
    ti: float
    td: float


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


class PositionalPidLaw(ClampedLaw[PidGains]):
    """The PID law in positional form, eq. (4.11), with conditional integration.

    u(k) = Kg·e(k) + I(k) + (Kg·Td/h)·(e(k) − e(k−1)), clamped, with the running sum
    I(k) = (Kg·h/Ti)·Σ_{i=0}^{k−1} e(i) (V): the rectangle rule over the *past* errors, the sum
    that eq. (4.15)'s q1 = Kg·(h/Ti − 2·Td/h − 1) implies (the OCR'd "e(i − 1)" would put
    h/Ti into q2 instead).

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
    Unsaturated, this is the velocity form (:class:`PidLaw`) summed: the two give the same
    u(k) up to rounding. Saturated they differ. Anti-windup here is conditional integration:
    e(k) is *not* added to the sum when the unclamped u(k) lies beyond a rail in the direction
    of e(k) (u > u_limit with e > 0, or u < −u_limit with e < 0); otherwise it is, so an error
    that points back inside unwinds the sum at once. The output then follows the error: with
    the joint-1 preset an error step of 0.1 rad gives u = 980 V, then 80 V, 80 V … (P alone
    holds the rail) → 40 V every sample, where the velocity form swings to −40 V on the
    second sample and climbs back at 1.78 V per sample (see :class:`PidLaw`).

    After :meth:`reset` I(k) = e(k−1) = 0. ``reference.qd`` and ``reference.qdd`` are not
    used, but a non-finite one still makes :meth:`step` return NaN (see
    :meth:`puma_dsp.laws.base.ControlLaw.step`). Its name is ``"pid_positional"``
    (provisional: the law is not registered).
    """

    __slots__ = ("_e1", "_integral", "_kd", "_ki", "_kp")

    def __init__(
        self, gains: PidGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("pid_positional", gains, h, u_limit)
        self._kp = gains.kg
        self._ki = gains.kg * self._h / gains.ti
        self._kd = gains.kg * gains.td / self._h
        self._integral = self._e1 = 0.0

    @property
    def integral(self) -> float:
        """The running integral term I(k) = (Kg·h/Ti)·Σ e(i) the next step adds (V)."""
        return self._integral

    def reset(self) -> None:
        """Return to the zero state: I = e(k−1) = 0."""
        self._integral = self._e1 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.11): the clamped voltage (V), or NaN for non-finite inputs."""
        e = reference.q - measurement
        if not (isfinite(e) and isfinite(reference.qd) and isfinite(reference.qdd)):
            return nan
        u = self._kp * e + self._integral + self._kd * (e - self._e1)
        if isnan(u):  # inf − inf from errors near 1e300 rad: keep the state finite
            return nan
        limit = self._limit
        if u > limit:
            if e <= 0.0:
                self._integral += self._ki * e
            u = limit
        elif u < -limit:
            if e >= 0.0:
                self._integral += self._ki * e
            u = -limit
        else:
            self._integral += self._ki * e
        self._e1 = e
        return u


class PidStructure(StrEnum):
    """Where the PID's three parts take the reference, thesis Fig 4.1 (from its ref. [15]).

    The three share S(z), hence the closed-loop poles and the response to disturbances
    (eq. 4.5); they differ in T(z), the response to the reference.
    """

    ERROR = "error"
    """Fig 4.1a, the textbook PID of eq. (4.11): P, I and D all act on e = uc − y."""
    DERIVATIVE_ON_MEASUREMENT = "derivative_on_measurement"
    """Fig 4.1b: D acts on −y only, so a reference step gives no derivative kick."""
    SETPOINT_ON_INTEGRAL = "setpoint_on_integral"
    """Fig 4.1c, "set-point on I only": P and D act on −y, only I on e."""


@dataclass(frozen=True)
class RstPolynomials:
    """R(z), S(z), T(z) of eq. (4.3), R·U = T·Uc − S·Y, as coefficients of z², z, 1.

    R is monic, R(z) = (z + δ)(z − 1) (eq. 4.4): ``r`` = (1, δ − 1, −δ). S and T in V/rad.
    """

    r: tuple[float, float, float]
    s: tuple[float, float, float]
    t: tuple[float, float, float]


def pid_rst_polynomials(
    gains: PidGains, h: float, structure: PidStructure = PidStructure.ERROR
) -> RstPolynomials:
    """The PID of eq. (4.11) in the R/S/T form of eq. (4.3)-(4.4), for one of Fig 4.1's structures.

    Without a derivative filter δ = 0, R(z) = z(z − 1). Each structure is
    u(k) = Kg·[(a·uc − y) + (h/Ti)·Σ_{i<k} e(i) + (Td/h)·Δ(b·uc − y)] with e = uc − y and
    a, b ∈ {0, 1}; multiplying by (1 − z⁻¹) gives S = (q0, q1, q2) of eq. (4.15) for every
    structure and T = S (a = b = 1, Fig 4.1a), T = Kg·(1, h/Ti − 1, 0) (a = 1, b = 0,
    Fig 4.1b), T = Kg·(0, h/Ti, 0) (a = b = 0, Fig 4.1c). h in s.
    """
    s = pid_coefficients(gains, h)
    integral = gains.kg * h / gains.ti
    t = {
        PidStructure.ERROR: s,
        PidStructure.DERIVATIVE_ON_MEASUREMENT: (gains.kg, integral - gains.kg, 0.0),
        PidStructure.SETPOINT_ON_INTEGRAL: (0.0, integral, 0.0),
    }[structure]
    return RstPolynomials(r=(1.0, -1.0, 0.0), s=s, t=t)


class RstPidLaw(ClampedLaw[PidGains]):
    """The PID law in the general R/S/T form of eq. (4.3): R(z)·U(z) = T(z)·Uc(z) − S(z)·Y(z).

    u(k) = −r1·u(k−1) − r2·u(k−2) + Σ_{i=0}^{2} [t_i·uc(k−i) − s_i·y(k−i)], clamped, with
    uc = ``reference.q`` and y = the measurement (rad); R, S, T from
    :func:`pid_rst_polynomials`.

    Parameters
    ----------
    gains : PidGains
        Kg (V/rad), Ti (s), Td (s).
    h : float
        Sampling interval (s), > 0.
    u_limit : float
        Output clamp (V), > 0: u(k) is limited to [−u_limit, u_limit].
    structure : PidStructure
        Which of Fig 4.1's structures T(z) encodes; the textbook one (eq. 4.11) by default.

    Notes
    -----
    With ``PidStructure.ERROR`` the recursion is eq. (4.14) term for term, so unsaturated
    this law, :class:`PidLaw` and :class:`PositionalPidLaw` give the same outputs. The past
    outputs u(k−1), u(k−2) it stores are the *clamped* ones, the voltages actually applied, so
    saturated it also behaves as :class:`PidLaw`, swing to the opposite rail after a
    saturating error step included; ``PidStructure.DERIVATIVE_ON_MEASUREMENT`` has no such
    kick for a reference step (only a step in y produces one).

    After :meth:`reset` every stored u, uc and y is 0. ``reference.qd`` and ``reference.qdd``
    are not used, but a non-finite one still makes :meth:`step` return NaN (see
    :meth:`puma_dsp.laws.base.ControlLaw.step`). Its name is ``"pid_rst"`` (provisional: the
    law is not registered).
    """

    __slots__ = (
        "_c1",
        "_c2",
        "_polynomials",
        "_r1",
        "_r2",
        "_s0",
        "_s1",
        "_s2",
        "_structure",
        "_t0",
        "_t1",
        "_t2",
        "_u1",
        "_u2",
        "_y1",
        "_y2",
    )

    def __init__(
        self,
        gains: PidGains,
        h: float = DEFAULT_H,
        u_limit: float = DEFAULT_U_LIMIT,
        structure: PidStructure = PidStructure.ERROR,
    ) -> None:
        super().__init__("pid_rst", gains, h, u_limit)
        self._structure = PidStructure(structure)
        self._polynomials = pid_rst_polynomials(gains, self._h, self._structure)
        _, self._r1, self._r2 = self._polynomials.r
        self._s0, self._s1, self._s2 = self._polynomials.s
        self._t0, self._t1, self._t2 = self._polynomials.t
        self._u1 = self._u2 = self._c1 = self._c2 = self._y1 = self._y2 = 0.0

    @property
    def structure(self) -> PidStructure:
        """Which of Fig 4.1's structures T(z) encodes."""
        return self._structure

    @property
    def polynomials(self) -> RstPolynomials:
        """R, S and T of eq. (4.3)."""
        return self._polynomials

    def reset(self) -> None:
        """Return to the zero state: every stored u, uc and y is 0."""
        self._u1 = self._u2 = self._c1 = self._c2 = self._y1 = self._y2 = 0.0

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample of eq. (4.3): the clamped voltage (V), or NaN for non-finite inputs."""
        if not finite_inputs(measurement, reference):
            return nan
        c, y = reference.q, measurement
        c1, y1 = self._c1, self._y1
        u = clamp(
            self._t0 * c + self._t1 * c1 + self._t2 * self._c2
            - self._s0 * y - self._s1 * y1 - self._s2 * self._y2
            - self._r1 * self._u1 - self._r2 * self._u2,
            self._limit,
        )
        if isnan(u):  # inf − inf from inputs near 1e300 rad: keep the state finite
            return nan
        self._u2, self._u1 = self._u1, u
        self._c2, self._c1 = c1, c
        self._y2, self._y1 = y1, y
        return u

    def __repr__(self) -> str:
        return (
            f"RstPidLaw({self._gains!r}, h={self._h!r}, u_limit={self._limit!r}, "
            f"structure={self._structure!r})"
        )


__all__ = [
    "DEFAULT_H",
    "DEFAULT_U_LIMIT",
    "PdGains",
    "PdLaw",
    "PidGains",
    "PidLaw",
    "PidStructure",
    "PositionalPidLaw",
    "RstPidLaw",
    "RstPolynomials",
    "pd_coefficients",
    "pid_coefficients",
    "pid_rst_polynomials",
]
