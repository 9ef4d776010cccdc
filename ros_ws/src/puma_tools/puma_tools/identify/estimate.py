"""Recursive identification of each joint's 2nd-order model (thesis §8.4.1) and its position
dependence.

Per joint, one :class:`~puma_dsp.identification.ArxEstimator` (na = nb = 2) is fed every
sample, ``update(y(k), u(k−1))``:

    y(k) = −a1 y(k−1) − a2 y(k−2) + b1 u(k−1) + b2 u(k−2) + c + e(k)
    G(z) = (b1 z + b2) / (z² + a1 z + a2)

with §8.4's forgetting factor (μ rising from 0.8 to 0.995 over the test) and P0 = 1000. The
forcing term c (MRLS, eq. 5.10-5.13; ``forcing=False``: the thesis's fit) lets a joint held
against gravity by constant volts keep its integrator at 1. Once μ ≥ ``settled_mu`` each
estimate θ(k) goes in the bin of the joint's own angle; the variation is the spread of the
bins' poles and zero and the ratio of their b1 + b2 (∝ 1/J). The zero −b2/b1 is
ill-conditioned: b1 is a tenth of b2 or less.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from puma_dsp.identification import (
    ArxEstimator,
    Forgetting,
    RlsSettings,
    SecondOrder,
    second_order,
)
from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.experiment import JointSamples
from puma_tools.identify.reference import LocalModel, linear_poles, local_model

FloatArray = npt.NDArray[np.float64]
PARAMETERS = ("a1", "a2", "b1", "b2", "c")
"""The model's parameters in θ order; c is the forcing term (0 when it is not estimated)."""
MIN_BIN_SAMPLES = 20
"""Bins with fewer samples (0.1 s at 5 ms) are left out of the position summary."""


@dataclass(frozen=True)
class EstimateSettings:
    """The estimator's settings (§8.4): P0, μ from ``mu_initial`` to ``mu_final`` over the
    test, the forcing term; the position summary takes the samples whose μ has reached
    ``settled_mu`` and puts them in ``bins`` (a count of equal-width bins over the joint's
    range of angles, or the edges between them, rad).

    ``settled_mu`` 0.96 is a memory 1/(1 − μ) of 25 samples, three bits of the experiment's
    PRBS; at μ = 0.8 the memory (5 samples) is shorter than one bit and the estimates wander."""

    p0: float = 1000.0
    mu_initial: float = 0.8
    mu_final: float = 0.995
    forcing: bool = True
    settled_mu: float = 0.96
    bins: int | tuple[float, ...] = 5

    def __post_init__(self) -> None:
        for name in ("p0", "mu_initial", "mu_final"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise IdentifyError(f"{name} is {value!r}; it must be a finite number > 0")
        if self.mu_initial > 1.0 or self.mu_final > 1.0:
            raise IdentifyError(
                f"forgetting factors {self.mu_initial!r} → {self.mu_final!r} must lie in (0, 1]"
            )
        if not (isinstance(self.settled_mu, int | float) and 0.0 <= self.settled_mu <= 1.0):
            raise IdentifyError(f"settled_mu is {self.settled_mu!r}; it must lie in [0, 1]")
        bins = self.bins
        if isinstance(bins, bool) or (isinstance(bins, int) and bins < 1):
            raise IdentifyError(f"bins is {bins!r}; it must be an integer >= 1 or a list of edges")
        if isinstance(bins, tuple) and list(bins) != sorted(set(bins)):
            raise IdentifyError(f"bin edges {bins!r} must be strictly increasing")


@dataclass(frozen=True)
class PositionBin:
    """The mean model of the samples whose angle lies in [low, high) (rad).

    ``position`` the mean angle (rad), ``configuration`` the mean of the three joints' angles,
    ``samples`` how many, ``theta`` the mean (a1, a2, b1, b2, c), ``model`` its poles and zero,
    ``local`` the plant's local linear model at ``configuration``.
    """

    low: float
    high: float
    position: float
    configuration: tuple[float, float, float]
    samples: int
    theta: tuple[float, float, float, float, float]
    model: SecondOrder
    local: LocalModel

    @property
    def holding_volts(self) -> float:
        """The volts that hold the joint still here by the model (V): at rest at y = position
        the model needs (b1 + b2)·u₀ = (1 + a1 + a2)·y − c (gravity's share, for joint 2)."""
        a1, a2, b1, b2, c = self.theta
        gain = b1 + b2
        return ((1.0 + a1 + a2) * self.position - c) / gain if gain else math.nan


@dataclass(frozen=True)
class Variation:
    """How the bins' models differ (``bins`` bins): spreads (max − min) of the poles' real
    parts and of the zero, and the largest over the smallest numerator sum b1 + b2."""

    bins: int
    p1_spread: float
    p2_spread: float
    zero_spread: float
    gain_ratio: float


@dataclass(frozen=True)
class JointEstimate:
    """One joint's identification: the samples, θ(k) after each sample, μ(k), ε(k), the bins.

    ``theta`` (n, 5) in :data:`PARAMETERS` order, NaN until the estimator starts (the first
    two samples); ``mu`` (n,) the forgetting factor the next update will use; ``error`` (n,)
    the a-priori prediction error (rad, NaN while filling).
    """

    samples: JointSamples
    settings: EstimateSettings
    theta: FloatArray
    mu: FloatArray
    error: FloatArray
    bins: tuple[PositionBin, ...]

    @property
    def joint(self) -> int:
        """The joint (1-3)."""
        return self.samples.joint

    @property
    def t(self) -> FloatArray:
        """Sample times (s)."""
        return self.samples.t

    @property
    def final(self) -> dict[str, float]:
        """The last estimate by name (a1, a2, b1, b2, c)."""
        return dict(zip(PARAMETERS, (float(v) for v in self.theta[-1]), strict=True))

    @property
    def model(self) -> SecondOrder:
        """Poles, zero and DC gain of the last estimate."""
        return second_order(self.theta[-1, :4].tolist())

    def models(self) -> list[SecondOrder]:
        """Poles, zero and gain of every θ(k) (NaN fields before the estimator starts)."""
        return [second_order(row[:4]) for row in self.theta.tolist()]

    def variation(self) -> Variation | None:
        """The spread of the bins' models; None with fewer than two bins."""
        if len(self.bins) < 2:
            return None
        p1 = [b.model.p1.real for b in self.bins]
        p2 = [b.model.p2.real for b in self.bins]
        zero = [b.model.zero for b in self.bins]
        gain = [b.theta[2] + b.theta[3] for b in self.bins]
        ratio = max(gain) / min(gain) if min(gain) > 0.0 else math.nan
        return Variation(len(self.bins), max(p1) - min(p1), max(p2) - min(p2),
                         max(zero) - min(zero), ratio)

    def linear_poles(self) -> tuple[complex, complex]:
        """The dominant ZOH poles of eq. 2.33's model of this joint (1 and the mechanical)."""
        return linear_poles(self.joint, self.samples.h)

    def local_model(self) -> LocalModel:
        """The plant's local linear model at the mean configuration of the samples."""
        return local_model(self.joint, self.samples.q.mean(axis=0), self.samples.h)


def _edges(y: FloatArray, bins: int | tuple[float, ...]) -> FloatArray:
    low, high = float(y.min()), float(y.max())
    if isinstance(bins, int):
        if high == low:
            return np.array([low, high + 1e-9])
        edges = np.linspace(low, high, bins + 1)
        edges[-1] = np.nextafter(high, math.inf)
        return edges
    inner = [e for e in bins if low < e <= high]
    return np.array([low, *inner, np.nextafter(high, math.inf)])


def position_bins(
    samples: JointSamples, theta: FloatArray, mu: FloatArray, settings: EstimateSettings
) -> tuple[PositionBin, ...]:
    """The mean model per bin of the joint's angle, once μ ≥ ``settled_mu`` (see the module)."""
    y, q, th = samples.y, samples.q, theta
    ready = np.all(np.isfinite(th), axis=1) & (mu >= settings.settled_mu)
    y, q, th = y[ready], q[ready], th[ready]
    if len(y) == 0:
        return ()
    edges = _edges(y, settings.bins)
    index = np.searchsorted(edges, y, side="right") - 1
    result = []
    for b in range(len(edges) - 1):
        inside = index == b
        count = int(inside.sum())
        if count < MIN_BIN_SAMPLES:
            continue
        mean = th[inside].mean(axis=0)
        where = q[inside].mean(axis=0)
        result.append(PositionBin(
            float(edges[b]), float(edges[b + 1]), float(y[inside].mean()),
            (float(where[0]), float(where[1]), float(where[2])), count,
            (float(mean[0]), float(mean[1]), float(mean[2]), float(mean[3]), float(mean[4])),
            second_order(mean[:4].tolist()), local_model(samples.joint, where, samples.h),
        ))
    return tuple(result)


def estimate_joint(
    samples: JointSamples, settings: EstimateSettings | None = None
) -> JointEstimate:
    """Run the §8.4 estimator over one joint's samples; see the module."""
    s = settings if settings is not None else EstimateSettings()
    n = len(samples.y)
    updates = max(n - 2, 1)  # the first two samples only fill the regressor
    estimator = ArxEstimator(
        2, 2, forcing=s.forcing,
        forgetting=Forgetting.reaching(s.mu_initial, s.mu_final, updates),
        settings=RlsSettings(p0=s.p0),
    )
    theta = np.full((n, len(PARAMETERS)), np.nan)
    mu = np.empty(n)
    error = np.empty(n)
    y, u = samples.y.tolist(), samples.u.tolist()
    width = 5 if s.forcing else 4
    previous = 0.0  # u(−1): the arm was at rest with 0 V before the record
    for k in range(n):
        error[k] = estimator.update(y[k], previous)
        previous = u[k]
        if k >= 2:
            theta[k, :width] = estimator.theta
            if width == 4:
                theta[k, 4] = 0.0
        mu[k] = estimator.rls.mu
    health = estimator.rls.health
    if health.diverged or health.refused:
        raise IdentifyError(
            f"joint {samples.joint}: the estimator {health.last_event} "
            f"({health.diverged} diverged, {health.refused} refused samples)"
        )
    return JointEstimate(samples, s, theta, mu, error, position_bins(samples, theta, mu, s))


def estimate(
    samples: Mapping[int, JointSamples],
    settings: EstimateSettings | None = None,
    bins: Mapping[int, Sequence[float]] | None = None,
) -> dict[int, JointEstimate]:
    """:func:`estimate_joint` for each joint; ``bins`` overrides the bin edges per joint (no
    edges: one bin, e.g. an experiment at one position, :meth:`Experiment.bin_edges`)."""
    base = settings if settings is not None else EstimateSettings()
    result = {}
    for joint, series in sorted(samples.items()):
        chosen = base
        if bins is not None and joint in bins:
            edges = tuple(bins[joint])
            chosen = replace(base, bins=edges if edges else 1)
        result[joint] = estimate_joint(series, chosen)
    return result


__all__ = [
    "MIN_BIN_SAMPLES", "PARAMETERS", "EstimateSettings", "JointEstimate", "PositionBin",
    "Variation", "estimate", "estimate_joint", "position_bins",
]
