"""Control design on an identified second-order joint model (thesis §5.2, eq. 5.23-5.43).

The model (eq. 5.24), in the convention of §5.2.1, with θ = (a1, a0, b1, b0):

    Y(z)/U(z) = (b1·z + b0)/(z² + a1·z + a0),
    y(k) = −a1·y(k−1) − a0·y(k−2) + b1·u(k−1) + b0·u(k−2)      (y in rad, u in V)

§5.2.2 writes the same model as A(z⁻¹)·Y = z⁻¹·B(z⁻¹)·U with A = 1 + a1·z⁻¹ + a2·z⁻² and its
b0 as the leading numerator coefficient: its (a1, a2, b0, b1) are our (a1, a0, b1, b0).
:func:`pd_from_estimate` is the adaptive PD's design (§5.2.1), :func:`pid_from_estimate` the
adaptive PID's (§5.2.2); their notes give the printed equations' corrections.

Every function here is pure and works in plain floats: the adaptive laws call the design on the
current estimate every sample (200 Hz), where numpy on 4-element arrays would cost more than the
arithmetic. numpy appears only in :func:`reduced_model`, called once per law.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from puma_description.linear import DiscreteModel

SUM_FLOOR = 1e-12
"""|b1 + b0| (rad/V) at or below which an estimate has no usable gain (no valid design).

The joints' true values are 2-7·10⁻⁵ rad/V; RLS estimates that wander to zero would make Kp
infinite."""

Theta = tuple[float, float, float, float]
"""(a1, a0, b1, b0) of eq. (5.24): a's dimensionless, b's in rad/V."""


def split_poles(a1: float, a0: float) -> tuple[float, float] | None:
    """The poles (p1, p2) of z² + a1·z + a0 (eq. 5.25): p1 the root nearer 1, p2 the other.

    None for complex roots (a1² < 4·a0) or non-finite coefficients.
    """
    disc = a1 * a1 - 4.0 * a0
    if not (math.isfinite(disc) and disc >= 0.0):
        return None
    root = math.sqrt(disc)
    big, small = 0.5 * (-a1 + root), 0.5 * (-a1 - root)
    return (big, small) if abs(big - 1.0) <= abs(small - 1.0) else (small, big)


def pd_from_estimate(theta: Sequence[float], kv: float, h: float) -> tuple[float, float] | None:
    """The adaptive PD's gains (Kp, Kd) for an estimate θ, eq. (5.25)-(5.29).

    Parameters
    ----------
    theta : sequence of 4 floats
        (a1, a0, b1, b0) of eq. (5.24); b's in rad/V.
    kv : float
        The velocity constant of eq. (5.28) as printed: dimensionless, Kv[1/s]·h (> 0).
    h : float
        The sampling interval (s), > 0.

    Returns
    -------
    (float, float) or None
        Kp (V/rad) and Kd (V·s/rad), both finite with Kp > 0 and Kd ≥ 0; None when the
        estimate admits no such design: complex poles, p2 outside [0, 1) (a PD zero must lie
        there: c = Kd/(Kp·h + Kd)), b1 + b0 ≤ :data:`SUM_FLOOR` (no gain, or the wrong
        sign), or non-finite numbers.

    Examples
    --------
    Joint 1's reduced model (p2 = 0.827088, b1 + b0 = 5.3116e-5 rad/V) with Kv = 0.2:
    Kp = 0.172912·0.2/5.3116e-5 = 651.1 V/rad, Kd = 0.827088·0.2·0.005/5.3116e-5 = 15.57.

    Notes
    -----
    Adaptive PD (§5.2.1). The PD of eq. (5.23), K(z) = (Kp·h + Kd)·(z − c)/(h·z) with
    c = Kd/(Kp·h + Kd), puts its zero c on the non-integrator pole p2 (eq. 5.26, 5.27), and the
    velocity constant of eq. (5.28),

        Kv = (b1 + b0)·(Kp·h + Kd)/h        (dimensionless: Kv[1/s]·h, see below)

    fixes the scale: Kp·h + Kd = Kv·h/(b1 + b0), so

        Kd = p2·Kv·h/(b1 + b0)          (eq. 5.29, whose "p_z" is p2)
        Kp = (1 − p2)·Kv/(b1 + b0).

    Printed-equation notes. Eq. (5.25) as printed, p2 = (−a1 + √(a1² − 4·a0))/2, is the *larger*
    root, which is the integrator p1 ≈ 1 (for joint 1's model, roots 1 and 0.827): the minus sign is
    meant. :func:`split_poles` takes the root nearer 1 as p1 and the other as p2, which is what
    the text means and does not depend on which root is larger. Eq. (5.28) has h, not h², in the
    denominator: chapter 4's Kv = (1/h)·lim (z − 1)·G0(z) (1/s) would be (b1 + b0)(Kp·h + Kd)/h².
    The laws keep eq. (5.28) as printed, a dimensionless Kv that equals Kv[1/s]·h, because the
    thesis's numbers are in that unit: chapter 6's Kv = 0.4 and 0.6 (§6.2.3) are 80 and 120 1/s
    (Kp ≈ 1300-2300 V/rad, feedback strong enough to remove the static error as the thesis
    reports), whereas 0.4 1/s would be Kp ≈ 7-11 V/rad, a feedback too weak to do anything in the
    run's 6 s.
    """
    a1, a0, b1, b0 = theta
    poles = split_poles(a1, a0)
    gain = b1 + b0
    if poles is None or not (gain > SUM_FLOOR) or not (kv > 0.0 and h > 0.0):
        return None
    p2 = poles[1]
    if not 0.0 <= p2 < 1.0:
        return None
    kp = (1.0 - p2) * kv / gain  # from eq. 5.27 and 5.29: Kp = Kd·(1 − p2)/(p2·h)
    kd = p2 * kv * h / gain  # eq. 5.29
    if not (math.isfinite(kp) and math.isfinite(kd) and kp > 0.0):
        return None
    return kp, kd


def closed_loop_polynomial(wn: float, zeta: float, h: float) -> tuple[float, float, float, float]:
    """C(z⁻¹) = 1 + c1·z⁻¹ + c2·z⁻² (c3 = c4 = 0, §5.2.2.2): the pair of s-plane poles with
    natural frequency ``wn`` (rad/s) and damping ``zeta`` mapped by z = e^(s·h).

    Returns (c1, c2, c3, c4). ζ ≥ 1 gives two real poles e^((−ζ ± √(ζ² − 1))·wn·h).
    """
    if zeta < 1.0:
        radius = math.exp(-zeta * wn * h)
        angle = wn * h * math.sqrt(1.0 - zeta * zeta)
        return -2.0 * radius * math.cos(angle), radius * radius, 0.0, 0.0
    spread = math.sqrt(zeta * zeta - 1.0)
    z1 = math.exp((-zeta + spread) * wn * h)
    z2 = math.exp((-zeta - spread) * wn * h)
    return -(z1 + z2), z1 * z2, 0.0, 0.0


PidCoefficients = tuple[float, float, float, float]
"""(s1, r0, r1, r2) of eq. (5.32)-(5.33): s1 dimensionless, r's in V/rad."""


def pid_from_estimate(
    theta: Sequence[float], c: Sequence[float]
) -> PidCoefficients | None:
    """The pole-placement PID (s1, r0, r1, r2) for an estimate θ and closed-loop C, eq. (5.36).

    Solves the Sylvester system of the notes below by Gaussian elimination with partial
    pivoting, in floats.

    Parameters
    ----------
    theta : sequence of 4 floats
        (a1, a0, b1, b0) of eq. (5.24).
    c : sequence of 4 floats
        (c1, c2, c3, c4) of eq. (5.37).

    Returns
    -------
    tuple or None
        (s1, r0, r1, r2); None when the system is singular (A·(1 − z⁻¹) and B̃ share a root, e.g.
        b1 = b0 = 0), the result is not finite, or the controller's own pole −s1 lies on or
        outside the unit circle (|s1| ≥ 1: an unstable controller, which winds up against the
        ±40 V rails even though the linear loop would be stable).

    Notes
    -----
    Adaptive PID (§5.2.2). S(z⁻¹)·u = R(z⁻¹)·e with S = (1 − z⁻¹)(1 + s1·z⁻¹) and
    R = r0 + r1·z⁻¹ + r2·z⁻² (eq. 5.31-5.33; the printed "R = 1 + r0 + …" has a stray 1), i.e.

        u(k) = (1 − s1)·u(k−1) + s1·u(k−2) + r0·e(k) + r1·e(k−1) + r2·e(k−2).

    The closed loop is A·S + B̃·R = C (eq. 5.36) with B̃ = b1·z⁻¹ + b0·z⁻² (our naming) and
    C = 1 + c1·z⁻¹ + … + c4·z⁻⁴. Writing A·(1 − z⁻¹) = 1 + α1·z⁻¹ + α2·z⁻² + α3·z⁻³
    (α1 = a1 − 1, α2 = a0 − a1, α3 = −a0) and equating the coefficients of z⁻¹ … z⁻⁴:

        ⎡ 1   b1  0   0  ⎤ ⎡s1⎤   ⎡c1 − α1⎤
        ⎢ α1  b0  b1  0  ⎥ ⎢r0⎥ = ⎢c2 − α2⎥
        ⎢ α2  0   b0  b1 ⎥ ⎢r1⎥   ⎢c3 − α3⎥
        ⎣ α3  0   0   b0 ⎦ ⎣r2⎦   ⎣c4     ⎦

    a Sylvester system, regular unless A·(1 − z⁻¹) and B̃ share a root. :func:`pid_from_estimate`
    solves it by elimination. The printed closed forms (eq. 5.38-5.43) are too garbled by the OCR to
    use (eq. 5.40 has two lines of terms that do not balance dimensionally); their last one,
    r2 = (c4 + a·s1)/b, agrees with the fourth row above.
    """
    a1, a0, b1, b0 = theta
    c1, c2, c3, c4 = c
    al1, al2, al3 = a1 - 1.0, a0 - a1, -a0
    rows = [
        [1.0, b1, 0.0, 0.0, c1 - al1],
        [al1, b0, b1, 0.0, c2 - al2],
        [al2, 0.0, b0, b1, c3 - al3],
        [al3, 0.0, 0.0, b0, c4],
    ]
    # Columns 1-3 (the r's) are of order b ≈ 1e-5: scale them so pivoting compares like with like.
    scale = max(abs(b1), abs(b0))
    if not (math.isfinite(scale) and scale > 0.0):
        return None
    for row in rows:  # column j divided by scale: the unknown solved for is r·scale
        row[1] /= scale
        row[2] /= scale
        row[3] /= scale
    solution = _solve4(rows)
    if solution is None:
        return None
    s1, r0, r1, r2 = solution
    r0, r1, r2 = r0 / scale, r1 / scale, r2 / scale
    if not all(math.isfinite(v) for v in (s1, r0, r1, r2)) or not abs(s1) < 1.0:
        return None
    return s1, r0, r1, r2


def _solve4(rows: list[list[float]]) -> tuple[float, float, float, float] | None:
    """Solve the 4×4 augmented system ``rows`` in place; None if (numerically) singular."""
    n = 4
    for col in range(n):
        pivot = max(range(col, n), key=lambda r: abs(rows[r][col]))
        if not abs(rows[pivot][col]) > 1e-12:
            return None
        rows[col], rows[pivot] = rows[pivot], rows[col]
        head = rows[col]
        for r in range(col + 1, n):
            factor = rows[r][col] / head[col]
            if factor:
                row = rows[r]
                for k in range(col, n + 1):
                    row[k] -= factor * head[k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        row = rows[r]
        x[r] = (row[n] - sum(row[k] * x[k] for k in range(r + 1, n))) / row[r]
    return x[0], x[1], x[2], x[3]


def reduced_model(model: DiscreteModel) -> Theta:
    """θ0 = (a1, a0, b1, b0): a joint's third-order ZOH model reduced to eq. (5.24)'s form.

    The fast pole (0.228, 0.209, 0.236 for joints 1-3) and the zero nearest it (≈ −0.17) are
    dropped, the integrator is set to exactly 1, and the remaining zero (≈ −2.57) and the slow
    pole p2 are kept; the gain is chosen so that the velocity constant lim (z − 1)·G(z) is that
    of the full model. For joint 1: (z − 1)(z − 0.827088) and
    1.48627e-5·(z + 2.574223) → θ0 = (−1.827088, 0.827088, 1.4863e-5, 3.8260e-5).
    """
    poles = sorted(model.poles, key=lambda p: abs(p - 1.0))
    p2, fast = poles[1], poles[2]
    zeros = sorted(model.zeros, key=lambda z: abs(z - fast))
    kept = zeros[1]
    velocity = model.gain * float(np.prod([1.0 - z for z in model.zeros]))
    velocity /= (1.0 - p2) * (1.0 - fast)
    b1 = velocity * (1.0 - p2) / (1.0 - kept)
    return -(1.0 + p2), p2, b1, -b1 * kept


__all__ = [
    "SUM_FLOOR",
    "PidCoefficients",
    "Theta",
    "closed_loop_polynomial",
    "pd_from_estimate",
    "pid_from_estimate",
    "reduced_model",
    "split_poles",
]
