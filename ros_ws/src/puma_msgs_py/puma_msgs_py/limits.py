"""What the code can honour: the one place for the limits every external input is checked against.

CLI flags, scenario files, node parameters and goals outside these are refused before any work
starts, in one sentence naming the input, its value and the range (:func:`check_range`). Each
limit says where it comes from.
"""

from __future__ import annotations

import math
from typing import Final

H_RANGE: Final = (1e-4, 0.1)
"""s: a sampling or integration step. The DSPs sample at 5 ms (thesis §2.3); the plant takes a
longer step in RK4 substeps of at most 5 ms (``puma_sim.plant.MAX_RK4_STEP_S``: one RK4 step is
stable only below 8.4 ms on the armature's pole), so any step up to 0.1 s integrates; 0.1 ms is
50 times finer than the DSPs'."""

MAX_RUN_S: Final = 3600.0
"""s of simulated time: the longest run, move or open-loop test (its table is sampled, or its
states kept, whole before it is shown or run)."""

MIN_MOVE_STEPS: Final = 10
"""The shortest move, in sampling steps: a planner's segments need samples to be followed."""

MAX_SAMPLES: Final = 720_001
"""Rows of one sampled table or open-loop run: an hour at 5 ms (positions, rates and
accelerations of three joints: 52 MB)."""

MAX_SETPOINTS: Final = 120_001
"""Rows of one download to the DSPs: 10 min at 5 ms (the download is one message)."""

PAYLOAD_RANGE_KG: Final = (0.0, 100.0)
"""kg: a point mass at the wrist centre, 40 times the PUMA 560's rated 2.5 kg; the motors'
±40 V rail cannot hold even that one still, and the model stays finite for it."""

CLOCK_HZ_RANGE: Final = (0.1, 200.0)
"""Hz of simulated time: ``/clock`` in a lockstep run, at most once per 5-ms step and at least
once per 10 simulated s (a node on ``use_sim_time`` waits that long for its timers)."""

REPLAY_RATE_RANGE: Final = (1e-6, 1e6)
"""Playback speed of a recording (1 = as recorded)."""


class LimitError(ValueError):
    """A value outside what the code can honour (the sentence names it and the range)."""


def check_range(what: str, value: float, low: float, high: float, unit: str = "") -> float:
    """``value`` as a float if it is finite and within ``low`` … ``high`` (both included);
    else :class:`LimitError`, e.g. ``"--h is 1e-12 s; it must lie in 0.0001 … 0.1 s"``."""
    suffix = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise LimitError(f"{what} is {value!r}; it must be a finite number in "
                         f"{low:g} … {high:g}{suffix}")
    if not low <= value <= high:
        raise LimitError(f"{what} is {value:g}{suffix}; it must lie in {low:g} … {high:g}{suffix}")
    return float(value)


def check_samples(what: str, duration_s: float, h_s: float, min_steps: int = 1) -> int:
    """The rows of sampling ``duration_s`` every ``h_s`` (both checked: ``h_s`` in
    :data:`H_RANGE`, ``duration_s`` from ``min_steps`` steps to :data:`MAX_RUN_S`, at most
    :data:`MAX_SAMPLES` rows); else :class:`LimitError`, e.g. ``"the move's step h is 1e-12 s;
    it must lie in 0.0001 … 0.1 s"``."""
    check_range(f"{what}'s step h", h_s, *H_RANGE, "s")
    check_range(f"{what}'s duration", duration_s, min_steps * h_s, MAX_RUN_S, "s")
    rows = math.floor(duration_s / h_s + 1e-9) + 1
    if rows > MAX_SAMPLES:
        raise LimitError(
            f"{what} would take {rows} samples ({duration_s:g} s every {h_s:g} s); at most "
            f"{MAX_SAMPLES} fit (an hour at 5 ms): give a longer step or a shorter duration"
        )
    return rows


__all__ = [
    "CLOCK_HZ_RANGE",
    "H_RANGE",
    "MAX_RUN_S",
    "MAX_SAMPLES",
    "MAX_SETPOINTS",
    "MIN_MOVE_STEPS",
    "PAYLOAD_RANGE_KG",
    "REPLAY_RATE_RANGE",
    "LimitError",
    "check_range",
    "check_samples",
]
