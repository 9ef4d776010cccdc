"""Table 7.1's grading and points against the thesis's own Table 7.2, the figures a grade is
read from and the disagreements' classes (pure: no runs)."""

from __future__ import annotations

import math

import pytest
from scipy.stats import spearmanr

from puma_tools.evaluation.campaign import law_result
from puma_tools.evaluation.disagreements import CAUSES, cause_of, disagreements, parse_causes
from puma_tools.evaluation.grading import (
    CRITERIA,
    POINTS,
    ROBUSTNESS_BANDS,
    Grades,
    GradingError,
    band_grade,
    order_of_merit,
    payload_grade,
    robustness_grade,
    static_grade,
    transient_grade,
)
from puma_tools.evaluation.report import spearman
from puma_tools.evaluation.thesis import design_grade, thesis_ranks, thesis_rows

ROWS = thesis_rows()


def test_the_data_file_holds_all_18_rows_of_table_7_2() -> None:
    assert len(ROWS) == 18
    assert set(ROWS) == {
        "pd", "pid", "lead", "lag", "lag_lead", "optimal", "monoreg", "output_feedback",
        "adaptive_pd", "adaptive_pid", "mrac", "str_explicit", "str_implicit",
        "adaptive_monoreg", "gain_scheduled", "adaptive_output_feedback", "computed_torque",
        "computed_torque_apd",
    }


@pytest.mark.parametrize("law", list(ROWS))
def test_the_points_key_reproduces_table_7_2s_points_from_its_grades(law: str) -> None:
    # e.g. PD: grades 3 3 3 3 4 2 → 5 + 5 + 1 + 1 + 0 + 3 = 15; PID 3 3 2 1 1 2 → 31.
    row = ROWS[law]
    assert row.grades.points == row.points


def test_the_thesis_order_of_merit_follows_points_then_the_bracketed_number() -> None:
    # Table 7.2: 32 Com-Tor2, 31 PID, 29 (1) Com-Tor1, 29 (2) adaptive PID, 28 Pred1, 26, 24,
    # 23 (1) adaptive Pred1, 23 (2) adaptive PD, 18 MRAC, 17 (1) lead, 17 (2) lag-lead,
    # 17 (3) lag, 15 PD, 13 (1) optimal, 13 (2) STR2, 13 (3) Pred2, 13 (4) Pred3.
    expected = [
        "computed_torque_apd", "pid", "computed_torque", "adaptive_pid", "monoreg",
        "gain_scheduled", "str_explicit", "adaptive_monoreg", "adaptive_pd", "mrac", "lead",
        "lag_lead", "lag", "pd", "optimal", "str_implicit", "output_feedback",
        "adaptive_output_feedback",
    ]
    ranks = thesis_ranks()
    assert sorted(ranks, key=ranks.__getitem__) == expected
    # Over a subset the thesis's order is kept: PID above PD.
    assert thesis_ranks(["pd", "pid"]) == {"pid": 1, "pd": 2}


PRINTED_TOTALS = [law for law, row in ROWS.items() if row.payload_totals is not None]


@pytest.mark.parametrize("law", PRINTED_TOTALS)
def test_the_worst_joint_of_the_printed_payload_totals_gives_the_thesis_payload_grade(
    law: str,
) -> None:
    row = ROWS[law]
    assert row.payload_totals is not None
    assert payload_grade(row.payload_totals) == row.grades.payload


def test_the_sum_of_the_joints_would_not_give_the_thesis_payload_grades() -> None:
    # Lead 0.347 + 3.35 + 0.189 = 3.886 > 3.5 would be grade 4 (thesis: 3); Monoreg 0.858 would
    # be 2 (thesis: 1). Hence the worst joint, not the sum.
    for law, summed in (("lead", 4), ("monoreg", 2)):
        totals = ROWS[law].payload_totals
        assert totals is not None
        assert payload_grade([sum(totals)]) == summed != ROWS[law].grades.payload
    assert len(PRINTED_TOTALS) == 17  # MRAC's digits are lost in the scan


@pytest.mark.parametrize("law", [law for law, row in ROWS.items() if row.peak_rad is not None])
def test_the_printed_peak_errors_give_the_thesis_transient_grade(law: str) -> None:
    # PID 0.006 / 0.011 / 0.008 rad is grade 2 only through joint 2's 0.011.
    row = ROWS[law]
    assert row.peak_rad is not None
    assert transient_grade(row.peak_rad) == row.grades.transient


@pytest.mark.parametrize(
    ("peak", "grade"),
    [(0.0, 1), (1e-2, 1), (math.nextafter(1e-2, 1.0), 2), (1e-1, 2),
     (math.nextafter(1e-1, 1.0), 3), (5.0, 3), (math.nan, 3), (math.inf, 3)],
)
def test_transient_grade_boundaries(peak: float, grade: int) -> None:
    assert transient_grade([0.0, peak, 0.0]) == grade


@pytest.mark.parametrize(
    ("errors", "grade"),
    [
        ((1e-9, 1e-5, 1e-5), 1),
        ((math.nextafter(1e-9, 1.0), 0.0, 0.0), 2),  # joint 1 alone decides
        ((0.0, math.nextafter(1e-5, 1.0), 0.0), 2),  # joints 2-3 alone decide
        ((1e-5, 1e-3, 1e-3), 2),
        ((math.nextafter(1e-5, 1.0), 0.0, 0.0), 3),
        ((0.0, 0.0, math.nextafter(1e-3, 1.0)), 3),
        ((1e-6, 0.0, 0.0), 2),  # 1e-6 would be grade 1 on joints 2-3, not on joint 1
        ((0.0, 1e-6, 0.0), 1),
    ],
)
def test_static_grade_boundaries_joint_1_against_joints_2_and_3(
    errors: tuple[float, float, float], grade: int
) -> None:
    assert static_grade(errors) == grade


@pytest.mark.parametrize(
    ("total", "grade"),
    [(0.35, 1), (math.nextafter(0.35, 1.0), 2), (1.75, 2), (math.nextafter(1.75, 9.0), 3),
     (3.5, 3), (math.nextafter(3.5, 9.0), 4), (31.6, 4)],
)
def test_payload_grade_boundaries(total: float, grade: int) -> None:
    # 0.35 is grade 1: the thesis grades the adaptive PID (0.107 / 0.285 / 0.35) so.
    assert payload_grade([total, 0.0, 0.0]) == grade


def test_robustness_grades_at_their_boundaries() -> None:
    high, low = ROBUSTNESS_BANDS
    assert robustness_grade(math.inf) == 1  # nothing to vary
    assert robustness_grade(high) == 1
    assert robustness_grade(math.nextafter(high, 0.0)) == 2
    assert robustness_grade(low) == 2
    assert robustness_grade(math.nextafter(low, 0.0)) == 3
    assert robustness_grade(1.0) == 3


def test_band_grade_counts_the_edges_exceeded() -> None:
    assert band_grade(0.5, (1.0, 2.0)) == 1
    assert band_grade(1.5, (1.0, 2.0)) == 2
    assert band_grade(2.5, (1.0, 2.0)) == 3
    assert band_grade(math.nan, (1.0, 2.0)) == 3


def test_grades_refuse_a_grade_outside_the_key_naming_it() -> None:
    with pytest.raises(GradingError, match="payload grade 5"):
        Grades(3, 3, 3, 3, 5, 2)
    with pytest.raises(GradingError, match="robustness grade 4"):
        Grades(3, 3, 3, 3, 4, 4)  # only the payload test has a grade 4
    with pytest.raises(GradingError, match="missing"):
        Grades.from_mapping({"design": 1})


def test_points_and_performance_points() -> None:
    grades = Grades(design=3, computation=3, transient=2, static=1, payload=1, robustness=2)
    assert [grades.points_of(c) for c in CRITERIA] == [5, 5, 4, 7, 7, 3]
    assert grades.points == 31
    assert grades.performance_points == 4 + 7 + 7
    assert all(len(POINTS[c]) == (4 if c == "payload" else 3) for c in CRITERIA)


def test_order_of_merit_ranks_by_keys_then_name() -> None:
    ranks = order_of_merit({"a": (20.0, 1.0), "b": (20.0, 3.0), "c": (25.0, 0.0),
                            "d": (20.0, 3.0)})
    assert ranks == {"c": 1, "b": 2, "d": 3, "a": 4}


def test_design_grades_come_from_the_thesis_or_are_marked_assumed() -> None:
    assert design_grade("optimal").grade == 1
    assert design_grade("optimal").source == "Table 7.2"
    assert "cost function" in design_grade("optimal").reason
    unknown = design_grade("no_such_law")
    assert (unknown.grade, unknown.source) == (2, "assumed")


# --- the figures a grade is read from (made-up case results) ----------------------------------


def _tracking(peak: float, static: tuple[float, float, float]) -> dict[str, object]:
    trace = [[0.0, 0.0, 0.0], [peak, peak, peak], list(static)]
    return {"peak_error_rad": [peak] * 3, "static_error_rad": list(static),
            "rms_error_rad": [peak] * 3, "total_error_rad_s": [peak] * 3, "faults": [],
            "law_faults": [], "h": 0.005, "error_trace_rad": trace}


def _results(standard_static: tuple[float, float, float],
             step_static: tuple[float, float, float]) -> dict[str, dict[str, object]]:
    standard = _tracking(5e-3, standard_static)
    return {
        "standard": standard,
        "setpoint": _tracking(0.5, step_static),
        "payload": dict(standard),
        "robustness": {"factor": 10.0, "arms": [], "parameters": {}},
        "cost": {"step_us": 1.0},
    }


def test_static_is_graded_at_the_end_of_the_standard_move_not_of_the_step() -> None:
    # §6.2.3 reads computed torque's static errors at the end of its trajectory: a law that
    # only feeds the trajectory forward ends the move on it (grade 1 here) and never follows
    # the 0.5 rad step (0.5 rad off: grade 3), which is kept beside it
    result = law_result("pid", _results((1e-10, 1e-6, 1e-6), (0.5, 0.5, 0.5)))
    assert result.grades is not None
    assert result.grades.static == 1
    assert result.figures["static_error_rad"] == [1e-10, 1e-6, 1e-6]
    assert result.figures["step_static_error_rad"] == [0.5, 0.5, 0.5]


def test_a_static_error_still_converging_is_graded_as_it_stands_at_the_end() -> None:
    # the standard run's figure is |e| at its last sample (puma_analysis.metrics): a loop
    # still creeping in (2e-5 rad on joint 2 when the move's hold ends) is graded 2, whatever
    # it would reach later; a step test that settled better does not help it
    result = law_result("pid", _results((1e-10, 2e-5, 1e-6), (1e-10, 1e-7, 1e-7)))
    assert result.grades is not None
    assert result.grades.static == 2


# --- what remains: the disagreements' classes and the agreement figures ------------------------


def test_the_causes_file_classes_every_criterion_and_refuses_an_unknown_class() -> None:
    for criterion in CRITERIA:
        assert cause_of("pd", criterion).cause in CAUSES
    # §6.2.3's printed static errors (4.9e-5 rad on joint 1) are grade 3 by Table 7.1's bands,
    # which Table 7.2's grade 2 contradicts: a thesis error
    assert cause_of("computed_torque", "static").cause == "d"
    text = "defaults:\n" + "".join(
        f"  {c}: {{cause: {'z' if c == 'static' else 'b'}, reason: r}}\n" for c in CRITERIA)
    with pytest.raises(ValueError, match=r"^defaults.static: cause 'z' is not one of a, b, c, d"):
        parse_causes(text)


def test_a_disagreement_ends_with_its_class() -> None:
    result = law_result("pid", _results((1e-10, 2e-5, 1e-6), (1e-10, 1e-7, 1e-7)))
    result.disagreements = disagreements(result, 1)
    (static,) = [d for d in result.disagreements if d.startswith("static")]
    assert static.endswith("Cause (c, a physical or model difference the text cannot settle): "
                           "joint 2's gravity droop depends on the final pose, which the thesis "
                           "does not state.")


@pytest.mark.parametrize(
    ("x", "y"),
    [([1.0, 2.0, 3.0, 4.0], [10.0, 30.0, 20.0, 40.0]),
     ([13.0, 26.0, 26.0, 15.0, 32.0], [13.0, 13.0, 29.0, 15.0, 32.0])],  # ties: mean ranks
)
def test_spearman_is_scipys(x: list[float], y: list[float]) -> None:
    assert math.isclose(spearman(x, y), float(spearmanr(x, y).statistic), rel_tol=1e-12)
