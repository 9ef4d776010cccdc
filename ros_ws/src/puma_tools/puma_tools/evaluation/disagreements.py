"""Every difference between our grades and the thesis's, with its cause as far as the figures
state it: the criterion, both grades, our figure (and joint), the band the thesis's grade
needs and how far our figure lies outside it, the thesis's printed figures where it gave any;
and its class (:data:`CAUSES`), from ``puma_tools/data/disagreement_causes.yaml``: (a) our
implementation, (b) grading interpretation, (c) a physical or model difference the text cannot
settle, (d) a thesis error.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources

from puma_msgs_py.yamlfmt import safe_load
from puma_tools.evaluation.grading import (
    COMPUTATION_BANDS_OPS,
    CRITERIA,
    PAYLOAD_BANDS,
    ROBUSTNESS_BANDS,
    STATIC_BANDS_JOINT1,
    STATIC_BANDS_JOINTS23,
    TRANSIENT_BANDS,
    band_grade,
)
from puma_tools.evaluation.results import LawResult

CAUSES = {
    "a": "our implementation",
    "b": "grading interpretation",
    "c": "a physical or model difference the text cannot settle",
    "d": "a thesis error",
}
"""The classes of a disagreement."""

CAUSES_FILE = "data/disagreement_causes.yaml"
"""The classification, inside the ``puma_tools`` package."""


@dataclass(frozen=True)
class Cause:
    """The class of one criterion's disagreement (a key of :data:`CAUSES`) and why."""

    cause: str
    reason: str

    def sentence(self) -> str:
        """``Cause (c, a physical …): reason.``"""
        return f"Cause ({self.cause}, {CAUSES[self.cause]}): {self.reason}."


def _cause(entry: dict[str, str], where: str) -> Cause:
    cause = str(entry["cause"])
    if cause not in CAUSES:
        raise ValueError(f"{where}: cause {cause!r} is not one of {', '.join(CAUSES)}")
    return Cause(cause, " ".join(str(entry["reason"]).split()))


def parse_causes(text: str) -> tuple[dict[str, Cause], dict[tuple[str, str], Cause]]:
    """The default cause per criterion and the per-(law, criterion) ones of a data file."""
    document = safe_load(text)
    defaults = {c: _cause(e, f"defaults.{c}") for c, e in document["defaults"].items()}
    missing = set(CRITERIA) - set(defaults)
    if missing:
        raise ValueError(f"the causes file has no default for {', '.join(sorted(missing))}")
    laws = {
        (law, criterion): _cause(entry, f"laws.{law}.{criterion}")
        for law, criteria in (document.get("laws") or {}).items()
        for criterion, entry in criteria.items()
    }
    return defaults, laws


@functools.cache
def _shipped() -> tuple[dict[str, Cause], dict[tuple[str, str], Cause]]:
    text = resources.files("puma_tools").joinpath(CAUSES_FILE).read_text("utf-8")
    return parse_causes(text)


def cause_of(law: str, criterion: str) -> Cause:
    """The class of ``law``'s disagreement on ``criterion``: its own entry, else the
    criterion's default."""
    defaults, laws = _shipped()
    return laws.get((law, criterion), defaults[criterion])


def band_text(bands: Sequence[float], grade: int, unit: str) -> str:
    """The interval of ``grade`` on ascending ``bands`` (upper-closed), e.g. "1e-2 < x ≤ 1e-1"."""
    if grade == 1:
        return f"≤ {bands[0]:g} {unit}"
    if grade > len(bands):
        return f"> {bands[-1]:g} {unit}"
    return f"{bands[grade - 2]:g} < x ≤ {bands[grade - 1]:g} {unit}"


def off_band(value: float, bands: Sequence[float], grade: int) -> str:
    """How far ``value`` lies outside ``grade``'s interval, as a factor of the nearer edge."""
    upper = bands[grade - 1] if grade <= len(bands) else None
    lower = bands[grade - 2] if grade >= 2 else None
    if upper is not None and value > upper:
        return f"{value / upper:.3g}× its upper edge"
    if lower is not None and value <= lower:
        return f"{lower / value:.3g}× under its lower edge" if value > 0 else "0, under its edge"
    return "inside it"


def _worst(values: Sequence[float]) -> tuple[float, int]:
    joint = max(range(len(values)), key=lambda j: abs(values[j]))
    return abs(values[joint]), joint + 1


def _joints(values: Sequence[float] | None, fmt: str = ".3g") -> str:
    return "—" if values is None else " / ".join(format(v, fmt) for v in values)


def _banded(
    name: str, ours: int, theirs: int, values: Sequence[float], bands: Sequence[float],
    unit: str, printed: Sequence[float] | None,
) -> str:
    worst, joint = _worst(values)
    text = (f"{name}: ours {ours}, thesis {theirs}. Ours: worst joint {joint}, "
            f"{worst:.3g} {unit}; the thesis's grade needs {band_text(bands, theirs, unit)} "
            f"(ours is {off_band(worst, bands, theirs)})")
    if printed is not None:
        t_worst, t_joint = _worst(printed)
        text += (f"; the thesis printed {_joints(printed)} {unit} (worst joint {t_joint}; "
                 f"ours is {worst / t_worst:.3g}× it)")
    return text + "."


def _static(ours: int, theirs: int, errors: Sequence[float], step: Sequence[float]) -> str:
    g1 = band_grade(abs(errors[0]), STATIC_BANDS_JOINT1)
    worst23, joint = _worst(errors[1:])
    g23 = band_grade(worst23, STATIC_BANDS_JOINTS23)
    return (f"static: ours {ours}, thesis {theirs}. Ours: joint 1 {abs(errors[0]):.3g} rad "
            f"(grade {g1}; the thesis's grade needs "
            f"{band_text(STATIC_BANDS_JOINT1, theirs, 'rad')}), joints 2-3 worst joint "
            f"{joint + 1} {worst23:.3g} rad (grade {g23}; needs "
            f"{band_text(STATIC_BANDS_JOINTS23, theirs, 'rad')}) at the end of the standard "
            f"move; the 0.5 rad setpoint step ends with {_joints(step, '.2g')} rad.")


def _robustness(result: LawResult, ours: int, theirs: int) -> str:
    test = result.tests["robustness"]
    factor = test["factor"]
    thesis = result.thesis
    reason = thesis.robustness if thesis is not None else ""
    if factor is None:
        return (f"robustness: ours {ours}, thesis {theirs} ({reason}). Ours: the law has no "
                f"tuning parameter to vary.")
    failed = [a for a in test["arms"] if not a["ok"]]
    first = min(failed, key=lambda a: max(a["factor"], 1.0 / a["factor"])) if failed else None
    why = (f"first failure at × {first['factor']:.3g}: {first['reason']}" if first is not None
           else "no arm failed")
    high, low = ROBUSTNESS_BANDS
    return (f"robustness: ours {ours}, thesis {theirs} ({reason}). Ours: factor {factor:g} "
            f"(grade 1 ≥ {high:g}, 2 ≥ {low:g}); {why}.")


def _computation(result: LawResult, ours: int, theirs: int) -> str:
    ops, step = result.figures["operations"], result.figures["step_us"]
    low, high = COMPUTATION_BANDS_OPS
    reason = result.thesis.computation if result.thesis is not None else ""
    return (f"computation: ours {ours}, thesis {theirs} ({reason}). Ours: {ops} operations "
            f"per sample (grade 3 ≤ {low}, 2 ≤ {high}; median step {step:.3g} µs).")


def disagreements(result: LawResult, evaluated: int) -> list[str]:
    """Every criterion (and the rank) on which ``result`` differs from the thesis's row."""
    row, grades = result.thesis, result.grades
    if row is None or grades is None:
        return []
    out = []
    fig = result.figures
    for criterion in CRITERIA:
        ours, theirs = getattr(grades, criterion), getattr(row.grades, criterion)
        if ours == theirs:
            continue
        cause = cause_of(result.law, criterion).sentence()
        if criterion == "design":
            text = f"design: ours {ours} ({result.design.source}), thesis {theirs}."
        elif criterion == "computation":
            text = _computation(result, ours, theirs)
        elif criterion == "transient":
            text = _banded("transient", ours, theirs, fig["peak_error_rad"], TRANSIENT_BANDS,
                           "rad", row.peak_rad)
        elif criterion == "static":
            text = _static(ours, theirs, fig["static_error_rad"], fig["step_static_error_rad"])
        elif criterion == "payload":
            text = _banded("payload", ours, theirs, fig["payload_total_rad"], PAYLOAD_BANDS,
                           "rad", row.payload_totals)
        else:
            text = _robustness(result, ours, theirs)
        out.append(f"{text} {cause}")
    if result.rank is not None and result.thesis_rank is not None \
            and result.rank != result.thesis_rank:
        out.append(f"rank: ours {result.rank}, thesis {result.thesis_rank} of the {evaluated} "
                   f"laws evaluated (points: ours {grades.points}, thesis {row.points}).")
    return out


def causes(result: LawResult) -> dict[str, str]:
    """``{criterion: class}`` of every criterion on which ``result`` differs from its row."""
    row, grades = result.thesis, result.grades
    if row is None or grades is None:
        return {}
    return {c: cause_of(result.law, c).cause for c in CRITERIA
            if getattr(grades, c) != getattr(row.grades, c)}


def cause_counts(results: Sequence[LawResult]) -> dict[str, int]:
    """How many grade disagreements of ``results`` fall in each class of :data:`CAUSES`."""
    counts = dict.fromkeys(CAUSES, 0)
    for result in results:
        for cause in causes(result).values():
            counts[cause] += 1
    return counts


__all__ = ["CAUSES", "CAUSES_FILE", "Cause", "band_text", "cause_counts", "cause_of", "causes",
           "disagreements", "off_band", "parse_causes"]
