"""Piecewise polynomials in time, the machinery shared by the three planners (thesis §3.2).

The thesis writes segment j of a joint trajectory in normalised time t = (τ − τ_{j−1}) / t_j ∈
[0, 1] (eq. 3.31–3.33), where t_j is the segment's duration, so that velocity and acceleration are
v = h'(t) / t_j and a = h''(t) / t_j² (eq. 3.34–3.35). :class:`PiecewisePolynomial` stores each
segment instead in real local time s = τ − τ_{j−1} (seconds), ascending powers, one column per
joint: the normalised coefficient a_{jk} becomes c_{jk} = a_{jk} / t_j^k
(:meth:`PiecewisePolynomial.from_normalised`), and evaluation is one vectorised Horner pass.

The thesis's segment formulas live here too: the cubic leaving the initial knot and the cubic
arriving at the final knot (eq. 3.86 and 3.87: the 3-5-3's end segments, and the 5-cubic's, which
its spline solve meets), the quintic joining two full states (3-5-3's middle segment) and the
state at a segment's end.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory.errors import KnotError, NonFiniteError, SamplingError, TimeOrderError

FloatArray = npt.NDArray[np.float64]

# Imaginary parts below this (in normalised time) count as real critical points; an extra
# candidate never changes an extremum, a missed one could.
_ROOT_IMAG_TOLERANCE = 1e-6
# Coefficients this small relative to the largest (in normalised time) are rounding noise.
_TRIM = 1e-12


def all_finite(values: FloatArray) -> bool:
    """True when no element is NaN or ±inf."""
    return bool(np.isfinite(values).all())


def require_increasing(times: FloatArray) -> None:
    """``times`` (s, shape (P,)) strictly increasing, or :class:`TimeOrderError` naming the first
    pair of points that is not (joint_trajectory_controller's sentence)."""
    steps = np.diff(times)
    if np.any(steps <= 0.0):
        p = int(np.argmax(steps <= 0.0))
        raise TimeOrderError(
            f"Time between points {p} and {p + 1} is not strictly increasing, it is "
            f"{times[p]:.6f} s and {times[p + 1]:.6f} s respectively"
        )


def readonly(values: npt.ArrayLike) -> FloatArray:
    """``values`` as a float64 array nobody can write to (for frozen dataclasses).

    Copies, unless ``values`` already is a float64 array that neither it nor the array owning
    its memory can write to (then there is nothing to protect).
    """
    if (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and not values.flags.writeable
        and (values.base is None or not getattr(values.base, "flags", values.flags).writeable)
    ):
        return values
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class PiecewisePolynomial:
    """Joint positions q(τ) as polynomials on consecutive time segments, all joints at once.

    Attributes
    ----------
    breaks:
        Segment boundaries τ_0 < τ_1 < … < τ_S in seconds, shape (S+1,).
    coefficients:
        Shape (S, D+1, n): ``coefficients[j, k, i]`` multiplies s^k on segment j for joint i, with
        s = τ − τ_j in seconds (units rad/s^k). Segments of lower degree are zero-padded to D.
    """

    breaks: FloatArray
    coefficients: FloatArray

    def __post_init__(self) -> None:
        breaks = readonly(self.breaks)
        coefficients = readonly(self.coefficients)
        if breaks.ndim != 1 or breaks.size < 2:
            raise KnotError(f"breaks must be a 1-D array of at least 2 times, got {breaks.shape}")
        if coefficients.ndim != 3 or coefficients.shape[0] != breaks.size - 1:
            raise KnotError(
                f"coefficients must have shape ({breaks.size - 1}, degree + 1, joints), "
                f"got {coefficients.shape}"
            )
        if coefficients.shape[2] < 1:
            raise KnotError("a trajectory needs at least one joint")
        if not all_finite(breaks):
            raise NonFiniteError(f"segment boundaries are not finite: {breaks.tolist()}")
        if not all_finite(coefficients):
            raise NonFiniteError("polynomial coefficients are not finite")
        require_increasing(breaks)
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "coefficients", coefficients)

    @classmethod
    def from_normalised(
        cls, start: float, durations: Sequence[float], segments: Sequence[FloatArray]
    ) -> PiecewisePolynomial:
        """Build from the thesis's normalised-time coefficients.

        ``segments[j]`` has shape (d_j + 1, n): a_{jk} for k = 0..d_j (eq. 3.31–3.33, 3.82), valid
        for t ∈ [0, 1] on a segment of ``durations[j]`` seconds; ``start`` is τ_0 in seconds.
        """
        lengths = np.asarray(durations, dtype=np.float64)
        degree = max(segment.shape[0] for segment in segments) - 1
        n = segments[0].shape[1]
        coefficients = np.zeros((len(segments), degree + 1, n))
        powers = np.arange(degree + 1)
        for j, segment in enumerate(segments):
            d = segment.shape[0]
            coefficients[j, :d] = segment / lengths[j] ** powers[:d, None]
        breaks = start + np.concatenate(([0.0], np.cumsum(lengths)))
        return cls(breaks, coefficients)

    @classmethod
    def constant(cls, start: float, end: float, value: npt.ArrayLike) -> PiecewisePolynomial:
        """q(τ) = ``value`` (rad, shape (n,)) on [``start``, ``end``] s: a held setpoint."""
        column = np.asarray(value, dtype=np.float64).reshape(1, 1, -1)
        return cls(np.array([start, end], dtype=np.float64), column)

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return int(self.coefficients.shape[2])

    @property
    def n_segments(self) -> int:
        """Number of segments S."""
        return int(self.coefficients.shape[0])

    @property
    def start(self) -> float:
        """τ_0 in seconds."""
        return float(self.breaks[0])

    @property
    def end(self) -> float:
        """τ_S in seconds."""
        return float(self.breaks[-1])

    @property
    def durations(self) -> FloatArray:
        """Segment durations t_j = τ_j − τ_{j−1} in seconds, shape (S,)."""
        return np.diff(self.breaks)

    @functools.cached_property
    def _stacked(self) -> FloatArray:
        """Per segment, the coefficients of q, q̇ and q̈: shape (S, 3, D+1, n), read-only."""
        degree = self.coefficients.shape[1] - 1
        stacked = np.zeros((self.n_segments, 3, degree + 1, self.n_joints))
        for order in range(3):
            block = self.derivative_coefficients(order)
            stacked[:, order, : block.shape[1]] = block
        stacked.setflags(write=False)
        return stacked

    def evaluate(self, times: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Positions (rad), velocities (rad/s), accelerations (rad/s²) at ``times`` (s).

        ``times`` has shape (K,) and lies in [start, end]; each result has shape (K, n). A time on
        a boundary τ_j (0 < j < S) is evaluated on the segment that starts there; by continuity
        both sides agree. See :meth:`evaluate_stacked`.
        """
        stacked = self.evaluate_stacked(times)
        return stacked[0], stacked[1], stacked[2]

    def evaluate_stacked(self, times: npt.ArrayLike) -> FloatArray:
        """q, q̇, q̈ at ``times`` (s) in one new array of shape (3, K, n) (rad, rad/s, rad/s²).

        Vectorised: one table of powers s^k for all samples, then one matrix product per segment
        with that segment's q, q̇, q̈ coefficients. Times in increasing order are used as they
        are; others are sorted first and the results put back in the given order.
        """
        t = np.asarray(times, dtype=np.float64)
        if t.ndim != 1:
            raise SamplingError(f"times must be a 1-D array, got shape {t.shape}")
        if t.size == 0:
            return np.zeros((3, 0, self.n_joints))
        slack = 1e-9 * max(1.0, abs(self.end))
        if t.min() < self.start - slack or t.max() > self.end + slack:
            raise SamplingError(
                f"times {t.min():.6f}..{t.max():.6f} s fall outside the trajectory's "
                f"{self.start:.6f}..{self.end:.6f} s"
            )
        order = None
        if t.size > 1 and np.any(t[1:] < t[:-1]):
            order = np.argsort(t, kind="stable")
            t = t[order]
        edges = [0, *np.searchsorted(t, self.breaks[1:-1], side="left").tolist(), t.size]
        degree = self.coefficients.shape[1] - 1
        powers = np.empty((t.size, degree + 1))
        powers[:, 0] = 1.0
        for j in range(self.n_segments if degree else 0):
            np.subtract(t[edges[j] : edges[j + 1]], self.breaks[j],
                        out=powers[edges[j] : edges[j + 1], 1])
        for k in range(2, degree + 1):
            np.multiply(powers[:, k - 1], powers[:, 1], out=powers[:, k])
        out = np.empty((3, t.size, self.n_joints))
        stacked = self._stacked
        for j in range(self.n_segments):
            rows = slice(edges[j], edges[j + 1])
            np.matmul(powers[rows], stacked[j], out=out[:, rows])
        if order is not None:
            unsorted = np.empty_like(out)
            unsorted[:, order] = out
            out = unsorted
        return out

    def derivative_coefficients(self, order: int) -> FloatArray:
        """Coefficients of d^order q / dτ^order, shape (S, D+1−order, n) (rad/s^order per s^k)."""
        degree = self.coefficients.shape[1] - 1
        if not 0 <= order <= degree:
            return np.zeros((self.n_segments, 1, self.n_joints))
        k = np.arange(order, degree + 1)
        factor = np.ones(k.size)
        for m in range(order):
            factor *= k - m
        return self.coefficients[:, order:] * factor[None, :, None]

    def extremes(self, order: int = 0) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Exact extrema of the ``order``-th derivative over [start, end], per joint.

        Returns (minimum, time of minimum, maximum, time of maximum), each shape (n,), in
        rad/s^order and s. Candidates are each segment's ends and the real roots of the next
        derivative inside it (Paul's requirement that "the extrema of all the joint trajectories
        must be within the physical and geometric limits", §3.2). Not vectorised; for planning
        and validation, not for the sampling path.
        """
        values = self.derivative_coefficients(order)
        lows = np.full(self.n_joints, np.inf)
        highs = np.full(self.n_joints, -np.inf)
        t_lows = np.zeros(self.n_joints)
        t_highs = np.zeros(self.n_joints)
        for j, length in enumerate(self.durations):
            # In u = s / t_j ∈ [0, 1] every term is O(its coefficient), so rounding noise in a
            # top coefficient (which would wreck the companion matrix) can be trimmed safely.
            scaled = values[j] * (float(length) ** np.arange(values.shape[1]))[:, None]
            for i in range(self.n_joints):
                slope = npoly.polyder(scaled[:, i]) if scaled.shape[0] > 1 else np.zeros(1)
                keep = np.flatnonzero(np.abs(slope) > _TRIM * max(np.abs(slope).max(), 1e-300))
                roots = npoly.polyroots(slope[: keep[-1] + 1]) if keep.size else np.zeros(0)
                candidates = [0.0, 1.0]
                for root in np.atleast_1d(np.asarray(roots, dtype=np.complex128)):
                    if abs(root.imag) <= _ROOT_IMAG_TOLERANCE:
                        candidates.append(min(max(float(root.real), 0.0), 1.0))
                u = np.array(candidates)
                s = u * float(length)
                v = npoly.polyval(u, scaled[:, i])
                low, high = int(np.argmin(v)), int(np.argmax(v))
                if v[low] < lows[i]:
                    lows[i], t_lows[i] = v[low], self.breaks[j] + s[low]
                if v[high] > highs[i]:
                    highs[i], t_highs[i] = v[high], self.breaks[j] + s[high]
        return lows, t_lows, highs, t_highs

    def peak_abs(self, order: int) -> tuple[FloatArray, FloatArray]:
        """max |d^order q / dτ^order| per joint and the time it occurs, each shape (n,)."""
        lows, t_lows, highs, t_highs = self.extremes(order)
        use_low = -lows > highs
        return np.where(use_low, -lows, highs), np.where(use_low, t_lows, t_highs)


def taylor_shift(coefficients: FloatArray, delta: float) -> FloatArray:
    """Coefficients of p(x + δ) given those of p(x) (ascending powers, shape (d+1, n)).

    b_j = Σ_{k ≥ j} C(k, j) δ^{k−j} a_k. Used to move the 4-3-4 last segment from the thesis's
    shifted time t̄ ∈ [−1, 0] (eq. 3.61) to t ∈ [0, 1] (t̄ = t − 1, so δ = −1).
    """
    d = coefficients.shape[0]
    matrix = np.array(
        [[math.comb(k, j) * delta ** (k - j) if k >= j else 0.0 for k in range(d)]
         for j in range(d)]
    )
    return matrix @ coefficients


@functools.cache
def _end_weights(terms: int) -> FloatArray:
    """Rows (1, k, k(k−1)) for k = 0..terms−1: h(1), h'(1), h''(1) as weights of the a_k."""
    k = np.arange(terms, dtype=np.float64)
    return readonly(np.stack([np.ones(terms), k, k * (k - 1.0)]))


def end_state(segment: FloatArray, duration: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """State at t = 1 of a normalised segment (shape (d+1, n)) lasting ``duration`` s.

    h(1) = Σ a_k; v = h'(1) / t_j = Σ k a_k / t_j; a = h''(1) / t_j² = Σ k(k−1) a_k / t_j²
    (eq. 3.34–3.35). Returns rad, rad/s, rad/s², each shape (n,).
    """
    q, v, a = _end_weights(segment.shape[0]) @ segment
    return q, v / duration, a / duration**2


def cubic_departure(
    theta0: FloatArray, theta1: FloatArray, v0: FloatArray, a0: FloatArray, duration: float
) -> FloatArray:
    """First-segment cubic from (θ0, v0, a0) to position θ1 in ``duration`` s (eq. 3.85–3.86).

    a_0 = θ0, a_1 = v0 t_1, a_2 = a0 t_1² / 2, a_3 = δ_1 − v0 t_1 − a0 t_1² / 2 with
    δ_1 = θ1 − θ0. Returns normalised coefficients, shape (4, n).
    """
    a1 = v0 * duration
    a2 = 0.5 * a0 * duration**2
    return np.stack([theta0, a1, a2, theta1 - theta0 - a1 - a2])


def cubic_approach(
    theta_start: FloatArray, theta_f: FloatArray, vf: FloatArray, af: FloatArray, duration: float
) -> FloatArray:
    """Last-segment cubic from position θ_start to (θ_f, v_f, a_f) in ``duration`` s (eq. 3.87).

    With δ_n = θ_f − θ_start: a_0 = θ_start, a_1 = 3δ_n − 2 v_f t_n + a_f t_n² / 2,
    a_2 = −3δ_n + 3 v_f t_n − a_f t_n², a_3 = δ_n − v_f t_n + a_f t_n² / 2.
    Returns normalised coefficients, shape (4, n).
    """
    delta = theta_f - theta_start
    vt = vf * duration
    at2 = af * duration**2
    return np.stack(
        [theta_start, 3.0 * delta - 2.0 * vt + 0.5 * at2, -3.0 * delta + 3.0 * vt - at2,
         delta - vt + 0.5 * at2]
    )


def quintic_between(
    start: tuple[FloatArray, FloatArray, FloatArray],
    end: tuple[FloatArray, FloatArray, FloatArray],
    duration: float,
) -> FloatArray:
    """Quintic from state ``start`` = (θ, v, a) to ``end`` in ``duration`` s (3-5-3 middle).

    a_0..a_2 come from the start state as in eq. 3.39–3.43; with P, V, A the end position,
    velocity × t and acceleration × t² left to make up, a_3 = 10P − 4V + A/2,
    a_4 = −15P + 7V − A, a_5 = 6P − 3V + A/2. Returns normalised coefficients, shape (6, n).
    """
    (q0, v0, acc0), (q1, v1, acc1) = start, end
    b1 = v0 * duration
    b2 = 0.5 * acc0 * duration**2
    p = q1 - (q0 + b1 + b2)
    v = v1 * duration - (b1 + 2.0 * b2)
    a = acc1 * duration**2 - 2.0 * b2
    return np.stack(
        [q0, b1, b2, 10.0 * p - 4.0 * v + 0.5 * a, -15.0 * p + 7.0 * v - a,
         6.0 * p - 3.0 * v + 0.5 * a]
    )
