"""The two predictive controllers of thesis §4.4, designed on a joint's ZOH model.

Both start from the third-order model W(z) = δ(z)/σ(z) (:class:`~puma_description.linear.
DiscreteModel`) written as in §4.4.2,

    G(z) = (a1·z² + a2·z + a3)/(z³ + b1·z² + b2·z + b3),

and from the first-order reference trajectory of eq. (4.47)/(4.69), which leaves the measured
angle y(k) towards the setpoint Cp with the error decaying by α per sample:

    y_r(k + i) = α^i·y(k) + (1 − α^i)·Cp,   i = 1 … H,   0 < α < 1.

Both hold the manipulated variable constant over the horizon (eq. 4.59, 4.66) and, as the
thesis says (§4.4.1.2, §4.4.2.2), the setpoint too: Cp is the setpoint of the current sample.

* :func:`monoreg_design` (§4.4.1, the adapted Monoreg algorithm): a state-space internal model in
  observable canonical form (§5.5.1: x1 is the joint angle) and the coincidence of eq. (4.48) at
  the end of the horizon, which gives eq. (4.63).
* :func:`output_feedback_design` (§4.4.2): the inverse model, eq. (4.64)-(4.68), evaluated on
  the reference trajectory, with a least-squares straight line through the recent model mismatch
  added to the trajectory's points.

Both designs are computed by pure-float functions (:func:`monoreg_terms`,
:func:`monoreg_polynomials`, :func:`inverse_model_terms`) on a model of order ≤ 3 padded to
third order (:func:`third_order`: a second-order model is a third-order one with b3 = a3 = 0).
The adaptive laws of §5.5 (:mod:`puma_dsp.laws.adaptive_predictive`) redesign with them on
every sample's estimate, on the 200 Hz path; the fixed laws wrap their results in numpy arrays
once. :func:`rst_characteristic` and :func:`schur_stable` check a design's closed loop.
The offset h of a model σ(q)·y = δ(q)·u + h (MRLS's forcing term, eq. 5.10; 0 for the joint
models) is carried as a constant input to the first state of the observable form.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from puma_description.linear import DiscreteModel

FloatArray = NDArray[np.float64]

ORDER = 3
"""The order of every joint model (eq. 2.33): the difference equation's length."""

Den = tuple[float, float, float, float]
"""σ(z) made monic and padded to third order: (1, b1, b2, b3)."""

Num = tuple[float, float, float]
"""δ(z) over the same leading coefficient, padded: (a1, a2, a3) of a1·z² + a2·z + a3."""


def third_order(den: Sequence[float], num: Sequence[float]) -> tuple[Den, Num]:
    """(σ, δ) of the strictly proper model num/den (highest power first) as floats, σ monic,
    both padded with zeros to third order; ValueError for an order above 3 or a zero lead."""
    order = len(den) - 1
    if not 1 <= order <= ORDER or not 0 < len(num) <= order or den[0] == 0.0:
        raise ValueError(
            f"the predictive designs need a strictly proper model of order 1 to {ORDER}, got "
            f"num {tuple(num)}, den {tuple(den)}"
        )
    lead = float(den[0])
    b = [float(c) / lead for c in den[1:]] + [0.0] * (ORDER - order)
    a = [0.0] * (order - len(num)) + [float(c) / lead for c in num] + [0.0] * (ORDER - order)
    return (1.0, b[0], b[1], b[2]), (a[0], a[1], a[2])


class MonoregTerms(NamedTuple):
    """The H-step prediction of the observable form (eq. 4.58) with u held over the horizon.

    y(k + H) = free·x(k) + p·u(k) + p_offset·h for the model σ(q)·y = δ(q)·u + h.

    Attributes
    ----------
    free : tuple of 3 floats
        C·A^H: the output H samples ahead per unit of each state (rad/rad).
    p : float
        P of eq. (4.61), C·(I + A + … + A^(H−1))·B (rad/V).
    p_offset : float
        C·(I + A + … + A^(H−1))·e1: the output H samples ahead per unit of offset h (rad/rad).
    """

    free: tuple[float, float, float]
    p: float
    p_offset: float


def monoreg_terms(den: Den, num: Num, horizon: int) -> MonoregTerms:
    """:class:`MonoregTerms` of the padded model (σ, δ) for the horizon H ≥ 1 (samples).

    The rows C·A^t of the observable form are (g_t, g_(t−1), g_(t−2)), where g is the model's
    free response from g_0 = 1: g_(t+1) = −b1·g_t − b2·g_(t−1) − b3·g_(t−2) (g_t = 0 for t < 0).
    So C·A^H = (g_H, g_(H−1), g_(H−2)), C·A^t·e1 = g_t and C·A^t·B = a1·g_t + a2·g_(t−1) +
    a3·g_(t−2): P = a1·S_(H−1) + a2·S_(H−2) + a3·S_(H−3) with S_m = g_0 + … + g_m. O(H) flops.
    """
    _, b1, b2, b3 = den
    g0, g1, g2 = 1.0, 0.0, 0.0
    s0 = s1 = s2 = 0.0  # S_(t−1), S_(t−2), S_(t−3)
    for _ in range(horizon):
        s0, s1, s2 = s0 + g0, s0, s1
        g0, g1, g2 = -b1 * g0 - b2 * g1 - b3 * g2, g0, g1
    a1, a2, a3 = num
    return MonoregTerms((g0, g1, g2), a1 * s0 + a2 * s1 + a3 * s2, s0)


class MonoregPolynomials(NamedTuple):
    """Eq. (4.63) with the state rebuilt from the past, as one difference equation (V):

        u(k) = kr·Cp − s0·y(k) − s1·y(k−1) − s2·y(k−2) − r1·u(k−1) − r2·u(k−2) − kh·h,

    i.e. R(q)·u = kr·Cp − S(q)·y − kh·h with R = 1 + r1·q⁻¹ + r2·q⁻², S = s0 + s1·q⁻¹ + s2·q⁻².
    kr, s0-s2 in V/rad, r1, r2 dimensionless, kh in V/rad (per rad of offset per sample).
    """

    kr: float
    s0: float
    s1: float
    s2: float
    r1: float
    r2: float
    kh: float


def monoreg_polynomials(den: Den, num: Num, alpha: float, horizon: int) -> MonoregPolynomials:
    """The adapted Monoreg law (eq. 4.61, 4.63) for the padded model (σ, δ), α and H.

    The coincidence (eq. 4.48) at k + H on the prediction of :func:`monoreg_terms` gives
    u = [(1 − α^H)·(Cp − y) + y − free·x − p_offset·h]/P, i.e. the state feedback
    u = kr·Cp − K·x − kh·h with kr = (1 − α^H)/P, K = ((1 − α^H)·C + free − C)/P,
    kh = p_offset/P. The observable form's states are known from the past (x1 = y(k)):

        x2(k) = −b2·y(k−1) − b3·y(k−2) + a2·u(k−1) + a3·u(k−2),   x3(k) = −b3·y(k−1) + a3·u(k−1),

    which collects K·x into S and R. P = 0 gives non-finite coefficients (the caller checks).
    """
    free, p, p_offset = monoreg_terms(den, num, horizon)
    _, _, b2, b3 = den
    _, a2, a3 = num
    approach = 1.0 - alpha**horizon
    inverse = 1.0 / p if p != 0.0 else float("inf")
    k1 = (approach + free[0] - 1.0) * inverse
    k2 = free[1] * inverse
    k3 = free[2] * inverse
    return MonoregPolynomials(
        kr=approach * inverse,
        s0=k1,
        s1=-(k2 * b2 + k3 * b3),
        s2=-k2 * b3,
        r1=k2 * a2 + k3 * a3,
        r2=k2 * a3,
        kh=p_offset * inverse,
    )


def rst_characteristic(
    den: Den, num: Num, r: tuple[float, float, float], s: tuple[float, float, float]
) -> tuple[float, float, float, float, float, float]:
    """σ(z)·R(z) + δ(z)·S(z), highest power first: the closed loop of the padded model (σ, δ)
    with the law R(q)·u = T·Cp − S(q)·y, R = r0 + r1·q⁻¹ + r2·q⁻², S = s0 + s1·q⁻¹ + s2·q⁻²
    (R(z) = r0·z² + r1·z + r2, S(z) likewise; δ(z) = a1·z² + a2·z + a3)."""
    _, b1, b2, b3 = den
    a1, a2, a3 = num
    r0, r1, r2 = r
    s0, s1, s2 = s
    return (
        r0,
        r1 + b1 * r0 + a1 * s0,
        r2 + b1 * r1 + b2 * r0 + a1 * s1 + a2 * s0,
        b1 * r2 + b2 * r1 + b3 * r0 + a1 * s2 + a2 * s1 + a3 * s0,
        b2 * r2 + b3 * r1 + a2 * s2 + a3 * s1,
        b3 * r2 + a3 * s2,
    )


def monoreg_characteristic(
    den: Den, num: Num, poly: MonoregPolynomials
) -> tuple[float, float, float, float]:
    """det(zI − A + B·K), highest power first: the closed loop of eq. (4.63) on the padded model.

    The law rebuilds x2, x3 from two past samples, a dead-beat observer: the closed loop of
    :func:`rst_characteristic` is z²·det(zI − A + B·K), so its first four coefficients are
    this cubic (the last two vanish).
    """
    closed = rst_characteristic(den, num, (1.0, poly.r1, poly.r2), (poly.s0, poly.s1, poly.s2))
    return closed[0], closed[1], closed[2], closed[3]


def schur_stable(coefficients: Sequence[float]) -> bool:
    """True if every root of the polynomial (highest power first) lies strictly inside the
    unit circle; False for NaN coefficients or a zero leading one.

    Trailing zero coefficients (roots at 0) are dropped; a cubic z³ + a2·z² + a1·z + a0 (made
    monic) is tested by Jury's conditions |a0| < 1, |a0 + a2| < 1 + a1, |a1 − a0·a2| < 1 − a0²;
    any other degree by the Schur-Cohn recursion, reducing p(z) by its reflection coefficient
    k = c_n/c_0, p ← (p − k·p*)/z, until degree 0 (stable iff every |k| < 1).
    """
    c = list(coefficients)
    while len(c) > 1 and c[-1] == 0.0:
        c.pop()
    if len(c) == 4 and c[0] != 0.0:
        lead = c[0]
        a2, a1, a0 = c[1] / lead, c[2] / lead, c[3] / lead
        return bool(
            abs(a0) < 1.0 and abs(a0 + a2) < 1.0 + a1 and abs(a1 - a0 * a2) < 1.0 - a0 * a0
        )
    while len(c) > 1:
        lead, last = c[0], c[-1]
        if not abs(last) < abs(lead):
            return False
        k = last / lead
        c = [c[i] - k * c[-1 - i] for i in range(len(c) - 1)]
    return bool(c) and bool(c[0] != 0.0 and c[0] == c[0])


def _coefficients(model: DiscreteModel) -> tuple[FloatArray, FloatArray]:
    """(b, a): b = (1, b1, b2, b3) of σ(z) made monic, a = (a1, a2, a3) of δ(z) likewise scaled."""
    den = np.asarray(model.den, dtype=np.float64)
    num = np.asarray(model.num, dtype=np.float64)
    if den.size != ORDER + 1 or num.size > ORDER:
        raise ValueError(
            f"the predictive designs need a strictly proper third-order model, got "
            f"num {model.num}, den {model.den}"
        )
    a = np.zeros(ORDER)
    a[ORDER - num.size :] = num
    return den / den[0], a / den[0]


def observable_form(model: DiscreteModel) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(A, B, C) of ``model`` in observable canonical form (§5.5.1), C = (1, 0, 0).

    A = [[−b1, 1, 0], [−b2, 0, 1], [−b3, 0, 0]], B = (a1, a2, a3): x1(k) = y(k) (rad), and x2,
    x3 (rad) are the parts of y(k + 1), y(k + 2) that the past already fixes.
    """
    b, a = _coefficients(model)
    state = np.zeros((ORDER, ORDER))
    state[:, 0] = -b[1:]
    state[: ORDER - 1, 1:] = np.eye(ORDER - 1)
    output = np.zeros(ORDER)
    output[0] = 1.0
    return state, a.copy(), output


@dataclass(frozen=True)
class MonoregDesign:
    """The adapted Monoreg law of eq. (4.63) for one model, α and H.

    u(k) = [(1 − α^H)·(Cp − y(k)) − C·(A^H − I)·x(k)] / P,  P = C·(I + A + … + A^(H−1))·B.

    Attributes
    ----------
    alpha : float
        The reference trajectory's decay per sample, 0 < α < 1.
    horizon : int
        The coincidence horizon H (samples), ≥ 1.
    a, b, c : numpy.ndarray
        The internal model x(k + 1) = A·x(k) + B·u(k), y = C·x (observable form, rad and V).
    free : numpy.ndarray
        C·A^H: the model's output H samples ahead per unit of state, input held at 0.
    p : float
        P of eq. (4.61) (rad/V): the output H samples ahead per volt held over the horizon.
    """

    alpha: float
    horizon: int
    a: FloatArray
    b: FloatArray
    c: FloatArray
    free: FloatArray
    p: float

    @property
    def approach(self) -> float:
        """1 − α^H: the fraction of the error the reference trajectory removes in H samples."""
        return 1.0 - self.alpha**self.horizon

    @property
    def reference_gain(self) -> float:
        """(1 − α^H)/P (V/rad): the weight of Cp in eq. (4.63)."""
        return self.approach / self.p

    @property
    def feedback(self) -> FloatArray:
        """K (V/rad, the state is in rad) of eq. (4.63) as state feedback, u = kr·Cp − K·x(k).

        K = [(1 − α^H)·C + C·(A^H − I)]/P, since y(k) = C·x(k); kr is :attr:`reference_gain`.
        """
        gains: FloatArray = (self.approach * self.c + self.free - self.c) / self.p
        return gains

    def predict(self, x: FloatArray, u: float) -> float:
        """y(k + H) (rad) of the internal model from state ``x`` with ``u`` (V) held: eq. (4.58)."""
        return float(self.free @ x + self.p * u)


def monoreg_design(model: DiscreteModel, alpha: float, horizon: int) -> MonoregDesign:
    """Design the adapted Monoreg law (eq. 4.61, 4.63) for ``model``, α and H (samples).

    C·A^H and P = C·Σ_{i<H} A^i·B are :func:`monoreg_terms` (the model's free response run H
    samples; A has an eigenvalue 1, so the geometric-series formula fails).
    """
    a, b, c = observable_form(model)
    den, num = third_order(model.den, model.num)
    terms = monoreg_terms(den, num, horizon)
    free: FloatArray = np.array(terms.free)
    return MonoregDesign(alpha=alpha, horizon=horizon, a=a, b=b, c=c, free=free, p=terms.p)


@dataclass(frozen=True)
class OutputFeedbackDesign:
    """The inverse-model predictive law of §4.4.2 for one model, α, H and fit window N.

    The model's difference equation written at the end of the horizon, k + H,

        Σ_{j=0..3} b_j·y(k + H − j) = Σ_{j=1..3} a_j·u(k + H − j)      (b0 = 1; eq. 4.64),

    is solved for u(k), with every input from k on equal to u(k) (eq. 4.66), every output after
    k a target point y_r(k + i) − ε̂(k + i) and every output up to k the internal model's own
    y_m. ε(k) = y(k) − y_m(k) is the mismatch between the joint and the internal model (run
    with the applied volts), and ε̂ the least-squares straight line through its last N values
    (the thesis's "first-order polynomial … fitted to the future error"). For H ≥ 4 every output
    in the equation is a target; H = 4 is eq. (4.68):

        u(k) = [y_r(k+4) + b1·y_r(k+3) + b2·y_r(k+2) + b3·y_r(k+1)]/(a1 + a2 + a3).

    The law then reads

        u(k) = [ty·y(k) + tc·Cp − Σ_m w_m·ε(k−m) + Σ_m py_m·y_m(k−m) − Σ_m pu_m·u(k−m)] / gain.

    Attributes
    ----------
    alpha : float
        The reference trajectory's decay per sample, 0 < α < 1.
    horizon : int
        H (samples), ≥ 1; the thesis's H = 4 makes the law depend on targets only.
    window : int
        N, the number of past mismatch samples the straight line is fitted to, ≥ 2.
    b, a : numpy.ndarray
        (1, b1, b2, b3) and (a1, a2, a3) of the model (monic σ).
    ty, tc : float
        Weights of y(k) and Cp through the reference trajectory (dimensionless: over ``gain``
        they are V/rad).
    mismatch : numpy.ndarray
        w_m, m = 0 … N − 1: the weights of ε(k − m) (the fitted line at the target points).
    past_y : numpy.ndarray
        py_m, m = 0 … 2: weights of y_m(k − m) (zero where the equation has no past output).
    past_u : numpy.ndarray
        pu_m for u(k − 1), u(k − 2) (zero where it has no past input).
    gain : float
        Σ a_j over the inputs held at u(k) (rad/V): a1 + a2 + a3 for H ≥ 3.
    """

    alpha: float
    horizon: int
    window: int
    b: FloatArray
    a: FloatArray
    ty: float
    tc: float
    mismatch: FloatArray
    past_y: FloatArray
    past_u: FloatArray
    gain: float

    @property
    def proportional_gain(self) -> float:
        """−ty/gain (V/rad): for H ≥ 4 and no mismatch the law is u = K·(Cp − y(k)) with this K.

        (ty + tc = Σ_j b_j = σ(1) = 0 for a model with an integrator, so tc = −ty.)
        """
        return -self.ty / self.gain


class InverseModelTerms(NamedTuple):
    """The inverse model of eq. (4.64)-(4.68) for one padded model (σ, δ), α and H.

    With the mismatch line ε̂(k + i) = mean(ε) + slope·(i + (N − 1)/2) through the last N
    mismatch samples, the law (:class:`OutputFeedbackDesign`) reads

        gain·u(k) = ty·y(k) + tc·Cp − level·mean(ε) − slope·(lead + level·(N − 1)/2)
                    + py0·y_m(k) + py1·y_m(k−1) + py2·y_m(k−2) − pu1·u(k−1) − pu2·u(k−2) − h

    (h: the model's offset, 0 for the joint models).

    Attributes
    ----------
    ty, tc : float
        Weights of y(k) and Cp through the reference trajectory (Σ over the target points).
    gain : float
        Σ a_j over the inputs held at u(k) (rad/V).
    level, lead : float
        Σ b_j and Σ b_j·i over the target points y(k + i), i ≥ 1: the mismatch line's weights.
    past_y : tuple of 3 floats
        py0, py1, py2 (zero where the equation has no past output).
    past_u : tuple of 2 floats
        pu1, pu2 (zero where it has no past input).
    """

    ty: float
    tc: float
    gain: float
    level: float
    lead: float
    past_y: tuple[float, float, float]
    past_u: tuple[float, float]


def inverse_model_terms(den: Den, num: Num, alpha: float, horizon: int) -> InverseModelTerms:
    """:class:`InverseModelTerms`: the model's difference equation written at k + H,
    Σ_{j=0..3} b_j·y(k + H − j) = Σ_{j=1..3} a_j·u(k + H − j) (b0 = 1, eq. 4.64), term by term:
    an output after k is a target point, one up to k the internal model's; an input from k on
    is u(k) (eq. 4.66), one before k a past input."""
    ty = tc = gain = level = lead = 0.0
    past_y = [0.0, 0.0, 0.0]
    past_u = [0.0, 0.0]
    for j in range(ORDER + 1):
        i = horizon - j  # the output y(k + i) in term j
        if i >= 1:
            decay = alpha**i
            ty += den[j] * decay
            tc += den[j] * (1.0 - decay)
            level += den[j]
            lead += den[j] * i
        else:
            past_y[-i] = den[j]
        if j >= 1:  # the input u(k + i) in term j
            if i >= 0:
                gain += num[j - 1]
            else:
                past_u[-i - 1] = num[j - 1]
    return InverseModelTerms(
        ty, tc, gain, level, lead, (past_y[0], past_y[1], past_y[2]), (past_u[0], past_u[1])
    )


def output_feedback_design(
    model: DiscreteModel, alpha: float, horizon: int, window: int
) -> OutputFeedbackDesign:
    """Design the inverse-model predictive law (eq. 4.64-4.69) for ``model``, α, H and N.

    The mismatch line through ε(k − N + 1) … ε(k), evaluated at k + i, is
    ε̂(k + i) = mean(ε) + slope·(i + (N − 1)/2): ``mismatch`` collects, for every ε(k − m), its
    weight in Σ_i b_(H−i)·ε̂(k + i) over the target points (:func:`inverse_model_terms`).
    """
    b, a = _coefficients(model)
    terms = inverse_model_terms(*third_order(model.den, model.num), alpha, horizon)
    steps = np.arange(window, dtype=np.float64)  # m: ε(k − m) sits at time −m
    centred = -steps - (-steps).mean()
    slope_weights = centred / (centred @ centred)  # slope = Σ_m slope_weights[m]·ε(k − m)
    mean_weights = np.full(window, 1.0 / window)
    centre = terms.lead + terms.level * (window - 1) / 2.0
    mismatch: FloatArray = terms.level * mean_weights + centre * slope_weights
    return OutputFeedbackDesign(
        alpha=alpha, horizon=horizon, window=window, b=b, a=a, ty=terms.ty, tc=terms.tc,
        mismatch=mismatch, past_y=np.array(terms.past_y), past_u=np.array(terms.past_u),
        gain=terms.gain,
    )


__all__ = [
    "ORDER",
    "Den",
    "InverseModelTerms",
    "MonoregDesign",
    "MonoregPolynomials",
    "MonoregTerms",
    "Num",
    "OutputFeedbackDesign",
    "inverse_model_terms",
    "monoreg_characteristic",
    "monoreg_design",
    "monoreg_polynomials",
    "monoreg_terms",
    "observable_form",
    "output_feedback_design",
    "rst_characteristic",
    "schur_stable",
    "third_order",
]
