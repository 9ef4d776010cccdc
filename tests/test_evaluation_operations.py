"""The computation criterion: the operations file, its checks, the bands and the thesis's grades
(pure: no runs)."""

from __future__ import annotations

import copy
import re
from importlib import resources
from typing import Any

import pytest
import yaml

from puma_dsp.laws import law_names
from puma_tools.evaluation.campaign import law_result
from puma_tools.evaluation.disagreements import CAUSES_FILE, disagreements, parse_causes
from puma_tools.evaluation.grading import (
    COMPUTATION_BANDS_OPS,
    GradingError,
    computation_grade_from_ops,
)
from puma_tools.evaluation.operations import (
    OPERATIONS_FILE,
    SCOPES,
    OperationsError,
    law_operations,
    operations_of,
    parse_operations,
)
from puma_tools.evaluation.thesis import thesis_rows

SHIPPED = resources.files("puma_tools").joinpath(OPERATIONS_FILE).read_text("utf-8")
OPERATIONS = law_operations()
ROWS = thesis_rows()


def _document() -> dict[str, Any]:
    document: dict[str, Any] = yaml.safe_load(SHIPPED)
    return copy.deepcopy(document)


def _text(document: dict[str, Any]) -> str:
    return yaml.safe_dump(document, allow_unicode=True)


def test_the_operations_file_covers_every_registered_law_with_a_positive_count() -> None:
    assert list(OPERATIONS) == list(law_names())
    for law, entry in OPERATIONS.items():
        assert entry.law == law
        assert isinstance(entry.operations, int) and entry.operations > 0
        assert entry.per in SCOPES
        assert entry.section and entry.derivation
        assert operations_of(law) == entry.operations


@pytest.mark.parametrize("law", list(law_names()))
def test_every_derivation_ends_at_its_count(law: str) -> None:
    # the derivation's terms add up to "= N", N the count: an edited count that its
    # derivation does not show is refused here
    entry = OPERATIONS[law]
    assert re.search(rf"= {entry.operations}(?!\d)", entry.derivation), entry.derivation


def _drop_law(document: dict[str, Any]) -> None:
    del document["laws"]["mrac"]


def _add_law(document: dict[str, Any]) -> None:
    document["laws"]["fuzzy"] = dict(document["laws"]["pd"])


def _set(law: str, key: str, value: object) -> Any:
    def change(document: dict[str, Any]) -> None:
        document["laws"][law][key] = value
    return change


def _drop_key(law: str, key: str) -> Any:
    def change(document: dict[str, Any]) -> None:
        del document["laws"][law][key]
    return change


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (_drop_law, "no entry for law 'mrac'"),
        (_add_law, "unknown law 'fuzzy'"),
        (_set("pid", "operations", 0), "pid: operations must be a positive integer, got 0"),
        (_set("pid", "operations", -7), "pid: operations must be a positive integer, got -7"),
        (_set("pid", "operations", 7.5), "pid: operations must be a positive integer, got 7.5"),
        (_set("pid", "operations", True), "pid: operations must be a positive integer, got True"),
        (_set("pid", "operations", "7"), "pid: operations must be a positive integer, got '7'"),
        (_set("lead", "per", "link"), "lead: per must be one of joint, arm, got 'link'"),
        (_set("optimal", "derivation", " "), "optimal: derivation must be a non-empty text"),
        (_set("optimal", "section", None), "optimal: section must be a non-empty text"),
        (_set("mrac", "matches_thesis", "no"), "mrac: matches_thesis must be true, false or null"),
        (_drop_key("str_explicit", "section"), r"str_explicit: .*missing \['section'\]"),
        (_set("str_implicit", "cycles", 3), r"str_implicit: .*unknown \['cycles'\]"),
        (_set("str_implicit", "operations", None), "str_implicit: operations must be"),
    ],
)
def test_a_bad_entry_is_refused_naming_it(change: Any, named: str) -> None:
    document = _document()
    change(document)
    with pytest.raises(OperationsError, match=named):
        parse_operations(_text(document))


@pytest.mark.parametrize(
    ("text", "named"),
    [("laws: [pd, pid", "not valid YAML"), ("- pd\n- pid\n", "a mapping 'laws'"),
     ("laws:\n  - pd\n", "a mapping 'laws'"), ("laws:\n  pd: 4\n", "pd: the entry must be")],
)
def test_a_document_that_is_not_an_operations_file_is_refused(text: str, named: str) -> None:
    with pytest.raises(OperationsError, match=named):
        parse_operations(text, ["pd"])


def test_a_law_missing_from_the_file_has_no_count() -> None:
    with pytest.raises(OperationsError, match="no entry for law 'fuzzy'"):
        operations_of("fuzzy")


@pytest.mark.parametrize(
    ("ops", "grade"),
    [(1, 3), (100, 3), (101, 2), (1000, 2), (1001, 1), (10**6, 1)],
)
def test_computation_grade_from_ops_at_its_band_edges(ops: int, grade: int) -> None:
    # bands (100, 1000), closed above as every band here: 100 operations is still low
    assert COMPUTATION_BANDS_OPS == (100, 1000)
    assert computation_grade_from_ops(ops) == grade


@pytest.mark.parametrize("ops", [0, -1, 2.5, True, None])
def test_computation_grade_from_ops_refuses_a_count_that_is_not_a_positive_integer(
    ops: object,
) -> None:
    with pytest.raises(GradingError, match=re.escape(f"got {ops!r}")):
        computation_grade_from_ops(ops)  # type: ignore[arg-type]


def test_a_law_whose_count_changes_changes_grade() -> None:
    # made-up counts for the fixed PD (4 in the file, grade 3): 500 is medium, 5000 high
    grades = []
    for count in (4, 500, 5000):
        document = _document()
        document["laws"]["pd"]["operations"] = count
        entry = parse_operations(_text(document))["pd"]
        grades.append(computation_grade_from_ops(entry.operations))
    assert grades == [3, 2, 1]


@pytest.mark.parametrize("law", list(law_names()))
def test_the_counts_meet_the_thesis_computation_grade_where_the_file_says_so(law: str) -> None:
    entry = OPERATIONS[law]
    row = ROWS.get(law)
    if row is None:
        assert entry.matches_thesis is None  # no row of Table 7.2 to match
        return
    assert entry.matches_thesis is not None
    ours = computation_grade_from_ops(entry.operations)
    assert (ours == row.grades.computation) is entry.matches_thesis, (
        f"{law}: {entry.operations} operations give grade {ours}, the thesis's is "
        f"{row.grades.computation}"
    )


def test_every_count_the_thesis_grades_otherwise_has_its_own_cause() -> None:
    _, causes = parse_causes(resources.files("puma_tools").joinpath(CAUSES_FILE)
                             .read_text("utf-8"))
    apart = {law for law, entry in OPERATIONS.items() if entry.matches_thesis is False}
    assert apart == {"mrac", "gain_scheduled", "adaptive_output_feedback"}
    assert apart == {law for law, criterion in causes if criterion == "computation"}


def _results() -> dict[str, dict[str, object]]:
    standard = {"peak_error_rad": [5e-3] * 3, "static_error_rad": [1e-10, 1e-6, 1e-6],
                "rms_error_rad": [5e-3] * 3, "total_error_rad_s": [5e-3] * 3, "faults": [],
                "law_faults": [], "h": 0.005,
                "error_trace_rad": [[0.0] * 3, [5e-3] * 3, [1e-10, 1e-6, 1e-6]]}
    return {"standard": standard, "setpoint": dict(standard), "payload": dict(standard),
            "robustness": {"factor": 10.0, "arms": [], "parameters": {}},
            "cost": {"step_us": 30.0}}


def test_the_grade_comes_from_the_count_and_the_step_time_is_kept_beside_it() -> None:
    # MRAC: 37 operations (grade 3) however long its step takes here (30 µs, made up); the
    # thesis grades it 2, and the disagreement gives both figures
    result = law_result("mrac", _results())
    assert result.grades is not None
    assert result.grades.computation == 3
    assert result.figures["operations"] == 37
    assert result.figures["step_us"] == 30.0
    (text,) = [d for d in disagreements(result, 1) if d.startswith("computation")]
    assert "ours 3, thesis 2" in text
    assert "37 operations per sample (grade 3 ≤ 100, 2 ≤ 1000; median step 30 µs)" in text
