"""A campaign's outputs: the ``--json`` document, the Markdown report and its figures (PNG).

The report holds our order of merit beside the thesis's Table 7.2, the measured figures, every
disagreement with its cause, the thesis rows no registered law fills, the robustness sweeps,
the time per law, one thesis-style figure per law (the payload run's error against time, as
the thesis's Figs 7.1-7.18, with the error the payload adds beneath), the grading rules, and —
given a baseline campaign (the same laws with ideal sensors, or offline) — what changes.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from puma_analysis.figures import Line, plot_panels
from puma_tools.evaluation.campaign import Campaign
from puma_tools.evaluation.disagreements import CAUSES, cause_counts, causes
from puma_tools.evaluation.grading import (
    COMPUTATION_BANDS_OPS,
    CRITERIA,
    PAYLOAD_BANDS,
    PAYLOAD_GRADED,
    PAYLOAD_READINGS,
    ROBUSTNESS_BANDS,
    STATIC_BANDS_JOINT1,
    STATIC_BANDS_JOINTS23,
    TRANSIENT_BANDS,
    payload_grade,
)
from puma_tools.evaluation.mc_report import monte_carlo_lines, write_monte_carlo_figure
from puma_tools.evaluation.montecarlo import MonteCarlo
from puma_tools.evaluation.results import LawResult
from puma_tools.evaluation.robustness import (
    GROWTH,
    HOLD_WINDOW_S,
    OSCILLATION_FLOOR_RAD,
    PARAMETER_FACTORS,
)
from puma_upper.trajectory import scenario

_SHORT = {"design": "des.", "computation": "comp.", "transient": "trans.", "static": "stat.",
          "payload": "payl.", "robustness": "rob."}


def _finite(value: Any) -> Any:
    """JSON has no NaN or infinity: None in their place, recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _tests_json(result: LawResult) -> dict[str, dict[str, Any]]:
    """Every test's figures, without the error traces."""
    out: dict[str, Any] = {}
    for test, data in result.tests.items():
        out[test] = {k: v for k, v in data.items() if k != "error_trace_rad"}
    if "payload_totals_rad" in result.figures:
        h = float(out["payload"]["h"])
        for reading, totals in result.figures["payload_totals_rad"].items():
            out["payload"][f"{reading}_sum_rad"] = totals
            out["payload"][f"{reading}_total_rad_s"] = [v * h for v in totals]  # e_total, rad·s
        out["payload"]["graded"] = PAYLOAD_GRADED
    return out


def law_json(result: LawResult) -> dict[str, Any]:
    """One law's entry of the ``--json`` document."""
    row = result.thesis
    entry: dict[str, Any] = _finite({
        "law": result.law,
        "title": result.title,
        "section": result.section,
        "grades": None if result.grades is None else result.grades.as_dict(),
        "points": result.points,
        "rank": result.rank,
        "tests": _tests_json(result),
        "figures": result.figures,
        "design": {"grade": result.design.grade, "reason": result.design.reason,
                   "source": result.design.source},
        "thesis": None if row is None else {
            "label": row.label, "grades": row.grades.as_dict(), "points": row.points,
            "tiebreak": row.tiebreak, "rank": result.thesis_rank,
            "payload_totals": row.payload_totals,
        },
        "disagreements": result.disagreements,
        "disagreement_causes": causes(result),
        "errors": result.errors,
        "case_s": result.case_s,
        "plant_s": result.plant_s,
    })
    return entry


def campaign_json(campaign: Campaign) -> dict[str, Any]:
    """The ``--json`` document: ``{"laws": [...], "settings", "campaign", "unevaluated"}``."""
    ordered = sorted(campaign.laws, key=lambda r: (r.rank is None, r.rank or 0, r.law))
    return {
        "laws": [law_json(r) for r in ordered],
        "settings": campaign.settings.as_dict(),
        "campaign": _finite({"cases": campaign.cases, "computed": campaign.computed,
                             "cached": campaign.cached, "wall_s": campaign.wall_s}),
        "unevaluated": [{"law": row.law, "label": row.label, "points": row.points}
                        for row in campaign.unevaluated_rows],
        "agreement": agreement(campaign),
    }


def agreement(campaign: Campaign) -> dict[str, Any]:
    """How far the campaign reproduces Table 7.2 over the laws with a row: Spearman's rank
    correlation of our points with the thesis's (ties take their mean rank), the grades that
    agree out of 6 per law, the disagreements by class (:data:`~puma_tools.evaluation.
    disagreements.CAUSES`), and how each payload reading ranks with the printed totals
    (:func:`payload_reading_fit`)."""
    rows = [r for r in campaign.laws if r.thesis is not None and r.grades is not None]
    ours = [float(r.grades.points) for r in rows if r.grades is not None]
    theirs = [float(r.thesis.points) for r in rows if r.thesis is not None]
    agreeing = sum(
        getattr(r.grades, c) == getattr(r.thesis.grades, c)
        for r in rows if r.grades is not None and r.thesis is not None for c in CRITERIA
    )
    return {"laws": len(rows), "spearman_points": _finite(spearman(ours, theirs)),
            "grades_agreeing": agreeing, "grades": len(CRITERIA) * len(rows),
            "disagreements_by_cause": cause_counts(rows),
            "payload_readings": _finite(payload_reading_fit(campaign))}


def _mean_ranks(values: list[float]) -> list[float]:
    order = sorted(range(len(values)), key=lambda i: values[i])
    ranks = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            ranks[order[k]] = (i + j) / 2.0 + 1.0
        i = j + 1
    return ranks


def spearman(x: list[float], y: list[float]) -> float:
    """Spearman's rank correlation of ``x`` and ``y`` (equal values share their mean rank):
    Pearson's correlation of the ranks; NaN for fewer than 2 pairs or a constant side."""
    if len(x) != len(y) or len(x) < 2:
        return math.nan
    rx, ry = _mean_ranks(x), _mean_ranks(y)
    mx, my = statistics.fmean(rx), statistics.fmean(ry)
    sxy = math.fsum((a - mx) * (b - my) for a, b in zip(rx, ry, strict=True))
    sxx = math.fsum((a - mx) ** 2 for a in rx)
    syy = math.fsum((b - my) ** 2 for b in ry)
    return sxy / math.sqrt(sxx * syy) if sxx > 0.0 and syy > 0.0 else math.nan


# -- figures -----------------------------------------------------------------------------------

def write_figure(result: LawResult, directory: Path) -> Path | None:
    """The payload run's error e(t) per joint and the error the payload adds, as PNG."""
    tests = result.tests
    if "error_trace_rad" not in tests.get("payload", {}) or \
            "error_trace_rad" not in tests.get("standard", {}):
        return None
    payload = np.asarray(tests["payload"]["error_trace_rad"], dtype=np.float64)
    added = payload - np.asarray(tests["standard"]["error_trace_rad"], dtype=np.float64)
    h = float(tests["payload"]["h"])
    t = np.arange(len(payload), dtype=np.float64) * h
    load = scenario("payload").payload
    marks = [] if load is None else [Line(
        f"payload added ({load.time:g} s)", np.array([load.time, load.time], dtype=np.float64),
        np.array([np.nanmin(payload), np.nanmax(payload)], dtype=np.float64), ":",
    )]
    return plot_panels(
        directory / f"payload-{result.law}.png",
        f"{result.title}: joint positional error, varying load test",
        [
            ("e = r − q (rad)", [Line(f"joint {j + 1}", t, payload[:, j]) for j in range(3)]
             + marks),
            ("added by the payload (rad)",
             [Line(f"joint {j + 1}", t, added[:, j]) for j in range(3)]),
        ],
    )


# -- Markdown ----------------------------------------------------------------------------------

def _joints(values: Sequence[float] | None, fmt: str = ".3g") -> str:
    if values is None:
        return "—"
    return " / ".join("—" if v is None else format(v, fmt) for v in values)


def _grades(grades: Any) -> str:
    return " ".join(str(grades.as_dict()[c]) for c in CRITERIA) if grades is not None else "—"


def _order_table(campaign: Campaign) -> list[str]:
    head = " | ".join(_SHORT[c] for c in CRITERIA)
    lines = [
        f"| rank | law | {head} | points | thesis row | thesis grades | thesis points | "
        "thesis rank |",
        "|---|---|" + "---|" * len(CRITERIA) + "---|---|---|---|---|",
    ]
    for r in sorted(campaign.laws, key=lambda r: (r.rank is None, r.rank or 0, r.law)):
        g = r.grades.as_dict() if r.grades is not None else {}
        cells = " | ".join(str(g.get(c, "—")) for c in CRITERIA)
        row = r.thesis
        thesis = ("— | — | — | —" if row is None else
                  f"{row.label} | {_grades(row.grades)} | {row.points}"
                  f"{'' if row.tiebreak is None else f' ({row.tiebreak})'} | {r.thesis_rank}")
        lines.append(f"| {r.rank or '—'} | `{r.law}` | {cells} | {r.points or '—'} | {thesis} |")
    return lines


def _figures_table(campaign: Campaign) -> list[str]:
    lines = [
        "| law | peak \\|e\\| (rad) | static \\|e\\|, end of the move (rad) | static \\|e\\|, "
        "setpoint step (rad) | payload: Σ\\|e\\| after the load (rad) | payload: added "
        "Σ\\|e\\| (rad) | thesis's printed totals | "
        "robustness factor | operations per sample (step µs) | mismatch: peak; static (rad) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in campaign.laws:
        f = r.figures
        if not f:
            lines.append(f"| `{r.law}` | " + " | ".join(["—"] * 9) + " |")
            continue
        factor = f["robustness_factor"]
        mismatch = ("—" if "mismatch_peak_error_rad" not in f else
                    f"{_joints(f['mismatch_peak_error_rad'])}; "
                    f"{_joints(f['mismatch_static_error_rad'], '.2g')}")
        printed = r.thesis.payload_totals if r.thesis is not None else None
        lines.append(
            f"| `{r.law}` | {_joints(f['peak_error_rad'], '.4f')} | "
            f"{_joints(f['static_error_rad'], '.2g')} | "
            f"{_joints(f['step_static_error_rad'], '.2g')} | "
            f"{_joints(f['payload_totals_rad']['after_load'], '.3g')} | "
            f"{_joints(f['payload_totals_rad']['added'], '.3g')} | {_joints(printed)} | "
            f"{'— (nothing to vary)' if factor is None else f'{factor:g}'} | "
            f"{f['operations']} ({f['step_us']:.3g} µs) | {mismatch} |"
        )
    return lines


def payload_reading_fit(campaign: Campaign) -> dict[str, dict[str, float]]:
    """Per payload reading (:data:`~puma_tools.evaluation.grading.PAYLOAD_READINGS`), over the
    laws with printed totals: Spearman's rank correlation of ours with every printed total (per
    law and joint), how many pairs, the median ratio printed / ours of the worst joints, how
    many payload grades equal the thesis's, and the Spearman correlation of the points with
    Table 7.2's if that reading were graded."""
    rows = [r for r in campaign.laws if r.thesis is not None and r.grades is not None]
    fit: dict[str, dict[str, float]] = {}
    for reading in PAYLOAD_READINGS:
        ours: list[float] = []
        printed: list[float] = []
        ratios: list[float] = []
        agreeing = 0
        points: list[float] = []
        for r in rows:
            assert r.thesis is not None and r.grades is not None
            mine = r.figures["payload_totals_rad"][reading]
            grade = payload_grade(mine)
            agreeing += grade == r.thesis.grades.payload
            points.append(float(dataclasses.replace(r.grades, payload=grade).points))
            if r.thesis.payload_totals:
                ours += list(mine)
                printed += list(r.thesis.payload_totals)
                ratios.append(max(r.thesis.payload_totals) / max(mine)
                              if max(mine) > 0 else math.inf)
        if ratios:
            fit[reading] = {
                "spearman": spearman(ours, printed), "pairs": len(ours),
                "median_ratio": statistics.median(ratios), "grades_agreeing": agreeing,
                "spearman_points": spearman(points, [float(r.thesis.points) for r in rows
                                                     if r.thesis is not None]),
            }
    return fit


def _correlation(value: float | None, spec: str = ".3f") -> str:
    """A rank correlation as printed; undefined (None or NaN) for fewer than two pairs or a
    side whose values are all alike."""
    if value is None or not math.isfinite(value):
        return "undefined (fewer than two laws with a row, or all alike)"
    return format(value, spec)


def _payload_scale(campaign: Campaign) -> str:
    fit = payload_reading_fit(campaign)
    if not fit:
        return ""
    described = {"after_load": "Σ_{t ≥ 3 s} |e| of the payload run (graded)",
                 "added": "Σ_k |e_payload − e_standard|, the error the load adds"}
    readings = "; ".join(
        f"{described[k]}: Spearman {_correlation(v['spearman'], '.2f')} over the "
        f"{v['pairs']:.0f} printed "
        f"totals, the thesis's worst joint on median {v['median_ratio']:.3g}× ours, "
        f"{v['grades_agreeing']:.0f} payload grades as the thesis's (graded so, the points' "
        f"Spearman would be {_correlation(v['spearman_points'])})"
        for k, v in fit.items()
    )
    return (f"The payload total, two readings of §7.2 (\"the graphs show the error after the "
            f"payload is increased … calculated by adding the error at each sampling "
            f"interval\"): {readings}. Both have the magnitude of the plain sum Σ_k |e(k)| "
            f"(rad), graded on the thesis's thresholds; the scenario file's e_total = Σ|e|·h "
            f"(rad·s) is that sum × h = 0.005 s (in the JSON as payload.*_total_rad_s).")


def _robustness_section(campaign: Campaign) -> list[str]:
    edges = " and ".join(f"{f:g}" for f in PARAMETER_FACTORS)
    lines = [
        "Every tuning parameter of a law is scaled at once by s and by 1/s (structural whole "
        "numbers, safeguards and facts of the run held; per-sample poles and forgetting "
        "factors p → p^(1/s), i.e. their time constant × s; everything else × s). An arm "
        "fails when its loop is "
        "unstable (§7.1: \"the amount of variation permitted … before the closed-loop system "
        "becomes unstable\"): a loop fault, a command on its rail for 0.5 s or a joint on its "
        "hard stop, a non-finite error, or an oscillation still growing at the end of the "
        f"hold (its span about the trend in the last {HOLD_WINDOW_S:g} s over "
        f"{OSCILLATION_FLOOR_RAD:g} rad and {GROWTH:g}× that in the {HOLD_WINDOW_S:g} s before); a "
        "factor at which the law cannot be built fails too. The factor is the largest s up to "
        "which every arm passed; it is graded. With `--per-parameter`, each swept parameter "
        f"alone (the others at their presets) × and ÷ {edges}, the grade edges: the factor "
        "it alone allows.",
        "",
        "| law | parameters (rule) | factor | first failure | each alone |",
        "|---|---|---|---|---|",
    ]
    for r in campaign.laws:
        test = r.tests.get("robustness", {})
        if "error" in test or not test:
            lines.append(f"| `{r.law}` | — | — | {test.get('error', '—')} | — |")
            continue
        params = ", ".join(f"{k} ({v})" for k, v in test["parameters"].items()) or "none"
        failed = [a for a in test["arms"] if not a["ok"] and a.get("parameter") is None]
        first = min(failed, key=lambda a: max(a["factor"], 1 / a["factor"])) if failed else None
        why = "—" if first is None else f"× {first['factor']:.3g}: {first['reason']}"
        factor = test["factor"]
        alone = ", ".join(f"{k} {v:g}" for k, v in (test.get("per_parameter") or {}).items())
        lines.append(f"| `{r.law}` | {params} | {'—' if factor is None else f'{factor:g}'} | "
                     f"{why.replace('|', '/')} | {alone or '—'} |")
    return lines


def _time_section(campaign: Campaign) -> list[str]:
    total_case = math.fsum(r.case_s for r in campaign.laws)
    total_plant = math.fsum(r.plant_s for r in campaign.laws if math.isfinite(r.plant_s))
    lines = [
        f"{campaign.cases} cases, {campaign.computed} computed now and {campaign.cached} read "
        f"from the cache, in {campaign.wall_s:.1f} s wall. The case times below are those of "
        f"the computation (for a cached case: when it was computed), one process each.",
        "",
        "| law | case time (s) | in the plant (s) | plant share |",
        "|---|---|---|---|",
    ]
    for r in campaign.laws:
        share = r.plant_s / r.case_s if r.case_s > 0 and math.isfinite(r.plant_s) else math.nan
        plant = "—" if math.isnan(r.plant_s) else f"{r.plant_s:.2f}"
        lines.append(f"| `{r.law}` | {r.case_s:.2f} | {plant} | "
                     f"{'—' if math.isnan(share) else f'{share:.0%}'} |")
    share = total_plant / total_case if total_case > 0 and total_plant > 0 else math.nan
    lines.append(f"| all | {total_case:.2f} | {total_plant:.2f} | "
                 f"{'—' if math.isnan(share) else f'{share:.0%}'} |")
    return lines


def _rules() -> list[str]:
    high, low = ROBUSTNESS_BANDS
    cheap, medium = COMPUTATION_BANDS_OPS
    return [
        "- Points: Table 7.1 (design and computation 1/3/5, transient and static 7/4/1, "
        "payload 7/4/1/0, robustness 5/3/1 for grades 1/2/3/4). The worst joint sets every "
        "grade (the thesis's printed payload totals give its grades only so); a figure on a "
        "threshold takes the better grade (its 0.35 totals are grade 1).",
        f"- Transient (standard run): peak |e| ≤ {TRANSIENT_BANDS[0]:g} → 1, ≤ "
        f"{TRANSIENT_BANDS[1]:g} → 2, else 3 (rad).",
        f"- Static (standard run, |e| at the end of the move, as the thesis read it; the "
        f"setpoint step's is shown beside it): joint 1 ≤ {STATIC_BANDS_JOINT1[0]:g} / ≤ "
        f"{STATIC_BANDS_JOINT1[1]:g}, joints 2-3 ≤ {STATIC_BANDS_JOINTS23[0]:g} / ≤ "
        f"{STATIC_BANDS_JOINTS23[1]:g} rad for grades 1 / 2, else 3; the worse group counts.",
        f"- Payload: Σ_k |e_payload(k) − e_standard(k)| per joint (the added error summed "
        f"over the samples) ≤ {PAYLOAD_BANDS[0]:g} / {PAYLOAD_BANDS[1]:g} / "
        f"{PAYLOAD_BANDS[2]:g} rad → 1 / 2 / 3, else 4.",
        f"- Computation (ours; the thesis judged the arithmetic per sample without figures): "
        f"floating-point operations per sample of one joint's law, counted from its step "
        f"(puma_tools/data/law_operations.yaml), ≤ {cheap} → 3 (low), ≤ {medium} → 2, else 1; "
        f"the median step time in this Python on this machine is reported beside it.",
        f"- Robustness (ours; the thesis gives no figure): factor ≥ {high:g} → 1, ≥ {low:g} → "
        "2, else 3; a law with no tuning parameter is grade 1.",
        "- Design: the thesis's grade and reason (a judgement, not a measurement).",
        "- Order of merit: points, then the weighted criteria's points, then the smaller "
        "worst-joint peak error (the thesis's bracketed tie-break numbers are its own).",
    ]


def _changes(campaign: Campaign, baseline: Campaign) -> list[str]:
    base = {r.law: r for r in baseline.laws}
    s, b = campaign.settings, baseline.settings
    lines = [
        f"Against the same laws with sensors {b.sensors}, {b.mode} "
        f"(this campaign: sensors {s.sensors}, {s.mode}):",
        "",
        "| law | criterion | grade there → here | figure there → here |",
        "|---|---|---|---|",
    ]
    keys = {"transient": ("peak_error_rad", ".3g"), "static": ("static_error_rad", ".2g"),
            "payload": ("payload_total_rad", ".3g"),
            "robustness": ("robustness_factor", "g")}
    changed = 0
    for r in campaign.laws:
        other = base.get(r.law)
        if other is None or r.grades is None or other.grades is None:
            continue
        for criterion in CRITERIA:
            here, there = getattr(r.grades, criterion), getattr(other.grades, criterion)
            if here == there:
                continue
            changed += 1
            key, fmt = keys.get(criterion, ("", ""))
            a, c = other.figures.get(key), r.figures.get(key)
            fig = (f"{_joints(a, fmt)} → {_joints(c, fmt)}" if isinstance(a, list) else
                   f"{a} → {c}")
            lines.append(f"| `{r.law}` | {criterion} | {there} → {here} | {fig} |")
    ranks = [f"`{r.law}` {base[r.law].rank} → {r.rank}" for r in campaign.laws
             if r.law in base and r.rank != base[r.law].rank]
    lines += ["", f"{changed} grades change." + (f" Ranks: {', '.join(ranks)}." if ranks else
                                                  " No rank changes.")]
    return lines


def write_report(
    campaign: Campaign, directory: str | Path, baseline: Campaign | None = None,
    figures: bool = True, monte_carlo: MonteCarlo | None = None,
) -> Path:
    """Write ``report.md`` (and ``figures/*.png``) into ``directory``; return the report.

    ``monte_carlo``: the same laws on sampled arms, a section and a figure of its own."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    s = campaign.settings
    lines = [
        "# Evaluation of the control laws (thesis chapter 7)",
        "",
        f"Sensors {s.sensors}, {s.mode}, plant model `{s.model}`, sweep factors "
        f"{', '.join(f'{f:g}' for f in s.factors)}. {len(campaign.laws)} laws; "
        f"{campaign.cases} cases ({campaign.computed} computed, {campaign.cached} cached), "
        f"{campaign.wall_s:.1f} s.",
        "",
        "## Order of merit, ours beside the thesis's (Table 7.2)",
        "",
        "Grades 1 = best, in Table 7.2's column order (design, computation, transient, static, "
        "payload, robustness). The thesis rank is its order (points, then its bracketed "
        "number) over the laws evaluated here.",
        "",
        *_order_table(campaign),
        "",
        "## Measured figures (joints 1 / 2 / 3)",
        "",
        *_figures_table(campaign),
        "",
        "## Disagreements with the thesis",
        "",
    ]
    for r in campaign.laws:
        if r.disagreements:
            lines.append(f"**`{r.law}`** ({r.thesis.label if r.thesis else r.title})")
            lines.append("")
            lines += [f"- {d}" for d in r.disagreements]
            lines.append("")
    summary = agreement(campaign)
    counts = summary["disagreements_by_cause"]
    lines += [
        f"Against Table 7.2 over the {summary['laws']} laws with a row: Spearman's rank "
        f"correlation of the points {_correlation(summary['spearman_points'])}; "
        f"{summary['grades_agreeing']} of {summary['grades']} grades agree. The "
        "disagreements by cause:",
        "",
        "| cause | grades |",
        "|---|---|",
        *[f"| ({key}) {CAUSES[key]} | {counts[key]} |" for key in CAUSES],
        "",
    ]
    scale = _payload_scale(campaign)
    if scale:
        lines += [scale, ""]
    failed = [r for r in campaign.laws if r.errors]
    if failed:
        lines += ["## Laws whose tests failed", ""]
        lines += [f"- `{r.law}`: {'; '.join(r.errors)}" for r in failed] + [""]
    without = [r for r in campaign.laws if r.thesis is None]
    if without:
        lines += ["## Laws with no row in Table 7.2", ""]
        lines += [f"- `{r.law}` ({r.title}): design grade {r.design.grade}, {r.design.reason} "
                  f"({r.design.source})" for r in without] + [""]
    if campaign.unevaluated_rows:
        lines += ["## Thesis rows with no registered law", "",
                  "| row | law name | thesis grades | points |", "|---|---|---|---|"]
        lines += [f"| {row.label} | `{row.law}` | {_grades(row.grades)} | {row.points} |"
                  for row in campaign.unevaluated_rows] + [""]
    lines += ["## Robustness sweeps", "", *_robustness_section(campaign), "",
              "## Time per law", "", *_time_section(campaign), ""]
    if baseline is not None:
        lines += ["## What changes", "", *_changes(campaign, baseline), ""]
    if monte_carlo is not None:
        lines += ["## Monte-Carlo: the grades on sampled arms", "",
                  *monte_carlo_lines(monte_carlo), ""]
        if figures:
            box = write_monte_carlo_figure(monte_carlo, out / "figures")
            lines += [f"![Monte-Carlo](figures/{box.name})", ""]
    if figures:
        lines += ["## Figures: the varying load test (as the thesis's Figs 7.1-7.18)", ""]
        for r in campaign.laws:
            path = write_figure(r, out / "figures")
            if path is not None:
                lines += [f"![{r.law}](figures/{path.name})", ""]
    lines += ["## How the grades are given", "", *_rules(), ""]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report


__all__ = ["agreement", "campaign_json", "law_json", "payload_reading_fit", "spearman",
           "write_figure", "write_report"]
