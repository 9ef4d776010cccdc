"""The frequency-domain optimal controller of thesis §4.3.3, by spectral factorisation.

The plant is a joint's ZOH model W(z) = δ(z)/σ(z) (:class:`~puma_description.linear.DiscreteModel`,
z-polynomials, highest power first); its one-sample delay is part of δ/σ, so the thesis's
z^(−k0) is 1 here (k0 = 0). The controller K(z) acts on the error e = r − y and minimises, for a
step r, the discrete form of eq. (4.26)

    J = Σ_k [q·e(k)² + r·u(k)²]     (q in 1/rad², r in 1/V²; only q/r shapes K).

Spectral factorisation, eq. (4.44): the polynomial d(z) of the same degree as σ with every root
inside the unit circle and

    d(z⁻¹)·d(z) = q·δ(z⁻¹)·δ(z) + r·σ(z⁻¹)·σ(z),   d(1) = (q·δ(1)² + r·σ(1)²)^½   (4.45).

The optimal controller, eq. (4.46) with k0 = 0:

    K(z) = σ(z)·δ(1)·q / (d(z)·d(1) − δ(z)·δ(1)·q).

It closes the loop with reference-to-output T(z) = δ(1)·q·δ(z)/(d(1)·d(z)): the closed-loop
poles are the roots of d(z) (plus the stable plant poles K cancels), and T(1) = 1. Every joint
model has an integrator, σ(1) = 0, so d(1)² = q·δ(1)² and both the numerator and the denominator
of K vanish at z = 1: the design cancels that common factor, which leaves a second-order K(z)
with no pole on the unit circle. The thesis prints K(z) uncancelled, as
gain·σ(z)/((z − 1)·den(z)) (§4.3.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy  # submodules load on first use: no scipy.signal in a PID DSP
from numpy.typing import NDArray

from puma_description.linear import DiscreteModel

FloatArray = NDArray[np.float64]

_UNIT_ROOT = np.array([1.0, -1.0])  # z − 1


@dataclass(frozen=True)
class OptimalController:
    """The optimal controller K(z) = num(z)/den(z) of eq. (4.46), with (z − 1) cancelled.

    Attributes
    ----------
    q : float
        Error weight q (1/rad²), > 0.
    r : float
        Control weight r (1/V²), > 0.
    spectral_factor : tuple[float, ...]
        d(z) of eq. (4.44), highest power first; every root inside the unit circle, d(1) > 0.
    num : tuple[float, ...]
        Numerator of K(z) in V/rad, highest power first: δ(1)·q·σ(z)/(z − 1), scaled with den.
    den : tuple[float, ...]
        Monic denominator of K(z): (d(z)·d(1) − δ(z)·δ(1)·q)/(z − 1), scaled to leading 1.
    """

    q: float
    r: float
    spectral_factor: tuple[float, ...]
    num: tuple[float, ...]
    den: tuple[float, ...]

    @property
    def gain(self) -> float:
        """The leading gain of K(z) (V/rad): K(z) → gain as z → ∞ (the thesis's 692.5, …)."""
        return self.num[0]

    @property
    def dc_gain(self) -> float:
        """K(1) (V/rad): the volts per radian of constant error."""
        return float(np.polyval(self.num, 1.0) / np.polyval(self.den, 1.0))


def _check_weights(q: float, r: float) -> None:
    for name, value, unit in (("q", q, "1/rad²"), ("r", r, "1/V²")):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"optimal weight {name} is {value!r} {unit}; it must be finite, > 0")


def spectral_factor(model: DiscreteModel, q: float, r: float) -> FloatArray:
    """d(z) of eq. (4.44)-(4.45) for the plant δ(z)/σ(z) of ``model``, highest power first.

    The roots of d are the closed-loop poles of the linear-quadratic regulator with output weight
    q and control weight r (the return-difference identity), so they are taken from
    :func:`scipy.linalg.solve_discrete_are` rather than from the roots of the palindromic
    polynomial; the scale follows from eq. (4.45), d(1) = (q·δ(1)² + r·σ(1)²)^½.

    Parameters
    ----------
    model : DiscreteModel
        The joint's ZOH model (rad per V).
    q, r : float
        The error weight (1/rad²) and control weight (1/V²), both finite and > 0.

    Raises
    ------
    ValueError
        ``q`` or ``r`` is not a finite positive number; the message names it.
    """
    _check_weights(q, r)
    a, b, c, _ = scipy.signal.tf2ss(model.num, model.den)
    p = scipy.linalg.solve_discrete_are(a, b, q * (c.T @ c), np.array([[r]]))
    k = scipy.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    monic = np.real(np.poly(a - b @ k))
    delta1, sigma1 = np.polyval(model.num, 1.0), np.polyval(model.den, 1.0)
    d1 = math.sqrt(q * delta1**2 + r * sigma1**2)
    factor: FloatArray = monic * (d1 / np.polyval(monic, 1.0))
    return factor


def optimal_controller(model: DiscreteModel, q: float, r: float) -> OptimalController:
    """Design K(z) of eq. (4.46) for ``model`` and the weights q (1/rad²), r (1/V²).

    Raises
    ------
    ValueError
        ``q`` or ``r`` is not a finite positive number, or ``model`` has no integrator
        (σ(1) ≠ 0): every joint model of eq. (2.33) has one, and the cancellation of (z − 1)
        relies on it.
    """
    sigma = np.asarray(model.den, dtype=np.float64)
    if abs(np.polyval(sigma, 1.0)) > 1e-9 * np.abs(sigma).sum():
        raise ValueError(f"the model's denominator {model.den} has no root at z = 1")
    d = spectral_factor(model, q, r)
    delta = np.asarray(model.num, dtype=np.float64)
    delta1 = float(np.polyval(delta, 1.0))
    num, _ = np.polydiv(delta1 * q * sigma, _UNIT_ROOT)
    den, _ = np.polydiv(np.polysub(d * np.polyval(d, 1.0), delta * delta1 * q), _UNIT_ROOT)
    return OptimalController(
        q=q,
        r=r,
        spectral_factor=tuple(float(x) for x in d),
        num=tuple(float(x) for x in num / den[0]),
        den=tuple(float(x) for x in den / den[0]),
    )


__all__ = ["OptimalController", "optimal_controller", "spectral_factor"]
