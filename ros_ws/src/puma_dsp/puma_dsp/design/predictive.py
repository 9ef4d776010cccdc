"""The two predictive controllers of thesis §4.4, designed on a joint's ZOH model.

Both start from the third-order model W(z) = δ(z)/σ(z) (:class:`~puma_sim.model.linear.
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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from puma_sim.model.linear import DiscreteModel

FloatArray = NDArray[np.float64]

ORDER = 3
"""The order of every joint model (eq. 2.33): the difference equation's length."""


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

    C·A^H and P = C·Σ_{i<H} A^i·B come from one matrix power of [[A, I], [0, I]], whose upper
    right block is Σ_{i<H} A^i (A has an eigenvalue 1, so the geometric-series formula fails).
    """
    a, b, c = observable_form(model)
    block = np.zeros((2 * ORDER, 2 * ORDER))
    block[:ORDER, :ORDER] = a
    block[:ORDER, ORDER:] = np.eye(ORDER)
    block[ORDER:, ORDER:] = np.eye(ORDER)
    power = np.linalg.matrix_power(block, horizon)
    free: FloatArray = c @ power[:ORDER, :ORDER]
    p = float(c @ power[:ORDER, ORDER:] @ b)
    return MonoregDesign(alpha=alpha, horizon=horizon, a=a, b=b, c=c, free=free, p=p)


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


def output_feedback_design(
    model: DiscreteModel, alpha: float, horizon: int, window: int
) -> OutputFeedbackDesign:
    """Design the inverse-model predictive law (eq. 4.64-4.69) for ``model``, α, H and N.

    The mismatch line through ε(k − N + 1) … ε(k), evaluated at k + i, is
    ε̂(k + i) = mean(ε) + slope·(i + (N − 1)/2): ``mismatch`` collects, for every ε(k − m), its
    weight in Σ_i b_(H−i)·ε̂(k + i) over the target points.
    """
    b, a = _coefficients(model)
    steps = np.arange(window, dtype=np.float64)  # m: ε(k − m) sits at time −m
    centred = -steps - (-steps).mean()
    slope_weights = centred / (centred @ centred)  # slope = Σ_m slope_weights[m]·ε(k − m)
    mean_weights = np.full(window, 1.0 / window)
    ty = tc = gain = 0.0
    mismatch = np.zeros(window)
    past_y = np.zeros(ORDER)
    past_u = np.zeros(ORDER - 1)
    for j in range(ORDER + 1):
        i = horizon - j  # the output y(k + i) in term j
        if i >= 1:
            decay = alpha**i
            ty += b[j] * decay
            tc += b[j] * (1.0 - decay)
            mismatch += b[j] * (mean_weights + slope_weights * (i + (window - 1) / 2.0))
        else:
            past_y[-i] = b[j]
        if j >= 1:  # the input u(k + i) in term j
            if i >= 0:
                gain += a[j - 1]
            else:
                past_u[-i - 1] = a[j - 1]
    return OutputFeedbackDesign(
        alpha=alpha, horizon=horizon, window=window, b=b, a=a, ty=ty, tc=tc,
        mismatch=mismatch, past_y=past_y, past_u=past_u, gain=gain,
    )


__all__ = [
    "ORDER",
    "MonoregDesign",
    "OutputFeedbackDesign",
    "monoreg_design",
    "observable_form",
    "output_feedback_design",
]
