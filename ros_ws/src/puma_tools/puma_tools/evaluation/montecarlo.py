"""Monte-Carlo robustness: every law's graded tests on N sampled arms, and their spread.

:func:`run_monte_carlo` samples N arms (:mod:`~puma_tools.evaluation.arms`), runs the tests of
the chosen criteria (:data:`CRITERION_TESTS`) of every law on each arm, and sums each law's
criterion up as the distribution of its figure over the arms, the same figure the nominal grade
is read from (the worst joint's peak |e|, the static |e| at the end of the move of the joint
that sets the grade, the worst joint's payload total after the load, the sweep's factor): its
median, 5 % and 95 % points, and the *failure rate*, the share of arms on which the criterion's
grade is worse than the nominal grade (or its case did not run). Design and computation do not
depend on the plant and are not sampled. Per arm, every law's Table 7.1 total and its rank among
the laws on that arm (:class:`LawPoints`): how often the nominal choice of law would still be
the choice.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from puma_tools.evaluation.arms import SampledArm, Spread, sample_arms
from puma_tools.evaluation.cache import CaseCache
from puma_tools.evaluation.campaign import payload_totals, run_cases
from puma_tools.evaluation.cases import Case, CaseError, Settings
from puma_tools.evaluation.engine import Engine
from puma_tools.evaluation.grading import (
    PAYLOAD_GRADED,
    POINTS,
    STATIC_BANDS_JOINT1,
    STATIC_BANDS_JOINTS23,
    STATIC_TEST,
    WEIGHTED,
    order_of_merit,
    payload_grade,
    robustness_grade,
    static_grade,
    transient_grade,
)
from puma_tools.evaluation.results import LawResult

CRITERION_TESTS: dict[str, tuple[str, ...]] = {
    "transient": ("standard",),
    "static": (STATIC_TEST,),
    "payload": ("standard", "payload"),
    "robustness": ("robustness",),
}
"""The sampled criteria and the tests each is graded from."""

CRITERIA = tuple(CRITERION_TESTS)


class MonteCarloError(ValueError):
    """A Monte-Carlo option with a bad value (arm count, seed, criteria); names it."""


def check_count(count: object) -> int:
    """``count`` as an arm count ≥ 1, or MonteCarloError naming it."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise MonteCarloError(f"the Monte-Carlo arm count must be a whole number >= 1, "
                              f"got {count!r}")
    return count


def check_seed(seed: object) -> int:
    """``seed`` as a whole number ≥ 0, or MonteCarloError naming it."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise MonteCarloError(f"the seed must be a whole number >= 0, got {seed!r}")
    return seed


def check_criteria(criteria: Sequence[str] | None) -> tuple[str, ...]:
    """The sampled criteria (default: all of :data:`CRITERIA`), in that order."""
    if criteria is None:
        return CRITERIA
    unknown = [c for c in criteria if c not in CRITERION_TESTS]
    if unknown or not criteria:
        raise MonteCarloError(f"unknown criterion {unknown[0] if unknown else ''!r}; the "
                              f"sampled criteria are {', '.join(CRITERIA)}")
    return tuple(c for c in CRITERIA if c in criteria)


def _static_figure(errors: Sequence[float]) -> float:
    """The static error of the joint that sets the grade, in joint 2-3 units: joint 1's |e|
    is mapped onto joints 2-3's bands (log-linearly between the band edges) so one number
    orders the arms as the grade does."""
    e1 = float(errors[0])
    lo1, hi1 = STATIC_BANDS_JOINT1
    lo, hi = STATIC_BANDS_JOINTS23
    mapped = (math.inf if not math.isfinite(e1) else 0.0 if e1 <= 0.0
              else lo * (e1 / lo1) ** (math.log(hi / lo) / math.log(hi1 / lo1)))
    return max(mapped, *(float(e) for e in errors[1:]))


def criterion_figure(criterion: str, tests: dict[str, dict[str, Any]]) -> tuple[float, int]:
    """One arm's figure and grade for ``criterion`` from its tests' results."""
    if criterion == "transient":
        peaks = tests["standard"]["peak_error_rad"]
        return max(float(p) for p in peaks), transient_grade(peaks)
    if criterion == "static":
        errors = tests[STATIC_TEST]["static_error_rad"]
        return _static_figure(errors), static_grade(errors)
    if criterion == "payload":
        totals = payload_totals(tests["standard"], tests["payload"])[PAYLOAD_GRADED]
        return max(totals), payload_grade(totals)
    factor = tests["robustness"]["factor"]
    value = math.inf if factor is None else float(factor)
    return value, robustness_grade(value)


def _failed(tests: dict[str, dict[str, Any]], criterion: str) -> bool:
    return any("error" in tests[t] or tests[t].get("faults") for t in CRITERION_TESTS[criterion])


@dataclass
class CriterionSpread:
    """One law's criterion over the arms: the nominal figure and grade, and every arm's."""

    criterion: str
    nominal_value: float | None
    nominal_grade: int | None
    values: list[float | None] = field(default_factory=list)
    grades: list[int | None] = field(default_factory=list)

    def _finite(self) -> list[float]:
        return [v for v in self.values if v is not None and math.isfinite(v)]

    def quantile(self, q: float) -> float | None:
        """The ``q`` quantile (0-1) of the finite figures, or None if there are none."""
        finite = self._finite()
        return float(np.quantile(finite, q)) if finite else None

    @property
    def failure_rate(self) -> float:
        """Share of arms whose grade is worse than the nominal one, or which did not run."""
        if not self.grades:
            return math.nan
        nominal = self.nominal_grade if self.nominal_grade is not None else 0
        failed = sum(1 for g in self.grades if g is None or g > nominal)
        return failed / len(self.grades)

    def as_dict(self) -> dict[str, Any]:
        """The JSON form (infinite figures, a factor no sweep bounded, as None)."""
        def finite(value: float | None) -> float | None:
            return value if value is not None and math.isfinite(value) else None

        return {"nominal_value": finite(self.nominal_value), "nominal_grade": self.nominal_grade,
                "median": self.quantile(0.5), "p5": self.quantile(0.05),
                "p95": self.quantile(0.95), "failure_rate": self.failure_rate,
                "values": [finite(v) for v in self.values], "grades": list(self.grades)}


@dataclass
class LawPoints:
    """One law's Table 7.1 total on every arm (its sampled grades, the others nominal), its
    rank among the campaign's laws on that arm (None: a case of the arm failed), and whether it
    is first there or tied for first (the same points, weighted points and transient figure as
    the first: the rank then falls to the name)."""

    nominal: int | None
    nominal_rank: int | None
    points: list[int | None] = field(default_factory=list)
    ranks: list[int | None] = field(default_factory=list)
    firsts: list[bool] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        """The JSON form, with the median, 5 % and 95 % points and the share of the arms on
        which it is first or tied for first."""
        finite = [p for p in self.points if p is not None]
        ranks = [r for r in self.ranks if r is not None]

        def quantile(q: float) -> float | None:
            return float(np.quantile(finite, q)) if finite else None

        return {"nominal": self.nominal, "nominal_rank": self.nominal_rank,
                "median": quantile(0.5), "p5": quantile(0.05), "p95": quantile(0.95),
                "median_rank": float(np.median(ranks)) if ranks else None,
                "first_share": (sum(self.firsts) / len(self.firsts) if self.firsts else None),
                "points": list(self.points), "ranks": list(self.ranks)}


def _arm_points(nominal: Sequence[LawResult], laws: dict[str, dict[str, CriterionSpread]],
                count: int) -> dict[str, LawPoints]:
    """Every law's points and rank per arm: the sampled criteria's grades on the arm, the
    others (design, computation, criteria not sampled) the nominal ones; ranked by points,
    then the weighted criteria's points, then the smaller transient figure."""
    out = {r.law: LawPoints(r.points, r.rank) for r in nominal}
    for i in range(count):
        keys: dict[str, tuple[float, ...]] = {}
        for r in nominal:
            if r.grades is None:
                continue
            grades = r.grades.as_dict()
            spreads = laws[r.law]
            if any(s.grades[i] is None for s in spreads.values()):
                continue
            grades.update({c: int(s.grades[i] or 0) for c, s in spreads.items()})
            points = {c: POINTS[c][g - 1] for c, g in grades.items()}
            transient = spreads["transient"].values[i] if "transient" in spreads else None
            keys[r.law] = (float(sum(points.values())),
                           float(sum(points[c] for c in WEIGHTED)),
                           -(transient if transient is not None
                             else max(r.figures["peak_error_rad"])))
        ranks = order_of_merit(keys)
        best = max(keys.values(), default=None)
        for law, entry in out.items():
            entry.points.append(int(keys[law][0]) if law in keys else None)
            entry.ranks.append(ranks.get(law))
            entry.firsts.append(law in keys and keys[law] == best)
    return out


@dataclass
class MonteCarlo:
    """A finished Monte-Carlo campaign: its arms and per law per criterion the spread."""

    seed: int
    spreads: tuple[Spread, ...]
    arms: list[SampledArm]
    criteria: tuple[str, ...]
    laws: dict[str, dict[str, CriterionSpread]]
    points: dict[str, LawPoints]
    cases: int
    computed: int
    wall_s: float

    def as_dict(self) -> dict[str, Any]:
        """The JSON form; ``laws`` depends only on the seed, the spreads and the code."""
        return {
            "arms": len(self.arms), "seed": self.seed, "criteria": list(self.criteria),
            "uncertainty": {s.parameter: s.as_dict() for s in self.spreads},
            "laws": {law: {c: spread.as_dict() for c, spread in criteria.items()}
                     for law, criteria in self.laws.items()},
            "points": {law: points.as_dict() for law, points in self.points.items()},
            "campaign": {"cases": self.cases, "computed": self.computed,
                         "cached": self.cases - self.computed, "wall_s": self.wall_s},
        }


def run_monte_carlo(
    nominal: Sequence[LawResult],
    settings: Settings,
    spreads: Sequence[Spread],
    count: int,
    seed: int,
    engine: Engine,
    criteria: Sequence[str] | None = None,
    cache_dir: str | None = None,
    progress: bool = False,
) -> MonteCarlo:
    """Run the ``criteria``'s tests of the ``nominal`` campaign's laws on ``count`` arms drawn
    from ``spreads`` with ``seed``, on ``engine``; each criterion's spread beside its nominal."""
    count, seed, chosen = check_count(count), check_seed(seed), check_criteria(criteria)
    if settings.graph or settings.model != "nominal":
        raise CaseError("--monte-carlo samples arms around the nominal model, offline: "
                        "not with --graph or --model")
    started = time.perf_counter()
    arms = sample_arms(spreads, count, seed)
    tests = sorted({t for c in chosen for t in CRITERION_TESTS[c]})
    cases = [Case(r.law, t, settings, arm) for arm in arms for r in nominal for t in tests]
    results, computed = run_cases(cases, CaseCache(cache_dir), engine, progress)
    laws: dict[str, dict[str, CriterionSpread]] = {}
    for r in nominal:
        laws[r.law] = {}
        for criterion in chosen:
            value, grade = (None, None)
            if r.grades is not None:
                value, grade = criterion_figure(criterion, r.tests)
            spread = CriterionSpread(criterion, value, grade)
            for arm in arms:
                mine = {t: results[Case(r.law, t, settings, arm)] for t in tests}
                if _failed(mine, criterion):
                    spread.values.append(None)
                    spread.grades.append(None)
                else:
                    v, g = criterion_figure(criterion, mine)
                    spread.values.append(v)
                    spread.grades.append(g)
            laws[r.law][criterion] = spread
    return MonteCarlo(seed, tuple(spreads), arms, chosen, laws, _arm_points(nominal, laws, count),
                      len(cases), computed, time.perf_counter() - started)


__all__ = ["CRITERIA", "CRITERION_TESTS", "CriterionSpread", "LawPoints", "MonteCarlo",
           "MonteCarloError",
           "check_count", "check_criteria", "check_seed", "criterion_figure", "run_monte_carlo"]
