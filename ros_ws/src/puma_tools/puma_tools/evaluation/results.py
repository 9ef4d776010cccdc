"""One law's campaign result (:class:`LawResult`): its case results, figures, grades and ranks.

Filled in by :mod:`~puma_tools.evaluation.campaign`, read by
:mod:`~puma_tools.evaluation.disagreements` and :mod:`~puma_tools.evaluation.report`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from puma_tools.evaluation.grading import Grades
from puma_tools.evaluation.thesis import DesignGrade, ThesisRow


@dataclass
class LawResult:
    """One law's campaign: the raw case results, its figures, grades, points and ranks."""

    law: str
    title: str
    section: str
    tests: dict[str, dict[str, Any]]
    design: DesignGrade
    thesis: ThesisRow | None
    figures: dict[str, Any] = field(default_factory=dict)
    grades: Grades | None = None
    errors: list[str] = field(default_factory=list)
    rank: int | None = None
    thesis_rank: int | None = None
    disagreements: list[str] = field(default_factory=list)

    @property
    def points(self) -> int | None:
        """Table 7.1's total, or None when a test failed to run."""
        return None if self.grades is None else self.grades.points

    @property
    def case_s(self) -> float:
        """Wall s its cases took when computed (cached ones: when they were)."""
        return math.fsum(float(r.get("case_s", 0.0)) for r in self.tests.values())

    @property
    def plant_s(self) -> float:
        """Wall s of those spent integrating the plant (offline runs; NaN for graph runs)."""
        values = [float(r["plant_s"]) for r in self.tests.values()
                  if isinstance(r.get("plant_s"), int | float)]
        return math.fsum(values) if values else math.nan


__all__ = ["LawResult"]
