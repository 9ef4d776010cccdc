"""The thesis's Table 7.2 as data (``puma_tools/data/thesis_table_7_2.yaml``), with its order.

Each of the 18 rows is mapped to a law registry name (``pd`` … ``computed_torque_apd``), holds
its six grades, its printed points and tie-break number, the payload totals printed in §7.2 and
the thesis's reasons for its design, computation and robustness grades. A law not yet
registered still has its row. The design grade of our campaign is the thesis's own (it is a
judgement of the design procedure, not a measurement); registered laws that are not rows of
Table 7.2 carry their design grade and reason in the file's ``extra`` section.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources
from typing import Any

from puma_msgs_py.yamlfmt import safe_load
from puma_tools.evaluation.grading import Grades, GradingError, order_of_merit

DATA_FILE = "data/thesis_table_7_2.yaml"
"""The data file, inside the ``puma_tools`` package."""


@dataclass(frozen=True)
class ThesisRow:
    """One row of Table 7.2 (see the data file's header for the fields)."""

    law: str
    label: str
    table_section: int
    grades: Grades
    points: int
    tiebreak: int | None
    payload_totals: tuple[float, float, float] | None
    peak_rad: tuple[float, float, float] | None
    design: str
    computation: str
    robustness: str


@dataclass(frozen=True)
class DesignGrade:
    """A law's design-complexity grade and the reason for it (the thesis's, or ours)."""

    grade: int
    reason: str
    source: str  #: "Table 7.2", "extra" (the data file's own), or "assumed"


def _triple(value: Any, what: str) -> tuple[float, float, float] | None:
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != 3:
        raise GradingError(f"{what} must be 3 numbers (joints 1-3) or null, got {value!r}")
    return float(value[0]), float(value[1]), float(value[2])


def parse_table(text: str) -> tuple[dict[str, ThesisRow], dict[str, DesignGrade]]:
    """The rows and the extra laws' design grades of a data file's ``text``."""
    document = safe_load(text)
    rows: dict[str, ThesisRow] = {}
    for law, entry in document["rows"].items():
        rows[law] = ThesisRow(
            law=law,
            label=str(entry["thesis_label"]),
            table_section=int(entry["table_section"]),
            grades=Grades.from_mapping(entry["grades"]),
            points=int(entry["points"]),
            tiebreak=None if entry["tiebreak"] is None else int(entry["tiebreak"]),
            payload_totals=_triple(entry["payload_totals"], f"{law} payload_totals"),
            peak_rad=_triple(entry["peak_rad"], f"{law} peak_rad"),
            design=str(entry["design"]),
            computation=str(entry["computation"]),
            robustness=str(entry["robustness"]),
        )
    extra = {
        law: DesignGrade(int(entry["design_grade"]), str(entry["design"]), "extra")
        for law, entry in (document.get("extra") or {}).items()
    }
    return rows, extra


@functools.cache
def _shipped() -> tuple[dict[str, ThesisRow], dict[str, DesignGrade]]:
    text = resources.files("puma_tools").joinpath(DATA_FILE).read_text("utf-8")
    return parse_table(text)


def thesis_rows() -> dict[str, ThesisRow]:
    """The 18 rows of Table 7.2, by law name, in the table's order."""
    return dict(_shipped()[0])


def thesis_ranks(laws: list[str] | None = None) -> dict[str, int]:
    """The thesis's order of merit (1 = best) over ``laws`` (default: all 18 rows).

    Its points, then its bracketed number on equal points (lower first); laws without a row
    are left out.
    """
    rows = thesis_rows()
    chosen = [law for law in (laws if laws is not None else list(rows)) if law in rows]
    return order_of_merit({
        law: (float(rows[law].points), -float(rows[law].tiebreak or 0)) for law in chosen
    })


def design_grade(law: str) -> DesignGrade:
    """The design grade of ``law``: the thesis's row, else the data file's extra entry, else
    grade 2 ("medium"), marked as assumed."""
    rows, extra = _shipped()
    if law in rows:
        row = rows[law]
        return DesignGrade(row.grades.design, row.design, "Table 7.2")
    if law in extra:
        return extra[law]
    return DesignGrade(2, "no row in Table 7.2 and no reason in the data file: medium assumed",
                       "assumed")


__all__ = ["DATA_FILE", "DesignGrade", "ThesisRow", "design_grade", "parse_table",
           "thesis_ranks", "thesis_rows"]
