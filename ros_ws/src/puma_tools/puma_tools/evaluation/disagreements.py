"""Every difference between our grades and the thesis's, with its cause as far as the figures
state it: the criterion, both grades, our figure (and joint), the band the thesis's grade
needs and how far our figure lies outside it, the thesis's printed figures where it gave any.
"""

from __future__ import annotations

from collections.abc import Sequence

from puma_tools.evaluation.grading import (
    COMPUTATION_BANDS_US,
    CRITERIA,
    PAYLOAD_BANDS,
    ROBUSTNESS_BANDS,
    STATIC_BANDS_JOINT1,
    STATIC_BANDS_JOINTS23,
    TRANSIENT_BANDS,
    band_grade,
)
from puma_tools.evaluation.results import LawResult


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
    step = result.figures["step_us"]
    low, high = COMPUTATION_BANDS_US
    reason = result.thesis.computation if result.thesis is not None else ""
    return (f"computation: ours {ours}, thesis {theirs} ({reason}). Ours: median step "
            f"{step:.3g} µs (grade 3 ≤ {low:g} µs, 2 ≤ {high:g} µs).")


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
        if criterion == "design":
            out.append(f"design: ours {ours} ({result.design.source}), thesis {theirs}.")
        elif criterion == "computation":
            out.append(_computation(result, ours, theirs))
        elif criterion == "transient":
            out.append(_banded("transient", ours, theirs, fig["peak_error_rad"],
                               TRANSIENT_BANDS, "rad", row.peak_rad))
        elif criterion == "static":
            out.append(_static(ours, theirs, fig["static_error_rad"],
                               fig["step_static_error_rad"]))
        elif criterion == "payload":
            out.append(_banded("payload", ours, theirs, fig["payload_added_sum_rad"],
                               PAYLOAD_BANDS, "rad", row.payload_totals))
        else:
            out.append(_robustness(result, ours, theirs))
    if result.rank is not None and result.thesis_rank is not None \
            and result.rank != result.thesis_rank:
        out.append(f"rank: ours {result.rank}, thesis {result.thesis_rank} of the {evaluated} "
                   f"laws evaluated (points: ours {grades.points}, thesis {row.points}).")
    return out


__all__ = ["band_text", "disagreements", "off_band"]
