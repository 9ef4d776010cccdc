"""Lead, lag and lag-lead compensators by Bode design in the w-plane (thesis §4.2, eq. 4.16-4.25).

The plant is a joint's ZOH model G(z) (:meth:`puma_description.linear.LinearJointModel.zoh`). The
bilinear transform of eq. (4.16),

    w = (2/h)·(z − 1)/(z + 1),

maps it to G(w), a rational function whose Bode plot on w = jν (ν in rad/s) is the z-domain
frequency response G(e^{jωh}) read at ν = (2/h)·tan(ωh/2): close to G(s)'s at low frequency, so
the continuous-time Bode procedures apply. Each compensator is

    D(w) = K·Π (1 + a_i·τ_i·w)/(1 + τ_i·w)        (eq. 4.17 lead a > 1, eq. 4.22 lag a < 1),

K from the velocity-error constant (eq. 4.21: Kv = lim_{w→0} w·K·G(w), in 1/s; the networks
have unit DC gain), and D(z) follows by substituting eq. (4.16) back
(:func:`scipy.signal.bilinear`). Phase margins are in degrees, frequencies in rad/s.

Each procedure leaves one rule-of-thumb choice, which the thesis fixes by hand and checks on the
Bode plot: the safety margin ε of the lead (eq. 4.18, thesis 5°) and of the lag (eq. 4.23, 5°),
and the phase the lag-lead's lag section supplies (§4.2.3.1, 15°). Given, the procedure runs as
printed; left ``None`` (the default), it is solved for (:func:`scipy.optimize.brentq`) so that
the compensated loop's phase margin equals the specification. If K alone already gives it, no
network is added and D = K (§4.2.1: compensate "if it is found unsatisfactory").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Literal

import numpy as np
import scipy  # submodules load on first use: no scipy.signal in a PID DSP
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from puma_description.linear import DiscreteModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
Respond = Callable[[FloatArray], ComplexArray]
Kind = Literal["lead", "lag", "lag_lead"]

MAX_LEAD_DEG = 60.0
"""The most phase (deg) one lead network may supply; above it the thesis uses two (§4.2.1.1)."""

_W_GRID = np.geomspace(1e-2, 1e5, 3000)
"""w-plane frequencies (rad/s) on which crossings are bracketed and phases unwrapped."""

_TYPE_1_TOLERANCE = 1e-9


class DesignError(ValueError):
    """A specification is out of range or cannot be met; the message names the parameter."""


@dataclass(frozen=True)
class Network:
    """One first-order network (1 + a·τ·w)/(1 + τ·w): lead if a > 1 (eq. 4.17), lag if a < 1.

    Attributes
    ----------
    a : float
        The ratio of the corner frequencies, 1/τ over 1/(a·τ) (dimensionless).
    tau : float
        τ (s): the pole is at w = −1/τ, the zero at w = −1/(a·τ).
    """

    a: float
    tau: float

    def polynomials(self) -> tuple[list[float], list[float]]:
        """(numerator, denominator) in w, descending powers: [a·τ, 1], [τ, 1]."""
        return [self.a * self.tau, 1.0], [self.tau, 1.0]


@dataclass(frozen=True)
class Compensator:
    """A designed compensator D(w) = K·Π networks, and D(z) by eq. (4.16).

    Attributes
    ----------
    kind : {"lead", "lag", "lag_lead"}
        The procedure that designed it.
    h : float
        The sampling interval (s) of the plant model and of D(z).
    gain : float
        K (V/rad): the DC gain, set by the Kv specification.
    networks : tuple of Network
        Lead: (lead,); lag: (lag,); lag-lead: (lag, lead) with a_lag·a_lead = 1 (eq. 4.25).
    crossover : float
        The gain-crossover frequency ν_c (rad/s) of K·G(w)·Π networks in the w-plane; the
        z-domain crossover is ω_c = (2/h)·atan(ν_c·h/2).
    """

    kind: Kind
    h: float
    gain: float
    networks: tuple[Network, ...]
    crossover: float

    def w_plane(self) -> tuple[FloatArray, FloatArray]:
        """(numerator, denominator) of D(w), descending powers of w; V/rad."""
        num, den = [self.gain], [1.0]
        for network in self.networks:
            n, d = network.polynomials()
            num, den = list(np.polymul(num, n)), list(np.polymul(den, d))
        return np.array(num, dtype=np.float64), np.array(den, dtype=np.float64)

    def z_plane(self) -> tuple[FloatArray, FloatArray]:
        """(b, a) of D(z) = b(z)/a(z), descending powers of z, a[0] = 1; V/rad.

        The difference equation is u(k) = Σ b_i·e(k − i) − Σ_{i≥1} a_i·u(k − i).
        """
        b, a = scipy.signal.bilinear(*self.w_plane(), fs=1.0 / self.h)
        return np.asarray(b, dtype=np.float64), np.asarray(a, dtype=np.float64)


def _from_z(coefficients: Sequence[float], degree: int, h: float) -> Polynomial:
    """Σ c_q·z^q with z = (2/h + w)/(2/h − w), times (2/h − w)^degree: a polynomial in w."""
    plus, minus = Polynomial([2.0 / h, 1.0]), Polynomial([2.0 / h, -1.0])
    ascending = list(coefficients)[::-1]
    return sum(
        (c * plus**q * minus ** (degree - q) for q, c in enumerate(ascending)),
        start=Polynomial([0.0]),
    )


def w_plane(plant: DiscreteModel) -> tuple[FloatArray, FloatArray]:
    """G(w): the ZOH model mapped by eq. (4.16), as (numerator, denominator) in w.

    Descending powers of w, the denominator monic. For joint 1 at h = 5 ms this is the thesis's
    2.846e-6·(w² − 344.6 w − 511 800)(w − 400)/(w (w + 251.35)(w + 37.855)) rad/V.
    """
    degree = max(len(plant.num), len(plant.den)) - 1
    num = np.asarray(_from_z(plant.num, degree, plant.h).coef[::-1], dtype=np.float64)
    den = np.asarray(_from_z(plant.den, degree, plant.h).coef[::-1], dtype=np.float64)
    return np.trim_zeros(num / den[0], "f"), den / den[0]


class _Bode:
    """A loop's frequency response, with its phase unwrapped from the lowest grid frequency."""

    def __init__(self, respond: Respond, grid: FloatArray) -> None:
        self._respond = respond
        self._log_grid = np.log(grid)
        self.grid = grid
        values = respond(grid)
        self.log_magnitude = np.log(np.abs(values))
        self.phase = np.unwrap(np.angle(values))

    def value(self, nu: float) -> complex:
        return complex(self._respond(np.array([nu]))[0])

    def phase_deg(self, nu: float) -> float:
        """∠L(jν) in degrees, on the branch continuous from the lowest grid frequency."""
        angle = float(np.angle(self.value(nu)))
        near = float(np.interp(math.log(nu), self._log_grid, self.phase))
        return math.degrees(angle + 2.0 * math.pi * round((near - angle) / (2.0 * math.pi)))

    def _first_fall(self, sampled: FloatArray, exact: Callable[[float], float], what: str) -> float:
        """The lowest frequency where ``exact`` falls through 0 (bracketed on the grid)."""
        falls = np.flatnonzero((sampled[:-1] > 0.0) & (sampled[1:] <= 0.0))
        if falls.size == 0:
            raise DesignError(f"the loop never {what} between {self.grid[0]} and {self.grid[-1]}")
        i = int(falls[0])
        return float(scipy.optimize.brentq(exact, self.grid[i], self.grid[i + 1], xtol=1e-12))

    def where_magnitude(self, level: float) -> float:
        """The lowest ν (rad/s) where |L(jν)| falls to ``level``."""
        target = math.log(level)
        return self._first_fall(
            self.log_magnitude - target,
            lambda nu: math.log(abs(self.value(nu))) - target,
            f"falls to the magnitude {level!r}",
        )

    def where_phase(self, degrees: float) -> float:
        """The lowest ν (rad/s) where ∠L(jν) falls to ``degrees``."""
        return self._first_fall(
            np.degrees(self.phase) - degrees,
            lambda nu: self.phase_deg(nu) - degrees,
            f"reaches the phase {degrees!r} deg",
        )

    def margin(self) -> tuple[float, float]:
        """(phase margin in deg, gain-crossover frequency in rad/s)."""
        crossover = self.where_magnitude(1.0)
        return 180.0 + self.phase_deg(crossover), crossover


def _networks_response(networks: Sequence[Network], nu: FloatArray) -> ComplexArray:
    """Π (1 + a·τ·jν)/(1 + τ·jν) at the frequencies ``nu`` (rad/s)."""
    response = np.ones(nu.shape, dtype=np.complex128)
    for network in networks:
        response *= (1.0 + 1j * network.a * network.tau * nu) / (1.0 + 1j * network.tau * nu)
    return response


class _Loop:
    """K·G(w) of a plant at the gain K that gives the specified Kv."""

    def __init__(self, plant: DiscreteModel, kv: float) -> None:
        self.h = plant.h
        self.gain = kv / velocity_constant(plant.num, plant.den, plant.h)
        self._num, self._den = w_plane(plant)
        self.bode = self.compensated(())
        self.margin = self.bode.margin()

    def compensated(self, networks: Sequence[Network]) -> _Bode:
        """The Bode data of K·G(w)·Π networks."""

        def respond(nu: FloatArray) -> ComplexArray:
            _, g = scipy.signal.freqs(self._num, self._den, worN=nu)
            return np.asarray(self.gain * g * _networks_response(networks, nu))

        return _Bode(respond, _W_GRID)

    def compensator(self, kind: Kind, networks: tuple[Network, ...]) -> Compensator:
        crossover = self.compensated(networks).margin()[1]
        return Compensator(kind, self.h, self.gain, networks, crossover)


def _check(
    name: str, value: object, unit: str, low: float, high: float = math.inf, *, closed: bool = False
) -> float:
    """``value`` as a finite float above ``low`` (or at it, if ``closed``) and below ``high``.

    Raises :class:`DesignError` naming ``name`` and the value otherwise.
    """
    unit = f" {unit}" if unit else ""
    if high < math.inf:
        rule = f"a finite number between {low:g} and {high:g}{unit} (exclusive)"
    else:
        rule = f"a finite number {'at least' if closed else 'above'} {low:g}{unit}"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise DesignError(f"{name} is {value!r}; it must be {rule}")
    number = float(value)
    above = low <= number if closed else low < number
    if not (math.isfinite(number) and above and number < high):
        raise DesignError(f"{name} is {number!r}{unit}; it must be {rule}")
    return number


def _check_specs(kv: float, phase_margin_deg: float) -> tuple[float, float]:
    margin = _check("phase_margin_deg", phase_margin_deg, "deg", 0.0, 90.0)
    return _check("kv", kv, "1/s", 0.0), margin


def _solve(
    achieved: Callable[[float], float], target: float, low: float, high: float, what: str
) -> float:
    """The x in [low, high] where achieved(x) = target (the phase margin), by brentq."""
    at_low, at_high = achieved(low) - target, achieved(high) - target
    if at_low * at_high > 0.0:
        raise DesignError(
            f"phase_margin_deg {target!r} deg is out of reach: {what} from {low:.4g} to "
            f"{high:.4g} gives {at_low + target:.2f} to {at_high + target:.2f} deg"
        )
    return float(scipy.optimize.brentq(lambda x: achieved(x) - target, low, high, xtol=1e-10))


def _compensate(
    kind: Kind,
    plant: DiscreteModel,
    kv: float,
    phase_margin_deg: float,
    networks: Callable[[_Loop], tuple[Network, ...]],
) -> Compensator:
    """The frame of the three procedures, on specifications already checked.

    K from Kv (eq. 4.21); if K·G(w) alone has the phase margin Φs or more, D = K and no network
    is added ("if it is found unsatisfactory", §4.2.1); otherwise ``networks`` designs them on
    the uncompensated loop.
    """
    loop = _Loop(plant, kv)
    if loop.margin[0] >= phase_margin_deg:
        return loop.compensator(kind, ())
    return loop.compensator(kind, networks(loop))


def _lead_network(bode: _Bode, phi_m_deg: float) -> Network:
    """Steps 4-6 of §4.2.1.1: a from Φm (eq. 4.19), centred where |L| = 1/√a (eq. 4.20).

    The maximum phase Φm of (1 + aτw)/(1 + τw) is at ν_m = 1/(τ·√a), where its gain is √a
    (10·log10 a dB); the printed eq. (4.20) garbles this to τ = ω_c/a.
    """
    if not 0.0 <= phi_m_deg <= MAX_LEAD_DEG:
        raise DesignError(
            f"the lead must supply {phi_m_deg:.2f} deg; one network gives 0 to {MAX_LEAD_DEG} "
            "deg (the thesis uses two above 60 deg)"
        )
    sine = math.sin(math.radians(phi_m_deg))
    a = (1.0 + sine) / (1.0 - sine)
    nu_m = bode.where_magnitude(1.0 / math.sqrt(a))
    return Network(a, 1.0 / (nu_m * math.sqrt(a)))


def _lead_networks(
    loop: _Loop, phase_margin_deg: float, safety_deg: float | None
) -> tuple[Network]:
    """§4.2.1.1 on the loop: Φm = Φs − Φ1 + ε (eq. 4.18), or the Φm that gives exactly Φs."""
    if safety_deg is None:
        # Centred on the new crossover, the lead's gain √a puts the crossover exactly at ν_m.
        def achieved(phi_m: float) -> float:
            network = _lead_network(loop.bode, phi_m)
            nu_m = 1.0 / (network.tau * math.sqrt(network.a))
            return 180.0 + loop.bode.phase_deg(nu_m) + phi_m

        phi_m = _solve(achieved, phase_margin_deg, 0.0, MAX_LEAD_DEG, "a lead of")
    else:
        safety = _check("safety_deg", safety_deg, "deg", 0.0, closed=True)
        phi_m = phase_margin_deg - loop.margin[0] + safety
    return (_lead_network(loop.bode, phi_m),)


def design_lead(
    plant: DiscreteModel, kv: float, phase_margin_deg: float, safety_deg: float | None = None
) -> Compensator:
    """Phase-lead compensator by the procedure of §4.2.1.1 (eq. 4.17-4.20) in the w-plane.

    Parameters
    ----------
    plant : DiscreteModel
        The joint's ZOH model G(z) (rad/V) at the law's sampling interval.
    kv : float
        Velocity-error constant (1/s), > 0: sets K (eq. 4.21; e_ss = 1/Kv for a unit ramp).
    phase_margin_deg : float
        Specified phase margin Φs (deg), 0 < Φs < 90.
    safety_deg : float or None
        ε of eq. (4.18) (deg), ≥ 0: Φm = Φs − Φ1 + ε, Φ1 the uncompensated phase margin. None
        (default): Φm is solved so that the compensated phase margin equals Φs.

    Raises
    ------
    DesignError
        A specification out of range, naming it, or a Φs that needs more than one network's 60°.
    """
    kv, phase_margin_deg = _check_specs(kv, phase_margin_deg)
    return _compensate(
        "lead", plant, kv, phase_margin_deg,
        lambda loop: _lead_networks(loop, phase_margin_deg, safety_deg),
    )


def _lag_network(bode: _Bode, phi_2_deg: float, corner_ratio: float) -> Network:
    """Steps 2-4 of §4.2.2.1: crossover ν_c2 where the phase margin is Φ2 (eq. 4.23),
    20·log10 a = −|L(jν_c2)| dB, upper corner 1/(a·τ) = ν_c2/corner_ratio (eq. 4.24)."""
    nu_c2 = bode.where_phase(phi_2_deg - 180.0)
    a = 1.0 / abs(bode.value(nu_c2))
    return Network(a, corner_ratio / (a * nu_c2))


def _lag_networks(
    loop: _Loop, phase_margin_deg: float, corner_ratio: float, safety_deg: float | None
) -> tuple[Network]:
    """§4.2.2.1 on the loop: Φ2 = Φs + ε (eq. 4.23), or the Φ2 that gives exactly Φs."""
    if safety_deg is None:
        phi_2 = _solve(
            lambda p: loop.compensated((_lag_network(loop.bode, p, corner_ratio),)).margin()[0],
            phase_margin_deg,
            phase_margin_deg,
            89.0,
            "a crossover where the uncompensated phase margin is",
        )
    else:
        phi_2 = phase_margin_deg + _check("safety_deg", safety_deg, "deg", 0.0, closed=True)
    return (_lag_network(loop.bode, phi_2, corner_ratio),)


def design_lag(
    plant: DiscreteModel,
    kv: float,
    phase_margin_deg: float,
    corner_ratio: float = 10.0,
    safety_deg: float | None = None,
) -> Compensator:
    """Phase-lag compensator by the procedure of §4.2.2.1 (eq. 4.22-4.24) in the w-plane.

    Parameters
    ----------
    plant : DiscreteModel
        The joint's ZOH model G(z) (rad/V) at the law's sampling interval.
    kv : float
        Velocity-error constant (1/s), > 0: sets K (eq. 4.21).
    phase_margin_deg : float
        Specified phase margin Φs (deg), 0 < Φs < 90.
    corner_ratio : float
        ν_c2·a·τ, > 1: the upper corner sits this factor below the new crossover (eq. 4.24;
        the thesis: 2 to 10, and uses 10).
    safety_deg : float or None
        ε of eq. (4.23) (deg), ≥ 0: the crossover goes where the uncompensated phase margin is
        Φs + ε. None (default): Φ2 is solved so that the compensated phase margin equals Φs.

    Raises
    ------
    DesignError
        A specification out of range, naming it, or a Φs the procedure cannot reach.
    """
    kv, phase_margin_deg = _check_specs(kv, phase_margin_deg)
    corner_ratio = _check("corner_ratio", corner_ratio, "", 1.0)
    return _compensate(
        "lag", plant, kv, phase_margin_deg,
        lambda loop: _lag_networks(loop, phase_margin_deg, corner_ratio, safety_deg),
    )


def _lag_lead_pair(loop: _Loop, corner_ratio: float, lag_phase: float) -> tuple[Network, Network]:
    """§4.2.3.1: the lag section gaining ``lag_phase`` (deg), then the lead with a = 1/b."""
    lag = _lag_network(loop.bode, loop.margin[0] + lag_phase, corner_ratio)
    a = 1.0 / lag.a
    nu_m = loop.compensated((lag,)).where_magnitude(1.0 / math.sqrt(a))
    return lag, Network(a, 1.0 / (nu_m * math.sqrt(a)))


def _lag_lead_networks(
    loop: _Loop, phase_margin_deg: float, corner_ratio: float, lag_phase_deg: float | None
) -> tuple[Network, Network]:
    """§4.2.3.1 on the loop: the pair for ``lag_phase_deg``, or for the phase giving exactly Φs."""
    if lag_phase_deg is None:
        lag_phase = _solve(
            lambda p: loop.compensated(_lag_lead_pair(loop, corner_ratio, p)).margin()[0],
            phase_margin_deg,
            0.0,
            89.0 - loop.margin[0],
            "a lag section gaining",
        )
    else:
        lag_phase = _check("lag_phase_deg", lag_phase_deg, "deg", 0.0, 90.0 - loop.margin[0])
    return _lag_lead_pair(loop, corner_ratio, lag_phase)


def design_lag_lead(
    plant: DiscreteModel,
    kv: float,
    phase_margin_deg: float,
    corner_ratio: float = 10.0,
    lag_phase_deg: float | None = None,
) -> Compensator:
    """Lag-lead compensator by the procedure of §4.2.3.1 (eq. 4.25) in the w-plane.

    The lag section is designed as :func:`design_lag`'s network for a crossover where the
    uncompensated phase margin is Φ1 + ``lag_phase_deg``; the lead section then has a = 1/b
    (eq. 4.25, b the lag's ratio) and is centred where the lag-compensated gain is
    −10·log10 a dB, which fixes its τ1 (§4.2.3.1 step 5).

    Parameters
    ----------
    plant : DiscreteModel
        The joint's ZOH model G(z) (rad/V) at the law's sampling interval.
    kv : float
        Velocity-error constant (1/s), > 0: sets K (eq. 4.21).
    phase_margin_deg : float
        Specified phase margin Φs (deg), 0 < Φs < 90.
    corner_ratio : float
        The lag section's ν_c1·b·τ2, > 1 (eq. 4.24; the thesis uses 10).
    lag_phase_deg : float or None
        The phase (deg), > 0, the lag section is placed to gain (thesis: 15°). None (default):
        solved so that the compensated phase margin equals Φs.

    Raises
    ------
    DesignError
        A specification out of range, naming it, or a Φs the procedure cannot reach.
    """
    kv, phase_margin_deg = _check_specs(kv, phase_margin_deg)
    corner_ratio = _check("corner_ratio", corner_ratio, "", 1.0)
    return _compensate(
        "lag_lead", plant, kv, phase_margin_deg,
        lambda loop: _lag_lead_networks(loop, phase_margin_deg, corner_ratio, lag_phase_deg),
    )


def open_loop(compensator: Compensator, plant: DiscreteModel) -> tuple[FloatArray, FloatArray]:
    """L(z) = D(z)·G(z) as (numerator, denominator), descending powers of z; dimensionless."""
    if not math.isclose(compensator.h, plant.h, rel_tol=1e-12):
        raise DesignError(f"compensator h {compensator.h!r} s differs from plant h {plant.h!r} s")
    b, a = compensator.z_plane()
    num, den = np.polymul(b, plant.num), np.polymul(a, plant.den)
    return np.asarray(num, dtype=np.float64), np.asarray(den, dtype=np.float64)


def phase_margin(num: ArrayLike, den: ArrayLike, h: float) -> tuple[float, float]:
    """Phase margin (deg) and gain-crossover frequency ω_c (rad/s) of the loop L(z) = num/den.

    Read on the unit circle, z = e^{jωh} for 0 < ω < π/h (:func:`scipy.signal.freqz`), at the
    lowest ω where |L| falls through 1; the phase is unwrapped from ω = 0.01 rad/s. In the
    w-plane the same crossover is at ν_c = (2/h)·tan(ω_c·h/2), with the same phase margin.
    """
    b, a = np.atleast_1d(np.asarray(num, np.float64)), np.atleast_1d(np.asarray(den, np.float64))
    if b.size > a.size:
        raise DesignError(f"the loop is not proper: numerator degree {b.size - 1} > {a.size - 1}")
    b = np.concatenate((np.zeros(a.size - b.size), b))  # freqz reads powers of z⁻¹

    def respond(omega: FloatArray) -> ComplexArray:
        return np.asarray(scipy.signal.freqz(b, a, worN=omega * h)[1])

    return _Bode(respond, np.geomspace(1e-2, 0.999 * math.pi / h, 4000)).margin()


def velocity_constant(num: ArrayLike, den: ArrayLike, h: float) -> float:
    """Kv = lim_{z→1} (z − 1)/h · L(z) (1/s) of a type-1 loop L(z) = num/den (eq. 4.21).

    Equal to lim_{w→0} w·L(w) in the w-plane, and for a ZOH model to the continuous-time
    lim_{s→0} s·G(s) (b/a2 for eq. 2.33).

    Raises
    ------
    DesignError
        The loop has no pole at z = 1.
    """
    numerator, denominator = np.asarray(num, np.float64), np.asarray(den, np.float64)
    quotient, remainder = np.polydiv(denominator, [1.0, -1.0])
    scale = float(np.max(np.abs(denominator)))
    if np.max(np.abs(remainder)) > _TYPE_1_TOLERANCE * scale:
        raise DesignError("the loop is not type 1: its denominator has no root at z = 1")
    return float(np.polyval(numerator, 1.0) / (h * np.polyval(quotient, 1.0)))


__all__ = [
    "MAX_LEAD_DEG",
    "Compensator",
    "DesignError",
    "Network",
    "design_lag",
    "design_lag_lead",
    "design_lead",
    "open_loop",
    "phase_margin",
    "velocity_constant",
    "w_plane",
]
