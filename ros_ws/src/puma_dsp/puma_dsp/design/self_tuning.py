"""Pole-placement design of the self-tuning regulators of thesis §5.4 (eq. 5.68-5.89).

Polynomials are in the forward-shift operator z. The joint is identified as the second-order
ARX model of §5.1 (eq. 5.79, the thesis's K(z − b)/((z − c)(z − a))),

    A(z) y = B(z) u,   A = z² + a1·z + a2,   B = b0·z + b1            (rad, V)

(a1 = −(a + c), a2 = a·c, b0 = K, b1 = −K·b), and the controller is the two-degree-of-freedom
law of eq. (5.68), R u = T u_c − S y,

    R = z + r1,   S = s0·z + s1,   T = t0·z + t1
    u(k) = −r1·u(k−1) + t0·u_c(k) + t1·u_c(k−1) − s0·y(k) − s1·y(k−1)   (V; y, u_c in rad).

The reference model is Hm = z·Am(1)/Am(z) with Am = z² + p1·z + p2 = (z − m)² (eq. 5.80,
unity d.c. gain; the thesis's Hm1 is m = 0.7, Hm2 is m = 0.4, §5.4.1.2).

:func:`explicit_design` follows the general procedure (eq. 5.72-5.78): the zero of B is
cancelled (B⁺ = z − b, B⁻ = K, eq. 5.81-5.84, the thesis's robot design) only when it is well
inside the unit circle, |b| < ``cancel_radius``; otherwise B⁻ = B, nothing is cancelled and an
observer pole is added (Am·Ao, Ao = z − ao). The second-order ARX fit of the joints' ZOH models
puts the zero near −4.4 (the fast electrical pole at 0.2 looks like one more sample of delay),
so on this plant the design the thesis prints would make R unstable: the uncancelled branch is
the usual one. :func:`implicit_controller` is §5.4.2 (eq. 5.85-5.89), which can only cancel.

Printed equations corrected here: eq. (5.77) reads deg Am − deg Bm > deg A − deg B, which the
thesis's own Hm (relative degree 1, like the plant's) breaks: causality needs ≥. Eq. (5.76)'s
deg R = deg Am − deg A is deg R* (as the text then uses: deg R* = 0, R = B⁺R* = z − b). Eq.
(5.84) drops the 1/K of T (see :func:`explicit_design`), eq. (5.89)'s "r_c" is r0, and the
identification of §5.4.1.1 lists six parameters for four regressors (see the law module).

The per-sample functions work on plain floats (they run in the 200 Hz loop) and raise
:class:`DesignError` with one sentence when the estimate admits no design; :func:`diophantine`
is the general solver (numpy) the tests and off-line designs use.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.linear import DiscreteModel
from puma_dsp.identification.prbs import Prbs

FloatArray = NDArray[np.float64]

HM1_POLE = 0.7
"""Double pole of the thesis's Hm1(z) = 0.09·z/(z − 0.7)² (§5.4.1.2: p1 = −1.4, p2 = 0.49)."""

HM2_POLE = 0.4
"""Double pole of the thesis's faster Hm2(z) = 0.36·z/(z − 0.4)²."""

SINGULAR = 1e-9
"""Relative size of the Sylvester determinant below which A and B count as sharing a root."""


class DesignError(ValueError):
    """The current estimate admits no controller (singular equation, non-finite gains …)."""


class ReferenceModel(NamedTuple):
    """Hm(z) = gain·z/(z² + p1·z + p2) of eq. (5.80): the closed loop the design asks for.

    ``gain`` = 1 + p1 + p2 = Am(1) gives unity d.c. gain.
    """

    p1: float
    p2: float

    @property
    def gain(self) -> float:
        """Am(1) = 1 + p1 + p2: the numerator of Hm (0.09 for Hm1, 0.36 for Hm2)."""
        return 1.0 + self.p1 + self.p2


def reference_model(pole: float) -> ReferenceModel:
    """Hm with a double pole at ``pole`` (per sample, 0 ≤ pole < 1): p1 = −2·pole, p2 = pole².

    ``reference_model(0.7)`` is the thesis's Hm1 (p1 = −1.4, p2 = 0.49, gain 0.09).
    """
    if not (math.isfinite(pole) and 0.0 <= pole < 1.0):
        raise DesignError(f"reference-model pole {pole!r} must lie in [0, 1)")
    return ReferenceModel(-2.0 * pole, pole * pole)


class StrController(NamedTuple):
    """R = z + r1, S = s0·z + s1, T = t0·z + t1 and a constant v (eq. 5.68 with MRLS's h).

    The law, R u = T u_c − S y − v:

        u(k) = −r1·u(k−1) + t0·u_c(k) + t1·u_c(k−1) − s0·y(k) − s1·y(k−1) − v

    (s, t in V/rad; r1 pure; v in V, 0 unless the estimator has the forcing term of eq. 5.10).
    """

    r1: float
    s0: float
    s1: float
    t0: float
    t1: float
    v: float = 0.0


def _theta(theta: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in theta) + ")"


def explicit_design(
    theta: Sequence[float],
    model: ReferenceModel,
    cancel_radius: float,
    observer_pole: float,
) -> StrController:
    """The explicit STR's controller for the estimate θ = (a1, a2, b0, b1[, h]) (eq. 5.72-5.84).

    **Zero cancelled** (|b| = |b1/b0| < ``cancel_radius``; eq. 5.81-5.84): B⁺ = z − b, B⁻ = b0,
    and A·r0 + b0·(s0·z + s1) = Am gives r0 = 1 and

        R = z − b  (r1 = b1/b0),   s0 = (p1 − a1)/b0,   s1 = (p2 − a2)/b0,
        T = z·Am(1)/b0,

    so Y/U_c = B·T/(B⁺·Am) = Hm exactly, and the closed loop's poles are Am and the cancelled
    zero b. (The printed eq. 5.84 omits the 1/K on u_c; T = B*m = z(1 + p1 + p2)/K, eq. 5.82,
    is what the derivation gives.)

    **Zero kept** (otherwise; eq. 5.74 with B⁻ = B): A·(z + r1) + B·(s0·z + s1) = Am·(z − ao)
    (ao = ``observer_pole``), three linear equations whose determinant is the resultant
    b1² − a1·b0·b1 + a2·b0² = b0²·A(−b1/b0) of A and B, solved by Cramer's rule; T = t0·(z − ao)
    with t0 = Am(1)/B(1), so Y/U_c = B(z)·Am(1)/(B(1)·Am(z)): Hm's poles and unity d.c. gain,
    with the plant's zero in place of Hm's z.

    **Forcing term** (a fifth entry h: the MRLS model A y = B u + h of eq. 5.10): with
    R u = T u_c − S y − v the closed loop is (A R + B S) y = B T u_c + R(1)·h − B(1)·v for a
    constant h, so v = R(1)·h/B(1) removes it (in the cancelling branch v = h/b0).

    Raises
    ------
    DesignError
        B(1) = b0 + b1 ≤ 0 (the motors' volts-to-angle gain is positive: such an estimate would
        turn the feedback round), A and B (nearly) share a root in the kept-zero branch (the
        resultant is below :data:`SINGULAR` of its scale), or a gain is not finite.
    """
    a1, a2, b0, b1 = theta[0], theta[1], theta[2], theta[3]
    p1, p2 = model
    dc = b0 + b1
    if not dc > 0.0:
        raise DesignError(
            f"the estimate θ = {_theta(theta)} has a d.c. gain B(1) = {dc:.3g} rad/V that is "
            f"not positive (the motors' is)"
        )
    if abs(b1) < cancel_radius * abs(b0):
        r1 = b1 / b0
        s0, s1, t0, t1 = (p1 - a1) / b0, (p2 - a2) / b0, (1.0 + p1 + p2) / b0, 0.0
    else:
        det = b1 * b1 - a1 * b0 * b1 + a2 * b0 * b0
        scale = (b0 * b0 + b1 * b1) * (1.0 + abs(a1) + abs(a2))
        if not abs(det) > SINGULAR * scale:
            raise DesignError(
                f"the estimate θ = {_theta(theta)} has a common factor in A and B (resultant "
                f"{det:.3g}): the Diophantine equation is singular"
            )
        ao = observer_pole
        d1 = p1 - ao - a1
        d2 = p2 - p1 * ao - a2
        d3 = -p2 * ao
        r1 = (d1 * b1 * b1 - b0 * b1 * d2 + b0 * b0 * d3) / det
        s0 = (d2 * b1 - b0 * d3 - d1 * (a1 * b1 - a2 * b0)) / det
        s1 = (b1 * d3 - a1 * b0 * d3 + a2 * b0 * d2 - a2 * b1 * d1) / det
        t0 = (1.0 + p1 + p2) / dc
        t1 = -t0 * ao
    v = (1.0 + r1) * theta[4] / dc if len(theta) > 4 else 0.0
    controller = StrController(r1, s0, s1, t0, t1, v)
    if not all(math.isfinite(g) for g in controller):
        raise DesignError(
            f"the design on θ = {_theta(theta)} gave non-finite gains {tuple(controller)!r}"
        )
    return controller


def implicit_parameters(theta: Sequence[float], model: ReferenceModel) -> tuple[float, ...]:
    """The implicit STR's θ̃ = (s0, s1, r0, r1[, h]) (eq. 5.88) equivalent to the model θ.

    With B⁻ = b0, R̃ = b0·R = B and S̃ = b0·S (the controller of :func:`explicit_design`'s
    cancelling branch times K), R̃·u + S̃·y + h = Am·y (eq. 5.87) holds for A y = B u + h when
    S̃ = Am − A: θ̃ = (p1 − a1, p2 − a2, b0, b1[, h]). The implicit regression is thus an affine
    re-parametrisation of the explicit one, with the same regressor up to signs.
    """
    p1, p2 = model
    return (p1 - theta[0], p2 - theta[1], *theta[2:])


def implicit_controller(
    theta: Sequence[float], model: ReferenceModel, pole_radius: float
) -> StrController:
    """The implicit STR's law (eq. 5.89) from the identified θ̃ = (s0, s1, r0, r1[, h]).

    R̃ u = T̃ u_c − S̃ y − h with T̃ = z·(1 + p1 + p2) (the printed "T = Bm"), divided through
    by r0 (the printed "r_c" is r0): r1 ← r1/r0, s ← s/r0, t0 = (1 + p1 + p2)/r0, v = h/r0.

    Raises
    ------
    DesignError
        The controller pole −r1/r0 is not inside ``pole_radius`` (the implicit form cancels
        the plant's zero, eq. 5.86 needs B⁻ = 1: an unstable zero makes R unstable), r0 + r1 =
        B(1) ≤ 0 (the motors' gain is positive), or a gain is not finite.
    """
    s0, s1, r0, r1 = theta[0], theta[1], theta[2], theta[3]
    if not r0 + r1 > 0.0:
        raise DesignError(
            f"the identified controller θ = {_theta(theta)} implies a d.c. gain r0 + r1 = "
            f"{r0 + r1:.3g} rad/V that is not positive (the motors' is)"
        )
    if not abs(r1) < pole_radius * abs(r0):
        raise DesignError(
            f"the identified controller θ = {_theta(theta)} has its pole at "
            f"{-r1 / r0 if r0 else -math.copysign(math.inf, r1):.4g}, not inside "
            f"{pole_radius:g}: it would cancel an unstable zero"
        )
    v = theta[4] / r0 if len(theta) > 4 else 0.0
    controller = StrController(
        r1 / r0, s0 / r0, s1 / r0, (1.0 + model.p1 + model.p2) / r0, 0.0, v
    )
    if not all(math.isfinite(g) for g in controller):
        raise DesignError(
            f"the identified controller θ = {_theta(theta)} gave non-finite gains "
            f"{tuple(controller)!r}"
        )
    return controller


def diophantine(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Solve A·R + B·S = C (eq. 5.71) for R and S, deg S = deg A − 1 (eq. 5.75).

    Coefficients are highest power first. deg R = deg C − deg A (eq. 5.76), which must be
    ≥ deg A − 1 for the equation to have as many unknowns as equations (deg C ≥ 2·deg A − 1);
    deg B < deg A. The linear system is the Sylvester matrix of A and B.

    Raises
    ------
    DesignError
        Degrees that do not fit, or A and B with a common factor (singular matrix).
    """
    a_ = np.trim_zeros(np.atleast_1d(np.asarray(a, dtype=np.float64)), "f")
    b_ = np.trim_zeros(np.atleast_1d(np.asarray(b, dtype=np.float64)), "f")
    c_ = np.trim_zeros(np.atleast_1d(np.asarray(c, dtype=np.float64)), "f")
    n = a_.size - 1
    n_r = c_.size - 1 - n
    if n < 1 or b_.size == 0 or b_.size - 1 >= n or n_r < n - 1:
        raise DesignError(
            f"A·R + B·S = C needs deg B < deg A and deg C ≥ 2·deg A − 1; got deg A = {n}, "
            f"deg B = {b_.size - 1}, deg C = {c_.size - 1}"
        )
    size = c_.size  # N + 1 equations, one per power of z; as many unknowns (n_r + 1 + n)
    matrix = np.zeros((size, size))
    for i in range(n_r + 1):  # r_i multiplies A·z^(n_r − i): rows i … i + n (highest first)
        matrix[i : i + n + 1, i] = a_
    b_full = np.concatenate([np.zeros(n - b_.size), b_])  # B as n coefficients (deg n − 1)
    for i in range(n):  # s_i multiplies B·z^(n − 1 − i), whose top power is 2n − 2 − i
        start = size - 1 - (2 * n - 2 - i)
        matrix[start : start + n, n_r + 1 + i] = b_full
    if not np.linalg.cond(matrix) < 1e12:
        raise DesignError(f"A = {a_.tolist()} and B = {b_.tolist()} have a common factor")
    solution = np.asarray(np.linalg.solve(matrix, c_), dtype=np.float64)
    return solution[: n_r + 1], solution[n_r + 1 :]


def arx_fit(model: DiscreteModel, hold: int = 4) -> tuple[float, float, float, float]:
    """θ = (a1, a2, b0, b1): the least-squares second-order ARX fit of a joint's ZOH model.

    The model (third order, eq. 2.33) is driven by two periods of a 7-bit PRBS
    (:class:`~puma_dsp.identification.prbs.Prbs`, bits held ``hold`` samples: 20 ms at 5 ms)
    as in the thesis's identification test (§5.1.5), and θ minimises the equation error of
    y(k) = −a1·y(k−1) − a2·y(k−2) + b0·u(k−1) + b1·u(k−2): what RLS with μ = 1 converges to
    on that experiment. The self-tuning laws start from it.
    """
    excitation = Prbs(bits=7, clock=hold)
    u = excitation.sequence(2 * excitation.period)
    num = np.asarray(model.num, dtype=np.float64)
    den = np.asarray(model.den, dtype=np.float64)
    num = np.concatenate([np.zeros(den.size - num.size), num])
    y = np.zeros_like(u)
    order = den.size - 1
    for k in range(u.size):  # the difference equation, zero initial state
        acc = 0.0
        for j in range(1, order + 1):
            if k - j >= 0:
                acc += num[j] * u[k - j] - den[j] * y[k - j]
        y[k] = (acc + num[0] * u[k]) / den[0]
    phi = np.column_stack([-y[1:-1], -y[:-2], u[1:-1], u[:-2]])
    theta, *_ = np.linalg.lstsq(phi, y[2:], rcond=None)
    a1, a2, b0, b1 = (float(v) for v in theta)
    return a1, a2, b0, b1


def minimum_phase(theta: Sequence[float]) -> tuple[float, ...]:
    """θ with the zero of B reflected into the unit circle: b0 and b1 swapped if |b1| > |b0|.

    The reciprocal b1·z + b0 of B = b0·z + b1 has the zero 1/b for b, the same d.c. gain B(1)
    and the same magnitude on the unit circle (|b1·e^{iω} + b0| = |b0·e^{iω} + b1|). The
    implicit STR, which can only cancel the zero (eq. 5.86 needs B⁻ = 1), starts from this
    image of :func:`arx_fit`.
    """
    a1, a2, b0, b1 = theta[0], theta[1], theta[2], theta[3]
    if abs(b1) > abs(b0):
        b0, b1 = b1, b0
    return (a1, a2, b0, b1, *theta[4:])


__all__ = [
    "HM1_POLE",
    "HM2_POLE",
    "SINGULAR",
    "DesignError",
    "ReferenceModel",
    "StrController",
    "arx_fit",
    "diophantine",
    "explicit_design",
    "implicit_controller",
    "implicit_parameters",
    "minimum_phase",
    "reference_model",
]
