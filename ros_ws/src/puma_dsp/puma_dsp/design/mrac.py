"""The reference model and the hyperstability condition of MRAC (thesis §5.3.2-5.3.3).

The reference model is eq. (5.45), a_m·q̈_m + b_m·q̇_m + q_m = r: with the thesis's real poles
p1, p2 (1/s), §5.3.3's

    Q_m(s)/R(s) = p1·p2/((s + p1)(s + p2)),   a_m = 1/(p1·p2) (s²),   b_m = (p1 + p2)/(p1·p2) (s),

unity DC gain; "for velocity" (§5.3.3) is the same model's q̇_m, s·p1·p2/((s + p1)(s + p2)).
(s + 10)(s + 20) gives a_m = 0.005 s², b_m = 0.15 s (ωn = 14.1 rad/s, ζ = 1.06); Test 3's
(s + 30)(s + 20) gives a_m = 1/600 s², b_m = 1/12 s. :func:`reference_model` samples it with a
zero-order hold on r, the state (q_m, q̇_m): the DSP holds each setpoint for one sample.

The hyperstability condition (Popov, §5.3.2). The generalised error e = q_m − q_p obeys

    (a_m·p² + b_m·p + 1)·e = (a_p − a_m)·q̈_p + (b_p − b_m)·q̇_p        (p = d/dt)

(eq. 5.62 prints the right-hand side as −w with this w: the sign is wrong, see
:mod:`puma_dsp.laws.mrac`). With the compensated error v = d0·e + d1·ė + d2·ë and the adaptation
of eq. (5.63)-(5.64), the loop is hyperstable if the linear block

    H(s) = (d2·s² + d1·s + d0)/(a_m·s² + b_m·s + 1)

is strictly positive real. On s = jω, Re H·|den|² = d0 + c·ω² + d2·a_m·ω⁴ with
c = d1·b_m − d0·a_m − d2, so (d0 > 0, d1 > 0, d2 ≥ 0) it is SPR iff c > 0, or d2 > 0 and
c² < 4·d0·d2·a_m (:func:`strictly_positive_real`). The thesis's d0 = 1, d1 = 10 s, d2 = 0 with
(s + 10)(s + 20) give c = 1.495: SPR.

Model matching (for the tests and the notes). A joint reduced to (J/K)·q̈ + (B/K)·q̇ = u (V;
for eq. 2.33, b/(s³ + a1·s² + a2·s) without the electrical pole: J/K = a1/b, B/K = a2/b) under
u = Kp·(r − q) − Kd·q̇ (eq. 5.65) is eq. (5.44) with a_p = (J/K)/Kp and b_p = (B/K + Kd)/Kp; it
follows the model exactly for Kp* = (J/K)/a_m and Kd* = b_m·Kp* − B/K
(:func:`matching_gains`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy  # submodules load on first use: no scipy.signal in a PID DSP


@dataclass(frozen=True)
class ReferenceModel:
    """The ZOH-sampled reference model x(k+1) = Φ·x(k) + Γ·r(k), x = (q_m rad, q̇_m rad/s).

    Attributes
    ----------
    am : float
        a_m of eq. (5.45) (s²), > 0.
    bm : float
        b_m of eq. (5.45) (s), > 0.
    h : float
        Sampling interval (s).
    phi : tuple of 4 floats
        Φ row by row (φ11, φ12, φ21, φ22): φ12 in s, φ21 in 1/s.
    gamma : tuple of 2 floats
        Γ: (γ1 dimensionless, γ2 in 1/s).
    """

    am: float
    bm: float
    h: float
    phi: tuple[float, float, float, float]
    gamma: tuple[float, float]

    @property
    def poles(self) -> tuple[complex, complex]:
        """The discrete poles, the eigenvalues of Φ: exp(−p1·h), exp(−p2·h) for real poles."""
        p11, p12, p21, p22 = self.phi
        first, second = np.linalg.eigvals(np.array([[p11, p12], [p21, p22]]))
        return complex(first), complex(second)

    @property
    def dc_gain(self) -> float:
        """q_m/r at rest: (1 − Φ)⁻¹·Γ, first entry; 1 for eq. (5.45)."""
        p11, p12, p21, p22 = self.phi
        a = np.eye(2) - np.array([[p11, p12], [p21, p22]])
        return float(np.linalg.solve(a, np.array(self.gamma))[0])

    def step(self, samples: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(q_m, q̇_m) at k = 0 … samples − 1 for r = 1 from rest at 0 (rad, rad/s)."""
        p11, p12, p21, p22 = self.phi
        g1, g2 = self.gamma
        q = qd = 0.0
        qs, qds = [], []
        for _ in range(samples):
            qs.append(q)
            qds.append(qd)
            q, qd = p11 * q + p12 * qd + g1, p21 * q + p22 * qd + g2
        return tuple(qs), tuple(qds)


def model_coefficients(pole1: float, pole2: float) -> tuple[float, float]:
    """(a_m in s², b_m in s) of eq. (5.45) for the model p1·p2/((s + p1)(s + p2)), p in 1/s."""
    return 1.0 / (pole1 * pole2), (pole1 + pole2) / (pole1 * pole2)


def reference_model(am: float, bm: float, h: float) -> ReferenceModel:
    """Eq. (5.45) as a state model sampled with a zero-order hold on r at interval ``h`` (s).

    ẋ = [[0, 1], [−1/a_m, −b_m/a_m]]·x + [0, 1/a_m]·r, x = (q_m, q̇_m).
    """
    for label, value in (("a_m", am), ("b_m", bm), ("h", h)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"reference model {label} is {value!r}; it must be finite and > 0")
    a = np.array([[0.0, 1.0], [-1.0 / am, -bm / am]])
    b = np.array([[0.0], [1.0 / am]])
    phi, gamma, *_ = scipy.signal.cont2discrete((a, b, np.eye(2), np.zeros((2, 1))), h, "zoh")
    return ReferenceModel(
        am=am,
        bm=bm,
        h=h,
        phi=(float(phi[0, 0]), float(phi[0, 1]), float(phi[1, 0]), float(phi[1, 1])),
        gamma=(float(gamma[0, 0]), float(gamma[1, 0])),
    )


def strictly_positive_real(am: float, bm: float, d0: float, d1: float, d2: float) -> bool:
    """True if H(s) = (d2·s² + d1·s + d0)/(a_m·s² + b_m·s + 1) is strictly positive real.

    With a_m, b_m > 0 (a stable model) and d1, d2 ≥ 0: on s = jω,
    Re H(jω)·|a_m·(jω)² + b_m·jω + 1|² = d0 + c·ω² + d2·a_m·ω⁴, c = d1·b_m − d0·a_m − d2. It must
    be positive for every ω, and for d2 = 0 (relative degree one) ω²·Re H must stay positive
    as ω → ∞, which needs c > 0. Hence: d0 > 0 and (c > 0, or d2 > 0 with c² < 4·d0·d2·a_m).
    (d1 = 0 fails either way: its numerator has roots on the imaginary axis.)
    """
    c = d1 * bm - d0 * am - d2
    return d0 > 0.0 and (c > 0.0 or (d2 > 0.0 and c * c < 4.0 * d0 * d2 * am))


def matching_gains(
    inertia_per_gain: float, damping_per_gain: float, am: float, bm: float
) -> tuple[float, float]:
    """(Kp* V/rad, Kd* V·s/rad) making (J/K)·q̈ + (B/K)·q̇ = u follow eq. (5.45) exactly.

    Parameters
    ----------
    inertia_per_gain : float
        J/K (V·s²/rad).
    damping_per_gain : float
        B/K (V·s/rad).
    am, bm : float
        The reference model's a_m (s²) and b_m (s).
    """
    kp = inertia_per_gain / am
    return kp, bm * kp - damping_per_gain


__all__ = [
    "ReferenceModel",
    "matching_gains",
    "model_coefficients",
    "reference_model",
    "strictly_positive_real",
]
