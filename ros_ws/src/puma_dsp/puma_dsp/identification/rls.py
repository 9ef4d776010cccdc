"""Recursive least squares with forgetting and the safeguards adaptive control needs (§5.1.1).

The model is linear in its parameters, y(k) = θᵀ φ(k−1) + e(k) (eq. 5.4); each sample updates

    ε(k)  = y(k) − θᵀ(k−1) φ(k−1)                                  prediction error
    L(k)  = P(k−1) φ / (μ + φᵀ P(k−1) φ)                           gain
    θ(k)  = θ(k−1) + L(k) ε(k)                                      eq. 5.6
    P(k)  = [P(k−1) − P(k−1) φ φᵀ P(k−1) / (μ + φᵀ P(k−1) φ)] / μ    eq. 5.7

(eq. 5.6 as printed multiplies by P(k) φ; P(k) φ = P(k−1) φ / (μ + φᵀ P(k−1) φ) is the same
vector, written here in the form that needs no inverse.) μ is the forgetting factor; a
:class:`Forgetting` schedule gives one value per sample: constant, or the exponential schedule
μ(k) = ρ μ(k−1) + (1 − ρ) μ∞ (eq. 5.9 — its printed "+ 0.95" and "μ(0) = 0" are OCR/typo
readings of ρ = 0.95, μ∞ = 1; a μ of 0 would divide P by zero) and §8.4's 0.8 → 0.995.

Safeguards (each counted in :class:`RlsHealth`, none silent):

* **covariance bound** — with μ < 1 and no excitation P grows as μ⁻ᵏ ("wind-up"); when
  trace P exceeds ``trace_max`` P is scaled back to that trace;
* **lost excitation** — when φᵀPφ ≤ ``excitation_floor`` the sample carries no new information:
  θ and P are left as they were (no forgetting either), and after ``excitation_window`` such
  samples in a row :attr:`RlsHealth.excited` turns False until an informative sample arrives;
* **parameter constraints** — optional (lower, upper) bounds per parameter; an estimate
  outside is projected onto the box;
* **non-finite data or divergence** — a NaN/inf in φ or y is refused (state unchanged); an
  update that produces a non-finite θ or P is undone and P is reset to p0·I.

Pure Python floats: for the 4-7 parameters of the thesis's models this is several times faster
per sample than numpy on tiny arrays (the laws step it at 200 Hz inside the DSP loop).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from puma_dsp.laws.base import GainError, check_value


class Forgetting:
    """A forgetting-factor schedule: μ(k) = ρ μ(k−1) + (1 − ρ) μ∞ from μ(0) = ``initial``.

    ``rate`` ρ = 1 (or ``initial == final``) keeps μ constant. Every μ lies in (0, 1].

    Parameters
    ----------
    initial : float
        μ(0), in (0, 1].
    final : float
        μ∞, the value the schedule tends to, in (0, 1].
    rate : float
        ρ in [0, 1]: the fraction of the distance to μ∞ kept each sample.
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

        §8.4: ``exponential(0.8, 0.995, n)`` rises from 0.8 to within 1/e of the gap to 0.995
        after n samples.
        """
        n = check_value("forgetting time constant", samples, "samples", positive=True)
        return cls(initial, final, math.exp(-1.0 / n))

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
        Samples refused for a non-finite φ or y.
    diverged : int
        Updates undone because they gave a non-finite θ or P (P reset to p0·I).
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
        Initial covariance P(0) = p0·I (the thesis: 1000), > 0.
    trace_max : float or None
        Bound on trace P (wind-up guard); None = n·p0·10 (ten times the start).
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
            lower, upper = pair
            if math.isnan(lower) or math.isnan(upper) or lower > upper:
                raise GainError(f"rls bounds of parameter {i} are {pair!r}; need lower <= upper")


class Rls:
    """Recursive least-squares estimator of θ in y(k) = θᵀ φ(k−1) + e(k) (eq. 5.4-5.7).

    Parameters
    ----------
    theta0 : sequence of float
        The initial estimate θ(0); its length n is the number of parameters (≥ 1).
    forgetting : Forgetting
        The μ schedule (a fresh object per estimator: it holds the schedule's state).
    settings : RlsSettings
        P0, the covariance bound, the excitation test and the parameter bounds.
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
        theta = [float(v) for v in theta0]
        if not theta or not all(math.isfinite(v) for v in theta):
            raise GainError(f"rls initial estimate {list(theta0)!r} must be finite and non-empty")
        if s.bounds is not None and len(s.bounds) != len(theta):
            raise GainError(
                f"rls has {len(theta)} parameters but {len(s.bounds)} bounds were given"
            )
        self._n = len(theta)
        self._theta0 = tuple(theta)
        self._p0 = s.p0
        self._trace_max = s.trace_max if s.trace_max is not None else 10.0 * self._n * s.p0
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
        NaN with the state unchanged; a diverging update is undone (see the module notes).
        """
        n = self._n
        health = self.health
        if len(phi) != n:
            health.refused += 1
            health.last_event = f"regressor has {len(phi)} entries, the model {n}"
            return math.nan
        if not (math.isfinite(y) and all(math.isfinite(f) for f in phi)):
            health.refused += 1
            health.last_event = f"non-finite sample refused (y = {y!r})"
            return math.nan
        p, theta = self._p, self._theta
        p_phi = [sum(p[i][j] * phi[j] for j in range(n)) for i in range(n)]
        information = sum(phi[i] * p_phi[i] for i in range(n))
        error = y - sum(theta[i] * phi[i] for i in range(n))
        if not information > self._floor:
            health.unexcited += 1
            health._quiet_run += 1
            if health._quiet_run >= self._window and health.excited:
                health.excited = False
                health.last_event = f"excitation lost for {health._quiet_run} samples"
            return error
        mu = self._forgetting.advance()
        denominator = mu + information
        gain = [v / denominator for v in p_phi]
        new_theta = [theta[i] + gain[i] * error for i in range(n)]
        inv_mu = 1.0 / mu
        new_p = [
            [(p[i][j] - gain[i] * p_phi[j]) * inv_mu for j in range(n)] for i in range(n)
        ]
        if not all(math.isfinite(v) for v in new_theta) or not all(
            math.isfinite(v) for row in new_p for v in row
        ):
            health.diverged += 1
            health.last_event = "update diverged; estimate kept, covariance reset to p0·I"
            self._p = self._identity(self._p0)
            return error
        self._theta = self._project(new_theta)
        self._p = self._bound(new_p)
        health.updates += 1
        health._quiet_run = 0
        health.excited = True
        return error

    def _project(self, theta: list[float]) -> list[float]:
        if self._bounds is None:
            return theta
        projected = [min(max(v, lo), hi) for v, (lo, hi) in zip(theta, self._bounds, strict=True)]
        if projected != theta:
            self.health.constrained += 1
            self.health.last_event = "estimate projected onto the parameter bounds"
        return projected

    def _bound(self, p: list[list[float]]) -> list[list[float]]:
        trace = sum(p[i][i] for i in range(self._n))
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
