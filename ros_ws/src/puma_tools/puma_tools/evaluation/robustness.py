"""The robustness sweep (thesis §7.1: "the amount of variation permitted in the tuning
parameters or control gains before the closed-loop system becomes unstable").

Every parameter of the law's gains class is scaled at once by a factor s, each joint from its
preset, by one rule per parameter found by asking the law itself (:func:`parameter_rules`):
``held`` (a whole number the law refuses a millionth off: horizons, windows), ``time_constant``
(a preset in (0, 1) the law refuses at 1 + 1e-6: a pole or forgetting factor p, scaled in its
time constant, p → p^(1/s), so it stays inside (0, 1)) or ``scale`` (p → s·p). A factor at
which a law cannot be built counts as a failure.

An arm fails (:func:`arm_verdict`, against the nominal arm) on a loop fault, a non-finite angle,
a peak |e| over :data:`PEAK_LIMIT` × the nominal and :data:`PEAK_FLOOR_RAD`, or a final hold
still swinging about its straight-line trend (span over :data:`HOLD_SPAN_LIMIT` × the nominal
and :data:`HOLD_SPAN_FLOOR_RAD` in the last :data:`HOLD_WINDOW_S`). The robustness factor is the
largest s with every factor up to s passing × s and ÷ s (1 if the smallest fails; inf for a law
with nothing to vary).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from puma_dsp.laws import LawError, law_info, make_law, preset_gains

DEFAULT_FACTORS = (1.5, 2.0, 3.0, 5.0, 10.0)
"""The sweep's factors s (each run × s and ÷ s)."""

PEAK_LIMIT = 10.0
"""An arm fails if a joint's peak |e| is more than this many times the nominal one's …"""
PEAK_FLOOR_RAD = 1e-2
"""… and more than this (rad; the transient grade 1 threshold): a law whose nominal error is a
few µrad is not unstable at ten times that."""
HOLD_WINDOW_S = 0.5
"""s at the end of the run (the final hold) in which the error must have stopped swinging."""
HOLD_SPAN_LIMIT = 10.0
"""An arm fails if a joint's error span (max − min) in the final window is more than this many
times the nominal span …"""
HOLD_SPAN_FLOOR_RAD = 1e-2
"""… and more than this (rad): a loop that still swings 10 mrad peak to peak about its trend
1.5 s into the hold is oscillating."""

KINDS = ("scale", "time_constant", "held")

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ParameterRule:
    """How one parameter of one joint scales: its name, kind (:data:`KINDS`) and preset."""

    name: str
    kind: str
    preset: float

    def scaled(self, factor: float) -> float:
        """The parameter at sweep factor ``factor`` (> 0)."""
        if self.kind == "scale":
            return self.preset * factor
        if self.kind == "time_constant":
            return float(self.preset ** (1.0 / factor))
        return self.preset


def _refused(law: str, joint: int, name: str, value: float) -> bool:
    """True if ``law`` on ``joint`` cannot be built with ``name`` = ``value`` ("": presets)."""
    try:
        make_law(law, joint, gains={name: value} if name else None)
    except (LawError, ArithmeticError):
        return True
    return False


@functools.cache
def parameter_rules(law: str, joint: int) -> tuple[ParameterRule, ...]:
    """The rule of every parameter of ``law`` on ``joint`` (1-3), in the gains class's order.

    A law that its presets cannot build has nothing to probe: every parameter is ``scale``d
    (the campaign reports the law's failure itself).
    """
    rules = []
    presets = preset_gains(law, joint)
    probe = not _refused(law, joint, "", 0.0)
    for spec in law_info(law).gains.SPECS:
        value = presets[spec.name]
        nudge = 1e-6 * max(1.0, abs(value))
        if not probe:
            kind = "scale"
        elif value.is_integer() and all(
            _refused(law, joint, spec.name, value + d) for d in (nudge, -nudge)
        ):
            kind = "held"
        elif 0.0 < value < 1.0 and _refused(law, joint, spec.name, 1.0 + 1e-6):
            kind = "time_constant"
        else:
            kind = "scale"
        rules.append(ParameterRule(spec.name, kind, value))
    return tuple(rules)


def sweep_parameters(law: str) -> dict[str, str]:
    """``{parameter: kind}`` of ``law`` (joint 1's; the kinds agree across joints)."""
    return {rule.name: rule.kind for rule in parameter_rules(law, 1)}


def scaled_gains(law: str, joint: int, factor: float) -> dict[str, float]:
    """The gains of ``law`` on ``joint`` with every parameter at sweep factor ``factor``."""
    return {rule.name: rule.scaled(factor) for rule in parameter_rules(law, joint)}


def buildable(law: str, gains: Sequence[dict[str, float]]) -> str:
    """"" if ``law`` builds on joints 1-3 with ``gains``, else the refusal's sentence."""
    for joint, joint_gains in enumerate(gains, start=1):
        try:
            make_law(law, joint, gains=joint_gains)
        except (LawError, ArithmeticError) as error:
            return f"not buildable: {error}"
    return ""


@dataclass(frozen=True, slots=True)
class ArmFigures:
    """What the verdict needs of one arm's error e (K, 3) rad: per joint, the peak |e| and the
    span (max − min) of e about its straight-line trend in the final window."""

    peak: tuple[float, ...]
    hold_span: tuple[float, ...]

    @classmethod
    def of(cls, error: FloatArray, h: float) -> ArmFigures:
        """From the error of the whole measured move, sampled every ``h`` s."""
        window = error[-max(3, round(HOLD_WINDOW_S / h)):]
        with np.errstate(all="ignore"):
            peak = np.max(np.abs(error), axis=0)
            if np.all(np.isfinite(window)):
                t = np.arange(len(window), dtype=np.float64)
                slope, offset = np.polyfit(t, window, 1)
                wobble = window - (np.outer(t, slope) + offset)
                span = np.max(wobble, axis=0) - np.min(wobble, axis=0)
            else:
                span = np.full(error.shape[1], np.nan)
        return cls(tuple(float(p) for p in peak), tuple(float(s) for s in span))


def arm_verdict(nominal: ArmFigures, arm: ArmFigures, faults: Sequence[str]) -> str:
    """"" if the arm passes against the nominal arm, else why not (one sentence)."""
    if faults:
        return f"fault: {faults[0]}"
    for j, (peak, span) in enumerate(zip(arm.peak, arm.hold_span, strict=True)):
        if not (math.isfinite(peak) and math.isfinite(span)):
            return f"joint {j + 1}: non-finite error"
        limit = max(PEAK_LIMIT * nominal.peak[j], PEAK_FLOOR_RAD)
        if peak > limit:
            return (f"joint {j + 1}: peak |e| {peak:.3g} rad > {limit:.3g} rad (the larger of "
                    f"{PEAK_LIMIT:g}× the nominal {nominal.peak[j]:.3g} rad and "
                    f"{PEAK_FLOOR_RAD:g} rad)")
        span_limit = max(HOLD_SPAN_LIMIT * nominal.hold_span[j], HOLD_SPAN_FLOOR_RAD)
        if span > span_limit:
            return (f"joint {j + 1}: still swinging {span:.3g} rad peak to peak about its "
                    f"trend in the last {HOLD_WINDOW_S:g} s (limit {span_limit:.3g} rad)")
    return ""


def robustness_factor(factors: Sequence[float], passed: dict[float, bool]) -> float:
    """The largest of ``factors`` (ascending) up to which every factor passed (1.0 if the
    first failed; inf if there are none, i.e. nothing to vary)."""
    if not factors:
        return math.inf
    best = 1.0
    for factor in sorted(factors):
        if not passed[factor]:
            break
        best = factor
    return best


__all__ = [
    "DEFAULT_FACTORS",
    "HOLD_SPAN_FLOOR_RAD",
    "HOLD_SPAN_LIMIT",
    "HOLD_WINDOW_S",
    "KINDS",
    "PEAK_FLOOR_RAD",
    "PEAK_LIMIT",
    "ArmFigures",
    "ParameterRule",
    "arm_verdict",
    "buildable",
    "parameter_rules",
    "robustness_factor",
    "scaled_gains",
    "sweep_parameters",
]
