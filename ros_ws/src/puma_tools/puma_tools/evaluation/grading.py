"""The thesis's grading (Gibbs 1991, §7.1): Table 7.1's grades and points key, totals, ranks.

Six criteria, each graded 1 (best) … 3 (payload: … 4), each grade worth Table 7.1's points
(:data:`POINTS`); the weighted criteria (transient, static, payload) carry the most. The bands
are :data:`TRANSIENT_BANDS`, :data:`STATIC_BANDS_JOINT1`, :data:`STATIC_BANDS_JOINTS23`,
:data:`PAYLOAD_BANDS` (the thesis's) and :data:`COMPUTATION_BANDS_OPS`, :data:`ROBUSTNESS_BANDS`
(ours: the thesis judged those two without figures; design is its own judgement,
:mod:`puma_tools.evaluation.thesis`).

**The worst joint** sets the grade, for every criterion: the thesis's printed figures decide it
(Lead's payload totals 0.347 / 3.35 / 0.189 rad are grade 3 by the worst joint, 4 by the sum;
all 17 printed rows agree with the worst joint). A value equal to a threshold takes the better
grade (bands are closed above): the thesis grades the adaptive PID and Pred2, worst joint 0.35,
as 1 although it prints "error < 0.35".
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass

CRITERIA = ("design", "computation", "transient", "static", "payload", "robustness")
"""Table 7.2's columns, in its order."""

WEIGHTED = ("transient", "static", "payload")
"""The weighted indices of Table 7.1 (marked *): the performance criteria."""

POINTS: Mapping[str, tuple[int, ...]] = {
    "design": (1, 3, 5),
    "computation": (1, 3, 5),
    "transient": (7, 4, 1),
    "static": (7, 4, 1),
    "payload": (7, 4, 1, 0),
    "robustness": (5, 3, 1),
}
"""Table 7.1, the points key: criterion → points of grade 1, 2, 3 (, 4)."""

TRANSIENT_BANDS = (1e-2, 1e-1)
"""rad: the worst joint's peak |e| ≤ 1e-2 → grade 1, ≤ 1e-1 → 2, more → 3."""
STATIC_TEST = "standard"
"""The run whose final |e| is graded as static: the standard move, read at the end of its
final hold. The thesis reads its static errors at the end of the trajectory (§6.2.3: computed
torque's 4.9e-5 / 1.5e-4 / 1.2e-5 rad, a law that feeds forward the trajectory and has no
feedback to follow a step with); the ``setpoint`` step's final |e| is reported beside it."""
STATIC_BANDS_JOINT1 = (1e-9, 1e-5)
"""rad: joint 1's static |e| (no gravity acts on it) ≤ 1e-9 → 1, ≤ 1e-5 → 2, more → 3."""
STATIC_BANDS_JOINTS23 = (1e-5, 1e-3)
"""rad: joints 2 and 3's static |e| ≤ 1e-5 → 1, ≤ 1e-3 → 2, more → 3."""
PAYLOAD_BANDS = (0.35, 1.75, 3.5)
"""rad: the worst joint's payload total (:data:`PAYLOAD_GRADED`), summed over the samples (the
thesis's "total error"), ≤ 0.35 → 1, ≤ 1.75 → 2, ≤ 3.5 → 3."""

PAYLOAD_READINGS = ("after_load", "added")
"""The two readings of §7.2's payload total, per joint, Σ_k over the samples (rad): ``after_load``
Σ_{t_k ≥ t_load} |e_payload(k)|, the payload run's error from the moment the load is added;
``added`` Σ_k |e_payload(k) − e_standard(k)|, the error the load adds to the standard run."""
PAYLOAD_GRADED = "after_load"
"""The reading graded. §7.2: "The graphs show the error after the payload is increased … The
total error introduced by varying the payload, is calculated by adding the error at each
sampling interval": the error plotted is the payload run's own after the increase, and the
printed totals rank as that reading does (see the report's payload section for both readings'
rank correlation with them)."""

COMPUTATION_BANDS_OPS = (100, 1000)
"""Floating-point operations per sample of one joint's law (ours; the counts are
:mod:`puma_tools.evaluation.operations`): ≤ 100 → grade 3 (low), ≤ 1000 → 2 (medium), more → 1
(high).

Table 7.1 names the grades low, medium and high without figures; §7.2's reasons put a fixed
difference equation at low (PD, PID, the compensators, optimal, fixed Monoreg and output
feedback) and a parameter estimator, a per-sample design or the inverse dynamics at medium,
and grade no law high. Counted, every law without an estimator or inverse model needs 4-46
operations and every law with one 216-665, so any low edge in that gap grades alike; 100 lies
in it. The medium edge lies above the thesis's heaviest law, computed torque with adaptive PD
(665, graded medium): 1000 operations at the µPD77230's 5-6 cycles of 150 ns per floating add
or multiply (§8.3) take about 0.8 ms, the time §8.1.1 quotes for computed torque on one
µPD77230 (0.45-0.74 ms); a law heavier than that is high."""

ROBUSTNESS_BANDS = (5.0, 2.0)
"""Ours: the sweep's factor s (every tuning parameter × s and ÷ s still stable and within 10×
the nominal errors) ≥ 5 → grade 1 (very robust), ≥ 2 → 2 (ok), less → 3 (poor)."""


class GradingError(ValueError):
    """A grade or figure that the points key cannot take; the message names it."""


def band_grade(value: float, bands: Sequence[float]) -> int:
    """1 + the number of ``bands`` (ascending) that ``value`` exceeds; non-finite: the worst."""
    if not math.isfinite(value):
        return len(bands) + 1
    return 1 + sum(value > edge for edge in bands)


def _worst(values: Iterable[float]) -> float:
    figures = [abs(v) for v in values]
    if not figures:
        raise GradingError("no joint figures to grade")
    return math.inf if any(not math.isfinite(v) for v in figures) else max(figures)


def transient_grade(peaks: Sequence[float]) -> int:
    """Grade of the per-joint peak errors (rad): the worst joint's, :data:`TRANSIENT_BANDS`."""
    return band_grade(_worst(peaks), TRANSIENT_BANDS)


def static_grade(errors: Sequence[float]) -> int:
    """Grade of the per-joint static errors (rad, joints 1, 2, 3): the worse of joint 1 on
    :data:`STATIC_BANDS_JOINT1` and joints 2-3 on :data:`STATIC_BANDS_JOINTS23`."""
    if len(errors) != 3:
        raise GradingError(f"static errors must be 3 values (joints 1-3), got {len(errors)}")
    return max(
        band_grade(_worst(errors[:1]), STATIC_BANDS_JOINT1),
        band_grade(_worst(errors[1:]), STATIC_BANDS_JOINTS23),
    )


def payload_grade(totals: Sequence[float]) -> int:
    """Grade of the per-joint payload totals (rad, :data:`PAYLOAD_GRADED`): the worst joint's."""
    return band_grade(_worst(totals), PAYLOAD_BANDS)


def computation_grade_from_ops(ops: int) -> int:
    """Grade of a law's floating-point operations per sample (> 0):
    :data:`COMPUTATION_BANDS_OPS`, 3 = low; :class:`GradingError` for a count that is not a
    positive integer."""
    if isinstance(ops, bool) or not isinstance(ops, int) or ops < 1:
        raise GradingError(f"operations per sample must be a positive integer, got {ops!r}")
    return 4 - band_grade(ops, COMPUTATION_BANDS_OPS)


def robustness_grade(factor: float) -> int:
    """Grade of the robustness factor (≥ 1; inf: no tuning parameter to vary), 1 = best."""
    if math.isnan(factor):
        return 3
    high, low = ROBUSTNESS_BANDS
    return 1 if factor >= high else 2 if factor >= low else 3


@dataclass(frozen=True, slots=True)
class Grades:
    """One law's grades, one per criterion of Table 7.2 (1 = best)."""

    design: int
    computation: int
    transient: int
    static: int
    payload: int
    robustness: int

    def __post_init__(self) -> None:
        for name in CRITERIA:
            grade = getattr(self, name)
            valid = range(1, len(POINTS[name]) + 1)
            if isinstance(grade, bool) or not isinstance(grade, int) or grade not in valid:
                raise GradingError(
                    f"{name} grade {grade!r} is not one of {', '.join(map(str, valid))}"
                )

    @classmethod
    def from_mapping(cls, grades: Mapping[str, object]) -> Grades:
        """From ``{criterion: grade}`` holding exactly :data:`CRITERIA`."""
        keys = set(grades)
        if keys != set(CRITERIA):
            missing = sorted(set(CRITERIA) - keys)
            extra = sorted(keys - set(CRITERIA))
            raise GradingError(f"grades need {', '.join(CRITERIA)}; missing {missing}, "
                               f"unknown {extra}")
        return cls(**{name: grades[name] for name in CRITERIA})  # type: ignore[arg-type]

    def as_dict(self) -> dict[str, int]:
        """``{criterion: grade}`` in Table 7.2's order."""
        return asdict(self)

    def points_of(self, criterion: str) -> int:
        """Table 7.1's points for this law's grade in ``criterion``."""
        grade: int = getattr(self, criterion)
        return POINTS[criterion][grade - 1]

    @property
    def points(self) -> int:
        """The total of Table 7.1's points over the six criteria."""
        return sum(self.points_of(name) for name in CRITERIA)

    @property
    def performance_points(self) -> int:
        """The points of the weighted criteria (transient, static, payload)."""
        return sum(self.points_of(name) for name in WEIGHTED)


def order_of_merit(entries: Mapping[str, tuple[float, ...]]) -> dict[str, int]:
    """Rank 1 … n of ``{name: sort key}``: the highest key first (keys compare as tuples,
    e.g. ``(points, -bracket)``), names breaking any remaining tie alphabetically."""
    order = sorted(entries, key=lambda name: (tuple(-k for k in entries[name]), name))
    return {name: rank for rank, name in enumerate(order, start=1)}


__all__ = [
    "COMPUTATION_BANDS_OPS",
    "CRITERIA",
    "PAYLOAD_BANDS",
    "PAYLOAD_GRADED",
    "PAYLOAD_READINGS",
    "POINTS",
    "ROBUSTNESS_BANDS",
    "STATIC_BANDS_JOINT1",
    "STATIC_BANDS_JOINTS23",
    "STATIC_TEST",
    "TRANSIENT_BANDS",
    "WEIGHTED",
    "Grades",
    "GradingError",
    "band_grade",
    "computation_grade_from_ops",
    "order_of_merit",
    "payload_grade",
    "robustness_grade",
    "static_grade",
    "transient_grade",
]
