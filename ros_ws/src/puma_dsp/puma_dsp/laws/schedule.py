"""The gain schedule of the gain-scheduled Monoreg law: Table 5.2 (thesis §5.5.2.1).

Each row gives, for a share of the trajectory time, the Monoreg law's α and H. The shipped
table is ``puma_dsp/data/monoreg_schedule.yaml``; :func:`check_schedule` validates any rows.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from importlib import resources
from math import isfinite
from typing import NamedTuple

from puma_dsp.gains import GainError
from puma_msgs_py.yamlfmt import safe_load


class ScheduleRow(NamedTuple):
    """One row of the gain schedule: for ``share`` of the trajectory time use α and H."""

    share: float
    alpha: float
    horizon: int


def _schedule_number(law: str, row: int, name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not isfinite(value):
        raise GainError(f"{law} schedule row {row} {name} is {value!r}; it must be a number")
    return float(value)


def check_schedule(law: str, rows: object) -> tuple[ScheduleRow, ...]:
    """The rows as :class:`ScheduleRow` s, or GainError naming the bad row and value: every share
    > 0 with a sum of 1 (to 1e-9), 0 < α < 1, H a whole number ≥ 1."""
    if not isinstance(rows, Sequence) or isinstance(rows, str) or not rows:
        raise GainError(f"{law} schedule is {rows!r}; it must be a non-empty list of rows")
    checked = []
    for i, row in enumerate(rows, 1):
        if isinstance(row, ScheduleRow):
            values: dict[str, object] = row._asdict()
        elif isinstance(row, dict):
            values = row
        else:
            raise GainError(f"{law} schedule row {i} is {row!r}; it needs share, alpha, horizon")
        if set(values) != set(ScheduleRow._fields):
            raise GainError(
                f"{law} schedule row {i} has keys {sorted(values)}; it needs share, alpha, horizon"
            )
        share, alpha, horizon = (
            _schedule_number(law, i, name, values[name]) for name in ScheduleRow._fields
        )
        if not share > 0.0:
            raise GainError(f"{law} schedule row {i} share is {share!r}; it must be > 0")
        if not 0.0 < alpha < 1.0:
            raise GainError(
                f"{law} schedule row {i} alpha is {alpha!r} per sample; it must lie strictly "
                f"between 0 and 1"
            )
        if not (float(horizon).is_integer() and horizon >= 1):
            raise GainError(
                f"{law} schedule row {i} horizon is {horizon!r} samples; it must be a whole "
                f"number ≥ 1"
            )
        checked.append(ScheduleRow(share, alpha, int(horizon)))
    total = math.fsum(row.share for row in checked)
    if abs(total - 1.0) > 1e-9:
        raise GainError(f"{law} schedule shares add up to {total!r}; they must add up to 1")
    return tuple(checked)


@functools.cache
def table_5_2() -> tuple[ScheduleRow, ...]:
    """Table 5.2 (§5.5.2.1), from ``puma_dsp/data/monoreg_schedule.yaml``."""
    text = resources.files("puma_dsp").joinpath("data/monoreg_schedule.yaml").read_text("utf-8")
    document = safe_load(text)
    return check_schedule("gain_scheduled", document.get("rows") if document else None)


__all__ = ["ScheduleRow", "check_schedule", "table_5_2"]
