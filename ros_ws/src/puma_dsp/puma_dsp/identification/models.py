"""The model structures of §5.1 as estimators that take raw samples (eq. 5.1-5.22).

:class:`ArxEstimator` keeps its own past outputs, inputs and residuals, builds the regressor
φ(k−1) and runs an :class:`~puma_dsp.identification.rls.Rls` on it. One call per sample:
``update(y, u_prev)`` with the newest output y(k) and the input u(k−1) that was applied over
the interval just ended.

Sign convention
---------------
The thesis writes y(k) = A(q⁻¹) y(k−1) + B(q⁻¹) u(k−1) + e(k) (eq. 5.1), so its θ holds the
*negated* denominator coefficients. Here the denominator keeps the sign it has in the transfer
function, as the adaptive laws of §5.2 and §8.4 use it::

    y(k) = −a1 y(k−1) − … − a_na y(k−na) + b1 u(k−1) + … + b_nb u(k−nb)
           + h                                        (forcing=True, MRLS, eq. 5.10-5.13)
           + c1 e(k−1) + … + c_nc e(k−nc)             (noise_order=nc, ELS, eq. 5.14-5.17)
           + n1 u²(k−1) + n2 u³(k−1)                  (nonlinear=True, NLS, eq. 5.18-5.22)
           + e(k)

    G(z) = Y/U = (b1 z + b2) / (z² + a1 z + a2)       for na = nb = 2 (§8.4's form)

so φ(k−1) = [−y(k−1), …, −y(k−na), u(k−1), …, u(k−nb), 1, ê(k−1), …, ê(k−nc), u²(k−1),
u³(k−1)] and θ = (a1, …, a_na, b1, …, b_nb, h, c1, …, c_nc, n1, n2), each group present only
when chosen. §5.2.1 writes the same model (b1 z + b0)/(z² + a1 z + a0): its a0, b0 are a2, b2
here; §5.2.2 writes A = 1 + a1 z⁻¹ + a2 z⁻², z⁻¹B with B = b0 + b1 z⁻¹ (printed with one z⁻¹
too many): its b0, b1 are b1, b2 here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from operator import mul
from typing import NamedTuple

from puma_dsp.gains import GainError
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings

MAX_ORDER = 8
"""The largest na, nb or nc accepted (the thesis uses 2)."""


def _order(label: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not (
        minimum <= value <= MAX_ORDER
    ):
        raise GainError(
            f"arx {label} is {value!r}; it must be an integer in [{minimum}, {MAX_ORDER}]"
        )
    return value


class ArxEstimator:
    """Recursive identification of an ARX model and its §5.1 extensions (eq. 5.1-5.22).

    Parameters
    ----------
    na, nb : int
        Orders of the denominator (a1 … a_na, ≥ 1) and numerator (b1 … b_nb, ≥ 1). The thesis
        identifies na = nb = 2 (four parameters) for every joint.
    forcing : bool
        Add the constant forcing term h (MRLS, eq. 5.10-5.13): regressor 1. In the units of y
        (rad when y is the joint angle); it absorbs a constant torque such as gravity or an
        offset of the amplifier.
    noise_order : int
        nc ≥ 0: estimate C(q⁻¹) = 1 + c1 q⁻¹ + … (ELS, eq. 5.14-5.17) with the a-posteriori
        residuals as regressors (see the notes). 0 = no noise model.
    nonlinear : bool
        Add n1 u²(k−1) + n2 u³(k−1) (NLS, eq. 5.18-5.22); u in V. Needs a multi-level input:
        under a binary one (a PRBS, u = ±A) u² = A² is a constant (a forcing term) and
        u³ = A²u is collinear with u(k−1), so n1, n2 are not identifiable.
    forgetting : Forgetting or None
        The μ schedule; None = μ = 1. A fresh object per estimator.
    settings : RlsSettings or None
        P0, the covariance bound, excitation test and parameter bounds (in the order of
        :attr:`names`).
    theta0 : sequence of float or None
        Initial estimate in the order of :attr:`names`; None = all zero.

    Notes
    -----
    Printed-equation notes:

    * Eq. 5.16 and 5.21 list e(k), …, e(k−n+1) in φ(k−1); e(k) is the very error being
      predicted and is unknown when φ(k−1) is formed. The noise regressors are e(k−1) … e(k−nc),
      C(q⁻¹) = 1 + c1 q⁻¹ + … + c_nc q⁻ⁿᶜ.
    * Eq. 5.19 prints n2 twice; the coefficients are n1 (of u²) and n2 (of u³), as eq. 5.20 lists.
    * Eq. 5.21 prints "u(k−1), …, u(k−1)" for the input block; it is u(k−1), …, u(k−nb).

    Extended least squares: the unknown e(k−i) are replaced by the **a-posteriori** residuals
    ê(k) = y(k) − θ(k)ᵀφ(k−1), formed with the estimate *after* the update of sample k, not the
    a-priori prediction errors ε(k) = y(k) − θ(k−1)ᵀφ(k−1). The residual uses the newest θ and is
    the smaller of the two (ê = ε·μ/(μ + φᵀPφ) when no bound is active), which keeps the noise
    regressors from feeding the large start-up prediction errors back into the estimate; it is the
    form of recursive ELS whose convergence Ljung & Söderström prove (under the usual condition that
    1/C(z) − ½ is strictly positive real, i.e. |c1| < 1 for nc = 1). The cost is one extra dot
    product per sample.

    Start-up: no update is made until na past outputs and nb − 1 past inputs are stored (with the
    u(k−1) of the call, the regressor is full): the first max(na, nb − 1) calls store data and
    return NaN (2 for the thesis's na = nb = 2). The residual history starts at zero. A refused
    sample (non-finite y or u) is counted in the estimator's health and leaves every history
    untouched, as if it had never arrived.
    """

    __slots__ = ("_e", "_forcing", "_na", "_names", "_nb", "_nc", "_nonlinear", "_rls",
                 "_u", "_y")

    def __init__(
        self,
        na: int = 2,
        nb: int = 2,
        *,
        forcing: bool = False,
        noise_order: int = 0,
        nonlinear: bool = False,
        forgetting: Forgetting | None = None,
        settings: RlsSettings | None = None,
        theta0: Sequence[float] | None = None,
    ) -> None:
        self._na = _order("denominator order na", na, 1)
        self._nb = _order("numerator order nb", nb, 1)
        self._nc = _order("noise order nc", noise_order, 0)
        for label, flag in (("forcing", forcing), ("nonlinear", nonlinear)):
            if not isinstance(flag, bool):
                raise GainError(f"arx option {label} is {flag!r}; it must be True or False")
        self._forcing = forcing
        self._nonlinear = nonlinear
        names = [f"a{i}" for i in range(1, na + 1)] + [f"b{i}" for i in range(1, nb + 1)]
        names += ["h"] if forcing else []
        names += [f"c{i}" for i in range(1, noise_order + 1)]
        names += ["n1", "n2"] if nonlinear else []
        self._names = tuple(names)
        start = [0.0] * len(names) if theta0 is None else theta0
        if len(start) != len(names):
            raise GainError(
                f"arx initial estimate has {len(start)} values; the model {self._names} "
                f"needs {len(names)}"
            )
        self._rls = Rls(start, forgetting, settings)
        self._y: list[float] = []  # −y(k−1), −y(k−2), … newest first (already negated)
        self._u: list[float] = []  # u(k−1), u(k−2), … newest first
        self._e: list[float] = [0.0] * noise_order  # ê(k−1), … newest first

    # -- description ----------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """The parameter names in θ order: a1 …, b1 …, h, c1 …, n1, n2."""
        return self._names

    @property
    def rls(self) -> Rls:
        """The estimator underneath (θ, P, μ and its :class:`RlsHealth`)."""
        return self._rls

    @property
    def theta(self) -> tuple[float, ...]:
        """θ(k) in the order of :attr:`names`."""
        return self._rls.theta

    @property
    def parameters(self) -> dict[str, float]:
        """θ(k) by name, e.g. ``{"a1": …, "a2": …, "b1": …, "b2": …}``."""
        return dict(zip(self._names, self._rls.theta, strict=True))

    @property
    def ready(self) -> bool:
        """True once enough samples are stored that the next call updates the estimate."""
        return len(self._y) == self._na and len(self._u) >= self._nb - 1

    def reset(self) -> None:
        """Forget the histories and return the estimator to θ(0), P(0), μ(0)."""
        self._y.clear()
        self._u.clear()
        self._e = [0.0] * self._nc
        self._rls.reset()

    # -- one sample -----------------------------------------------------------------------
    def regressor(self, u_prev: float) -> list[float] | None:
        """φ(k−1) for the next sample, given u(k−1); None while the histories fill."""
        u = [u_prev, *self._u[: self._nb - 1]]
        if len(self._y) < self._na or len(u) < self._nb:
            return None
        phi = self._y + u
        if self._forcing:
            phi.append(1.0)
        if self._nc:
            phi += self._e
        if self._nonlinear:
            square = u_prev * u_prev
            phi += (square, square * u_prev)
        return phi

    def update(self, y: float, u_prev: float) -> float:
        """Take y(k) and u(k−1); return the a-priori prediction error ε(k).

        Parameters
        ----------
        y : float
            The newest output y(k) (rad for a joint angle).
        u_prev : float
            The input u(k−1) (V) held over the interval (k−1)h … kh.

        Returns
        -------
        float
            ε(k) = y(k) − θ(k−1)ᵀ φ(k−1); NaN while the histories fill and for a refused
            (non-finite) sample, which leaves every history untouched.
        """
        y, u_prev = float(y), float(u_prev)
        if not (math.isfinite(y) and math.isfinite(u_prev)):
            health = self._rls.health
            health.refused += 1
            health.last_event = f"non-finite sample refused (y = {y!r}, u = {u_prev!r})"
            return math.nan
        phi = self.regressor(u_prev)
        error = math.nan
        if phi is not None:
            error = self._rls.update(phi, y)
            if self._nc:
                residual: float = y - sum(map(mul, self._rls.theta, phi))
                self._e = [residual, *self._e[:-1]]
        self._y = [-y, *self._y[: self._na - 1]]
        self._u = [u_prev, *self._u[: self._nb - 1]]
        return error

    def predict(self, u_next: float) -> float:
        """One-step prediction ŷ(k+1) = θ(k)ᵀ φ(k) for the input u(k); NaN while filling."""
        phi = self.regressor(u_next)
        return math.nan if phi is None else self._rls.predict(phi)

    def second_order(self) -> SecondOrder:
        """:func:`second_order` of the current (a1, a2, b1, b2); needs na = nb = 2."""
        if self._na != 2 or self._nb != 2:
            raise GainError(
                f"second_order needs na = nb = 2; this model has na = {self._na}, "
                f"nb = {self._nb}"
            )
        return second_order(self._rls.theta[:4])

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v:.6g}" for k, v in self.parameters.items())
        return f"ArxEstimator({fields})"


class SecondOrder(NamedTuple):
    """G(z) = (b1 z + b2) / (z² + a1 z + a2) = (b1 z + b2) / ((z − p1)(z − p2)).

    Attributes
    ----------
    a1, a2, b1, b2 : float
        The coefficients it was made from.
    p1, p2 : complex
        The poles: real poles with Re p1 ≥ Re p2 (p1 is the integrator, ≈ 1, for a joint);
        a complex pair with Im p1 > 0.
    zero : float
        −b2/b1 (±inf when b1 = 0, NaN when b1 = b2 = 0).
    dc_gain : float
        G(1) = (b1 + b2)/(1 + a1 + a2); ±inf for a pole at exactly 1 (NaN for 0/0).
    """

    a1: float
    a2: float
    b1: float
    b2: float
    p1: complex
    p2: complex
    zero: float
    dc_gain: float


def second_order(theta: Sequence[float] | Mapping[str, float]) -> SecondOrder:
    """Poles, zero and DC gain of (b1 z + b2)/(z² + a1 z + a2) from θ = (a1, a2, b1, b2).

    Accepts the four values in that order (``ArxEstimator.theta[:4]``) or a mapping with those
    keys (``ArxEstimator.parameters``). Never raises for bad numbers: a non-finite θ gives
    NaN fields (the laws call it every sample).

    The poles are z = (−a1 ± √(a1² − 4a2))/2. Eq. 5.25 assigns the "+" root to p2, the pole
    that §5.2.1 cancels; for a joint (a1 ≈ −(1 + p), a2 ≈ p) that root is the integrator at 1,
    not p: the non-integrator pole is the "−" root (for a1 < 0). Here the larger root is found
    as −(a1 + sign(a1)√d)/2, which has no cancellation, and the other as a2/p1.
    """
    if isinstance(theta, Mapping):
        a1, a2, b1, b2 = (float(theta[k]) for k in ("a1", "a2", "b1", "b2"))
    else:
        if len(theta) != 4:
            raise GainError(f"second_order needs (a1, a2, b1, b2); got {len(theta)} values")
        a1, a2, b1, b2 = (float(v) for v in theta)
    p1, p2 = _roots(a1, a2)
    with_gain = b1 + b2
    denominator = 1.0 + a1 + a2
    return SecondOrder(a1, a2, b1, b2, p1, p2, _ratio(-b2, b1), _ratio(with_gain, denominator))


def _ratio(num: float, den: float) -> float:
    if den != 0.0:
        return num / den
    if num == 0.0 or math.isnan(num):
        return math.nan
    return math.copysign(math.inf, num)


def _roots(a1: float, a2: float) -> tuple[complex, complex]:
    if not (math.isfinite(a1) and math.isfinite(a2)):
        nan = complex(math.nan, math.nan)
        return nan, nan
    d = a1 * a1 - 4.0 * a2
    if d < 0.0:
        root = complex(-0.5 * a1, 0.5 * math.sqrt(-d))
        return root, root.conjugate()
    q = -0.5 * (a1 + math.copysign(math.sqrt(d), a1))
    if q == 0.0:  # a1 = a2 = 0
        return 0j, 0j
    big, small = q, a2 / q
    first, second = (big, small) if big >= small else (small, big)
    return complex(first), complex(second)


__all__ = ["MAX_ORDER", "ArxEstimator", "SecondOrder", "second_order"]
