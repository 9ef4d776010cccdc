"""The evaluation campaign: every law's cases, in parallel and resumable; grades, points, ranks.

:func:`run_campaign` builds the cases of every law (:func:`~puma_tools.evaluation.cases.
cases_of`), reads those already computed from the cache, runs the rest (on an
:class:`~puma_tools.evaluation.engine.Engine`: dask workers, local or on a cluster; the slowest
first, with a progress bar on stderr) and turns them into one
:class:`~puma_tools.evaluation.results.LawResult` per law. Transient grade ← the ``standard``
run's peak |e|; static ← the ``standard`` run's final |e| (the ``setpoint`` step's is kept
beside it, :data:`~puma_tools.evaluation.grading.STATIC_TEST`); payload ← the payload run's
error after the load is added, Σ_{t_k ≥ 3 s} |e_payload(k)| per joint (rad: the magnitude of the
thesis's printed "total error" of ch. 7; Σ|e|·h would be 200× smaller), with the error the load
adds, Σ_k |e_payload(k) − e_standard(k)|, beside it (:func:`payload_totals`); robustness ←
the sweep's factor (:mod:`~puma_tools.evaluation.robustness`); computation ← the law's
floating-point operations per sample (:mod:`~puma_tools.evaluation.operations`; the measured
median ``step`` cost, µs, is kept beside it); design ← the thesis's own
(:func:`~puma_tools.evaluation.thesis.design_grade`).

Points by Table 7.1; our order of merit is by points, then the weighted criteria's points, then
the smaller worst-joint peak error. Beside each law: the thesis's grades, points and rank (its
order over the laws evaluated), and every disagreement with its cause.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from puma_dsp.laws import law_info, law_names
from puma_tools.evaluation.cache import CaseCache
from puma_tools.evaluation.cases import Case, CaseError, Settings, cases_of
from puma_tools.evaluation.disagreements import disagreements
from puma_tools.evaluation.engine import Engine
from puma_tools.evaluation.grading import (
    PAYLOAD_GRADED,
    STATIC_TEST,
    Grades,
    computation_grade_from_ops,
    order_of_merit,
    payload_grade,
    robustness_grade,
    static_grade,
    transient_grade,
)
from puma_tools.evaluation.operations import operations_of
from puma_tools.evaluation.results import LawResult
from puma_tools.evaluation.thesis import (
    DesignGrade,
    ThesisRow,
    design_grade,
    thesis_ranks,
    thesis_rows,
)
from puma_upper.trajectory.scenarios import scenario

_COST_ORDER = {"robustness": 0, "payload": 1, "standard": 2, "mismatch": 3, "cost": 4,
               "setpoint": 5}
"""Submission order: the slowest cases first, so the last ones to finish are short."""


class CampaignError(ValueError):
    """A campaign option with a bad value (an unknown law, a bad job count); names it."""


@dataclass
class Campaign:
    """A finished campaign: its settings, one result per law, the thesis rows left out."""

    settings: Settings
    laws: list[LawResult]
    unevaluated_rows: list[ThesisRow]
    cases: int
    computed: int
    cached: int
    wall_s: float


def check_laws(laws: Sequence[str] | None) -> list[str]:
    """The laws to evaluate (default: every registered one); CampaignError names a bad one."""
    registered = law_names()
    if laws is None:
        return list(registered)
    chosen: list[str] = []
    for law in laws:
        if law not in registered:
            raise CampaignError(
                f"unknown control law {law!r}; the registered laws are {', '.join(registered)}"
            )
        if law not in chosen:
            chosen.append(law)
    if not chosen:
        raise CampaignError("no law to evaluate")
    return chosen


def check_jobs(jobs: object) -> int:
    """``jobs`` as a worker count ≥ 1, or CampaignError naming it."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise CampaignError(f"jobs must be a whole number >= 1, got {jobs!r}")
    return jobs


# -- running the cases -----------------------------------------------------------------------

Progress = Callable[[int, str], None]
"""Called with (cases done so far, name of the case just done)."""


def _progress_bar(total: int, initial: int) -> Any:
    try:
        from tqdm import tqdm  # noqa: PLC0415 - only for a campaign shown on a terminal
    except ImportError:  # pragma: no cover - pinned in requirements.txt
        return None
    return tqdm(total=total, initial=initial, unit="case", file=sys.stderr,
                desc="puma evaluate", dynamic_ncols=True)


def run_cases(
    cases: list[Case], cache: CaseCache, engine: Engine, progress: bool = False
) -> tuple[dict[Case, dict[str, Any]], int]:
    """Every case's result (cached or computed now on ``engine``) and how many were computed.

    Each result is stored in ``cache`` as it arrives, so an interrupted campaign resumes with
    the cases it had not finished, on this engine or any other.
    """
    results: dict[Case, dict[str, Any]] = {}
    todo = []
    for case in cases:
        stored = cache.get(case)
        if stored is None:
            todo.append(case)
        else:
            results[case] = stored
    todo.sort(key=lambda c: _COST_ORDER[c.test])
    bar = _progress_bar(len(cases), len(results)) if progress else None

    def done(case: Case, result: dict[str, Any]) -> None:
        cache.put(case, result)
        results[case] = result
        if bar is not None:
            bar.set_postfix_str(case.name, refresh=False)
            bar.update(1)

    try:
        engine.run(todo, done)
    finally:
        if bar is not None:
            bar.close()
    return results, len(todo)


# -- from results to grades ------------------------------------------------------------------

def payload_totals(standard: dict[str, Any], payload: dict[str, Any]) -> dict[str, list[float]]:
    """Both readings of the payload total (:data:`~puma_tools.evaluation.grading.
    PAYLOAD_READINGS`), per joint (rad), from the two runs' error traces (K, 3) sampled every
    ``h`` s from the run's start; the load comes at the ``payload`` scenario's time."""
    error = np.asarray(payload["error_trace_rad"], dtype=np.float64)
    added = error - np.asarray(standard["error_trace_rad"], dtype=np.float64)
    load = scenario("payload").payload
    assert load is not None  # the scenario's whole point
    first = math.ceil(load.time / float(payload["h"]) - 1e-9)  # the first sample with the load
    return {
        "after_load": [float(v) for v in np.sum(np.abs(error[first:]), axis=0)],
        "added": [float(v) for v in np.sum(np.abs(added), axis=0)],
    }


def _figures(law: str, tests: dict[str, dict[str, Any]]) -> dict[str, Any]:
    standard = tests["standard"]
    totals = payload_totals(standard, tests["payload"])
    robustness = tests["robustness"]
    figures: dict[str, Any] = {
        "peak_error_rad": standard["peak_error_rad"],
        "total_error_rad_s": standard["total_error_rad_s"],
        "static_error_rad": tests[STATIC_TEST]["static_error_rad"],
        "step_static_error_rad": tests["setpoint"]["static_error_rad"],
        "payload_total_rad": totals[PAYLOAD_GRADED],
        "payload_totals_rad": totals,
        "robustness_factor": robustness["factor"],
        "operations": operations_of(law),
        "step_us": tests["cost"]["step_us"],
    }
    if "mismatch" in tests:
        figures["mismatch_peak_error_rad"] = tests["mismatch"]["peak_error_rad"]
        figures["mismatch_static_error_rad"] = tests["mismatch"]["static_error_rad"]
    return figures


def _grades(design: DesignGrade, figures: dict[str, Any]) -> Grades:
    factor = figures["robustness_factor"]
    return Grades(
        design=design.grade,
        computation=computation_grade_from_ops(figures["operations"]),
        transient=transient_grade(figures["peak_error_rad"]),
        static=static_grade(figures["static_error_rad"]),
        payload=payload_grade(figures["payload_total_rad"]),
        robustness=robustness_grade(math.inf if factor is None else factor),
    )


def law_result(law: str, results: dict[str, dict[str, Any]]) -> LawResult:
    """One law's :class:`LawResult` from its cases' results (``{test: result}``)."""
    info = law_info(law)
    result = LawResult(law, info.title, info.section, results, design_grade(law),
                       thesis_rows().get(law))
    result.errors = [r["error"] for r in results.values() if "error" in r]
    if not result.errors:
        result.figures = _figures(law, results)
        result.grades = _grades(result.design, result.figures)
    return result


def _rank(results: list[LawResult]) -> None:
    graded = {
        r.law: (float(r.grades.points), float(r.grades.performance_points),
                -max(r.figures["peak_error_rad"]))
        for r in results if r.grades is not None
    }
    ours = order_of_merit(graded)
    theirs = thesis_ranks([r.law for r in results])
    for r in results:
        r.rank = ours.get(r.law)
        r.thesis_rank = theirs.get(r.law)


def run_campaign(
    laws: Sequence[str] | None = None,
    settings: Settings | None = None,
    jobs: int = 1,
    cache_dir: str | Path | None = None,
    progress: bool = False,
    engine: Engine | None = None,
) -> Campaign:
    """Evaluate ``laws`` (default: all registered) under ``settings`` (default: ideal sensors,
    offline); on ``engine`` (default: ``jobs`` local worker processes, see
    :class:`~puma_tools.evaluation.engine.Engine`); results cached in ``cache_dir`` (None: no
    cache)."""
    chosen = check_laws(laws)
    jobs = check_jobs(jobs)
    settings = settings if settings is not None else Settings()
    if not isinstance(settings, Settings):
        raise CaseError(f"settings must be a Settings, got {settings!r}")
    started = time.perf_counter()
    cases = [case for law in chosen for case in cases_of(law, settings)]
    if engine is None:
        with Engine(jobs) as own:
            results, computed = run_cases(cases, CaseCache(cache_dir), own, progress)
    else:
        results, computed = run_cases(cases, CaseCache(cache_dir), engine, progress)
    laws_out = []
    for law in chosen:
        mine = {c.test: results[c] for c in cases if c.law == law}
        laws_out.append(law_result(law, mine))
    _rank(laws_out)
    for r in laws_out:
        r.disagreements = disagreements(r, len(laws_out))
    rows = thesis_rows()
    missing = [row for name, row in rows.items() if name not in law_names()]
    return Campaign(settings, laws_out, missing, len(cases), computed, len(cases) - computed,
                    time.perf_counter() - started)


__all__ = ["Campaign", "CampaignError", "check_jobs", "check_laws", "law_result",
           "payload_totals", "run_campaign", "run_cases"]
