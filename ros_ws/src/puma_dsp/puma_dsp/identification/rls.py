"""Recursive least squares with forgetting and the safeguards adaptive control needs (§5.1.1).

The model is linear in its parameters, y(k) = θᵀ φ(k−1) + e(k) (eq. 5.4); each sample updates

    ε(k)  = y(k) − θᵀ(k−1) φ(k−1)                                  prediction error
    L(k)  = P(k−1) φ / (μ + φᵀ P(k−1) φ)                           gain
    θ(k)  = θ(k−1) + L(k) ε(k)                                      eq. 5.6
    P(k)  = [P(k−1) − P(k−1) φ φᵀ P(k−1) / (μ + φᵀ P(k−1) φ)] / μ    eq. 5.7

(eq. 5.6 as printed multiplies by P(k) φ; P(k) φ = P(k−1) φ / (μ + φᵀ P(k−1) φ) is the same
vector, written here in the form that needs no inverse.) The rank-one term of eq. 5.7 is
formed as w wᵀ with w = P(k−1) φ / √(μ + φᵀPφ): a product w_i w_j is the same float either
way round, so P stays exactly symmetric over any number of samples (the textbook form
L (Pφ)ᵀ drifts from symmetry by rounding, and with μ < 1 the drift is amplified). μ is the
forgetting factor (:class:`Forgetting`); :class:`Rls` lists the safeguards.

Pure Python floats, not numpy arrays: the laws step it at 200 Hz inside the DSP loop, on the
4-7 parameters of the thesis's models, where numpy's per-call overhead dominates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from numbers import Real
from operator import mul

from puma_dsp.gains import GainError, check_value


class Forgetting:
    """A forgetting-factor schedule: μ(k) = ρ μ(k−1) + (1 − ρ) μ∞ from μ(0) = ``initial``.

    ``rate`` ρ = 1 (or ``initial == final``) keeps μ constant. Every μ lies in (0, 1]. The
    schedule moves on only on samples that update the estimate (see :meth:`Rls.update`).

    Parameters
    ----------
    initial : float
        μ(0), in (0, 1].
    final : float
        μ∞, the value the schedule tends to, in (0, 1].
    rate : float
        ρ in [0, 1]: the fraction of the distance to μ∞ kept each sample.

    Examples
    --------
    Eq. 5.9 (as read, see the notes): ``Forgetting(0.95, 1.0, 0.95)``. §8.4 over a 10 s
    record at 200 Hz: ``Forgetting.reaching(0.8, 0.995, 2000)``.

    Notes
    -----
    A schedule gives one value per sample: constant, or the exponential schedule
    μ(k) = ρ μ(k−1) + (1 − ρ) μ∞. Eq. 5.9 prints
    "μ(t) = 0.95 μ(t−1) + 0.95 with μ(0) equal to zero": that recursion exceeds 1 as soon as
    μ > 1/19, and μ(0) = 0 would divide P by zero on the first sample, so it is read as ρ = 0.95,
    μ∞ = 1 (the Ljung-Söderström schedule of the thesis's ref. [29]) from a non-zero start,
    ``Forgetting(0.95, 1.0, 0.95)``. §8.4's "0.8, increasing exponentially to 0.995 at the end of
    the test" is :meth:`Forgetting.reaching`.
    """

    __slots__ = ("_final", "_initial", "_mu", "_rate")

    def __init__(self, initial: float, final: float | None = None, rate: float = 1.0) -> None:
        self._initial = _factor("forgetting factor initial", initial)
        self._final = _factor("forgetting factor final", initial if final is None else final)
        rho = check_value("forgetting rate", rate, "", positive=False)
        if rho > 1.0:
            raise GainError(f"forgetting rate is {rho!r}; it must lie in [0, 1]")
        self._rate = rho
        self._mu = self._initial

    @classmethod
    def constant(cls, mu: float) -> Forgetting:
        """μ(k) = ``mu`` for every k."""
        return cls(mu)

    @classmethod
    def exponential(cls, initial: float, final: float, samples: float) -> Forgetting:
        """From ``initial`` towards ``final`` with time constant ``samples`` (ρ = e^(−1/samples)).

        After n samples the gap to ``final`` is e⁻¹ of the initial gap: ``exponential(0.8,
        0.995, n)`` is at 0.995 − 0.195/e ≈ 0.923 after n samples.
        """
        n = check_value("forgetting time constant", samples, "samples", positive=True)
        return cls(initial, final, math.exp(-1.0 / n))

    @classmethod
    def reaching(
        cls, initial: float, final: float, samples: int, remaining: float = 0.01
    ) -> Forgetting:
        """From ``initial`` to near ``final`` at the end of a test of ``samples`` updates.

        ρ = ``remaining``^(1/samples), so μ(samples) = final − remaining·(final − initial): the
        §8.4 schedule "0.8, increasing exponentially to 0.995 at the end of the test" over
        2000 samples (10 s at 200 Hz) is ``reaching(0.8, 0.995, 2000)``, ρ ≈ 0.99770, ending at
        0.995 − 0.01·0.195 = 0.99305 (and tending to 0.995 after).

        Parameters
        ----------
        initial, final : float
            μ(0) and μ∞, in (0, 1].
        samples : int
            The test's length in updates, ≥ 1.
        remaining : float
            The fraction of the gap left at the end, in (0, 1).
        """
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise GainError(f"forgetting test length is {samples!r}; it must be an integer >= 1")
        left = check_value("forgetting remaining fraction", remaining, "", positive=True)
        if left >= 1.0:
            raise GainError(f"forgetting remaining fraction is {left!r}; it must lie in (0, 1)")
        return cls(initial, final, left ** (1.0 / samples))

    @property
    def mu(self) -> float:
        """The forgetting factor of the next update."""
        return self._mu

    def advance(self) -> float:
        """Return μ for this sample and move the schedule on by one sample."""
        mu = self._mu
        self._mu = self._rate * mu + (1.0 - self._rate) * self._final
        return mu

    def reset(self) -> None:
        """Back to μ(0)."""
        self._mu = self._initial

    def __repr__(self) -> str:
        return f"Forgetting({self._initial!r}, {self._final!r}, rate={self._rate!r})"


def _factor(label: str, value: object) -> float:
    mu = check_value(label, value, "", positive=True)
    if mu > 1.0:
        raise GainError(f"{label} is {mu!r}; it must lie in (0, 1]")
    return mu


@dataclass
class RlsHealth:
    """What the safeguards did, cumulative since the estimator was built or reset.

    Attributes
    ----------
    updates : int
        Samples that changed the estimate.
    bounded : int
        Samples on which trace P exceeded the bound and P was scaled back (wind-up).
    unexcited : int
        Samples skipped because φᵀPφ was at or below the excitation floor.
    excited : bool
        False after ``excitation_window`` unexcited samples in a row, until the next update.
    constrained : int
        Samples on which the estimate was projected onto the parameter bounds.
    refused : int
        Samples refused for a non-finite φ or y (or a regressor of the wrong length).
    diverged : int
        Updates undone because they overflowed or gave a non-finite θ or P, or lost P's
        positive diagonal (P reset to p0·I).
    last_event : str
        One sentence on the latest safeguard action ("" if none yet).
    """

    updates: int = 0
    bounded: int = 0
    unexcited: int = 0
    excited: bool = True
    constrained: int = 0
    refused: int = 0
    diverged: int = 0
    last_event: str = ""
    _quiet_run: int = field(default=0, repr=False)

    def counts(self) -> dict[str, int]:
        """The counters as a dict (for diagnostics)."""
        return {
            "updates": self.updates, "bounded": self.bounded, "unexcited": self.unexcited,
            "constrained": self.constrained, "refused": self.refused,
            "diverged": self.diverged,
        }


@dataclass(frozen=True)
class RlsSettings:
    """Tuning of an :class:`Rls` estimator.

    Attributes
    ----------
    p0 : float
        Initial covariance P(0) = p0·I (the thesis: 1000 in §8.4, 10 000 in §5.1.5), > 0.
    trace_max : float or None
        Bound on trace P (wind-up guard), at least the initial trace n·p0; None = 10·n·p0.
    excitation_floor : float
        φᵀPφ at or below this skips the sample (lost excitation), ≥ 0.
    excitation_window : int
        Unexcited samples in a row before :attr:`RlsHealth.excited` turns False, ≥ 1.
    bounds : tuple of (lower, upper) or None
        Per-parameter box the estimate is projected onto; None = unconstrained. Use ±inf for
        a free side.
    """

    p0: float = 1000.0
    trace_max: float | None = None
    excitation_floor: float = 1e-12
    excitation_window: int = 200
    bounds: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        check_value("rls initial covariance p0", self.p0, "", positive=True)
        if self.trace_max is not None:
            check_value("rls covariance bound trace_max", self.trace_max, "", positive=True)
        check_value("rls excitation floor", self.excitation_floor, "", positive=False)
        window = self.excitation_window
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise GainError(f"rls excitation window is {window!r}; it must be an integer >= 1")
        for i, pair in enumerate(self.bounds or ()):
            if not (
                isinstance(pair, tuple) and len(pair) == 2
                and all(isinstance(v, Real) and not isinstance(v, bool) for v in pair)
            ):
                raise GainError(
                    f"rls bounds of parameter {i} are {pair!r}; need a (lower, upper) pair"
                )
            lower, upper = pair
            if math.isnan(lower) or math.isnan(upper) or lower > upper:
                raise GainError(f"rls bounds of parameter {i} are {pair!r}; need lower <= upper")


class Rls:
    """Recursive least-squares estimator of θ in y(k) = θᵀ φ(k−1) + e(k) (eq. 5.4-5.7).

    Parameters
    ----------
    theta0 : sequence of float
        The initial estimate θ(0); its length n is the number of parameters (≥ 1). It must lie
        inside ``settings.bounds`` if those are given.
    forgetting : Forgetting
        The μ schedule (a fresh object per estimator: it holds the schedule's state).
    settings : RlsSettings
        P0, the covariance bound, the excitation test and the parameter bounds.

    Notes
    -----
    With P(0) = p0·I and μ = 1 the estimate after N samples is the regularised least-squares
    solution θ = (ΦᵀΦ + I/p0)⁻¹ (ΦᵀY + θ(0)/p0): the prior biases it towards θ(0) by
    O(1/(p0·λmin(ΦᵀΦ))), which is why p0 is made large (1000-10 000 in the thesis).

    Safeguards (each counted in :class:`RlsHealth`, none silent):

    * **covariance bound** — with μ < 1 and a regressor that excites only some directions of the
      parameter space (a joint at rest: φ constant), P grows as μ⁻ᵏ in the others ("wind-up");
      when trace P exceeds ``trace_max`` P is scaled back to that trace;
    * **lost excitation** — when φᵀPφ ≤ ``excitation_floor`` the sample carries no new information:
      θ and P are left as they were (no forgetting either), and after ``excitation_window`` such
      samples in a row :attr:`RlsHealth.excited` turns False until an informative sample arrives;
    * **parameter constraints** — optional (lower, upper) bounds per parameter; an estimate
      outside is projected onto the box;
    * **non-finite data or divergence** — a NaN/inf in φ or y is refused (state unchanged); an
      update that overflows (φᵀPφ or ε not finite), produces a non-finite θ or P, or a P with a
      non-positive diagonal (lost positive definiteness, from rounding) is undone: θ is kept and
      P is reset to p0·I.
    """

    __slots__ = ("_bounds", "_floor", "_forgetting", "_n", "_p", "_p0", "_theta", "_theta0",
                 "_trace_max", "_window", "health")

    def __init__(
        self,
        theta0: Sequence[float],
        forgetting: Forgetting | None = None,
        settings: RlsSettings | None = None,
    ) -> None:
        s = settings if settings is not None else RlsSettings()
        try:
            theta = [float(v) for v in theta0]
        except (TypeError, ValueError):
            raise GainError(f"rls initial estimate {theta0!r} must be a sequence of numbers") \
                from None
        if not theta or not all(math.isfinite(v) for v in theta):
            raise GainError(f"rls initial estimate {list(theta0)!r} must be finite and non-empty")
        n = len(theta)
        if s.bounds is not None:
            if len(s.bounds) != n:
                raise GainError(f"rls has {n} parameters but {len(s.bounds)} bounds were given")
            for i, (v, (lo, hi)) in enumerate(zip(theta, s.bounds, strict=True)):
                if not lo <= v <= hi:
                    raise GainError(
                        f"rls initial estimate of parameter {i} is {v!r}, outside its bounds "
                        f"({lo!r}, {hi!r})"
                    )
        trace_max = s.trace_max if s.trace_max is not None else 10.0 * n * s.p0
        if trace_max < n * s.p0:
            raise GainError(
                f"rls covariance bound trace_max is {trace_max!r}; it must be at least the "
                f"initial trace n·p0 = {n * s.p0!r}"
            )
        self._n = n
        self._theta0 = tuple(theta)
        self._p0 = s.p0
        self._trace_max = trace_max
        self._floor = s.excitation_floor
        self._window = s.excitation_window
        self._bounds = s.bounds
        self._forgetting = forgetting if forgetting is not None else Forgetting.constant(1.0)
        self._theta = theta
        self._p = self._identity(s.p0)
        self.health = RlsHealth()

    def _identity(self, scale: float) -> list[list[float]]:
        n = self._n
        return [[scale if i == j else 0.0 for j in range(n)] for i in range(n)]

    # -- state ----------------------------------------------------------------------------
    @property
    def theta(self) -> tuple[float, ...]:
        """The current estimate θ(k)."""
        return tuple(self._theta)

    @property
    def covariance(self) -> tuple[tuple[float, ...], ...]:
        """The current P(k), n × n."""
        return tuple(tuple(row) for row in self._p)

    @property
    def trace(self) -> float:
        """trace P(k)."""
        return sum(self._p[i][i] for i in range(self._n))

    @property
    def mu(self) -> float:
        """The forgetting factor the next update will use."""
        return self._forgetting.mu

    def reset(self) -> None:
        """Back to θ(0), P = p0·I, μ(0) and fresh health counters."""
        self._theta = list(self._theta0)
        self._p = self._identity(self._p0)
        self._forgetting.reset()
        self.health = RlsHealth()

    def predict(self, phi: Sequence[float]) -> float:
        """θᵀ φ: the model's prediction of y for regressor φ."""
        return sum(t * f for t, f in zip(self._theta, phi, strict=True))

    # -- one sample -----------------------------------------------------------------------
    def update(self, phi: Sequence[float], y: float) -> float:
        """Take one sample (φ(k−1), y(k)); return the prediction error ε(k).

        Never raises for bad numbers (it runs in the 200 Hz loop): a non-finite φ or y returns
        NaN with the state unchanged; a diverging update is undone (see :class:`Rls`). An
        unexcited sample returns its (finite) ε with θ, P and μ unchanged.
        """
        n = self._n
        health = self.health
        if len(phi) != n:
            health.refused += 1
            health.last_event = f"regressor has {len(phi)} entries, the model {n}"
            return math.nan
        if not (math.isfinite(y) and all(map(math.isfinite, phi))):
            health.refused += 1
            health.last_event = f"non-finite sample refused (y = {y!r})"
            return math.nan
        p, theta = self._p, self._theta
        p_phi: list[float] = [sum(map(mul, row, phi)) for row in p]
        information: float = sum(map(mul, phi, p_phi))
        error: float = y - sum(map(mul, theta, phi))
        if not (math.isfinite(information) and math.isfinite(error)):
            return self._diverged("the sample overflowed (φᵀPφ or ε not finite)", error)
        if not information > self._floor:
            health.unexcited += 1
            health._quiet_run += 1
            if health._quiet_run >= self._window and health.excited:
                health.excited = False
                health.last_event = f"excitation lost for {health._quiet_run} samples"
            return error
        mu = self._forgetting.advance()
        denominator = mu + information
        step = error / denominator
        new_theta = [t + v * step for t, v in zip(theta, p_phi, strict=True)]
        root = 1.0 / math.sqrt(denominator)
        w = [v * root for v in p_phi]
        inv_mu = 1.0 / mu
        new_p = [[(x - wi * wj) * inv_mu for x, wj in zip(row, w, strict=True)]
                 for row, wi in zip(p, w, strict=True)]
        diagonal = [new_p[i][i] for i in range(n)]
        if not (
            math.isfinite(sum(new_theta)) and math.isfinite(sum(map(sum, new_p)))
            and min(diagonal) > 0.0
        ):
            return self._diverged("the update gave a non-finite or indefinite covariance", error)
        self._theta = self._project(new_theta)
        self._p = self._bound(new_p, sum(diagonal))
        health.updates += 1
        health._quiet_run = 0
        health.excited = True
        return error

    def _diverged(self, why: str, error: float) -> float:
        self.health.diverged += 1
        self.health.last_event = f"{why}; estimate kept, covariance reset to p0·I"
        self._p = self._identity(self._p0)
        return error

    def _project(self, theta: list[float]) -> list[float]:
        if self._bounds is None:
            return theta
        projected = [min(max(v, lo), hi) for v, (lo, hi) in zip(theta, self._bounds, strict=True)]
        if projected != theta:
            self.health.constrained += 1
            self.health.last_event = "estimate projected onto the parameter bounds"
        return projected

    def _bound(self, p: list[list[float]], trace: float) -> list[list[float]]:
        if trace <= self._trace_max:
            return p
        scale = self._trace_max / trace
        self.health.bounded += 1
        self.health.last_event = (
            f"covariance trace {trace:.3g} above the bound {self._trace_max:.3g}; scaled back"
        )
        return [[v * scale for v in row] for row in p]

    def __repr__(self) -> str:
        return f"Rls(n={self._n}, theta={self.theta!r}, mu={self.mu!r}, trace={self.trace:.4g})"


__all__ = ["Forgetting", "Rls", "RlsHealth", "RlsSettings"]
